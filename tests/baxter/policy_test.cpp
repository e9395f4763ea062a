// Closed-loop execution of a goal-directed primitive (the force-space system) against the
// position-space tracker, both pushed sideways mid-approach. The policy here is a test double with
// the DMP's transformation system (K = 64, B = 24 in phase time, no forcing term): what matters is
// that it takes the measured state and converges to its goal from wherever the push left it.
#include <gtest/gtest.h>

#include "cmpflow/baxter/execute.hpp"
#include "cmpflow/baxter/grasp_geometry.hpp"
#include "cmpflow/error.hpp"
#include "objects.hpp"

namespace cmpflow::baxter {
namespace {

class SpringRun : public common::PolicyRun {
 public:
  SpringRun(Eigen::VectorXd x0, Eigen::VectorXd goal, double tau)
      : x_(std::move(x0)), v_(Eigen::VectorXd::Zero(x_.size())), g_(std::move(goal)), tau_(tau) {}
  bool step(double dt, const Eigen::VectorXd* pos, const Eigen::VectorXd* vel,
            const Eigen::VectorXd* goal, Eigen::VectorXd& target,
            Eigen::VectorXd& target_vel) override {
    if (pos) x_ = *pos;
    if (vel) v_ = *vel;
    if (goal) g_ = *goal;
    const Eigen::VectorXd a = (64.0 * (g_ - x_) - 24.0 * tau_ * v_) / (tau_ * tau_);
    v_ += dt * a;  // semi-implicit Euler
    x_ += dt * v_;
    t_ += dt;
    target = x_;
    target_vel = v_;
    return t_ < tau_ || (g_ - x_).norm() > 1e-3;
  }
  double phase() const override { return std::min(1.0, t_ / tau_); }

 private:
  Eigen::VectorXd x_, v_, g_;
  double tau_, t_ = 0.0;
};

class Spring : public common::Policy {
 public:
  explicit Spring(bool closed) : closed_(closed) {}
  std::unique_ptr<common::PolicyRun> start(const Eigen::VectorXd& x0, const Eigen::VectorXd& goal,
                                           double duration_s) const override {
    return std::make_unique<SpringRun>(x0, goal, duration_s);
  }
  std::string describe() const override { return "spring"; }
  bool closed_loop() const override { return closed_; }
  Eigen::Index dims() const override { return 3; }

 private:
  bool closed_;
};

const RobotModel& model() {
  static const RobotModel m = RobotModel::from_file(default_urdf_path());
  return m;
}

EpisodeScene one_cube() {
  EpisodeScene s;
  ObjectSpec c;
  c.pose.translation() << 0.70, 0.20, -0.13;
  c.mass = 0.2;
  s.objects = {c};
  s.grasp_point = c.pose.translation();
  return s;
}

const Eigen::Vector3d kStart(0.70, 0.20, 0.12);  // 25 cm above the cube: a straight descent

TEST(ExecutePolicy, UnpushedSpringReachesAndLifts) {
  const EpisodeScene scene = one_cube();
  const EpisodeResult r = execute_policy(model(), scene, perceive_ground_truth(scene), Spring(true),
                                         kStart, scene.grasp_point, 3.0);
  EXPECT_EQ(r.verdict, Verdict::kSuccess) << r.reason;
  EXPECT_LT(r.final_distance, 0.005);
}

double largest_deviation(const EpisodeResult& r) {
  double off_line = 0.0;
  for (const Eigen::Vector3d& p : r.executed_tool) {
    off_line = std::max(off_line, (p.head<2>() - kStart.head<2>()).norm());
  }
  return off_line;
}

// A 100 N sideways push on the forearm for 0.3 s at 40 % of the approach: beyond what the joint
// motors' efforts resist, so the arm is displaced by decimetres.
Push strong_push() {
  Push push;
  push.phase = 0.4;
  push.duration = 0.3;
  push.force = Eigen::Vector3d(0, -100, 0);
  return push;
}

TEST(ExecutePolicy, PushedClosedLoopStillConvergesToTheGoal) {
  const EpisodeScene scene = one_cube();
  const Push push = strong_push();
  const EpisodeResult r = execute_policy(model(), scene, perceive_ground_truth(scene), Spring(true),
                                         kStart, scene.grasp_point, 3.0, {}, &push);
  std::printf("closed loop: %s (%s), largest deviation %.1f cm\n", to_string(r.verdict),
              r.reason.c_str(), 100 * largest_deviation(r));
  // The push moved the arm far off the straight descent, and the system still ended at its goal.
  EXPECT_GT(largest_deviation(r), 0.10);
  EXPECT_NE(r.verdict, Verdict::kUnfeasible) << r.reason;
  EXPECT_GE(r.final_distance, 0.0);
  EXPECT_LT(r.final_distance, 0.02) << r.reason;
}

TEST(ExecutePolicy, WeakPushIsResistedByTheMotors) {
  // 30 N on the forearm stays inside the motors' efforts: under 1 cm of deviation, a success.
  const EpisodeScene scene = one_cube();
  Push push = strong_push();
  push.force = Eigen::Vector3d(0, -30, 0);
  const EpisodeResult r = execute_policy(model(), scene, perceive_ground_truth(scene), Spring(true),
                                         kStart, scene.grasp_point, 3.0, {}, &push);
  EXPECT_EQ(r.verdict, Verdict::kSuccess) << r.reason;
  EXPECT_LT(largest_deviation(r), 0.01);
}

TEST(ExecutePolicy, PushedPositionTrackerForComparison) {
  // The time-indexed joint path, pushed the same way: the joint motors pull the arm back onto the
  // planned path (stiff position control), so here it recovers too (see docs/baxter.md).
  const EpisodeScene scene = one_cube();
  std::vector<Eigen::Vector3d> path;
  for (int i = 0; i <= 60; ++i) path.push_back(kStart + (scene.grasp_point - kStart) * i / 60.0);
  ExecutionOptions o;
  o.approach.duration = 3.0;
  const Push push = strong_push();
  const EpisodeResult r =
      execute_path(model(), scene, perceive_ground_truth(scene), path, o, &push);
  std::printf("position tracker: %s (%s), largest deviation %.1f cm\n", to_string(r.verdict),
              r.reason.c_str(), 100 * largest_deviation(r));
  EXPECT_GT(largest_deviation(r), 0.05);
  EXPECT_LT(r.final_distance, 0.02) << r.reason;
}

// The target moves 6 cm mid-approach: the closed-loop system takes the new grasp point as its goal
// and still succeeds; the planned path ends where the target was and is judged wrong by 6 cm.
TEST(ExecutePolicy, MovedTargetSeparatesClosedLoopFromThePlannedPath) {
  const EpisodeScene scene = one_cube();
  TargetMove move;
  move.phase = 0.3;
  move.offset = Eigen::Vector3d(0, 0.06, 0);
  const EpisodeResult closed =
      execute_policy(model(), scene, perceive_ground_truth(scene), Spring(true), kStart,
                     scene.grasp_point, 3.0, {}, nullptr, &move);
  EXPECT_EQ(closed.verdict, Verdict::kSuccess) << closed.reason;
  EXPECT_LT(closed.final_distance, 0.01);

  std::vector<Eigen::Vector3d> path;
  for (int i = 0; i <= 60; ++i) path.push_back(kStart + (scene.grasp_point - kStart) * i / 60.0);
  ExecutionOptions o;
  o.approach.duration = 3.0;
  const EpisodeResult planned =
      execute_path(model(), scene, perceive_ground_truth(scene), path, o, nullptr, &move);
  EXPECT_EQ(planned.verdict, Verdict::kWrong) << planned.reason;
  EXPECT_NEAR(planned.final_distance, 0.06, 0.005);
  std::printf("moved target: closed loop %s (%s); planned path %s (%s)\n",
              to_string(closed.verdict), closed.reason.c_str(), to_string(planned.verdict),
              planned.reason.c_str());
}

// How far beside the grasp point the tool went while lower than `height` over it, before the lift.
double beside_below(const EpisodeResult& r, const Eigen::Vector3d& grasp, double height) {
  double beside = -1.0;
  for (const Eigen::Vector3d& p : r.executed_tool) {
    if (p.z() > grasp.z() + height) {
      if (beside >= 0.0) break;  // the lift after the grasp
      continue;
    }
    beside = std::max(beside, (p.head<2>() - grasp.head<2>()).norm());
  }
  return beside;
}

// The pre-grasp (DescentOptions::pregrasp_height): from a start low and to the side, the spring
// alone comes in at a shallow angle, its fingers under the cube's top while still centimetres
// beside it; with the goal raised 8 cm and the straight descent after it, the tool comes straight
// down over the cube, and the grasp holds. With the target moved mid-run, the descent goes onto
// where it went.
TEST(ExecutePolicy, PregraspEndsTheApproachStraightDown) {
  const EpisodeScene scene = one_cube();
  const Eigen::Vector3d low_start(0.50, 0.40, -0.06);
  ExecutionOptions o;
  const EpisodeResult sweep = execute_policy(model(), scene, perceive_ground_truth(scene),
                                             Spring(true), low_start, scene.grasp_point, 3.0, o);
  o.descent.pregrasp_height = 0.08;
  const EpisodeResult down = execute_policy(model(), scene, perceive_ground_truth(scene),
                                            Spring(true), low_start, scene.grasp_point, 3.0, o);
  const double h = 0.06;  // tool 6 cm over the cube's centre: the fingertips 3.5 cm over its top
  std::printf(
      "low side start: without pre-grasp %.1f cm beside below %.0f cm, %s; with %.1f cm, "
      "%s (%s)\n",
      100 * beside_below(sweep, scene.grasp_point, h), 100 * h, to_string(sweep.verdict),
      100 * beside_below(down, scene.grasp_point, h), to_string(down.verdict), down.reason.c_str());
  EXPECT_GT(beside_below(sweep, scene.grasp_point, h), 0.03);
  EXPECT_EQ(down.verdict, Verdict::kSuccess) << down.reason;
  EXPECT_GE(beside_below(down, scene.grasp_point, h), 0.0);
  EXPECT_LT(beside_below(down, scene.grasp_point, h), 0.005);

  TargetMove move;
  move.phase = 0.3;
  move.offset = Eigen::Vector3d(0, 0.06, 0);
  const EpisodeResult moved =
      execute_policy(model(), scene, perceive_ground_truth(scene), Spring(true), low_start,
                     scene.grasp_point, 3.0, o, nullptr, &move);
  EXPECT_EQ(moved.verdict, Verdict::kSuccess) << moved.reason;
  EXPECT_LT(moved.final_distance, 0.01);
}

// The guarded descent (DescentOptions::retries): a can 6.6 cm across between fingers
// 7.17 cm apart leaves 2.9 mm a side. With the goal 6 mm off along the closing axis a finger lands
// on the rim and the can is shoved; guarded, the descent stops on the rim, shifts 5 mm towards
// that finger and comes down around the can.
TEST(ExecutePolicy, GuardedDescentRetriesAGoalOffAlongTheClosingAxis) {
  EpisodeScene scene;
  const ObjectSpec can = testing::soup_can(0.70, 0.20);
  scene.objects = {can};
  scene.names = {"tomato_soup_can"};
  scene.grasp_point = can.pose.translation() + Eigen::Vector3d(0, 0, 0.02);
  // A round target keeps the start's yaw: the fingers close along its tool y axis.
  const ArmChain arm = ArmChain::from_model(model());
  const IkResult home =
      IkSolver(arm, IkOptions{}).solve_axis(kStart, -Eigen::Vector3d::UnitZ(), neutral_pose());
  ASSERT_TRUE(home.ok);
  const Eigen::Vector3d closing = arm.fk(home.q).linear().col(1);
  const Eigen::Vector3d goal =
      scene.grasp_point + 0.006 * Eigen::Vector3d(closing.x(), closing.y(), 0).normalized();
  ExecutionOptions o;
  o.descent.pregrasp_height = 0.08;
  o.grasp.align_yaw = true;
  const EpisodeResult through = execute_policy(model(), scene, perceive_ground_truth(scene),
                                               Spring(true), kStart, goal, 3.0, o);
  EXPECT_EQ(through.verdict, Verdict::kWrong) << through.reason;
  EXPECT_EQ(through.descent_retries, 0);
  o.descent.retries = 3;
  const EpisodeResult guarded = execute_policy(model(), scene, perceive_ground_truth(scene),
                                               Spring(true), kStart, goal, 3.0, o);
  EXPECT_EQ(guarded.verdict, Verdict::kSuccess) << guarded.reason;
  EXPECT_EQ(guarded.descent_retries, 1);
  EXPECT_LT(guarded.final_distance, 0.003);
  EXPECT_NE(guarded.reason.find("the descent retried once"), std::string::npos) << guarded.reason;
  // On target, the guard never trips.
  const EpisodeResult centred = execute_policy(model(), scene, perceive_ground_truth(scene),
                                               Spring(true), kStart, scene.grasp_point, 3.0, o);
  EXPECT_EQ(centred.verdict, Verdict::kSuccess) << centred.reason;
  EXPECT_EQ(centred.descent_retries, 0);
}

// World and actor (ARCHITECTURE.md): the controller decides from the perception alone. A can with a
// tall box 4 cm off one side; asking for 10 cm of finger clearance, the wrist turns so that the
// fingers close across the side away from the box. The world then changes in what the perception
// did not report — the box stands on another side — and the commanded joint path is the same to
// the last sample (nothing touches: the box is beyond the open fingers either way). A perception
// that does report the move turns the wrist elsewhere: the test would see a controller that read
// the world.
EpisodeScene can_and_box(const Eigen::Vector2d& box_offset) {
  EpisodeScene s;
  const ObjectSpec can = testing::soup_can(0.70, 0.20);
  ObjectSpec box;
  box.size << 0.06, 0.06, 0.21;
  box.pose.translation() << 0.70 + box_offset.x(), 0.20 + box_offset.y(),
      testing::kTableTop + 0.105;
  box.mass = 0.4;
  s.objects = {can, box};
  s.names = {"tomato_soup_can", "box"};
  s.grasp_point = can.pose.translation() + Eigen::Vector3d(0, 0, 0.02);
  return s;
}

TEST(WorldAndActor, TheCommandedPathDoesNotDependOnWhatPerceptionDidNotReport) {
  const double gap = 0.033 + 0.04 + 0.03;  // can radius + 4 cm + half the box
  const EpisodeScene seen = can_and_box({gap, 0.0});
  const EpisodeScene moved = can_and_box({0.0, gap});
  const common::Perception perceived = perceive_ground_truth(seen);
  ExecutionOptions o;
  o.grasp.align_yaw = true;
  o.grasp.yaw_clearance = 0.1;
  o.descent.pregrasp_height = 0.08;
  const EpisodeResult a =
      execute_policy(model(), seen, perceived, Spring(true), kStart, seen.grasp_point, 3.0, o);
  const EpisodeResult b =
      execute_policy(model(), moved, perceived, Spring(true), kStart, seen.grasp_point, 3.0, o);
  const EpisodeResult told = execute_policy(model(), moved, perceive_ground_truth(moved),
                                            Spring(true), kStart, seen.grasp_point, 3.0, o);
  EXPECT_EQ(a.verdict, Verdict::kSuccess) << a.reason;
  EXPECT_TRUE(b.touched.empty()) << b.touched.front();
  ASSERT_EQ(a.planned_joints.size(), b.planned_joints.size());
  for (std::size_t k = 0; k < a.planned_joints.size(); ++k) {
    ASSERT_EQ(a.planned_joints[k], b.planned_joints[k]) << "control step " << k;
  }
  ASSERT_FALSE(told.planned_joints.empty());
  EXPECT_GT((told.planned_joints.back() - a.planned_joints.back()).norm(), 0.1)
      << "the box's side should change the wrist's turn when it is perceived";

  // The planned path: the same.
  const std::vector<Eigen::Vector3d> path{kStart, seen.grasp_point + Eigen::Vector3d(0, 0, 0.1),
                                          seen.grasp_point};
  const EpisodeResult pa = execute_path(model(), seen, perceived, path, o);
  const EpisodeResult pb = execute_path(model(), moved, perceived, path, o);
  EXPECT_EQ(pa.planned_joints, pb.planned_joints);
  EXPECT_EQ(pa.executed_joints.size(), pb.executed_joints.size());
}

// A perception without a target, or not confident enough, is not acted on: "wrong", with its
// reason, and the arm never moves.
TEST(WorldAndActor, NoTargetOrLowConfidenceIsWrongWithoutMoving) {
  const EpisodeScene scene = one_cube();
  common::Perception none;
  none.reason = "no object of class 4 in view";
  const EpisodeResult r =
      execute_policy(model(), scene, none, Spring(true), kStart, scene.grasp_point, 3.0);
  EXPECT_EQ(r.verdict, Verdict::kWrong);
  EXPECT_EQ(r.reason, "perception found no target: no object of class 4 in view");
  EXPECT_TRUE(r.executed_joints.empty());
  common::Perception unsure = perceive_ground_truth(scene);
  unsure.confidence = 0.3;
  const EpisodeResult p = execute_path(model(), scene, unsure, {kStart, scene.grasp_point});
  EXPECT_EQ(p.verdict, Verdict::kWrong);
  EXPECT_EQ(p.reason, "perception is not confident enough: 0.30 < 0.50");
  EXPECT_TRUE(p.planned_joints.empty());
}

TEST(ExecutePolicy, WrongDimensionsAreAnError) {
  class Planar : public Spring {
   public:
    Planar() : Spring(true) {}
    Eigen::Index dims() const override { return 2; }
  };
  const EpisodeScene scene = one_cube();
  EXPECT_THROW(execute_policy(model(), scene, perceive_ground_truth(scene), Planar(), kStart,
                              scene.grasp_point, 3.0),
               Error);
}

// ---- Choosing among samples (choose_policy) ----

// A test double of a sampled path: start -> `via` in the first half of the duration, -> the goal in
// the second, linearly in time (open loop: a measured state is ignored).
class ViaRun : public common::PolicyRun {
 public:
  ViaRun(Eigen::VectorXd x0, Eigen::VectorXd via, Eigen::VectorXd goal, double tau)
      : x0_(std::move(x0)), via_(std::move(via)), g_(std::move(goal)), tau_(tau) {}
  bool step(double dt, const Eigen::VectorXd*, const Eigen::VectorXd*, const Eigen::VectorXd* goal,
            Eigen::VectorXd& target, Eigen::VectorXd& target_vel) override {
    if (goal) g_ = *goal;
    t_ = std::min(tau_, t_ + dt);
    const double u = t_ / tau_;
    if (u < 0.5) {
      target = x0_ + 2.0 * u * (via_ - x0_);
      target_vel = 2.0 * (via_ - x0_) / tau_;
    } else {
      target = via_ + (2.0 * u - 1.0) * (g_ - via_);
      target_vel = 2.0 * (g_ - via_) / tau_;
    }
    if (t_ >= tau_) target_vel.setZero();
    return t_ < tau_;
  }
  double phase() const override { return t_ / tau_; }

 private:
  Eigen::VectorXd x0_, via_, g_;
  double tau_, t_ = 0.0;
};

class Via : public common::Policy {
 public:
  explicit Via(Eigen::Vector3d via) : via_(std::move(via)) {}
  std::unique_ptr<common::PolicyRun> start(const Eigen::VectorXd& x0, const Eigen::VectorXd& goal,
                                           double duration_s) const override {
    return std::make_unique<ViaRun>(x0, via_, goal, duration_s);
  }
  std::string describe() const override { return "via"; }
  bool closed_loop() const override { return false; }
  Eigen::Index dims() const override { return 3; }

 private:
  Eigen::Vector3d via_;
};

// A cube to grasp and, 12 cm to its left (+y), a 21-cm box that stands into the fingers' height
// band all the way up the approach: a path swinging left passes through it, one swinging right
// passes clear.
EpisodeScene cube_and_tall_box() {
  EpisodeScene s = one_cube();
  ObjectSpec box;
  box.size << 0.06, 0.06, 0.21;
  box.pose.translation() << 0.70, 0.32, testing::kTableTop + 0.105;
  box.mass = 0.4;
  s.objects.push_back(box);
  s.names = {"cube", "box"};
  return s;
}

const Via kThroughTheBox(Eigen::Vector3d(0.70, 0.32, -0.02));
const Via kClearOfIt(Eigen::Vector3d(0.70, 0.08, -0.02));

TEST(ChoosePolicy, PrefersTheDrawWhoseFingersClearThePerceivedNeighbours) {
  const EpisodeScene scene = cube_and_tall_box();
  const common::Perception perceived = perceive_ground_truth(scene);
  const PolicyChoice c = choose_policy(model(), perceived, {&kThroughTheBox, &kClearOfIt}, kStart,
                                       scene.grasp_point, 3.0, {}, ChoiceOptions{});
  ASSERT_EQ(c.scores.size(), 2u);
  EXPECT_EQ(c.index, 1);
  EXPECT_TRUE(c.scores[0].reachable);
  EXPECT_LT(c.scores[0].clearance, 0.0) << "the left swing passes through the box";
  EXPECT_GT(c.scores[1].clearance, 0.03) << "the least is at the goal, 4 cm from the box";
  // And the choice is the right one in the world: the first draw touches the box, the chosen
  // one lifts the cube.
  const EpisodeResult first =
      execute_policy(model(), scene, perceived, kThroughTheBox, kStart, scene.grasp_point, 3.0);
  const EpisodeResult chosen =
      execute_policy(model(), scene, perceived, kClearOfIt, kStart, scene.grasp_point, 3.0);
  EXPECT_EQ(first.verdict, Verdict::kWrong);
  ASSERT_FALSE(first.touched.empty());
  EXPECT_NE(first.touched.front().find("box"), std::string::npos) << first.touched.front();
  EXPECT_EQ(chosen.verdict, Verdict::kSuccess) << chosen.reason;
}

TEST(ChoosePolicy, KeepsTheFirstDrawUnlessAnotherIsStrictlyBetter) {
  const EpisodeScene scene = cube_and_tall_box();
  const common::Perception perceived = perceive_ground_truth(scene);
  // Both clear the box by more than `enough`: the first stays.
  const Via also_clear(Eigen::Vector3d(0.76, 0.10, -0.02));
  const PolicyChoice c = choose_policy(model(), perceived, {&kClearOfIt, &also_clear}, kStart,
                                       scene.grasp_point, 3.0, {}, ChoiceOptions{});
  EXPECT_EQ(c.index, 0);
  // One candidate alone: nothing to choose.
  EXPECT_EQ(choose_policy(model(), perceived, {&kThroughTheBox}, kStart, scene.grasp_point, 3.0,
                          {}, ChoiceOptions{})
                .index,
            0);
  // A perception that did not report the box sees nothing to avoid: the first stays.
  common::Perception blind = perceived;
  blind.neighbours.clear();
  EXPECT_EQ(choose_policy(model(), blind, {&kThroughTheBox, &kClearOfIt}, kStart,
                          scene.grasp_point, 3.0, {}, ChoiceOptions{})
                .index,
            0);
}

TEST(ChoosePolicy, ADrawOutOfReachIsNeverChosen) {
  const EpisodeScene scene = cube_and_tall_box();
  const common::Perception perceived = perceive_ground_truth(scene);
  const Via far_away(Eigen::Vector3d(2.5, 0.2, 0.0));  // 2.5 m out: no arm reaches it
  const PolicyChoice c = choose_policy(model(), perceived, {&far_away, &kThroughTheBox}, kStart,
                                       scene.grasp_point, 3.0, {}, ChoiceOptions{});
  EXPECT_FALSE(c.scores[0].reachable);
  EXPECT_TRUE(c.scores[1].reachable);
  EXPECT_EQ(c.index, 1) << "a reachable draw, even a touching one, beats one out of reach";
  EXPECT_THROW(choose_policy(model(), perceived, {}, kStart, scene.grasp_point, 3.0, {}, {}),
               Error);
  EXPECT_THROW(choose_policy(model(), perceived, {nullptr}, kStart, scene.grasp_point, 3.0, {}, {}),
               Error);
}

}  // namespace
}  // namespace cmpflow::baxter
