// keelson/lti/lti_mat.hpp: LTI models in .mat files. Oracles: the numbers Octave 7.3 printed for
// the files it wrote (tests/lti/mat/golden_octave.txt, by make_golden.m) and for the files keelson
// wrote (octave_reads_keelson.txt, by make_keelson_files.sh); round trips bit for bit in every
// version; the closed-form frequency response of a transfer function read from Octave's tfdata.
// Cost: a dozen small files, well under a second.
#include "keelson/lti/lti_mat.hpp"

#include <unistd.h>

#include <cmath>
#include <complex>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "keelson/common/error.hpp"
#include "keelson/lti/lti.hpp"
#include "keelson/lti/lti_json.hpp"
#include "support/error_message.hpp"
#include "support/scratch_dir.hpp"

namespace fs = std::filesystem;
using keelson::MatFile;
using keelson::MatValue;
using keelson::MatVersion;
using keelson::lti::StateSpace;
using keelson::testing::input_error;

namespace {

const std::string kDir = KEELSON_SOURCE_DIR "/tests/lti/mat/";

bool same_bits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         (a.size() == 0 || std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0);
}

// What Octave printed: "NAME RxC v11 v21 ..." (column-major, %.17g) or "NAME word word ...".
struct Printed {
  std::map<std::string, Eigen::MatrixXd> matrices;
  std::map<std::string, std::vector<std::string>> words;
};

Printed read_printed(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  Printed p;
  for (std::string line; std::getline(in, line);) {
    std::istringstream s(line);
    std::string name, shape;
    s >> name >> shape;
    int rows = 0, cols = 0;
    char x = 0;
    std::istringstream dims(shape);
    if (dims >> rows >> x >> cols && x == 'x' && dims.eof()) {
      Eigen::MatrixXd m(rows, cols);
      for (Eigen::Index k = 0; k < m.size(); ++k) {
        std::string v;
        s >> v;
        m.data()[k] = std::strtod(v.c_str(), nullptr);  // %.17g reads back exactly
      }
      p.matrices[name] = m;
    } else {
      std::vector<std::string>& w = p.words[name];
      if (!shape.empty()) w.push_back(shape);
      for (std::string v; s >> v;) w.push_back(v);
    }
  }
  return p;
}

// The scratch folder of tests/support/scratch_dir.hpp, with the path of a file in it.
class LtiMatTest : public keelson::testing::ScratchDirTest {
 protected:
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const MatFile& f) const {
    keelson::write_mat_file(path(name), f, MatVersion::V6);
    return path(name);
  }
};

void expect_octave_ss(const StateSpace& sys, const Printed& p) {
  EXPECT_TRUE(same_bits(sys.A, p.matrices.at("A")));
  EXPECT_TRUE(same_bits(sys.B, p.matrices.at("B")));
  EXPECT_TRUE(same_bits(sys.C, p.matrices.at("C")));
  EXPECT_TRUE(same_bits(sys.D, p.matrices.at("D")));
  EXPECT_EQ(sys.Ts, p.matrices.at("Ts")(0, 0));
}

// Octave's save -v7 and -v6 of the struct sys, read as every command reads a model.
TEST_F(LtiMatTest, ReadsOctavesStateSpaceInBothVersions) {
  const Printed p = read_printed(kDir + "golden_octave.txt");
  for (const char* file : {"golden_ss_v7.mat", "golden_ss_v6.mat"}) {
    SCOPED_TRACE(file);
    const StateSpace sys = keelson::lti::load_lti_file(kDir + file);
    expect_octave_ss(sys, p);
    EXPECT_EQ(sys.states, p.words.at("StateName"));
    EXPECT_EQ(sys.inputs, p.words.at("InputName"));
    EXPECT_EQ(sys.outputs, p.words.at("OutputName"));
  }
}

// `save P.mat A B C D Ts`: the file's own variables, default names.
TEST_F(LtiMatTest, ReadsBareVariables) {
  const StateSpace sys = keelson::lti::load_lti_file(kDir + "golden_abcd_v7.mat");
  expect_octave_ss(sys, read_printed(kDir + "golden_octave.txt"));
  EXPECT_EQ(sys.states, (std::vector<std::string>{"x1", "x2"}));
  EXPECT_EQ(sys.inputs, (std::vector<std::string>{"u1"}));
}

// tfdata's cells: the coefficients exactly, and the realisation's response equals the closed form
// H1(z) = (0.5 z + 0.1)/(z - 0.9), H2(z) = 1/(z^2 - 1.2 z + 0.36) at z = exp(j w Ts).
TEST_F(LtiMatTest, ReadsOctavesTransferFunctions) {
  const Printed p = read_printed(kDir + "golden_octave.txt");
  const MatFile f = keelson::read_mat_file(kDir + "golden_tf_v7.mat");
  const keelson::lti::TransferMatrix tm = keelson::lti::transfer_matrix_from_mat(f);
  ASSERT_EQ(tm.num_outputs(), 2);
  ASSERT_EQ(tm.num_inputs(), 1);
  EXPECT_TRUE(same_bits(tm.g[0][0].num.transpose(), p.matrices.at("num{1}")));
  EXPECT_TRUE(same_bits(tm.g[1][0].num.transpose(), p.matrices.at("num{2}")));
  EXPECT_TRUE(same_bits(tm.g[0][0].den.transpose(), p.matrices.at("den{1}")));
  EXPECT_TRUE(same_bits(tm.g[1][0].den.transpose(), p.matrices.at("den{2}")));
  EXPECT_EQ(tm.Ts, p.matrices.at("tf.Ts")(0, 0));
  const StateSpace sys = keelson::lti::load_lti_file(kDir + "golden_tf_v7.mat");
  EXPECT_EQ(sys.Ts, 0.1);
  const double w = 3.0;
  const std::complex<double> z = std::exp(std::complex<double>(0.0, w * 0.1));
  const Eigen::MatrixXcd G = keelson::lti::freqresp(sys, w);
  EXPECT_LT(std::abs(G(0, 0) - (0.5 * z + 0.1) / (z - 0.9)), 1e-13);
  EXPECT_LT(std::abs(G(1, 0) - 1.0 / (z * z - 1.2 * z + 0.36)), 1e-13);
}

// Files keelson wrote (make_keelson_files.sh: linearize of the REMUS 100 diving subsystem, v7.3
// and v6; the lqr gain of that plant, v7), as Octave read them: the numbers it printed are what
// keelson reads back.
TEST_F(LtiMatTest, OctaveReadsWhatKeelsonWrote) {
  const Printed p = read_printed(kDir + "octave_reads_keelson.txt");
  for (const std::string version : {"v73", "v6"}) {
    SCOPED_TRACE(version);
    const StateSpace sys = keelson::lti::load_lti_file(kDir + "keelson_diving_" + version + ".mat");
    EXPECT_TRUE(same_bits(sys.A, p.matrices.at(version + ".A")));
    EXPECT_TRUE(same_bits(sys.B, p.matrices.at(version + ".B")));
    EXPECT_TRUE(same_bits(sys.C, p.matrices.at(version + ".C")));
    EXPECT_TRUE(same_bits(sys.D, p.matrices.at(version + ".D")));
    EXPECT_EQ(sys.Ts, p.matrices.at(version + ".Ts")(0, 0));
    if (version == "v73") continue;  // Octave 7.3 reads no cell from a v7.3 file (read_keelson.m)
    EXPECT_EQ(sys.states, p.words.at(version + ".StateName"));
    EXPECT_EQ(sys.inputs, p.words.at(version + ".InputName"));
    EXPECT_EQ(sys.outputs, p.words.at(version + ".OutputName"));
  }
  const MatFile k = keelson::read_mat_file(kDir + "keelson_K_v7.mat");
  EXPECT_TRUE(same_bits(keelson::mat_matrix(k.variable("K"), "K"), p.matrices.at("K")));
  const StateSpace gain = keelson::lti::load_lti_file(kDir + "keelson_K_v7.mat");
  EXPECT_TRUE(same_bits(gain.D, -p.matrices.at("K")));
  EXPECT_EQ(gain.num_states(), 0);
}

// The layout MATLAB users get: the struct sys with ss's field names, in ss's order, names as
// column cells of char.
TEST_F(LtiMatTest, WritesTheLayoutOfSs) {
  StateSpace sys = keelson::lti::load_lti_file(kDir + "golden_ss_v7.mat");
  const MatValue v = keelson::lti::to_mat(sys);
  ASSERT_EQ(v.kind, MatValue::Kind::Struct);
  std::vector<std::string> fields;
  for (const auto& [name, value] : v.fields) fields.push_back(name);
  EXPECT_EQ(fields, (std::vector<std::string>{"A", "B", "C", "D", "Ts", "StateName", "InputName",
                                              "OutputName"}));
  EXPECT_EQ(v.find("StateName")->kind, MatValue::Kind::Cell);
  EXPECT_EQ(v.find("StateName")->cell_rows, 2);
  EXPECT_EQ(v.find("StateName")->cell_cols, 1);
}

class LtiMatRoundTrip : public LtiMatTest, public ::testing::WithParamInterface<MatVersion> {};

// Continuous with names, discrete, and a static gain (no states): bit for bit.
TEST_P(LtiMatRoundTrip, StateSpaceReadsBackBitForBit) {
  StateSpace c = keelson::lti::load_lti_file(kDir + "golden_ss_v7.mat");
  c.A(0, 1) = 0.1;
  StateSpace d = keelson::lti::c2d(c, 0.05, keelson::lti::Discretization::Zoh);
  StateSpace g = StateSpace::gain((Eigen::MatrixXd(2, 3) << 1, 2, 3, 4, 5, 1e-300).finished());
  int k = 0;
  for (const StateSpace& sys : {c, d, g}) {
    // A new name each: a file this process read is never replaced (file_identity.hpp).
    std::string name = "P";  // piece by piece: GCC 12 -O3 warns falsely on "P" + string (105329)
    name += std::to_string(k++);
    name += ".mat";
    const std::string file = path(name);
    keelson::lti::write_lti_file(file, sys, GetParam());
    const StateSpace back = keelson::lti::load_lti_file(file);
    EXPECT_TRUE(same_bits(back.A, sys.A));
    EXPECT_TRUE(same_bits(back.B, sys.B));
    EXPECT_TRUE(same_bits(back.C, sys.C));
    EXPECT_TRUE(same_bits(back.D, sys.D));
    EXPECT_EQ(back.Ts, sys.Ts);
    EXPECT_EQ(back.states, sys.states);
    EXPECT_EQ(back.inputs, sys.inputs);
    EXPECT_EQ(back.outputs, sys.outputs);
  }
}

TEST_P(LtiMatRoundTrip, TransferMatrixReadsBackBitForBit) {
  keelson::lti::TransferMatrix tm;
  tm.Ts = 0.2;
  tm.inputs = {"delta_r", "n"};
  tm.outputs = {"psi"};
  tm.g = {{{Eigen::Vector2d(0.1, 1.0 / 3.0), Eigen::Vector3d(1, -1.5, 0.56), 0.2},
           {Eigen::VectorXd::Constant(1, 2.0), Eigen::Vector2d(1, -0.5), 0.2}}};
  MatFile f;
  f.variables = {{"sys", keelson::lti::to_mat(tm)}};
  keelson::write_mat_file(path("G.mat"), f, GetParam());
  const keelson::lti::TransferMatrix back =
      keelson::lti::transfer_matrix_from_mat(keelson::read_mat_file(path("G.mat")));
  ASSERT_EQ(back.num_inputs(), 2);
  for (int j = 0; j < 2; ++j) {
    EXPECT_TRUE(same_bits(back.g[0][j].num, tm.g[0][j].num));
    EXPECT_TRUE(same_bits(back.g[0][j].den, tm.g[0][j].den));
  }
  EXPECT_EQ(back.Ts, 0.2);
  EXPECT_EQ(back.inputs, tm.inputs);
  EXPECT_EQ(back.outputs, tm.outputs);
}

INSTANTIATE_TEST_SUITE_P(Versions, LtiMatRoundTrip,
                         ::testing::Values(MatVersion::V73, MatVersion::V7, MatVersion::V6));

MatValue m(const Eigen::MatrixXd& x) {
  return MatValue::matrix(x);
}

// Every refusal names the file and the variable or field.
TEST_F(LtiMatTest, BadModelsAreRefusedByField) {
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(2, 2);
  const Eigen::MatrixXd b = Eigen::MatrixXd::Ones(2, 1), c = Eigen::MatrixXd::Ones(1, 2);
  int k = 0;
  std::string p;  // a new file each (a file this process read is never replaced)
  auto load = [&](const std::vector<keelson::MatField>& fields) {
    MatFile f;
    f.variables = {{"sys", MatValue::structure(fields)}};
    std::string name = "P";  // piece by piece, as above (GCC bug 105329)
    name += std::to_string(k++);
    name += ".mat";
    p = write(name, f);
    const std::string m = input_error([&] { keelson::lti::load_lti_file(p); });
    return m.rfind(p, 0) == 0 ? "P.mat" + m.substr(p.size()) : m;  // the path shown as P.mat
  };
  EXPECT_EQ(load({{"A", m(I)}, {"C", m(c)}}),
            "P.mat: sys: no B (a state space needs A, B and C; D defaults to zeros)");
  EXPECT_EQ(load({{"A", m(I)}, {"B", m(Eigen::MatrixXd::Ones(3, 1))}, {"C", m(c)}}),
            "P.mat: sys: B has 3 rows, A has 2 (B is 3x1)");
  EXPECT_EQ(load({{"A", MatValue::string("eye(2)")}, {"B", m(b)}, {"C", m(c)}}),
            "P.mat: sys.A must be a real matrix, is a char array");
  Eigen::MatrixXd nan = I;
  nan(1, 0) = std::nan("");
  EXPECT_EQ(load({{"A", m(nan)}, {"B", m(b)}, {"C", m(c)}}),
            "P.mat: sys.A: entry (2, 1) is not finite");
  EXPECT_EQ(load({{"A", m(I)}, {"B", m(b)}, {"C", m(c)}, {"StateName", MatValue::names({"u"})}}),
            "P.mat: sys.StateName has 1 names, expected 2");
  EXPECT_EQ(
      load({{"A", m(I)}, {"B", m(b)}, {"C", m(c)}, {"InputName", MatValue::cell(1, 1, {m(I)})}}),
      "P.mat: sys.InputName{1} is not a char row (a name)");
  EXPECT_EQ(load({{"A", m(I)}, {"B", m(b)}, {"C", m(c)}, {"Ts", m(-Eigen::MatrixXd::Ones(1, 1))}}),
            "P.mat: sys.Ts is -1 (discrete, sample time unspecified): give the sample time [s]");
  EXPECT_EQ(load({{"num", m(Eigen::MatrixXd::Ones(1, 2))}}),
            "P.mat: sys: no den (a transfer function needs num and den)");
  EXPECT_EQ(load({{"num", MatValue::cell(1, 2, {m(I.row(0)), m(I.row(0))})},
                  {"den", MatValue::cell(1, 1, {m(I.row(0))})}}),
            "P.mat: sys: num is a 1x2 cell and den 1x1; both must be outputs x inputs, not empty");
  // An omitted D is built as zeros only up to 2^24 entries (the fuzzer's 1.5 kB file asked for
  // 2 GB): B 1 x 4097 and C 4097 x 1 imply a 4097 x 4097 D.
  const Eigen::MatrixXd one = Eigen::MatrixXd::Ones(1, 1);
  EXPECT_EQ(load({{"A", m(one)},
                  {"B", m(Eigen::MatrixXd::Ones(1, 4097))},
                  {"C", m(Eigen::MatrixXd::Ones(4097, 1))}}),
            "P.mat: sys: D: 4097 x 4097 implied zero entries, more than the 16777216 keelson "
            "builds from a model file");
  MatFile none;
  none.variables = {{"x", m(I)}};
  const std::string q = write("Q.mat", none);
  EXPECT_EQ(input_error([&] { keelson::lti::load_lti_file(q); }),
            q + ": no model: expected a struct sys with A, B, C, D (or num, den), or the variables "
                "A, B, C, D (or num, den) themselves");
}

// A .mat file named otherwise is recognised by its header; a JSON file named .mat is refused.
TEST_F(LtiMatTest, RecognisedByHeaderAndByName) {
  fs::copy_file(kDir + "golden_ss_v6.mat", path("plant.json"));
  EXPECT_EQ(keelson::lti::load_lti_file(path("plant.json")).states,
            (std::vector<std::string>{"w", "theta"}));
  std::ofstream(path("P.mat")) << "{\"A\":[[1]],\"B\":[[1]],\"C\":[[1]]}";
  EXPECT_NE(input_error([&] {
              keelson::lti::load_lti_file(path("P.mat"));
            }).find("not a MATLAB .mat file"),
            std::string::npos);
}

// write_lti_file: JSON unless the name ends in .mat.
TEST_F(LtiMatTest, WritesJsonForOtherNames) {
  const StateSpace sys = keelson::lti::load_lti_file(kDir + "golden_ss_v7.mat");
  keelson::lti::write_lti_file(path("P.json"), sys);
  std::ifstream in(path("P.json"));
  EXPECT_EQ(in.get(), '{');
  EXPECT_TRUE(same_bits(keelson::lti::load_lti_file(path("P.json")).A, sys.A));
}

}  // namespace
