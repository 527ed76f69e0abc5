// keelson/lti/norms.hpp: system norms and singular values of the frequency response.
//
//   auto n = keelson::lti::hinf_norm(plant);  // n.value = sup_w sigma_max(G(jw)), n.peak_frequency
//   double h2 = keelson::lti::h2_norm(plant); // sqrt(trace(C Wc C^T)) by the Lyapunov gramian
//
// H-infinity by the Bruinsma & Steinbuch (1990) level-set iteration on the Hamiltonian matrix,
// converging quadratically to a relative accuracy `rel_tol`; a discrete model is mapped to
// continuous time by the bilinear transform, which preserves the norm (the unit circle maps onto
// the imaginary axis), and its peak frequency is mapped back.
//
// WARNING: hinf_norm and h2_norm are defined for stable models only (NumericalError otherwise,
// naming the unstable pole: both norms are infinite there, as `keelson norm` reports them). A
// continuous model with D != 0 has an infinite H2 norm (NumericalError). linf_norm takes
// unstable models too.
#pragma once

#include <vector>

#include "keelson/lti/state_space.hpp"

namespace keelson::lti {

struct HinfNorm {
  double value;           // sup over w of the largest singular value of G
  double peak_frequency;  // [rad/s] where it is attained; +infinity when the supremum is the
                          // high-frequency limit sigma_max(D) of a continuous model
};

HinfNorm hinf_norm(const StateSpace& sys, double rel_tol = 1e-9);

// The L-infinity norm sup_w sigma_max(G(jw)) (discrete: G(exp(j w Ts)), w in [0, pi/Ts]) of ANY
// model, stable or not: the same level-set iteration, whose Hamiltonian test holds whenever A
// has no eigenvalue on the imaginary axis (Boyd, Balakrishnan & Kabamba 1989, "A bisection
// method for computing the H-infinity norm of a transfer matrix and related problems", Math.
// Control Signals Systems 2(3), Theorem 1). Equal to hinf_norm for a stable model. A pole on
// the axis (unit circle) that survives the minimal realisation makes it infinite: value =
// +infinity, peak_frequency that pole's frequency [rad/s].
HinfNorm linf_norm(const StateSpace& sys, double rel_tol = 1e-9);

double h2_norm(const StateSpace& sys);

// Singular values of G(jw) (discrete: G(exp(j w Ts))), descending.
std::vector<double> sigma(const StateSpace& sys, double w);

}  // namespace keelson::lti
