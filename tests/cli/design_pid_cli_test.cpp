// `keelson design` kind "pid" on the nonlinear REMUS 100: the depth and heading loops become
// cascades by default (their plants are unstable / integrating), the speed loop a single PI. A
// short mission keeps the vehicle stable and on its references; the IAE in the summary is
// recomputed from the written runs CSV and the scenario's references (trapezoid rule), the
// cascades and the single loop are accepted by `keelson export` (and exported by design), and a
// bad pid: key is refused with its line and field.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"
#include "cli/design_runs.hpp"
#include "keelson/modeling/guidance.hpp"

namespace {

namespace fs = std::filesystem;
using keelson::testing::CliResult;
using keelson::testing::run_cli;
using nlohmann::json;

class DesignPidCli : public keelson::testing::ScratchDirTest {};

constexpr const char* kScenario = R"yaml(name: short
speed: 1.5
duration: 60
initial: {depth: 8, heading_deg: 0}
depth_profile:
  max_rate: 0.3
  setpoints:
    - {t: 5, depth: 12}
heading_profile:
  max_rate_deg: 3
  setpoints:
    - {t: 5, heading_deg: 20}
)yaml";

std::string spec(const std::string& depth_pid) {
  return "vehicle: remus100\n"
         "operating_point: {speed: 1.5, depth: 10}\n"
         "controllers: [pid]\n"
         "loops:\n"
         "  - {name: depth, subsystem: diving, track: z, pid: " +
         depth_pid +
         "}\n"
         "  - {name: heading, subsystem: steering, track: psi, pid: {evaluations: 200}}\n"
         "  - {name: speed, subsystem: speed, track: u, pid: {evaluations: 200}}\n"
         "scenarios: [short.yaml]\n";
}

TEST_F(DesignPidCli, CascadesKeepRemusOnItsReferencesAndExport) {
  const std::string scenario = write("short.yaml", kScenario);
  const std::string file = write("spec.yaml", spec("{evaluations: 200}"));
  const fs::path out = dir_ / "out";
  const CliResult r = run_cli("design " + file + " --out " + out.string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json summary = json::parse(r.out);
  ASSERT_EQ(summary["runs"].size(), 1u);

  // Structures chosen by the defaults, and the linear loop at the plant input is stable.
  auto record = [&](const std::string& loop) {
    return json::parse(std::ifstream(out / "controllers" / ("pid-" + loop + ".json")));
  };
  const json depth = record("depth"), heading = record("heading"), speed = record("speed");
  EXPECT_EQ(depth["type"], "pid_cascade");
  EXPECT_EQ(depth["inner"]["loops"][0]["measurement"], "theta");
  EXPECT_EQ(heading["type"], "pid_cascade");
  EXPECT_EQ(heading["inner"]["loops"][0]["measurement"], "r");
  EXPECT_EQ(speed["type"], "pid");
  ASSERT_EQ(summary["margins"].size(), 3u);
  for (const json& m : summary["margins"]) EXPECT_TRUE(m["closed_loop_stable"].get<bool>()) << m;

  // IAE recomputed from the trajectory and the scenario's own references; bounded errors.
  const keelson::modeling::guidance::Scenario sc =
      keelson::modeling::guidance::load_scenario(scenario);
  const auto csv = keelson::testing::read_run_csv(out / "runs" / "pid-short.csv");
  ASSERT_GT(csv.rows.size(), 1000u);
  EXPECT_NEAR(csv.rows.back()[0], 60.0, 1e-6);
  for (const json& m : summary["runs"][0]["tracking"]) {
    const std::string s = m["signal"];
    const auto errors = keelson::testing::tracking_errors(csv, sc, s);
    const double iae = keelson::testing::trapezoidal_iae(errors);
    double worst = 0.0;
    for (const auto& [t, e] : errors) worst = std::max(worst, std::fabs(e));
    EXPECT_NEAR(m["iae"].get<double>(), iae, 1e-9 * (1.0 + iae)) << s;
    // Starting 2 m above the profile, 4 m and 20 deg steps at rate limits: a stable autopilot
    // stays within metres / degrees and ends on the reference.
    const double bound = s == "z" ? 2.5 : s == "psi" ? 5.0 * M_PI / 180.0 : 0.2;
    EXPECT_LT(worst, bound) << s;
    EXPECT_LT(std::fabs(errors.back().second), 0.05 * bound) << s << " at the end";
  }

  // Each record is a controller JSON the exporter takes, the cascades too, and design exported
  // them (the generated cascade is checked in tests/export/).
  for (const std::string loop : {"depth", "heading", "speed"}) {
    const std::string k = (out / "controllers" / ("pid-" + loop + ".json")).string();
    const CliResult e = run_cli("export " + k + " --out " + (dir_ / "export").string());
    EXPECT_EQ(e.exit_code, 0) << k << ": " << e.err;
    fs::remove_all(dir_ / "export");
    EXPECT_TRUE(fs::exists(out / "code" / ("pid-" + loop) / ("keelson_pid_" + loop + ".hpp")))
        << loop;
  }
}

TEST_F(DesignPidCli, BadPidSettingsNameLineAndField) {
  write("short.yaml", kScenario);
  auto refused = [&](const std::string& depth_pid, const std::string& what) {
    const std::string file = write("bad.yaml", spec(depth_pid));
    const fs::path out = dir_ / "bad-out";
    const CliResult r = run_cli("design " + file + " --out " + out.string());
    EXPECT_EQ(r.exit_code, 2) << depth_pid;
    EXPECT_NE(r.err.find(":5: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  };
  refused("{structure: cascde}", "loops[0].pid.structure");
  refused("{Kp: 3}", "Kp");
  refused("{inner: psi}", "loops[0].pid.inner");
  refused("{structure: single, inner_limit: 0.3}", "loops[0].pid.inner_limit");
  refused("{min_phase_margin: 200}", "loops[0].pid.min_phase_margin");
}

}  // namespace
