// keelson/export/controller.hpp: the discrete state-space controller that `keelson export` turns
// into dependency-free C++, here as the in-library reference the generated code must reproduce.
//
//   keelson::exporting::DiscreteController c = keelson::exporting::prepare(K, options);
//   keelson::exporting::StateSpaceController ref(c);
//   Eigen::VectorXd u = ref.step(e);       // ref.status(): kStatusSaturated, ...
//
// One sample: v = C x + D e, u = sat(v), x+ = A x + B e + L (u - v). The anti-windup gain L keeps
// the controller state consistent with the input the actuator really receives. When B = L D
// (Hanus, or a given L with B - L D below 1e-12 |B|: `conditioned`) the update is evaluated as
// x+ = A x + L w_r, w_r = D e where the output was realised and u - C x where it was clipped: the
// same law, but the clipped share of D e never enters, where B e + L (u - v) would cancel a
// measurement spike against itself (1e20 in double, 1e8 in float) and leave its rounding,
// eps |B e|, as the new state; with every output clipped the state is (A - L C) x + L u exactly.
// For the other forms B e - L D e has no such cancellation (the law makes the state follow e)
// and the update is evaluated as written.
//  - Hanus: L = B D^-1, the "conditioned" controller of Hanus, Kinnaert & Henrotte (1987,
//    Automatica 23(6), 729-739): it behaves as if driven by the realisable error
//    e_r = e + D^-1 (u - v), for which C x + D e_r = u. Needs D square and invertible and
//    the controller minimum phase (x+ = (A - B D^-1 C) x + B D^-1 u must be stable).
//  - Observer: L the steady-state Kalman predictor gain of (A, C) (unit process noise,
//    measurement noise 1/100 of the mean square entry of C), so that A - L C is stable: the
//    observer form of anti-windup (Astrom & Wittenmark, Computer-Controlled Systems, 3rd ed.,
//    sec. 9.4; Hanus is the case L = B D^-1). For strictly proper controllers, e.g. H-infinity and
//    LQG.
//  - Given: L from the controller file ("anti_windup_gain"), e.g. the plant's B for an LQG
//    controller, which then feeds the applied input to its estimator.
//  - None: L = 0 (plain saturation).
// A sample whose measurement is not finite holds the last output, leaves the state unchanged and
// sets kStatusNonFiniteInput; one whose finite input overflows (C x + D e or the next state not
// finite in the scalar type) does the same with kStatusNonFiniteOutput.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "keelson/lti/lti.hpp"
#include "keelson/lti/state_space.hpp"

namespace keelson::exporting {

enum class AntiWindup { Auto, Hanus, Observer, Given, None };
const char* to_string(AntiWindup a);

// Status bits of one sample (also those of the generated code).
inline constexpr unsigned kStatusSaturated = 1u;         // an output was clipped to its limit
inline constexpr unsigned kStatusNonFiniteInput = 2u;    // a measurement was NaN/inf: output held
inline constexpr unsigned kStatusNonFiniteOutput = 4u;   // C x + D e overflowed: output held
inline constexpr unsigned kStatusMaxIterations = 8u;     // MPC: QP stopped at its iteration cap
inline constexpr unsigned kStatusInfeasible = 16u;       // MPC: QP proved infeasible
inline constexpr unsigned kStatusSetpointLimited = 32u;  // PID cascade: inner setpoint clipped

struct DiscretisationOptions {
  double Ts = 0.0;  // sample time for a continuous controller [s]
  lti::Discretization method = lti::Discretization::Tustin;
  double prewarp_rad_s = -1.0;  // Tustin prewarp [rad/s]: < 0 the crossover if recorded, 0 none
  // How messages name the sample time and the anti-windup choice: the CLI's flags, Python's
  // keywords (discretisation_named sets ts_option).
  std::string ts_option = "--Ts";
  std::string anti_windup_option = "--anti-windup";
};

// The choices a user names (`keelson export --anti-windup --Ts --discretisation --prewarp`, the
// Python export_controller), each checked once for both: an anti-windup auto, hanus, observer
// or none (`given` comes only with a file's gain); Ts 0 (not given) or positive and finite;
// a method tustin or zoh. InputError naming the option (`option`, `ts_option`, `method_option`).
AntiWindup anti_windup_named(const std::string& name, const std::string& option);
DiscretisationOptions discretisation_named(double Ts, const std::string& method,
                                           double prewarp_rad_s, const std::string& ts_option,
                                           const std::string& method_option);

// What was done to the controller file's model, for the header comment and the report.
struct DiscretisationRecord {
  bool was_continuous = false;
  std::string method;  // "none (discrete)", "tustin", "tustin prewarped", "zoh"
  double prewarp_rad_s = 0.0;
};

struct DiscreteController {
  lti::StateSpace sys;           // discrete, inputs e (measurements), outputs u
  Eigen::VectorXd u_min, u_max;  // per output; +-infinity = unbounded
  Eigen::MatrixXd anti_windup;   // L, states x outputs
  bool conditioned = false;      // B = L D: the update x+ = A x + L w_r (above)
  AntiWindup anti_windup_kind = AntiWindup::None;
  DiscretisationRecord discretisation;
  // Tracked states X integrated inside the controller (inputs X_ref), from a gain file's int_X
  // inputs (export.hpp); empty otherwise.
  std::vector<std::string> integrated;
};

// Discretises a continuous model (Tustin, prewarped at `crossover_rad_s` if > 0 and the
// options ask for it, or ZOH), checks the limits and chooses the anti-windup gain. Auto: Hanus
// if D is square, invertible and the conditioned controller stable, else Observer (n > 0), else
// None. InputError for an inconsistent request (naming it), NumericalError if no stable
// observer gain exists.
DiscreteController prepare(const lti::StateSpace& controller, const Eigen::VectorXd& u_min,
                           const Eigen::VectorXd& u_max, AntiWindup anti_windup,
                           const Eigen::MatrixXd& given_gain, const DiscretisationOptions& options,
                           double crossover_rad_s, const std::string& context);

// A static gain whose inputs include int_X next to X (synthesis::with_integrators, the LQR of
// `keelson design`) as the controller with one integrator state per int_X that the export
// generates: inputs the measurements and then X_ref for each integrated X (in `integrated`),
//   e = y - S' r,  u = D_y e + D_i xi,  xi+ = xi + Ts S e  (forward Euler, with_integrators'
// discrete form), or xi' = S e for a continuous gain. Any other model is returned as it is.
lti::StateSpace integral_action(const lti::StateSpace& gain, std::vector<std::string>& integrated);

// The reference implementation of one sample (see the top of this file): the law the generated
// code mirrors statement by statement and verification's StateFeedback and ErrorFeedback run.

class StateSpaceController {
 public:
  explicit StateSpaceController(DiscreteController c);
  Eigen::VectorXd step(const Eigen::VectorXd& e);
  void reset();
  unsigned status() const { return status_; }
  const Eigen::VectorXd& state() const { return x_; }
  const DiscreteController& controller() const { return c_; }

 private:
  DiscreteController c_;
  Eigen::VectorXd x_, u_;
  unsigned status_ = 0;
};

}  // namespace keelson::exporting
