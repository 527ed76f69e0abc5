// keelson tune-pid: the tuned loop against its M_S bound on a dense frequency grid evaluated here
// from the returned gains (independent of the optimiser's grid and of loop_margins), the
// controller file against the report, the REMUS 100 speed loop against its nonlinear
// step-response spec, and the exit codes of bad (2) and infeasible (1) specs.
#include <unistd.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"

namespace {

using keelson::testing::CliResult;
using keelson::testing::run_cli;
using keelson::testing::run_json;
using nlohmann::json;
namespace fs = std::filesystem;
using Complex = std::complex<double>;

class TunePidCli : public keelson::testing::ScratchDirTest {};

// 1/(s+1)^4 as a TF file, one PID loop.
std::string siso_spec(const std::string& extra, double max_peak_sensitivity = 1.4) {
  return "Ts: 0.05\nplant: g.json\nloops:\n  - name: x\n    max_peak_sensitivity: " +
         std::to_string(max_peak_sensitivity) +
         "\n    global_evaluations: 300\n    local_evaluations: 150\n" + extra;
}

TEST_F(TunePidCli, SisoLoopMeetsItsPeakSensitivityOnADenseGrid) {
  write("g.json", R"({"num":[1],"den":[1,4,6,4,1]})");
  const std::string out = (dir_ / "k.json").string();
  const json j = run_json("tune-pid " + write("s.yaml", siso_spec("")) + " --out " + out);
  const json& g = j["loops"][0]["gains"];
  const double Kp = g["Kp"], Ki = g["Ki"], Kd = g["Kd"], Tf = g["Tf"];
  // The loop it was tuned on: G(s) times the 2nd-order Pade of the hold delay e^{-s Ts/2},
  // (1 - x/2 + x^2/12)/(1 + x/2 + x^2/12), x = s Ts/2.
  double peak = 0.0;
  for (int k = 0; k <= 200000; ++k) {
    const double w = std::pow(10.0, -3.0 + 6.0 * k / 200000.0);
    const Complex s(0.0, w), x = s * 0.025;
    const Complex G = 1.0 / std::pow(s + 1.0, 4) * (1.0 - x / 2.0 + x * x / 12.0) /
                      (1.0 + x / 2.0 + x * x / 12.0);
    const Complex C = Kp + Ki / s + Kd * s / (Tf * s + 1.0);
    peak = std::max(peak, 1.0 / std::abs(1.0 + G * C));
  }
  EXPECT_LE(peak, 1.4 * (1.0 + 1e-6));
  EXPECT_GT(peak, 1.3);  // a tuned loop uses its robustness budget
  EXPECT_NEAR(j["loops"][0]["margins"]["M_S"].get<double>(), peak, 1e-4);
  for (const json& b : j["loops"][0]["baselines"]) {
    if (b["feasible"].get<bool>()) {
      EXPECT_LE(j["loops"][0]["objective"].get<double>(), b["objective"].get<double>()) << b;
    }
  }
  EXPECT_TRUE(j["loops"][0]["nonlinear"].is_null());  // no vehicle, no nonlinear check
  std::ifstream in(out);
  EXPECT_EQ(json::parse(in), j["controller"]);
  EXPECT_EQ(j["controller"]["type"], "pid");
  EXPECT_EQ(j["controller"]["loops"][0]["Kp"], g["Kp"]);
}

TEST_F(TunePidCli, Remus100SpeedLoopMeetsItsNonlinearStepSpec) {
  // The speed loop (u <- n, PI, tuned for setpoint steps) closed around the nonlinear REMUS 100
  // at its 1.5 m/s trim, with the propeller limits. (Heading and depth: see docs/tune-pid.md; this
  // model is open-loop unstable in yaw and pitch at 1.5 m/s, which a single PID on psi or z does
  // not handle.)
  const std::string spec = R"(Ts: 0.05
loops:
  - name: speed
    plant: {vehicle: remus100, speed: 1.5, subsystem: speed}
    measurement: u
    structure: PI
    max_peak_sensitivity: 1.4
    step: 0.1
    max_overshoot: 0.1
    load_weight: 0
    setpoint_weight: 1
    global_evaluations: 200
    local_evaluations: 100
)";
  const json j = run_json("tune-pid " + write("remus.yaml", spec));
  ASSERT_EQ(j["loops"].size(), 1u);
  const json& l = j["loops"][0];
  ASSERT_FALSE(l["nonlinear"].is_null());
  EXPECT_TRUE(l["meets_overshoot"].get<bool>()) << l["nonlinear"];
  EXPECT_LE(l["nonlinear"]["overshoot"].get<double>(), 0.1) << l["nonlinear"];
  EXPECT_FALSE(l["nonlinear"]["settling_time"].is_null()) << l["nonlinear"];
  EXPECT_LE(l["margins"]["M_S"].get<double>(), 1.4 * (1.0 + 1e-6));
  EXPECT_EQ(j["controller"]["actuators"], json({"n"}));
  EXPECT_FALSE(j["controller"]["loops"][0]["u_max"].is_null());  // propeller limit about trim
  EXPECT_EQ(j["operating_point"]["vehicle"], "remus100");
}

TEST_F(TunePidCli, InfeasibleBoundIsExitOneAndBadKeysExitTwo) {
  write("g.json", R"({"num":[1],"den":[1,4,6,4,1]})");
  const CliResult infeasible = run_cli("tune-pid " + write("a.yaml", siso_spec("", 0.9)));
  EXPECT_EQ(infeasible.exit_code, 1) << infeasible.err;
  EXPECT_NE(infeasible.err.find("is infeasible"), std::string::npos) << infeasible.err;
  const CliResult unknown = run_cli("tune-pid " + write("b.yaml", siso_spec("    Kq: 1\n")));
  EXPECT_EQ(unknown.exit_code, 2) << unknown.err;
  EXPECT_NE(unknown.err.find("Kq"), std::string::npos) << unknown.err;
  const CliResult no_loops = run_cli("tune-pid " + write("c.yaml", "plant: g.json\n"));
  EXPECT_EQ(no_loops.exit_code, 2) << no_loops.err;
  EXPECT_NE(no_loops.err.find("loops"), std::string::npos) << no_loops.err;
}

}  // namespace
