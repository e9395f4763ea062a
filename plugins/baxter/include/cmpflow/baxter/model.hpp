// The robot description as cmpflow uses it: links (inertials, collision shapes) and joints (origin,
// axis, limits, velocity, effort, damping), parsed from a URDF with urdfdom and checked for the
// mistakes that would otherwise surface as a diverging simulation or an IK that never converges.
// Kept as plain Eigen values so that kinematics, IK and the Bullet world read the same numbers.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cmpflow::baxter {

// The URDF shipped with the plugin (plugins/baxter/urdf/baxter.urdf, installed as
// share/cmpflow/urdf/baxter.urdf and found there through cmpflow/data_dir.hpp, so a moved install
// finds it; $CMPFLOW_DATA_DIR overrides). Nodes take a `urdf` param that overrides it.
std::string default_urdf_path();

struct Inertial {
  double mass = 0.0;                                         // kg, > 0
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // COM frame in the link frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about the COM, in the COM frame (kg m^2)
};

// A collision primitive. URDF cylinders run along their frame's z axis.
struct Shape {
  enum class Kind { kBox, kCylinder, kSphere };
  Kind kind = Kind::kSphere;
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();        // full extents (kBox)
  double radius = 0.0;                                       // kCylinder, kSphere
  double length = 0.0;                                       // kCylinder
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // in the link frame
};

struct Link {
  std::string name;
  std::optional<Inertial> inertial;
  std::vector<Shape> collisions;
  int parent_joint = -1;          // index into RobotModel::joints(), -1 for the root
  std::vector<int> child_joints;  // indices into RobotModel::joints()
};

struct Joint {
  enum class Type { kFixed, kRevolute, kPrismatic };
  std::string name;
  Type type = Type::kFixed;
  std::string parent;  // link names
  std::string child;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // child frame in the parent frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();           // unit, in the child frame
  double lower = 0.0;                                        // rad or m
  double upper = 0.0;
  double effort = 0.0;    // N m or N
  double velocity = 0.0;  // rad/s or m/s
  double damping = 0.0;   // N m s/rad
  double friction = 0.0;
  bool movable() const { return type != Type::kFixed; }
};

// A parsed, checked robot. Throws cmpflow::Error naming the file, the element and the fix for: XML
// urdfdom rejects (e.g. a joint naming a link that does not exist), a movable joint without limits
// or with lower >= upper, non-positive velocity or effort, a zero axis, a non-positive mass, an
// inertia that is not positive semi-definite or breaks the triangle inequality, a zero-size
// collision shape.
class RobotModel {
 public:
  static RobotModel from_file(const std::string& path);
  // `source` names the text in error messages (a file name, or "<string>").
  static RobotModel from_string(const std::string& xml, const std::string& source = "<string>");

  const std::string& name() const { return name_; }
  const std::string& source() const { return source_; }
  const std::string& root() const { return root_; }
  const std::vector<Link>& links() const { return links_; }
  const std::vector<Joint>& joints() const { return joints_; }

  // Index of a link / joint by name, or -1.
  int find_link(std::string_view name) const;
  int find_joint(std::string_view name) const;
  // Throw cmpflow::Error listing the known names when absent.
  const Link& link(std::string_view name) const;
  const Joint& joint(std::string_view name) const;

  // The joints from `ancestor` down to `descendant`, in order (empty when they are the same link).
  // Throws when either link is missing or `ancestor` is not above `descendant`.
  std::vector<int> joint_path(std::string_view ancestor, std::string_view descendant) const;

 private:
  std::string name_;
  std::string source_;
  std::string root_;
  std::vector<Link> links_;
  std::vector<Joint> joints_;
};

}  // namespace cmpflow::baxter
