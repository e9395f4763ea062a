#include "cmpflow/baxter/kinematics.hpp"

#include <cmath>

#include "cmpflow/error.hpp"

namespace cmpflow::baxter {
namespace {

// A rotation taking z onto the unit vector `axis` (identity when axis is z already, as on Baxter).
Eigen::Matrix3d align_z_to(const Eigen::Vector3d& axis) {
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix();
}

// R * Rz(q), with the two rotated columns written out.
inline void rotate_z(Eigen::Matrix3d& r, double q) {
  const double c = std::cos(q), s = std::sin(q);
  const Eigen::Vector3d x = r.col(0), y = r.col(1);
  r.col(0) = c * x + s * y;
  r.col(1) = c * y - s * x;
}

}  // namespace

JointVector neutral_pose() {
  JointVector q;
  q << 0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0;
  return q;
}

ArmChain ArmChain::from_model(const RobotModel& model, const std::string& base_link,
                              const std::string& tip_link) {
  const std::vector<int> path = model.joint_path(base_link, tip_link);
  ArmChain chain;
  chain.base_link_ = base_link;
  chain.tip_link_ = tip_link;
  Eigen::Isometry3d pending = Eigen::Isometry3d::Identity();  // fixed transforms since last joint
  int n = 0;
  for (const int ji : path) {
    const Joint& j = model.joints()[ji];
    if (j.type == Joint::Type::kFixed) {
      pending = pending * j.origin;
      continue;
    }
    if (j.type != Joint::Type::kRevolute || n == kArmDof) {
      throw Error(model.source() + ": the chain " + base_link + " -> " + tip_link +
                  " must hold exactly " + std::to_string(kArmDof) +
                  " revolute joints (and fixed ones); joint '" + j.name + "' is " +
                  (j.type == Joint::Type::kRevolute ? "an eighth revolute joint" : "prismatic"));
    }
    const Eigen::Matrix3d align = align_z_to(j.axis);
    Eigen::Isometry3d before = pending * j.origin;
    before.linear() = before.linear() * align;
    chain.before_[n] = before;
    chain.unalign_[n] = align.transpose();
    chain.joint_names_[n] = j.name;
    chain.lower_(n) = j.lower;
    chain.upper_(n) = j.upper;
    chain.velocity_(n) = j.velocity;
    chain.effort_(n) = j.effort;
    chain.damping_(n) = j.damping;
    pending = Eigen::Isometry3d::Identity();
    pending.linear() = align.transpose();
    ++n;
  }
  if (n != kArmDof) {
    throw Error(model.source() + ": the chain " + base_link + " -> " + tip_link + " has " +
                std::to_string(n) + " revolute joints; expected " + std::to_string(kArmDof));
  }
  chain.after_ = pending;
  return chain;
}

bool ArmChain::within_limits(const JointVector& q, double tol) const {
  return ((q - lower_).array() >= -tol).all() && ((upper_ - q).array() >= -tol).all();
}

Eigen::Isometry3d ArmChain::fk(const JointVector& q) const {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < kArmDof; ++i) {
    p += r * before_[i].translation();
    r = r * before_[i].linear();
    rotate_z(r, q(i));
  }
  Eigen::Isometry3d tip;
  tip.translation() = p + r * after_.translation();
  tip.linear() = r * after_.linear();
  tip.makeAffine();
  return tip;
}

void ArmChain::fk_jacobian(const JointVector& q, Eigen::Isometry3d& tip, Jacobian& jacobian) const {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 3, kArmDof> origins, axes;
  for (int i = 0; i < kArmDof; ++i) {
    p += r * before_[i].translation();
    r = r * before_[i].linear();
    rotate_z(r, q(i));
    origins.col(i) = p;
    axes.col(i) = r.col(2);
  }
  tip.translation() = p + r * after_.translation();
  tip.linear() = r * after_.linear();
  tip.makeAffine();
  const Eigen::Vector3d pt = tip.translation();
  for (int i = 0; i < kArmDof; ++i) {
    jacobian.block<3, 1>(0, i) = axes.col(i).cross(pt - origins.col(i));
    jacobian.block<3, 1>(3, i) = axes.col(i);
  }
}

std::array<Eigen::Isometry3d, kArmDof + 1> ArmChain::frames(const JointVector& q) const {
  std::array<Eigen::Isometry3d, kArmDof + 1> out;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < kArmDof; ++i) {
    t = t * before_[i];
    t.linear() = t.linear() * Eigen::AngleAxisd(q(i), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    out[i] = t;
    out[i].linear() = t.linear() * unalign_[i];
  }
  out[kArmDof] = t * after_;
  return out;
}

}  // namespace cmpflow::baxter
