// ReachMap: where a robot can put its gripper pointing straight down, sampled on a 3-D grid over
// the table. A robot plugin computes it with its own IK (baxter.ReachMap) and the scene plugin
// takes it on a port to place objects only where the executing arm reaches them — the two plugins
// meet through this value instead of one calling the other's IK. It is plain data, so it is cached
// like any other stage.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace cmpflow::common {

struct ReachMap {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // grid point (0, 0, 0), base frame (m)
  Eigen::Vector3d step = Eigen::Vector3d::Constant(0.02);
  int nx = 0, ny = 0, nz = 0;
  std::vector<std::uint8_t> reachable;  // nx * ny * nz flags, x fastest, then y, then z
  double lift = 0;                      // each reachable point can also be lifted by this (m)
  std::string robot;                    // what computed it, e.g. "baxter left arm, IK tol 1e-4"

  std::size_t index(int ix, int iy, int iz) const {
    return static_cast<std::size_t>(ix) +
           static_cast<std::size_t>(nx) *
               (static_cast<std::size_t>(iy) +
                static_cast<std::size_t>(ny) * static_cast<std::size_t>(iz));
  }
  Eigen::Vector3d point(int ix, int iy, int iz) const {
    return origin + step.cwiseProduct(Eigen::Vector3d(ix, iy, iz));
  }
  // Conservative: p is reachable when the 8 grid points around it all are; false outside the grid.
  bool reachable_at(const Eigen::Vector3d& p) const;
  double reachable_fraction() const;
};

}  // namespace cmpflow::common
