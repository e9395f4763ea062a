#include "cmpflow/baxter/model.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <fstream>
#include <mutex>
#include <sstream>

#include "cmpflow/data_dir.hpp"
#include "cmpflow/error.hpp"

namespace cmpflow::baxter {
namespace {

// urdfdom reports why it rejects a file only through console_bridge's log. This handler collects
// the messages of one parse so that they can go into the exception; the mutex serialises parses
// because console_bridge's handler is process-wide.
class CollectingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!text_.empty()) text_ += "; ";
      text_ += text;
    }
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

urdf::ModelInterfaceSharedPtr parse_collecting(const std::string& xml, std::string& messages) {
  static std::mutex mutex;
  std::lock_guard lock(mutex);
  CollectingHandler handler;
  console_bridge::OutputHandler* previous = console_bridge::getOutputHandler();
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    handler.log(e.what(), console_bridge::CONSOLE_BRIDGE_LOG_ERROR, "", 0);
  }
  console_bridge::useOutputHandler(previous);
  messages = handler.text();
  return model;
}

Eigen::Isometry3d to_eigen(const urdf::Pose& pose) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() =
      Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
          .normalized()
          .toRotationMatrix();
  t.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return t;
}

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

template <class Items>
std::string name_list(const Items& items) {
  std::string out;
  for (const auto& item : items) {
    if (!out.empty()) out += ", ";
    out += item.name;
  }
  return out;
}

void check_inertial(const std::string& where, const Inertial& in) {
  if (!(in.mass > 0.0)) {
    throw Error(where + ": mass " + fmt(in.mass) +
                " kg is not positive; give the link a mass > 0 (use 1e-4 for a massless frame)");
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(in.inertia, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d m = eig.eigenvalues();
  const double tol = 1e-9 * std::max(1.0, m.cwiseAbs().maxCoeff());
  if (m.minCoeff() < -tol) {
    throw Error(where + ": inertia is not positive semi-definite (principal moments " + fmt(m(0)) +
                ", " + fmt(m(1)) + ", " + fmt(m(2)) + "); check the signs of ixy, ixz, iyz");
  }
  if (m(0) + m(1) < m(2) - tol || m(0) + m(2) < m(1) - tol || m(1) + m(2) < m(0) - tol) {
    throw Error(where + ": principal moments " + fmt(m(0)) + ", " + fmt(m(1)) + ", " + fmt(m(2)) +
                " break the triangle inequality (no rigid body has them)");
  }
}

}  // namespace

// The plugin's shipped URDF: share/cmpflow/urdf/baxter.urdf of the prefix (or build tree) the
// framework is in, or $CMPFLOW_DATA_DIR's (cmpflow/data_dir.hpp).
std::string default_urdf_path() { return (data_dir() / "urdf" / "baxter.urdf").string(); }

RobotModel RobotModel::from_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw Error("cannot read URDF '" + path +
                "': no such file or not readable (the baxter nodes' `urdf` param sets the path)");
  }
  std::stringstream text;
  text << in.rdbuf();
  return from_string(text.str(), path);
}

namespace {

// A collision element's shape; throws for a mesh or a non-positive size.
Shape collision_shape(const std::string& where, const urdf::Collision& c) {
  Shape shape;
  shape.origin = to_eigen(c.origin);
  switch (c.geometry->type) {
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(*c.geometry);
      shape.kind = Shape::Kind::kBox;
      shape.box_size = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
      if (shape.box_size.minCoeff() <= 0.0) {
        throw Error(where + ": collision box has a non-positive size; give all three > 0");
      }
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& cy = static_cast<const urdf::Cylinder&>(*c.geometry);
      shape.kind = Shape::Kind::kCylinder;
      shape.radius = cy.radius;
      shape.length = cy.length;
      if (cy.radius <= 0.0 || cy.length <= 0.0) {
        throw Error(where + ": collision cylinder needs radius > 0 and length > 0");
      }
      break;
    }
    case urdf::Geometry::SPHERE: {
      const auto& s = static_cast<const urdf::Sphere&>(*c.geometry);
      shape.kind = Shape::Kind::kSphere;
      shape.radius = s.radius;
      if (s.radius <= 0.0) throw Error(where + ": collision sphere needs radius > 0");
      break;
    }
    default:
      throw Error(where + ": collision meshes are not supported; use a box, cylinder or sphere");
  }
  return shape;
}

// A link's name, inertial (checked) and collision shapes.
Link read_link(const std::string& source, const urdf::Link& l) {
  Link link;
  link.name = l.name;
  const std::string where = source + ": link '" + l.name + "'";
  if (l.inertial) {
    Inertial in;
    in.mass = l.inertial->mass;
    in.origin = to_eigen(l.inertial->origin);
    const auto& u = *l.inertial;
    in.inertia << u.ixx, u.ixy, u.ixz, u.ixy, u.iyy, u.iyz, u.ixz, u.iyz, u.izz;
    check_inertial(where, in);
    link.inertial = in;
  }
  for (const auto& c : l.collision_array) {
    if (!c || !c->geometry) continue;
    link.collisions.push_back(collision_shape(where, *c));
  }
  return link;
}

// A joint's kinematics and, when movable, its axis, limits and dynamics (checked).
Joint read_joint(const std::string& source, const urdf::Joint& j) {
  Joint joint;
  joint.name = j.name;
  joint.parent = j.parent_link_name;
  joint.child = j.child_link_name;
  joint.origin = to_eigen(j.parent_to_joint_origin_transform);
  const std::string where = source + ": joint '" + j.name + "'";
  switch (j.type) {
    case urdf::Joint::FIXED:
      joint.type = Joint::Type::kFixed;
      break;
    case urdf::Joint::REVOLUTE:
      joint.type = Joint::Type::kRevolute;
      break;
    case urdf::Joint::PRISMATIC:
      joint.type = Joint::Type::kPrismatic;
      break;
    default:
      throw Error(where + ": only fixed, revolute and prismatic joints are supported");
  }
  if (joint.movable()) {
    const Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
    if (axis.norm() < 1e-9) throw Error(where + ": axis is zero; give a unit axis, e.g. 0 0 1");
    joint.axis = axis.normalized();
    if (!j.limits) throw Error(where + ": a movable joint needs <limit>");
    joint.lower = j.limits->lower;
    joint.upper = j.limits->upper;
    joint.effort = j.limits->effort;
    joint.velocity = j.limits->velocity;
    if (!(joint.lower < joint.upper)) {
      throw Error(where + ": limit lower " + fmt(joint.lower) + " is not below upper " +
                  fmt(joint.upper) + "; swap them or fix the range");
    }
    if (!(joint.velocity > 0.0)) {
      throw Error(where + ": limit velocity " + fmt(joint.velocity) + " is not positive");
    }
    if (!(joint.effort > 0.0)) {
      throw Error(where + ": limit effort " + fmt(joint.effort) + " is not positive");
    }
    if (j.dynamics) {
      joint.damping = j.dynamics->damping;
      joint.friction = j.dynamics->friction;
      if (joint.damping < 0.0 || joint.friction < 0.0) {
        throw Error(where + ": damping and friction must be >= 0");
      }
    }
  }
  return joint;
}

}  // namespace

RobotModel RobotModel::from_string(const std::string& xml, const std::string& source) {
  std::string messages;
  const urdf::ModelInterfaceSharedPtr parsed = parse_collecting(xml, messages);
  if (!parsed) {
    throw Error(source + ": not a valid URDF: " +
                (messages.empty() ? std::string("urdfdom gave no reason") : messages));
  }
  RobotModel model;
  model.name_ = parsed->getName();
  model.source_ = source;
  if (!parsed->getRoot()) throw Error(source + ": URDF has no root link");
  model.root_ = parsed->getRoot()->name;

  // Links in a parent-before-child order (depth first from the root), so that every consumer can
  // walk them in one pass.
  std::vector<urdf::LinkConstSharedPtr> order{parsed->getRoot()};
  for (std::size_t i = 0; i < order.size(); ++i) {
    for (const auto& child : order[i]->child_links) order.push_back(child);
  }
  for (const auto& l : order) model.links_.push_back(read_link(source, *l));

  for (std::size_t li = 0; li < order.size(); ++li) {
    const urdf::JointConstSharedPtr& j = order[li]->parent_joint;
    if (!j) continue;
    const Joint joint = read_joint(source, *j);
    const int index = static_cast<int>(model.joints_.size());
    model.joints_.push_back(joint);
    model.links_[li].parent_joint = index;
    model.links_[model.find_link(joint.parent)].child_joints.push_back(index);
  }
  return model;
}

int RobotModel::find_link(std::string_view name) const {
  for (std::size_t i = 0; i < links_.size(); ++i) {
    if (links_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

int RobotModel::find_joint(std::string_view name) const {
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    if (joints_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

const Link& RobotModel::link(std::string_view name) const {
  const int i = find_link(name);
  if (i < 0) {
    throw Error(source_ + ": no link '" + std::string(name) + "'; links are: " + name_list(links_));
  }
  return links_[i];
}

const Joint& RobotModel::joint(std::string_view name) const {
  const int i = find_joint(name);
  if (i < 0) {
    throw Error(source_ + ": no joint '" + std::string(name) +
                "'; joints are: " + name_list(joints_));
  }
  return joints_[i];
}

std::vector<int> RobotModel::joint_path(std::string_view ancestor,
                                        std::string_view descendant) const {
  link(ancestor);
  int li = find_link(descendant);
  if (li < 0) link(descendant);  // throws with the list
  std::vector<int> path;
  while (links_[li].name != ancestor) {
    const int j = links_[li].parent_joint;
    if (j < 0) {
      throw Error(source_ + ": link '" + std::string(ancestor) + "' is not above link '" +
                  std::string(descendant) + "' in the tree");
    }
    path.push_back(j);
    li = find_link(joints_[j].parent);
  }
  return {path.rbegin(), path.rend()};
}

}  // namespace cmpflow::baxter
