#include "cmpflow/scene/reachability.hpp"

#include <algorithm>
#include <cmath>

namespace cmpflow::scene {

bool reachable_top_down(const Eigen::Vector3d& p, const ReachModel& m) {
  const Eigen::Vector3d wrist(p.x(), p.y(), p.z() + m.wrist_above_grasp);
  // s0 turns s1 around its axis: put s1 as close to the wrist's direction as the limits allow.
  const Eigen::Vector2d d = wrist.head<2>() - m.s0_axis;
  const double heading = std::atan2(d.y(), d.x());
  double rel = std::remainder(heading - m.mount_yaw, 2.0 * M_PI);
  rel = std::clamp(rel, -m.s0_limit, m.s0_limit);
  const double a = m.mount_yaw + rel;
  const Eigen::Vector3d s1(m.s0_axis.x() + m.shoulder_offset * std::cos(a),
                           m.s0_axis.y() + m.shoulder_offset * std::sin(a), m.s1_height);
  const double r = (wrist - s1).norm();
  return r >= m.min_reach && r <= m.max_fraction * m.chain;
}

bool reachable_top_down(const Eigen::Vector3d& p, const ReachModel& model,
                        const common::ReachMap* map) {
  return map != nullptr ? map->reachable_at(p) : reachable_top_down(p, model);
}

}  // namespace cmpflow::scene
