// `keelson design`: the built-in REMUS 100 study end to end. Every controller it designs keeps the
// nonlinear vehicle stable in every default scenario, and the table's numbers are recomputed here
// from the trajectories it wrote and the scenario references (trapezoidal IAE, max |e|); a spec
// with an error is refused with its line and field and leaves no output folder.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"
#include "cli/design_runs.hpp"
#include "export/compile_helpers.hpp"
#include "keelson/modeling/guidance.hpp"

namespace {

namespace fs = std::filesystem;
using keelson::testing::CliResult;
using keelson::testing::run_cli;
using nlohmann::json;

class DesignCli : public keelson::testing::ScratchDirTest {};

using keelson::testing::read_run_csv;
using keelson::testing::RunCsv;

// Cells of one Markdown table row: split at every '|' not escaped as '\|' (GitHub-flavoured
// Markdown tables), without the empty pieces before the first and after the last pipe.
size_t markdown_cells(const std::string& row) {
  size_t pipes = 0;
  for (size_t i = 0; i < row.size(); ++i)
    if (row[i] == '|' && (i == 0 || row[i - 1] != '\\')) ++pipes;
  return pipes - 1;
}

// Every table in a Markdown text: a header, a delimiter row of as many cells, and rows of as
// many cells (a pipe inside a cell, as in "max |e|", breaks this unless escaped).
void expect_valid_markdown_tables(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> table;
  auto check = [&] {
    if (table.empty()) return;
    ASSERT_GE(table.size(), 2u) << table[0];
    EXPECT_EQ(table[1].find_first_not_of("|-: "), std::string::npos) << table[1];
    for (const std::string& row : table)
      EXPECT_EQ(markdown_cells(row), markdown_cells(table[0])) << table[0] << "\n" << row;
    table.clear();
  };
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line[0] == '|')
      table.push_back(line);
    else
      check();
  }
  check();
}

TEST_F(DesignCli, DefaultStudyIsStableAndItsTableIsRecomputedFromTheRuns) {
  const fs::path out = dir_ / "out";
  const CliResult r = run_cli("design --out " + out.string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  {
    std::ifstream table(out / "table.md");
    std::stringstream text;
    text << table.rdbuf();
    expect_valid_markdown_tables(text.str());
  }
  const json summary = json::parse(r.out);
  for (const char* f : {"spec.yaml", "trim.json", "linear/depth.json", "table.md", "summary.json",
                        "controllers/lqr-depth.json", "controllers/mpc-heading.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  // Every kind the default asks for is designed (nmpc, minutes rather than seconds, is in
  // examples/remus100-autopilots).
  std::set<std::string> designed;
  for (const json& run : summary["runs"]) designed.insert(run["controller"].get<std::string>());
  EXPECT_EQ(designed, (std::set<std::string>{"lqr", "mpc", "pid", "hinf"}));
  EXPECT_TRUE(summary["missing"].empty());
  ASSERT_EQ(summary["runs"].size(), 4 * designed.size());  // x 4 scenarios
  for (const json& run : summary["runs"]) {
    const std::string name =
        run["controller"].get<std::string>() + "-" + run["scenario"].get<std::string>();
    const keelson::modeling::guidance::Scenario sc =
        keelson::modeling::guidance::load_scenario(run["scenario"].get<std::string>());
    const RunCsv csv = read_run_csv(out / "runs" / (name + ".csv"));
    ASSERT_GT(csv.rows.size(), 100u) << name;
    EXPECT_NEAR(csv.rows.back()[0], sc.duration, 1e-6) << name;
    for (const json& m : run["tracking"]) {
      const std::string s = m["signal"];
      const auto errors = keelson::testing::tracking_errors(csv, sc, s);
      const double iae = keelson::testing::trapezoidal_iae(errors);
      double worst = 0.0;
      for (const auto& [t, e] : errors) worst = std::max(worst, std::fabs(e));
      EXPECT_NEAR(m["iae"].get<double>(), iae, 1e-9 * (1 + iae)) << name << " " << s;
      EXPECT_NEAR(m["max_abs_error"].get<double>(), worst, 1e-12 * (1 + worst)) << name << " " << s;
      // Stable, and tracking: bounded errors over the whole mission (the profiles are rate
      // limited, so a working autopilot follows them within metres and degrees).
      const double bound = s == "z" ? 3.0 : s == "psi" ? 10 * M_PI / 180 : 0.3;
      EXPECT_LT(worst, bound) << name << " " << s;
    }
  }
  // The wall time of every stage is reported, in timings.json (docs/performance.md).
  const json timings = json::parse(std::ifstream(out / "timings.json"));
  for (const char* stage : {"trim and linearise", "design lqr", "design pid", "scenarios mpc",
                            "step responses", "report"})
    EXPECT_GE(timings["stage_seconds"].value(stage, -1.0), 0.0) << stage;
  // LQR's guaranteed robustness at the plant input (Kalman inequality |1 + L| >= 1): M_S = 1,
  // phase margin >= 60 deg, for every loop, integrators included.
  int lqr_loops = 0;
  for (const json& m : summary["margins"]) {
    if (m["controller"] != "lqr") continue;
    ++lqr_loops;
    EXPECT_TRUE(m["closed_loop_stable"].get<bool>()) << m;
    EXPECT_LT(m["M_S"].get<double>(), 1.0 + 1e-6) << m;
    EXPECT_GE(m["phase_margin_deg"].get<double>(), 60.0 - 1e-6) << m;
  }
  EXPECT_EQ(lqr_loops, 3);
  // Small steps: the nonlinear vehicle follows the linear design model (lti::step of the linear
  // closed loop, a second computation) within 8 % of the step: the quadratic drag w|w|, q|q|
  // accounts for about 3 % at 0.2 m (measured with tiny steps), sampling the continuous design at
  // Ts = 0.05 s (a Ts/2 lag at a crossover near 1 rad/s) for about as much again.
  for (const json& st : summary["steps"]) {
    if (st["controller"] != "lqr") continue;
    EXPECT_LT(st["linear_vs_nonlinear"].get<double>(), 0.08) << st;
    const RunCsv csv =
        read_run_csv(out / "runs" / ("step-lqr-" + st["loop"].get<std::string>() + ".csv"));
    EXPECT_NEAR(csv.rows.back()[csv.column("nonlinear")], st["step"].get<double>(),
                0.05 * st["step"].get<double>())
        << st;  // integral action: no steady-state error
  }
  // The exported LQR depth autopilot compiles on its own and its self-test (library sequences
  // replayed) passes.
  keelson::testing::RunResults built;
  keelson::testing::build_and_run_selftest(out / "code" / "lqr-depth", "keelson_lqr_depth", built);
  keelson::testing::expect_selftest_passed(built, "keelson_lqr_depth");
  // What is exported: LQR and MPC (with its observer and preview) on every loop. The MPC depth
  // self-test (library MpcObserver + MpcController sequences replayed) passes too.
  std::set<std::string> exported;
  for (const json& e : summary["exports"])
    if (e.contains("files"))
      exported.insert(e["controller"].get<std::string>() + "-" + e["loop"].get<std::string>());
  for (const char* kind : {"lqr", "mpc"})
    for (const char* loop : {"depth", "heading", "speed"})
      EXPECT_TRUE(exported.count(std::string(kind) + "-" + loop)) << kind << "-" << loop;
  EXPECT_TRUE(fs::exists(out / "code" / "mpc-depth" / "keelson_mpc_depth.hpp"));
  keelson::testing::build_and_run_selftest(out / "code" / "mpc-depth", "keelson_mpc_depth", built);
  keelson::testing::expect_selftest_passed(built, "keelson_mpc_depth");
  // The report is an nbformat-4 notebook whose cells name the loops it plots.
  const json nb = json::parse(std::ifstream(out / "report.ipynb"));
  EXPECT_EQ(nb["nbformat"], 4);
  ASSERT_GT(nb["cells"].size(), 5u);
  for (const json& c : nb["cells"]) {
    ASSERT_TRUE(c["cell_type"] == "markdown" || c["cell_type"] == "code") << c;
    ASSERT_TRUE(c["source"].is_array());
  }

  // The default writes its own spec, which runs as a file and gives the same results.
  const fs::path again = dir_ / "again";
  const CliResult r2 =
      run_cli("design " + (out / "spec.yaml").string() + " --out " + again.string() + " --json");
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  // Byte-identical numbers (the wave loads are seeded); only the measured step times differ.
  const json runs2 = json::parse(r2.out)["runs"];
  ASSERT_EQ(runs2.size(), summary["runs"].size());
  for (size_t i = 0; i < runs2.size(); ++i) {
    EXPECT_EQ(runs2[i]["tracking"], summary["runs"][i]["tracking"]);
    EXPECT_EQ(runs2[i]["inputs"], summary["runs"][i]["inputs"]);
  }
}

TEST_F(DesignCli, BadSpecsNameLineAndFieldAndWriteNothing) {
  auto refused = [&](const std::string& name, const std::string& text, const std::string& what) {
    const fs::path spec = dir_ / name;
    std::ofstream(spec) << text;
    const fs::path out = dir_ / ("out-" + name);
    const CliResult r = run_cli("design " + spec.string() + " --out " + out.string());
    EXPECT_EQ(r.exit_code, 2) << name;
    EXPECT_NE(r.err.find(what), std::string::npos) << name << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << name;
  };
  const std::string base =
      "operating_point: {speed: 1.5}\n"
      "loops:\n  - {name: depth, subsystem: diving, track: z}\n"
      "scenarios: [descent]\n";
  // A folder that is not an earlier output is never replaced.
  fs::create_directories(dir_ / "precious");
  std::ofstream(dir_ / "precious" / "thesis.tex") << "years of work";
  const CliResult keep = run_cli("design --out " + (dir_ / "precious").string());
  EXPECT_EQ(keep.exit_code, 2);
  EXPECT_NE(keep.err.find("keelson replaces only folders it wrote itself"), std::string::npos)
      << keep.err;
  EXPECT_TRUE(fs::exists(dir_ / "precious" / "thesis.tex"));
  refused("typo.yaml", base + "sampletime: 0.1\n", ".yaml:5: ");
  refused("typo2.yaml", base + "sampletime: 0.1\n", "sampletime");
  refused("kind.yaml", base + "controllers: [lqr, fuzzy]\n", "unknown controller kind 'fuzzy'");
  refused("track.yaml",
          "operating_point: {speed: 1.5}\nloops:\n  - {name: d, subsystem: diving, track: psi}\n"
          "scenarios: [descent]\n",
          "'psi' is not a state of subsystem diving");
  refused("weights.yaml",
          "operating_point: {speed: 1.5}\nloops:\n"
          "  - {name: d, subsystem: diving, track: z, lqr: {Q: [1, 2]}}\nscenarios: [descent]\n",
          "loops[0].lqr.Q");
  refused("scenario.yaml",
          "operating_point: {speed: 1.5}\nloops:\n  - {name: d, subsystem: diving, track: z}\n"
          "scenarios: [atlantis]\n",
          "atlantis");
}

}  // namespace
