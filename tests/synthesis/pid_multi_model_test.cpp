// One PID tuned against several models at once (synthesis::tune_pid_multi_model, issue #28
// item 5), checked by means independent of the tuner: M_S on every model by a dense sweep of the
// closed-form frequency response, the load-step IAE of every model by an RK4 simulation of the
// closed-loop ODE written here, and the optimality relations any correct worst-case tuning obeys
// (its cost is at least every model's own single-model optimum; the nominal design it replaces
// violates the bound on another model; the mean design wins on the mean and loses on the worst).
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>

#include <gtest/gtest.h>

#include "keelson/common/error.hpp"
#include "keelson/lti/lti.hpp"
#include "keelson/synthesis/pid.hpp"
#include "keelson/synthesis/robustness.hpp"

namespace keelson::synthesis {
namespace {

using Complex = std::complex<double>;

// k / ((tau s + 1)(0.5 s + 1)(0.25 s + 1)): the gain and slowest lag vary over the family.
struct Lags {
  double k, tau;
};
const std::vector<Lags> kFamily = {{1.0, 1.0}, {2.0, 1.5}, {0.6, 0.7}};

ProcessModel process(const Lags& l) {
  return {.gain = l.k, .time_constants = {l.tau, 0.5, 0.25}};
}

std::vector<PidPlant> plants(const std::vector<Lags>& family) {
  std::vector<PidPlant> out;
  for (const Lags& l : family)
    out.push_back({"k " + std::to_string(l.k) + " tau " + std::to_string(l.tau),
                   realize(process(l)), process(l)});
  return out;
}

// max |1/(1 + G C)| over 40 000 log-spaced frequencies, G and C in closed form.
double swept_peak_sensitivity(const Lags& l, const Pid& k) {
  double ms = 0.0;
  for (double w : log_frequencies(1e-4, 1e4, 40000)) {
    const Complex s(0.0, w);
    const Complex G = l.k / ((l.tau * s + 1.0) * (0.5 * s + 1.0) * (0.25 * s + 1.0));
    const Complex C = k.Kp + k.Ki / s + k.Kd * s / (k.Tf * s + 1.0);
    ms = std::max(ms, std::abs(1.0 / (1.0 + G * C)));
  }
  return ms;
}

// IAE of e = r - y for a unit step of the setpoint r or of a load d at the plant input, with a
// PI u = Kp (b r - y) + Ki z, z' = r - y, by classical RK4 on the lag chain
// x1' = (k (u + d) - x1)/tau, x2' = (x1 - x2)/0.5, y' = x3' = (x2 - x3)/0.25 and the trapezoid
// rule on |e| (h = 1 ms).
double simulated_iae(const Lags& l, const Pid& k, double t_final, double r, double d) {
  using State = std::array<double, 4>;
  auto f = [&](const State& x) {
    const double u = k.Kp * (k.b * r - x[2]) + k.Ki * x[3];
    return State{(l.k * (u + d) - x[0]) / l.tau, (x[0] - x[1]) / 0.5, (x[1] - x[2]) / 0.25,
                 r - x[2]};
  };
  auto axpy = [](const State& x, double a, const State& dx) {
    return State{x[0] + a * dx[0], x[1] + a * dx[1], x[2] + a * dx[2], x[3] + a * dx[3]};
  };
  const double h = 1e-3;
  State x{};
  double iae = 0.0;
  for (int n = 0; n * h < t_final - 1e-12; ++n) {
    const State k1 = f(x), k2 = f(axpy(x, h / 2, k1)), k3 = f(axpy(x, h / 2, k2)),
                k4 = f(axpy(x, h, k3));
    const double e0 = r - x[2];
    for (int i = 0; i < 4; ++i) x[i] += h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    iae += 0.5 * h * (std::abs(e0) + std::abs(r - x[2]));
  }
  return iae;
}

// The objective of pi_options: load IAE + setpoint IAE. (The load IAE alone of a PI that does
// not overshoot is 1/Ki on every plant, the integral of e being d/Ki: the models would not
// differ.)
double simulated_objective(const Lags& l, const Pid& k, double t_final) {
  return simulated_iae(l, k, t_final, 0.0, 1.0) + simulated_iae(l, k, t_final, 1.0, 0.0);
}

PidTuningOptions pi_options() {
  PidTuningOptions o;
  o.structure = PidStructure::PI;
  o.max_peak_sensitivity = 1.4;
  o.global_evaluations = 300;
  o.setpoint_weight = 1.0;
  o.t_final = 60.0;  // common horizon: every model's responses have settled
  return o;
}

double worst(const MultiModelPidResult& r) {
  double w = 0.0;
  for (const auto& m : r.models) w = std::max(w, m.evaluation.objective);
  return w;
}
double mean(const MultiModelPidResult& r) {
  double s = 0.0;
  for (const auto& m : r.models) s += m.evaluation.objective;
  return s / static_cast<double>(r.models.size());
}

TEST(PidMultiModel, OneControllerMeetsTheBoundOnEveryModelAndBeatsNoModelsOwnOptimum) {
  const PidTuningOptions o = pi_options();
  const MultiModelPidResult r = tune_pid_multi_model(plants(kFamily), o);
  ASSERT_EQ(r.models.size(), kFamily.size());
  double own_worst = 0.0;
  bool nominal_violates = false;
  const PidTuningResult nominal = tune_pid(realize(process(kFamily[0])), process(kFamily[0]), o);
  for (size_t i = 0; i < kFamily.size(); ++i) {
    const double ms = swept_peak_sensitivity(kFamily[i], r.pid);
    EXPECT_LE(ms, 1.4 * (1.0 + 1e-3)) << r.models[i].name;
    const double iae = simulated_objective(kFamily[i], r.pid, o.t_final);
    EXPECT_NEAR(r.models[i].evaluation.objective, iae, 5e-3 * iae) << r.models[i].name;
    const PidTuningResult own = tune_pid(realize(process(kFamily[i])), process(kFamily[i]), o);
    own_worst = std::max(own_worst, own.evaluation.objective);
    nominal_violates = nominal_violates || swept_peak_sensitivity(kFamily[i], nominal.pid) > 1.41;
    std::cout << "  " << r.models[i].name << ": M_S " << ms << ", IAE " << iae << " (own optimum "
              << own.evaluation.objective << ")\n";
  }
  EXPECT_NEAR(r.cost, worst(r), 1e-12);
  // A lower bound: the worst case can be no better than the hardest model tuned alone.
  EXPECT_GE(r.cost, own_worst * (1.0 - 1e-3));
  // The single-point tuning it replaces fails another model's bound: else the test proves nothing.
  EXPECT_TRUE(nominal_violates);
  std::cout << "  worst-case PI: Kp " << r.pid.Kp << " Ki " << r.pid.Ki << ", cost " << r.cost
            << " (" << r.message << ")\n";

  const MultiModelPidResult m = tune_pid_multi_model(plants(kFamily), o, MultiModelCost::mean);
  EXPECT_NEAR(m.cost, mean(m), 1e-12);
  EXPECT_LE(mean(m), mean(r) * (1.0 + 1e-3));  // each design wins on its own criterion
  EXPECT_LE(worst(r), worst(m) * (1.0 + 1e-3));
  for (size_t i = 0; i < kFamily.size(); ++i)
    EXPECT_LE(swept_peak_sensitivity(kFamily[i], m.pid), 1.4 * (1.0 + 1e-3));
  std::cout << "  mean PI: Kp " << m.pid.Kp << " Ki " << m.pid.Ki << ", mean " << mean(m)
            << " worst " << worst(m) << "; worst-case design: mean " << mean(r) << "\n";
}

// Copies of one model are one model: the same gains as tune_pid on it.
TEST(PidMultiModel, CopiesOfOneModelGiveTheSingleModelTuning) {
  const PidTuningOptions o = pi_options();
  const PidTuningResult single = tune_pid(realize(process(kFamily[1])), process(kFamily[1]), o);
  const MultiModelPidResult r = tune_pid_multi_model(plants({kFamily[1], kFamily[1]}), o);
  EXPECT_NEAR(r.pid.Kp, single.pid.Kp, 1e-9 * std::abs(single.pid.Kp));
  EXPECT_NEAR(r.pid.Ki, single.pid.Ki, 1e-9 * std::abs(single.pid.Ki));
  EXPECT_NEAR(r.cost, single.evaluation.objective, 1e-9 * single.evaluation.objective);
}

TEST(PidMultiModel, ModelsOfOppositeGainSignAreRefused) {
  std::vector<PidPlant> p = plants({kFamily[0], {-1.0, 1.0}});
  EXPECT_THROW(tune_pid_multi_model(p, pi_options()), InputError);
  EXPECT_THROW(tune_pid_multi_model({}, pi_options()), InputError);
  PidTuningOptions with_delay = pi_options();
  with_delay.delay = 0.5;  // a model's delay is PidPlant::delay
  EXPECT_THROW(tune_pid_multi_model(plants(kFamily), with_delay), InputError);
}

// A negative-gain family is tuned as -G: the gains come back negated and the bound holds.
TEST(PidMultiModel, NegativeGainModelsGetNegativeGains) {
  std::vector<PidPlant> p = plants({kFamily[0], kFamily[2]});
  for (PidPlant& m : p) {
    m.G.C = -m.G.C;
    m.process.gain = -m.process.gain;
  }
  const MultiModelPidResult r = tune_pid_multi_model(p, pi_options());
  EXPECT_LT(r.pid.Kp, 0.0);
  EXPECT_LT(r.pid.Ki, 0.0);
  Pid flipped = r.pid;
  flipped.Kp = -flipped.Kp;
  flipped.Ki = -flipped.Ki;
  EXPECT_LE(swept_peak_sensitivity(kFamily[0], flipped), 1.4 * (1.0 + 1e-3));
  EXPECT_LE(swept_peak_sensitivity(kFamily[2], flipped), 1.4 * (1.0 + 1e-3));
}

// Each model keeps its own delay (exact in M_S): e^{-theta s} with theta 0.2 and 1.0 on the same
// lags. The result meets M_S on the longer delay by a closed-form sweep with that delay, which a
// tuning for the short delay alone does not.
TEST(PidMultiModel, EachModelKeepsItsOwnDelay) {
  std::vector<PidPlant> p = plants({kFamily[0], kFamily[0]});
  p[0].delay = 0.2;
  p[1].delay = 1.0;
  p[1].name = "long delay";
  const MultiModelPidResult r = tune_pid_multi_model(p, pi_options());
  auto ms_with_delay = [](const Pid& k, double theta) {
    double ms = 0.0;
    for (double w : log_frequencies(1e-4, 1e3, 40000)) {
      const Complex s(0.0, w);
      const Complex G = std::exp(-s * theta) / ((s + 1.0) * (0.5 * s + 1.0) * (0.25 * s + 1.0));
      ms = std::max(ms, std::abs(1.0 / (1.0 + G * (k.Kp + k.Ki / s))));
    }
    return ms;
  };
  EXPECT_LE(ms_with_delay(r.pid, 1.0), 1.4 * (1.0 + 1e-3));
  EXPECT_LE(ms_with_delay(r.pid, 0.2), 1.4 * (1.0 + 1e-3));
  PidTuningOptions short_only = pi_options();
  short_only.delay = 0.2;
  const PidTuningResult s = tune_pid(p[0].G, p[0].process, short_only);
  EXPECT_GT(ms_with_delay(s.pid, 1.0), 1.45);
}

TEST(PidMultiModel, InfeasibleNamesTheModelViolatedMost) {
  std::vector<PidPlant> p = plants(kFamily);
  PidTuningOptions o = pi_options();
  o.max_peak_sensitivity = 1.01;  // nearly unreachable with integral action
  o.decay_margin = 2.0;           // and faster than the slow models allow
  try {
    tune_pid_multi_model(p, o);
    FAIL() << "expected NumericalError";
  } catch (const NumericalError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("no gains found"), std::string::npos) << m;
    EXPECT_NE(m.find("on model '"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace keelson::synthesis
