// The examples (examples/*/run.sh): each runs with one command, keeps its vehicle stable in its
// scenarios, and has an up-to-date executed report in notebooks_export/ (its code cells equal
// the ones keelson design writes today; the executed cells carry outputs and no error).
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"
#include "cli/design_runs.hpp"
#include "export/compile_helpers.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class Examples : public keelson::testing::ScratchDirTest {
 protected:
  // Runs examples/NAME/run.sh into the scratch folder; returns the output folder.
  fs::path run_example(const std::string& name, const std::string& script = "run") {
    const fs::path out = dir_ / (name + "-" + script);
    const keelson::testing::RunResult r = keelson::testing::run_command(
        "KEELSON=" + std::string(KEELSON_CLI) + " bash " + KEELSON_SOURCE_DIR + "/examples/" +
        name + "/" + script + ".sh " + out.string() + " 2>&1");
    EXPECT_EQ(r.exit_code, 0) << r.out;
    return out;
  }
};

json read_json(const fs::path& p) {
  return json::parse(std::ifstream(p));
}

// The code cells of a notebook, sources only.
std::vector<json> code_cells(const json& nb) {
  std::vector<json> cells;
  for (const json& c : nb["cells"])
    if (c["cell_type"] == "code") cells.push_back(c["source"]);
  return cells;
}

// notebooks_export/NAME.ipynb is the executed report of this run: same code cells, every code
// cell executed, none failed.
void expect_notebook_up_to_date(const std::string& name, const fs::path& out) {
  const fs::path committed = fs::path(KEELSON_SOURCE_DIR) / "notebooks_export" / (name + ".ipynb");
  ASSERT_TRUE(fs::exists(committed)) << committed << ": run bash scripts/notebooks.sh";
  const json executed = read_json(committed), fresh = read_json(out / "report.ipynb");
  EXPECT_EQ(executed["nbformat"], 4);
  EXPECT_EQ(code_cells(executed), code_cells(fresh))
      << committed << " is out of date: run bash scripts/notebooks.sh";
  for (const json& c : executed["cells"]) {
    if (c["cell_type"] != "code") continue;
    EXPECT_FALSE(c["execution_count"].is_null()) << "not executed: " << c["source"];
    for (const json& o : c["outputs"]) EXPECT_NE(o["output_type"], "error") << o;
  }
  EXPECT_TRUE(fs::exists(committed.parent_path() / (name + ".html")));
}

// Every run of summary.json tracked within `bounds` (signal -> largest acceptable |e|).
void expect_tracking(const json& summary, const std::map<std::string, double>& bounds) {
  ASSERT_FALSE(summary["runs"].empty());
  for (const json& run : summary["runs"])
    for (const json& m : run["tracking"]) {
      const std::string s = m["signal"];
      EXPECT_LT(m["max_abs_error"].get<double>(), bounds.at(s))
          << run["controller"] << " " << run["scenario"] << " " << s;
    }
}

TEST_F(Examples, Remus100AutopilotsOfEveryKindInWaves) {
  const fs::path out = run_example("remus100-autopilots");
  // The example is the built-in default study plus nmpc: the same spec but for the comment
  // lines and the controllers list (the default writes its spec to DIR/spec.yaml).
  const fs::path default_out = dir_ / "default";
  ASSERT_EQ(keelson::testing::run_cli("design --out " + default_out.string()).exit_code, 0);
  auto body = [](const fs::path& p) {
    std::ifstream in(p);
    std::string line, text;
    while (std::getline(in, line))
      if (line.rfind("#", 0) != 0 && line.rfind("controllers:", 0) != 0) text += line + "\n";
    return text;
  };
  EXPECT_EQ(body(fs::path(KEELSON_SOURCE_DIR) / "examples/remus100-autopilots/spec.yaml"),
            body(default_out / "spec.yaml"));
  const json summary = read_json(out / "summary.json");
  // The scenario profiles (AUV-disturbance slides) are rate limited: a working autopilot follows
  // them within metres and degrees (the design test recomputes these numbers from the runs).
  expect_tracking(summary, {{"z", 3.0}, {"psi", 10 * M_PI / 180}, {"u", 0.3}});
  expect_notebook_up_to_date("remus100-autopilots", out);
}

// The REMUS 100 cascades tuned once for 1.0-2.0 m/s: every loop meets its M_S bound on all three
// speeds (the bounds of the example's specs), the single-point tuning beside it breaks a bound
// somewhere in every loop, and the controller file is the reported cascade. (The tuner's
// oracles are in tests/synthesis/pid_multi_model_test.cpp.)
TEST_F(Examples, Remus100CascadesTunedOnceForTheSpeedEnvelope) {
  const fs::path out = run_example("remus100-envelope-pid");
  const std::map<std::string, std::pair<double, double>> bounds = {{"heading", {1.6, 1.6}},
                                                                   {"depth", {2.2, 1.6}}};
  for (const auto& [loop, bound] : bounds) {
    const json l = read_json(out / (loop + ".json"))["loops"][0];
    const json& m = l["multi_model"];
    for (const auto& [part, ms_max] : {std::pair{"inner", bound.first}, {"outer", bound.second}}) {
      ASSERT_EQ(m[part]["models"].size(), 3u) << loop;
      for (const json& model : m[part]["models"])
        EXPECT_LE(model["margins"]["M_S"].get<double>(), ms_max * (1.0 + 1e-6))
            << loop << " " << part << " " << model["plant"];
      EXPECT_EQ(m[part]["cost"], "worst_case");
    }
    EXPECT_FALSE(m["outer"]["single_point"]["feasible_on_all"].get<bool>()) << loop;
    const json c = read_json(out / (loop + "-controller.json"));
    EXPECT_EQ(c["type"], "pid_cascade");
    EXPECT_EQ(c["outer"]["loops"][0]["Kp"], l["gains"]["Kp"]);
    EXPECT_EQ(c["inner"]["loops"][0]["Ki"], l["inner_gains"]["Ki"]);
  }
}

// The twin-propeller Otter USV, heading by differential thrust in a current: both kinds follow
// the 10 deg/s heading ramps within 6 deg (the ramp lag of an integral loop), and the loop holds
// the trim's surge speed through the turns (u is one of its states, not tracked). Then
// (waves.yaml, OUT-waves) the LQR in a quartering sea and the current: measured 0.100 rad of
// heading error through the 30 deg turn, bound 0.15.
TEST_F(Examples, OtterUsvSteersByDifferentialThrustInACurrent) {
  const fs::path out = run_example("otter-usv");
  const json summary = read_json(out / "summary.json");
  ASSERT_EQ(summary["runs"].size(), 2u);
  expect_tracking(summary, {{"psi", 6 * M_PI / 180}});
  const json trim = summary["trim"];
  for (const char* kind : {"lqr", "mpc"}) {
    const keelson::testing::RunCsv csv =
        keelson::testing::read_run_csv(out / "runs" / (std::string(kind) + "-heading-changes.csv"));
    const int iu = csv.column("u"), in1 = csv.column("n1"), in2 = csv.column("n2");
    double worst_u = 0.0, most_differential = 0.0;
    for (const auto& row : csv.rows) {
      worst_u = std::max(worst_u, std::fabs(row[iu] - trim["state"]["u"].get<double>()));
      most_differential = std::max(most_differential, std::fabs(row[in1] - row[in2]));
    }
    EXPECT_LT(worst_u, 0.15) << kind;           // [m/s]
    EXPECT_GT(most_differential, 1.0) << kind;  // [rev/s]: it steers by the difference
  }
  expect_notebook_up_to_date("otter-usv", out);
  const json waves = read_json(fs::path(out.string() + "-waves") / "summary.json");
  ASSERT_EQ(waves["runs"].size(), 1u);
  EXPECT_EQ(waves["runs"][0]["scenario"], "quartering-sea");
  expect_tracking(waves, {{"psi", 0.15}});
}

// The Otter on virtual inputs (virtual-inputs.yaml): heading on n_diff, speed on n_sum, every
// kind designed for both loops and closed at once in the current. Bounds: the 10 deg/s ramps
// within 0.3 rad for LQR, PID and MPC, 0.6 rad for H-infinity (its measured 0.52: W_S's 0.5
// rad/s band lags the ramps); the trim's surge speed within 0.03 m/s; the propellers differ
// (steering) and their mean moves (speed) in every run. About 6 s.
TEST_F(Examples, OtterUsvOnVirtualInputsEveryKind) {
  const fs::path out = run_example("otter-usv", "run-virtual");
  const json summary = read_json(out / "summary.json");
  EXPECT_TRUE(summary["failures"].empty()) << summary["failures"];
  ASSERT_EQ(summary["runs"].size(), 4u);
  for (const json& run : summary["runs"])
    for (const json& m : run["tracking"]) {
      const double bound = m["signal"] == "u" ? 0.03 : run["controller"] == "hinf" ? 0.6 : 0.3;
      EXPECT_LT(m["max_abs_error"].get<double>(), bound) << run["controller"] << " " << m["signal"];
    }
  const double n_trim = summary["trim"]["input"]["n1"];
  for (const char* kind : {"lqr", "pid", "hinf", "mpc"}) {
    const keelson::testing::RunCsv csv =
        keelson::testing::read_run_csv(out / "runs" / (std::string(kind) + "-heading-changes.csv"));
    const int in1 = csv.column("n1"), in2 = csv.column("n2");
    double most_differential = 0.0, most_common = 0.0;
    for (const auto& row : csv.rows) {
      most_differential = std::max(most_differential, std::fabs(row[in1] - row[in2]));
      most_common = std::max(most_common, std::fabs(0.5 * (row[in1] + row[in2]) - n_trim));
    }
    EXPECT_GT(most_differential, 1.0) << kind;  // [rev/s]
    EXPECT_GT(most_common, 0.01) << kind;       // [rev/s]: the speed loop acts
  }
  // Every design exports its virtual command; code/allocation.hpp turns them into n1, n2
  // (tests/export/otter_virtual_test.cpp closes the headers around the Otter).
  ASSERT_EQ(summary["exports"].size(), 8u);
  for (const json& e : summary["exports"]) EXPECT_TRUE(e.contains("files")) << e;
  EXPECT_EQ(summary["allocation"]["file"], "code/allocation.hpp");
  EXPECT_TRUE(fs::exists(out / "code" / "allocation.hpp"));
}

// The Otter on virtual generalised forces (forces.yaml): heading on N, speed on X, allocated by
// a QP in thrust. The same bounds as the n_diff, n_sum study above (the designs are its Bryson
// weights rescaled to N and X), every demand met (unattainable 0: the heading ramps need at most
// a third of the propellers' thrust), every loop exported and the allocation with them
// (tests/studies/force_export_test.cpp closes the headers around the Otter). About 7 s.
TEST_F(Examples, OtterUsvOnForcesEveryKind) {
  const fs::path out = run_example("otter-usv", "run-forces");
  const json summary = read_json(out / "summary.json");
  EXPECT_TRUE(summary["failures"].empty()) << summary["failures"];
  ASSERT_EQ(summary["runs"].size(), 4u);
  for (const json& run : summary["runs"]) {
    EXPECT_EQ(run["unattainable_samples"], 0) << run["controller"];
    for (const json& m : run["tracking"]) {
      const double bound = m["signal"] == "u" ? 0.03 : run["controller"] == "hinf" ? 0.6 : 0.3;
      EXPECT_LT(m["max_abs_error"].get<double>(), bound) << run["controller"] << " " << m["signal"];
    }
  }
  ASSERT_EQ(summary["exports"].size(), 8u);
  for (const json& e : summary["exports"]) EXPECT_TRUE(e.contains("files")) << e;
  EXPECT_EQ(summary["allocation"]["file"], "code/allocation.hpp");
  EXPECT_TRUE(fs::exists(out / "code" / "allocation.hpp"));
  // `keelson export --allocation` of two loops' files writes the same header (the CLI's contract).
  const fs::path again = out / "again";
  ASSERT_EQ(std::system((std::string(KEELSON_CLI) + " export " +
                         (out / "controllers" / "mpc-heading.json").string() + " " +
                         (out / "controllers" / "mpc-speed.json").string() +
                         " --allocation --namespace keelson_allocation --out " + again.string() +
                         " > /dev/null")
                            .c_str()),
            0);
  std::ifstream a(out / "code" / "allocation.hpp"), b(again / "keelson_allocation.hpp");
  std::stringstream sa, sb;
  sa << a.rdbuf();
  sb << b.rdbuf();
  EXPECT_EQ(sa.str(), sb.str());
}

// The Arun lifeboat (rudders and propellers) in a current and a 10 m/s wind from 70 deg: every
// kind designs both loops; the trim needs rudder against the wind; LQR and MPC follow the 3
// deg/s heading ramps within 4 deg, the slower PID and H-infinity heading loops (PM 59 and 73
// deg) within 25 deg; every kind holds the speed within 0.05 m/s. Then (waves.yaml, OUT-waves)
// the LQR in a beam sea with a wave filter on the heading: measured 0.213 rad of heading error
// and 0.2 s of rudder saturation in 60 (bounds 0.3 rad, 2 s), the filter in the margins, the
// heading loop not exported.
TEST_F(Examples, ArunLifeboatHoldsHeadingAndSpeedInWindAndCurrent) {
  const fs::path out = run_example("arun-lifeboat");
  const json summary = read_json(out / "summary.json");
  EXPECT_TRUE(summary["failures"].empty()) << summary["failures"];
  ASSERT_EQ(summary["runs"].size(), 4u);
  for (const json& run : summary["runs"])
    for (const json& m : run["tracking"]) {
      const bool fast = run["controller"] == "lqr" || run["controller"] == "mpc";
      const double bound = m["signal"] == "u" ? 0.05 : (fast ? 4.0 : 25.0) * M_PI / 180;
      EXPECT_LT(m["max_abs_error"].get<double>(), bound) << run["controller"] << " " << m["signal"];
    }
  EXPECT_GT(std::fabs(summary["trim"]["input"]["delta_r"].get<double>()), 0.01);  // [rad]
  expect_notebook_up_to_date("arun-lifeboat", out);
  const json waves = read_json(fs::path(out.string() + "-waves") / "summary.json");
  ASSERT_EQ(waves["runs"].size(), 1u);
  expect_tracking(waves, {{"psi", 0.3}, {"u", 0.5}});
  for (const json& i : waves["runs"][0]["inputs"]) {
    if (i["input"] == "delta_r") {
      EXPECT_LT(i["saturation_time"].get<double>(), 2.0);
    }
  }
  for (const json& m : waves["margins"])
    EXPECT_EQ(m.contains("wave_filter"), m["loop"] == "heading") << m;
  for (const json& e : waves["exports"])
    EXPECT_EQ(e.contains("not_exported"), e["loop"] == "heading") << e;
}

TEST_F(Examples, SubmarineKeepsPeriscopeDepthInSeaState4) {
  const fs::path out = run_example("submarine-periscope-depth");
  const json summary = read_json(out / "summary.json");
  // Within the spec's Bryson bounds: 0.5 m of depth is what it was designed for; the 30 deg turn
  // is rate limited at 0.5 deg/s, 4 deg of lag allowed; 0.2 m/s of speed.
  expect_tracking(summary, {{"z", 0.5}, {"psi", 4 * M_PI / 180}, {"u", 0.2}});
  expect_notebook_up_to_date("submarine-periscope-depth", out);
}

TEST_F(Examples, Kvlcc2TrialToController) {
  if (!fs::exists(fs::path(KEELSON_SHARED_DIR) / "data" / "kvlcc2"))
    GTEST_SKIP() << "../shared/data/kvlcc2 is absent (the example skips too)";
  const fs::path out = run_example("kvlcc2-trial-to-controller");
  const json summary = read_json(out / "summary.json");
  // On the identified model: the rate-limited 20 and 30 deg course changes within 3 deg, the
  // speed within 0.05 m/s (the Bryson bounds of the spec).
  expect_tracking(summary, {{"psi", 3 * M_PI / 180}, {"u", 0.05}});
  for (const char* f : {"identification/captive.yaml", "identification/zigzag.yaml"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  // The exported heading autopilot builds on its own and replays the library's sequences.
  keelson::testing::RunResults built;
  keelson::testing::build_and_run_selftest(out / "code" / "lqr-heading", "keelson_lqr_heading",
                                           built);
  keelson::testing::expect_selftest_passed(built, "keelson_lqr_heading");
  expect_notebook_up_to_date("kvlcc2-trial-to-controller", out);
}

}  // namespace
