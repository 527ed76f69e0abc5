// The bad-input matrix (issue 11): every error class the toolkit knows, one table row each, run
// through the keelson executable. A row writes its input files into a folder of its own, runs one
// command line ('@' stands for that folder), and expects the exit code (DESIGN.md: 2 bad input,
// 1 numerical failure) and the message fragments that name the cause (file, line, field,
// assumption). Every row also checks that the command left its folder exactly as it found it:
// the same input files with the same content and nothing else, so no output file or folder
// (--out, an identify spec's output:, --sensors), no temporary and no half-written file remains.

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "cli/cli_runner.hpp"

namespace {

namespace fs = std::filesystem;
using keelson::testing::CliResult;
using keelson::testing::run_cli;

using Files = std::vector<std::pair<std::string, std::string>>;  // relative path, content

struct Row {
  std::string name;                    // the error class; also the row's folder
  Files files;                         // written into the folder before the command runs
  std::string args;                    // the command line; '@' stands for the row's folder
  int exit_code;                       // 2 InputError, 1 NumericalError
  std::vector<std::string> fragments;  // each must appear on stderr
};

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Every file under `folder` (relative path -> content), folders listed with an empty content.
std::map<std::string, std::string> contents(const fs::path& folder) {
  std::map<std::string, std::string> out;
  for (const auto& entry : fs::recursive_directory_iterator(folder)) {
    const std::string rel = fs::relative(entry.path(), folder).string();
    if (entry.is_directory()) {
      out[rel + "/"] = "";
      continue;
    }
    out[rel] = slurp(entry.path());
  }
  return out;
}

std::string expand(const std::string& args, const fs::path& folder) {
  std::string out;
  for (char c : args) {
    if (c == '@') {
      out += folder.string();
    } else {
      out += c;
    }
  }
  return out;
}

class BadInputMatrix : public keelson::testing::ScratchDirTest {
 protected:
  void expect_refused(const std::vector<Row>& rows) {
    for (const Row& row : rows) {
      SCOPED_TRACE(row.name);
      const fs::path folder = dir_ / row.name;
      fs::create_directories(folder);
      for (const auto& [rel, content] : row.files) {
        fs::create_directories((folder / rel).parent_path());
        write(row.name + "/" + rel, content);
      }
      const std::map<std::string, std::string> before = contents(folder);
      const CliResult r = run_cli(expand(row.args, folder));
      EXPECT_EQ(r.exit_code, row.exit_code) << r.err;
      for (const std::string& fragment : row.fragments) {
        EXPECT_NE(r.err.find(fragment), std::string::npos) << "missing '" << fragment << "' in\n"
                                                           << r.err;
      }
      // A numerical failure is reported as one, never as an internal error (also exit 1).
      EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
      if (row.exit_code == 1) {
        EXPECT_NE(r.err.find("numerical failure"), std::string::npos) << r.err;
      }
      EXPECT_EQ(r.out, "") << "a refused command prints no result";
      EXPECT_EQ(contents(folder), before) << "the command left files behind or changed its inputs";
    }
  }
};

// ---- inputs the rows share --------------------------------------------------------------------

// The parts joined (appended one by one: GCC 12 -O3 warns falsely on "lit" + string + "lit",
// bug 105329).
std::string cat(std::initializer_list<std::string> parts) {
  std::string out;
  for (const std::string& p : parts) out += p;
  return out;
}

// Lines 1-4 of a minimal vehicle; line 7 holds the coefficient of `vehicle_with_term`.
const std::string kVehicleHead = "name: bad\nmass:\n  m: 10\n  inertia: {Ixx: 1, Iyy: 1, Izz: 1}\n";

std::string vehicle_with_term(const std::string& term, const std::string& value = "-1") {
  return cat({kVehicleHead, "hydrodynamics:\n  coefficients:\n    Yv: {value: ", value,
              ", term: \"", term, "\"}\n"});
}

// A captive sway-force record, one sample every 0.5 s (header on line 1, sample k on line k + 2);
// the samples from t = `gap_at` on are 10 s late. Y follows seed 002's REMUS 100 sway model at
// u = 1.54 m/s, so that Yvv, Yuv, Yur are identifiable from it.
std::string trial_csv(double gap_at = INFINITY) {
  std::ostringstream csv;
  csv.precision(17);
  csv << "t [s],v [m/s],r [deg/s],Y [N]\n";
  int k = 0;
  for (double v : {-0.2, -0.1, 0.0, 0.1, 0.2})
    for (double r_deg : {-10.0, 0.0, 10.0}) {
      const double u = 1.54, r = r_deg * M_PI / 180, t = 0.5 * k++;
      csv << (t >= gap_at ? t + 10 : t) << "," << v << "," << r_deg << ","
          << (-1310 * v * std::fabs(v) - 28.6 * u * v + 5.22 * u * r + 0.632 * r * std::fabs(r))
          << "\n";
    }
  return csv.str();
}

// `text` with its line `line` (1-based) replaced.
std::string with_line(const std::string& text, int line, const std::string& replacement) {
  std::istringstream in(text);
  std::string out, l;
  for (int n = 1; std::getline(in, l); ++n) {
    out += n == line ? replacement : l;
    out += "\n";
  }
  return out;
}

// An identification spec over data.csv; its u column scale is on line 10.
std::string captive_spec(const std::string& free, const std::string& vehicle = "remus100",
                         const std::string& u_scale = "0") {
  return cat({"vehicle: ", vehicle, "\nmethod: captive\nfree: [", free,
              "]\noutput: out/fitted.yaml\n"
              "data:\n  - file: data.csv\n    time: t\n    columns:\n"
              "      t: {column: \"t [s]\"}\n"
              "      u: {column: \"v [m/s]\", scale: ",
              u_scale,
              ", offset: 1.54}\n"
              "      v: {column: \"v [m/s]\"}\n"
              "      r: {column: \"r [deg/s]\", unit: deg/s}\n"
              "      Y: {column: \"Y [N]\"}\n"});
}

Files trial(const std::string& csv, const std::string& spec = captive_spec("Yvv, Yuv, Yur")) {
  return {{"spec.yaml", spec}, {"data.csv", csv}};
}

// Skogestad & Postlethwaite (2005) Example 2.11: G = 200 / ((10 s + 1)(0.05 s + 1)^2).
const std::string kSpG = R"({"num":[200],"den":[0.025,1.0025,10.1,1]})";
const std::string kStableWs = R"({"num":[0.6667,10],"den":[1,0.001]})";

// mpc_cli_test's double integrator; line 5 holds the bounds.
std::string mpc_spec(const std::string& bounds, const std::string& weights = "[10]") {
  return cat(
      {"plant: {A: [[0, 1], [0, 0]], B: [[0], [1]], C: [[1, 0]], D: [[0]], Ts: 0}\n"
       "Ts: 0.1\nhorizon: 30\nweights: {output: ",
       weights, ", input: [1]}\nbounds: ", bounds,
       "\nevaluate: {x0: [0, 0], reference: [1], steps: 50}\n"});
}

// mpc_spec with the byte 0xF2 (not UTF-8 on its own) in place of the plant's B entry 1.
std::string mpc_spec_not_utf8() {
  std::string spec = mpc_spec("{u_max: [0.5]}");
  spec.replace(spec.find("[1]]"), 4, "[\xF2]]");
  return spec;
}

std::string design_spec(const std::string& speed, const std::string& extra = "",
                        const std::string& loop_extra = "") {
  return cat({"operating_point: {speed: ", speed,
              "}\nloops:\n  - {name: depth, subsystem: diving, track: z", loop_extra,
              "}\nscenarios: [descent]\n", extra});
}

// Continuous PI 0.5 + 2/s as SS JSON (export_cli_test).
const std::string kPi =
    R"({"A":[[0]],"B":[[1]],"C":[[2]],"D":[[0.5]],"Ts":0,"inputs":["e_z"],"outputs":["delta_s"]})";

// ---- the matrix -------------------------------------------------------------------------------

TEST_F(BadInputMatrix, VehicleFilesAndTerms) {
  expect_refused({
      {"malformed_yaml",
       {{"v.yaml", "name: bad\nmass:\n  m: 10\n   inertia: {Ixx: 1, Iyy: 1, Izz: 1}\n"}},
       "show @/v.yaml",
       2,
       {"v.yaml:4: malformed YAML"}},
      {"unknown_key",
       {{"v.yaml", kVehicleHead + "  colour: red\n"}},
       "linearize @/v.yaml --speed 1 --out @/plant.json",
       2,
       {"v.yaml:5: mass.colour: unknown key"}},
      {"not_a_number",
       {{"v.yaml", "name: bad\nmass:\n  m: ten\n  inertia: {Ixx: 1, Iyy: 1, Izz: 1}\n"}},
       "show @/v.yaml",
       2,
       {"v.yaml:3: mass.m: 'ten' is not a number"}},
      {"coefficient_twice",
       {{"v.yaml", vehicle_with_term("v") + "    Yv: {value: -2, term: \"v\"}\n"}},
       "show @/v.yaml",
       2,
       {"v.yaml:8: hydrodynamics.coefficients.Yv: coefficient listed twice"}},
      {"term_unknown_symbol",
       {{"v.yaml", vehicle_with_term("u*abs(uu)")}},
       "simulate @/v.yaml --t-final 1 --out @/run.csv",
       2,
       {"v.yaml:7: hydrodynamics.coefficients.Yv.term: unknown symbol 'uu'", "column 7"}},
      {"term_division_by_zero",
       {{"v.yaml", vehicle_with_term("v/(2-2)")}},
       "show @/v.yaml",
       2,
       {"v.yaml:7: hydrodynamics.coefficients.Yv.term: division by zero at column 3"}},
      {"term_syntax",
       {{"v.yaml", vehicle_with_term("v*(u+")}},
       "show @/v.yaml",
       2,
       {"v.yaml:7: hydrodynamics.coefficients.Yv.term: unexpected end"}},
      {"vehicle_inf",
       {{"v.yaml", "name: bad\nmass:\n  m: .inf\n  inertia: {Ixx: 1, Iyy: 1, Izz: 1}\n"}},
       "linearize @/v.yaml --speed 1 --out @/plant.json",
       2,
       {"v.yaml:3: mass.m: must be finite, got '.inf'"}},
      {"vehicle_nan",
       {{"v.yaml", vehicle_with_term("v", ".nan")}},
       "show @/v.yaml",
       2,
       {"v.yaml:7: hydrodynamics.coefficients.Yv.value: must be finite, got '.nan'"}},
      {"unknown_vehicle",
       {},
       "show nautilus",
       2,
       {"'nautilus' is neither a built-in vehicle", "remus100"}},
      {"missing_vehicle_file",
       {},
       "show @/none.yaml",
       2,
       {"none.yaml' is neither a built-in vehicle"}},
  });
}

TEST_F(BadInputMatrix, CommandLine) {
  expect_refused({
      {"unknown_option",
       {{"p.json", kPi}},
       "lqr --plant @/p.json --Q 1 --R 1 --bogus --out @/k.json",
       2,
       {"--bogus"}},
      {"missing_option", {{"p.json", kPi}}, "lqr --plant @/p.json --Q 1", 2, {"--R is required"}},
      {"state_not_a_number",
       {},
       "derivative remus100 --state u=fast",
       2,
       {"'fast' is not a number"}},
      {"input_nan", {}, "derivative remus100 --input n=nan", 2, {"n must be finite"}},
      {"wave_height_nan",
       {},
       "simulate remus100 --t-final 1 --hs nan --out @/run.csv --sensors @/nav.csv",
       2,
       {"--hs", "must be a finite number"}},
  });
}

TEST_F(BadInputMatrix, ModelFiles) {
  expect_refused({
      {"json_overflow_inf",
       {{"p.json", R"({"A":[[-1]],"B":[[1]],"C":[[1]],"D":[[1e999]]})"}},
       "norm @/p.json",
       2,
       {"p.json: not valid JSON", "1e999"}},
      {"json_nan_literal",
       {{"p.json", R"({"A":[[-1]],"B":[[1]],"C":[[1]],"D":[[NaN]]})"}},
       "norm @/p.json",
       2,
       {"p.json: not valid JSON", "line 1, column 39"}},
      {"json_inf_string",
       {{"p.json", R"({"A":[[-1]],"B":[[1]],"C":[[1]],"D":[["inf"]]})"}},
       "lqr --plant @/p.json --Q 1 --R 1 --out @/k.json",
       2,
       {"p.json: D row 1 entry 1 is not a number"}},
      {"json_truncated",
       {{"p.json", R"({"A":[[1]],"B":[[1]],)"}},
       "norm @/p.json",
       2,
       {"p.json: not valid JSON"}},
      {"matrix_columns",
       {{"p.json", R"({"A":[[-1,0],[0,-2]],"B":[[1],[1]],"C":[[1,1,1]],"D":[[0]]})"}},
       "norm @/p.json",
       2,
       {"p.json: C row 1 has 3 entries, expected 2"}},
      {"matrix_not_square",
       {{"p.json", R"({"A":[[-1,0]],"B":[[1]],"C":[[1]],"D":[[0]]})"}},
       "norm @/p.json",
       2,
       {"p.json: A must be square, is 1x2"}},
      {"matrix_rows",
       {{"p.json", R"({"A":[[1,0],[0,1]],"B":[[1]],"C":[[1,0]],"D":[[0]]})"}},
       "lqr --plant @/p.json --Q 1 --R 1 --out @/k.json",
       2,
       {"p.json: B has 1 rows, expected 2"}},
      {"weight_size",
       {{"p.json", R"({"A":[[1,0],[0,-1]],"B":[[0],[1]],"C":[[1,0]],"D":[[0]]})"},
        {"q.json", "[1,2,3]"}},
       "lqr --plant @/p.json --Q @/q.json --R 1 --out @/k.json",
       2,
       {"expected a number, a list of 2 numbers"}},
      {"tf_zero_denominator",
       {{"p.json", R"({"num":[1],"den":[0]})"}},
       "norm @/p.json",
       2,
       {"p.json", "the denominator is zero"}},
      {"norm_of_unstable_model",
       {{"p.json", R"({"A":[[1]],"B":[[1]],"C":[[1]],"D":[[0]]})"}},
       "norm @/p.json",
       1,
       {"the model is not stable", "pole 1"}},
  });
}

TEST_F(BadInputMatrix, TrialDataAndIdentification) {
  const std::string csv = trial_csv();
  expect_refused({
      {"data_nan",
       trial(with_line(csv, 5, "1.5,-0.1,-10,nan")),
       "identify @/spec.yaml",
       2,
       {"data.csv:5: column 4 (Y): value 'nan' is not finite"}},
      {"data_inf",
       trial(with_line(csv, 5, "1.5,-0.1,-10,-inf")),
       "identify @/spec.yaml",
       2,
       {"data.csv:5: column 4 (Y): value '-inf' is not finite"}},
      {"data_empty_field",
       trial(with_line(csv, 5, "1.5,-0.1,-10,")),
       "identify @/spec.yaml",
       2,
       {"data.csv:5: column 4 (Y): '' is not a number"}},
      {"data_short_line",
       trial(with_line(csv, 5, "1.5,-0.1")),
       "identify @/spec.yaml",
       2,
       {"data.csv:5: column 3 (r): missing value (the line has 2 fields)"}},
      {"data_gap_in_time",
       trial(trial_csv(3.5)),
       "identify @/spec.yaml",
       2,
       {"data.csv:9: gap in time t: step 10.5 s"}},
      {"data_time_backwards",
       trial(with_line(csv, 6, "1,-0.1,0,17.5044")),
       "identify @/spec.yaml",
       2,
       {"data.csv:6: time t = 1 does not increase (previous 1.5)"}},
      {"data_time_repeated",
       trial(with_line(csv, 6, "1.5,-0.1,0,17.5044")),
       "identify @/spec.yaml",
       2,
       {"data.csv:6: time t = 1.5 does not increase"}},
      {"data_file_missing",
       {{"spec.yaml", captive_spec("Yvv")}},
       "identify @/spec.yaml",
       2,
       {"cannot read data file", "data.csv"}},
      {"identify_spec_unknown_key",
       trial(csv, cat({"methd: captive\n", captive_spec("Yvv")})),
       "identify @/spec.yaml",
       2,
       {"spec.yaml:1: methd: unknown key"}},
      {"identify_spec_inf",
       trial(csv, captive_spec("Yvv", "remus100", ".inf")),
       "identify @/spec.yaml",
       2,
       {"spec.yaml:10: data[0].columns.u.scale: must be finite"}},
      {"identify_unknown_coefficient",
       trial(csv, captive_spec("Yxx")),
       "identify @/spec.yaml",
       2,
       {"spec.yaml:3: free: 'Yxx' is not a coefficient of vehicle remus100"}},
      // Ywp multiplies w p, zero on these data.
      {"unidentifiable_unexcited",
       trial(csv, captive_spec("Yvv, Yuv, Ywp")),
       "identify @/spec.yaml",
       1,
       {"unidentifiable coefficients: Ywp", "its term is zero on all data",
        "no vehicle file was written"}},
      // Two coefficients of proportional terms (v and 2 v): only a combination is determined.
      {"unidentifiable_collinear",
       {{"spec.yaml", captive_spec("Yv, Yv2", "veh.yaml")},
        {"data.csv", csv},
        {"veh.yaml", vehicle_with_term("v") + "    Yv2: {value: -1, term: \"2*v\"}\n"}},
       "identify @/spec.yaml",
       1,
       {"unidentifiable coefficients: Yv, Yv2", "not separately identifiable"}},
  });
}

TEST_F(BadInputMatrix, TrimAndRiccati) {
  const std::string unstabilisable = R"({"A":[[1,0],[0,-1]],"B":[[0],[1]],"C":[[1,0]],"D":[[0]]})";
  const std::string double_integrator =
      R"({"A":[[0,1],[0,0]],"B":[[0],[1]],"C":[[1,0]],"D":[[0]]})";
  expect_refused({
      {"trim_unreachable",
       {},
       "trim remus100 --speed 4",
       1,
       {"no trim at this operating point", "n at upper limit"}},
      {"trim_unreachable_linearize",
       {},
       "linearize remus100 --speed 4 --subsystem diving --out @/plant.json",
       1,
       {"no trim at this operating point"}},
      {"trim_unreachable_design",
       {{"d.yaml", design_spec("9")}},
       "design @/d.yaml --out @/out",
       1,
       {"no trim at this operating point"}},
      // A term that divides by a state which vanishes at the point (v = 0): reported, no crash.
      {"trim_non_finite_forces",
       {{"v.yaml", vehicle_with_term("u/v")}},
       "linearize @/v.yaml --speed 1 --out @/plant.json",
       1,
       {"term 'u/v': division by zero", "v = 0"}},
      {"derivative_non_finite",
       {{"v.yaml", vehicle_with_term("u/v")}},
       "derivative @/v.yaml --state u=1",
       1,
       {"term 'u/v': division by zero"}},
      {"trim_negative_speed",
       {},
       "trim remus100 --speed -1",
       2,
       {"the speed must be a finite non-negative number"}},
      {"lqr_not_stabilisable",
       {{"p.json", unstabilisable}},
       "lqr --plant @/p.json --Q 1 --R 1 --out @/k.json",
       1,
       {"not stabilisable: the mode at s = 1"}},
      {"lqr_not_detectable",
       {{"p.json", double_integrator}, {"q.json", "[0,1]"}},
       "lqr --plant @/p.json --Q @/q.json --R 1 --out @/k.json",
       1,
       {"not detectable: the mode at s = 0"}},
      {"lqr_singular_R",
       {{"p.json", double_integrator}},
       "lqr --plant @/p.json --Q 1 --R 0 --out @/k.json",
       2,
       {"R is singular"}},
      {"lqr_indefinite_Q",
       {{"p.json", double_integrator}, {"q.json", "[1,-1]"}},
       "lqr --plant @/p.json --Q @/q.json --R 1 --out @/k.json",
       2,
       {"must be positive semidefinite"}},
      {"lqr_negative_R",
       {{"p.json", double_integrator}, {"r.json", "[-1]"}},
       "lqr --plant @/p.json --Q 1 --R @/r.json --out @/k.json",
       2,
       {"R must be positive definite"}},
      {"design_lqr_not_detectable",
       {{"d.yaml", design_spec("1.5", "", ", lqr: {Q: [1, 1, 1, 0], R: [1], integral: 0}")}},
       "design @/d.yaml --out @/out",
       1,
       {"d.yaml: line 3: loops[0].lqr", "not detectable"}},
  });
}

TEST_F(BadInputMatrix, HinfAssumptions) {
  // Flag form: G, W_S, W_U (W_T) files; each failed assumption is named.
  auto hinf = [](const std::string& name, const std::string& g, const std::string& ws,
                 const std::string& wu, const std::string& wt, const std::string& fragment) {
    Files files = {{"g.json", g}, {"ws.json", ws}};
    std::string args = "hinf --plant @/g.json --ws @/ws.json --out @/k.json";
    if (!wu.empty()) {
      files.push_back({"wu.json", wu});
      args += " --wu @/wu.json";
    }
    if (!wt.empty()) {
      files.push_back({"wt.json", wt});
      args += " --wt @/wt.json";
    }
    return Row{name, files, args, 2, {fragment}};
  };
  const std::string unstable_G = R"({"A":[[1,0],[0,-1]],"B":[[0],[1]],"C":[[1,1]],"D":[[0]]})";
  const std::string hidden_G = R"({"A":[[1,0],[0,-1]],"B":[[1],[1]],"C":[[0,1]],"D":[[0]]})";
  const std::string spec_head = "plant: {num: [200], den: [0.025, 1.0025, 10.1, 1]}\nweights:\n";
  expect_refused({
      hinf("ws_pole_at_zero", kSpG, R"({"num":[0.6667,10],"den":[1,0]})", "1", "",
           "W_S has a pole at s = 0: use a small A_S"),
      hinf("ws_unstable", kSpG, R"({"num":[0.6667,10],"den":[1,-1]})", "1", "",
           "W_S has an unstable pole at s = 1"),
      hinf("wu_unstable", kSpG, kStableWs, R"({"num":[1,2],"den":[1,-3]})", "",
           "W_U has an unstable pole at s = 3"),
      hinf("wt_unstable", kSpG, kStableWs, "1", R"({"num":[1,1],"den":[1,-2]})",
           "W_T has an unstable pole at s = 2"),
      hinf("d12_rank_no_wu", kSpG, kStableWs, "", "",
           "D12 = [-W_S(inf) D_G; W_U(inf); W_T(inf) D_G] lacks full column rank"),
      hinf("d12_rank_strictly_proper_wu", kSpG, kStableWs, R"({"num":[1],"den":[1,1]})", "",
           "lacks full column rank"),
      hinf("a1_not_stabilisable", unstable_G, kStableWs, "1", "",
           "assumption A1 fails: (A, B2) is not stabilisable, the mode at s = 1"),
      hinf("a1_not_detectable", hidden_G, kStableWs, "1", "",
           "assumption A1 fails: (C2, A) is not detectable, the mode at s = 1"),
      // G and W_U both vanish at s = 0: a control direction there reaches no performance output.
      hinf("a3_axis_zero", R"({"num":[1,0],"den":[1,2,1]})", kStableWs,
           R"({"num":[1,0],"den":[1,1]})", "", "assumption A3 fails: P12 = (A, B2, C1, D12)"),
      hinf("a4_integrator", R"({"num":[1],"den":[1,0]})", kStableWs, "1", "",
           "assumption A4 fails: P21 = (A, B1, C2, D21)"),
      // Spec form: the line and field of the weight.
      {"spec_ms_below_one",
       {{"h.yaml", spec_head + "  W_S: {M_S: 0.5, w_BS: 10, A_S: 1e-4}\n  W_U: 1\n"}},
       "hinf @/h.yaml --out @/k.json",
       2,
       {"h.yaml: line 3: weights.W_S: performance_weight: M_S must be > 1"}},
      {"spec_as_zero",
       {{"h.yaml", spec_head + "  W_S: {M_S: 1.5, w_BS: 10, A_S: 0}\n  W_U: 1\n"}},
       "hinf @/h.yaml --out @/k.json",
       2,
       {"h.yaml: line 3: weights.W_S: performance_weight: A_S must be in (0, 1)"}},
      {"spec_inf",
       {{"h.yaml", spec_head + "  W_S: {M_S: 1.5, w_BS: .inf, A_S: 1e-4}\n  W_U: 1\n"}},
       "hinf @/h.yaml --out @/k.json",
       2,
       {"h.yaml: line 3: weights.W_S.w_BS: '.inf' is not a finite number"}},
      {"select_bandwidth_infeasible",
       {{"h.yaml", spec_head + "  W_S: {M_S: 1.5, A_S: 1e-4}\n  W_U: 1\n"
                               "select_bandwidth: {w_min: 1000, w_max: 10000}\n"}},
       "hinf @/h.yaml --out @/k.json",
       1,
       {"h.yaml: select_bandwidth: even w_BS = 1000", "needs gamma > 1"}},
  });
}

TEST_F(BadInputMatrix, MpcBoundsAndSpecs) {
  expect_refused({
      {"u_min_above_u_max",
       {{"m.yaml", mpc_spec("{u_min: [0.6], u_max: [0.5]}")}},
       "mpc @/m.yaml --out @/k.json",
       2,
       {"m.yaml: mpc: u_min[0] = 0.600000 exceeds u_max[0] = 0.500000"}},
      {"y_min_above_y_max",
       {{"m.yaml", mpc_spec("{y_min: [1.3], y_max: [1.2]}")}},
       "mpc @/m.yaml --out @/k.json",
       2,
       {"m.yaml: mpc: y_min[0] = 1.300000 exceeds y_max[0] = 1.200000"}},
      {"du_min_above_du_max",
       {{"m.yaml", mpc_spec("{du_min: [0.2], du_max: [0.1]}")}},
       "mpc @/m.yaml --out @/k.json",
       2,
       {"m.yaml: mpc: du_min[0] = 0.200000 exceeds du_max[0] = 0.100000"}},
      // Hard bounds no move can meet from the previous input (u = 0 at the start).
      {"hard_bounds_contradictory",
       {{"m.yaml", mpc_spec("{u_min: [0.3], u_max: [0.5], du_min: [-0.1], du_max: [0.1]}")}},
       "mpc @/m.yaml --out @/k.json",
       1,
       {"m.yaml: line 6: evaluate: the QP is infeasible at step 0", "loosen them"}},
      {"hard_rate_always_positive",
       {{"m.yaml", mpc_spec("{u_min: [-0.5], u_max: [0.5], du_min: [0.1], du_max: [0.2]}")}},
       "mpc @/m.yaml --out @/k.json",
       1,
       {"the QP is infeasible at step"}},
      {"bound_size",
       {{"m.yaml", mpc_spec("{u_min: [-0.5, -1], u_max: [0.5]}")}},
       "mpc @/m.yaml --out @/k.json",
       2,
       {"m.yaml: mpc: u_min has 2 entries"}},
      // Fuzzer findings (mpc_spec, hinf_spec): a byte that is not UTF-8 in a value, here in
      // the inline plant's B, made the JSON serialiser throw (an internal error, exit 1).
      {"spec_not_utf8",
       {{"m.yaml", mpc_spec_not_utf8()}},
       "mpc @/m.yaml --out @/k.json",
       2,
       {"m.yaml: line 1: not valid UTF-8 text"}},
      {"spec_key_not_a_name",
       {{"m.yaml", mpc_spec("{u_max: [0.5]}") + "? [a, b]\n: 1\n"}},
       "mpc @/m.yaml --out @/k.json",
       2,
       {"m.yaml: line 7: a key must be a name"}},
      {"weight_inf",
       {{"m.yaml", mpc_spec("{u_min: [-0.5], u_max: [0.5]}", "[.inf]")}},
       "mpc @/m.yaml --out @/k.json",
       2,
       {"m.yaml: line 4: weights.output[0]: '.inf' is not a finite number"}},
      {"unknown_key",
       {{"m.yaml", mpc_spec("{u_max: [0.5]}") + "horizn: 3\n"}},
       "mpc @/m.yaml --out @/k.json",
       2,
       {"m.yaml", "unknown key 'horizn'"}},
      {"feedthrough",
       {{"m.yaml",
         "plant: {A: [[0.5]], B: [[1]], C: [[1]], D: [[1]], Ts: 0.1}\nhorizon: 5\n"
         "weights: {output: [1], input: [1]}\n"}},
       "mpc @/m.yaml --out @/k.json",
       2,
       {"m.yaml: mpc: the plant has a direct feedthrough D != 0"}},
  });
}

TEST_F(BadInputMatrix, DesignSpecs) {
  expect_refused({
      {"unknown_key",
       {{"d.yaml", design_spec("1.5", "sampletime: 0.1\n")}},
       "design @/d.yaml --out @/out",
       2,
       {"d.yaml: line 5: sampletime: unknown key"}},
      {"speed_nan",
       {{"d.yaml", design_spec(".nan")}},
       "design @/d.yaml --out @/out",
       2,
       {"d.yaml: line 1: operating_point.speed: '.nan' is not a finite number"}},
      {"unknown_kind",
       {{"d.yaml", design_spec("1.5", "controllers: [lqr, fuzzy]\n")}},
       "design @/d.yaml --out @/out",
       2,
       {"unknown controller kind 'fuzzy'"}},
      {"unknown_scenario",
       {{"d.yaml", with_line(design_spec("1.5"), 4, "scenarios: [atlantis]")}},
       "design @/d.yaml --out @/out",
       2,
       {"d.yaml: line 4: scenarios: 'atlantis'"}},
      // A folder that is not an earlier design output is never replaced (nor touched).
      {"foreign_out_folder",
       {{"d.yaml", design_spec("1.5")}, {"precious/thesis.tex", "years of work"}},
       "design @/d.yaml --out @/precious",
       2,
       {"is not an earlier keelson design output"}},
  });
}

TEST_F(BadInputMatrix, ExportTargets) {
  expect_refused({
      {"unknown_type",
       {{"k.json", R"({"type":"fuzzy"})"}},
       "export @/k.json --out @/code",
       2,
       {"k.json: unknown type 'fuzzy'"}},
      {"sample_time_negative",
       {{"k.json", kPi}},
       "export @/k.json --out @/code --Ts -1",
       2,
       {"--Ts must be a positive, finite sample time in s, got -1"}},
      {"scalar_int",
       {{"k.json", kPi}},
       "export @/k.json --out @/code --Ts 0.1 --scalar int",
       2,
       {"--scalar must be float or double, got 'int'"}},
      {"discretisation",
       {{"k.json", kPi}},
       "export @/k.json --out @/code --Ts 0.1 --discretisation bilinear",
       2,
       {"--discretisation must be tustin or zoh"}},
      {"namespace",
       {{"k.json", kPi}},
       "export @/k.json --out @/code --Ts 0.1 --namespace my-ns",
       2,
       {"--namespace 'my-ns' is not a C++ identifier"}},
      {"continuous_without_ts",
       {{"k.json", kPi}},
       "export @/k.json --out @/code",
       2,
       {"k.json: the controller is continuous", "--Ts"}},
      {"no_B",
       {{"k.json", R"({"A":[[0]],"C":[[1]],"D":[[1]],"Ts":0.1})"}},
       "export @/k.json --out @/code",
       2,
       {"no \"B\""}},
  });
}

TEST_F(BadInputMatrix, SimulationAndTuning) {
  expect_refused({
      // A term that blows up as soon as the vehicle moves sideways: reported, nothing written.
      {"simulation_diverges",
       {{"v.yaml", vehicle_with_term("exp(exp(exp(v)))*1e300", "1")}},
       "simulate @/v.yaml --state v=3 --t-final 1 --dt 0.5 --out @/run.csv --sensors @/nav.csv",
       1,
       {"term 'exp(exp(exp(v)))*1e300': the value is not finite", "v = 3"}},
      {"simulate_infinite_duration",
       {},
       "simulate remus100 --t-final inf --out @/run.csv",
       2,
       {"--t-final must be positive and finite"}},
      {"simulate_too_many_steps",
       {},
       "simulate remus100 --t-final 1e7 --dt 0.01 --out @/run.csv",
       2,
       {"more than 1e8"}},
      {"pid_bound_infeasible",
       {{"g.json", R"({"num":[1],"den":[1,4,6,4,1]})"},
        {"s.yaml",
         "Ts: 0.05\nplant: g.json\nloops:\n  - name: x\n    max_peak_sensitivity: 0.9\n"}},
       "tune-pid @/s.yaml --out @/k.json",
       1,
       {"s.yaml: line 4", "M_S,max = 0.9 is infeasible"}},
      {"pid_unknown_key",
       {{"g.json", R"({"num":[1],"den":[1,4,6,4,1]})"},
        {"s.yaml", "Ts: 0.05\nplant: g.json\nloops:\n  - name: x\n    Kq: 1\n"}},
       "tune-pid @/s.yaml --out @/k.json",
       2,
       {"s.yaml: line 5: loops[0].Kq: unknown key 'Kq'"}},
  });
}

// issue #20, numerics: numerical failures that used to crash (exit 139), hang, or exit 0 with a
// wrong or non-finite result.
TEST_F(BadInputMatrix, NumericalFailuresAreNamed) {
  const std::string csv = trial_csv();
  std::string mpc = mpc_spec("{u_max: [0.5]}");
  mpc.replace(mpc.find("x0: [0, 0]"), 10, "x0: [1e308, 1e308]");
  expect_refused({
      // exp(1e4): not representable; refused with the size of A Ts, never a matrix of inf.
      {"c2d_overflow",
       {{"p.json", R"({"A":[[1e4]],"B":[[1]],"C":[[1]],"D":[[0]]})"}},
       "c2d @/p.json --ts 1 --method zoh",
       1,
       {"c2d: exp(A Ts) is not representable", "||A Ts||_1"}},
      // One sample of 1.7e308: the fit overflows; nothing is written (out/fitted.yaml).
      {"identify_overflow",
       trial(with_line(csv, 5, "1.5,-0.1,-10,1.7e308")),
       "identify @/spec.yaml",
       1,
       {"not finite", "no vehicle file was written"}},
      {"identify_overflow_when_squared",
       trial(with_line(csv, 5, "1.5,-0.1,-10,1e160")),
       "identify @/spec.yaml",
       1,
       {"no vehicle file was written"}},
      {"mpc_x0_overflow", {{"s.yaml", mpc}}, "mpc @/s.yaml --out @/k.json", 1, {"not finite"}},
      // sqrt of a negative argument returned 0 silently.
      {"term_sqrt_negative",
       {{"v.yaml", vehicle_with_term("u*sqrt(v)")}},
       "simulate @/v.yaml --state v=-0.5 --t-final 1 --dt 0.5 --out @/run.csv",
       1,
       {"bad: Yv: term 'u*sqrt(v)': sqrt of a negative argument (-0.5)", "v = -0.5"}},
      {"term_division_by_zero",
       {{"v.yaml", vehicle_with_term("u/v")}},
       "simulate @/v.yaml --state u=1 --t-final 1 --dt 0.5 --out @/run.csv",
       1,
       {"term 'u/v': division by zero"}},
  });
}

// Same inputs and seed: byte-identical trajectory and sensor streams; another seed: different
// ones (so the comparison sees the seeded waves at all).
class Determinism : public keelson::testing::ScratchDirTest {};

TEST_F(Determinism, SeededZigZagInWavesIsByteIdentical) {
  auto run = [&](const std::string& tag, int seed) {
    const std::string csv = (dir_ / (tag + ".csv")).string();
    const std::string nav = (dir_ / (tag + "-nav.csv")).string();
    const CliResult r = run_cli(
        cat({"simulate remus100 --state u=1.54 --input n=1500 --manoeuvre zigzag --rudder-deg 10 "
             "--heading-deg 20 --dt 0.05 --hs 0.5 --seed ",
             std::to_string(seed), " --out ", csv, " --sensors ", nav, " --summary"}));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return std::make_pair(slurp(csv), slurp(nav));
  };
  const auto first = run("a", 7);
  const auto second = run("b", 7);
  const auto other = run("c", 8);
  ASSERT_GT(first.first.size(), 10000u);
  EXPECT_NE(first.first.find("zeta"), std::string::npos);  // the wave columns are there
  EXPECT_TRUE(first.first == second.first) << "trajectory CSV differs between identical runs";
  EXPECT_TRUE(first.second == second.second) << "sensor CSV differs between identical runs";
  EXPECT_TRUE(first.first != other.first) << "the seed does not reach the trajectory";
  EXPECT_TRUE(first.second != other.second) << "the seed does not reach the sensors";
}

}  // namespace
