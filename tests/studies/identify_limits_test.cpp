// Identification specs and data columns (issue #20, input limits): units from the closed table,
// converted into the unit the vehicle declares; out-of-range values, duplicate keys and alias
// bombs refused by file, line and field.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "keelson/common/error.hpp"
#include "keelson/identification/data.hpp"
#include "keelson/studies/spec_file.hpp"
#include "support/hostile_inputs.hpp"
#include "support/identify.hpp"

namespace keelson::identification {
namespace {

namespace fs = std::filesystem;

// A shaft speed logged in rpm, for an input the vehicle declares in rps: 600 rpm is 10 rps
// (1 rps = 60 rpm exactly); the other way, 10 rps is 600 rpm. Angles in deg arrive in rad.
TEST(DataUnits, ColumnsAreConvertedIntoTheTargetUnit) {
  DataDescription d;
  d.columns = {{"n", "n", 0, "rpm"}, {"m", "m", 0, "rps"}, {"psi", "psi", 0, "deg"}};
  d.columns[0].target_unit = "rps";
  d.columns[1].target_unit = "rpm";
  const Table t = parse_table("n,m,psi\n600,10,90\n", d, "run.csv");
  EXPECT_EQ(t.signal("n")[0], 10.0);
  EXPECT_EQ(t.signal("m")[0], 600.0);
  EXPECT_DOUBLE_EQ(t.signal("psi")[0], M_PI / 2);
  // knots for a surge speed: 1852 / 3600 m/s each (one rounding of the factor, one of the
  // product).
  DataDescription k;
  k.columns = {{"u", "u", 0, "knots"}};
  EXPECT_DOUBLE_EQ(parse_table("u\n3600\n", k, "run.csv").signal("u")[0], 1852.0);
}

TEST(DataUnits, UnitsOfAnotherQuantityAreRefused) {
  DataDescription d;
  d.columns = {{"psi", "psi", 0, "rpm"}};
  try {
    parse_table("psi\n1\n", d, "run.csv");
    FAIL() << "rpm accepted for a heading";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unit 'rpm' is angular rate, but this value is angle"),
              std::string::npos)
        << e.what();
  }
}

class SpecLimits : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("keelson-spec-limits-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    std::ofstream csv(dir_ / "run.csv");
    csv << "t,u,v,r,psi,delta_r,delta_s,n\n";
    for (int k = 0; k < 40; ++k) csv << 0.1 * k << ",1.54,0,0,0,0,0,1500\n";
  }
  void TearDown() override { fs::remove_all(dir_); }

  // An output-error spec on remus100 (n in rpm); `extra` goes after line 5, and without it
  // `n_column` is on line 17.
  std::string error_of(const std::string& extra, const std::string& n_column = "{column: n}") {
    const fs::path p = dir_ / "spec.yaml";
    std::ofstream(p) << "vehicle: remus100\nmethod: output-error\nfree: [Yuv]\n"
                     << "measured: [u, v, r, psi]\nsigma: {u: 0.01, v: 0.01, r: 0.01, psi: 0.01}\n"
                     << extra
                     << "data:\n  - file: run.csv\n    time: t\n    columns:\n"
                        "      t: {column: t}\n      u: {column: u}\n      v: {column: v}\n"
                        "      r: {column: r}\n      psi: {column: psi}\n"
                        "      delta_r: {column: delta_r}\n      delta_s: {column: delta_s}\n"
                        "      n: "
                     << n_column << "\n";
    try {
      keelson::testing::identify(p.string());
    } catch (const InputError& e) {
      return e.what();
    }
    return "(accepted)";
  }
  bool has(const std::string& text, const std::string& fragment) {
    return text.find(fragment) != std::string::npos;
  }

  fs::path dir_;
};

TEST_F(SpecLimits, ColumnUnitsAreCheckedAtTheSpecLine) {
  std::string e = error_of("", "{column: n, unit: furlongs}");
  EXPECT_TRUE(has(e, "spec.yaml:17: data[0].columns.n.unit: ")) << e;
  EXPECT_TRUE(has(e, "unknown unit 'furlongs'")) << e;
  // A shaft speed in deg is not a speed at all.
  e = error_of("", "{column: n, unit: deg}");
  EXPECT_TRUE(has(e, "spec.yaml:17: data[0].columns.n.unit")) << e;
  EXPECT_TRUE(has(e, "unit 'deg' is angle, but this value is angular rate")) << e;
}

TEST_F(SpecLimits, OutOfRangeValuesAreRefusedByField) {
  EXPECT_TRUE(has(error_of("max_iterations: -1\n"), "spec.yaml:6: max_iterations: must be in [1"));
  EXPECT_TRUE(has(error_of("segment_samples: 1e12\n"), "spec.yaml:6: segment_samples: must be in"));
  EXPECT_TRUE(has(error_of("substeps: 2.5\n"), "substeps: must be a whole number"));
  EXPECT_TRUE(has(error_of("continuity_weight: 0\n"), "continuity_weight: must be > 0 (got 0)"));
  EXPECT_TRUE(has(error_of("bounds: {Yuv: [1, -1]}\n"), "bounds.Yuv: the lower bound must be"));
  EXPECT_TRUE(has(error_of("sigma: {u: -1}\n"), "duplicate key 'sigma'"));
}

// One reader, one form (modeling/yaml_reader.hpp): the same bad number in an identification
// spec and in a design spec (studies::SpecFile) reads "FILE:LINE: FIELD: what", as in a vehicle
// file (tests/modeling/yaml_reader_test.cpp).
TEST_F(SpecLimits, IdentifyAndDesignSpecsReportBadFieldsInTheOneForm) {
  EXPECT_EQ(error_of("max_iterations: x\n"),
            (dir_ / "spec.yaml").string() + ":6: max_iterations: 'x' is not a number");
  const fs::path design = dir_ / "d.yaml";
  std::ofstream(design) << "sample_time: 0.1\nloops: {depth: {Ts: x}}\n";
  const keelson::studies::SpecFile spec(design.string());
  std::string e;
  try {
    spec.number(spec.root()["loops"]["depth"]["Ts"], "loops.depth.Ts");
  } catch (const keelson::studies::SpecError& error) {
    e = error.what();
  }
  EXPECT_EQ(e, design.string() + ":2: loops.depth.Ts: 'x' is not a number");
  try {
    spec.check_keys(spec.root(), {"loops"}, "");
    e.clear();
  } catch (const InputError& error) {
    e = error.what();
  }
  EXPECT_EQ(e, design.string() + ":1: sample_time: unknown key 'sample_time' (allowed: loops)");
}

TEST_F(SpecLimits, DuplicateKeysAndAliasBombsAreRefused) {
  std::string e = error_of("method: captive\n");
  EXPECT_TRUE(has(e, "spec.yaml:6: duplicate key 'method' (first given at line 2)")) << e;
  const std::string bomb = keelson::testing::alias_bomb();
  e = error_of(bomb);
  EXPECT_TRUE(has(e, "spec.yaml:") && has(e, "expands to more than 1000000 YAML nodes")) << e;
}

}  // namespace
}  // namespace keelson::identification
