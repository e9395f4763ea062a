#include "cmpflow/baxter/world.hpp"

#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyFixedConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <Eigen/Eigenvalues>
#include <map>

#include "cmpflow/error.hpp"

namespace cmpflow::baxter {
namespace {

btVector3 bt(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d eig(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

btTransform bt(const Eigen::Isometry3d& t) {
  const Eigen::Matrix3d& r = t.linear();
  return btTransform(
      btMatrix3x3(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)),
      bt(Eigen::Vector3d(t.translation())));
}

Eigen::Isometry3d eig(const btTransform& t) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  const btMatrix3x3& b = t.getBasis();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out.linear()(i, j) = b[i][j];
  }
  out.translation() = eig(t.getOrigin());
  return out;
}

// One multibody link: a movable joint's child link plus every link hanging below it through fixed
// joints (the base group holds the root and its fixed descendants).
struct Group {
  int joint = -1;   // the movable joint into this group (RobotModel index), -1 for the base
  int parent = -1;  // parent group index, -1 for the base
  std::string name;
  Eigen::Isometry3d parent_to_joint = Eigen::Isometry3d::Identity();  // parent group frame
  std::vector<std::pair<int, Eigen::Isometry3d>> members;  // link index, pose in the group frame
  double mass = 0.0;
  Eigen::Isometry3d inertial = Eigen::Isometry3d::Identity();  // principal frame in group frame
  Eigen::Vector3d inertia = Eigen::Vector3d::Zero();           // principal moments
};

// Mass, centre of mass and inertia of the merged links, diagonalised (Bullet takes a diagonal
// inertia in a principal frame; Baxter's off-diagonal terms are too large to drop).
void combine_inertia(const RobotModel& model, Group& g) {
  double m = 0.0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& [li, t] : g.members) {
    const auto& in = model.links()[li].inertial;
    if (!in) continue;
    m += in->mass;
    c += in->mass * (t * in->origin).translation();
  }
  if (m <= 0.0) {  // no inertial anywhere in the group: a tiny, isotropic body at the origin
    g.mass = 1e-4;
    g.inertia = Eigen::Vector3d::Constant(1e-8);
    return;
  }
  c /= m;
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  for (const auto& [li, t] : g.members) {
    const auto& in = model.links()[li].inertial;
    if (!in) continue;
    const Eigen::Isometry3d f = t * in->origin;
    const Eigen::Matrix3d r = f.linear();
    const Eigen::Vector3d d = f.translation() - c;
    inertia += r * in->inertia * r.transpose() +
               in->mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig_solver(inertia);
  Eigen::Matrix3d axes = eig_solver.eigenvectors();
  if (axes.determinant() < 0.0) axes.col(2) = -axes.col(2);
  g.mass = m;
  g.inertial = Eigen::Isometry3d::Identity();
  g.inertial.linear() = axes;
  g.inertial.translation() = c;
  g.inertia = eig_solver.eigenvalues().cwiseMax(1e-8);
}

}  // namespace

struct World::Impl {
  WorldOptions options;
  ArmChain arm;
  std::vector<Group> groups;
  std::map<std::string, std::pair<int, Eigen::Isometry3d>, std::less<>> link_index;  // -> group
  std::vector<std::vector<std::string>> shape_links;  // per group: URDF link of each child shape
  std::array<int, kArmDof> arm_mb{};                  // multibody link of each arm joint
  int left_finger_mb = -1, right_finger_mb = -1, gripper_mb = -1;
  double finger_travel = 0.0;
  std::vector<double> damping;  // per multibody link
  double time = 0.0;

  std::unique_ptr<btDefaultCollisionConfiguration> config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;
  std::unique_ptr<btMultiBody> body;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints;
  std::vector<btMultiBodyJointMotor*> motors;  // per multibody link, owned by `constraints`
  std::vector<std::unique_ptr<btRigidBody>> objects;
  std::unique_ptr<btRigidBody> table;
  std::unique_ptr<btMultiBodyFixedConstraint> grasp;
  std::vector<std::pair<int, btVector3>> pushes;

  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_v;

  Impl(const RobotModel& model, WorldOptions opts)
      : options(std::move(opts)), arm(ArmChain::from_model(model)) {
    build_groups(model);
    create_world();
    create_body(model);
  }

  ~Impl() {
    if (grasp) world->removeMultiBodyConstraint(grasp.get());
    for (auto& c : constraints) world->removeMultiBodyConstraint(c.get());
    for (auto& o : objects) world->removeRigidBody(o.get());
    if (table) world->removeRigidBody(table.get());
    for (auto& c : colliders) world->removeCollisionObject(c.get());
    if (body) world->removeMultiBody(body.get());
  }

  void build_groups(const RobotModel& model) {
    const int root = model.find_link(model.root());
    groups.push_back(Group{});
    groups[0].name = model.root();
    // Depth-first over the tree; a fixed joint extends the current group, a movable one starts
    // a new group (parents always before children).
    struct Item {
      int link, group;
      Eigen::Isometry3d in_group;
    };
    std::vector<Item> stack{{root, 0, Eigen::Isometry3d::Identity()}};
    while (!stack.empty()) {
      const Item item = stack.back();
      stack.pop_back();
      groups[item.group].members.emplace_back(item.link, item.in_group);
      link_index[model.links()[item.link].name] = {item.group, item.in_group};
      const auto& children = model.links()[item.link].child_joints;
      for (auto it = children.rbegin(); it != children.rend(); ++it) {
        const Joint& j = model.joints()[*it];
        const int child = model.find_link(j.child);
        if (!j.movable()) {
          stack.push_back({child, item.group, item.in_group * j.origin});
        } else {
          Group g;
          g.joint = *it;
          g.parent = item.group;
          g.name = j.child;
          g.parent_to_joint = item.in_group * j.origin;
          groups.push_back(std::move(g));
          stack.push_back(
              {child, static_cast<int>(groups.size()) - 1, Eigen::Isometry3d::Identity()});
        }
      }
    }
    for (Group& g : groups) combine_inertia(model, g);
  }

  void create_world() {
    config = std::make_unique<btDefaultCollisionConfiguration>();
    dispatcher = std::make_unique<btCollisionDispatcher>(config.get());
    broadphase = std::make_unique<btDbvtBroadphase>();
    solver = std::make_unique<btMultiBodyConstraintSolver>();
    world = std::make_unique<btMultiBodyDynamicsWorld>(dispatcher.get(), broadphase.get(),
                                                       solver.get(), config.get());
    world->setGravity(btVector3(0, 0, -options.gravity));
    world->getSolverInfo().m_numIterations = options.solver_iterations;
    // pybullet's solverResidualThreshold: stop iterating once the rows have converged.
    world->getSolverInfo().m_leastSquaresResidualThreshold = options.solver_residual;
  }

  btCompoundShape* make_compound(const RobotModel& model, int gi) {
    const Group& g = groups[gi];
    auto compound = std::make_unique<btCompoundShape>();
    std::vector<std::string> names;
    const Eigen::Isometry3d com_inv = g.inertial.inverse();
    for (const auto& [li, t] : g.members) {
      for (const Shape& s : model.links()[li].collisions) {
        std::unique_ptr<btCollisionShape> shape;
        switch (s.kind) {
          case Shape::Kind::kBox:
            shape = std::make_unique<btBoxShape>(bt(Eigen::Vector3d(0.5 * s.box_size)));
            break;
          case Shape::Kind::kCylinder:  // URDF cylinders run along z
            shape =
                std::make_unique<btCylinderShapeZ>(btVector3(s.radius, s.radius, 0.5 * s.length));
            break;
          case Shape::Kind::kSphere:
            shape = std::make_unique<btSphereShape>(s.radius);
            break;
        }
        compound->addChildShape(bt(Eigen::Isometry3d(com_inv * t * s.origin)), shape.get());
        names.push_back(model.links()[li].name);
        shapes.push_back(std::move(shape));
      }
    }
    if (compound->getNumChildShapes() == 0) {
      // Every link needs a collider or its limit and motor are never solved (bullet3 #4324).
      auto sphere = std::make_unique<btSphereShape>(0.005);
      compound->addChildShape(btTransform::getIdentity(), sphere.get());
      names.push_back(g.name);
      shapes.push_back(std::move(sphere));
    }
    shape_links.push_back(std::move(names));
    btCompoundShape* raw = compound.get();
    shapes.push_back(std::move(compound));
    return raw;
  }

  void create_body(const RobotModel& model) {
    const int n = static_cast<int>(groups.size()) - 1;
    body = std::make_unique<btMultiBody>(n, 0.0, btVector3(0, 0, 0), /*fixedBase=*/true,
                                         /*canSleep=*/false);
    damping.assign(n, 0.0);
    motors.assign(n, nullptr);
    for (int gi = 1; gi <= n; ++gi) {
      const Group& g = groups[gi];
      const Joint& j = model.joints()[g.joint];
      const int i = gi - 1;
      const btTransform offset_a =
          bt(Eigen::Isometry3d(groups[g.parent].inertial.inverse() * g.parent_to_joint));
      const btTransform offset_b = bt(Eigen::Isometry3d(g.inertial.inverse()));
      const btQuaternion parent_to_this = offset_b.getRotation() * offset_a.inverse().getRotation();
      const btVector3 axis = quatRotate(offset_b.getRotation(), bt(j.axis));
      if (j.type == Joint::Type::kRevolute) {
        body->setupRevolute(i, g.mass, bt(g.inertia), g.parent - 1, parent_to_this, axis,
                            offset_a.getOrigin(), -offset_b.getOrigin(), true);
      } else {
        body->setupPrismatic(i, g.mass, bt(g.inertia), g.parent - 1, parent_to_this, axis,
                             offset_a.getOrigin(), -offset_b.getOrigin(), true);
      }
      damping[i] = j.damping;
    }
    body->finalizeMultiDof();
    body->setBaseWorldTransform(bt(groups[0].inertial));
    body->setLinearDamping(0.0);
    body->setAngularDamping(0.0);
    body->setHasSelfCollision(false);
    world->addMultiBody(body.get());
    add_colliders(model, n);
    add_limits_and_motors(model, n);
    find_joints(model, n);
    sync();
  }

  // One collider per group, the base's static.
  void add_colliders(const RobotModel& model, int n) {
    for (int gi = 0; gi <= n; ++gi) {
      auto collider = std::make_unique<btMultiBodyLinkCollider>(body.get(), gi - 1);
      collider->setCollisionShape(make_compound(model, gi));
      const bool finger = gi > 0 && (model.joints()[groups[gi].joint].name == options.left_finger ||
                                     model.joints()[groups[gi].joint].name == options.right_finger);
      collider->setFriction(finger ? options.finger_friction : options.robot_friction);
      if (gi == 0) {
        world->addCollisionObject(collider.get(), btBroadphaseProxy::StaticFilter,
                                  btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter);
        body->setBaseCollider(collider.get());
      } else {
        world->addCollisionObject(collider.get(), btBroadphaseProxy::DefaultFilter,
                                  btBroadphaseProxy::AllFilter);
        body->getLink(gi - 1).m_collider = collider.get();
      }
      colliders.push_back(std::move(collider));
    }
  }

  // Limits and motors, created once all links exist (bullet3 #401).
  void add_limits_and_motors(const RobotModel& model, int n) {
    const double dt = options.dt;
    for (int gi = 1; gi <= n; ++gi) {
      const Joint& j = model.joints()[groups[gi].joint];
      const int i = gi - 1;
      constraints.push_back(
          std::make_unique<btMultiBodyJointLimitConstraint>(body.get(), i, j.lower, j.upper));
      auto motor = std::make_unique<btMultiBodyJointMotor>(body.get(), i, 0, 0.0, j.effort * dt);
      motor->setPositionTarget(0.0, options.position_gain);
      motor->setVelocityTarget(0.0, options.velocity_gain);
      motor->setMaxAppliedImpulse(j.effort * dt);
      motor->setRhsClamp(j.velocity);
      motors[i] = motor.get();
      constraints.push_back(std::move(motor));
    }
    for (auto& c : constraints) {
      c->finalizeMultiDof();
      world->addMultiBodyConstraint(c.get());
    }
  }

  // Joint indices of the arm and the fingers.
  void find_joints(const RobotModel& model, int n) {
    auto mb_of_joint = [&](const std::string& name) {
      for (int gi = 1; gi <= n; ++gi) {
        if (model.joints()[groups[gi].joint].name == name) return gi - 1;
      }
      throw Error(model.source() + ": the world needs joint '" + name +
                  "', which is not movable "
                  "or not in the model");
    };
    for (int k = 0; k < kArmDof; ++k) arm_mb[k] = mb_of_joint(arm.joint_names()[k]);
    left_finger_mb = mb_of_joint(options.left_finger);
    right_finger_mb = mb_of_joint(options.right_finger);
    const Joint& lf = model.joint(options.left_finger);
    finger_travel = lf.upper - lf.lower;
    // The grasp attaches objects to the group that carries the fingers (the wrist, hand and
    // gripper base merged).
    gripper_mb = link_index.at(lf.parent).first - 1;
  }

  void sync() {
    body->forwardKinematics(scratch_q, scratch_v);
    body->updateCollisionObjectWorldTransforms(scratch_q, scratch_v);
  }

  // World pose of a group's frame.
  Eigen::Isometry3d group_pose(int gi) const {
    const btTransform com =
        gi == 0 ? body->getBaseWorldTransform() : body->getLink(gi - 1).m_cachedWorldTransform;
    return eig(com) * groups[gi].inertial.inverse();
  }

  int object_of(const btCollisionObject* o) const {
    if (o == table.get()) return Contact::kTable;
    for (std::size_t k = 0; k < objects.size(); ++k) {
      if (o == objects[k].get()) return static_cast<int>(k);
    }
    return Contact::kNone;
  }
};

World::World(const RobotModel& model, WorldOptions options)
    : impl_(std::make_unique<Impl>(model, std::move(options))) {}
World::~World() = default;

const ArmChain& World::arm() const { return impl_->arm; }

JointVector World::arm_positions() const {
  JointVector q;
  for (int k = 0; k < kArmDof; ++k) q(k) = impl_->body->getJointPos(impl_->arm_mb[k]);
  return q;
}

JointVector World::arm_velocities() const {
  JointVector v;
  for (int k = 0; k < kArmDof; ++k) v(k) = impl_->body->getJointVel(impl_->arm_mb[k]);
  return v;
}

void World::reset_arm(const JointVector& q) {
  const JointVector c = impl_->arm.clamp(q);
  for (int k = 0; k < kArmDof; ++k) {
    impl_->body->setJointPos(impl_->arm_mb[k], c(k));
    impl_->body->setJointVel(impl_->arm_mb[k], 0.0);
  }
  set_arm_targets(c);
  impl_->sync();
}

void World::set_arm_targets(const JointVector& q, const JointVector& qd) {
  const JointVector c = impl_->arm.clamp(q);
  for (int k = 0; k < kArmDof; ++k) {
    btMultiBodyJointMotor* m = impl_->motors[impl_->arm_mb[k]];
    m->setPositionTarget(c(k), impl_->options.position_gain);
    m->setVelocityTarget(qd(k), impl_->options.velocity_gain);
  }
}

void World::set_gripper_target(double opening) {
  const double o = std::clamp(opening, 0.0, impl_->finger_travel);
  impl_->motors[impl_->left_finger_mb]->setPositionTarget(o, impl_->options.position_gain);
  impl_->motors[impl_->right_finger_mb]->setPositionTarget(-o, impl_->options.position_gain);
}

double World::gripper_opening() const {
  return 0.5 * (impl_->body->getJointPos(impl_->left_finger_mb) -
                impl_->body->getJointPos(impl_->right_finger_mb));
}

double World::max_opening() const { return impl_->finger_travel; }

Eigen::Isometry3d World::link_pose(std::string_view link) const {
  const auto it = impl_->link_index.find(link);
  if (it == impl_->link_index.end()) throw Error("world: no link '" + std::string(link) + "'");
  return impl_->group_pose(it->second.first) * it->second.second;
}

void World::push(std::string_view link, const Eigen::Vector3d& force) {
  const auto it = impl_->link_index.find(link);
  if (it == impl_->link_index.end()) throw Error("world: no link '" + std::string(link) + "'");
  impl_->pushes.emplace_back(it->second.first - 1, bt(force));
}

void World::add_table(const Eigen::Vector3d& top_centre, const Eigen::Vector2d& size,
                      double friction) {
  if (impl_->table) throw Error("world: the table is already there");
  const double thickness = 0.04;
  auto shape =
      std::make_unique<btBoxShape>(btVector3(0.5 * size.x(), 0.5 * size.y(), 0.5 * thickness));
  btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, shape.get());
  info.m_startWorldTransform.setIdentity();
  info.m_startWorldTransform.setOrigin(
      bt(Eigen::Vector3d(top_centre - Eigen::Vector3d(0, 0, 0.5 * thickness))));
  info.m_friction = friction;
  impl_->table = std::make_unique<btRigidBody>(info);
  impl_->world->addRigidBody(impl_->table.get());
  impl_->shapes.push_back(std::move(shape));
}

int World::add_object(const ObjectSpec& spec) {
  if (!(spec.mass > 0.0) || !(spec.size.minCoeff() > 0.0)) {
    throw Error("world: an object needs mass > 0 and a positive size");
  }
  std::unique_ptr<btCollisionShape> shape;
  switch (spec.kind) {
    case ObjectSpec::Kind::kBox:
      shape = std::make_unique<btBoxShape>(bt(Eigen::Vector3d(0.5 * spec.size)));
      break;
    case ObjectSpec::Kind::kCylinder:
      shape = std::make_unique<btCylinderShapeZ>(
          btVector3(0.5 * spec.size.x(), 0.5 * spec.size.x(), 0.5 * spec.size.z()));
      break;
    case ObjectSpec::Kind::kSphere:
      shape = std::make_unique<btSphereShape>(0.5 * spec.size.x());
      break;
  }
  btVector3 inertia(0, 0, 0);
  shape->calculateLocalInertia(spec.mass, inertia);
  btRigidBody::btRigidBodyConstructionInfo info(spec.mass, nullptr, shape.get(), inertia);
  info.m_startWorldTransform = bt(spec.pose);
  info.m_friction = spec.friction;
  auto rb = std::make_unique<btRigidBody>(info);
  // Objects at rest fall asleep (Bullet's islands) and cost nothing until the arm wakes them.
  rb->setDeactivationTime(0.5);
  impl_->world->addRigidBody(rb.get());
  impl_->objects.push_back(std::move(rb));
  impl_->shapes.push_back(std::move(shape));
  return static_cast<int>(impl_->objects.size()) - 1;
}

int World::num_objects() const { return static_cast<int>(impl_->objects.size()); }

Eigen::Isometry3d World::object_pose(int id) const {
  return eig(impl_->objects.at(id)->getWorldTransform());
}

Eigen::Vector3d World::object_velocity(int id) const {
  return eig(impl_->objects.at(id)->getLinearVelocity());
}

void World::set_object_pose(int id, const Eigen::Isometry3d& pose) {
  btRigidBody* rb = impl_->objects.at(id).get();
  rb->setWorldTransform(bt(pose));
  rb->setLinearVelocity(btVector3(0, 0, 0));
  rb->setAngularVelocity(btVector3(0, 0, 0));
  rb->activate(true);
}

void World::attach(int id) {
  detach();
  btRigidBody* rb = impl_->objects.at(id).get();
  const int link = impl_->gripper_mb;
  const btTransform a = impl_->body->getLink(link).m_cachedWorldTransform;
  const btTransform rel = a.inverse() * rb->getWorldTransform();
  impl_->grasp = std::make_unique<btMultiBodyFixedConstraint>(
      impl_->body.get(), link, rb, rel.getOrigin(), btVector3(0, 0, 0), rel.getBasis(),
      btMatrix3x3::getIdentity());
  impl_->grasp->setMaxAppliedImpulse(50.0 * impl_->options.dt * 10.0);
  impl_->grasp->finalizeMultiDof();
  impl_->world->addMultiBodyConstraint(impl_->grasp.get());
}

void World::detach() {
  if (!impl_->grasp) return;
  impl_->world->removeMultiBodyConstraint(impl_->grasp.get());
  impl_->grasp.reset();
}

bool World::attached() const { return impl_->grasp != nullptr; }

std::vector<Contact> World::contacts() const {
  std::vector<Contact> out;
  btDispatcher* d = impl_->world->getDispatcher();
  for (int m = 0; m < d->getNumManifolds(); ++m) {
    const btPersistentManifold* pm = d->getManifoldByIndexInternal(m);
    for (int k = 0; k < pm->getNumContacts(); ++k) {
      const btManifoldPoint& pt = pm->getContactPoint(k);
      if (pt.getDistance() > 1e-3) continue;
      Contact c;
      c.distance = pt.getDistance();
      const btCollisionObject* bodies[2] = {pm->getBody0(), pm->getBody1()};
      const int child[2] = {pt.m_index0, pt.m_index1};
      std::vector<int> others;
      for (int s = 0; s < 2; ++s) {
        if (const auto* col = btMultiBodyLinkCollider::upcast(bodies[s])) {
          const auto& names = impl_->shape_links[col->m_link + 1];
          c.robot_link = names[std::clamp(child[s], 0, static_cast<int>(names.size()) - 1)];
        } else {
          others.push_back(impl_->object_of(bodies[s]));
        }
      }
      if (!others.empty()) c.object = others[0];
      if (others.size() > 1) c.other = others[1];
      out.push_back(std::move(c));
      break;  // one entry per touching pair
    }
  }
  return out;
}

void World::step(int steps) {
  for (int s = 0; s < steps; ++s) {
    btMultiBody* b = impl_->body.get();
    for (int i = 0; i < b->getNumLinks(); ++i) {
      b->addJointTorque(i, -impl_->damping[i] * b->getJointVel(i));
    }
    for (const auto& [link, force] : impl_->pushes) {
      if (link >= 0) b->addLinkForce(link, force);
    }
    impl_->pushes.clear();
    impl_->world->stepSimulation(impl_->options.dt, 0, impl_->options.dt);
    impl_->time += impl_->options.dt;
  }
}

double World::time() const { return impl_->time; }
const WorldOptions& World::options() const { return impl_->options; }

}  // namespace cmpflow::baxter
