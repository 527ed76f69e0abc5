// keelson/synthesis/general_plant.hpp: H2 synthesis on a general plant and MATLAB's augw.
//
//   lti::StateSpace P = keelson::synthesis::augw(G, &W1, &W2, nullptr);  // [w; u] -> [z1; z2; e]
//   auto h2 = keelson::synthesis::h2syn(P, G.num_outputs(), G.num_inputs());   // LQG optimum
//   auto hi = keelson::synthesis::hinfsyn(P, G.num_outputs(), G.num_inputs()); // hinf.hpp
//
// P = [[A, B1, B2], [C1, D11, D12], [C2, D21, D22]] with the controls the last `ncon` inputs and
// the measurements the last `nmeas` outputs, as hinfsyn takes it; the controller is u = K y.
#pragma once

#include <Eigen/Dense>

#include "keelson/lti/state_space.hpp"
#include "keelson/synthesis/hinf.hpp"

namespace keelson::synthesis {

// H2-optimal (LQG) synthesis: the two-Riccati formulas of Zhou, Doyle & Glover (1996), Robust
// and Optimal Control, Thm 14.7, after the same scaling of D12, D21 and loop shift of D22 as
// hinfsyn, and the same assumption checks by name (InputError). D11 must be zero (otherwise the
// closed loop has a direct term and an infinite H2 norm). gamma = ||lft(P, K)||_2, recomputed
// on the closed loop (MATLAB's h2syn's third output). Continuous plants only.
struct H2Design {
  lti::StateSpace controller;   // u = K y
  double gamma = 0.0;           // closed-loop H2 norm
  lti::StateSpace closed_loop;  // lft(P, K): w -> z
  Eigen::VectorXcd closed_loop_poles;
};
H2Design h2syn(const lti::StateSpace& P, int nmeas, int ncon);

// MATLAB's augw(G, W1, W2, W3): P = [W1, -W1 G; 0, W2; 0, W3 G; I, -G] with inputs [w; u] and
// outputs [z1; z2; z3; e], e = w - G u: hinf.hpp's mixed_sensitivity_plant (W1 = W_S,
// W2 = W_U, W3 = W_T; a null weight has no output block). For hinfsyn or h2syn take
// nmeas = outputs of G, ncon = inputs of G.
inline lti::StateSpace augw(const lti::StateSpace& G, const lti::StateSpace* W1,
                            const lti::StateSpace* W2, const lti::StateSpace* W3) {
  return mixed_sensitivity_plant(G, W1, W2, W3);
}

}  // namespace keelson::synthesis
