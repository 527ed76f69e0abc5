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
#include <zlib.h>

#include "keelson/common/error.hpp"
#include "keelson/common/input_file.hpp"
#include "support/error_message.hpp"
#include "support/scratch_dir.hpp"

namespace fs = std::filesystem;
using keelson::MatFile;
using keelson::MatValue;
using keelson::MatVersion;
using keelson::testing::input_error;

namespace {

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
  EXPECT_EQ(input_error([] { keelson::mat_version_named("4", "--mat-version"); }),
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
  EXPECT_EQ(input_error([&] { keelson::read_mat_file(p); }),
            p + ": not a MATLAB .mat file (no 'MATLAB ... MAT-file' header; keelson reads files "
                "saved with -v6, -v7 or -v7.3)");
  EXPECT_NE(input_error([&] { keelson::read_mat_file(path("absent.mat")); }).find("cannot read"),
            std::string::npos);
}

// A v6 or v7 file cut short is refused at once (matio would read the missing bytes as zeros).
TEST_F(MatFileTest, ATruncatedFileNamesTheVariable) {
  MatFile f;
  f.variables = {{"big", MatValue::matrix(Eigen::MatrixXd::Ones(50, 50))}};
  keelson::write_mat_file(path("f.mat"), f, MatVersion::V6);
  std::string bytes = keelson::read_input_file(path("f.mat"), 1 << 20);
  bytes.resize(bytes.size() / 2);
  EXPECT_EQ(input_error([&] { keelson::parse_mat_bytes(bytes, "cut.mat"); }),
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
        input_error([&] { keelson::parse_mat_bytes(bytes.substr(0, cut), "cut.mat"); });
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
  EXPECT_EQ(input_error([&] { keelson::mat_matrix(back.variable("x"), "x"); }),
            "huge.mat: x declares 2147483647x2147483647 elements, more than the 16777216 keelson "
            "reads in one variable");
}

// The uncompressed v6 bytes of x = ones(2, 3), y = 1 with x's dimensions patched to rows x cols.
// Layout (MAT-File Format, "miMATRIX Format"): the 128-byte header, x's miMATRIX tag (8 bytes),
// its array flags (16), its dimensions tag (8), then the two int32 at bytes 160 and 164.
std::string patched_v6(const std::string& written, std::int32_t rows, std::int32_t cols) {
  std::string bytes = written;
  std::memcpy(&bytes[160], &rows, 4);
  std::memcpy(&bytes[164], &cols, 4);
  return bytes;
}

// The same in a v7 file: x's miCOMPRESSED element (right after the header) inflated, patched at
// the same offsets less the 128 of the header, and deflated again.
std::string patched_v7(const std::string& written, std::int32_t rows, std::int32_t cols) {
  std::uint32_t size = 0;
  std::memcpy(&size, &written[132], 4);
  std::string plain(4096, '\0');
  uLongf plain_size = plain.size();
  EXPECT_EQ(uncompress(reinterpret_cast<Bytef*>(plain.data()), &plain_size,
                       reinterpret_cast<const Bytef*>(&written[136]), size),
            Z_OK);
  plain.resize(plain_size);
  std::memcpy(&plain[32], &rows, 4);
  std::memcpy(&plain[36], &cols, 4);
  std::string packed(compressBound(plain.size()), '\0');
  uLongf packed_size = packed.size();
  EXPECT_EQ(compress(reinterpret_cast<Bytef*>(packed.data()), &packed_size,
                     reinterpret_cast<const Bytef*>(plain.data()), plain.size()),
            Z_OK);
  packed.resize(packed_size);
  const auto packed_bytes = static_cast<std::uint32_t>(packed.size());
  std::string tag = written.substr(128, 8);
  std::memcpy(&tag[4], &packed_bytes, 4);
  return written.substr(0, 128) + tag + packed + written.substr(136 + size);
}

// Dimensions patched larger than the data stored (2x3 to 3x3 and 2x300, six doubles kept), in a
// plain and in a compressed file: the variable is refused as damaged, never read past its data
// (matio alone would return the next variable's bytes, or zeros, as its elements). The patch back
// to 2x3 reads as written, so the check is what refuses.
TEST_F(MatFileTest, DimensionsBeyondTheDataAreRefused) {
  MatFile f;
  f.variables = {{"x", MatValue::matrix(Eigen::MatrixXd::Ones(2, 3))},
                 {"y", MatValue::matrix(Eigen::MatrixXd::Ones(1, 1))}};
  for (const MatVersion version : {MatVersion::V6, MatVersion::V7}) {
    const std::string p = path(version == MatVersion::V6 ? "v6.mat" : "v7.mat");
    keelson::write_mat_file(p, f, version);
    const std::string written = keelson::read_input_file(p, 1 << 20);
    const auto patched = version == MatVersion::V6 ? patched_v6 : patched_v7;
    EXPECT_EQ(keelson::mat_matrix(
                  keelson::parse_mat_bytes(patched(written, 2, 3), "same.mat").variable("x"), "x"),
              Eigen::MatrixXd::Ones(2, 3));
    for (const auto& [rows, cols] : {std::pair{3, 3}, std::pair{2, 300}}) {
      const MatFile back = keelson::parse_mat_bytes(patched(written, rows, cols), "patched.mat");
      EXPECT_EQ(input_error([&] { keelson::mat_matrix(back.variable("x"), "x"); }),
                "patched.mat: x: its data holds 48 bytes, its " + std::to_string(rows) + "x" +
                    std::to_string(cols) + " dimensions need " + std::to_string(8 * rows * cols) +
                    " (a damaged file)");
      EXPECT_EQ(keelson::mat_scalar(back.variable("y"), "y"), 1.0);  // still found where it is
    }
  }
}

// The same inside a cell, in Octave's file: the element's place is named.
TEST_F(MatFileTest, DimensionsBeyondTheDataInACellAreNamed) {
  MatFile f;
  f.variables = {
      {"c", MatValue::cell(
                1, 2, {MatValue::string("ab"), MatValue::matrix(Eigen::MatrixXd::Ones(2, 2))})}};
  keelson::write_mat_file(path("c.mat"), f, MatVersion::V6);
  std::string bytes = keelson::read_input_file(path("c.mat"), 1 << 20);
  // {2}'s dimensions: the only int32 pair 2, 2 after a dimensions tag (miINT32, 8 bytes).
  const std::int32_t dims_2x2[4] = {5, 8, 2, 2};
  const std::size_t at = bytes.find(std::string(reinterpret_cast<const char*>(dims_2x2), 16));
  ASSERT_NE(at, std::string::npos);
  const std::int32_t rows = 5;
  std::memcpy(&bytes[at + 8], &rows, 4);
  const MatFile back = keelson::parse_mat_bytes(bytes, "cell.mat");
  EXPECT_EQ(input_error([&] { keelson::mat_names(back.variable("c"), "c"); }),
            "cell.mat: c{2}: its data holds 32 bytes, its 5x2 dimensions need 80 (a damaged "
            "file)");
  // A layout keelson cannot follow refuses the file, as the fuzzer's fourth finding (a dimensions
  // element of 1 byte, then an array matio went on to read its own way): {2}'s dimensions tag.
  std::string malformed = bytes;
  malformed[at + 4] = 1;
  EXPECT_EQ(input_error([&] { keelson::parse_mat_bytes(malformed, "cell.mat"); }),
            "cell.mat: c{2}: its dimensions are malformed (a damaged file)");
  // A cell declaring 2^31 - 1 elements refuses the file: matio would allocate their list.
  const std::int32_t huge = 0x7fffffff;
  std::memcpy(&bytes[164], &huge, 4);
  EXPECT_EQ(input_error([&] { keelson::parse_mat_bytes(bytes, "cell.mat"); }),
            "cell.mat: c declares 1x2147483647 elements, more than the 16777216 keelson reads in "
            "one variable");
  // The fuzzer's second finding: a struct whose first dimension is negative (matio takes it as
  // unsigned and asked for 2^61 bytes).
  const std::string crash = keelson::read_input_file(
      KEELSON_SOURCE_DIR "/tests/common/mat/fuzz-negative-dimension.mat", 1 << 20);
  EXPECT_EQ(input_error([&] { keelson::parse_mat_bytes(crash, "fuzz.mat"); }),
            "fuzz.mat: sys: dimension 1 is -16777215 (a damaged file)");
  // The third: a struct's field names declaring 4 GB inside a 1.4 kB array (matio's malloc).
  EXPECT_EQ(
      input_error([&] {
        keelson::parse_mat_bytes(
            keelson::read_input_file(
                KEELSON_SOURCE_DIR "/tests/common/mat/fuzz-field-names-past-the-end.mat", 1 << 20),
            "fuzz.mat");
      }),
      "fuzz.mat: sys: an element inside it runs past its end (a damaged file)");
  // The fifth: a variable named "\0ys" (matio's name: "") whose field C declares 2 x 1023410178
  // elements (and B more than its data). It is refused under matio's name, so matio never reads
  // it (it asked for 16 GB); the first damage found is named.
  const MatFile nul = keelson::parse_mat_bytes(
      keelson::read_input_file(KEELSON_SOURCE_DIR "/tests/common/mat/fuzz-name-with-a-nul.mat",
                               1 << 20),
      "fuzz.mat");
  ASSERT_EQ(nul.variables.size(), 1u);
  EXPECT_EQ(nul.variables[0].first, "");
  EXPECT_EQ(input_error([&] { keelson::mat_matrix(nul.variables[0].second, "sys"); }),
            "fuzz.mat: .B: its data holds 16 bytes, its 2x2048 dimensions need 32768 (a damaged "
            "file)");
}

// Octave's hostile file: each refusal names the variable; what converts, converts.
TEST_F(MatFileTest, OctavesHostileVariablesAreNamed) {
  const MatFile f =
      keelson::read_mat_file(KEELSON_SOURCE_DIR "/tests/lti/mat/golden_hostile_v7.mat");
  const std::string src = KEELSON_SOURCE_DIR "/tests/lti/mat/golden_hostile_v7.mat: ";
  auto refusal = [&](const std::string& name) {
    return input_error([&] { keelson::mat_matrix(f.variable(name), src + name); });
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
  EXPECT_EQ(input_error([&] { keelson::mat_matrix(f.variable("cm"), "x"); }), refusal("cm"));
  EXPECT_EQ(input_error([&] { f.variable("nothing"); }),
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
  EXPECT_EQ(input_error([&] { keelson::write_mat_file(p, f, MatVersion::V73); }),
            p + ": '2x' is not a MATLAB variable name (a letter, then letters, digits or _, at "
                "most 63)");
  f.variables = {{"s", MatValue::structure({{"bad field", MatValue::string("x")}})}};
  EXPECT_NE(input_error([&] {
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
  EXPECT_NE(
      input_error([&] { keelson::write_mat_file(path("out.mat"), sample(), MatVersion::V7); }),
      "(no InputError)");
  EXPECT_TRUE(fs::is_directory(dir_ / "out.mat"));
}

}  // namespace

// Cells nested `depth` levels around one number.
MatValue nested(int depth) {
  MatValue v = MatValue::matrix(Eigen::MatrixXd::Ones(1, 1));
  for (int k = 0; k < depth; ++k) v = MatValue::cell(1, 1, {v});
  return v;
}

// Nesting is judged before matio reads a variable, which it does recursively: 9 levels make the
// variable unreadable (the others are read), 64 refuse the file, plain or compressed.
TEST_F(MatFileTest, DeepNestingIsRefusedBeforeMatioReadsIt) {
  for (const MatVersion version : {MatVersion::V6, MatVersion::V7}) {
    const std::string v = version == MatVersion::V6 ? "6" : "7";
    MatFile f;
    f.variables = {{"ok", nested(8)}, {"deep", nested(9)}};
    keelson::write_mat_file(path("n" + v + ".mat"), f, version);
    const MatFile back = keelson::read_mat_file(path("n" + v + ".mat"));
    EXPECT_EQ(back.variable("ok").kind, MatValue::Kind::Cell);
    EXPECT_EQ(
        input_error([&] { keelson::mat_names(back.variable("deep"), "deep"); }),
        path("n" + v + ".mat") + ": deep{1}{1}{1}{1}{1}{1}{1}{1}{1}: nested deeper than 8 levels");
    f.variables = {{"ok", nested(1)}, {"abyss", nested(64)}};
    keelson::write_mat_file(path("a" + v + ".mat"), f, version);
    std::string where = path("a" + v + ".mat") + ": abyss";
    for (int k = 0; k < 64; ++k) where += "{1}";
    EXPECT_EQ(input_error([&] { keelson::read_mat_file(path("a" + v + ".mat")); }),
              where + ": nested deeper than 64 levels, beyond what keelson reads in a .mat file");
  }
}

// A compressed variable is inflated at most 2^28 bytes, and must inflate to its end: matio lists
// a file by inflating each variable's headers and allocates from them, so either refuses the
// file. 2^28 + 8 zero bytes behind a v7 variable's tag (zlib packs them into about 1 MB), then
// the fuzzer's finding: a stream damaged after its first bytes (matio asked for 1.4 TB).
TEST_F(MatFileTest, ACompressedVariableIsInflatedOnlySoFarAndToItsEnd) {
  MatFile f;
  f.variables = {{"x", MatValue::matrix(Eigen::MatrixXd::Ones(2, 3))}};
  keelson::write_mat_file(path("f.mat"), f, MatVersion::V7);
  const std::string written = keelson::read_input_file(path("f.mat"), 1 << 20);
  std::uint32_t size = 0;
  std::memcpy(&size, &written[132], 4);
  std::string big(std::size_t{1} << 28, '\0');
  const std::uint32_t matrix_type = 14, claimed = (std::uint32_t{1} << 28) - 8;
  std::memcpy(&big[0], &matrix_type, 4);
  std::memcpy(&big[4], &claimed, 4);
  big += std::string(8, '\0');
  std::string packed(compressBound(big.size()), '\0');
  uLongf packed_size = packed.size();
  ASSERT_EQ(compress2(reinterpret_cast<Bytef*>(packed.data()), &packed_size,
                      reinterpret_cast<const Bytef*>(big.data()), big.size(), 1),
            Z_OK);
  packed.resize(packed_size);
  const std::uint32_t compressed_type = 15, packed_bytes = static_cast<std::uint32_t>(packed_size);
  std::string tag(8, '\0');
  std::memcpy(&tag[0], &compressed_type, 4);
  std::memcpy(&tag[4], &packed_bytes, 4);
  EXPECT_EQ(input_error([&] { keelson::parse_mat_bytes(written + tag + packed, "bomb.mat"); }),
            "bomb.mat: the variable at byte " + std::to_string(written.size()) +
                " inflates to more than 268435456 bytes, more than keelson reads in one variable");
  // x's stream with its last bytes (the adler32 checksum) overwritten.
  std::string damaged = written;
  for (std::size_t k = 136 + size - 4; k < 136 + size; ++k) damaged[k] = '\x55';
  const std::string m = input_error([&] { keelson::parse_mat_bytes(damaged, "damaged.mat"); });
  EXPECT_EQ(
      m.rfind("damaged.mat: the variable at byte 128: its compressed data is damaged (zlib: ", 0),
      0u)
      << m;
  const std::string crash = keelson::read_input_file(
      KEELSON_SOURCE_DIR "/tests/common/mat/fuzz-damaged-stream.mat", 1 << 20);
  EXPECT_EQ(input_error([&] { keelson::parse_mat_bytes(crash, "fuzz.mat"); }),
            "fuzz.mat: the variable at byte 211: its compressed data is damaged (zlib: invalid "
            "distance too far back)");
}
