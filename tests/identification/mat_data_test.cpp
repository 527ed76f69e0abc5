// Trial runs as .mat files (data.hpp): the same table as the CSV of the same samples, from one
// variable per column or from one struct's fields, with units and signs applied; bad files named
// by variable. Oracle: parse_table of the CSV text of the same numbers. Cost: a few small files.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>

#include <gtest/gtest.h>

#include "keelson/common/error.hpp"
#include "keelson/common/mat_file.hpp"
#include "keelson/identification/data.hpp"

namespace keelson::identification {
namespace {

namespace fs = std::filesystem;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

ColumnDescription col(const std::string& signal, const std::string& column,
                      const std::string& unit = "", double scale = 1.0) {
  ColumnDescription c;
  c.signal = signal;
  c.column = column;
  c.unit = unit;
  c.scale = scale;
  return c;
}

DataDescription trial() {
  DataDescription d;
  d.time = "t";
  d.columns = {col("t", "time"), col("psi", "heading", "deg"), col("delta_r", "rudder", "deg", -1)};
  return d;
}

class MatData : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("keelson_mat_data_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::vector<std::pair<std::string, MatValue>>& vars) {
    MatFile f;
    f.variables = vars;
    // A new name each: a file this process read is never replaced (file_identity.hpp).
    std::string name = "run";
    name += std::to_string(count_++);
    name += ".mat";
    const std::string p = (dir_ / name).string();
    write_mat_file(p, f, MatVersion::V7);
    return p;
  }
  fs::path dir_;
  static inline int count_ = 0;
};

MatValue column(std::vector<double> v) {
  return MatValue::matrix(
      Eigen::Map<Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())));
}

const char* kCsv = "time,heading,rudder\n0,10,5\n0.5,12.5,-20\n1,15,35\n";

TEST_F(MatData, VariablesReadAsTheCsv) {
  const std::string p = write({{"time", column({0, 0.5, 1})},
                               {"heading", column({10, 12.5, 15})},
                               {"rudder", MatValue::matrix(Eigen::RowVector3d(5, -20, 35))}});
  const Table mat = read_table(p, trial());
  const Table csv = parse_table(kCsv, trial(), "run.csv");
  EXPECT_EQ(mat.names, csv.names);
  EXPECT_EQ(mat.values, csv.values);  // the same numbers, the same factors
  EXPECT_EQ(mat.signal("delta_r")[2], -35 * M_PI / 180);
  EXPECT_EQ(mat_columns(p), (std::vector<std::string>{"time", "heading", "rudder"}));
}

TEST_F(MatData, OneStructsFieldsAreTheColumns) {
  const std::string p = write({{"run", MatValue::structure({{"time", column({0, 0.5, 1})},
                                                            {"heading", column({10, 12.5, 15})},
                                                            {"rudder", column({5, -20, 35})}})}});
  EXPECT_EQ(read_table(p, trial()).values, parse_table(kCsv, trial(), "run.csv").values);
  EXPECT_EQ(mat_columns(p), (std::vector<std::string>{"time", "heading", "rudder"}));
}

TEST_F(MatData, BadRunsAreNamedByVariable) {
  std::string p = write({{"time", column({0, 0.5, 1})}, {"heading", column({10, 12.5, 15})}});
  EXPECT_EQ(error_of([&] { read_table(p, trial()); }),
            p + ": no variable 'rudder' (variables: time, heading)");
  p = write({{"time", column({0, 0.5, 1})},
             {"heading", column({10, 12.5})},
             {"rudder", column({5, -20, 35})}});
  EXPECT_EQ(error_of([&] { read_table(p, trial()); }),
            p + ": signal 'psi' has 2 samples, signal 't' 3");
  p = write({{"time", column({0, 0.5, 1})},
             {"heading", MatValue::matrix(Eigen::MatrixXd::Ones(3, 2))},
             {"rudder", column({5, -20, 35})}});
  EXPECT_EQ(error_of([&] { read_table(p, trial()); }),
            p + ": heading (signal psi) is 3x2; a signal is one vector of samples");
  p = write({{"time", column({0, 1, 0.5})},
             {"heading", column({10, 12.5, 15})},
             {"rudder", column({5, -20, std::nan("")})}});
  EXPECT_EQ(error_of([&] { read_table(p, trial()); }),
            p + ": rudder (signal delta_r): entry (3, 1) is not finite");
  p = write({{"time", column({0, 1, 0.5})},
             {"heading", column({10, 12.5, 15})},
             {"rudder", column({5, -20, 35})}});
  EXPECT_NE(
      error_of([&] { read_table(p, trial()); }).find(p + ":3: time t = 0.5 does not increase"),
      std::string::npos);
  DataDescription select = trial();
  select.select_column = "kind";
  EXPECT_EQ(error_of([&] { read_table(p, select); }),
            p + ": select_column applies to text tables, not to .mat files");
}

}  // namespace
}  // namespace keelson::identification
