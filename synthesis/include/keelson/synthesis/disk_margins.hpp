// keelson/synthesis/disk_margins.hpp: disk margins of a MIMO loop (MATLAB's diskmargin(L)).
//
//   auto dm = keelson::synthesis::disk_margins(L);   // L = G K (or K G), m x m, u = -L y
//   dm.loop_at_a_time[i].alpha   // channel i perturbed alone, the other loops closed
//   dm.multiloop.alpha           // every channel perturbed at once, independently
//
// Symmetric disks (skew sigma = 0; Seiler, Packard & Gahinet 2020, "An introduction to disk
// margins", IEEE Control Systems 40(5)): a channel gain f = (1 + delta/2)/(1 - delta/2), |delta|
// < alpha, leaves the loop stable, i.e. every gain in [(2 - alpha)/(2 + alpha), (2 + alpha)/(2 -
// alpha)] and every phase within +-2 atan(alpha/2), applied together. Loop-at-a-time: the SISO
// disk margin (robustness.hpp) of l_i = L_ii - L_ir (I + L_rr)^-1 L_ri, the loop seen at channel
// i with the others closed. Multiloop: alpha = 1 / sup_w mu(S(jw) - I/2), S = (I + L)^-1, mu for
// a diagonal complex perturbation, bounded above by min_D sigma_max(D M D^-1) over positive
// diagonal D (convex in log D; exact for up to three channels, Doyle 1982): the reported alpha is
// then a guaranteed margin, and exact for m <= 3 up to the frequency grid.
//
// WARNING: the supremum over frequency is taken on a grid spanning the poles and zeros of L,
// refined at its peak; a very sharp peak between grid points could be underestimated.
#pragma once

#include <vector>

#include "keelson/lti/state_space.hpp"

namespace keelson::synthesis {

struct DiskMargin {
  double alpha = 0.0;      // disk size; 0 if the nominal closed loop is unstable
  double gain_low = 1.0;   // factors: the gains tolerated in every perturbed channel
  double gain_high = 1.0;  // +infinity for alpha >= 2
  double phase = 0.0;      // [rad] tolerated in every perturbed channel, +-
  double frequency = 0.0;  // [rad/s] where the margin is attained (NaN if not known)
};

struct MimoDiskMargins {
  std::vector<DiskMargin> loop_at_a_time;  // by channel (input of L)
  DiskMargin multiloop;
};

// L square (m x m), negative feedback, continuous or discrete. InputError otherwise.
MimoDiskMargins disk_margins(const lti::StateSpace& L);

}  // namespace keelson::synthesis
