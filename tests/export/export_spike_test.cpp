// One huge finite measurement (a sensor glitch: 1e20 in double, 1e8 in float) through the
// exported state-space controller (controller.hpp): the state update x+ = A x + B e + L (u - v)
// of a Hanus controller, evaluated as A x + L w_r, must not cancel the spike against itself.
// Oracles in long double from the law's other forms: Hanus with every output clipped, x+ = (A - L
// C) x + L u, i.e. x+ = A x + B e_r with the realisable error e_r solving C x + D e_r = u (Hanus,
// Kinnaert & Henrotte 1987, eq. for the conditioned controller); observer form with D = 0, whose v
// does not see e, x+ = A x + B e + L (u - C x) term by term. The generated code's self-test replays
// the same kind of spike in float and double (codegen_state_space.cpp, spike_input).
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "export/generated/mpc_observer_depth.hpp"
#include "keelson/export/export.hpp"
#include "keelson/export/internal/steps.hpp"
#include "keelson/synthesis/pid_controller.hpp"

namespace keelson::exporting {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using Real = long double;

const double kInf = std::numeric_limits<double>::infinity();

// Discrete PI x+ = x + Ts Ki e, u = x + Kp e (Ts 0.1, Ki 2, Kp 0.5) within [-1, 1]: Hanus.
DiscreteController hanus_pi() {
  lti::StateSpace pi;
  pi.A = MatrixXd::Ones(1, 1);
  pi.B = MatrixXd::Constant(1, 1, 0.2);
  pi.C = MatrixXd::Ones(1, 1);
  pi.D = MatrixXd::Constant(1, 1, 0.5);
  pi.Ts = 0.1;
  return prepare(pi, VectorXd::Constant(1, -1.0), VectorXd::Constant(1, 1.0), AntiWindup::Auto, {},
                 {}, 0.0, "pi");
}

TEST(ExportSpike, HanusPiStateAfterASpikeIsTheConditionedUpdate) {
  for (const double spike : {1e20, -1e20, 1e8, 1e300}) {
    StateSpaceController k(hanus_pi());
    ASSERT_EQ(k.controller().anti_windup_kind, AntiWindup::Hanus);
    for (int i = 0; i < 10; ++i) k.step(VectorXd::Constant(1, 0.1));  // x = 0.2, unsaturated
    const Real x = k.state()[0], L = k.controller().anti_windup(0, 0);
    const Real u = spike > 0 ? 1.0L : -1.0L;
    const Real expected = (1.0L - L) * x + L * u;  // (A - L C) x + L u
    EXPECT_EQ(k.step(VectorXd::Constant(1, spike))[0], static_cast<double>(u));
    EXPECT_EQ(k.status(), kStatusSaturated);
    EXPECT_NEAR(k.state()[0], static_cast<double>(expected), 1e-15) << spike;
    // The next ordinary sample continues from there: no thrown integrator.
    const double after = k.step(VectorXd::Constant(1, 0.1))[0];
    EXPECT_NEAR(after, static_cast<double>(expected + 0.05L), 1e-15) << spike;
  }
}

TEST(ExportSpike, MimoHanusWithEveryReachedOutputClippedFollowsTheRealisableError) {
  // 2x2 PI + lead (export_state_space_test's pi_lead), Tustin at 0.05 s, Hanus; a spike on
  // either input. An output it drives to a limit is realised as u, the others keep D e.
  lti::StateSpace k;
  k.A = (MatrixXd(3, 3) << 0, 0, 0, 0, 0, 0, 0, 0, -5).finished();
  k.B = (MatrixXd(3, 2) << 1, 0, 0, 1, 1, 0.5).finished();
  k.C = (MatrixXd(2, 3) << 0.8, 0, -2, 0.1, 0.5, 0).finished();
  k.D = (MatrixXd(2, 2) << 2, 0.3, 0, 1.5).finished();
  const VectorXd lo = (VectorXd(2) << -0.4, -kInf).finished(), hi = VectorXd::Constant(2, 0.4);
  DiscretisationOptions o;
  o.Ts = 0.05;
  const DiscreteController c = prepare(k, lo, hi, AntiWindup::Hanus, {}, o, 0.0, "pi_lead");
  for (const int input : {0, 1}) {
    StateSpaceController ref(c);
    for (int i = 0; i < 20; ++i) ref.step((VectorXd(2) << 0.05, -0.02).finished());
    const VectorXd x = ref.state();
    VectorXd e = (VectorXd(2) << 0.05, -0.02).finished();
    e[input] = 1e20;
    const VectorXd u = ref.step(e);
    // The realisable error: the outputs the spike reaches are at their limits, the others
    // keep their D e row: solve D e_r = w_r (2x2, Cramer) and x+ = A x + B e_r in long double.
    const auto& s = c.sys;
    Real w_r[2];
    for (int i = 0; i < 2; ++i) {
      Real cx = 0, de = 0;
      for (int j = 0; j < 3; ++j) cx += static_cast<Real>(s.C(i, j)) * x[j];
      for (int j = 0; j < 2; ++j) de += static_cast<Real>(s.D(i, j)) * e[j];
      const bool clipped = u[i] == lo[i] || u[i] == hi[i];
      w_r[i] = clipped ? u[i] - cx : de;
    }
    const Real det =
        static_cast<Real>(s.D(0, 0)) * s.D(1, 1) - static_cast<Real>(s.D(0, 1)) * s.D(1, 0);
    const Real e_r[2] = {(w_r[0] * s.D(1, 1) - w_r[1] * s.D(0, 1)) / det,
                         (w_r[1] * s.D(0, 0) - w_r[0] * s.D(1, 0)) / det};
    for (int i = 0; i < 3; ++i) {
      Real next = 0;
      for (int j = 0; j < 3; ++j) next += static_cast<Real>(s.A(i, j)) * x[j];
      for (int j = 0; j < 2; ++j) next += static_cast<Real>(s.B(i, j)) * e_r[j];
      EXPECT_NEAR(ref.state()[i], static_cast<double>(next),
                  1e-12 * std::max(1.0, std::fabs(static_cast<double>(next))))
          << input << " " << i;
    }
  }
}

TEST(ExportSpike, ObserverFormTakesTheSpikeExactlyWhereTheLawDoes) {
  // D = 0: v = C x does not see e, the spike enters only through B e (the estimator's own
  // response, linear in e: the state is large because the law says so), computed exactly.
  lti::StateSpace k;
  k.A = (MatrixXd(2, 2) << 0.9, 0.1, 0, 0.8).finished();
  k.B = (MatrixXd(2, 1) << 0, 0.3).finished();
  k.C = (MatrixXd(1, 2) << 4, 1.5).finished();
  k.D = MatrixXd::Zero(1, 1);
  k.Ts = 0.1;
  const DiscreteController c = prepare(k, VectorXd::Constant(1, -0.2), VectorXd::Constant(1, 0.2),
                                       AntiWindup::Observer, {}, {}, 0.0, "sp");
  StateSpaceController ref(c);
  for (int i = 0; i < 30; ++i) ref.step(VectorXd::Constant(1, 0.5));  // saturated
  const VectorXd x = ref.state();
  ref.step(VectorXd::Constant(1, -1e20));
  for (int i = 0; i < 2; ++i) {
    Real cx = 0;
    for (int j = 0; j < 2; ++j) cx += static_cast<Real>(c.sys.C(0, j)) * x[j];
    const Real u = std::fmax(-0.2L, std::fmin(0.2L, cx));
    Real next = static_cast<Real>(c.sys.B(i, 0)) * -1e20L +
                static_cast<Real>(c.anti_windup(i, 0)) * (u - cx);
    for (int j = 0; j < 2; ++j) next += static_cast<Real>(c.sys.A(i, j)) * x[j];
    EXPECT_NEAR(ref.state()[i], static_cast<double>(next),
                1e-12 * std::fabs(static_cast<double>(next)) + 1e-12)
        << i;
  }
}

TEST(ExportSpike, AFiniteInputWhoseProductOverflowsHoldsTheOutput) {
  // 1e308 through a gain of 4 overflows the scalar: the output is held, kStatusNonFiniteOutput.
  lti::StateSpace g = lti::StateSpace::gain(MatrixXd::Constant(1, 1, 4.0), 0.1);
  StateSpaceController k(prepare(g, VectorXd::Constant(1, -kInf), VectorXd::Constant(1, kInf),
                                 AntiWindup::None, {}, {}, 0.0, "g"));
  EXPECT_EQ(k.step(VectorXd::Constant(1, 0.25))[0], 1.0);
  EXPECT_EQ(k.step(VectorXd::Constant(1, 1e308))[0], 1.0);
  EXPECT_EQ(k.status(), kStatusNonFiniteOutput);
}

// PID loops (synthesis::PidController, which the generated PID code reproduces; its self-test
// replays a 1e20 measurement spike in float and double). Back-calculation tracks with
// L = Ts/Tt on v_sat - v, whose law alone answers a spike Y with an integral proportional to Y;
// in a clipped sample no state then moves by more than the span S the loop can realise
// (pid_controller.hpp). Hand-computed for a PI (Kp 0.5, Ki 2, Ts 0.1, backward Euler,
// Tt = Ti = 0.25 s, limits [-1, 1] so S = 2, r = 0, I = 0): tracking gives
// I = -Ki Ts Y - (Ts/Tt) (v - v_sat) = 0.08 Y - 0.4 for v = -(Kp + Ki Ts) Y clipped at -1, and the
// limit puts it at I_prev + S = 2; on the next ordinary sample v = 2 is clipped at 1 and tracking
// gives 2 - 0.4 (2 - 1) = 1.6. Clamping leaves the integral where it was. With Kd = 0.1 and
// Tf = 0.05 (a_d = 1/3, b_d = 2/3) the spike moves D to -S and I to +S, and its fall, D by
// +b_d Y clipped at +1, moves both back by S: the loop is exactly where it was before the spike.
synthesis::PidController spike_pid(const std::string& anti_windup, double Kd = 0.0) {
  const nlohmann::json j = nlohmann::json::parse(
      R"({"type":"pid","Ts":0.1,"discretisation":"backward_euler","actuators":["delta_s"],)"
      R"("loops":[{"name":"depth","measurement":"z","reference":"z_ref","output":"delta_s",)"
      R"("Kp":0.5,"Ki":2,"Kd":)" +
      std::to_string(Kd) + R"(,"Tf":)" + (Kd > 0.0 ? "0.05" : "0") +
      R"(,"u_min":-1,"u_max":1,"Tt":0.25,"anti_windup":")" + anti_windup + "\"}]}");
  return synthesis::PidController(synthesis::pid_controller_config_from_json(j, "spike_pid"));
}

TEST(ExportSpike, PidStatesMoveByAtMostTheRealisableSpanInASpike) {
  const VectorXd zero = VectorXd::Zero(1);
  for (const double Y : {1e20, 1e8, -1e20}) {
    SCOPED_TRACE(Y);
    const double clip = Y > 0 ? -1.0 : 1.0, sign = Y > 0 ? 1.0 : -1.0;
    synthesis::PidController bc = spike_pid("back_calculation");
    ASSERT_EQ(bc.realisable_spans()[0], 2.0);
    bc.step(zero, zero);
    EXPECT_EQ(bc.step(zero, VectorXd::Constant(1, Y))[0], clip);
    EXPECT_EQ(bc.integrators()[0], 2.0 * sign);  // I_prev + S
    EXPECT_EQ(bc.step(zero, zero)[0], -clip);    // I alone, clipped at the other limit
    EXPECT_NEAR(bc.integrators()[0], 1.6 * sign, 1e-15);
    synthesis::PidController cl = spike_pid("clamping");
    cl.step(zero, VectorXd::Constant(1, 0.1));
    const double before = cl.integrators()[0];
    cl.step(zero, VectorXd::Constant(1, Y));
    EXPECT_EQ(cl.integrators()[0], before);
    synthesis::PidController pid = spike_pid("back_calculation", 0.1);
    pid.step(zero, zero);
    EXPECT_EQ(pid.step(zero, VectorXd::Constant(1, Y))[0], clip);
    EXPECT_EQ(pid.integrators()[0], 2.0 * sign);
    EXPECT_EQ(pid.step(zero, zero)[0], -clip);  // the fall
    EXPECT_EQ(pid.integrators()[0], 0.0);
    EXPECT_EQ(pid.step(zero, zero)[0], 0.0);  // as before the spike: I = D = 0
    EXPECT_EQ(pid.loop_outputs()[0], 0.0);
  }
}

// Tracking within the actuator range is the law's own: a long saturated stretch (a large
// setpoint step, no spike) ends with I where the tracking law puts it, v_sat - Kp e in the limit
// t >> Tt, as long as that lies within one span of v_sat (here 0.7, inside [-1, 3]).
TEST(ExportSpike, PidTrackingInsideTheSpanIsUnchanged) {
  synthesis::PidController bc = spike_pid("back_calculation");
  const VectorXd r = VectorXd::Constant(1, 1.5), y = VectorXd::Zero(1);
  for (int k = 0; k < 200; ++k) EXPECT_EQ(bc.step(r, y)[0], 1.0);
  // Fixed point of I = I + Ki Ts e - (Ts/Tt) (Kp e + I + Ki Ts e - 1): I = 1 - Kp e - Ki Ts e +
  // (Tt/Ts) Ki Ts e = 1 - 0.75 - 0.3 + 0.75 = 0.7 (the back-calculated integrator, 1/(1 - 0.6)
  // convergence per sample).
  EXPECT_NEAR(bc.integrators()[0], 0.7, 1e-12);
}

// MPC with the offset-free observer (`keelson design`'s depth loop, the reference the generated
// MPC reproduces): a 1e20 measurement moves the estimate by L y (the filter is linear: Kalman's
// law), the QP keeps the command within its hard bounds, every sample stays finite.
TEST(ExportSpike, MpcWithObserverKeepsItsCommandWithinTheBounds) {
  std::ifstream in(std::string(KEELSON_SOURCE_DIR) +
                   "/tests/export/mpc_observer_depth_controller.json");
  const MpcLoop loop = read_mpc_loop(nlohmann::json::parse(in), "mpc");
  ASSERT_TRUE(loop.observer.has_value());
  const auto& s = loop.mpc.spec();
  const auto measurements = loop.observer->gain().cols();
  MpcReference ref(loop);
  const VectorXd r = VectorXd::Zero(s.plant.num_outputs());
  for (int k = 0; k < 30; ++k) {
    VectorXd y = VectorXd::Constant(measurements, 0.1);
    if (k == 10) y[0] = 1e20;
    const VectorXd u = ref.step(y, r);
    ASSERT_TRUE(u.allFinite()) << k;
    for (Eigen::Index i = 0; i < u.size(); ++i) {
      EXPECT_GE(u[i], s.u_min[i]) << k;
      EXPECT_LE(u[i], s.u_max[i]) << k;
    }
  }
}

// The generated MPC with observer (the committed header of that controller, compiled in) under
// the same spike, in double (1e20) and float (1e8): every command finite and within the hard
// bounds, the QP never left with a non-finite solution; in double each command equals the library
// reference's to 1e-9 rad (the same QP, solved by the same source).
template <typename Scalar>
void replay_generated_mpc_spike(double spike, double tolerance) {
  std::ifstream in(std::string(KEELSON_SOURCE_DIR) +
                   "/tests/export/mpc_observer_depth_controller.json");
  const MpcLoop loop = read_mpc_loop(nlohmann::json::parse(in), "mpc");
  const auto& s = loop.mpc.spec();
  MpcReference ref(loop);
  mpc_observer_depth::Controller<Scalar> k;
  using K = mpc_observer_depth::Controller<Scalar>;
  ASSERT_EQ(K::kNumMeasurements, loop.observer->gain().cols());
  typename K::Reference r{};
  for (int n = 0; n < 30; ++n) {
    SCOPED_TRACE(n);
    typename K::Measurement y{};
    VectorXd y_ref = VectorXd::Constant(K::kNumMeasurements, 0.1);
    for (int i = 0; i < K::kNumMeasurements; ++i) y[i] = Scalar(0.1);
    if (n == 10) y[0] = Scalar(spike), y_ref[0] = spike;
    const auto& u = k.step(y, r);
    const VectorXd u_ref = ref.step(y_ref, VectorXd::Zero(K::kNumOutputs));
    EXPECT_EQ(k.status() & mpc_observer_depth::kStatusNonFiniteOutput, 0u);
    for (int i = 0; i < K::kNumInputs; ++i) {
      ASSERT_TRUE(std::isfinite(u[i]));
      EXPECT_GE(u[i], Scalar(s.u_min[i]));
      EXPECT_LE(u[i], Scalar(s.u_max[i]));
      if (tolerance > 0.0) {
        EXPECT_NEAR(u[i], u_ref[i], tolerance);
      }
    }
  }
}

TEST(ExportSpike, GeneratedMpcWithObserverKeepsItsCommandWithinTheBounds) {
  replay_generated_mpc_spike<double>(1e20, 1e-9);
  replay_generated_mpc_spike<float>(1e8, 0.0);
}

}  // namespace
}  // namespace keelson::exporting
