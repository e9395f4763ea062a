// The Bullet world of an episode: Baxter as a btMultiBody built from the plugin's RobotModel (no
// pybullet: Debian's Bullet 3.24 has no URDF importer), a static table, and objects as rigid
// bodies. The construction follows Bullet's own ConvertURDF2BulletInternal: links joined by fixed
// joints are merged (the 1e-4 kg dummy links would otherwise make the system ill-conditioned), each
// inertia is diagonalised into a principal frame, every link gets a collider (Bullet silently drops
// limits and motors on links without one, bullet3 #4324), joint limits and velocity-clamped motors
// on every movable joint (pybullet's position control), and the URDF joint damping applied as a
// torque each step (Bullet ignores btMultibodyLink::m_jointDamping). The world frame is Baxter's
// base frame, gravity along -z, one fixed step per call (240 Hz by default).
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "cmpflow/baxter/kinematics.hpp"
#include "cmpflow/baxter/model.hpp"

namespace cmpflow::baxter {

struct WorldOptions {
  double dt = 1.0 / 240.0;        // s, fixed step
  int solver_iterations = 25;     // Bullet solver iterations per step
  double solver_residual = 1e-7;  // pybullet's default early stop of the solver iterations
  double gravity = 9.81;          // m/s^2 along -z
  double position_gain = 0.3;     // motor kp: fraction of the position error corrected per step
  double velocity_gain = 1.0;     // motor kd
  double robot_friction = 0.8;    // the arm's colliders
  double finger_friction = 1.5;   // the fingers' pads
  std::string left_finger = "left_gripper_l_finger_joint";
  std::string right_finger = "left_gripper_r_finger_joint";
};

// An object on the table. Box: size = extents along its x, y, z. Cylinder: (diameter, diameter,
// height), axis along its z. Sphere: (diameter, diameter, diameter).
struct ObjectSpec {
  enum class Kind { kBox, kCylinder, kSphere };
  Kind kind = Kind::kBox;
  Eigen::Vector3d size = Eigen::Vector3d::Constant(0.05);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // centre of the solid
  double mass = 0.1;                                       // kg, > 0
  double friction = 0.8;
};

// A touch between two bodies in the last step (closest distance below 1 mm).
struct Contact {
  static constexpr int kNone = -2;
  static constexpr int kTable = -1;
  std::string robot_link;  // the robot's URDF link (the collision shape's own link), or empty
  int object = kNone;      // object id, kTable, or kNone when the robot touches nothing else
  int other = kNone;       // for object-object and object-table contacts: the second body
  double distance = 0.0;   // m, negative when penetrating
};

class World {
 public:
  explicit World(const RobotModel& model, WorldOptions options = {});
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // The executing arm (the 7 joints of ArmChain::from_model(model)).
  const ArmChain& arm() const;
  JointVector arm_positions() const;
  JointVector arm_velocities() const;
  // Teleports the arm (zero velocity) and holds it there; gripper kept as it is.
  void reset_arm(const JointVector& q);
  // Motor targets, clamped inside the joint limits (a target at a limit is not reached under load).
  void set_arm_targets(const JointVector& q, const JointVector& qd = JointVector::Zero());
  // Each finger's travel from closed, in [0, max_opening()]; the fingers move symmetrically.
  void set_gripper_target(double opening);
  double gripper_opening() const;  // mean of the two fingers' travel
  double max_opening() const;

  // Any URDF link's frame in the world (= base) frame.
  Eigen::Isometry3d link_pose(std::string_view link) const;
  // A force (N, world frame) on a link's centre of mass during the next step only: a push.
  void push(std::string_view link, const Eigen::Vector3d& force);

  // A static table: its top face centred at top_centre, of size (x, y), 4 cm thick.
  void add_table(const Eigen::Vector3d& top_centre, const Eigen::Vector2d& size,
                 double friction = 0.8);
  // Returns the object's id (0, 1, ...).
  int add_object(const ObjectSpec& spec);
  int num_objects() const;
  Eigen::Isometry3d object_pose(int id) const;
  Eigen::Vector3d object_velocity(int id) const;
  // Teleports an object (at rest) — a target moved during an episode.
  void set_object_pose(int id, const Eigen::Isometry3d& pose);

  // Rigidly attaches an object to the gripper at their current relative pose (the grasp, once both
  // fingers touch it); detach() releases it.
  void attach(int id);
  void detach();
  bool attached() const;

  std::vector<Contact> contacts() const;

  void step(int steps = 1);
  double time() const;
  const WorldOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cmpflow::baxter
