// baxter.EpisodeVideos: the first episode of each verdict as a short MP4 from the scene camera
// (cmpflow/baxter/video.hpp draws it), for eval.Report's video links.
#include <array>
#include <cmpflow/hash.hpp>
#include <cmpflow/plugin.hpp>
#include <cmpflow/types/image.hpp>
#include <cmpflow/types/outcome.hpp>
#include <cmpflow/types/trajectory.hpp>

#include "cmpflow/baxter/model.hpp"
#include "cmpflow/baxter/video.hpp"

namespace cmpflow::baxter {
namespace {

struct EpisodeVideosOptions {
  std::string urdf;  // empty: the plugin's own baxter.urdf
  VideoOptions video;
};

std::string video_urdf(const EpisodeVideosOptions& o) {
  return o.urdf.empty() ? default_urdf_path() : o.urdf;
}

class EpisodeVideos : public Node {
 public:
  using O = EpisodeVideosOptions;
  static Contract contract() {
    return Contract("baxter.EpisodeVideos",
                    "The first episode of each verdict as a short MP4 from the scene camera: the "
                    "arm's links (forward kinematics of the recorded joints) and the sampled path "
                    "drawn into the camera image by its camera model")
        .input("outcome", "Outcome", Port::kStream, "executed episodes (an execute node's)")
        .input("image", "Image", Port::kStream, "each episode's scene image, with its camera")
        .optional_input("path", "Trajectory", Port::kStream,
                        "the sampled path to overlay (xyz; default: the outcome's planned path)")
        .output("success", "String", Port::kValue, "path of success.mp4 (empty: no such episode)")
        .output("unfeasible", "String", Port::kValue,
                "path of unfeasible.mp4 (empty: no such episode)")
        .output("wrong", "String", Port::kValue, "path of wrong.mp4 (empty: no such episode)")
        .param("urdf", &O::urdf, "robot description (empty: the plugin's own baxter.urdf)")
        .param("scale", field(&O::video, &VideoOptions::scale), 1, 16,
               "magnification of the camera image")
        .param("frames", field(&O::video, &VideoOptions::frames), 1, 1000,
               "frames per video (at most one per recorded sample)")
        .param("fps", field(&O::video, &VideoOptions::fps), 1.0, 120.0, "frames per second")
        .fingerprint([](const Params& p) { return sha256_file(video_urdf(p.options<O>())); })
        .version(1);
  }
  void open(Context& ctx) override {
    opt_ = ctx.options<O>();
    model_ = std::make_unique<RobotModel>(RobotModel::from_file(video_urdf(opt_)));
    arm_ = std::make_unique<ArmChain>(ArmChain::from_model(*model_));
  }
  void process(Context& ctx) override {
    const auto& o = ctx.in<common::Outcome>("outcome");
    const int v = static_cast<int>(o.verdict);
    if (!files_[v].empty()) return;
    std::vector<Eigen::Vector3d> path;
    const Eigen::MatrixXd& xyz =
        ctx.has_input("path") ? ctx.in<common::Trajectory>("path").positions : o.planned;
    if (xyz.rows() > 0 && xyz.cols() != 3) {
      throw Error("episode " + std::to_string(o.episode) + ": the path is " +
                  std::to_string(xyz.rows()) + " x " + std::to_string(xyz.cols()) +
                  ", expected T x 3 (xyz)");
    }
    for (Eigen::Index i = 0; i < xyz.rows(); ++i) path.emplace_back(xyz.row(i).transpose());
    const auto file = ctx.artifacts_dir() / (std::string(common::to_string(o.verdict)) + ".mp4");
    write_episode_video(file, *arm_, ctx.in<common::Image>("image"), o, path, opt_.video);
    files_[v] = file.string();
  }
  void close(Context& ctx) override {
    for (const common::Verdict v :
         {common::Verdict::kSuccess, common::Verdict::kUnfeasible, common::Verdict::kWrong}) {
      ctx.out<std::string>(common::to_string(v), files_[static_cast<int>(v)]);
    }
  }

 private:
  O opt_;
  std::unique_ptr<RobotModel> model_;
  std::unique_ptr<ArmChain> arm_;
  std::array<std::string, 3> files_;  // by Verdict
};

}  // namespace

void register_video_nodes(Registrar& r) { r.add_node<EpisodeVideos>(); }

}  // namespace cmpflow::baxter
