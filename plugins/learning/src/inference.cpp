// Predictor: a loaded, checked model for sampling weights and localizing goals.
#include <cmpflow/error.hpp>
#include <random>
#include <sstream>

#include "cmpflow/learning/networks.hpp"

namespace cmpflow::learning {

struct Predictor::Impl {
  common::Model model;
  Network net;
  std::vector<double> heights;  // ln
};

Predictor::Predictor(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Predictor::~Predictor() = default;
const NetConfig& Predictor::config() const { return impl_->net.config; }
const common::Model& Predictor::model() const { return impl_->model; }

std::vector<double> parse_heights(const std::map<std::string, std::string>& config,
                                  const std::string& where, int classes) {
  const auto it = config.find("grasp_height");
  if (it == config.end()) throw Error("ln checkpoint " + where + " has no grasp heights");
  std::vector<double> h;
  std::istringstream in(it->second);
  for (std::string item; std::getline(in, item, ',');) {
    try {
      h.push_back(std::stod(item));
    } catch (const std::exception&) {
      throw Error("ln checkpoint " + where + ": malformed grasp height '" + item + "'");
    }
  }
  if (static_cast<int>(h.size()) != classes) {
    throw Error("ln checkpoint " + where + " has " + std::to_string(h.size()) +
                " grasp heights for " + std::to_string(classes) + " classes");
  }
  return h;
}

std::shared_ptr<const Predictor> Predictor::load(const common::Model& model,
                                                 const std::string& expected_kind) {
  const std::string where = "model " + model.path.string();
  if (!expected_kind.empty() && model.kind != expected_kind) {
    throw Error(where + " is a '" + model.kind + "' model; this node needs a '" + expected_kind +
                "' model (train it with learning.Train" +
                (expected_kind == "ln" ? std::string("LN") : std::string("CMP or TrainNN")) + ")");
  }
  if (model.format_version != kCheckpointVersion) {
    throw Error(where + " was written with checkpoint version " +
                std::to_string(model.format_version) + ", this build reads version " +
                std::to_string(kCheckpointVersion) + "; retrain it (--rerun the training node)");
  }
  auto impl = std::make_unique<Impl>();
  impl->model = model;
  std::map<std::string, std::string> file_config;
  impl->net = load_checkpoint(model.path, &file_config);
  const NetConfig& c = impl->net.config;
  if (c.kind != model.kind) {
    throw Error(where + ": the Model value says kind '" + model.kind + "' but the file holds a '" +
                c.kind + "' network");
  }
  for (const auto& [key, value] : c.to_map()) {
    const auto it = model.config.find(key);
    if (it == model.config.end()) {
      throw Error(where + ": the Model value has no '" + key + "' entry (the file has " + key +
                  "=" + value + ")");
    }
    if (it->second != value) {
      throw Error(where + ": the Model value says " + key + "=" + it->second +
                  " but the checkpoint file has " + key + "=" + value +
                  "; the file was replaced by another network's; retrain (--rerun)");
    }
  }
  if (c.kind == "ln")
    impl->heights = parse_heights(file_config, model.path.string(), c.num_classes);
  impl->net.module().eval();
  return std::shared_ptr<const Predictor>(new Predictor(std::move(impl)));
}

namespace {
void check_tasks(const std::vector<cv::Mat>& images, const std::vector<int>& tasks) {
  if (images.size() != tasks.size()) {
    throw Error(std::to_string(images.size()) + " images but " + std::to_string(tasks.size()) +
                " tasks");
  }
}
}  // namespace

namespace {
Eigen::MatrixXd to_eigen(const torch::Tensor& t) {
  const auto w = t.to(torch::kFloat64).contiguous();
  Eigen::MatrixXd out(w.size(0), w.size(1));
  const auto a = w.accessor<double, 2>();
  for (std::int64_t i = 0; i < w.size(0); ++i)
    for (std::int64_t j = 0; j < w.size(1); ++j) out(i, j) = a[i][j];
  return out;
}

// cmp: w for the noise `eps` (undefined: z = the prior's mean).
torch::Tensor cmp_weights(CmpNet& net, const torch::Tensor& x, const torch::Tensor& onehot, int n,
                          const torch::Tensor& eps) {
  const auto h = net->embed(x, onehot).repeat_interleave(n, 0);
  const auto p = net->prior(h);
  const torch::Tensor z = eps.defined() ? p.mean + (0.5 * p.logvar).exp() * eps : p.mean;
  return denormalize_weights(net->decode(h, z), net->w_mean, net->w_std, net->w_metric_inv);
}
}  // namespace

Eigen::MatrixXd Predictor::sample(const std::vector<cv::Mat>& images, const std::vector<int>& tasks,
                                  int n, bool mean, std::uint64_t seed) const {
  check_tasks(images, tasks);
  Network& net = impl_->net;
  if (!net.cmp && !net.nn) throw Error("an ln model does not sample weights");
  if (n < 1) throw Error("samples per image must be at least 1, got " + std::to_string(n));
  torch::NoGradGuard no_grad;
  const auto x = image_tensor(images, net.config.width, net.config.height);
  const auto onehot = one_hot(tasks, {}, net.config.num_classes);
  if (!net.cmp) {
    return to_eigen(denormalize_weights(net.nn->forward(x, onehot), net.nn->w_mean, net.nn->w_std,
                                        net.nn->w_metric_inv)
                        .repeat_interleave(n, 0));
  }
  torch::Tensor eps;
  if (!mean) {
    // Noise from a local generator: concurrent calls do not share torch's global one.
    std::mt19937_64 rng(seed);
    std::normal_distribution<float> normal;
    eps = torch::empty({static_cast<std::int64_t>(images.size()) * n, net.config.latent},
                       torch::kFloat32);
    auto* e = eps.data_ptr<float>();
    for (std::int64_t i = 0; i < eps.numel(); ++i) e[i] = normal(rng);
  }
  return to_eigen(cmp_weights(net.cmp, x, onehot, n, eps));
}

Eigen::MatrixXd Predictor::sample_noise(const std::vector<cv::Mat>& images,
                                        const std::vector<int>& tasks, int n,
                                        const Eigen::MatrixXf& eps) const {
  check_tasks(images, tasks);
  Network& net = impl_->net;
  if (!net.cmp) throw Error("only a cmp model samples from noise");
  const auto rows = static_cast<std::int64_t>(images.size()) * n;
  if (n < 1 || eps.rows() != rows || eps.cols() != net.config.latent) {
    throw Error("noise of " + std::to_string(eps.rows()) + " x " + std::to_string(eps.cols()) +
                " for " + std::to_string(rows) + " samples of a latent of " +
                std::to_string(net.config.latent));
  }
  torch::NoGradGuard no_grad;
  const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> e = eps;
  const auto noise =
      torch::from_blob(const_cast<float*>(e.data()), {rows, eps.cols()}, torch::kFloat32).clone();
  return to_eigen(cmp_weights(net.cmp, image_tensor(images, net.config.width, net.config.height),
                              one_hot(tasks, {}, net.config.num_classes), n, noise));
}

Eigen::MatrixX2d Predictor::localize_pixels(const std::vector<cv::Mat>& images,
                                            const std::vector<int>& tasks) const {
  check_tasks(images, tasks);
  Network& net = impl_->net;
  if (!net.ln) throw Error("a '" + net.config.kind + "' model does not localize; use an ln model");
  torch::NoGradGuard no_grad;
  const auto loc =
      net.ln->locate(net.ln->forward(image_tensor(images, net.config.width, net.config.height),
                                     one_hot(tasks, {}, net.config.num_classes)));
  const auto a = loc.accessor<float, 2>();
  Eigen::MatrixX2d px(loc.size(0), 2);
  for (std::int64_t i = 0; i < loc.size(0); ++i) {
    px.row(i) = to_source_pixel(a[i][0], a[i][1], net.config.width, net.config.height,
                                images[i].cols, images[i].rows)
                    .transpose();
  }
  return px;
}

Eigen::Vector3d Predictor::localize(const cv::Mat& image, const common::Camera& camera,
                                    int task) const {
  const Eigen::Vector2d px = localize_pixels({image}, {task}).row(0).transpose();
  // The image may be a resized copy of the camera's: scale the pixel to the camera's size.
  const Eigen::Vector2d cam_px((px.x() + 0.5) * camera.width / image.cols - 0.5,
                               (px.y() + 0.5) * camera.height / image.rows - 0.5);
  return camera.unproject(cam_px, impl_->heights.at(task));
}

}  // namespace cmpflow::learning
