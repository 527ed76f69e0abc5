// keelson scale: a vehicle and a track CSV Froude-scaled through the command line. Oracles: the
// factors of each column's dimension by hand (lambda 45.7: sqrt 6.760177512462228); the scaled
// vehicle is a vehicle file the other commands read, its assumptions at its head; bad input
// exits 2 naming the field.
#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"

namespace {

namespace fs = std::filesystem;
using keelson::testing::CliResult;
using keelson::testing::run_cli;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class ScaleCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("keelson-scale-cli-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(ScaleCli, TheKvlcc2ModelBecomesTheShip) {
  const std::string ship = (dir_ / "ship.yaml").string();
  CliResult r = run_cli("scale kvlcc2-mmg --lambda 45.7 --rho 1025 --out " + ship + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string text = slurp(ship);
  EXPECT_EQ(text.rfind("# Froude-scaled by keelson scale: length ratio k = 45.7", 0), 0u) << text;
  EXPECT_NE(text.find("# no Reynolds correction"), std::string::npos);
  r = run_cli("show " + ship);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("L: 319.9"), std::string::npos) << r.out;  // 7 m x 45.7; published 320 m
  EXPECT_NE(r.out.find("rho: 1025"), std::string::npos);
  // And back: the model's ship data again.
  const std::string back = (dir_ / "back.yaml").string();
  r = run_cli("scale " + ship + " --lambda 45.7 --to model --rho 1000 --out " + back);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(run_cli("show " + back).out.find("ship: {L: 7"), std::string::npos);  // to 1e-15
}

// t, u x sqrt(45.7); r, n / sqrt(45.7); x x 45.7; psi, delta unchanged; Y (N) x 45.7^3
// (densities equal).
TEST_F(ScaleCli, ATrackScalesEachColumnByItsUnit) {
  std::ofstream(dir_ / "run.csv") << "t,u,r,x,psi,cmd_delta,cmd_n,Y\n0,1,0.1,2,0.5,0.2,10,3\n"
                                     "1,1.5,0.2,4,0.6,-0.2,11,4\n";
  const std::string out = (dir_ / "ship.csv").string();
  const CliResult r = run_cli("scale " + (dir_ / "run.csv").string() +
                              " --lambda 45.7 --unit cmd_delta=deg,cmd_n=rps --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(out);
  std::string line;
  for (int i = 0; i < 3; ++i) {
    std::getline(in, line);
    EXPECT_EQ(line.rfind("# ", 0), 0u) << line;
  }
  std::getline(in, line);
  EXPECT_EQ(line, "t,u,r,x,psi,cmd_delta,cmd_n,Y");
  std::getline(in, line);
  std::getline(in, line);
  std::vector<double> v;
  std::stringstream s(line);
  for (std::string cell; std::getline(s, cell, ',');) v.push_back(std::stod(cell));
  const double sq = 6.760177512462228;  // sqrt(45.7)
  const std::vector<double> expected = {sq,   1.5 * sq, 0.2 / sq,     4 * 45.7, 0.6,
                                        -0.2, 11 / sq,  4 * 95443.993};  // 45.7^3 = 95443.993
  ASSERT_EQ(v.size(), expected.size());
  for (size_t j = 0; j < v.size(); ++j) EXPECT_NEAR(v[j], expected[j], 1e-12 * (1 + expected[j]));
}

// The README's example: a real `keelson simulate` track (kvlcc2-mmg's rudder has an actuator
// state column, delta, in rad as every angle keelson writes) scaled and measured again: its
// advance is the model's x 45.7 (lengths x k).
TEST_F(ScaleCli, TheReadmeTrackExampleScalesASimulateOutput) {
  const std::string turn = (dir_ / "turn.csv").string(), ship = (dir_ / "ship.csv").string();
  CliResult r = run_cli(
      "simulate kvlcc2-mmg --state u=1.179 --input n=11.8516 --rudder-input delta --manoeuvre "
      "turn --rudder-deg 35 --rudder-rate 2.32 --t-final 40 --out " +
      turn);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_cli("scale " + turn + " --lambda 45.7 --unit delta=rad,cmd_delta=rad,cmd_n=rps --out " +
              ship);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const CliResult a = run_cli("metrics " + turn + " --manoeuvre turn --rudder cmd_delta --json");
  const CliResult b =
      run_cli("metrics " + ship + " --skip-lines 3 --manoeuvre turn --rudder cmd_delta --json");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const double advance = nlohmann::json::parse(a.out)["advance_m"].get<double>();
  EXPECT_GT(advance, 20.0);  // m, the model's 40 s of a 35 deg turn
  EXPECT_NEAR(nlohmann::json::parse(b.out)["advance_m"].get<double>(), 45.7 * advance,
              1e-9 * 45.7 * advance);
}

TEST_F(ScaleCli, BadInputExitsTwoNamingIt) {
  std::ofstream(dir_ / "run.csv") << "t,foo\n0,1\n1,2\n";
  const std::string csv = (dir_ / "run.csv").string(), out = (dir_ / "o.csv").string();
  CliResult r = run_cli("scale " + csv + " --lambda=-2 --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--lambda: the scale ratio must be positive"), std::string::npos) << r.err;
  r = run_cli("scale " + csv + " --lambda 45.7 --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("column 'foo' has no known unit: give it as --unit foo=UNIT"),
            std::string::npos)
      << r.err;
  r = run_cli("scale " + csv + " --lambda 45.7 --unit foo=furlong --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--unit foo: unknown unit 'furlong'"), std::string::npos) << r.err;
  r = run_cli("scale " + csv + " --lambda 45.7 --unit foo=V --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("column 'foo' (V): a voltage has no Froude scale"), std::string::npos)
      << r.err;
  // Every given value is checked, whatever the other options (item by item, each exit 2).
  const std::vector<std::pair<std::string, std::string>> refused = {
      {csv + " --lambda 45.7 --unit foo=1 --rho=-5 --rho-from 1000",
       "--rho: the water density must be a positive number [kg/m^3] (got -5)"},
      {csv + " --lambda 45.7 --unit foo=1 --rho=-5", "--rho: the water density must be"},
      {csv + " --lambda 45.7 --unit foo=1 --rho 1025",
       "--rho and --rho-from: give both for a track"},
      {"kvlcc2-mmg --lambda 45.7 --rho-from=-1", "--rho-from: the water density must be"},
      {"kvlcc2-mmg --lambda 45.7 --rho-from 1000", "--unit, --rho-from and --skip-lines are for"},
      {"kvlcc2-mmg --lambda 45.7 --skip-lines 0", "--unit, --rho-from and --skip-lines are for"},
      {"kvlcc2-mmg --lambda 45.7 --unit u=m/s", "--unit, --rho-from and --skip-lines are for"},
      {csv + " --lambda 45.7 --skip-lines=-1", "--skip-lines: expected a count >= 0, got -1"},
      {csv + " --lambda 45.7 --unit foo=1,bar=m", "--unit bar: no such column in"},
      {csv + " --lambda 45.7 --unit foo=1,bar", "--unit: expected COLUMN=UNIT, got 'bar'"},
      {(dir_ / "run.txt").string() + " --lambda 45.7",
       "expected a vehicle (a built-in name, .yaml or .yml) or a track .csv, got a '.txt' file"},
  };
  for (const auto& [args, message] : refused) {
    r = run_cli("scale " + args + " --out " + out);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << ": " << r.err;
  }
  // The header is read as the data reader reads it: a UTF-8 byte-order mark dropped, blanks
  // around the names removed (one header reader for scale, metrics and simulate --inputs).
  std::ofstream(dir_ / "bom.csv") << "\xEF\xBB\xBFt, u\n0,1\n1,2\n";
  r = run_cli("scale " + (dir_ / "bom.csv").string() + " --lambda 4 --out " + out);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(slurp(out).find("\nt,u\n0,2\n2,4\n"), std::string::npos) << slurp(out);
  fs::remove(out);
  // An upper-case extension is a track too.
  std::ofstream(dir_ / "RUN.CSV") << "t,u\n0,1\n1,2\n";
  r = run_cli("scale " + (dir_ / "RUN.CSV").string() + " --lambda 4 --out " + out);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  fs::remove(out);
  r = run_cli("scale kvlcc2-mmg --lambda 45.7 --to ship --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--to: expected full or model"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
