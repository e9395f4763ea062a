// The yaw model's examples (torch-free): the top views of a dataset split's crops and the
// perception's yaw labels of each demonstration's target; the yaw error modulo the symmetry.
#include <algorithm>
#include <cmath>
#include <cmpflow/error.hpp>
#include <cstring>

#include "cmpflow/learning/learning.hpp"
#include "perception_internal.hpp"

namespace cmpflow::learning {

Examples make_yaw_examples(const common::DatasetSplit& split, const common::CropSet& crops,
                           int num_classes, int view_size) {
  const common::CropSet::Split& c = crops.split(split.name);
  const std::string where = "split '" + split.name + "'";
  const auto n = split.size();
  if (static_cast<std::int64_t>(c.crops.size()) != n ||
      static_cast<std::int64_t>(c.centres.size()) != n) {
    throw Error(where + " holds " + std::to_string(n) + " demonstrations but its crops hold " +
                std::to_string(c.crops.size()) + " crops and " + std::to_string(c.centres.size()) +
                " centres; make the crops from this dataset (scene.RenderCrops)");
  }
  if (static_cast<std::int64_t>(split.scenes.size()) != n) {
    throw Error(where + " holds " + std::to_string(split.scenes.size()) + " scenes for " +
                std::to_string(n) + " demonstrations; the yaw's labels need each one's scene");
  }
  Examples e;
  e.width = e.height = e.source_width = e.source_height = view_size;
  e.num_classes = num_classes;
  e.crop = crops.spec;
  e.tasks.assign(split.tasks.data(), split.tasks.data() + n);
  const std::size_t px = static_cast<std::size_t>(view_size) * view_size * 3;
  e.images.resize(n * px);
  e.yaw_order.assign(n, 0);
  e.yaw_labels = Eigen::MatrixXf::Zero(n, 2);
  e.class_shapes.assign(num_classes, "");
  for (std::int64_t i = 0; i < n; ++i) {
    const std::string demo = where + ", demonstration " + std::to_string(i);
    const int task = e.tasks[i];
    if (task < 0 || task >= num_classes) {
      throw Error(demo + ": task class " + std::to_string(task) + " is outside the " +
                  std::to_string(num_classes) + " classes");
    }
    const common::SceneObject* target = split.scenes[i].find_class(task);
    if (!target) {
      throw Error(demo + ": its scene has no object of its task's class " + std::to_string(task));
    }
    if (c.crops[i].rgb.empty()) throw Error(demo + ": its crop is empty");
    cv::Mat view;
    try {
      view = common::top_view(c.crops[i], c.centres[i], crops.spec.window, view_size);
    } catch (const Error& err) {
      throw Error(demo + ": " + err.what());
    }
    std::memcpy(e.images.data() + i * px, view.data, px);
    const int k = common::yaw_symmetry(target->shape, target->size);
    e.yaw_order[i] = k;
    e.yaw_labels(i, 0) = static_cast<float>(std::cos(k * target->yaw));
    e.yaw_labels(i, 1) = static_cast<float>(std::sin(k * target->yaw));
    for (const common::SceneObject& o : split.scenes[i].objects) {
      if (o.class_index >= 0 && o.class_index < num_classes &&
          e.class_shapes[o.class_index].empty())
        e.class_shapes[o.class_index] = shape_entry(o.shape, o.size);
    }
  }
  return e;
}

Examples load_yaw_examples(const common::Dataset& dataset, const common::CropSet& crops,
                           const std::string& split, int view_size) {
  return make_yaw_examples(common::read_split(dataset.path, split), crops, dataset.num_classes,
                           view_size);
}

double yaw_error_deg(double c, double s, double yaw, int k) {
  if (k <= 0) return std::nan("");
  // In kθ-space the period is 360°; an error there is k times the yaw's.
  return std::abs(std::remainder(std::atan2(s, c) - k * yaw, 2.0 * M_PI)) / k * 180.0 / M_PI;
}

double median_finite(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace cmpflow::learning
