// Goal: the point a movement must end at, in the robot's base frame (metres), and where it came
// from — the scene's ground truth, the localization network, or a demonstration's last point —
// so that reports can tell which goal an outcome was obtained with.
#pragma once

#include <Eigen/Core>

namespace cmpflow::common {

enum class GoalSource { kGroundTruth, kLocalization, kLastPoint };

inline const char* to_string(GoalSource source) {
  switch (source) {
    case GoalSource::kGroundTruth:
      return "ground_truth";
    case GoalSource::kLocalization:
      return "localization";
    case GoalSource::kLastPoint:
      return "last_point";
  }
  return "unknown";
}

struct Goal {
  Eigen::VectorXd position;  // D entries (3: xyz)
  GoalSource source = GoalSource::kGroundTruth;
};

}  // namespace cmpflow::common
