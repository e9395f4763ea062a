// Objects the baxter tests stand on the table (its top at z = -0.155 in the base frame).
#pragma once
#include "cmpflow/baxter/world.hpp"

namespace cmpflow::baxter::testing {

inline constexpr double kTableTop = -0.155;

// The YCB tomato soup can's proxy (plugins/scene/objects/ycb.yaml): 6.6 cm across, 10.1 cm tall,
// 0.35 kg, standing at (x, y). Between the open fingers (7.17 cm) it leaves 2.9 mm a side.
inline ObjectSpec soup_can(double x, double y) {
  ObjectSpec can;
  can.kind = ObjectSpec::Kind::kCylinder;
  can.size << 0.066, 0.066, 0.101;
  can.pose.translation() << x, y, kTableTop + 0.0505;
  can.mass = 0.35;
  return can;
}

}  // namespace cmpflow::baxter::testing
