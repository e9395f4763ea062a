// The grasp perception's labels (torch-free): from each demonstration's scene, the target's yaw
// modulo its symmetry and the other objects' silhouettes in the network's image.
#include <cmath>
#include <cmpflow/error.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "cmpflow/learning/learning.hpp"
#include "perception_internal.hpp"

namespace cmpflow::learning {

std::string shape_entry(common::Shape shape, const Eigen::Vector3d& size) {
  std::ostringstream s;
  s.precision(17);
  s << common::to_string(shape) << ' ' << size.x() << ' ' << size.y() << ' ' << size.z();
  return s.str();
}

common::PerceivedObject parse_shape_entry(const std::string& entry, const std::string& where) {
  std::istringstream in(entry);
  std::string shape;
  common::PerceivedObject o;
  if (!(in >> shape >> o.size.x() >> o.size.y() >> o.size.z()) || !(o.size.array() > 0).all()) {
    throw Error(where + ": malformed class shape '" + entry + "' (expected: shape sx sy sz)");
  }
  o.shape = common::shape_from_string(shape);
  return o;
}

namespace {

// The solid's corners (a round one as a 16-gon) at its bottom and top, base frame.
std::vector<Eigen::Vector3d> solid_corners(const common::SceneObject& o) {
  std::vector<Eigen::Vector3d> corners;
  const double c = std::cos(o.yaw), s = std::sin(o.yaw);
  for (double dz : {-o.half_height(), o.half_height()}) {
    if (o.shape == common::Shape::kBox) {
      for (const auto& [sx, sy] : {std::pair{1, 1}, {-1, 1}, {-1, -1}, {1, -1}}) {
        const double x = 0.5 * sx * o.size.x(), y = 0.5 * sy * o.size.y();
        corners.push_back(o.position + Eigen::Vector3d(c * x - s * y, s * x + c * y, dz));
      }
    } else {
      for (int k = 0; k < 16; ++k) {
        const double a = 2.0 * M_PI * k / 16;
        corners.push_back(o.position + Eigen::Vector3d(0.5 * o.size.x() * std::cos(a),
                                                       0.5 * o.size.x() * std::sin(a), dz));
      }
    }
  }
  return corners;
}

}  // namespace

void rasterise_neighbours(const common::Scene& scene, int target_class,
                          const common::Camera& camera, cv::Mat& mask) {
  mask.setTo(0);
  for (const common::SceneObject& o : scene.objects) {
    if (o.class_index == target_class) continue;
    std::vector<cv::Point> pts;
    for (const Eigen::Vector3d& p : solid_corners(o)) {
      const Eigen::Vector2d px = camera.project(p);
      // The camera's pixel to the mask's (pixel centres at integers).
      const double u = (px.x() + 0.5) * mask.cols / camera.width - 0.5;
      const double v = (px.y() + 0.5) * mask.rows / camera.height - 0.5;
      pts.emplace_back(static_cast<int>(std::lround(u * 16)),
                       static_cast<int>(std::lround(v * 16)));
    }
    std::vector<cv::Point> hull;
    cv::convexHull(pts, hull);
    cv::fillConvexPoly(mask, hull, cv::Scalar(255), cv::LINE_8, 4);  // 4 fractional bits
  }
}

void add_perception_labels(const common::DatasetSplit& split, Examples& e) {
  const auto n = split.size();
  if (static_cast<std::int64_t>(split.scenes.size()) != n) {
    throw Error("split '" + split.name + "' holds " + std::to_string(split.scenes.size()) +
                " scenes for " + std::to_string(n) +
                " demonstrations; the perception's labels need each one's scene");
  }
  const std::size_t px = static_cast<std::size_t>(e.width) * e.height;
  e.yaw_order.assign(n, 0);
  e.yaw_labels = Eigen::MatrixXf::Zero(n, 2);
  e.neighbour_masks.assign(n * px, 0);
  e.class_shapes.assign(e.num_classes, "");
  for (std::int64_t i = 0; i < n; ++i) {
    const common::Scene& scene = split.scenes[i];
    const common::SceneObject* target = scene.find_class(e.tasks[i]);
    if (!target) {
      throw Error("split '" + split.name + "', demonstration " + std::to_string(i) +
                  ": its scene has no object of its task's class " + std::to_string(e.tasks[i]));
    }
    const int k = common::yaw_symmetry(target->shape, target->size);
    e.yaw_order[i] = k;
    e.yaw_labels(i, 0) = static_cast<float>(std::cos(k * target->yaw));
    e.yaw_labels(i, 1) = static_cast<float>(std::sin(k * target->yaw));
    cv::Mat mask(e.height, e.width, CV_8UC1, e.neighbour_masks.data() + i * px);
    rasterise_neighbours(scene, e.tasks[i], e.camera, mask);
    for (const common::SceneObject& o : scene.objects) {
      if (o.class_index >= 0 && o.class_index < e.num_classes &&
          e.class_shapes[o.class_index].empty())
        e.class_shapes[o.class_index] = shape_entry(o.shape, o.size);
    }
    if (i == 0) e.table_z = scene.table.z;
  }
}

}  // namespace cmpflow::learning
