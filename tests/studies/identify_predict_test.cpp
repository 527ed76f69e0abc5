// Held-out runs added without editing the spec (SpecOverrides::predict, `keelson identify
// --predict`) and the open-loop trajectory files of the fitted and predicted runs. Oracle: runs
// simulated by kvlcc2-mmg-hsva itself with the adaptive Dormand-Prince integrator (not the fit's
// fixed-step RK4), so the predicted trajectory of the recovered model must equal the data up to
// the integrators' difference, and the fit must return the vehicle's own N'_r.
#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include <gtest/gtest.h>

#include "keelson/common/error.hpp"
#include "keelson/modeling/model.hpp"
#include "keelson/modeling/parameters.hpp"
#include "keelson/modeling/simulation.hpp"
#include "keelson/studies/identify_study.hpp"

namespace keelson::studies {
namespace {

namespace fs = std::filesystem;
const std::string kVehicle = KEELSON_SOURCE_DIR "/identification/templates/kvlcc2-mmg-hsva.yaml";
constexpr double kT0 = 100.0;  // the data's first time [s]: the trajectory files keep it

// A zig-zag-like run: the rudder stepped every 20 s, starting to `sign` side.
modeling::Trajectory run(const modeling::Model& m, double sign) {
  modeling::InputSchedule schedule;
  schedule.set_constant("n", 10.23);
  for (int k = 0; k < 4; ++k) schedule.add_step("delta", 20.0 * k, sign * (k % 2 ? -0.2 : 0.2));
  modeling::SimulationOptions opt;
  opt.t_final = 60.0;
  opt.dt = 0.5;
  opt.integrator = modeling::Integrator::kDormandPrince;
  return modeling::simulate(m, m.state_vector({{"u", 1.1776}}), schedule.law(m), opt);
}

const std::vector<std::string> kStates = {"u", "v", "r", "x", "y", "psi"};

// psi_scale 180/pi writes the heading in degrees (for an entry that maps it with unit: deg).
void write_run(const modeling::Model& m, const modeling::Trajectory& tr, const fs::path& path,
               double psi_scale = 1.0) {
  std::ofstream out(path);
  out.precision(17);
  out << "t,u,v,r,x,y,psi,delta,n\n";
  for (size_t k = 0; k < tr.size(); ++k) {
    out << kT0 + tr.t[k];
    for (const auto& name : kStates)
      out << "," << tr.x[k][m.state_index(name)] * (name == "psi" ? psi_scale : 1.0);
    out << "," << tr.u[k][m.input_index("delta")] << "," << tr.u[k][m.input_index("n")] << "\n";
  }
}

const std::string kColumns =
    "    time: t\n    columns: {t: {column: t}, u: {column: u}, v: {column: v}, r: {column: r}, "
    "x: {column: x}, y: {column: y}, psi: {column: psi}, delta: {column: delta}, n: {column: "
    "n}}\n";

// The numeric rows and the header of a CSV file's content.
struct Csv {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
  double at(size_t row, const std::string& name) const {
    const auto it = std::find(names.begin(), names.end(), name);
    EXPECT_NE(it, names.end()) << name;
    return it == names.end() ? NAN : rows[row][static_cast<size_t>(it - names.begin())];
  }
};

Csv parse(const std::string& text) {
  Csv csv;
  std::istringstream in(text);
  std::string line, cell;
  std::getline(in, line);
  for (std::istringstream h(line); std::getline(h, cell, ',');) csv.names.push_back(cell);
  while (std::getline(in, line)) {
    std::vector<double> row;
    for (std::istringstream r(line); std::getline(r, cell, ',');) row.push_back(std::stod(cell));
    csv.rows.push_back(row);
  }
  return csv;
}

class IdentifyPredict : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("keelson-identify-predict-" + std::to_string(::getpid()));
    fs::create_directories(dir_ / "held");
    const modeling::Model m = modeling::load_model(kVehicle);
    truth_ = new modeling::Trajectory(run(m, -1.0));
    write_run(m, run(m, 1.0), dir_ / "a.csv");
    write_run(m, *truth_, dir_ / "b.csv");
    write_run(m, *truth_, dir_ / "held" / "b.csv");
    write_run(m, *truth_, dir_ / "held" / "b-deg.csv", 180.0 / M_PI);
    std::ofstream(dir_ / "spec.yaml") << "vehicle: " << kVehicle
                                      << "\nmethod: output-error\nfree: [mmg.N_r]\n"
                                         "start: {mmg.N_r: -0.04}\n"
                                         "measured: [u, v, r, psi]\nsubsteps: 5\ndata:\n"
                                         "  - file: a.csv\n"
                                      << kColumns;
    result_ = new IdentifyStudyResult(
        IdentifyStudy((dir_ / "spec.yaml").string(), {"", "", "", {(dir_ / "b.csv").string()}})
            .run());
  }
  static void TearDownTestSuite() {
    delete result_;
    delete truth_;
    fs::remove_all(dir_);
  }
  static std::string spec(const std::string& body) {
    const fs::path p = dir_ / "other.yaml";
    std::ofstream(p) << "vehicle: " << kVehicle << "\nmethod: output-error\nfree: [mmg.N_r]\n"
                     << "measured: [u, v, r, psi]\n"
                     << body;
    return p.string();
  }

  static inline fs::path dir_;
  static inline modeling::Trajectory* truth_ = nullptr;
  static inline IdentifyStudyResult* result_ = nullptr;
};

TEST_F(IdentifyPredict, APredictFileIsScoredAndItsTrajectoryWritten) {
  const IdentifyStudyResult& r = *result_;
  const double N_r = *modeling::parameter_value(modeling::load_vehicle(kVehicle), "mmg.N_r");
  EXPECT_NEAR(r.estimate.values[r.estimate.index("mmg.N_r")], N_r, 1e-4 * std::fabs(N_r));
  ASSERT_EQ(r.json["predictions"].size(), 1u);
  EXPECT_EQ(r.json["predictions"][0]["trial"], (dir_ / "b.csv").string());
  EXPECT_EQ(r.json["predictions"][0]["file"], "predict/b.csv");
  EXPECT_EQ(r.json["fitted_runs"][0]["file"], "fit/a.csv");
  for (const char* f : {"report.txt", "report.json", "fit/a.csv", "predict/b.csv"})
    EXPECT_EQ(r.files.count(f), 1u) << f;
  EXPECT_EQ(r.files.size(), 4u);
  EXPECT_EQ(r.files.at("report.txt"), r.text);
  // The predicted states against the Dormand-Prince run; the measured columns are the data.
  const Csv csv = parse(r.files.at("predict/b.csv"));
  ASSERT_EQ(csv.rows.size(), truth_->size());
  const modeling::Model m = modeling::load_model(kVehicle);
  double worst_psi = 0.0, worst_xy = 0.0;
  for (size_t k = 0; k < csv.rows.size(); ++k) {
    EXPECT_DOUBLE_EQ(csv.at(k, "t"), kT0 + truth_->t[k]);
    EXPECT_DOUBLE_EQ(csv.at(k, "measured_psi"), truth_->x[k][m.state_index("psi")]);
    EXPECT_DOUBLE_EQ(csv.at(k, "cmd_delta"), truth_->u[k][m.input_index("delta")]);
    worst_psi =
        std::max(worst_psi, std::fabs(csv.at(k, "psi") - truth_->x[k][m.state_index("psi")]));
    worst_xy = std::max({worst_xy, std::fabs(csv.at(k, "x") - truth_->x[k][m.state_index("x")]),
                         std::fabs(csv.at(k, "y") - truth_->x[k][m.state_index("y")])});
  }
  std::cout << "prediction against the Dormand-Prince run: worst psi " << worst_psi
            << " rad, worst x/y " << worst_xy << " m\n";
  EXPECT_LT(worst_psi, 1e-3);  // rad, over a 60 s run turning 0.5 rad
  EXPECT_LT(worst_xy, 0.02);   // m, L = 7 m
  EXPECT_LT(r.json["predictions"][0]["track_rmse"].get<double>(), 0.02);
}

// A YAML entry reads its own file with its own mapping (heading in degrees), the file relative
// to the entry: the same prediction.
TEST_F(IdentifyPredict, AYamlEntryGivesItsOwnMapping) {
  std::string columns = kColumns;
  columns.replace(columns.find("psi: {column: psi}"), 18, "psi: {column: psi, unit: deg}");
  for (size_t at = columns.find("    "); at != std::string::npos; at = columns.find("    "))
    columns.erase(at, 4);  // the entry's keys at the top level
  std::ofstream(dir_ / "held" / "entry.yaml") << "file: b-deg.csv\nname: b_deg\n" << columns;
  const IdentifyStudyResult r =
      IdentifyStudy((dir_ / "spec.yaml").string(),
                    {"", "", "", {(dir_ / "held" / "entry.yaml").string()}})
          .run();
  ASSERT_EQ(r.files.count("predict/b_deg.csv"), 1u);
  const Csv a = parse(r.files.at("predict/b_deg.csv")),
            b = parse(result_->files.at("predict/b.csv"));
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (size_t k = 0; k < a.rows.size(); ++k) EXPECT_NEAR(a.at(k, "psi"), b.at(k, "psi"), 1e-9);
}

TEST_F(IdentifyPredict, AmbiguousRunsAreRefusedByNameBeforeTheFit) {
  // Two data entries that read their files differently: which one's mapping a bare file takes
  // is not known.
  std::string deg = kColumns;
  deg.replace(deg.find("psi: {column: psi}"), 18, "psi: {column: psi, unit: deg}");
  const std::string two =
      "data:\n  - file: a.csv\n" + kColumns + "  - file: held/b-deg.csv\n" + deg;
  try {
    IdentifyStudy(spec(two), {"", "", "", {"b.csv"}}).run();
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "other.yaml:9: data[1]: --predict b.csv is ambiguous: data[0] and data[1]"),
              std::string::npos)
        << e.what();
  }
  // Only output error predicts: that message comes first, even with differing data entries.
  try {
    std::ofstream(dir_ / "captive.yaml")
        << "vehicle: " << kVehicle << "\nmethod: captive\nfree: [mmg.Y_v]\ndata:\n"
        << "  - file: a.csv\n    columns: {u: {column: u}, v: {column: v}, Y: {column: x}}\n"
        << "  - file: b.csv\n    columns: {u: {column: u}, v: {column: v}, Y: {column: y}}\n";
    IdentifyStudy((dir_ / "captive.yaml").string(), {"", "", "", {"b.csv"}}).run();
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("only an output-error fit predicts runs (--predict given "
                                         "with method captive)"),
              std::string::npos)
        << e.what();
  }
}

// A run's name is a free label: its file name is derived (cleaned, "_2" on a clash), so names
// that are no file names and runs that clean to one name keep every trajectory.
TEST_F(IdentifyPredict, FileNamesAreDerivedFromFreeNames) {
  const IdentifyStudyResult r =
      IdentifyStudy(spec("data:\n  - file: a.csv\n    name: turn 35/port\n" + kColumns),
                    {"", "", "", {(dir_ / "b.csv").string(), (dir_ / "held" / "b.csv").string()}})
          .run();
  EXPECT_EQ(r.json["fitted_runs"][0]["trial"], "turn 35/port");
  EXPECT_EQ(r.json["fitted_runs"][0]["file"], "fit/turn_35_port.csv");
  EXPECT_EQ(r.json["predictions"][0]["file"], "predict/b.csv");
  EXPECT_EQ(r.json["predictions"][1]["file"], "predict/b_2.csv");
  for (const char* f : {"fit/turn_35_port.csv", "predict/b.csv", "predict/b_2.csv"})
    EXPECT_EQ(r.files.count(f), 1u) << f;
}

// The trajectory's t is the data's own time column, not a uniform grid from the first sample:
// a run with gaps (every fifth sample dropped, a 1 s step among 0.5 s ones) keeps its times.
TEST_F(IdentifyPredict, TheTrajectoryKeepsTheDataTimes) {
  std::ifstream in(dir_ / "b.csv");
  std::ofstream out(dir_ / "gaps.csv");
  std::vector<double> times;
  std::string line;
  std::getline(in, line);
  out << line << "\n";
  for (int k = 0; std::getline(in, line); ++k)
    if (k % 5 != 3) {
      out << line << "\n";
      times.push_back(std::stod(line.substr(0, line.find(','))));
    }
  out.close();
  const IdentifyStudyResult r =
      IdentifyStudy((dir_ / "spec.yaml").string(), {"", "", "", {(dir_ / "gaps.csv").string()}})
          .run();
  const Csv csv = parse(r.files.at("predict/gaps.csv"));
  ASSERT_EQ(csv.rows.size(), times.size());
  for (size_t k = 0; k < times.size(); ++k) EXPECT_DOUBLE_EQ(csv.at(k, "t"), times[k]) << k;
}

// A run whose open-loop simulation diverges keeps the fit: reported with the data's time, no
// trajectory. The held-out run's first sample at u = 1e200 m/s makes the resistance infinite.
TEST_F(IdentifyPredict, ADivergingRunIsReportedAndTheFitKept) {
  std::ifstream in(dir_ / "b.csv");
  std::ofstream out(dir_ / "wild.csv");
  std::string line;
  std::getline(in, line);
  out << line << "\n";
  std::getline(in, line);
  out << line.substr(0, line.find(',')) << ",1e200"
      << line.substr(line.find(',', line.find(',') + 1)) << "\n";
  while (std::getline(in, line)) out << line << "\n";
  out.close();
  const IdentifyStudyResult r =
      IdentifyStudy((dir_ / "spec.yaml").string(), {"", "", "", {(dir_ / "wild.csv").string()}})
          .run();
  ASSERT_TRUE(r.identified.has_value());
  ASSERT_EQ(r.json["predictions"].size(), 1u);
  ASSERT_TRUE(r.json["predictions"][0].contains("diverged")) << r.text;
  const std::string why = r.json["predictions"][0]["diverged"];
  EXPECT_NE(why.find("diverged at t = 100.5"), std::string::npos) << why;  // t0 = 100 s, dt 0.5
  EXPECT_EQ(r.json["predictions"][0].count("file"), 0u);
  EXPECT_EQ(r.files.count("predict/wild.csv"), 0u);
  EXPECT_NE(r.text.find("prediction " + (dir_ / "wild.csv").string() + ": simulation of"),
            std::string::npos)
      << r.text;
}

}  // namespace
}  // namespace keelson::studies
