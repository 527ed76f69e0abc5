// .mat files through the keelson command (docs/matlab.md) and the quick looks at an LTI file
// (step, nyquist, bode --out F.csv). Oracles: the JSON form of the same model or gain (bit for bit,
// JSON numbers round-trip), the CSV of the same simulation, the closed forms of a first-order lag
// 1/(tau s + 1) (step 1 - exp(-t/tau); Nyquist circle |G - 1/2| = 1/2) and of the double
// integrator's LQR gain. Cost: three linearisations, two 2 s simulations and a dozen LTI
// commands, about 3 s.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"
#include "keelson/common/mat_file.hpp"

namespace {

using keelson::testing::CliResult;
using keelson::testing::run_cli;
using keelson::testing::run_json;
using nlohmann::json;

class MatCli : public keelson::testing::ScratchDirTest {
 protected:
  std::string p(const std::string& name) const { return (dir_ / name).string(); }
  // 1 / (2 s + 1), tau = 2 s.
  std::string lag() {
    return write("lag.json", R"({"A":[[-0.5]],"B":[[1]],"C":[[0.5]],"D":[[0]],"states":["x"],)"
                             R"("inputs":["delta"],"outputs":["y"]})");
  }
};

std::vector<std::vector<double>> csv_rows(const std::string& path, std::string& header) {
  std::ifstream in(path);
  std::getline(in, header);
  std::vector<std::vector<double>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<double> row;
    std::stringstream s(line);
    for (std::string item; std::getline(s, item, ',');)
      row.push_back(std::strtod(item.c_str(), nullptr));
    rows.push_back(row);
  }
  return rows;
}

// linearize --out P.mat (v7.3 and v6) carries exactly the model of --out P.json: every command
// that reads a model answers the same for all three.
TEST_F(MatCli, LinearizeWritesTheModelOfTheJson) {
  const std::string lin = "linearize remus100 --speed 1.5 --subsystem diving";
  ASSERT_EQ(run_cli(lin + " --out " + p("d.json")).exit_code, 0);
  const CliResult r = run_cli(lin + " --out " + p("d.mat"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(run_cli(lin + " --mat-version 6 --out " + p("d6.mat")).exit_code, 0);
  const json ref = run_json("bode " + p("d.json") + " --w 0.1,1,10");
  EXPECT_EQ(run_json("bode " + p("d.mat") + " --w 0.1,1,10"), ref);
  EXPECT_EQ(run_json("bode " + p("d6.mat") + " --w 0.1,1,10"), ref);
  // The names, as MATLAB's ss keeps them (the file's layout: docs/matlab.md).
  std::ifstream in(p("d.json"));
  const json model = json::parse(in);
  const keelson::MatFile f = keelson::read_mat_file(p("d.mat"));
  EXPECT_EQ(keelson::mat_names(f.variable("sys").field("StateName", "sys"), "StateName"),
            model["states"].get<std::vector<std::string>>());
  EXPECT_EQ(keelson::mat_names(f.variable("sys").field("InputName", "sys"), "InputName"),
            model["inputs"].get<std::vector<std::string>>());
}

// lqr reads the .mat plant and writes the gain as sys and K; K is the gain of the JSON answer.
TEST_F(MatCli, LqrReadsAndWritesMat) {
  ASSERT_EQ(
      run_cli("linearize remus100 --speed 1.5 --subsystem diving --out " + p("d.mat")).exit_code,
      0);
  const json j = run_json("lqr --plant " + p("d.mat") + " --Q 100,100,100,4 --R 10 --out " +
                          p("K.mat") + " --mat-version 7");
  const keelson::MatFile k = keelson::read_mat_file(p("K.mat"));
  const Eigen::MatrixXd K = keelson::mat_matrix(k.variable("K"), "K");
  ASSERT_EQ(K.cols(), static_cast<Eigen::Index>(j["K"][0].size()));
  for (Eigen::Index c = 0; c < K.cols(); ++c) EXPECT_EQ(K(0, c), j["K"][0][c].get<double>());
  EXPECT_EQ(keelson::mat_matrix(k.variable("sys").field("D", "sys"), "D"), -K);
  EXPECT_FALSE(j["margins"].is_null());  // one input: the loop margins, as design reports them
}

// --Q 1,10 is --Q [1,10]: the double integrator's gain [sqrt(q1), sqrt(q2 + 2 sqrt(q1))], R = 1.
TEST_F(MatCli, CommaListWeights) {
  const std::string plant =
      write("di.json", R"({"A":[[0,1],[0,0]],"B":[[0],[1]],"C":[[1,0]],"D":[[0]]})");
  const json comma = run_json("lqr --plant " + plant + " --Q 4,3 --R 1");
  const json brackets = run_json("lqr --plant " + plant + " --Q [4,3] --R 1");
  EXPECT_EQ(comma["K"], brackets["K"]);
  EXPECT_NEAR(comma["K"][0][0].get<double>(), 2.0, 1e-12);
  EXPECT_NEAR(comma["K"][0][1].get<double>(), std::sqrt(3.0 + 4.0), 1e-12);
}

// simulate --out run.mat: t and every column of the CSV of the same run, bit for bit.
TEST_F(MatCli, SimulateWritesEveryColumn) {
  const std::string sim = "simulate remus100 --state u=1.5 --input n=1500,delta_r=0.1 --t-final 2";
  ASSERT_EQ(run_cli(sim + " --out " + p("run.csv")).exit_code, 0);
  const CliResult r = run_cli(sim + " --out " + p("run.mat") + " --mat-version 6");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string header;
  const auto rows = csv_rows(p("run.csv"), header);
  const keelson::MatFile f = keelson::read_mat_file(p("run.mat"));
  std::stringstream names(header);
  size_t c = 0;
  for (std::string name; std::getline(names, name, ','); ++c) {
    SCOPED_TRACE(name);
    const Eigen::MatrixXd v = keelson::mat_matrix(f.variable(name), name);
    ASSERT_EQ(v.rows(), static_cast<Eigen::Index>(rows.size()));
    ASSERT_EQ(v.cols(), 1);
    for (size_t k = 0; k < rows.size(); ++k)
      EXPECT_EQ(v(static_cast<Eigen::Index>(k), 0), rows[k][c]);
  }
  EXPECT_EQ(f.variables.size(), c);
  EXPECT_EQ(f.variables[0].first, "t");
}

// Bad .mat input is exit 2 with the file and the field; a bad --mat-version is refused before the
// run and nothing is written.
TEST_F(MatCli, BadMatInputIsNamed) {
  const std::string text = write("bad.mat", "A = [1 2; 3 4]\n");
  CliResult r = run_cli("lqr --plant " + text + " --Q 1 --R 1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(text + ": not a MATLAB .mat file"), std::string::npos) << r.err;
  keelson::MatFile f;
  f.variables = {{"sys", keelson::MatValue::structure(
                             {{"A", keelson::MatValue::matrix(Eigen::MatrixXd::Identity(2, 2))},
                              {"B", keelson::MatValue::string("ones(2,1)")},
                              {"C", keelson::MatValue::matrix(Eigen::MatrixXd::Ones(1, 2))}})}};
  keelson::write_mat_file(p("P.mat"), f, keelson::MatVersion::V73);
  r = run_cli("step " + p("P.mat") + " --t-final 1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(p("P.mat") + ": sys.B must be a real matrix, is a char array"),
            std::string::npos)
      << r.err;
  r = run_cli("simulate remus100 --state u=1.5 --t-final 1 --out " + p("run.mat") +
              " --mat-version 4");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--mat-version: expected 7.3"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(p("run.mat")));
}

// step of 1/(2 s + 1): 1 - exp(-t/2), in the JSON and in the CSV.
TEST_F(MatCli, StepOfFirstOrderLag) {
  const json j = run_json("step " + lag() + " --t-final 4 --samples 9 --out " + p("s.csv"));
  ASSERT_EQ(j["t"].size(), 9u);
  std::string header;
  const auto rows = csv_rows(p("s.csv"), header);
  EXPECT_EQ(header, "t,y/delta");
  ASSERT_EQ(rows.size(), 9u);
  for (size_t k = 0; k < 9; ++k) {
    const double t = j["t"][k].get<double>();
    EXPECT_NEAR(t, 0.5 * static_cast<double>(k), 1e-15);
    EXPECT_NEAR(j["y"][0][0][k].get<double>(), 1.0 - std::exp(-t / 2.0), 1e-14);
    EXPECT_EQ(rows[k][1], j["y"][0][0][k].get<double>());
  }
  EXPECT_EQ(run_cli("step " + lag() + " --t-final 0").exit_code, 2);
}

// The Nyquist curve of 1/(2 s + 1): G(jw) = 1/(1 + 2jw), on the circle |G - 1/2| = 1/2.
TEST_F(MatCli, NyquistOfFirstOrderLagIsTheCircle) {
  const json j =
      run_json("nyquist " + lag() + " --w-min 0.01 --w-max 100 --points 41 --out " + p("n.csv"));
  ASSERT_EQ(j["w"].size(), 41u);
  for (size_t k = 0; k < 41; ++k) {
    const double w = j["w"][k].get<double>();
    const double re = j["real"][0][0][k].get<double>(), im = j["imag"][0][0][k].get<double>();
    EXPECT_NEAR(re, 1.0 / (1.0 + 4.0 * w * w), 1e-15);
    EXPECT_NEAR(im, -2.0 * w / (1.0 + 4.0 * w * w), 1e-15);
    EXPECT_NEAR((re - 0.5) * (re - 0.5) + im * im, 0.25, 1e-15);
  }
  std::string header;
  const auto rows = csv_rows(p("n.csv"), header);
  EXPECT_EQ(header, "w,real(y/delta),imag(y/delta)");
  EXPECT_EQ(rows.size(), 41u);
}

// bode --out F.csv: the magnitude 1/sqrt(1 + 4 w^2) and phase -atan(2 w) of each frequency.
TEST_F(MatCli, BodeWritesCsv) {
  ASSERT_EQ(run_cli("bode " + lag() + " --w 0.5,1,2 --out " + p("b.csv")).exit_code, 0);
  std::string header;
  const auto rows = csv_rows(p("b.csv"), header);
  EXPECT_EQ(header,
            "w,magnitude(y/delta),magnitude_db(y/delta),phase_deg(y/delta),real(y/delta),"
            "imag(y/delta)");
  ASSERT_EQ(rows.size(), 3u);
  for (const auto& row : rows) {
    const double w = row[0];
    EXPECT_NEAR(row[1], 1.0 / std::sqrt(1.0 + 4.0 * w * w), 1e-15);
    EXPECT_NEAR(row[2], 20.0 * std::log10(row[1]), 1e-12);
    EXPECT_NEAR(row[3], -std::atan(2.0 * w) * 180.0 / M_PI, 1e-12);
  }
}

}  // namespace
