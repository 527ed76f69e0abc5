// keelson/synthesis/pid.hpp: PID controllers, the classical tuning rules, and tuning by NLopt.
//
// A Pid is the parallel form u = Kp (b r - y) + Ki/s (r - y) + Kd s/(Tf s + 1) (c r - y): a
// two-degree-of-freedom controller with setpoint weights b, c (c = 0: derivative on measurement,
// the default, so a setpoint step does not kick the actuator).
//
//   keelson::synthesis::ProcessModel p{.gain = 1, .time_constants = {1, 1, 1, 1}};
//   lti::StateSpace G = keelson::synthesis::realize(p);            // 1/(s+1)^4
//   auto simc = keelson::synthesis::simc(keelson::synthesis::half_rule_sopdt(p), 0.2);
//   keelson::synthesis::PidTuningOptions o;                  // minimise load-disturbance IAE
//   o.max_peak_sensitivity = 1.4;                            //   subject to M_S <= 1.4
//   auto r = keelson::synthesis::tune_pid(G, p, o);          // r.pid, r.iae, r.baselines, ...
//
// The rules are baselines (and starting points): Ziegler-Nichols from the ultimate gain and
// period, SIMC (Skogestad 2003) and AMIGO (Astrom & Hagglund 2004) from first/second-order plus
// dead time approximations obtained by Skogestad's half rule. tune_pid minimises the IAE, ITAE
// or ISE of unit steps on the LINEAR closed loop, with M_S <= M_S,max (and optionally M_T and
// ||C S||_inf bounds) and a closed-loop decay margin, by a global NLopt stage (GN_ISRES)
// followed by a local one (LN_COBYLA) started from the global result, every rule baseline and,
// for a PID, the PI optimum as a PID with Kd = 0, so the result is never worse than a rule (or
// the PI) that meets the same constraints. The gain box comes from the plant's lags and delay
// (SIMC and AMIGO with the effective delay at least 5 % of the time scale), not from a short
// hold's ultimate point. The constraints within 1% of their bound at the optimum are listed in
// active_constraints; with no feasible gains, the NumericalError names the candidate nearest to
// feasibility and the bounds it would meet.
//
// WARNING: the rules need the plant as a ProcessModel (gain, real lags, delay): the half rule is
// defined on time constants, not on a state-space model. A delay is best given as
// PidTuningOptions::delay (exact in the frequency domain, Pade only in the time domain); typed
// into G as a Pade it is approximate everywhere.
#pragma once

#include <string>
#include <vector>

#include "keelson/lti/state_space.hpp"

namespace keelson::synthesis {

struct Pid {
  double Kp = 0.0, Ki = 0.0, Kd = 0.0;  // parallel gains: [u/y], [u/(y s)], [u s/y]
  double Tf = 0.0;                      // [s] derivative filter; must be > 0 when Kd != 0
  double b = 1.0, c = 0.0;              // setpoint weights on the P and D terms
};

// ISA (standard) form K [(b r - y) + (r - y)/(Ti s) + Td s/(Td/N s + 1) (c r - y)].
Pid pid_from_isa(double K, double Ti, double Td, double N, double b = 1.0, double c = 0.0);

// The controller as a lti::StateSpace with inputs {"r", "y"} and output {"u"}. States: the integral
// (present when Ki != 0) and the derivative filter (present when Kd != 0).
lti::StateSpace pid_state_space(const Pid& pid);
// The feedback part C(s) = Kp + Ki/s + Kd s/(Tf s + 1), input "e", output "u": the loop is
// L = G C with negative feedback.
lti::StateSpace pid_loop_controller(const Pid& pid);

// k prod(-T_j s + 1) e^{-theta s} / (s^integrating prod(tau_i s + 1)): the plant description
// the tuning rules work from (Skogestad 2003, eq. 1 of the half rule).
struct ProcessModel {
  double gain = 1.0;                                         // k (velocity gain if integrating)
  std::vector<double> time_constants = {};                   // tau_i > 0 [s]
  std::vector<double> inverse_response_time_constants = {};  // T_j > 0 [s] (right half-plane zeros)
  double delay = 0.0;                                        // theta >= 0 [s]
  bool integrating = false;
};

// A ProcessModel read off a SISO, continuous, open-loop stable (integrators allowed) state-space
// model, for the tuning rules and defaults when the plant came as a model (e.g. a vehicle
// subsystem): after minreal, poles at 0 are integrators; every other pole -p gives a lag
// 1/|p| (a complex pair two lags of 1/|p|, the overdamped equivalent with the same DC gain and
// bandwidth; an unstable pole likewise, by its mirror image, and the gain then takes the sign
// of the high-frequency gain: the rules give only a starting scale, the optimiser's closed-loop
// stability constraint decides); a right half-plane
// zero z gives an inverse response time 1/|z|; a left
// half-plane zero is cancelled against the lag nearest its time constant (Skogestad 2003,
// sec. 3.1, approximates (T0 s + 1)/(tau0 s + 1) by 1 for T0 ~ tau0). `delay` is added as is
// (e.g. Ts/2 for a sampled controller). InputError for a non-SISO model or more than one
// integrator.
// WARNING: a crude description: good enough for the rules' starting points, never a
// replacement for G in the optimisation.
ProcessModel process_model_from_state_space(const lti::StateSpace& G, double delay = 0.0);

// Pade approximation of e^{-delay s} of the given order (1 <= order <= 10), all-pass.
lti::StateSpace pade(double delay, int order);
// The ProcessModel as a lti::StateSpace, its delay replaced by pade(delay, pade_order).
lti::StateSpace realize(const ProcessModel& p, int pade_order = 4);

// k e^{-theta s} / (tau1 s + 1)(tau2 s + 1) (tau2 = 0: first order; integrating: k / s ...).
struct DeadTimeModel {
  double gain = 1.0, tau1 = 0.0, tau2 = 0.0, delay = 0.0;  // tau1 unused when integrating
  bool integrating = false;
};
// Skogestad's half rule (Skogestad 2003, section 3): the largest neglected time constant is
// split equally between the kept one and the delay; smaller ones and T_j go into the delay.
DeadTimeModel half_rule_fopdt(const ProcessModel& p);
DeadTimeModel half_rule_sopdt(const ProcessModel& p);

// Ultimate gain Ku (1/|G| at the first -180 deg crossing) and period Pu = 2 pi/w180.
struct UltimatePoint {
  double gain, period, frequency;  // Ku, Pu [s], w180 [rad/s]
};
// NumericalError if the phase of G never reaches -180 deg (e.g. 1/(s(s+1))).
UltimatePoint ultimate_point(const lti::StateSpace& G);

enum class PidStructure { PI, PID };

// Ziegler & Nichols (1942) closed-loop rules: PI K = 0.45 Ku, Ti = Pu/1.2; PID K = 0.6 Ku,
// Ti = Pu/2, Td = Pu/8.
Pid ziegler_nichols(const UltimatePoint& u, PidStructure s, double Tf);
// SIMC (Skogestad 2003, eqs. 21-23): Kc = tau1/(k (tau_c + theta)), tau_I = min(tau1,
// 4 (tau_c + theta)), tau_D = tau2 (series form, converted to parallel). A tau2 > 0 model gives
// a PID. tau_c <= 0 selects the "tight control" default tau_c = theta.
Pid simc(const DeadTimeModel& m, double Tf, double tau_c = 0.0);
// AMIGO (Astrom & Hagglund 2004, "Revisiting the Ziegler-Nichols step response method", J.
// Process Control 14) from a first-order plus dead time model.
Pid amigo(const DeadTimeModel& fopdt, PidStructure s, double Tf);

// The 2-DOF controller around the SISO plant G with negative feedback: inputs {"r", "d"} (d a
// load at the plant input), output {"y"}.
lti::StateSpace pid_closed_loop(const lti::StateSpace& G, const Pid& pid);

// What the tuning minimises: the integral of |e|, t |e| or e^2 over unit steps of the load and
// of the setpoint, weighted (load_weight, setpoint_weight). ISE is exact (Lyapunov: e(t) =
// c' e^{A t} x0 so ISE = x0' W_o x0, A' W_o + W_o A + c c' = 0); IAE and ITAE are trapezoid
// integrals of the exact ZOH samples.
enum class PidObjective { IAE, ITAE, ISE };

struct PidTuningOptions {
  PidStructure structure = PidStructure::PID;
  PidObjective objective = PidObjective::IAE;
  double Tf = 0.0;                                  // [s] derivative filter; <= 0: 0.05 T_sum (*)
  double max_peak_sensitivity = 1.4;                // M_S,max > 1
  double max_peak_complementary_sensitivity = 0.0;  // M_T,max >= 1; <= 0: no bound
  double max_control_effort = 0.0;  // bound on ||C S||_inf [u/y] (noise to input); <= 0: none
  double min_gain_margin = 0.0;     // factor > 1: |log GM| >= log(this) at every phase
                                    //   crossover (a lower margin counts too); <= 0: none
  double min_phase_margin = 0.0;    // [rad] |PM| >= this at every gain crossover; <= 0: none
  double decay_margin = 0.0;        // [1/s] closed-loop poles Re < -margin; <= 0: 5/t_final
  double load_weight = 1.0;         // objective weights: unit step of a load at the plant
  double setpoint_weight = 0.0;     //   input and of the setpoint
  double t_final = 0.0;             // [s] simulation horizon; <= 0: 25 T_sum, x2 if integrating
  int samples = 2000;               // ZOH samples on [0, t_final]
  int frequencies = 600;            // optimiser's log grid for M_S, M_T, ||C S||
  int global_evaluations = 1500;    // GN_ISRES budget; 0 skips the global stage
  int local_evaluations = 400;      // LN_COBYLA budget per start
  unsigned seed = 1;                // NLopt's random seed (reproducible runs)
  // [s] an input-output delay e^{-s delay} that G does NOT contain (nor tune_pid's ProcessModel,
  // to which tune_pid adds it): exact in every frequency-domain evaluation (M_S, M_T, ||C S||,
  // the margin constraints and loop_margins), its Pade of delay_pade_order in the time domain
  // (step responses, closed-loop poles and decay margin).
  double delay = 0.0;
  int delay_pade_order = 6;  // 1..10
  // (*) T_sum = sum of the ProcessModel's time constants, inverse response times and delay.
};

// The tuning problem evaluated at one controller (exposed to evaluate the rule gains the same
// way as the optimum).
struct PidEvaluation {
  double objective = 0.0;  // the weighted options.objective (+inf if the loop is unstable)
  double iae = 0.0;        // weighted IAE, ITAE, ISE (ISE +inf without integral action)
  double itae = 0.0, ise = 0.0;
  double load_iae = 0.0, setpoint_iae = 0.0;
  double load_ise = 0.0, setpoint_ise = 0.0;
  double peak_sensitivity = 0.0;                 // M_S refined by loop_margins (robustness.hpp)
  double peak_complementary_sensitivity = 0.0;   // M_T, likewise
  double control_effort = 0.0;                   // ||C S||_inf on a dense grid
  double gain_margin = 0.0, phase_margin = 0.0;  // by loop_margins (factor, rad)
  double slowest_pole_real = 0.0;                // max Re of the closed-loop poles [1/s]
  bool feasible = false;  // stable with the decay margin, M_S, M_T, effort, GM, PM within bounds
};

struct PidBaseline {
  std::string rule;  // "Ziegler-Nichols", "SIMC", "AMIGO"
  Pid pid;
  PidEvaluation evaluation;
};

struct PidTuningResult {
  Pid pid;
  PidEvaluation evaluation;
  std::vector<PidBaseline> baselines;
  std::vector<std::string> active_constraints;  // e.g. "M_S <= 1.4", "Kd <= upper bound"
  int evaluations = 0;                          // objective evaluations over both stages
  std::string message;                          // where the optimum came from
  // The result re-verified by a second method (tune_pid throws NumericalError, a numerical
  // failure, when either disagrees with `evaluation` by more than kPidVerificationTolerance):
  // the objective by a simulation at a kPidVerificationRefinement finer step than the
  // optimiser's, M_S as the largest |S(jw)| over a dense frequency grid (a lower bound of the
  // H-infinity norm the evaluation computes).
  double verified_objective = 0.0;
  double verified_peak_sensitivity = 0.0;
};

// The optimiser searches on `samples` ZOH samples and integrates |e| between them by the
// trapezoid rule, whose error falls as the step squared (0.54 % on the REMUS 100 speed loop at
// the default 2000). The figures reported (evaluate_pid, so PidTuningResult::evaluation and
// every baseline's) come from a kPidReportRefinement times finer step (~0.03 % there), and the
// re-verification simulates at a kPidVerificationRefinement times finer step again.
inline constexpr int kPidReportRefinement = 4;
inline constexpr int kPidVerificationRefinement = 16;
// Relative tolerance of tune_pid's re-verification, of M_S and of the objective (issue #28:
// 0.5 %); an evaluation on a badly scaled realisation is off by orders of magnitude (14163.7
// for 2.446).
inline constexpr double kPidVerificationTolerance = 5e-3;

// Completes defaulted options (Tf, t_final, decay_margin) from the plant description;
// NumericalError (infeasible) for M_S,max <= 1, InputError for negative weights or too few
// samples/frequencies.
PidTuningOptions resolved_options(const PidTuningOptions& o, const ProcessModel& p);
// IAE etc. of `pid` on the SISO plant G with the RESOLVED options, IAE and ITAE from
// kPidReportRefinement (o.samples - 1) + 1 samples.
PidEvaluation evaluate_pid(const lti::StateSpace& G, const Pid& pid, const PidTuningOptions& o);
// G the plant to tune on (usually realize(p)); p its description, for the rules and defaults.
// NumericalError if no gains meet the constraints.
PidTuningResult tune_pid(const lti::StateSpace& G, const ProcessModel& p,
                         const PidTuningOptions& o);

// ---- one PID for several models (issue #28 item 5; MATLAB's systune over a model array) ---------
//
// One controller tuned against several plants at once: operating points across the envelope
// (REMUS 100 at 1.0, 1.5 and 2.0 m/s) or coefficient draws from an identification covariance.
// The objective is the worst case (or the mean) of the models' objectives; every constraint
// holds on every model. The search is tune_pid's (tune_pid is this with one model): seeds from
// every model's rules, the caller's `seeds` (e.g. the single-point tuning), the PI for a PID;
// the result re-verified on every model.
//
//   std::vector<PidPlant> models = {{"1.0 m/s", G1, p1}, {"1.5 m/s", G15, p15}, ..};
//   auto r = keelson::synthesis::tune_pid_multi_model(models, options);
//   r.pid; r.cost;  // the worst model's objective
//   r.models[i].evaluation.peak_sensitivity;  // M_S on model i (<= the bound on every one)
//
// The options are common to all models (one Tf from the first model, one horizon: the longest
// the models' defaults ask for); a model's delay is its own (PidPlant::delay, and
// PidTuningOptions::delay must be 0). All plants' gains must have one sign (InputError).
struct PidPlant {
  std::string name;      // for the report, e.g. "u = 1.0 m/s"
  lti::StateSpace G;     // SISO, continuous
  ProcessModel process;  // its description, for the rules and defaults
  double delay = 0.0;    // [s] as PidTuningOptions::delay, for this model
};

enum class MultiModelCost { worst_case, mean };

struct PidModelResult {
  std::string name;
  PidTuningOptions options;  // resolved, as this model was evaluated (evaluate_pid with them)
  PidEvaluation evaluation;
  std::vector<std::string> active_constraints;  // this model's bounds within 1 % at the optimum
  double verified_objective = 0.0;              // as PidTuningResult's, on this model
  double verified_peak_sensitivity = 0.0;
};

struct MultiModelPidBaseline {
  std::string rule;  // e.g. "SIMC (1.0 m/s)": the rule applied to that model
  Pid pid;
  double cost = 0.0;
  bool feasible = false;              // on every model
  std::vector<PidEvaluation> models;  // the rule's gains on each model
};

struct MultiModelPidResult {
  Pid pid;
  double cost = 0.0;                   // worst case or mean of the models' objectives
  std::vector<PidModelResult> models;  // in the order given
  std::vector<MultiModelPidBaseline> baselines;
  std::vector<std::string> active_constraints;  // the gain box ("Kd at upper bound")
  int evaluations = 0;
  std::string message;
};

// The result as a one-model tuning seen on model i (its evaluation, the baselines' on it, its
// active constraints then the gain box's): what tune_pid returns for one model.
PidTuningResult model_view(const MultiModelPidResult& r, size_t i = 0);

MultiModelPidResult tune_pid_multi_model(const std::vector<PidPlant>& plants,
                                         const PidTuningOptions& options,
                                         MultiModelCost cost = MultiModelCost::worst_case,
                                         const std::vector<Pid>& seeds = {});

// ---- cascades (Fossen 2011, Handbook of Marine Craft Hydrodynamics and Motion Control, sec.
// 12.2: heading psi -> yaw rate r -> rudder, depth z -> pitch theta -> stern plane) -----------
//
// An outer PID on the tracked signal whose output, limited, is the reference of an inner PID on
// a faster signal of the same plant; the inner one drives the actuator. Tuned inner first (on
// u -> y_inner), then outer on the inner loop closed (r_inner -> y_outer): the inner loop makes
// the outer plant stable or integrating even when u -> y_outer is unstable (a directionally
// unstable hull).
struct PidCascade {
  Pid outer, inner;
};

// G2: one input, outputs {y_inner, y_outer}. The SISO plant r_inner -> y_outer with the inner
// PID closed around y_inner (inputs {"r_inner"}, outputs {y_outer's name}).
lti::StateSpace cascade_outer_plant(const lti::StateSpace& G2, const Pid& inner);
// The whole cascade as one LTI controller: inputs {"r", "y_outer", "y_inner"}, output {"u"}
// (unlimited: the intermediate reference limit is a runtime matter, pid_cascade_controller.hpp).
lti::StateSpace pid_cascade_state_space(const PidCascade& c);

// The plants a cascade is tuned on, with the hold `delay` (2nd-order Pade) at the input: the
// inner u -> y_inner (minimal: the outer state is unobservable from y_inner) and the outer
// r_inner -> y_outer with `inner` closed (minimal), a plant input delay `input_delay` in it by
// its Pade of `pade_order` (the inner loop takes it exactly: PidTuningOptions::delay).
lti::StateSpace cascade_inner_plant(const lti::StateSpace& G2, double delay = 0.0);
lti::StateSpace cascade_held_outer_plant(const lti::StateSpace& G2, const Pid& inner,
                                         double delay = 0.0, double input_delay = 0.0,
                                         int pade_order = 6);

struct PidCascadeTuning {
  PidTuningResult inner, outer;
  lti::StateSpace outer_plant;  // cascade_outer_plant(G2, inner.pid)
};
// Tunes the inner PID on row 0 of G2, then the outer on cascade_outer_plant, each by tune_pid
// with its options; each ProcessModel is read off its plant (process_model_from_state_space,
// with `delay` added, e.g. the sample-and-hold Ts/2). `inner.delay` is an input delay of the
// plant (it delays both outputs): exact in the inner loop's frequency-domain evaluations (M_S,
// margins), by its Pade of inner.delay_pade_order in the outer plant; `outer.delay` must be 0.
PidCascadeTuning tune_pid_cascade(const lti::StateSpace& G2, const PidTuningOptions& inner,
                                  const PidTuningOptions& outer, double delay = 0.0);

// A cascade tuned against several models: the inner PID on every model's u -> y_inner, then the
// outer on every model's inner loop closed with that one inner PID (each by
// tune_pid_multi_model, the hold `delay` on every model).
struct CascadePlant {
  std::string name;
  lti::StateSpace G2;  // one input, outputs {y_inner, y_outer}
};
struct MultiModelCascadeTuning {
  MultiModelPidResult inner, outer;
  std::vector<lti::StateSpace> outer_plants;  // cascade_outer_plant(G2_i, inner.pid)
};
MultiModelCascadeTuning tune_pid_cascade_multi_model(const std::vector<CascadePlant>& plants,
                                                     const PidTuningOptions& inner,
                                                     const PidTuningOptions& outer,
                                                     MultiModelCost cost, double delay = 0.0);

}  // namespace keelson::synthesis
