#include "cmpflow/baxter/grasp_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "cmpflow/baxter/ik.hpp"
#include "cmpflow/error.hpp"

namespace cmpflow::baxter {
namespace {

// How often a grasp yaw closing across `object` repeats: every 180 degrees for a box (its narrow
// side), every 90 for equal sides, and 0 for a round solid (any yaw closes across it).
double grasp_period(const common::PerceivedObject& object) {
  const int k = common::yaw_symmetry(object.shape, object.size);
  return k == 0 ? 0.0 : 2.0 * M_PI / k;
}

// A link's pose in the model's root frame with the movable joints at `q` (by joint name; absent
// ones at zero).
Eigen::Isometry3d link_in_root(const RobotModel& model, const std::string& link,
                               const std::vector<std::pair<std::string, double>>& q) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  for (int l = model.find_link(link); l >= 0 && model.links()[l].parent_joint >= 0;) {
    const Joint& j = model.joints()[model.links()[l].parent_joint];
    double v = 0.0;
    for (const auto& [name, value] : q) {
      if (name == j.name) v = value;
    }
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    if (j.type == Joint::Type::kPrismatic) motion.translate(v * j.axis);
    if (j.type == Joint::Type::kRevolute) motion.rotate(Eigen::AngleAxisd(v, j.axis));
    pose = j.origin * motion * pose;
    l = model.find_link(j.parent);
  }
  return pose;
}

// A convex polygon in the base's xy, counter-clockwise.
using Polygon = std::vector<Eigen::Vector2d>;

// The rectangle of half extents `half` about `centre` in a frame turned by `r` (its xy block).
Polygon rectangle(const Eigen::Vector2d& centre, const Eigen::Vector2d& half,
                  const Eigen::Matrix2d& r) {
  Polygon p;
  for (const auto& [sx, sy] : {std::pair{1, 1}, {-1, 1}, {-1, -1}, {1, -1}}) {
    p.push_back(centre + r * Eigen::Vector2d(sx * half.x(), sy * half.y()));
  }
  // A mirroring r (a top-down tool frame's xy block is one) turns the order clockwise.
  if (r.determinant() < 0) std::reverse(p.begin(), p.end());
  return p;
}

// The rotation by `yaw` about the vertical, in the plane.
Eigen::Matrix2d planar_rotation(double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  Eigen::Matrix2d r;
  r << c, -s, s, c;
  return r;
}

// An object's footprint: a box's rectangle; a round solid's circle as the regular 24-gon around it.
Polygon footprint(const common::PerceivedObject& o) {
  const Eigen::Vector2d c = o.position.head<2>();
  if (o.shape == common::Shape::kBox) {
    return rectangle(c, 0.5 * o.size.head<2>(), planar_rotation(o.yaw));
  }
  constexpr int kSides = 24;
  const double r = 0.5 * o.size.x() / std::cos(M_PI / kSides);
  Polygon p;
  for (int k = 0; k < kSides; ++k) {
    const double a = 2.0 * M_PI * k / kSides;
    p.push_back(c + r * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  return p;
}

// Signed separation of two convex polygons by the separating-axis test: > 0, a lower bound of
// their distance (exact when a vertex faces an edge); < 0, minus their penetration depth.
double separation(const Polygon& a, const Polygon& b) {
  double best = -std::numeric_limits<double>::infinity();
  for (const auto& [p, q] : {std::pair{&a, &b}, {&b, &a}}) {
    for (std::size_t i = 0; i < p->size(); ++i) {
      const Eigen::Vector2d e = (*p)[(i + 1) % p->size()] - (*p)[i];
      const Eigen::Vector2d n = Eigen::Vector2d(e.y(), -e.x()).normalized();  // outward (CCW)
      double gap = std::numeric_limits<double>::infinity();
      for (const Eigen::Vector2d& v : *q) gap = std::min(gap, n.dot(v - (*p)[i]));
      best = std::max(best, gap);
    }
  }
  return best;
}

}  // namespace

double finger_clearance(const common::Perception& perceived, const Eigen::Vector3d& tool,
                        double yaw, const std::vector<FingerFootprint>& fingers) {
  const Eigen::Matrix2d r = top_down_rotation(yaw).topLeftCorner<2, 2>();
  const Eigen::Matrix3d r3 = top_down_rotation(yaw);
  double clearance = std::numeric_limits<double>::infinity();
  for (const FingerFootprint& f : fingers) {
    // The tool's z points down: the finger spans tool.z - z_high .. tool.z - z_low in the base.
    const double low = tool.z() + r3(2, 2) * (r3(2, 2) < 0 ? f.z_high : f.z_low);
    const double high = tool.z() + r3(2, 2) * (r3(2, 2) < 0 ? f.z_low : f.z_high);
    const Polygon finger = rectangle(tool.head<2>() + r * f.centre, f.half, r);
    for (const common::PerceivedObject& o : perceived.neighbours) {
      const double half_height = 0.5 * o.size.z();
      const double z = o.position.z();
      if (z + half_height < low || z - half_height > high) continue;
      clearance = std::min(clearance, separation(finger, footprint(o)));
    }
  }
  return clearance;
}

double grasp_yaw(const common::PerceivedObject& object, double current) {
  const double period = grasp_period(object);
  if (period == 0.0) return current;
  // The object's x axis in the base's xy, in (-pi, pi].
  const double theta = std::atan2(std::sin(object.yaw), std::cos(object.yaw));
  // The tool's y axis is (sin yaw, -cos yaw): along the object's x axis at yaw = theta + 90 deg,
  // along its y axis at yaw = theta.
  const double base =
      period == M_PI && object.size.x() < object.size.y() ? theta + 0.5 * M_PI : theta;
  const double k = std::round((current - base) / period);
  return base + k * period;
}

std::vector<FingerFootprint> open_finger_footprints(const RobotModel& model,
                                                    const WorldOptions& world,
                                                    const std::string& tool_link) {
  model.link(tool_link);  // throws, naming the known links, when absent
  std::vector<std::pair<std::string, double>> open;
  for (const std::string& name : {world.left_finger, world.right_finger}) {
    const Joint& j = model.joint(name);
    open.emplace_back(name, std::abs(j.upper) >= std::abs(j.lower) ? j.upper : j.lower);
  }
  const Eigen::Isometry3d tool_inv = link_in_root(model, tool_link, open).inverse();
  std::vector<FingerFootprint> fingers;
  for (const std::string& name : {world.left_finger, world.right_finger}) {
    const std::string& link = model.joint(name).child;
    const Eigen::Isometry3d in_tool = tool_inv * link_in_root(model, link, open);
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    for (const Shape& s : model.link(link).collisions) {
      const Eigen::Vector3d half = s.kind == Shape::Kind::kBox ? Eigen::Vector3d(0.5 * s.box_size)
                                   : s.kind == Shape::Kind::kCylinder
                                       ? Eigen::Vector3d(s.radius, s.radius, 0.5 * s.length)
                                       : Eigen::Vector3d::Constant(s.radius);
      for (int corner = 0; corner < 8; ++corner) {
        const Eigen::Vector3d local((corner & 1 ? 1 : -1) * half.x(),
                                    (corner & 2 ? 1 : -1) * half.y(),
                                    (corner & 4 ? 1 : -1) * half.z());
        const Eigen::Vector3d p = in_tool * (s.origin * local);
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
    }
    if (!(lo.array() <= hi.array()).all()) {
      throw Error("finger footprints: link '" + link + "' (moved by " + name +
                  ") has no collision shape; the fingers' clearance needs one");
    }
    FingerFootprint f;
    f.centre = 0.5 * (lo + hi).head<2>();
    f.half = 0.5 * (hi - lo).head<2>();
    f.z_low = lo.z();
    f.z_high = hi.z();
    fingers.push_back(f);
  }
  return fingers;
}

common::PerceivedObject perceived_object(const ObjectSpec& object) {
  common::PerceivedObject p;
  p.shape = object.kind == ObjectSpec::Kind::kBox        ? common::Shape::kBox
            : object.kind == ObjectSpec::Kind::kCylinder ? common::Shape::kCylinder
                                                         : common::Shape::kSphere;
  p.size = object.size;
  p.position = object.pose.translation();
  const Eigen::Matrix3d r = object.pose.rotation();
  p.yaw = std::atan2(r(1, 0), r(0, 0));
  return p;
}

common::Perception perceive_ground_truth(const EpisodeScene& scene) {
  if (scene.target < 0 || scene.target >= static_cast<int>(scene.objects.size())) {
    throw Error("ground-truth perception: target index " + std::to_string(scene.target) +
                " is not among the " + std::to_string(scene.objects.size()) + " objects");
  }
  common::Perception p;
  p.found = true;
  p.confidence = 1.0;
  p.source = "ground truth (episode scene)";
  p.target = perceived_object(scene.objects[scene.target]);
  p.grasp_point = scene.grasp_point;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    if (static_cast<int>(i) != scene.target)
      p.neighbours.push_back(perceived_object(scene.objects[i]));
  }
  return p;
}

GraspYaw clear_grasp_yaw(const common::Perception& perceived, const Eigen::Vector3d& tool,
                         double current, const std::vector<FingerFootprint>& fingers,
                         double enough) {
  const common::PerceivedObject& target = perceived.target;
  const double nearest = grasp_yaw(target, current);
  if (enough <= 0.0) return {nearest, finger_clearance(perceived, tool, nearest, fingers)};
  // The candidates: the grasp yaws within 90 degrees of the current one.
  const double period = grasp_period(target);
  const double step = period > 0.0 ? period : M_PI / 24.0;  // round: tried every 7.5 degrees
  std::vector<double> candidates;
  for (int k = -static_cast<int>(std::ceil(M_PI / step)); k * step <= M_PI; ++k) {
    const double yaw = nearest + k * step;
    if (std::abs(yaw - current) <= 0.5 * M_PI + 1e-9) candidates.push_back(yaw);
  }
  GraspYaw best{nearest, -std::numeric_limits<double>::infinity()};
  double best_score = -std::numeric_limits<double>::infinity();
  for (double yaw : candidates) {
    const double c = finger_clearance(perceived, tool, yaw, fingers);
    const double score = std::min(c, enough);
    const bool better = score > best_score + 1e-9 ||
                        (score > best_score - 1e-9 &&
                         std::abs(yaw - current) < std::abs(best.yaw - current) - 1e-9);
    if (better) {
      best = {yaw, c};
      best_score = score;
    }
  }
  return best;
}

}  // namespace cmpflow::baxter
