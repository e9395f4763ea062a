// The scene camera's crops (cmpflow/types/crop.hpp): the camera read at a higher resolution in a
// window around a point of the table. scene.RenderCrops makes them for a dataset's
// demonstrations (around each target's grasp point, moved by a jitter that stands for the
// localization's error: what a perception learns the yaw from); scene.RenderCrop makes one per
// episode around the point the actor perceived. Both are the world's side: they read the scene
// to draw it, and give the actor pixels only.
#include <cmath>
#include <cmpflow/dataset/dataset.hpp>
#include <cmpflow/plugin.hpp>
#include <cmpflow/types/crop.hpp>
#include <cmpflow/types/image.hpp>
#include <cmpflow/types/perception.hpp>
#include <cmpflow/types/scene.hpp>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "cmpflow/scene/random.hpp"
#include "cmpflow/scene/renderer.hpp"
#include "crop_nodes.hpp"
#include "render_params.hpp"

namespace cmpflow::scene {
namespace {

using common::CropSet;
using common::Image;
using common::Scene;

struct CropOptions {
  common::CropSpec spec;
  RenderConfig render;
};

// The crop of `scene` around `centre`, drawn with its own seed.
Image crop_of(const Scene& scene, const Eigen::Vector3d& centre, const CropOptions& o,
              std::uint64_t seed) {
  Scene view = scene;
  view.camera = common::crop_camera(scene.camera, centre, o.spec);
  return render_scene(view, -1, o.render, seed).image;
}

struct RenderCropsOptions {
  CropOptions crop;
  double jitter = 0.015;
  std::string splits = "train,val";
};

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string part; std::getline(in, part, ',');) {
    if (!part.empty()) out.push_back(part);
  }
  return out;
}

template <class O>
FieldRef<O, double> spec_field(double common::CropSpec::*m) {
  return {[m](O& o) -> double& { return o.crop.spec.*m; }};
}
// The crop and render params of a node whose options hold a CropOptions `crop`.
template <class O>
Contract with_crop_params(Contract c) {
  c.param("factor", spec_field<O>(&common::CropSpec::factor), 1.0, 32.0,
          "the crop's resolution in multiples of the scene camera's")
      .param("window", spec_field<O>(&common::CropSpec::window), 0.01, 2.0,
             "side of the square the crop covers on the table (m)");
  return render_params(c, [](auto m) {
    using F = std::remove_reference_t<decltype(std::declval<RenderConfig&>().*m)>;
    return FieldRef<O, F>{[m](O& o) -> F& { return o.crop.render.*m; }};
  });
}

class RenderCrops : public Node {
 public:
  using O = RenderCropsOptions;
  static Contract contract() {
    return with_crop_params<O>(
               Contract("scene.RenderCrops",
                        "Crops of the scene camera at a higher resolution around each "
                        "demonstration's target, for learning what the whole image is too coarse "
                        "to show (the target's yaw)")
                   .input("dataset", "Dataset", Port::kValue, "the demonstrations (their scenes)")
                   .output("crops", "CropSet", Port::kValue,
                           "per split, one crop per demonstration, in order"))
        .param("jitter", &O::jitter, 0.0, 0.5,
               "each crop's centre moved by up to this much in x and y (m): the localization's "
               "error, so that the perception learns from crops as deployment makes them")
        .param("splits", &O::splits, "the splits to crop, comma-separated");
  }
  void process(Context& ctx) override {
    const O& o = ctx.options<O>();
    const auto& dataset = ctx.in<common::Dataset>("dataset");
    const auto names = split_list(o.splits);
    if (names.empty()) throw Error("param 'splits' names no split");
    CropSet set;
    set.spec = o.crop.spec;
    std::int64_t total = 0, done = 0;
    for (const auto& name : names) total += dataset.count(name);
    for (std::size_t k = 0; k < names.size(); ++k) {
      const common::DatasetSplit split = common::read_split(dataset.path, names[k]);
      CropSet::Split out;
      out.name = names[k];
      for (std::int64_t i = 0; i < split.size(); ++i) {
        const std::uint64_t seed = derive_seed(derive_seed(ctx.seed(), k), static_cast<std::uint64_t>(i));
        Random rng(seed);
        Eigen::Vector3d centre = split.goals.row(i).transpose();
        centre.x() += rng.uniform(-o.jitter, o.jitter);
        centre.y() += rng.uniform(-o.jitter, o.jitter);
        try {
          out.crops.push_back(crop_of(split.scenes[static_cast<std::size_t>(i)], centre, o.crop, rng.bits()));
        } catch (const Error& e) {
          throw Error("split '" + names[k] + "', demonstration " + std::to_string(i) + ": " + e.what());
        }
        out.centres.push_back(centre);
        if (++done % 200 == 0) ctx.progress(static_cast<double>(done), static_cast<double>(total), "cropping");
        ctx.throw_if_stopped();
      }
      set.splits.push_back(std::move(out));
    }
    ctx.out<CropSet>("crops", std::move(set));
  }
};

struct RenderCropOptions {
  CropOptions crop;
};

class RenderCrop : public Node {
 public:
  using O = RenderCropOptions;
  static Contract contract() {
    return with_crop_params<O>(
        Contract("scene.RenderCrop",
                 "The scene camera read at a higher resolution around the point the actor "
                 "perceived (its grasp point): pixels only, no ground truth")
            .input("scene", "Scene", Port::kStream, "the world's scene, to draw")
            .input("perception", "Perception", Port::kStream, "where the actor looks")
            .output("crop", "Image", Port::kStream,
                    "the crop (its camera the window's); empty when nothing was perceived or the "
                    "point is off the camera's image")
            .reentrant());
  }
  void open(Context& ctx) override { o_ = ctx.options<O>().crop; }
  void process(Context& ctx) override {
    const Scene& scene = ctx.in<Scene>("scene");
    const auto& p = ctx.in<common::Perception>("perception");
    Image crop;
    if (p.found) {
      try {
        crop = crop_of(scene, p.grasp_point, o_, ctx.seed());
      } catch (const Error& e) {  // a point the camera cannot crop (off its image): no crop
        ctx.log("tick " + std::to_string(ctx.tick()) + ": no crop (" + e.what() + ")");
      }
    }
    if (crop.rgb.empty()) {  // nothing perceived, or nothing to crop: an empty crop
      crop = Image();
      crop.rgb = cv::Mat(0, 0, CV_8UC3);
      crop.camera = scene.camera;
    }
    ctx.out<Image>("crop", std::move(crop));
  }

 private:
  CropOptions o_;
};

}  // namespace

void register_crop_nodes(Registrar& r) {
  r.add_node<RenderCrops>();
  r.add_node<RenderCrop>();
}

}  // namespace cmpflow::scene
