// `keelson design`: the built-in REMUS 100 study end to end. Every controller it designs keeps the
// nonlinear vehicle stable in every default scenario, and the table's numbers are recomputed here
// from the trajectories it wrote and the scenario references (trapezoidal IAE, max |e|); a spec
// with an error is refused with its line and field and leaves no output folder.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"
#include "keelson/modeling/guidance.hpp"

namespace {

namespace fs = std::filesystem;
using keelson::testing::CliResult;
using keelson::testing::run_cli;
using nlohmann::json;

class DesignCli : public keelson::testing::ScratchDirTest {};

// A CSV written by Trajectory::to_csv: header, then numbers.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int column(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
};

Csv read_csv(const fs::path& path) {
  std::ifstream in(path);
  Csv csv;
  std::string line, cell;
  std::getline(in, line);
  for (std::stringstream s(line); std::getline(s, cell, ',');) csv.header.push_back(cell);
  while (std::getline(in, line)) {
    std::vector<double> row;
    for (std::stringstream s(line); std::getline(s, cell, ',');) row.push_back(std::stod(cell));
    csv.rows.push_back(row);
  }
  return csv;
}

double reference(const keelson::guidance::Scenario& sc, const std::string& signal, double t) {
  if (signal == "z") return sc.depth.value(t);
  if (signal == "psi") return sc.heading.value(t);
  return sc.speed;
}

TEST_F(DesignCli, DefaultStudyIsStableAndItsTableIsRecomputedFromTheRuns) {
  const fs::path out = dir_ / "out";
  const CliResult r = run_cli("design --out " + out.string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json summary = json::parse(r.out);
  for (const char* f : {"spec.yaml", "trim.json", "linear/depth.json", "table.md", "summary.json",
                        "controllers/lqr-depth.json", "controllers/mpc-heading.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  // The default asks for the kinds not wired in yet; they are named, not silently dropped.
  ASSERT_EQ(summary["missing"].size(), 3u);
  ASSERT_EQ(summary["runs"].size(), 8u);  // lqr, mpc x 4 scenarios
  for (const json& run : summary["runs"]) {
    const std::string name =
        run["controller"].get<std::string>() + "-" + run["scenario"].get<std::string>();
    const keelson::guidance::Scenario sc =
        keelson::guidance::load_scenario(run["scenario"].get<std::string>());
    const Csv csv = read_csv(out / "runs" / (name + ".csv"));
    ASSERT_GT(csv.rows.size(), 100u) << name;
    EXPECT_NEAR(csv.rows.back()[0], sc.duration, 1e-6) << name;
    for (const json& m : run["tracking"]) {
      const std::string s = m["signal"];
      const int c = csv.column(s);
      double iae = 0.0, worst = 0.0, e_prev = 0.0;
      for (size_t k = 0; k < csv.rows.size(); ++k) {
        const double t = csv.rows[k][0];
        double e = csv.rows[k][c] - reference(sc, s, t);
        if (s == "psi") e = std::remainder(e, 2 * M_PI);
        if (k > 0) iae += 0.5 * (std::fabs(e) + std::fabs(e_prev)) * (t - csv.rows[k - 1][0]);
        worst = std::max(worst, std::fabs(e));
        e_prev = e;
      }
      EXPECT_NEAR(m["iae"].get<double>(), iae, 1e-9 * (1 + iae)) << name << " " << s;
      EXPECT_NEAR(m["max_abs_error"].get<double>(), worst, 1e-12 * (1 + worst)) << name << " " << s;
      // Stable, and tracking: bounded errors over the whole mission (the profiles are rate
      // limited, so a working autopilot follows them within metres and degrees).
      const double bound = s == "z" ? 3.0 : s == "psi" ? 10 * M_PI / 180 : 0.3;
      EXPECT_LT(worst, bound) << name << " " << s;
    }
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
  EXPECT_NE(keep.err.find("is not an earlier keelson design output"), std::string::npos)
      << keep.err;
  EXPECT_TRUE(fs::exists(dir_ / "precious" / "thesis.tex"));
  refused("typo.yaml", base + "sampletime: 0.1\n", "line 5");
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
