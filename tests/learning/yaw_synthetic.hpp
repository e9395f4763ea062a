// Toy crops for the yaw tests, made here so the tests need no renderer: a camera straight above
// the crop's centre (image top = +x), a noisy table, and the target's top face filled in its
// class colour at its yaw — class 0 a cube (k = 4), class 1 a long box (k = 2), class 2 a
// cylinder (k = 0). The crop is centred on the grasp point moved by a jitter of ~1 cm, as
// scene.RenderCrops centres its crops.
#pragma once

#include <cmath>
#include <cmpflow/dataset/dataset.hpp>
#include <cmpflow/types/crop.hpp>
#include <cmpflow/types/image.hpp>
#include <cmpflow/types/scene.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

namespace yaw_test {

inline constexpr double kWindow = 0.12;   // the crops' square (m)
inline constexpr double kPlaneZ = 0.025;  // the grasp points' height: the drawn faces' plane
inline constexpr int kCropPixels = 96;
inline const cv::Scalar kColours[] = {{230, 40, 40}, {40, 220, 40}, {240, 230, 40}};
inline const Eigen::Vector3d kSizes[] = {
    {0.05, 0.05, 0.05}, {0.04, 0.07, 0.05}, {0.06, 0.06, 0.05}};

// The camera of the splits' placeholder scene images (8 x 8; the yaw reads the crops only).
inline cmpflow::common::Camera scene_camera() {
  return cmpflow::common::Camera::look_at({0.65, 0.0, 1.2}, {0.65, 0.0, 0.0}, {1.0, 0.0, 0.0}, 40.0,
                                          8, 8);
}

inline cmpflow::common::SceneObject target_of(int k, const Eigen::Vector3d& xy, double yaw) {
  cmpflow::common::SceneObject o;
  o.id = k;
  o.class_index = k;
  o.class_name = k == 0 ? "cube" : k == 1 ? "long_box" : "cylinder";
  o.shape = k == 2 ? cmpflow::common::Shape::kCylinder : cmpflow::common::Shape::kBox;
  o.size = kSizes[k];
  o.position = Eigen::Vector3d(xy.x(), xy.y(), kPlaneZ);
  o.yaw = yaw;
  return o;
}

// A crop around `centre` showing object `o` (its top face drawn in the plane z = kPlaneZ).
inline cmpflow::common::Image crop_of(const cmpflow::common::SceneObject& o,
                                      const Eigen::Vector3d& centre, std::uint64_t seed) {
  cmpflow::common::Image im;
  const double height = 0.4, half = 0.6 * kWindow;  // the image covers 1.2 windows
  const double fov = 2.0 * std::atan(half / height) * 180.0 / M_PI;
  im.camera = cmpflow::common::Camera::look_at(centre + Eigen::Vector3d(0, 0, height), centre,
                                               {1.0, 0.0, 0.0}, fov, kCropPixels, kCropPixels);
  im.rgb = cv::Mat(kCropPixels, kCropPixels, CV_8UC3, cv::Scalar(60, 80, 150));
  cv::Mat noise(kCropPixels, kCropPixels, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(60));
  im.rgb += noise;
  const auto px = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector2d q = im.camera.project(p);
    return cv::Point(static_cast<int>(std::lround(q.x() * 16)),
                     static_cast<int>(std::lround(q.y() * 16)));
  };
  const cv::Scalar colour = kColours[o.class_index];
  if (o.shape == cmpflow::common::Shape::kBox) {
    std::vector<cv::Point> face;
    const double c = std::cos(o.yaw), s = std::sin(o.yaw);
    for (const auto& [sx, sy] : {std::pair{1, 1}, {-1, 1}, {-1, -1}, {1, -1}}) {
      const double x = 0.5 * sx * o.size.x(), y = 0.5 * sy * o.size.y();
      face.push_back(px(o.position + Eigen::Vector3d(c * x - s * y, s * x + c * y, 0.0)));
    }
    cv::fillConvexPoly(im.rgb, face, colour, cv::LINE_AA, 4);
  } else {
    const cv::Point a = px(o.position);
    const cv::Point b = px(o.position + Eigen::Vector3d(0.5 * o.size.x(), 0, 0));
    cv::circle(im.rgb, a, static_cast<int>(std::hypot(b.x - a.x, b.y - a.y)), colour, cv::FILLED,
               cv::LINE_AA, 4);
  }
  return im;
}

// n demonstrations (classes in turn, random places, yaws uniform in [yaw_lo, yaw_hi)) and their
// crops, as split `name`.
inline std::pair<cmpflow::common::DatasetSplit, cmpflow::common::CropSet::Split> toy_split(
    const std::string& name, int n, std::uint64_t seed, double yaw_lo = -M_PI,
    double yaw_hi = M_PI) {
  cmpflow::common::DatasetSplit split;
  split.name = name;
  split.phase = Eigen::VectorXd::LinSpaced(10, 0, 1);
  cmpflow::common::CropSet::Split crops;
  crops.name = name;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> x(0.5, 0.8), y(-0.2, 0.2), turn(yaw_lo, yaw_hi);
  std::normal_distribution<double> jitter(0.0, 0.01);
  for (int i = 0; i < n; ++i) {
    const int k = i % 3;
    cmpflow::common::Scene scene;
    scene.num_classes = 3;
    scene.camera = scene_camera();
    scene.objects.push_back(target_of(k, {x(rng), y(rng), 0.0}, turn(rng)));
    const Eigen::Vector3d goal = scene.objects[0].position;
    const Eigen::Vector3d centre = goal + Eigen::Vector3d(jitter(rng), jitter(rng), 0.0);
    crops.crops.push_back(crop_of(scene.objects[0], centre, seed * 100003 + i));
    crops.centres.push_back(centre);
    const cv::Mat image(8, 8, CV_8UC3, cv::Scalar(60, 80, 150));
    const cv::Mat mask = cv::Mat::zeros(8, 8, CV_8UC1);
    Eigen::MatrixXd traj = Eigen::MatrixXd::Zero(10, 3);
    traj.row(9) = goal.transpose();
    split.append(image, mask, k, traj, Eigen::VectorXd(), Eigen::VectorXd(), goal,
                 Eigen::Vector4d(2, 2, 5, 5), scene);
  }
  return {split, crops};
}

inline cmpflow::common::CropSet crop_set(std::vector<cmpflow::common::CropSet::Split> splits) {
  cmpflow::common::CropSet c;
  c.spec.window = kWindow;
  c.spec.factor = 8.0;
  c.splits = std::move(splits);
  return c;
}

}  // namespace yaw_test
