// keelson/synthesis/allocation.hpp: control allocation, the map from the generalised forces a
// motion controller commands to the commands of the vehicle's actuators.
//
// A controller designed on virtual inputs tau (surge, sway, heave force X, Y, Z [N]; roll, pitch,
// yaw moment K, M, N [N m]) leaves to the allocation which propellers, rudders, fins, tunnel and
// azimuth thrusters produce them. Around an operating point the actuators act linearly,
//
//     tau = B u        B: n_tau x n_u effectiveness matrix (from linearize/, or given)
//
// with each actuator limited to u_min <= u <= u_max and, optionally, to a rate: a command may move
// by at most rate_limit * Ts from the previous one, u_prev. Two allocators solve it:
//
//  - allocate_pseudo_inverse: explicit. The weighted pseudo-inverse u = W^-1 B' (B W^-1 B')^+ tau
//    (Fossen 2011, "Handbook of Marine Craft Hydrodynamics and Motion Control", sec. 12.3, the
//    unconstrained case); actuators it drives past a limit are clipped there and removed, and the
//    rest re-solved for what remains of the demand, until none is past a limit or none is left:
//    the redistributed pseudo-inverse, or cascaded generalised inverse (Bordignon 1996, PhD thesis,
//    Virginia Tech; evaluated by Bodson 2002, J. Guidance Control Dyn. 25(4)). Cheap and
//    predictable, but not optimal: Durham 1993 ("Constrained control allocation", J. Guidance
//    Control Dyn. 16(4)) shows that generalised inverses cannot reach every attainable tau.
//  - QpAllocator: optimal. The constrained least squares of Johansen & Fossen 2013 ("Control
//    allocation - A survey", Automatica 49(5), the quadratic-programming formulation)
//        minimise |Q^(1/2) (B u - tau)|^2 + eps |W^(1/2) (u - u_pref)|^2  over the box and rates,
//    solved with the project's QP (qp.hpp, Goldfarb-Idnani) whose factorisation is done once.
//
// W (actuator_weight, > 0) prices each actuator; Q (tau_weight, > 0) says which components of tau
// matter most when the demand cannot be met. Both allocators return the outcome as data:
//
//   keelson::synthesis::AllocationSpec spec;
//   spec.B = (Eigen::MatrixXd(2, 2) << 1, 1, 0.5 * d, -0.5 * d).finished();  // X, N of T1, T2
//   spec.u_min = Eigen::Vector2d(-50, -50);  spec.u_max = Eigen::Vector2d(100, 100);  // [N]
//   keelson::synthesis::QpAllocator qp(spec);             // validates; throws InputError
//   AllocationResult r = qp.allocate(tau);                // r.u, r.tau, r.residual, r.saturated
//   if (r.status != AllocationStatus::Attained) log(r.message);
//
// Propellers are nonlinear in their shaft speed n: allocate their thrust T (a linear input) and
// turn it into n with thrust_inverse(), which inverts the vehicle model's own thrust equation
// (modeling/propeller.hpp) exactly.
//
// WARNING: eps (preference_weight, relative to the size of B' Q B) biases the QP's answer in
// proportion, amplified by the conditioning of Q^(1/2) B: on the 3-DOF tunnel-thruster vessel of
// the tests (X, Y in N, N in N m) u moves by 9e-6 relative at eps = 1e-9, linearly in eps down to
// 1e-14, where the QP is still exact on that over-actuated B. Keep it small (default 1e-10).
// Limits must be finite (give a large one to an actuator that has none) and u_prev must lie
// inside them.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "keelson/modeling/vehicle.hpp"
#include "keelson/synthesis/qp.hpp"

namespace keelson::synthesis {

struct AllocationSpec {
  Eigen::MatrixXd B;                 // n_tau x n_u: tau = B u (SI: N, N m per actuator unit)
  Eigen::VectorXd u_min, u_max;      // n_u finite limits, in each actuator's unit (N, rad, ...)
  Eigen::VectorXd actuator_weight;   // W, n_u entries > 0; empty: all 1
  Eigen::VectorXd tau_weight;        // Q, n_tau entries > 0; empty: all 1
  Eigen::VectorXd rate_limit;        // n_u entries > 0 [unit/s] (inf: none); empty: no rate limits
  double Ts = 0.0;                   // sample time [s] of the rate limits, > 0 with rate_limit
  Eigen::VectorXd u_pref;            // preferred command, n_u; empty: 0
  double preference_weight = 1e-10;  // eps, relative to trace(B' Q B) / trace(W); >= 0 (QP only)
  // tau counts as met when |Q^(1/2) residual| <= attain_tolerance (|Q^(1/2) tau| + |Q^(1/2) B|
  // |u|), relative to the size of the terms that cancel in tau - B u; >= 0.
  double attain_tolerance = 1e-6;
};

enum class AllocationStatus { Attained = 0, Unattainable = 1, MaxIterations = 2 };
const char* to_string(AllocationStatus status);

struct AllocationResult {
  Eigen::VectorXd u;               // actuator commands, n_u
  Eigen::VectorXd tau;             // achieved B u, n_tau
  Eigen::VectorXd residual;        // demanded tau - B u
  std::vector<bool> saturated;     // per actuator: at its lower or upper bound (limit or rate)
  std::vector<bool> rate_limited;  // per actuator: that bound is the rate limit, not u_min/u_max
  int iterations = 0;  // pseudo-inverse: least-squares solves; QP: rows added by the active set
  AllocationStatus status = AllocationStatus::Attained;
  std::string message;  // "attained" or what was not met and which actuators saturated
};

// Redistributed weighted pseudo-inverse (above). u_prev (n_u) is needed with rate limits.
// With W and Q the solve is u = u_pref + W^(-1/2) (Q^(1/2) B W^(-1/2))^+ Q^(1/2) (tau - B u_pref),
// which is Fossen's W^-1 B' (B W^-1 B')^-1 tau when B W^-1 B' is invertible and u_pref = 0; Q
// matters once removed actuators leave fewer than n_tau independent columns.
AllocationResult allocate_pseudo_inverse(const AllocationSpec& spec, const Eigen::VectorXd& tau,
                                         const Eigen::VectorXd& u_prev = Eigen::VectorXd());

// Constrained least-squares allocation (above). Construction validates the spec and factorises
// the QP Hessian B' Q B + eps W once; allocate() builds only the bounds and the gradient, and
// starts the active set from the previous call's (a warm start). Not thread-safe: one per thread.
class QpAllocator {
 public:
  explicit QpAllocator(AllocationSpec spec);
  AllocationResult allocate(const Eigen::VectorXd& tau,
                            const Eigen::VectorXd& u_prev = Eigen::VectorXd());
  const AllocationSpec& spec() const { return spec_; }

  // The QP's constant data, for the generated allocation code (export/), which runs the same
  // kernel (qp_kernel.inc) on it: the cost 1/2 a' H a + g' a with g = -(B' Q tau + eps W a_pref),
  // H = L L' given as J0 = L^-T (n x n), and allocate()'s cap on the rows the active set adds.
  struct Constants {
    Eigen::MatrixXd BtQ, J0;     // B' Q (n_u x n_tau); J0
    Eigen::VectorXd eps_W_pref;  // eps W a_pref
    int max_iterations = 0;
  };
  Constants constants() const;

 private:
  AllocationSpec spec_;
  Eigen::MatrixXd BtQ_;        // B' Q
  Eigen::VectorXd eps_W_;      // eps W, the diagonal of the preference term
  Eigen::VectorXd g_, b_, z_;  // QP gradient, right-hand sides, solution
  std::vector<double> A_;      // rows u_i >= lo_i and -u_i >= -hi_i, row-major (qp.hpp)
  std::vector<int> hint_;      // the previous active set
  DualActiveSetQp<double> qp_;
};

// Shaft speed n that gives thrust T at advance speed V_a, and whether the limits allowed it.
struct ThrustInverse {
  double n = 0.0;          // shaft speed (the propeller's unit: rev/s for kt_table)
  double thrust = 0.0;     // T(n, V_a) [N] from the model's equation at the returned n
  bool saturated = false;  // T not reachable within [n_min, n_max]: n is the nearer limit
  std::string message;     // why, when saturated
};

// Solves T(n, V_a) = T (modeling/propeller.hpp) for n exactly. Of the speeds that give T it returns
// the one of T's sign with the smallest |n| (the usual operating branch; a bilinear propeller with
// T_nVa V_a < 0 also gives small negative thrust at small positive n):
//   bilinear: the quadratic T_nn m^2 + s T_nVa V_a m = |T| in m = |n|, s = sign(T), in closed form;
//   kt_table: on each interval of n where J = V_a / (|n| D) stays in one segment of the piecewise
//             linear K_T, rho D^4 K_T(J) n^2 is a quadratic in |n|: closed form per segment.
// T is the propeller's thrust [N] (the hull feels (1 - thrust_deduction) T, which belongs in B),
// V_a the advance speed [m/s] (the model uses (1 - wake_fraction) u_r), rho [kg/m^3]. Throws
// InputError on non-finite input, n_min > n_max, a bilinear T_nn <= 0 or a malformed K_T table.
ThrustInverse thrust_inverse(const modeling::Propeller& propeller, double rho, double thrust,
                             double V_a, double n_min = -std::numeric_limits<double>::infinity(),
                             double n_max = std::numeric_limits<double>::infinity());

}  // namespace keelson::synthesis
