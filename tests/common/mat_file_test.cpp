// keelson/common/mat_file.hpp: .mat files written and read back bit for bit in every version, a
// file written by Octave 7.3 read (tests/lti/mat/make_golden.m), and hostile files refused by
// name: a non-.mat file, a truncated one, a huge declared size, and the variables of Octave's
// golden_hostile_v7.mat keelson does not take (complex, sparse, 3-D, struct array, char matrix,
// function handle, NaN). Cost: about 30 small files written and read, well under a second.
#include "keelson/common/mat_file.hpp"

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "keelson/common/error.hpp"
#include "keelson/common/input_file.hpp"
#include "support/scratch_dir.hpp"

namespace fs = std::filesystem;
using keelson::MatFile;
using keelson::MatValue;
using keelson::MatVersion;

namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const keelson::InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

// The scratch folder of tests/support/scratch_dir.hpp, with the path of a file in it.
class MatFileTest : public keelson::testing::ScratchDirTest {
 protected:
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
};

bool same_bits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         (a.size() == 0 || std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0);
}

// Values a text format would round: an inexact decimal, 1/3, -0, the largest and a subnormal
// double.
Eigen::MatrixXd awkward() {
  Eigen::MatrixXd m(2, 3);
  m << 0.1, 1.0 / 3.0, -0.0, std::numeric_limits<double>::max(),
      std::numeric_limits<double>::denorm_min(), -1e-300;
  return m;
}

MatFile sample() {
  MatFile f;
  f.variables = {{"M", MatValue::matrix(awkward())},
                 {"E", MatValue::matrix(Eigen::MatrixXd(0, 3))},
                 {"s", MatValue::string("delta_s")},
                 {"n", MatValue::names({"u", "w", ""})},
                 {"sys", MatValue::structure(
                             {{"A", MatValue::matrix(Eigen::MatrixXd::Identity(2, 2))},
                              {"inner", MatValue::structure({{"x", MatValue::string("")}})}})}};
  return f;
}

class MatRoundTrip : public MatFileTest, public ::testing::WithParamInterface<MatVersion> {};

TEST_P(MatRoundTrip, EveryKindReadsBackBitForBit) {
  const std::string p = path("f.mat");
  keelson::write_mat_file(p, sample(), GetParam());
  const MatFile back = keelson::read_mat_file(p);
  ASSERT_EQ(back.variables.size(), 5u);
  if (GetParam() != MatVersion::V73) {  // 7.3 lists by name
    EXPECT_EQ(back.variables[0].first, "M");
  }
  EXPECT_TRUE(same_bits(keelson::mat_matrix(back.variable("M"), "M"), awkward()));
  const Eigen::MatrixXd E = keelson::mat_matrix(back.variable("E"), "E");
  EXPECT_EQ(E.rows(), 0);
  EXPECT_EQ(E.cols(), 3);
  EXPECT_EQ(back.variable("s").text, "delta_s");
  EXPECT_EQ(keelson::mat_names(back.variable("n"), "n"), (std::vector<std::string>{"u", "w", ""}));
  EXPECT_EQ(back.variable("n").cell_rows, 3);
  EXPECT_EQ(back.variable("n").cell_cols, 1);
  const MatValue& sys = back.variable("sys");
  EXPECT_TRUE(
      same_bits(keelson::mat_matrix(sys.field("A", "sys"), "A"), Eigen::MatrixXd::Identity(2, 2)));
  EXPECT_EQ(sys.field("inner", "sys").field("x", "inner").kind, MatValue::Kind::Text);
}

INSTANTIATE_TEST_SUITE_P(Versions, MatRoundTrip,
                         ::testing::Values(MatVersion::V73, MatVersion::V7, MatVersion::V6));

// The header tells the versions apart: 7.3 is HDF5 behind a 512-byte user block.
TEST_F(MatFileTest, VersionsAreTheFormatsTheyName) {
  keelson::write_mat_file(path("a.mat"), sample(), MatVersion::V73);
  keelson::write_mat_file(path("b.mat"), sample(), MatVersion::V6);
  const std::string a = keelson::read_input_file(path("a.mat"), 1 << 20);
  const std::string b = keelson::read_input_file(path("b.mat"), 1 << 20);
  ASSERT_GT(a.size(), 520u);
  EXPECT_EQ(a.substr(512, 8), "\x89HDF\r\n\x1a\n");
  EXPECT_EQ(a[125], 2);  // version 0x0200, little-endian "IM"
  EXPECT_EQ(b[125], 1);  // 0x0100
  EXPECT_EQ(b.substr(126, 2), "IM");
}

TEST_F(MatFileTest, VersionOptionNamesTheChoices) {
  EXPECT_EQ(keelson::mat_version_named("7.3", "--mat-version"), MatVersion::V73);
  EXPECT_EQ(keelson::mat_version_named("7", "--mat-version"), MatVersion::V7);
  EXPECT_EQ(keelson::mat_version_named("5", "--mat-version"), MatVersion::V6);
  EXPECT_EQ(error_of([] { keelson::mat_version_named("4", "--mat-version"); }),
            "--mat-version: expected 7.3 (HDF5, the default), 7 (compressed) or 6 (the v5 format "
            "uncompressed), got '4'");
  EXPECT_TRUE(keelson::is_mat_path("run.MAT"));
  EXPECT_FALSE(keelson::is_mat_path("run.mat.csv"));
}

// Octave's own file (save -v7 of a struct with the fields of ss): the numbers Octave printed.
TEST_F(MatFileTest, ReadsOctavesFile) {
  const MatFile f = keelson::read_mat_file(KEELSON_SOURCE_DIR "/tests/lti/mat/golden_ss_v7.mat");
  const MatValue& sys = f.variable("sys");
  Eigen::MatrixXd A(2, 2);
  A << -0.5, 0.33333333333333331, -2, -0.29999999999999999;  // golden_octave.txt, column-major
  EXPECT_TRUE(same_bits(keelson::mat_matrix(sys.field("A", "sys"), "A"), A));
  EXPECT_EQ(keelson::mat_names(sys.field("StateName", "sys"), "StateName"),
            (std::vector<std::string>{"w", "theta"}));
}

TEST_F(MatFileTest, ANonMatFileIsRefusedByName) {
  const std::string p = path("notes.mat");
  std::ofstream(p) << "{\"A\": [[1]]}\n";
  EXPECT_EQ(error_of([&] { keelson::read_mat_file(p); }),
            p + ": not a MATLAB .mat file (no 'MATLAB ... MAT-file' header; keelson reads files "
                "saved with -v6, -v7 or -v7.3)");
  EXPECT_NE(error_of([&] { keelson::read_mat_file(path("absent.mat")); }).find("cannot read"),
            std::string::npos);
}

// A v6 or v7 file cut short is refused at once (matio would read the missing bytes as zeros).
TEST_F(MatFileTest, ATruncatedFileNamesTheVariable) {
  MatFile f;
  f.variables = {{"big", MatValue::matrix(Eigen::MatrixXd::Ones(50, 50))}};
  keelson::write_mat_file(path("f.mat"), f, MatVersion::V6);
  std::string bytes = keelson::read_input_file(path("f.mat"), 1 << 20);
  bytes.resize(bytes.size() / 2);
  EXPECT_EQ(error_of([&] { keelson::parse_mat_bytes(bytes, "cut.mat"); }),
            // 2500 doubles, array flags 16, dimensions 16, the name "big" 8 + 8, the data tag 8
            "cut.mat: the file is cut short: the variable at byte 128 declares 20048 bytes, the "
            "file ends after " +
                std::to_string(bytes.size() - 136));
  // Cut inside the tag of a second variable, and in the compressed form.
  f.variables.emplace_back("x", MatValue::matrix(Eigen::MatrixXd::Ones(1, 1)));
  keelson::write_mat_file(path("g.mat"), f, MatVersion::V7);
  bytes = keelson::read_input_file(path("g.mat"), 1 << 20);
  for (std::size_t cut : {bytes.size() - 1, bytes.size() - 60, std::size_t{131}}) {
    const std::string m =
        error_of([&] { keelson::parse_mat_bytes(bytes.substr(0, cut), "cut.mat"); });
    EXPECT_EQ(m.rfind("cut.mat: the file is cut short", 0), 0u) << cut << ": " << m;
  }
}

// The dimensions of a v6 matrix patched to 2^31-1 x 2^31-1: refused from the declared size, its
// data never allocated. Layout (MAT-File Format, "Data Element Format"): the 128-byte header,
// the miMATRIX tag (8 bytes), the array flags (16), the dimensions tag (8), then two int32.
TEST_F(MatFileTest, AHugeDeclaredSizeIsRefusedBeforeReading) {
  MatFile f;
  f.variables = {{"x", MatValue::matrix(Eigen::MatrixXd::Ones(2, 3))}};
  keelson::write_mat_file(path("f.mat"), f, MatVersion::V6);
  std::string bytes = keelson::read_input_file(path("f.mat"), 1 << 20);
  const std::int32_t huge = 0x7fffffff;
  ASSERT_EQ(bytes[160], 2);
  std::memcpy(&bytes[160], &huge, 4);
  std::memcpy(&bytes[164], &huge, 4);
  const MatFile back = keelson::parse_mat_bytes(bytes, "huge.mat");
  EXPECT_EQ(error_of([&] { keelson::mat_matrix(back.variable("x"), "x"); }),
            "huge.mat: x declares 2147483647x2147483647 elements, more than the 16777216 keelson "
            "reads in one variable");
}

// Octave's hostile file: each refusal names the variable; what converts, converts.
TEST_F(MatFileTest, OctavesHostileVariablesAreNamed) {
  const MatFile f =
      keelson::read_mat_file(KEELSON_SOURCE_DIR "/tests/lti/mat/golden_hostile_v7.mat");
  const std::string src = KEELSON_SOURCE_DIR "/tests/lti/mat/golden_hostile_v7.mat: ";
  auto refusal = [&](const std::string& name) {
    return error_of([&] { keelson::mat_matrix(f.variable(name), src + name); });
  };
  EXPECT_EQ(refusal("z"), src + "z is complex; keelson reads real data");
  EXPECT_EQ(refusal("S"), src + "S is sparse; save it as a full matrix (full(...))");
  EXPECT_EQ(refusal("T"), src +
                              "T has 3 dimensions; keelson reads matrices, char rows, cells and "
                              "structs (2-D)");
  EXPECT_EQ(refusal("sa"), src + "sa is a 1x2 struct array; keelson reads a 1x1 struct");
  EXPECT_EQ(refusal("cm"), src +
                               "cm is a char matrix of 2 rows; keelson reads one name per char "
                               "row (use a cell of names)");
  EXPECT_EQ(refusal("nanv"), src + "nanv: entry (1, 2) is not finite");
  // matio stops listing the variables at a function handle (saved last here): it is not there.
  EXPECT_EQ(f.find("fh"), nullptr);
  EXPECT_EQ(keelson::mat_matrix(f.variable("i32"), "i32"), Eigen::RowVector3d(1, -2, 3));
  EXPECT_EQ(keelson::mat_matrix(f.variable("lg"), "lg"), Eigen::RowVector2d(1, 0));
  EXPECT_EQ(keelson::mat_scalar(f.variable("sg"), "sg"), 0.5);
  EXPECT_EQ(error_of([&] { keelson::mat_matrix(f.variable("cm"), "x"); }), refusal("cm"));
  EXPECT_EQ(error_of([&] { f.variable("nothing"); }),
            src.substr(0, src.size() - 2) +
                ": no variable 'nothing' (variables: z, S, T, sa, cm, nanv, i32, lg, sg)");
}

// Names a MATLAB user could not type are refused before anything is written; the old file stays.
TEST_F(MatFileTest, BadNamesAreRefusedAndNothingIsWritten) {
  const std::string p = path("f.mat");
  std::ofstream(p) << "previous";
  MatFile f;
  f.variables = {{"ok", MatValue::matrix(Eigen::MatrixXd::Ones(1, 1))},
                 {"2x", MatValue::matrix(Eigen::MatrixXd::Ones(1, 1))}};
  EXPECT_EQ(error_of([&] { keelson::write_mat_file(p, f, MatVersion::V73); }),
            p + ": '2x' is not a MATLAB variable name (a letter, then letters, digits or _, at "
                "most 63)");
  f.variables = {{"s", MatValue::structure({{"bad field", MatValue::string("x")}})}};
  EXPECT_NE(error_of([&] {
              keelson::write_mat_file(p, f, MatVersion::V6);
            }).find("'bad field' is not a MATLAB field name"),
            std::string::npos);
  std::ifstream in(p);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "previous");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

// The safe-output writer's refusals hold for .mat files too: a folder is not replaced.
TEST_F(MatFileTest, AFolderIsNotReplaced) {
  fs::create_directories(dir_ / "out.mat");
  EXPECT_NE(error_of([&] { keelson::write_mat_file(path("out.mat"), sample(), MatVersion::V7); }),
            "(no InputError)");
  EXPECT_TRUE(fs::is_directory(dir_ / "out.mat"));
}

}  // namespace
