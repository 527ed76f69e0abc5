// Identification of the MMG parameters (parameters.hpp, mmg_captive.hpp, output_error.hpp on an
// `mmg` vehicle). Oracles: data made by the built-in kvlcc2-mmg (Yasukawa & Yoshimura 2015
// coefficients), so the true values are known; the captive fit recovers them exactly from exact
// data (the regression is linear in them), its standard errors match the scatter of 400 seeded
// noisy refits; the output-error fit recovers them from zig-zags simulated by Dormand-Prince (the
// fit integrates by RK4) and its standard errors match the scatter of seeded noisy refits; the
// parameter plumbing is checked against a second path (a vehicle edited by set_parameter).
// Cost: about 10 s (the output-error refits).
#include <cmath>
#include <iostream>
#include <random>

#include <gtest/gtest.h>

#include "keelson/common/error.hpp"
#include "keelson/identification/mmg_captive.hpp"
#include "keelson/identification/output_error.hpp"
#include "keelson/modeling/model_impl.hpp"
#include "keelson/modeling/parameters.hpp"
#include "keelson/modeling/simulation.hpp"
#include "support/trial.hpp"

namespace keelson::identification {
namespace {

using modeling::Model;
using modeling::Vehicle;
const double kDeg = M_PI / 180.0;

double value(const Vehicle& v, const std::string& name) {
  return *modeling::parameter_value(v, name);
}

TEST(MmgParameters, AreNamedAsInThePaperAndReadAndWritten) {
  Vehicle v = modeling::load_vehicle("kvlcc2-mmg");
  const std::vector<std::string> names = modeling::fit_parameter_names(v);
  ASSERT_EQ(names.size(), static_cast<size_t>(modeling::kMmgParameterCount));  // no coefficients
  EXPECT_EQ(names.front(), "mmg.R_0");
  EXPECT_EQ(names.back(), "mmg.f_alpha");
  EXPECT_EQ(value(v, "mmg.Y_v"), -0.315);
  EXPECT_EQ(value(v, "mmg.x_H_prime"), -0.464);
  // f_alpha by Fujii at Lambda = 1.827: 6.13 * 1.827 / 4.077 (the paper's 2.747).
  EXPECT_NEAR(value(v, "mmg.f_alpha"), 6.13 * 1.827 / (1.827 + 2.25), 1e-15);
  ASSERT_TRUE(modeling::set_parameter(v, "mmg.f_alpha", 3.0));
  EXPECT_NEAR(v.mmg->aspect_ratio, 2.25 * 3.0 / 3.13, 1e-15);
  EXPECT_NEAR(value(v, "mmg.f_alpha"), 3.0, 1e-14);
  EXPECT_FALSE(modeling::set_parameter(v, "mmg.f_alpha", 6.5));  // beyond Fujii's limit 6.13
  ASSERT_TRUE(modeling::set_parameter(v, "mmg.N_r", -0.06));
  EXPECT_EQ(v.mmg->hull.N_r, -0.06);
  EXPECT_FALSE(modeling::parameter_value(v, "mmg.X_uu"));
  EXPECT_FALSE(modeling::parameter_value(modeling::load_vehicle("remus100"), "mmg.Y_v"));
  EXPECT_EQ(modeling::fit_parameter_index(v, "mmg.t_R"), modeling::kMmgt_R);
}

TEST(MmgParameters, TheUncertaintySectionNamesThem) {
  std::string text = modeling::vehicle_to_yaml(modeling::load_vehicle("kvlcc2-mmg"));
  text +=
      "uncertainty:\n  covariance:\n    names: [mmg.Y_v, mmg.N_r]\n"
      "    matrix: [[1.0e-4, 1.0e-6], [1.0e-6, 4.0e-6]]\n"
      "  standard_deviation: {mmg.a_H: 0.02}\n  bounds: {mmg.N_r: {max: 0}}\n";
  const Vehicle v = modeling::parse_vehicle(text, "k.yaml");
  EXPECT_EQ(v.uncertainty.names, (std::vector<std::string>{"mmg.Y_v", "mmg.N_r"}));
  ASSERT_EQ(v.uncertainty.standard_deviations.size(), 1u);
  EXPECT_EQ(v.uncertainty.standard_deviations[0].first, "mmg.a_H");
  // Round trip through the writer.
  const Vehicle w = modeling::parse_vehicle(modeling::vehicle_to_yaml(v), "w.yaml");
  EXPECT_EQ(w.uncertainty.names, v.uncertainty.names);
  EXPECT_EQ(w.uncertainty.covariance, v.uncertainty.covariance);
  // A bound the vehicle's own value violates, and a name the section does not have.
  std::string bad = text;
  bad.replace(bad.find("{max: 0}"), 8, "{max: -0.1}");
  try {
    modeling::parse_vehicle(bad, "k.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("uncertainty.bounds.mmg.N_r"), std::string::npos)
        << e.what();
  }
  bad = text;
  bad.replace(bad.find("mmg.a_H: 0.02"), 13, "mmg.Y_q: 0.02");
  try {
    modeling::parse_vehicle(bad, "k.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'mmg.Y_q' is neither"), std::string::npos) << e.what();
  }
}

// derivative_with_coefficients with the parameter vector equals the derivative of a vehicle
// edited by set_parameter (the section read back), and its Jet derivative equals central
// differences.
TEST(MmgParameters, TheModelReadsThemFromTheParameterVector) {
  const Model m = modeling::load_model("kvlcc2-mmg");
  std::vector<double> theta = modeling::fit_parameter_values(m.vehicle());
  const int i = modeling::fit_parameter_index(m.vehicle(), "mmg.N_r");
  const int j = modeling::fit_parameter_index(m.vehicle(), "mmg.f_alpha");
  theta[i] = -0.07;
  theta[j] = 2.2;
  Vehicle edited = m.vehicle();
  modeling::set_parameter(edited, "mmg.N_r", -0.07);
  modeling::set_parameter(edited, "mmg.f_alpha", 2.2);
  const Eigen::VectorXd x = m.state_vector({{"u", 1.1}, {"v", -0.08}, {"r", 0.02}, {"delta", 0.3}});
  const Eigen::VectorXd u = m.input_vector({{"n", 10.0}, {"delta", 0.3}});
  Eigen::VectorXd xdot(m.num_states());
  m.derivative_with_coefficients<double>(x.data(), u.data(), theta.data(), {}, xdot.data());
  const Eigen::VectorXd reference = Model(edited).derivative(x, u);
  EXPECT_LT((xdot - reference).norm(), 1e-12 * reference.norm());
  EXPECT_GT((xdot - m.derivative(x, u)).norm(), 1e-4);  // the edit matters

  using Jet = ceres::Jet<double, 2>;
  std::vector<Jet> tj(theta.begin(), theta.end()), xj(x.data(), x.data() + x.size()),
      uj(u.data(), u.data() + u.size()), dj(x.size());
  tj[i].v[0] = 1.0;
  tj[j].v[1] = 1.0;
  m.derivative_with_coefficients<Jet>(xj.data(), uj.data(), tj.data(), {}, dj.data());
  for (int k : {i, j}) {
    const double h = 1e-6;
    std::vector<double> p = theta, q = theta;
    p[k] += h;
    q[k] -= h;
    Eigen::VectorXd a(m.num_states()), b(m.num_states());
    m.derivative_with_coefficients<double>(x.data(), u.data(), p.data(), {}, a.data());
    m.derivative_with_coefficients<double>(x.data(), u.data(), q.data(), {}, b.data());
    const Eigen::VectorXd fd = (a - b) / (2 * h);
    for (int s = 0; s < m.num_states(); ++s)
      EXPECT_NEAR(dj[s].v[k == i ? 0 : 1], fd[s], 1e-7 * (1.0 + std::fabs(fd[s]))) << s;
  }
}

// Mean and scatter (sample standard deviation) of each column of the refits' estimates, and the
// mean of their reported standard errors.
struct Scatter {
  Eigen::VectorXd mean, sd, se;
};
Scatter scatter(const Eigen::MatrixXd& values, const Eigen::VectorXd& se_sum) {
  const auto reps = static_cast<double>(values.rows());
  Scatter s;
  s.mean = values.colwise().mean().transpose();
  s.sd = ((values.rowwise() - s.mean.transpose()).array().square().colwise().sum() / (reps - 1.0))
             .sqrt()
             .transpose();
  s.se = se_sum / reps;
  return s;
}

// --- captive -------------------------------------------------------------------------------

// A static test of the HMRI kind (U = 1.17 m/s, n = 9.9 rps, r = 0) measured on kvlcc2-mmg: the
// total force, the rudder's own force (-F_N sin delta, -F_N cos delta) and the thrust.
MmgCaptiveSample captive_sample(const Model& m, double beta, double delta) {
  const double U = 1.17;
  MmgCaptiveSample s;
  s.total.x =
      m.state_vector({{"u", U * std::cos(beta)}, {"v", -U * std::sin(beta)}, {"delta", delta}});
  s.total.u = m.input_vector({{"n", 9.9}, {"delta", delta}});
  s.total.force = captive_force(m, s.total.x, s.total.u);
  const auto parts = m.force_breakdown(s.total.x, s.total.u);
  const modeling::Mmg& p = *m.vehicle().mmg;
  const double FN = -parts.at("mmg_rudder")[1] / ((1.0 + p.a_H) * std::cos(delta));
  s.R_X = -FN * std::sin(delta);
  s.R_Y = -FN * std::cos(delta);
  s.thrust = parts.at("mmg_propeller")[0] / (1.0 - p.t_P);
  return s;
}

std::vector<MmgCaptiveSample> captive_matrix(const Model& m) {
  std::vector<MmgCaptiveSample> out;
  for (int b = -20; b <= 20; b += 2) out.push_back(captive_sample(m, b * kDeg, 0.0));
  for (int d = -35; d <= 35; d += 5)
    if (d != 0) out.push_back(captive_sample(m, 0.0, d * kDeg));
  for (int b : {-10, -5, 5, 10})
    for (int d : {-20, -10, 10, 20}) out.push_back(captive_sample(m, b * kDeg, d * kDeg));
  return out;
}

Vehicle perturbed(const Vehicle& v, const std::vector<std::string>& names, double factor) {
  Vehicle w = v;
  for (const auto& n : names) modeling::set_parameter(w, n, factor * value(v, n));
  return w;
}

TEST(MmgCaptive, RecoversThePublishedParametersFromExactData) {
  const Model truth = modeling::load_model("kvlcc2-mmg");
  const std::vector<MmgCaptiveSample> samples = captive_matrix(truth);
  const std::vector<std::string>& free = kMmgCaptiveParameters;
  const Model start(perturbed(truth.vehicle(), free, 1.3));
  const MmgCaptiveFit fit = fit_mmg_captive(start, samples, {free, {}});
  ASSERT_TRUE(fit.estimate.identifiable()) << fit.estimate.warnings.size();
  for (size_t k = 0; k < free.size(); ++k) {
    const double t = value(truth.vehicle(), free[k]);
    EXPECT_NEAR(fit.estimate.values[static_cast<Eigen::Index>(k)], t, 1e-8 * std::fabs(t))
        << free[k];
    EXPECT_NEAR(value(fit.vehicle, free[k]), t, 1e-8 * std::fabs(t)) << free[k];
  }
  // The covariance is in the vehicle's uncertainty section, by name.
  EXPECT_EQ(fit.vehicle.uncertainty.names, free);
  EXPECT_EQ(fit.channels, (std::vector<std::string>{"X", "Y", "N", "F_N"}));
}

// Noise on the measured forces (X, Y: 0.3 N, N: 1 N m, the rudder force 0.02 N): the mean of 400
// refits lies within 4 standard errors of the mean of the truth, and the scatter of the estimates
// equals the mean reported standard error within 15 % (the sampling error of a standard
// deviation from 400 draws is 3.5 %; the rudder-force noise in the regressors adds a little).
TEST(MmgCaptive, StandardErrorsMatchTheScatterOfNoisyRefits) {
  const Model truth = modeling::load_model("kvlcc2-mmg");
  const std::vector<MmgCaptiveSample> exact = captive_matrix(truth);
  const std::vector<std::string> free = {"mmg.Y_v",       "mmg.Y_vvv", "mmg.N_v",    "mmg.a_H",
                                         "mmg.x_H_prime", "mmg.t_R",   "mmg.f_alpha"};
  std::mt19937 rng(24);
  std::normal_distribution<double> g(0.0, 1.0);
  const int reps = 400;
  const auto p = static_cast<Eigen::Index>(free.size());
  Eigen::MatrixXd values(reps, p);
  Eigen::VectorXd se_sum = Eigen::VectorXd::Zero(p);
  for (int k = 0; k < reps; ++k) {
    std::vector<MmgCaptiveSample> s = exact;
    for (auto& x : s) {
      x.total.force[0] += 0.3 * g(rng);
      x.total.force[1] += 0.3 * g(rng);
      x.total.force[5] += 1.0 * g(rng);
      x.R_X += 0.02 * g(rng);
      x.R_Y += 0.02 * g(rng);
    }
    const MmgCaptiveFit fit = fit_mmg_captive(truth, s, {free, {}});
    values.row(k) = fit.estimate.values.transpose();
    se_sum += fit.estimate.standard_errors;
  }
  const Scatter st = scatter(values, se_sum);
  for (Eigen::Index j = 0; j < p; ++j) {
    const double mean = st.mean[j], sd = st.sd[j], se = st.se[j];
    const double t = value(truth.vehicle(), free[static_cast<size_t>(j)]);
    EXPECT_NEAR(mean, t, 4.0 * sd / std::sqrt(reps)) << free[static_cast<size_t>(j)];
    std::cout << free[static_cast<size_t>(j)] << ": scatter " << sd << ", standard error " << se
              << "\n";
    EXPECT_NEAR(sd / se, 1.0, 0.15) << free[static_cast<size_t>(j)];
  }
}

TEST(MmgCaptive, RefusesWhatStaticTestsCannotGive) {
  const Model m = modeling::load_model("kvlcc2-mmg");
  const std::vector<MmgCaptiveSample> samples = captive_matrix(m);
  auto expect = [&](const std::vector<MmgCaptiveSample>& s, const std::vector<std::string>& free,
                    const std::string& what) {
    try {
      fit_mmg_captive(m, s, {free, {}});
      FAIL() << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expect(samples, {"mmg.N_r"}, "'mmg.N_r' cannot be fitted from static captive tests");
  expect(samples, {"mmg.Y_v", "mmg.Y_v"}, "listed twice");
  expect({}, {"mmg.Y_v"}, "no samples");
  std::vector<MmgCaptiveSample> no_rudder = samples;
  no_rudder[3].R_Y = std::nan("");
  expect(no_rudder, {"mmg.Y_v"}, "sample 4 has no rudder force");
  std::vector<MmgCaptiveSample> no_N = samples;
  no_N[0].total.force[5] = std::nan("");
  expect(no_N, {"mmg.N_v"}, "sample 1 has no N");
  try {
    fit_mmg_captive(modeling::load_model("remus100"), {}, {{"mmg.Y_v"}, {}});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("has no mmg section"), std::string::npos);
  }
}

// --- output error --------------------------------------------------------------------------

// An open-loop zig-zag of kvlcc2-mmg (rudder +-delta reversed every `period` s, commands at the
// sample instants), simulated by Dormand-Prince, sampled at 0.5 s.
Trial zigzag_trial(const Model& m, double delta, double period, double t_final) {
  modeling::InputSchedule schedule;
  schedule.set_constant("n", 11.8515903159);
  for (int k = 0; k * period < t_final; ++k)
    schedule.add_step("delta", k * period, (k % 2 ? -delta : delta));
  return keelson::testing::simulated_trial(m, m.state_vector({{"u", 1.179}}), schedule, t_final,
                                           0.5, "zigzag " + std::to_string(delta / kDeg));
}

const std::vector<std::string> kZigZagFree = {"mmg.Y_r", "mmg.N_v", "mmg.N_r", "mmg.N_rrr",
                                              "mmg.f_alpha"};

OutputErrorOptions zigzag_options(const Vehicle& truth) {
  OutputErrorOptions opt;
  opt.free = kZigZagFree;
  for (const auto& n : kZigZagFree) opt.start[n] = 1.2 * value(truth, n);
  opt.measured = {"u", "v", "r", "psi"};
  opt.sigma = {{"u", 0.002}, {"v", 0.002}, {"r", 0.0005}, {"psi", 0.002}};
  opt.segment_samples = 20;
  opt.substeps = 5;
  return opt;
}

TEST(MmgOutputError, RecoversTheYawDerivativesFromSimulatedZigZags) {
  const Model truth = modeling::load_model("kvlcc2-mmg");
  const std::vector<Trial> trials = {zigzag_trial(truth, 10 * kDeg, 25.0, 100.0),
                                     zigzag_trial(truth, 20 * kDeg, 30.0, 100.0)};
  const OutputErrorFit fit = fit_output_error(truth, trials, zigzag_options(truth.vehicle()));
  ASSERT_TRUE(fit.estimate.identifiable());
  for (size_t k = 0; k < kZigZagFree.size(); ++k) {
    const double t = value(truth.vehicle(), kZigZagFree[k]);
    // RK4 at 0.1 s against Dormand-Prince: 1e-4 relative covers the integrators' difference.
    EXPECT_NEAR(fit.estimate.values[static_cast<Eigen::Index>(k)], t, 1e-4 * std::fabs(t))
        << kZigZagFree[k];
  }
  EXPECT_EQ(fit.vehicle.uncertainty.names, kZigZagFree);
  EXPECT_NEAR(fit.vehicle.mmg->hull.N_r, -0.049, 1e-4 * 0.049);
}

// Measurement noise at the sigmas of the fit: 12 seeded refits scatter about the truth as the
// reported standard errors say (the sample standard deviation of 12 draws is within a factor
// 0.55..1.5 of the true one with 95 % probability: chi-square with 11 degrees of freedom).
TEST(MmgOutputError, StandardErrorsMatchTheScatterOfNoisyRefits) {
  const Model truth = modeling::load_model("kvlcc2-mmg");
  const std::vector<Trial> exact = {zigzag_trial(truth, 10 * kDeg, 25.0, 100.0),
                                    zigzag_trial(truth, 20 * kDeg, 30.0, 100.0)};
  const OutputErrorOptions opt = zigzag_options(truth.vehicle());
  std::mt19937 rng(2015);
  std::normal_distribution<double> g(0.0, 1.0);
  const int reps = 12;
  const auto p = static_cast<Eigen::Index>(kZigZagFree.size());
  Eigen::MatrixXd values(reps, p);
  Eigen::VectorXd se_sum = Eigen::VectorXd::Zero(p);
  for (int k = 0; k < reps; ++k) {
    std::vector<Trial> trials = exact;
    for (Trial& t : trials)
      for (const auto& [name, sigma] : opt.sigma) {
        const int i = truth.state_index(name);
        for (Eigen::Index j = 0; j < t.states.rows(); ++j) t.states(j, i) += sigma * g(rng);
      }
    const OutputErrorFit fit = fit_output_error(truth, trials, opt);
    values.row(k) = fit.estimate.values.transpose();
    se_sum += fit.estimate.standard_errors;
  }
  const Scatter st = scatter(values, se_sum);
  for (Eigen::Index j = 0; j < p; ++j) {
    const double mean = st.mean[j], sd = st.sd[j], se = st.se[j];
    const double t = value(truth.vehicle(), kZigZagFree[static_cast<size_t>(j)]);
    EXPECT_NEAR(mean, t, 4.0 * se / std::sqrt(reps)) << kZigZagFree[static_cast<size_t>(j)];
    std::cout << kZigZagFree[static_cast<size_t>(j)] << ": mean " << mean << " (true " << t
              << "), scatter " << sd << ", standard error " << se << "\n";
    EXPECT_GT(sd / se, 0.55) << kZigZagFree[static_cast<size_t>(j)];
    EXPECT_LT(sd / se, 1.5) << kZigZagFree[static_cast<size_t>(j)];
  }
}

TEST(MmgOutputError, AnUnknownMmgNameIsRefusedWithTheKnownOnes) {
  const Model m = modeling::load_model("kvlcc2-mmg");
  OutputErrorOptions opt;
  opt.free = {"mmg.Y_q"};
  opt.measured = {"r"};
  try {
    fit_output_error(m, {zigzag_trial(m, 10 * kDeg, 25.0, 20.0)}, opt);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("free 'mmg.Y_q' is not a parameter of kvlcc2-mmg"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("mmg.f_alpha"), std::string::npos);
  }
}

}  // namespace
}  // namespace keelson::identification
