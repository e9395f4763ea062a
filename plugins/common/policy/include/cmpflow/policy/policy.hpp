// Policy: a movement primitive packaged so that an executor (the Baxter plugin) can run it in
// closed loop without including the primitives plugin's headers. A Policy is immutable and
// shareable; start() makes a PolicyRun, the mutable state of one execution, which is stepped
// once per control period:
//
//   auto run = handle.policy->start(x0, goal, duration_s);
//   while (run->step(dt, &measured_pos, nullptr, nullptr, target_pos, target_vel)) { ... }
//
// Each step may hand in the measured end-effector position and velocity (a perturbation: the
// run continues from there if the policy is closed-loop) and a new goal; it writes the next
// target position and velocity (base frame, m and m/s). step() returns false once the run is
// done (the targets written by that last call are still valid).
// Header-only: cmpflow_policy is an INTERFACE library (its headers and Eigen, no code).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

namespace cmpflow::common {

class PolicyRun {
 public:
  virtual ~PolicyRun() = default;
  // Null pointers mean "no measurement" / "same goal". Not thread-safe: one run, one thread.
  virtual bool step(double dt, const Eigen::VectorXd* measured_pos,
                    const Eigen::VectorXd* measured_vel, const Eigen::VectorXd* new_goal,
                    Eigen::VectorXd& target_pos, Eigen::VectorXd& target_vel) = 0;
  // Phase of the run: 0 at start, 1 when the primitive's own time law has elapsed.
  virtual double phase() const = 0;
};

class Policy {
 public:
  virtual ~Policy() = default;
  // An empty goal means the policy's default goal (see describe()). Thread-safe.
  virtual std::unique_ptr<PolicyRun> start(const Eigen::VectorXd& x0, const Eigen::VectorXd& goal,
                                           double duration_s) const = 0;
  virtual std::string describe() const = 0;
  // Whether step() uses the measured state (the force-space system) or ignores it (a replayed
  // position-space trajectory).
  virtual bool closed_loop() const = 0;
  virtual Eigen::Index dims() const = 0;
};

// The value type registered as "Policy".
struct PolicyHandle {
  std::shared_ptr<const Policy> policy;
};

}  // namespace cmpflow::common
