// `keelson design` kind "hinf" (studies/src/design_hinf.cpp) on the nonlinear REMUS 100: with no
// hinf settings the kind chooses its weights; the depth loop (integrating and open-loop unstable in
// pitch at 1.5 m/s) stays stable in the descent scenario. Oracles: the IAE recomputed here from
// the written runs CSV and the scenario reference; the reported gamma recomputed by a frequency
// sweep of the closed loop formed here (complex LU of the plant and controller files written by
// the run, no keelson code) with the weights as the closed-form formulas of the AUV-disturbance
// slides; the sampled (discrete) controller's poles against the Tustin map of the continuous one's.
// A bad hinf setting is refused with exit 2 naming line and field.
#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"
#include "cli/design_runs.hpp"
#include "keelson/modeling/guidance.hpp"

namespace {

namespace fs = std::filesystem;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using keelson::testing::CliResult;
using keelson::testing::run_cli;
using nlohmann::json;
using cplx = std::complex<double>;

class DesignHinfCli : public keelson::testing::ScratchDirTest {};

MatrixXd matrix(const json& rows, int cols) {
  MatrixXd M(static_cast<Eigen::Index>(rows.size()), cols);
  for (size_t i = 0; i < rows.size(); ++i)
    for (int k = 0; k < cols; ++k)
      M(static_cast<Eigen::Index>(i), k) = rows[i][static_cast<size_t>(k)].get<double>();
  return M;
}

struct Ss {
  MatrixXd A, B, C, D;
  explicit Ss(const json& j) {
    const int n = static_cast<int>(j["A"].size()),
              m = static_cast<int>(j["B"].empty() ? j["D"][0].size() : j["B"][0].size());
    A = matrix(j["A"], n);
    B = matrix(j["B"], m);
    C = matrix(j["C"], n);
    D = matrix(j["D"], m);
  }
  cplx at(cplx s) const {  // SISO value C (sI - A)^-1 B + D
    const int n = static_cast<int>(A.rows());
    if (n == 0) return D(0, 0);
    const MatrixXcd M = s * MatrixXcd::Identity(n, n) - A.cast<cplx>();
    return (C.cast<cplx>() * M.partialPivLu().solve(B.cast<cplx>()))(0, 0) + D(0, 0);
  }
};

const char* kSpec = R"(vehicle: remus100
operating_point: {speed: 1.5, depth: 10}
sample_time: 0.05
controllers: [hinf]
loops:
  - name: depth
    subsystem: diving
    track: z
  - name: heading
    subsystem: steering
    track: psi
  - name: speed
    subsystem: speed
    track: u
scenarios: [descent]
)";

TEST_F(DesignHinfCli, DefaultWeightsStabiliseTheNonlinearVehicleAndGammaIsTheSweptNorm) {
  const fs::path out = dir_ / "out";
  const CliResult r =
      run_cli("design " + write("spec.yaml", kSpec) + " --out " + out.string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json summary = json::parse(r.out);
  ASSERT_EQ(summary["runs"].size(), 1u);
  const json& run = summary["runs"][0];
  const keelson::modeling::guidance::Scenario sc =
      keelson::modeling::guidance::load_scenario("descent");

  // IAE of z recomputed from the trajectory written (trapezoidal, on the controller samples).
  const auto csv = keelson::testing::read_run_csv(out / "runs" / "hinf-descent.csv");
  ASSERT_GT(csv.rows.size(), 100u);
  EXPECT_NEAR(csv.rows.back()[0], sc.duration, 1e-6);
  const auto errors = keelson::testing::tracking_errors(csv, sc, "z");
  const double iae = keelson::testing::trapezoidal_iae(errors);
  double worst = 0.0;
  for (const auto& [t, e] : errors) worst = std::max(worst, std::fabs(e));
  const json& z = run["tracking"][0];
  ASSERT_EQ(z["signal"], "z");
  EXPECT_NEAR(z["iae"].get<double>(), iae, 1e-9 * (1 + iae));
  // Stable and tracking the 0.3 m/s descent to 30 m within metres, every loop.
  EXPECT_LT(worst, 3.0);
  EXPECT_LT(run["tracking"][1]["max_abs_error"].get<double>(), 10 * M_PI / 180);
  EXPECT_LT(run["tracking"][2]["max_abs_error"].get<double>(), 0.3);

  // gamma = sup_w || [W_S S; W_U K S] (jw) || of the design model, by sweep.
  const json K = json::parse(std::ifstream(out / "controllers" / "hinf-depth.json"));
  const json& h = K["hinf"];
  const Ss G(h["plant"]), Kc(h["continuous_controller"]);
  const double M_S = h["weights"]["W_S"]["M_S"], w_BS = h["weights"]["W_S"]["w_BS"],
               A_S = h["weights"]["W_S"]["A_S"];
  const Ss Wu(h["weights"]["W_U"]);
  EXPECT_EQ(h["weights"]["W_S"]["order"], 1);
  // W_U at low frequency: 1 / (fin travel about the trim x the recorded relaxation); the fin
  // limit is 13.6 deg (Hyun thesis, after Prestero 2001) and the trim fin angle is small.
  const double relax = h["effort_relaxation"];
  EXPECT_NEAR(1.0 / (Wu.at(0.0).real() * relax), 13.6 * M_PI / 180, 0.05);
  auto level = [&](double w) {
    const cplx s(0.0, w), g = G.at(s), k = Kc.at(s), S = 1.0 / (1.0 + g * k);
    const cplx ws = (s / M_S + w_BS) / (s + w_BS * A_S);  // W_S of the AUV-disturbance slides
    return std::sqrt(std::norm(ws * S) + std::norm(Wu.at(s) * k * S));
  };
  double swept = 0.0;
  for (int i = 0; i <= 6000; ++i) swept = std::max(swept, level(1e-6 * std::pow(1e10, i / 6000.0)));
  const double gamma = h["gamma"].get<double>();
  EXPECT_LE(gamma, 1.0 + 1e-9);  // the selected bandwidth meets the weights
  EXPECT_NEAR(swept, gamma, 2e-3 * gamma);
  EXPECT_GT(w_BS, 1e-3);

  // The sampled controller that ran is the Tustin image of the continuous one: poles
  // (1 + p Ts / 2) / (1 - p Ts / 2).
  const Ss Kd(K);
  EXPECT_DOUBLE_EQ(K["Ts"].get<double>(), 0.05);
  const Eigen::VectorXcd pc = Kc.A.eigenvalues(), pd = Kd.A.eigenvalues();
  ASSERT_EQ(pc.size(), pd.size());
  for (Eigen::Index i = 0; i < pc.size(); ++i) {
    double nearest = 1e300;
    for (Eigen::Index k = 0; k < pd.size(); ++k)
      nearest = std::min(nearest, std::abs((1.0 + pc[i] * 0.025) / (1.0 - pc[i] * 0.025) - pd[k]));
    EXPECT_LT(nearest, 1e-6) << pc[i];
  }
}

TEST_F(DesignHinfCli, BadHinfSettingsNameLineAndField) {
  auto refused = [&](const std::string& name, const std::string& hinf, const std::string& what) {
    const std::string text =
        "operating_point: {speed: 1.5}\ncontrollers: [hinf]\nloops:\n"
        "  - name: depth\n    subsystem: diving\n    track: z\n" +
        hinf + "scenarios: [descent]\n";
    const fs::path out = dir_ / ("out-" + name);
    const CliResult r = run_cli("design " + write(name, text) + " --out " + out.string());
    EXPECT_EQ(r.exit_code, 2) << name;
    EXPECT_NE(r.err.find(what), std::string::npos) << name << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << name;
  };
  refused("key.yaml", "    hinf: {pole_shft: 1e-4}\n",
          ":7: loops[0].hinf.pole_shft: unknown key 'pole_shft'");
  refused("weight.yaml", "    hinf:\n      weights:\n        W_S: {M_S: 2, w_B: 1, A_S: 1e-4}\n",
          ":9: loops[0].hinf.weights.W_S.w_B: unknown key 'w_B'");
  refused("value.yaml", "    hinf:\n      weights: {W_S: {M_S: 0.5, A_S: 1e-4}}\n",
          "loops[0].hinf.weights.W_S: performance_weight: M_S must be > 1");
}

}  // namespace
