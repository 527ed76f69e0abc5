// keelson tune-pid: the tuned loop against its M_S bound on a dense frequency grid evaluated here
// from the returned gains (independent of the optimiser's grid and of loop_margins), the
// controller file against the report, the REMUS 100 speed loop against its nonlinear
// step-response spec, and the exit codes of bad (2) and infeasible (1) specs. Multi-loop with a
// decoupler: sigma_max(S) recomputed here from the plant's transfer functions and the returned
// gains and W; a cascade: the outer loop's M_S recomputed from both PIDs in closed form.
#include <unistd.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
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

// A 2x2 plant G = M diag(1/(s+1)^2, 1/(2s+1)^2), M = [[1, 0.8], [0.6, 1]] (lambda_11 = 1.92):
// the static decoupler M^-1 decouples it at DC only.
constexpr const char* kCoupledPlant = R"(plant:
  A: [[-1, 0, 0, 0], [1, -1, 0, 0], [0, 0, -0.5, 0], [0, 0, 0.5, -0.5]]
  B: [[1, 0], [0, 0], [0, 0.5], [0, 0]]
  C: [[0, 1, 0, 0.8], [0, 0.6, 0, 1]]
  D: [[0, 0], [0, 0]]
  inputs: [u1, u2]
  outputs: [y1, y2]
loops:
  - {name: one, measurement: y1, actuator: u1}
  - {name: two, measurement: y2, actuator: u2}
)";

std::string mimo_spec(const std::string& mimo) {
  return "Ts: 0.05\n" + std::string(kCoupledPlant) + "mimo:\n" + mimo;
}

// The decoupler's entry (r, c) at s: constant for a static W.
using Decoupler = std::function<Complex(int, int, Complex)>;

Decoupler static_decoupler(const json& j) {
  const json W = j["mimo"]["decoupler"];
  return [W](int r, int c, Complex) { return Complex(W[r][c].get<double>()); };
}

// Peaks of S = (I + L)^-1 for the loop L = G(jw) K(jw), K = W C, G with the hold e^{-s Ts/2}
// (2nd-order Pade) on each input, on a 20 000-point grid: sigma_max(S), |S_11|, |S_22| and
// sigma_max(K S).
struct Peaks {
  double sigma = 0.0;
  double loop[2] = {0.0, 0.0};
  double effort = 0.0;
};

using Matrix2 = Complex[2][2];

// sigma_max of a 2x2 from its Frobenius norm and determinant.
double sigma_max(const Matrix2& M) {
  double f2 = 0.0;
  for (const auto& row : M)
    for (const Complex& e : row) f2 += std::norm(e);
  const double det = std::abs(M[0][0] * M[1][1] - M[0][1] * M[1][0]);
  return std::sqrt(0.5 * (f2 + std::sqrt(std::max(f2 * f2 - 4.0 * det * det, 0.0))));
}

Peaks mimo_peaks(const json& j, const Decoupler& W) {
  Peaks peak;
  for (int k = 0; k <= 20000; ++k) {
    const double w = std::pow(10.0, -3.0 + 5.0 * k / 20000.0);
    const Complex s(0.0, w), x = s * 0.025;
    const Complex hold = (1.0 - x / 2.0 + x * x / 12.0) / (1.0 + x / 2.0 + x * x / 12.0);
    const Complex a = hold / ((s + 1.0) * (s + 1.0)),
                  b = hold / ((2.0 * s + 1.0) * (2.0 * s + 1.0));
    Complex G[2][2] = {{a, 0.8 * b}, {0.6 * a, b}}, C[2], K[2][2], L[2][2], KS[2][2];
    for (int i = 0; i < 2; ++i) {
      const json& g = j["loops"][i]["gains"];
      const double Kp = g["Kp"], Ki = g["Ki"], Kd = g["Kd"], Tf = g["Tf"];
      C[i] = Kp + Ki / s + (Kd != 0.0 ? Kd * s / (Tf * s + 1.0) : 0.0);
    }
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 2; ++c) K[r][c] = W(r, c, s) * C[c];
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 2; ++c) L[r][c] = G[r][0] * K[0][c] + G[r][1] * K[1][c];
    // S = (I + L)^-1.
    const Complex d = (1.0 + L[0][0]) * (1.0 + L[1][1]) - L[0][1] * L[1][0];
    const Complex S[2][2] = {{(1.0 + L[1][1]) / d, -L[0][1] / d},
                             {-L[1][0] / d, (1.0 + L[0][0]) / d}};
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 2; ++c) KS[r][c] = K[r][0] * S[0][c] + K[r][1] * S[1][c];
    peak.sigma = std::max(peak.sigma, sigma_max(S));
    peak.effort = std::max(peak.effort, sigma_max(KS));
    for (int i = 0; i < 2; ++i) peak.loop[i] = std::max(peak.loop[i], std::abs(S[i][i]));
  }
  return peak;
}

TEST_F(TunePidCli, JointDecouplerMeetsTheMimoPeakAndBeatsNoneAndStatic) {
  const std::string common =
      "  structure: PI\n  max_peak_sensitivity: 1.5\n  setpoint_weight: 1\n  load_weight: 0\n"
      "  local_evaluations: 200\n";
  const std::string out = (dir_ / "k.json").string();
  const json joint = run_json(
      "tune-pid " + write("j.yaml", mimo_spec("  decoupler: joint\n" + common)) + " --out " + out);
  const json none =
      run_json("tune-pid " + write("n.yaml", mimo_spec("  decoupler: none\n" + common)));
  const json fixed =
      run_json("tune-pid " + write("s.yaml", mimo_spec("  decoupler: static\n" + common)));
  for (const json* j : {&joint, &none, &fixed}) {
    const Peaks p = mimo_peaks(*j, static_decoupler(*j));
    EXPECT_LE(p.sigma, 1.5 * (1.0 + 1e-3)) << (*j)["mimo"];
    EXPECT_NEAR(p.sigma, (*j)["mimo"]["sigma_max_S"].get<double>(), 2e-3 * p.sigma);
    EXPECT_NEAR(p.effort, (*j)["mimo"]["sigma_max_KS"].get<double>(), 2e-3 * p.effort);
  }
  EXPECT_LE(joint["mimo"]["objective"].get<double>(), none["mimo"]["objective"].get<double>());
  EXPECT_LE(joint["mimo"]["objective"].get<double>(), fixed["mimo"]["objective"].get<double>());
  const json& rga = joint["loops"][0]["rga_number_at_crossover"];
  EXPECT_LT(rga["with_decoupler"].get<double>(), rga["without_decoupler"].get<double>()) << rga;
  // The controller the library reads carries W; without a decoupler it has none.
  std::ifstream in(out);
  const json controller = json::parse(in);
  EXPECT_EQ(controller, joint["controller"]);
  EXPECT_EQ(controller["decoupler"], joint["mimo"]["decoupler"]);
  EXPECT_EQ(controller["actuators"], json({"u1", "u2"}));
  EXPECT_TRUE(none["controller"]["decoupler"].is_null());
}

TEST_F(TunePidCli, DynamicDecouplersMeetTheMimoPeakAndBeatNone) {
  // kCoupledPlant: d12 = -0.8 (s+1)^2/(2s+1)^2, d21 = -0.6 (2s+1)^2/(s+1)^2, so
  // 1 - d12 d21 = 0.52: simplified D = [[1, d12], [d21, 1]], ideal = inverted = D/0.52.
  const std::string common =
      "  structure: PI\n  max_peak_sensitivity: 1.5\n  setpoint_weight: 1\n  load_weight: 0\n"
      "  local_evaluations: 100\n";
  const json none =
      run_json("tune-pid " + write("n.yaml", mimo_spec("  decoupler: none\n" + common)));
  for (const std::string kind : {"simplified", "inverted"}) {
    const double scale = kind == "simplified" ? 1.0 : 1.0 / 0.52;
    const Decoupler D = [scale](int r, int c, Complex s) {
      const Complex q = (s + 1.0) * (s + 1.0) / ((2.0 * s + 1.0) * (2.0 * s + 1.0));
      return scale * (r == c ? Complex(1.0) : r == 0 ? -0.8 * q : -0.6 / q);
    };
    const std::string out = (dir_ / (kind + ".json")).string();
    const json j = run_json(
        "tune-pid " + write(kind + ".yaml", mimo_spec("  decoupler: " + kind + "\n" + common)) +
        " --out " + out);
    const double peak = mimo_peaks(j, D).sigma;
    EXPECT_LE(peak, 1.5 * (1.0 + 1e-3)) << kind;
    EXPECT_NEAR(peak, j["mimo"]["sigma_max_S"].get<double>(), 2e-3 * peak) << kind;
    EXPECT_LT(j["mimo"]["objective"].get<double>(), none["mimo"]["objective"].get<double>())
        << kind;
    const json& dc = j["mimo"]["dynamic_decoupler"]["dc_gain"];
    EXPECT_NEAR(dc[0][1].get<double>(), -0.8 * scale, 1e-9) << kind;
    EXPECT_NEAR(dc[1][0].get<double>(), -0.6 * scale, 1e-9) << kind;
    for (int i = 0; i < 2; ++i) {
      const json& rga = j["loops"][i]["rga_number_at_crossover"];
      EXPECT_LT(rga["with_decoupler"].get<double>(), 1e-9) << kind << " " << rga;
      EXPECT_GT(rga["without_decoupler"].get<double>(), 0.5) << kind << " " << rga;
    }
    std::ifstream in(out);
    const json controller = json::parse(in);
    EXPECT_EQ(controller, j["controller"]);
    EXPECT_EQ(controller["dynamic_decoupler"]["kind"], kind);
    EXPECT_TRUE(controller["decoupler"].is_null());
    EXPECT_EQ(controller["actuator_limits"].size(), 2u);
    // The tuned controller exports (the generated code's equality with the library is
    // tests/export's job).
    const CliResult exported =
        run_cli("export " + out + " --out " + (dir_ / ("code-" + kind)).string());
    EXPECT_EQ(exported.exit_code, 0) << exported.err;
    EXPECT_TRUE(std::filesystem::exists(dir_ / ("code-" + kind)));
    std::cout << "[ figures  ] coupled plant, objective none " << none["mimo"]["objective"] << ", "
              << kind << " " << j["mimo"]["objective"] << "\n";
  }
}

TEST_F(TunePidCli, PerLoopPeakBoundHoldsWithTheOtherLoopClosed) {
  // Loop one's |S_11| bounded below the 1.5 that bounds sigma_max(S) >= |S_11|, and the
  // control effort sigma_max(W C S) above its floor sigma_max(G(0)^-1) = 3.2788
  // (sigma_max([[1, -0.8], [-0.6, 1]])/0.52 = 1.70499/0.52), where the free optimum sits.
  std::string spec = mimo_spec(
      "  decoupler: none\n  structure: PI\n  max_peak_sensitivity: 1.5\n  setpoint_weight: 1\n"
      "  load_weight: 0\n  local_evaluations: 200\n  max_control_effort: 3.4\n");
  spec.replace(spec.find("actuator: u1}"), 13, "actuator: u1, max_peak_sensitivity: 1.25}");
  const json j = run_json("tune-pid " + write("p.yaml", spec));
  const Peaks peaks = mimo_peaks(j, static_decoupler(j));
  const json& one = j["loops"][0];
  std::cout << "[ figures  ] |S_11| " << peaks.loop[0] << ", |S_22| " << peaks.loop[1]
            << ", sigma_max(S) " << peaks.sigma << "\n";
  EXPECT_LE(peaks.loop[0], 1.25 * (1.0 + 1e-3));
  EXPECT_GE(peaks.loop[0], 0.99 * 1.25) << "binds: without it |S_11| is 1.31";
  EXPECT_LE(peaks.sigma, 1.5 * (1.0 + 1e-3));
  EXPECT_LE(peaks.effort, 3.4 * (1.0 + 1e-3));
  EXPECT_NEAR(j["mimo"]["sigma_max_KS"].get<double>(), peaks.effort, 2e-3 * peaks.effort);
  for (int i = 0; i < 2; ++i) {
    const json& loop = j["loops"][i];
    EXPECT_NEAR(loop["peak_sensitivity"].get<double>(), peaks.loop[i], 2e-3 * peaks.loop[i]);
    // M_S of the effective loop (the others closed) is |S_ii|: the Schur complement identity.
    EXPECT_NEAR(loop["margins_other_loops_closed"]["M_S"].get<double>(), peaks.loop[i],
                2e-3 * peaks.loop[i]);
  }
  EXPECT_EQ(one["max_peak_sensitivity"], 1.25);
  EXPECT_TRUE(j["loops"][1]["max_peak_sensitivity"].is_null());
}

TEST_F(TunePidCli, IseObjectiveIsTheWeightedSumOverTheLoops) {
  std::string spec = mimo_spec("  structure: PI\n  objective: ISE\n  local_evaluations: 100\n");
  spec.replace(spec.find("actuator: u1}"), 13, "actuator: u1, weight: 4}");
  const json j = run_json("tune-pid " + write("w.yaml", spec));
  const double J0 = j["loops"][0]["objective"], J1 = j["loops"][1]["objective"];
  EXPECT_GT(J0, 0.0);
  EXPECT_GT(J1, 0.0);
  EXPECT_NEAR(j["mimo"]["objective"].get<double>(), 4.0 * J0 + J1, 1e-9 * (4.0 * J0 + J1));
}

TEST_F(TunePidCli, BadMimoSpecsNameTheFieldAndInfeasibleBoundsExitOne) {
  auto expect_error = [&](const std::string& name, const std::string& spec, int code,
                          const std::string& field) {
    const CliResult r = run_cli("tune-pid " + write(name, spec));
    EXPECT_EQ(r.exit_code, code) << r.err;
    EXPECT_NE(r.err.find(field), std::string::npos) << r.err;
  };
  expect_error("a.yaml", mimo_spec("  decoupler: dynamic\n"), 2, "mimo.decoupler");
  expect_error("b.yaml", mimo_spec("  decoupler: crossover\n"), 2, "mimo.w_c");
  expect_error("c.yaml", mimo_spec("  decoupler: static\n  w_c: 1\n"), 2, "mimo.w_c");
  expect_error("d.yaml", mimo_spec("  decoupler: crossover\n  w_c: -1\n"), 2, "mimo.w_c");
  expect_error("e.yaml", mimo_spec("  objective: ISA\n"), 2, "mimo.objective");
  // A loop's own peak bounds are its |S_ii|, |T_ii|; its other tuning settings are mimo's.
  auto loop_two = [](const std::string& keys) {
    std::string spec = mimo_spec("  decoupler: none\n");
    spec.replace(spec.find("actuator: u2}"), 13, "actuator: u2, " + keys + "}");
    return spec;
  };
  expect_error("f.yaml", loop_two("objective: IAE"), 2, "loops[1]");
  expect_error("f2.yaml", loop_two("max_peak_sensitivity: -2"), 2, "loops[1].max_peak_sensitivity");
  expect_error("f3.yaml", loop_two("max_peak_sensitivity: 1"), 1, "infeasible");
  expect_error("f4.yaml", loop_two("max_peak_complementary_sensitivity: 0.5"), 1, "infeasible");
  expect_error("f5.yaml", loop_two("weight: -1"), 2, "loops[1].weight");
  std::string no_weight = loop_two("weight: 0");
  no_weight.replace(no_weight.find("actuator: u1}"), 13, "actuator: u1, weight: 0}");
  expect_error("f6.yaml", no_weight, 2, "weights are all zero");
  std::string shared = mimo_spec("  decoupler: none\n");
  shared.replace(shared.find("actuator: u2}"), 13, "actuator: u1}");
  expect_error("g.yaml", shared, 2, "loops[1]");
  expect_error("h.yaml", mimo_spec("  max_peak_sensitivity: 0.9\n"), 1, "infeasible");
  // Integral action makes W C S(0) = G(0)^-1, sigma_max 3.2788 here, whatever the gains.
  expect_error("h2.yaml", mimo_spec("  max_control_effort: 3\n"), 1, "G(0)^-1");
  // d12 = -G12/G11 with G11 delayed 1 s more than G12 would need prediction.
  expect_error("i.yaml", mimo_spec("  decoupler: simplified\n  delays: [[1, 0], [0, 0]]\n"), 2,
               "mimo.decoupler");
  expect_error("j.yaml", mimo_spec("  delays: [[1, 0]]\n"), 2, "mimo.delays");
  expect_error("k.yaml", mimo_spec("  delays: [[1, 0], [0, -1]]\n"), 2, "mimo.delays[1][1]");
}

TEST_F(TunePidCli, CascadeOuterLoopMeetsItsBoundWithTheInnerClosed) {
  // u -> q = 1/(s+1) u (inner), theta' = q (outer, an integrator behind the inner lag).
  const std::string spec = R"(Ts: 0.05
plant:
  A: [[-1, 0], [1, 0]]
  B: [[1], [0]]
  C: [[1, 0], [0, 1]]
  D: [[0], [0]]
  inputs: [u]
  outputs: [q, theta]
loops:
  - name: pitch
    measurement: theta
    inner: q
    inner_structure: PI
    inner_max_peak_sensitivity: 1.3
    inner_limit: 0.5
    structure: PI
    max_peak_sensitivity: 1.4
    global_evaluations: 200
    local_evaluations: 100
)";
  const std::string out = (dir_ / "c.json").string();
  const json j = run_json("tune-pid " + write("c.yaml", spec) + " --out " + out);
  const json& l = j["loops"][0];
  const json& c = j["controller"];
  EXPECT_EQ(c["type"], "pid_cascade");
  EXPECT_EQ(c["outer"]["loops"][0]["output"], c["inner"]["loops"][0]["reference"]);
  EXPECT_EQ(c["outer"]["loops"][0]["u_max"].get<double>(), 0.5);
  EXPECT_EQ(c["inner"]["loops"][0]["Kp"], l["inner_gains"]["Kp"]);
  EXPECT_EQ(c["outer"]["loops"][0]["Ki"], l["gains"]["Ki"]);
  std::ifstream in(out);
  EXPECT_EQ(json::parse(in), c);
  // The file is what keelson export takes for a cascade (its code is checked in tests/export/).
  const json exported = run_json("export " + out + " --out " + (dir_ / "code").string());
  EXPECT_EQ(exported["kind"], "pid_cascade");
  EXPECT_EQ(exported["inner"]["measurement"], "q");
  // Outer plant r_q -> theta: (1/s) G_i C_r/(1 + G_i C_y), G_i = hold/(s+1), C_r = Kp + Ki/s
  // (b = 1, c = 0), C_y the full inner PID; the outer loop's M_S on a dense grid.
  const json &gi = l["inner_gains"], &go = l["gains"];
  double inner_peak = 0.0, outer_peak = 0.0;
  for (int k = 0; k <= 200000; ++k) {
    const double w = std::pow(10.0, -3.0 + 6.0 * k / 200000.0);
    const Complex s(0.0, w), x = s * 0.025;
    const Complex Gi = (1.0 - x / 2.0 + x * x / 12.0) / (1.0 + x / 2.0 + x * x / 12.0) / (s + 1.0);
    const Complex Cr = gi["Kp"].get<double>() + gi["Ki"].get<double>() / s;
    const Complex Cy = Cr + gi["Kd"].get<double>() * s / (gi["Tf"].get<double>() * s + 1.0);
    const Complex Po = Gi * Cr / (1.0 + Gi * Cy) / s;
    const Complex Co = go["Kp"].get<double>() + go["Ki"].get<double>() / s +
                       go["Kd"].get<double>() * s / (go["Tf"].get<double>() * s + 1.0);
    inner_peak = std::max(inner_peak, 1.0 / std::abs(1.0 + Gi * Cy));
    outer_peak = std::max(outer_peak, 1.0 / std::abs(1.0 + Po * Co));
  }
  EXPECT_LE(inner_peak, 1.3 * (1.0 + 1e-6));
  EXPECT_LE(outer_peak, 1.4 * (1.0 + 1e-6));
  EXPECT_NEAR(l["margins"]["M_S"].get<double>(), outer_peak, 1e-4);
  // A cascade next to another loop, or cascade keys without inner:, are refused.
  const std::string two = spec + "  - name: other\n    measurement: q\n";
  const CliResult r = run_cli("tune-pid " + write("t.yaml", two));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("loops[0].inner"), std::string::npos) << r.err;
  std::string no_inner = spec;
  no_inner.replace(no_inner.find("    inner: q\n"), 13, "");
  const CliResult r2 = run_cli("tune-pid " + write("u.yaml", no_inner));
  EXPECT_EQ(r2.exit_code, 2) << r2.err;
  EXPECT_NE(r2.err.find("inner_structure"), std::string::npos) << r2.err;
}

}  // namespace
