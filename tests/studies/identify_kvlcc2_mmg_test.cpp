// The MMG model of KVLCC2 identified from the real data (SIMMAN 2008, ../shared/data/kvlcc2, not
// in the repository) by the committed specs: identification/specs/kvlcc2-mmg-captive.yaml (HMRI
// captive tests) and kvlcc2-mmg-zigzag.yaml (six HSVA zig-zags, seven predicted). Oracle of the
// captive figures: tests/identification/reference/mmg_captive_hmri.py, an independent numpy
// transcription of the same regressions (its printed values below). Skipped with a message where
// the data are absent.
#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>

#include <gtest/gtest.h>

#include "keelson/common/error.hpp"
#include "keelson/modeling/model.hpp"
#include "keelson/modeling/simulation.hpp"
#include "keelson/studies/identify_study.hpp"

namespace keelson::studies {
namespace {

namespace fs = std::filesystem;
const std::string kData = KEELSON_SHARED_DIR "/data/kvlcc2";
const std::string kSpecs = KEELSON_SOURCE_DIR "/identification/specs/";

double fitted(const IdentifyStudyResult& r, const std::string& name) {
  const int i = r.estimate.index(name);
  EXPECT_GE(i, 0) << name;
  return i >= 0 ? r.estimate.values[i] : NAN;
}
double standard_error(const IdentifyStudyResult& r, const std::string& name) {
  return r.estimate.standard_errors[r.estimate.index(name)];
}

// The numpy oracle prints (value +- standard error): Y_v -0.3190909611 +- 0.004008, Y_vvv
// -0.6542531439, a_H 0.447346556 +- 0.06121, N_v -0.1342279024 +- 0.001233, N_vvv 0.06835318206,
// x_H_prime -0.6262921658 +- 0.09547, f_alpha 2.321717711 +- 0.07497 and, with t_R at 0.387,
// X_vv 0.1229769318, X_vvvv -0.1857728147. Same equations, same data: equal to rounding (1e-8
// relative).
TEST(Kvlcc2Mmg, CaptiveFitEqualsTheIndependentRegression) {
  if (!fs::exists(kData + "/hmri_captive/captive.csv"))
    GTEST_SKIP() << "KVLCC2 data not found at " << kData
                 << " (see ../shared/data/kvlcc2/README.md)";
  const IdentifyStudyResult r = IdentifyStudy(kSpecs + "kvlcc2-mmg-captive.yaml").run();
  std::cout << r.text;
  const std::vector<std::pair<std::string, double>> oracle = {
      {"mmg.Y_v", -0.3190909611}, {"mmg.Y_vvv", -0.6542531439},  {"mmg.a_H", 0.447346556},
      {"mmg.N_v", -0.1342279024}, {"mmg.N_vvv", 0.06835318206},  {"mmg.f_alpha", 2.321717711},
      {"mmg.X_vv", 0.1229769318}, {"mmg.X_vvvv", -0.1857728147}, {"mmg.x_H_prime", -0.6262921658}};
  for (const auto& [name, value] : oracle)
    EXPECT_NEAR(fitted(r, name), value, 1e-8 * std::fabs(value)) << name;
  EXPECT_NEAR(standard_error(r, "mmg.Y_v"), 0.004008, 1e-6);
  EXPECT_NEAR(standard_error(r, "mmg.a_H"), 0.06121, 1e-5);
  EXPECT_NEAR(standard_error(r, "mmg.x_H_prime"), 0.09547, 1e-5);
  EXPECT_NEAR(standard_error(r, "mmg.f_alpha"), 0.07497, 1e-5);
  // Against the published hull (Yasukawa & Yoshimura 2015): Y'v -0.315, N'v -0.137 within 3 %.
  EXPECT_NEAR(fitted(r, "mmg.Y_v"), -0.315, 0.03 * 0.315);
  EXPECT_NEAR(fitted(r, "mmg.N_v"), -0.137, 0.03 * 0.137);
  ASSERT_TRUE(r.identified.has_value());
  EXPECT_EQ(r.identified->uncertainty.names.size(), 9u);
}

// t_R free: these data put it at 1.42 +- 0.24, outside the model's [0, 1): refused by name.
TEST(Kvlcc2Mmg, AnUnphysicalCaptiveValueIsRefusedByName) {
  if (!fs::exists(kData + "/hmri_captive/captive.csv"))
    GTEST_SKIP() << "KVLCC2 data not found at " << kData;
  const fs::path dir = fs::temp_directory_path() / ("keelson-mmg-tR-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::string text;
  {
    std::ifstream in(kSpecs + "kvlcc2-mmg-captive.yaml");
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  text.replace(text.find("mmg.a_H,"), 8, "mmg.a_H, mmg.t_R,");
  text.replace(text.find("../templates/"), 13, kSpecs + "../templates/");
  text.replace(text.find("../../../shared"), 15, KEELSON_SHARED_DIR);
  std::ofstream(dir / "spec.yaml") << text;
  try {
    IdentifyStudy((dir / "spec.yaml").string()).run();
    FAIL() << "t_R = 1.42 accepted";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("the fitted mmg.t_R = 1.4"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("[0, 1)"), std::string::npos);
  }
  fs::remove_all(dir);
}

// No data needed: the spec's free list is checked against the vehicle first, at its line.
TEST(Kvlcc2Mmg, AnUnknownMmgNameInASpecIsRefusedAtItsLine) {
  const fs::path dir =
      fs::temp_directory_path() / ("keelson-mmg-free-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "spec.yaml") << "vehicle: " << KEELSON_SOURCE_DIR
                                   << "/identification/templates/kvlcc2-mmg-hsva.yaml\n"
                                      "method: output-error\nfree: [mmg.N_r, mmg.Y_q]\n"
                                      "measured: [r]\ndata: []\n";
  try {
    IdentifyStudy((dir / "spec.yaml").string()).run();
    FAIL() << "mmg.Y_q accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("spec.yaml:3: free: 'mmg.Y_q' is not a coefficient of "
                                         "vehicle kvlcc2-mmg-hsva (nor an mmg parameter"),
              std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

// The track error of a prediction: data simulated by kvlcc2-mmg-hsva itself (Dormand-Prince),
// fitted on one run, predicted on a copy whose y is moved 2 m after the first sample. The
// prediction starts from the first sample and follows the true track, so its track RMSE is
// 2 sqrt((N - 1) / N) m up to the integrators' difference (1 cm here).
TEST(IdentifyTrack, ThePredictionReportsThePositionError) {
  const fs::path dir =
      fs::temp_directory_path() / ("keelson-mmg-track-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string vehicle = KEELSON_SOURCE_DIR "/identification/templates/kvlcc2-mmg-hsva.yaml";
  const modeling::Model m = modeling::load_model(vehicle);
  modeling::InputSchedule schedule;
  schedule.set_constant("n", 10.23);
  for (int k = 0; k < 4; ++k) schedule.add_step("delta", 20.0 * k, (k % 2 ? -0.2 : 0.2));
  modeling::SimulationOptions opt;
  opt.t_final = 60.0;
  opt.dt = 0.5;
  opt.integrator = modeling::Integrator::kDormandPrince;
  const modeling::Trajectory traj =
      modeling::simulate(m, m.state_vector({{"u", 1.1776}}), schedule.law(m), opt);
  const std::vector<std::string> states = {"u", "v", "r", "x", "y", "psi"};
  auto write = [&](const fs::path& path, double y_shift) {
    std::ofstream out(path);
    out.precision(17);
    out << "t,u,v,r,x,y,psi,delta,n\n";
    for (size_t k = 0; k < traj.size(); ++k) {
      out << traj.t[k];
      for (const auto& name : states)
        out << "," << traj.x[k][m.state_index(name)] + (name == "y" && k > 0 ? y_shift : 0.0);
      out << "," << traj.u[k][m.input_index("delta")] << "," << traj.u[k][m.input_index("n")]
          << "\n";
    }
  };
  write(dir / "a.csv", 0.0);
  write(dir / "b.csv", 2.0);
  const std::string columns =
      "    time: t\n    columns: {t: {column: t}, u: {column: u}, v: {column: v}, r: {column: r}, "
      "x: {column: x}, y: {column: y}, psi: {column: psi}, delta: {column: delta}, n: {column: "
      "n}}\n";
  std::ofstream(dir / "spec.yaml")
      << "vehicle: " << vehicle
      << "\nmethod: output-error\nfree: [mmg.N_r]\n"
         "measured: [u, v, r, psi]\nsubsteps: 5\ndata:\n  - file: a.csv\n"
      << columns << "predict:\n  - file: b.csv\n"
      << columns;
  const IdentifyStudyResult r = IdentifyStudy((dir / "spec.yaml").string()).run();
  ASSERT_EQ(r.json["predictions"].size(), 1u);
  const double N = static_cast<double>(traj.size());
  EXPECT_NEAR(r.json["predictions"][0]["track_rmse"].get<double>(), 2.0 * std::sqrt((N - 1) / N),
              0.01);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace keelson::studies
