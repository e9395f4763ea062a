// Outcome: one executed episode on the (simulated) robot and its verdict, as the paper's Table 2
// counts them (see shared/reference/cmp-method.md, "Execution and its verdicts"):
//   - unfeasible: no IK solution within tolerance for some waypoint, or the joint path breaks
//     joint or velocity limits;
//   - wrong: the approach ends away from the target, touches a non-target object, or the grasp
//     fails;
//   - success: otherwise, with the target lifted and brought back.
// Written by the baxter plugin, counted and drawn by the eval plugin.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace cmpflow::common {

enum class Verdict { kSuccess, kUnfeasible, kWrong };
const char* to_string(Verdict v);  // "success", "unfeasible", "wrong"

struct Outcome {
  std::int64_t episode = -1;  // tick index of the episode
  std::string label;          // the model or variant that produced it (for tables)
  int target_class = -1;      // the task's target class index
  Verdict verdict = Verdict::kWrong;
  std::string reason;                // human-readable why: "waypoint 37 has no IK solution", ...
  int failed_waypoint = -1;          // unfeasible: the first waypoint without an IK solution
  std::vector<std::string> touched;  // non-target objects the arm or gripper touched
  double approach_error_m = 0;       // distance from the approach's end to the grasp point
  bool lifted = false;               // the target was lifted and brought back
  Eigen::MatrixXd planned;           // P × 3: the commanded end-effector path (base frame)
  Eigen::MatrixXd executed;          // E × 3: the measured end-effector path
  Eigen::MatrixXd joints;            // E × J: the measured joint path
  double sim_seconds = 0;            // simulated time of the episode
};

}  // namespace cmpflow::common
