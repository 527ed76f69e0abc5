// Export of discrete state-space controllers (static LQR gain, LQG, continuous designs
// discretised at export): the library reference against independent oracles (lti::step,
// frequency response at the prewarp frequency, the Hanus fixed point), then the generated code
// built with g++ and clang++ and its self-test run (double 1e-12, float 1e-5, heap forbidden).
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "export/compile_helpers.hpp"
#include "keelson/common/error.hpp"
#include "keelson/export/export.hpp"
#include "keelson/export/internal/steps.hpp"
#include "keelson/lti/lti.hpp"
#include "keelson/lti/lti_json.hpp"
#include "keelson/synthesis/lqr.hpp"

namespace keelson::exporting {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using nlohmann::json;
namespace fs = std::filesystem;

const double kInf = std::numeric_limits<double>::infinity();

// Discrete diving-like plant (w q theta z; delta_s), ZOH at 0.1 s of the REMUS 100 diving
// subsystem at 1.5 m/s (keelson linearize remus100 --speed 1.5 --subsystem diving).
lti::StateSpace diving_plant() {
  lti::StateSpace p;
  p.A.resize(4, 4);
  p.A << -0.78209, 0.58881, 0.020748, 0, 4.5091, -0.49725, -0.70930, 0, 0, 0.99613, 0, 0, 0.99613,
      0, -1.5, 0;
  p.B.resize(4, 1);
  p.B << -0.28199, -1.5980, 0, 0;
  p.C = MatrixXd::Identity(4, 4);
  p.D = MatrixXd::Zero(4, 1);
  p.states = p.outputs = {"w", "q", "theta", "z"};
  p.inputs = {"delta_s"};
  return lti::c2d(p, 0.1, lti::Discretization::Zoh);
}

// LQR u = -K x on the diving plant, as `keelson lqr --out` writes it (a static gain).
json lqr_gain_file() {
  const lti::StateSpace p = diving_plant();
  const VectorXd q = (VectorXd(4) << 1, 10, 100, 1).finished();
  const auto reg = synthesis::lqr(p, q.asDiagonal().toDenseMatrix(), MatrixXd::Constant(1, 1, 200));
  lti::StateSpace k = lti::StateSpace::gain(-reg.K, p.Ts);
  k.inputs = p.states;
  k.outputs = p.inputs;
  json j = lti::to_json(k);
  j["u_min"] = {-0.237};
  j["u_max"] = {0.237};
  return j;
}

// LQG from the measured depth and pitch; the anti-windup gain is the plant's B, so the estimator
// is driven by the applied (limited) fin angle.
json lqg_file() {
  lti::StateSpace p = diving_plant();
  p.C = MatrixXd::Zero(2, 4);
  p.C(0, 2) = 1;
  p.C(1, 3) = 1;
  p.D = MatrixXd::Zero(2, 1);
  p.outputs = {"theta", "z"};
  const VectorXd q = (VectorXd(4) << 1, 10, 100, 1).finished();
  const auto reg = synthesis::lqr(p, q.asDiagonal().toDenseMatrix(), MatrixXd::Constant(1, 1, 200));
  const auto kf = synthesis::lqe(p, MatrixXd::Identity(4, 4), 0.01 * MatrixXd::Identity(4, 4),
                                 1e-4 * MatrixXd::Identity(2, 2));
  json j = lti::to_json(synthesis::lqg(p, reg.K, kf.L));
  j["anti_windup_gain"] = lti::to_json(lti::StateSpace::gain(p.B))["D"];
  j["u_min"] = {-0.237};
  j["u_max"] = {0.237};
  return j;
}

// Continuous 2x2 PI + lead (D invertible, minimum phase), with a recorded crossover: exported
// with Tustin prewarped at 2 rad/s and Hanus anti-windup.
json pi_lead_file() {
  lti::StateSpace k;
  k.A = (MatrixXd(3, 3) << 0, 0, 0, 0, 0, 0, 0, 0, -5).finished();
  k.B = (MatrixXd(3, 2) << 1, 0, 0, 1, 1, 0.5).finished();
  k.C = (MatrixXd(2, 3) << 0.8, 0, -2, 0.1, 0.5, 0).finished();
  k.D = (MatrixXd(2, 2) << 2, 0.3, 0, 1.5).finished();
  k.inputs = {"e_psi", "e_z"};
  k.outputs = {"delta_r", "delta_s"};
  json j = lti::to_json(k);
  j["crossover_rad_s"] = 2.0;
  j["u_min"] = {-0.4, nullptr};
  j["u_max"] = {0.4, 0.3};
  return j;
}

// Continuous strictly proper (H-infinity-like, D = 0) controller: ZOH and observer anti-windup.
json strictly_proper_file() {
  lti::StateSpace k;
  k.A = (MatrixXd(3, 3) << -0.01, 1, 0, 0, -2, 1, 0, -4, -3).finished();
  k.B = (MatrixXd(3, 1) << 0, 0, 3).finished();
  k.C = (MatrixXd(1, 3) << 4, 1.5, 0.2).finished();
  k.D = MatrixXd::Zero(1, 1);
  k.inputs = {"e_z"};
  k.outputs = {"delta_s"};
  json j = lti::to_json(k);
  j["u_min"] = {-0.237};
  j["u_max"] = {0.237};
  return j;
}

ExportOptions options_named(const std::string& ns) {
  ExportOptions o;
  o.name_space = ns;
  return o;
}

TEST(StateSpaceReference, UnlimitedControllerReproducesTheStepResponse) {
  // Oracle: lti::step (exact sampled response of the discrete model).
  ExportOptions o = options_named("k");
  o.discretisation.Ts = 0.05;
  const DiscreteController c = read_state_space_controller(pi_lead_file(), "pi_lead", o);
  lti::StateSpace unlimited = c.sys;
  const auto r = lti::step(unlimited, 40 * 0.05, 41);
  for (int j = 0; j < 2; ++j) {
    DiscreteController cj = c;
    cj.u_min.setConstant(-kInf);
    cj.u_max.setConstant(kInf);
    StateSpaceController ref(cj);
    VectorXd e = VectorXd::Zero(2);
    e[j] = 1.0;
    for (int k = 0; k < 41; ++k) {
      const VectorXd u = ref.step(e);
      for (int i = 0; i < 2; ++i) EXPECT_NEAR(u[i], r.y[k](i, j), 1e-12) << k << " " << i << j;
      EXPECT_EQ(ref.status(), 0u);
    }
  }
}

TEST(StateSpaceReference, PrewarpedTustinMatchesTheContinuousResponseAtTheCrossover) {
  // Oracle: the bilinear map prewarped at w is exact at w: K_d(exp(j w Ts)) = K(j w).
  ExportOptions o = options_named("k");
  o.discretisation.Ts = 0.2;
  const DiscreteController c = read_state_space_controller(pi_lead_file(), "pi_lead", o);
  EXPECT_EQ(c.discretisation.method, "tustin prewarped");
  EXPECT_DOUBLE_EQ(c.discretisation.prewarp_rad_s, 2.0);
  const lti::StateSpace k = lti::lti_from_json(pi_lead_file(), "pi_lead");
  EXPECT_LT((lti::freqresp(c.sys, 2.0) - lti::freqresp(k, 2.0)).norm(), 1e-10);
  EXPECT_GT((lti::freqresp(c.sys, 10.0) - lti::freqresp(k, 10.0)).norm(), 1e-3);
  o.discretisation.prewarp_rad_s = 0.0;  // plain Tustin when asked
  EXPECT_EQ(read_state_space_controller(pi_lead_file(), "pi_lead", o).discretisation.method,
            "tustin");
}

TEST(StateSpaceReference, HanusConditionedIntegratorSettlesAtTheLimit) {
  // Discrete PI x+ = x + Ts Ki e, u = x + Kp e with Hanus L = Ts Ki / Kp: under a constant error
  // that saturates u, the fixed point of x+ = x + Ts Ki e + L (u_max - x - Kp e) is x = u_max
  // (no windup), so the output leaves the limit as soon as the error reverses.
  const double Ts = 0.1, Ki = 2.0, Kp = 0.5, u_max = 1.0;
  lti::StateSpace pi;
  pi.A = MatrixXd::Ones(1, 1);
  pi.B = MatrixXd::Constant(1, 1, Ts * Ki);
  pi.C = MatrixXd::Ones(1, 1);
  pi.D = MatrixXd::Constant(1, 1, Kp);
  pi.Ts = Ts;
  const VectorXd lo = VectorXd::Constant(1, -u_max), hi = VectorXd::Constant(1, u_max);
  const DiscreteController c = prepare(pi, lo, hi, AntiWindup::Auto, {}, {}, 0.0, "pi");
  ASSERT_EQ(c.anti_windup_kind, AntiWindup::Hanus);
  EXPECT_NEAR(c.anti_windup(0, 0), Ts * Ki / Kp, 1e-15);
  StateSpaceController ref(c);
  for (int k = 0; k < 200; ++k) ref.step(VectorXd::Constant(1, 5.0));
  EXPECT_EQ(ref.status(), kStatusSaturated);
  EXPECT_NEAR(ref.state()[0], u_max, 1e-12);
  EXPECT_NEAR(ref.step(VectorXd::Constant(1, -0.1))[0], u_max - 0.1 * Kp, 1e-12);
  EXPECT_EQ(ref.status(), 0u);
  // Without conditioning the state winds up to far beyond the limit.
  StateSpaceController plain(prepare(pi, lo, hi, AntiWindup::None, {}, {}, 0.0, "pi"));
  for (int k = 0; k < 200; ++k) plain.step(VectorXd::Constant(1, 5.0));
  EXPECT_GT(plain.state()[0], 100.0);
}

TEST(StateSpaceReference, AntiWindupChoiceAndObserverGainStability) {
  ExportOptions o = options_named("k");
  o.discretisation.Ts = 0.1;
  o.discretisation.method = lti::Discretization::Zoh;
  const DiscreteController sp = read_state_space_controller(strictly_proper_file(), "sp", o);
  EXPECT_EQ(sp.anti_windup_kind, AntiWindup::Observer);
  EXPECT_EQ(sp.discretisation.method, "zoh");
  const MatrixXd closed = sp.sys.A - sp.anti_windup * sp.sys.C;
  EXPECT_LT(Eigen::EigenSolver<MatrixXd>(closed).eigenvalues().cwiseAbs().maxCoeff(), 1.0);
  EXPECT_EQ(read_state_space_controller(lqr_gain_file(), "lqr", o).anti_windup_kind,
            AntiWindup::None);
  EXPECT_EQ(read_state_space_controller(lqg_file(), "lqg", o).anti_windup_kind, AntiWindup::Given);
  o.anti_windup = AntiWindup::Hanus;
  EXPECT_THROW(read_state_space_controller(strictly_proper_file(), "sp", o), InputError);
}

TEST(StateSpaceReference, NonFiniteMeasurementHoldsTheOutputAndTheState) {
  ExportOptions o = options_named("k");
  StateSpaceController ref(read_state_space_controller(lqg_file(), "lqg", o));
  ref.step((VectorXd(2) << 0.01, 0.5).finished());
  const VectorXd u = ref.step((VectorXd(2) << 0.02, 0.4).finished());
  const VectorXd x = ref.state();
  const VectorXd held = ref.step((VectorXd(2) << std::nan(""), 0.4).finished());
  EXPECT_EQ(ref.status(), kStatusNonFiniteInput);
  EXPECT_EQ(held, u);
  EXPECT_EQ(ref.state(), x);
}

// Message of the InputError export_controller throws, or "" if none.
std::string refusal(const json& j, const ExportOptions& o = options_named("k")) {
  try {
    export_controller(j, "K.json", o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(StateSpaceExport, BadControllerFilesAreRefusedNamingTheField) {
  json j = lqg_file();
  j.erase("B");
  EXPECT_NE(refusal(j).find("\"B\""), std::string::npos) << refusal(j);
  j = lqg_file();
  j["C"][0].push_back(1.0);
  EXPECT_NE(refusal(j).find("C row 1"), std::string::npos) << refusal(j);
  j = lqg_file();
  j["A"][1][2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(refusal(j).find("A[1][2] is not finite"), std::string::npos) << refusal(j);
  j = lqg_file();
  j["type"] = "fuzzy";
  EXPECT_NE(refusal(j).find("unknown type 'fuzzy'"), std::string::npos) << refusal(j);
  j = lqg_file();
  j["u_max"] = {0.1, 0.2};
  EXPECT_NE(refusal(j).find("u_max must be a list of 1"), std::string::npos) << refusal(j);
  j = lqg_file();
  j["anti_windup_gain"] = {{1.0}};
  EXPECT_NE(refusal(j).find("anti_windup_gain must be 4x1"), std::string::npos) << refusal(j);
  EXPECT_NE(refusal(pi_lead_file()).find("--Ts"), std::string::npos);  // continuous, no Ts
  EXPECT_NE(refusal(lqg_file(), options_named("2fast")).find("--namespace"), std::string::npos);
  ExportOptions o = options_named("k");
  o.u_max = {{"delta_r", 0.1}};
  EXPECT_NE(refusal(lqg_file(), o).find("'delta_r', which is not a controller output"),
            std::string::npos);
}

TEST(StateSpaceExport, OutputIsReproducibleAndRecordsTheChoices) {
  ExportOptions o = options_named("depth_pi");
  o.discretisation.Ts = 0.05;
  const ExportResult a = export_controller(pi_lead_file(), "pi_lead", o);
  const ExportResult b = export_controller(pi_lead_file(), "pi_lead", o);
  ASSERT_EQ(a.files.size(), 3u);
  for (size_t i = 0; i < a.files.size(); ++i) EXPECT_EQ(a.files[i].content, b.files[i].content);
  EXPECT_EQ(a.files[0].name, "depth_pi.hpp");
  EXPECT_NE(a.files[0].content.find("Discretisation: tustin prewarped at 2 rad/s"),
            std::string::npos);
  EXPECT_NE(a.files[0].content.find("Anti-windup: hanus"), std::string::npos);
  EXPECT_EQ(a.report["discretisation"]["method"], "tustin prewarped");
  EXPECT_EQ(a.report["anti_windup"], "hanus");
  EXPECT_TRUE(a.report["u_min"][1].is_null());
}

// Each kind exported and its self-test built and run with g++ and clang++ (once per kind).
TEST(GeneratedStateSpace, StaticLqrGainReproducesTheLibrary) {
  testing::expect_exported_selftest_passes("lqr_gain", lqr_gain_file(), options_named("lqr_gain"));
}

TEST(GeneratedStateSpace, LqgWithEstimatorAntiWindupReproducesTheLibrary) {
  testing::expect_exported_selftest_passes("lqg", lqg_file(), options_named("lqg"));
}

TEST(GeneratedStateSpace, PrewarpedTustinHanusReproducesTheLibrary) {
  ExportOptions o = options_named("pi_lead");
  o.discretisation.Ts = 0.05;
  o.scalar = "float";
  testing::expect_exported_selftest_passes("pi_lead", pi_lead_file(), o);
}

TEST(GeneratedStateSpace, ZohObserverAntiWindupReproducesTheLibrary) {
  ExportOptions o = options_named("sp_zoh");
  o.discretisation = {0.1, lti::Discretization::Zoh, -1.0};
  testing::expect_exported_selftest_passes("sp_zoh", strictly_proper_file(), o);
}

TEST(GeneratedStateSpace, HeapGuardAbortsOnAnAllocation) {
  // The guard must bite: the same self-test with one allocation while forbidden aborts.
  const fs::path dir =
      fs::temp_directory_path() / ("keelson_export_probe_" + std::to_string(::getpid()));
  write_export(export_controller(lqg_file(), "lqg", options_named("lqg")), dir);
  const testing::RunResult build = testing::compile("g++", dir / "lqg_selftest.cpp", dir / "probe",
                                                    "-DKEELSON_SELFTEST_HEAP_PROBE");
  ASSERT_EQ(build.exit_code, 0) << build.out;
  const testing::RunResult run = testing::run_command((dir / "probe").string());
  EXPECT_TRUE(run.exit_code == -1 || run.exit_code == 134)  // SIGABRT, directly or via the shell
      << run.exit_code << ", expected an abort:\n"
      << run.out;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace keelson::exporting
