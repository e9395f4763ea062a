// RBF weights of a movement primitive, and Gaussian distributions over them (ProMP).
//
// A weight vector w has basis.kernels x basis.dims entries, dimension-major: w[d * kernels + k]
// weighs kernel k of dimension d (the basis is block-diagonal over the dims). Its space says
// what it encodes (cmp-method.md, "Trajectory representation"):
//   - position: the path itself, tau(s) = Phi(s)^T w (the MCS as a trajectory solver);
//   - force:    the forcing term of tau'' = K (g - tau) - B tau' + c(s) (g - x0) + gamma(s)
//   Phi(s)^T w
//               in phase time (the MCS as a dynamic control system), fitted with the gains
//               K = stiffness and B = damping and the reference term c (min_jerk_reference: the
//               spring tracks a minimum-jerk line from the start x0; off: c = 0, the paper's
//               eq. 4) that it must be integrated with (primitives/dmp.hpp).
// The basis parameters travel with the weights so that every consumer rebuilds the same basis.
#pragma once

#include <Eigen/Core>

namespace cmpflow::common {

enum class Space { kPosition, kForce };

inline const char* to_string(Space space) {
  return space == Space::kPosition ? "position" : "force";
}

// Normalised Gaussian RBFs: `kernels` centres evenly spaced on [0, 1] (both ends included),
// each of standard deviation width / (kernels - 1) in phase, repeated for `dims` dimensions.
struct BasisSpec {
  int kernels = 15;
  double width = 1.5;
  int dims = 3;

  Eigen::Index size() const { return static_cast<Eigen::Index>(kernels) * dims; }
  bool operator==(const BasisSpec&) const = default;
};

struct Weights {
  Eigen::VectorXd w;  // basis.size() entries
  BasisSpec basis;
  Space space = Space::kPosition;
  double stiffness = 0.0;  // force space: the K it was fitted with (phase time, 1/s^2 per phase)
  double damping = 0.0;    // force space: the B it was fitted with
  bool min_jerk_reference = false;  // force space: fitted with the minimum-jerk reference term
};

// N(mean, cov) over weight vectors of one basis and space, plus the isotropic observation
// noise variance (m^2) that turns it into a distribution over trajectories (ProMP).
struct WeightDistribution {
  Eigen::VectorXd mean;  // basis.size()
  Eigen::MatrixXd cov;   // basis.size() x basis.size(), symmetric positive definite
  BasisSpec basis;
  Space space = Space::kPosition;
  double stiffness = 0.0;
  double damping = 0.0;
  bool min_jerk_reference = false;
  double observation_variance = 1e-6;
};

}  // namespace cmpflow::common
