#include "cmpflow/baxter/reach.hpp"

namespace cmpflow::baxter {

IkOptions TopDownReach::default_options() {
  IkOptions o;
  o.max_attempts = 30;
  return o;
}

TopDownReach::TopDownReach(ArmChain chain, IkOptions options)
    : ik_(std::move(chain), std::move(options)) {}

IkResult TopDownReach::solve(const Eigen::Vector3d& p, const JointVector& seed) const {
  return ik_.solve_axis(p, -Eigen::Vector3d::UnitZ(), seed);
}

bool TopDownReach::reachable(const Eigen::Vector3d& p, double lift) const {
  const IkResult at = solve(p);
  if (!at.ok) return false;
  if (lift <= 0.0) return true;
  return solve(p + lift * Eigen::Vector3d::UnitZ(), at.q).ok;
}

bool reachable_top_down(const Eigen::Vector3d& p, double lift) {
  static const TopDownReach reach(ArmChain::from_model(RobotModel::from_file(default_urdf_path())));
  return reach.reachable(p, lift);
}

}  // namespace cmpflow::baxter
