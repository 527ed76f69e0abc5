// keelson identify: a synthetic captive data set written here (REMUS 100 sway forces from the
// Prestero 2001 equations as in the Hyun thesis' MATLAB appendix, transcribed independently),
// fitted through the command line; bad specs exit 2 and unidentifiable sets exit 1, both naming the
// cause.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"
#include "keelson/modeling/model.hpp"
#include "keelson/modeling/simulation.hpp"

namespace {

namespace fs = std::filesystem;
using keelson::testing::CliResult;
using keelson::testing::run_cli;

class IdentifyCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("keelson-identify-cli-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    // Y = Yvv v|v| + Yuv u v + Yur u r + Yrr r|r| (Hyun thesis: -1310, -28.6, 5.22, 0.632),
    // u = 1.54 m/s.
    std::ofstream csv(dir_ / "captive.csv");
    csv.precision(17);  // the data must not round away the 1e-8 recovery
    csv << "v [m/s],r [deg/s],Y [N]\n";
    for (double v : {-0.2, -0.1, 0.0, 0.1, 0.2})
      for (double r_deg : {-10.0, 0.0, 10.0}) {
        const double r = r_deg * M_PI / 180, u = 1.54;
        // Yrr r|r| (0.632) is not free: the fit takes it from the vehicle, so the data carry it.
        csv << v << "," << r_deg << ","
            << (-1310 * v * std::fabs(v) - 28.6 * u * v + 5.22 * u * r + 0.632 * r * std::fabs(r))
            << "\n";
      }
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string spec(const std::string& free, const std::string& extra = "") {
    const fs::path p = dir_ / "spec.yaml";
    std::ofstream(p) << "vehicle: remus100\nmethod: captive\nfree: [" << free
                     << "]\noutput: out/remus-fitted.yaml\n"
                     << extra
                     << "data:\n  - file: captive.csv\n    columns:\n"
                        "      u: {column: \"v [m/s]\", scale: 0, offset: 1.54}\n"
                        "      v: {column: \"v [m/s]\"}\n"
                        "      r: {column: \"r [deg/s]\", unit: deg/s}\n"
                        "      Y: {column: \"Y [N]\"}\n";
    return p.string();
  }

  fs::path dir_;
};

TEST_F(IdentifyCli, FitsPrintsJsonAndWritesTheVehicle) {
  const CliResult r = run_cli("identify " + spec("Yvv, Yuv, Yur") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const std::map<std::string, double> truth = {{"Yvv", -1310}, {"Yuv", -28.6}, {"Yur", 5.22}};
  ASSERT_EQ(j["coefficients"].size(), 3u);
  for (const auto& c : j["coefficients"])
    EXPECT_NEAR(c["value"].get<double>(), truth.at(c["name"]),
                1e-8 * std::fabs(truth.at(c["name"])));
  EXPECT_EQ(j["fit"]["channels"][0]["name"], "Y");
  EXPECT_GT(j["fit"]["channels"][0]["r2"].get<double>(), 1 - 1e-12);
  // The identified vehicle is a vehicle file every other command accepts.
  const fs::path out = dir_ / "out" / "remus-fitted.yaml";
  ASSERT_TRUE(fs::exists(out));
  const CliResult show = run_cli("show " + out.string());
  EXPECT_EQ(show.exit_code, 0) << show.err;
  EXPECT_NE(show.out.find("standard_error"), std::string::npos);
  // Human output lists the coefficients.
  const CliResult text = run_cli("identify " + spec("Yvv, Yuv, Yur"));
  EXPECT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("Yuv"), std::string::npos) << text.out;
}

// The written vehicle keeps the fit's covariance (docs/uncertainty.md); a broken section is a bad
// vehicle file: exit 2, naming the file, line and field.
TEST_F(IdentifyCli, WrittenVehicleKeepsTheCovarianceAndItIsValidated) {
  ASSERT_EQ(run_cli("identify " + spec("Yvv, Yuv, Yur")).exit_code, 0);
  const fs::path out = dir_ / "out" / "remus-fitted.yaml";
  std::ifstream in(out);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string names = "names: [Yvv, Yuv, Yur]";
  const size_t at = text.find(names);
  ASSERT_NE(at, std::string::npos) << text;
  EXPECT_NE(text.find("uncertainty:"), std::string::npos);
  std::ofstream(dir_ / "broken.yaml") << text.replace(at, names.size(), "names: [Yvv, Yuv, Yxx]");
  const CliResult r = run_cli("show " + (dir_ / "broken.yaml").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("broken.yaml:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(": uncertainty.covariance.names[2]: 'Yxx' is neither"), std::string::npos)
      << r.err;
}

TEST_F(IdentifyCli, UnidentifiableSetExitsOneNamingIt) {
  // Ywp multiplies w*p, zero on these data: never a silent value, no file written.
  const CliResult r = run_cli("identify " + spec("Yvv, Yuv, Ywp"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("unidentifiable coefficients: Ywp"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "out" / "remus-fitted.yaml"));
  // With fix_unidentifiable the set is reduced and the fit goes through.
  const CliResult fixed =
      run_cli("identify " + spec("Yvv, Yuv, Yur, Ywp", "fix_unidentifiable: true\n"));
  EXPECT_EQ(fixed.exit_code, 0) << fixed.err;
}

TEST_F(IdentifyCli, BadSpecExitsTwoNamingTheKey) {
  CliResult r = run_cli("identify " + spec("Yvv", "methd: captive\n"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("methd: unknown key"), std::string::npos) << r.err;
  r = run_cli("identify " + (dir_ / "missing.yaml").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("cannot read '" + (dir_ / "missing.yaml").string() + "'"), std::string::npos)
      << r.err;
  r = run_cli("identify " + spec("Yxx"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("spec.yaml:3: free: 'Yxx' is not a coefficient of vehicle remus100"),
            std::string::npos)
      << r.err;
}

// --predict and --out: a held-out run added on the command line, the report and the runs'
// trajectories published to an output folder; an ambiguous --predict and a folder keelson did
// not write exit 2 before the fit. The runs: kvlcc2-mmg-hsva's own (Dormand-Prince), so the
// prediction's track error is the integrators' difference only.
TEST(IdentifyCliPredict, AddsHeldOutRunsAndPublishesTheirTrajectories) {
  const fs::path dir =
      fs::temp_directory_path() / ("keelson-identify-predict-cli-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string vehicle = KEELSON_SOURCE_DIR "/identification/templates/kvlcc2-mmg-hsva.yaml";
  const keelson::modeling::Model m = keelson::modeling::load_model(vehicle);
  for (const double sign : {1.0, -1.0}) {
    keelson::modeling::InputSchedule schedule;
    schedule.set_constant("n", 10.23);
    schedule.add_step("delta", 0.0, 0.2 * sign);
    schedule.add_step("delta", 20.0, -0.2 * sign);
    keelson::modeling::SimulationOptions opt;
    opt.t_final = 40.0;
    opt.dt = 0.5;
    opt.integrator = keelson::modeling::Integrator::kDormandPrince;
    const keelson::modeling::Trajectory tr =
        keelson::modeling::simulate(m, m.state_vector({{"u", 1.1776}}), schedule.law(m), opt);
    std::ofstream out(dir / (sign > 0 ? "a.csv" : "b.csv"));
    out.precision(17);
    out << "t,u,v,r,x,y,psi,delta,n\n";
    for (size_t k = 0; k < tr.size(); ++k) {
      out << tr.t[k];
      for (const char* s : {"u", "v", "r", "x", "y", "psi"})
        out << "," << tr.x[k][m.state_index(s)];
      out << "," << tr.u[k][m.input_index("delta")] << "," << tr.u[k][m.input_index("n")] << "\n";
    }
  }
  const std::string columns =
      "    time: t\n    columns: {t: {column: t}, u: {column: u}, v: {column: v}, r: {column: "
      "r}, x: {column: x}, y: {column: y}, psi: {column: psi}, delta: {column: delta}, n: "
      "{column: n}}\n";
  std::ofstream(dir / "spec.yaml") << "vehicle: " << vehicle
                                   << "\nmethod: output-error\nfree: [mmg.N_r]\n"
                                      "measured: [u, v, r, psi]\nsubsteps: 5\ndata:\n"
                                      "  - file: a.csv\n"
                                   << columns;
  const std::string spec = (dir / "spec.yaml").string();
  const CliResult r = run_cli("identify " + spec + " --predict " + (dir / "b.csv").string() +
                              " --out " + (dir / "out").string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["predictions"].size(), 1u);
  EXPECT_LT(j["predictions"][0]["track_rmse"].get<double>(), 0.01);
  for (const char* f :
       {"report.txt", "report.json", "fit/a.csv", "predict/b.csv", ".keelson-output.json"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  std::ifstream traj(dir / "out" / "predict" / "b.csv");
  std::string header;
  std::getline(traj, header);
  EXPECT_EQ(header.rfind("t,u,v,", 0), 0u) << header;
  EXPECT_NE(header.find(",cmd_delta,cmd_n,measured_u,"), std::string::npos) << header;

  // Two entries that read their files differently: a bare --predict FILE is ambiguous.
  std::ofstream(dir / "two.yaml") << "vehicle: " << vehicle
                                  << "\nmethod: output-error\nfree: [mmg.N_r]\n"
                                     "measured: [u, v, r, psi]\ndata:\n  - file: a.csv\n"
                                  << columns << "  - file: b.csv\n    resample: 1.0\n"
                                  << columns;
  CliResult bad = run_cli("identify " + (dir / "two.yaml").string() + " --predict b.csv");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("data[1]: --predict b.csv is ambiguous"), std::string::npos) << bad.err;
  // The published report is the printed one, with the lines the command adds.
  std::ifstream report_json(dir / "out" / "report.json");
  const nlohmann::json published = nlohmann::json::parse(report_json);
  EXPECT_EQ(published["out"], (dir / "out").string());
  std::stringstream report_txt;
  report_txt << std::ifstream(dir / "out" / "report.txt").rdbuf();
  EXPECT_NE(report_txt.str().find("wrote " + (dir / "out").string() + "/ (report and 2"),
            std::string::npos)
      << report_txt.str();

  // Refusals before the fit: a spec whose data file does not exist shows it (a fit would have
  // failed on the missing file instead). A folder with a file keelson did not write:
  std::ofstream(dir / "missing.yaml") << "vehicle: " << vehicle
                                      << "\nmethod: output-error\nfree: [mmg.N_r]\n"
                                         "measured: [u, v, r, psi]\ndata:\n  - file: none.csv\n"
                                      << columns;
  const std::string missing = (dir / "missing.yaml").string();
  fs::create_directories(dir / "mine");
  std::ofstream(dir / "mine" / "notes.txt") << "mine\n";
  bad = run_cli("identify " + missing + " --out " + (dir / "mine").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(bad.err.find("none.csv"), std::string::npos) << bad.err;
  EXPECT_TRUE(bad.out.empty()) << bad.out;
  EXPECT_TRUE(fs::exists(dir / "mine" / "notes.txt"));
  // The identified vehicle inside the folder --out replaces as a whole.
  bad = run_cli("identify " + missing + " --output " + (dir / "new" / "fitted.yaml").string() +
                " --out " + (dir / "new").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("would be written inside --out"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "new"));
  fs::remove_all(dir);
}

}  // namespace
