#include "cmpflow/scene/footprint.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

namespace cmpflow::scene {
namespace {

Eigen::Vector2d to_local(const Footprint& f, const Eigen::Vector2d& p) {
  const double c = std::cos(f.yaw), s = std::sin(f.yaw);
  const Eigen::Vector2d d = p - f.centre;
  return {c * d.x() + s * d.y(), -s * d.x() + c * d.y()};
}

double point_segment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

double point_rect(const Eigen::Vector2d& q, const Eigen::Vector2d& half) {
  const double dx = std::max(std::abs(q.x()) - half.x(), 0.0);
  const double dy = std::max(std::abs(q.y()) - half.y(), 0.0);
  return std::hypot(dx, dy);
}

// Does the local-frame segment a-b cross the rectangle [-h, h]? (Liang-Barsky clipping.)
bool segment_hits_rect(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                       const Eigen::Vector2d& h) {
  double t0 = 0.0, t1 = 1.0;
  const Eigen::Vector2d d = b - a;
  for (int k = 0; k < 2; ++k) {
    const double p[2] = {-d[k], d[k]};
    const double q[2] = {a[k] + h[k], h[k] - a[k]};
    for (int j = 0; j < 2; ++j) {
      if (p[j] == 0.0) {
        if (q[j] < 0.0) return false;
      } else {
        const double t = q[j] / p[j];
        if (p[j] < 0.0) {
          t0 = std::max(t0, t);
        } else {
          t1 = std::min(t1, t);
        }
      }
    }
  }
  return t0 <= t1;
}

std::array<Eigen::Vector2d, 4> corners(const Footprint& f) {
  const double c = std::cos(f.yaw), s = std::sin(f.yaw);
  const Eigen::Vector2d ex(c * f.half.x(), s * f.half.x()), ey(-s * f.half.y(), c * f.half.y());
  return {f.centre + ex + ey, f.centre - ex + ey, f.centre - ex - ey, f.centre + ex - ey};
}

}  // namespace

Footprint Footprint::of(const common::SceneObject& o) {
  Footprint f;
  f.centre = o.position.head<2>();
  f.yaw = o.yaw;
  if (o.shape == common::Shape::kBox) {
    f.half = 0.5 * o.size.head<2>();
  } else {
    f.round = true;
    f.radius = 0.5 * o.size.x();
  }
  return f;
}

double distance(const Footprint& f, const Eigen::Vector2d& p) {
  if (f.round) return std::max((p - f.centre).norm() - f.radius, 0.0);
  return point_rect(to_local(f, p), f.half);
}

double distance(const Footprint& f, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  if (f.round) return std::max(point_segment(f.centre, a, b) - f.radius, 0.0);
  const Eigen::Vector2d la = to_local(f, a), lb = to_local(f, b);
  if (segment_hits_rect(la, lb, f.half)) return 0.0;
  double d = std::min(point_rect(la, f.half), point_rect(lb, f.half));
  for (const auto& c : corners(f)) d = std::min(d, point_segment(c, a, b));
  return d;
}

double distance(const Footprint& f, const Footprint& g) {
  if (f.round && g.round) return std::max((f.centre - g.centre).norm() - f.radius - g.radius, 0.0);
  if (f.round) return std::max(distance(g, f.centre) - f.radius, 0.0);
  if (g.round) return std::max(distance(f, g.centre) - g.radius, 0.0);
  // Two rectangles: 0 if an edge of one crosses the other or one contains the other; otherwise
  // the distance is reached between an edge of one and a corner of the other.
  const auto cf = corners(f), cg = corners(g);
  double d = 1e300;
  for (int i = 0; i < 4; ++i) {
    d = std::min(d, distance(g, cf[i], cf[(i + 1) % 4]));
    d = std::min(d, distance(f, cg[i], cg[(i + 1) % 4]));
  }
  return d;
}

}  // namespace cmpflow::scene
