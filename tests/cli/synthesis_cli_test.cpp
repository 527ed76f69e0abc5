// The synthesis commands of the keelson executable: lqr, hinf, margins. Each runs the binary
// (KEELSON_CLI) and checks the JSON on stdout against closed forms / published values, and the
// exit codes and messages of bad input (2) and numerical failure (1).
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"

namespace {

using keelson::testing::CliResult;
using keelson::testing::run_cli;
using keelson::testing::run_json;
using nlohmann::json;
namespace fs = std::filesystem;

class SynthesisCli : public keelson::testing::ScratchDirTest {};

TEST_F(SynthesisCli, LqrScalarClosedForm) {
  // x' = x + 2u, Q = 3, R = 4: X = 3, K = 1.5, closed-loop pole -2 (riccati_test closed form).
  const std::string plant = write("p.json", R"({"A":[[1]],"B":[[2]],"C":[[1]],"D":[[0]]})");
  const std::string out = (dir_ / "k.json").string();
  const json j = run_json("lqr --plant " + plant + " --Q " + write("q.json", "3") + " --R " +
                          write("r.json", "[[4]]") + " --out " + out);
  EXPECT_NEAR(j["K"][0][0].get<double>(), 1.5, 1e-13);
  EXPECT_NEAR(j["X"][0][0].get<double>(), 3.0, 1e-13);
  EXPECT_NEAR(j["closed_loop_poles"][0][0].get<double>(), -2.0, 1e-13);
  std::ifstream in(out);
  const json k = json::parse(in);
  EXPECT_NEAR(k["D"][0][0].get<double>(), -1.5, 1e-13);
}

TEST_F(SynthesisCli, LqrFailuresHaveExitCodes) {
  const std::string plant =
      write("p.json", R"({"A":[[1,0],[0,-1]],"B":[[0],[1]],"C":[[1,0]],"D":[[0]]})");
  const CliResult bad = run_cli("lqr --plant " + plant + " --Q " + write("q.json", "[1,2,3]") +
                                " --R " + write("r.json", "1"));
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("expected a number, a list of 2 numbers"), std::string::npos) << bad.err;
  const CliResult num = run_cli("lqr --plant " + plant + " --Q " + write("q2.json", "1") + " --R " +
                                write("r2.json", "1"));
  EXPECT_EQ(num.exit_code, 1) << num.err;
  EXPECT_NE(num.err.find("not stabilisable: the mode at s = 1"), std::string::npos) << num.err;
  // Inline weights: the same as files, and malformed inline JSON is named.
  const CliResult inline_num = run_cli("lqr --plant " + plant + " --Q 1 --R 1");
  EXPECT_EQ(inline_num.exit_code, 1) << inline_num.err;
  const CliResult inline_bad = run_cli("lqr --plant " + plant + " --Q '[1,' --R 1");
  EXPECT_EQ(inline_bad.exit_code, 2) << inline_bad.err;
  EXPECT_NE(inline_bad.err.find("[1,: neither a file nor a JSON number/list"), std::string::npos)
      << inline_bad.err;
}

TEST_F(SynthesisCli, MarginsOfThirdOrderLoop) {
  // L = 2 / (s (s+1)(s+2)): gain margin 6/k = 3 at w = sqrt(2).
  const json j = run_json("margins --loop " + write("l.json", R"({"num":[2],"den":[1,3,2,0]})"));
  EXPECT_NEAR(j["gain_margin"].get<double>(), 3.0, 1e-9);
  EXPECT_NEAR(j["phase_crossover_frequency"].get<double>(), std::sqrt(2.0), 1e-9);
  EXPECT_TRUE(j["closed_loop_stable"].get<bool>());
  EXPECT_GT(j["M_S"].get<double>(), 1.0);
  const CliResult text = run_cli("margins --loop " + (dir_ / "l.json").string());
  EXPECT_NE(text.out.find("gain margin 3 (9.54243 dB) at 1.41421 rad/s"), std::string::npos)
      << text.out;
}

TEST_F(SynthesisCli, MarginsOfFirstOrderLoopHaveNoPhaseCrossover) {
  // L = 2 / (s + 1): the phase stays above -90 deg, so the gain margin is infinite; |L| = 1 at
  // w = sqrt(3), where the phase is -60 deg: phase margin 120 deg.
  const CliResult r = run_cli("margins --loop " + write("l.json", R"({"num":[2],"den":[1,1]})"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("gain margin inf (the phase never crosses -180 deg)\n"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("phase margin 120 deg at 1.73205 rad/s"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("nan"), std::string::npos) << r.out;
}

TEST_F(SynthesisCli, HinfSkogestadPostlethwaiteExample) {
  const std::string g = write("g.json", R"({"num":[200],"den":[0.025,1.0025,10.1,1]})");
  const std::string ws = write("ws.json", R"({"num":[0.66666666666666663,10],"den":[1,0.001]})");
  const std::string out = (dir_ / "k.json").string();
  const json j = run_json("hinf --plant " + g + " --ws " + ws + " --wu " + write("wu.json", "1") +
                          " --out " + out);
  EXPECT_NEAR(j["gamma"].get<double>(), 1.37, 0.01);
  EXPECT_LE(j["norms"]["WS_S"].get<double>(), j["gamma"].get<double>() * (1 + 1e-9));
  EXPECT_EQ(j["controller"]["A"].size(), 4u);
  EXPECT_TRUE(fs::exists(out));
}

TEST_F(SynthesisCli, HinfNamesTheFailedAssumption) {
  const std::string g = write("g.json", R"({"num":[200],"den":[0.025,1.0025,10.1,1]})");
  const std::string ws0 = write("ws0.json", R"({"num":[0.6667,10],"den":[1,0]})");
  const CliResult r =
      run_cli("hinf --plant " + g + " --ws " + ws0 + " --wu " + write("wu.json", "1"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("W_S has a pole at s = 0: use a small A_S"), std::string::npos) << r.err;
}

}  // namespace
