// The PID tuning study (keelson/studies/tune_pid_study.hpp) called as a library: the tuned loop
// against its M_S bound on a dense frequency grid evaluated here from the returned gains
// (independent of the optimiser's grid and of loop_margins), the controller against the report,
// and the REMUS 100 speed loop against its nonlinear step-response spec. Multi-loop with a
// decoupler: sigma_max(S) recomputed here from the plant's transfer functions and the returned
// gains and W. (tests/cli/tune_pid_cli_test.cpp: the command's exit codes, --out and export.)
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

#include "keelson/common/error.hpp"
#include "keelson/export/export.hpp"
#include "keelson/linearize/trim.hpp"
#include "keelson/modeling/model.hpp"
#include "keelson/studies/tune_pid_study.hpp"
#include "support/coupled_pid_plant.hpp"
#include "support/scratch_dir.hpp"

namespace {

using nlohmann::json;
namespace fs = std::filesystem;
using Complex = std::complex<double>;

class TunePidStudy : public keelson::testing::ScratchDirTest {};

// The study's result as `keelson tune-pid --json` prints it.
json tune(const std::string& spec) {
  return keelson::studies::TunePidStudy(spec).run().to_json();
}

// 1/(s+1)^4 as a TF file, one PID loop.
std::string siso_spec(const std::string& extra, double max_peak_sensitivity = 1.4) {
  return "Ts: 0.05\nplant: g.json\nloops:\n  - name: x\n    max_peak_sensitivity: " +
         std::to_string(max_peak_sensitivity) +
         "\n    global_evaluations: 300\n    local_evaluations: 150\n" + extra;
}

TEST_F(TunePidStudy, SisoLoopMeetsItsPeakSensitivityOnADenseGrid) {
  write("g.json", R"({"num":[1],"den":[1,4,6,4,1]})");
  const json j = tune(write("s.yaml", siso_spec("")));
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
  EXPECT_EQ(j["controller"]["type"], "pid");
  EXPECT_EQ(j["controller"]["loops"][0]["Kp"], g["Kp"]);
}

// Issue #28 item 4: a single loop's `delay` (e^{-s} on 1/(1 + 10 s)^2): exact in the tuning's
// frequency domain and in the reported margins. M_S recomputed here on a dense grid with the
// delay exact, e^{-jw}, and the hold as the tuner models it (2nd-order Pade of Ts/2), and the
// delay's phase crossovers (about 2 pi/1 s apart, none of which a rational model has beyond its
// order) are reported.
TEST_F(TunePidStudy, SingleLoopDelayIsExactInTheMargins) {
  write("g.json", R"({"num":[1],"den":[100,20,1]})");
  const json j = tune(write("s.yaml",
                            "Ts: 0.05\nplant: g.json\nloops:\n  - name: x\n"
                            "    structure: PI\n    delay: 1\n    pade_order: 8\n"
                            "    global_evaluations: 300\n    local_evaluations: 150\n"));
  const json& g = j["loops"][0]["gains"];
  const double Kp = g["Kp"], Ki = g["Ki"];
  double peak = 0.0;
  for (int k = 0; k <= 200000; ++k) {
    const double w = std::pow(10.0, -4.0 + 6.0 * k / 200000.0);
    const Complex s(0.0, w), x = s * 0.025;
    const Complex G = std::exp(-s) / ((10.0 * s + 1.0) * (10.0 * s + 1.0)) *
                      (1.0 - x / 2.0 + x * x / 12.0) / (1.0 + x / 2.0 + x * x / 12.0);
    peak = std::max(peak, 1.0 / std::abs(1.0 + G * (Kp + Ki / s)));
  }
  const json& m = j["loops"][0]["margins"];
  EXPECT_NEAR(m["M_S"].get<double>() / peak, 1.0, 1e-6);
  EXPECT_LE(peak, 1.4 * (1.0 + 1e-3));
  EXPECT_TRUE(m["closed_loop_stable"].get<bool>());
}

TEST_F(TunePidStudy, DelayKeysAreCheckedWithTheirField) {
  write("g.json", R"({"num":[1],"den":[100,20,1]})");
  const std::pair<std::string, std::string> cases[] = {
      {"    delay: -1\n", "loops[0].delay"},
      {"    pade_order: 4\n", "applies with a delay only"},
      {"    delay: 1\n    pade_order: 11\n", "loops[0].pade_order"}};
  for (const auto& [extra, fragment] : cases) {
    try {
      keelson::studies::TunePidStudy(write("e.yaml", siso_spec(extra)));
      ADD_FAILURE() << "accepted: " << extra;
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  }
}

TEST_F(TunePidStudy, Remus100SpeedLoopMeetsItsNonlinearStepSpec) {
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
  const json j = tune(write("remus.yaml", spec));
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
  // The controller file carries its trim (export/operating_point.hpp): the command trim is the
  // trim's propeller speed, the limits the propeller's own, the law's limits those minus the trim.
  const json& op = j["controller"]["operating_point"];
  ASSERT_TRUE(op.is_object()) << j["controller"];
  keelson::linearize::OperatingPoint point;
  point.speed = 1.5;
  const keelson::modeling::Model remus = keelson::modeling::load_model("remus100");
  const keelson::linearize::TrimResult trim = keelson::linearize::trim(remus, point);
  const double n_trim = trim.u[remus.input_index("n")];
  EXPECT_EQ(op["measurements"][0]["name"], "u");
  EXPECT_NEAR(op["measurements"][0]["trim"].get<double>(), 1.5, 1e-9);
  EXPECT_NEAR(op["references"][0]["trim"].get<double>(), 1.5, 1e-9);
  EXPECT_EQ(op["outputs"][0]["name"], "n");
  EXPECT_NEAR(op["outputs"][0]["trim"].get<double>(), n_trim, 1e-6 * n_trim);
  EXPECT_EQ(op["outputs"][0]["max"].get<double>(), 2500.0);
  EXPECT_NEAR(j["controller"]["loops"][0]["u_max"].get<double>(), 2500.0 - n_trim, 1e-6 * n_trim);
  keelson::exporting::ExportOptions options;
  options.name_space = "speed";
  EXPECT_EQ(keelson::exporting::export_controller(j["controller"], "speed.json", options)
                .report["signals"],
            "absolute");
}

using keelson::testing::Decoupler;
using keelson::testing::kCoupledPlant;
using keelson::testing::mimo_peaks;
using keelson::testing::mimo_spec;
using keelson::testing::Peaks;

Decoupler static_decoupler(const json& j) {
  const json W = j["mimo"]["decoupler"];
  return [W](int r, int c, Complex) { return Complex(W[r][c].get<double>()); };
}

TEST_F(TunePidStudy, JointDecouplerMeetsTheMimoPeakAndBeatsNoneAndStatic) {
  const std::string common =
      "  structure: PI\n  max_peak_sensitivity: 1.5\n  setpoint_weight: 1\n  load_weight: 0\n"
      "  local_evaluations: 200\n";
  const json joint = tune(write("j.yaml", mimo_spec("  decoupler: joint\n" + common)));
  const json none = tune(write("n.yaml", mimo_spec("  decoupler: none\n" + common)));
  const json fixed = tune(write("s.yaml", mimo_spec("  decoupler: static\n" + common)));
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
  const json& controller = joint["controller"];
  EXPECT_EQ(controller["decoupler"], joint["mimo"]["decoupler"]);
  EXPECT_EQ(controller["actuators"], json({"u1", "u2"}));
  EXPECT_TRUE(none["controller"]["decoupler"].is_null());
}

// `mimo.models`: the coupled plant and the same plant with twice its gains, one set of PIs and
// one static decoupler for both. sigma_max(S) of each recomputed here from the transfer
// functions (the 2x plant as the decoupler doubled: G (2 W) C = (2 G) W C) is within the bound,
// and equals the report's per-model figure.
TEST_F(TunePidStudy, MimoLoopsTunedOnTwoModelsMeetTheBoundOnBoth) {
  std::string spec = mimo_spec(
      "  decoupler: static\n  structure: PI\n  max_peak_sensitivity: 1.5\n  setpoint_weight: 1\n"
      "  load_weight: 0\n  local_evaluations: 200\n  models:\n"
      "    - A: [[-1, 0, 0, 0], [1, -1, 0, 0], [0, 0, -0.5, 0], [0, 0, 0.5, -0.5]]\n"
      "      B: [[2, 0], [0, 0], [0, 1], [0, 0]]\n"
      "      C: [[0, 1, 0, 0.8], [0, 0.6, 0, 1]]\n"
      "      D: [[0, 0], [0, 0]]\n"
      "      inputs: [u1, u2]\n      outputs: [y1, y2]\n");
  const json j = tune(write("m.yaml", spec));
  const Decoupler W = static_decoupler(j);
  const Decoupler W2 = [W](int r, int c, Complex s) { return 2.0 * W(r, c, s); };
  const double sigma[2] = {mimo_peaks(j, W).sigma, mimo_peaks(j, W2).sigma};
  const json& models = j["mimo"]["multi_model"]["models"];
  ASSERT_EQ(models.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    EXPECT_LE(sigma[k], 1.5 * (1.0 + 1e-3)) << k;
    EXPECT_NEAR(models[k]["sigma_max_S"].get<double>(), sigma[k], 2e-3 * sigma[k]) << k;
  }
  EXPECT_EQ(j["mimo"]["multi_model"]["cost"], "worst_case");
  EXPECT_DOUBLE_EQ(
      j["mimo"]["objective"].get<double>(),
      std::max(models[0]["objective"].get<double>(), models[1]["objective"].get<double>()));
  const std::pair<std::string, std::string> bad[] = {
      {"  multi_model: mean\n", "applies with models only"},
      {"  decoupler: simplified\n  models: [{num: [1], den: [1, 1]}]\n", "dynamic decoupler"},
      {"  models: [{num: [1], den: [1, 1]}]\n", "mimo.models[0]"}};
  for (const auto& [extra, fragment] : bad) {
    try {
      keelson::studies::TunePidStudy(write("e.yaml", mimo_spec(extra)));
      ADD_FAILURE() << "accepted: " << extra;
    } catch (const keelson::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  }
}

TEST_F(TunePidStudy, PerLoopPeakBoundHoldsWithTheOtherLoopClosed) {
  // Loop one's |S_11| bounded below the 1.5 that bounds sigma_max(S) >= |S_11|, and the
  // control effort sigma_max(W C S) above its floor sigma_max(G(0)^-1) = 3.2788
  // (sigma_max([[1, -0.8], [-0.6, 1]])/0.52 = 1.70499/0.52), where the free optimum sits.
  std::string spec = mimo_spec(
      "  decoupler: none\n  structure: PI\n  max_peak_sensitivity: 1.5\n  setpoint_weight: 1\n"
      "  load_weight: 0\n  local_evaluations: 200\n  max_control_effort: 3.4\n");
  spec.replace(spec.find("actuator: u1}"), 13, "actuator: u1, max_peak_sensitivity: 1.25}");
  const json j = tune(write("p.yaml", spec));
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

TEST_F(TunePidStudy, IseObjectiveIsTheWeightedSumOverTheLoops) {
  std::string spec = mimo_spec("  structure: PI\n  objective: ISE\n  local_evaluations: 100\n");
  spec.replace(spec.find("actuator: u1}"), 13, "actuator: u1, weight: 4}");
  const json j = tune(write("w.yaml", spec));
  const double J0 = j["loops"][0]["objective"], J1 = j["loops"][1]["objective"];
  EXPECT_GT(J0, 0.0);
  EXPECT_GT(J1, 0.0);
  EXPECT_NEAR(j["mimo"]["objective"].get<double>(), 4.0 * J0 + J1, 1e-9 * (4.0 * J0 + J1));
}

// `models`: one PI tuned on k/(s+1)^4 for k = 1 (the plant), 2.5 and 0.5 at once. M_S of each
// model recomputed here on a dense grid from the returned gains (with the hold's 2nd-order Pade,
// as tuned) is within the bound on every model, while the single-point tuning the report gives
// A cascade's `delay` is the plant's input delay: the inner loop meets its bound with the exact
// delay (closed-form sweep here, with the hold's 2nd-order Pade as tuned), the report's inner
// M_S on the plant is that one, and the outer loop's plant holds it.
TEST_F(TunePidStudy, CascadeDelayIsThePlantInputDelay) {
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
    structure: PI
    max_peak_sensitivity: 1.5
    delay: 0.3
    global_evaluations: 200
    local_evaluations: 100
)";
  const json l = tune(write("c.yaml", spec))["loops"][0];
  const json& gi = l["inner_gains"];
  double inner_peak = 0.0;
  for (int k = 0; k <= 100000; ++k) {
    const Complex s(0.0, std::pow(10.0, -4.0 + 7.0 * k / 100000.0)), x = s * 0.025;
    const Complex Gi = std::exp(-0.3 * s) / (s + 1.0) * (1.0 - x / 2.0 + x * x / 12.0) /
                       (1.0 + x / 2.0 + x * x / 12.0);
    const Complex C = gi["Kp"].get<double>() + gi["Ki"].get<double>() / s;
    inner_peak = std::max(inner_peak, 1.0 / std::abs(1.0 + Gi * C));
  }
  EXPECT_LE(inner_peak, 1.5 * (1.0 + 1e-3));
  EXPECT_GT(inner_peak, 1.4);  // the bound binds with the delay
}

// beside it breaks the bound on the high-gain model; and the loop's gains are the controller's.
TEST_F(TunePidStudy, MultiModelLoopMeetsTheBoundOnEveryModel) {
  write("g.json", R"({"num":[1],"den":[1,4,6,4,1]})");
  const std::string extra =
      "    structure: PI\n    t_final: 200\n    models:\n      - {num: [2.5], den: [1, 4, 6, 4, "
      "1]}\n"
      "      - {num: [0.5], den: [1, 4, 6, 4, 1]}\n";
  const json j = tune(write("m.yaml", siso_spec(extra)));
  const json& l = j["loops"][0];
  auto peak = [](const json& g, double k) {
    const double Kp = g["Kp"], Ki = g["Ki"];
    double ms = 0.0;
    for (int n = 0; n <= 100000; ++n) {
      const Complex s(0.0, std::pow(10.0, -3.0 + 6.0 * n / 100000.0)), x = s * 0.025;
      const Complex G = k / std::pow(s + 1.0, 4) * (1.0 - x / 2.0 + x * x / 12.0) /
                        (1.0 + x / 2.0 + x * x / 12.0);
      ms = std::max(ms, std::abs(1.0 / (1.0 + G * (Kp + Ki / s))));
    }
    return ms;
  };
  const double gains[3] = {1.0, 2.5, 0.5};
  const json& m = l["multi_model"];
  ASSERT_EQ(m["models"].size(), 3u);
  EXPECT_EQ(m["cost"], "worst_case");
  double worst = 0.0;
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(peak(l["gains"], gains[k]), 1.4 * (1.0 + 1e-4)) << k;
    EXPECT_NEAR(m["models"][k]["margins"]["M_S"].get<double>(), peak(l["gains"], gains[k]), 1e-3);
    worst = std::max(worst, m["models"][k]["objective"].get<double>());
  }
  EXPECT_NEAR(m["value"].get<double>(), worst, 1e-12 * worst);
  const json& single = m["single_point"];
  EXPECT_GT(peak(single["gains"], 2.5), 1.45);  // else the test proves nothing
  EXPECT_FALSE(single["feasible_on_all"].get<bool>());
  EXPECT_NEAR(single["models"][1]["M_S"].get<double>(), peak(single["gains"], 2.5), 1e-3);
  EXPECT_EQ(j["controller"]["loops"][0]["Kp"], l["gains"]["Kp"]);
}

TEST_F(TunePidStudy, MultiModelKeysAreCheckedWithTheirField) {
  write("g.json", R"({"num":[1],"den":[1,4,6,4,1]})");
  write("two.json", R"({"A": [[-1]], "B": [[1]], "C": [[1], [2]], "D": [[0], [0]],
                        "outputs": ["y", "w"]})");
  write("other_input.json", R"({"A": [[-1]], "B": [[1]], "C": [[1]], "D": [[0]],
                                "inputs": ["v"], "outputs": ["y1"]})");
  const std::pair<std::string, std::string> cases[] = {
      {"    multi_model: mean\n", "applies with models only"},
      {"    models: []\n", "loops[0].models"},
      {"    models: {num: [1], den: [1, 1]}\n", "non-empty list"},
      {"    models: [{num: [1], den: [1, 1]}]\n    multi_model: best\n", "not worst_case or mean"},
      {"    models: [two.json]\n", "loops[0].models[0]"},
      {"    models: [other_input.json]\n", "the loop's actuator"}};
  for (const auto& [extra, fragment] : cases) {
    try {
      keelson::studies::TunePidStudy(write("e.yaml", siso_spec(extra)));
      ADD_FAILURE() << "accepted: " << extra;
    } catch (const keelson::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  }
}

}  // namespace
