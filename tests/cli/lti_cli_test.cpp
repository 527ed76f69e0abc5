// The LTI commands of the keelson executable: c2d, tf, ss, zeros, reduce, norm. Each runs the
// binary (KEELSON_CLI) and checks the JSON on stdout against closed forms, and the exit codes
// and messages of bad input (2) and numerical failure (1).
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

class LtiCli : public keelson::testing::ScratchDirTest {
 protected:
  // 3 / (s + 2): x' = -2 x + u, y = 3 x.
  std::string lag() {
    return write("lag.json", R"({"A":[[-2]],"B":[[1]],"C":[[3]],"D":[[0]],"Ts":0,"states":["r"],)"
                             R"("inputs":["delta_r"],"outputs":["r"]})");
  }
};

TEST_F(LtiCli, C2dZohOfFirstOrderLag) {
  const json j = run_json("c2d " + lag() + " --ts 0.1 --method zoh");
  EXPECT_NEAR(j["A"][0][0].get<double>(), std::exp(-0.2), 1e-15);
  EXPECT_NEAR(j["B"][0][0].get<double>(), (1 - std::exp(-0.2)) / 2, 1e-15);
  EXPECT_EQ(j["Ts"].get<double>(), 0.1);
  EXPECT_EQ(j["inputs"][0], "delta_r");
  // Tustin with prewarp (its closed form is checked in the library tests): runs, keeps names.
  const json t = run_json("c2d " + lag() + " --ts 0.1 --method tustin --prewarp 2");
  EXPECT_EQ(t["states"][0], "r");
}

TEST_F(LtiCli, TfAndSsRoundTrip) {
  const json g = run_json("tf " + lag());
  const json entry = g["tf"][0][0];
  ASSERT_EQ(entry["den"].size(), 2u);
  EXPECT_NEAR(entry["den"][1].get<double>(), 2.0, 1e-15);
  EXPECT_NEAR(entry["num"][1].get<double>(), 3.0, 1e-15);
  const std::string tf_file = write("g.json", g.dump());
  const json s = run_json("ss " + tf_file);
  EXPECT_NEAR(s["A"][0][0].get<double>(), -2.0, 1e-15);
  EXPECT_NEAR(s["B"][0][0].get<double>() * s["C"][0][0].get<double>(), 3.0, 1e-15);
  EXPECT_EQ(s["inputs"][0], "delta_r");
  // A plain TF object.
  const json s2 = run_json("ss " + write("tf.json", R"({"num":[1,3],"den":[1,3,2]})"));
  EXPECT_EQ(s2["A"].size(), 2u);
}

TEST_F(LtiCli, ZerosOfKnownPlant) {
  // (s + 3) / ((s + 1)(s + 2)): zero -3, poles -1, -2.
  const json j = run_json("zeros " + write("z.json", R"({"num":[1,3],"den":[1,3,2]})"));
  ASSERT_EQ(j["zeros"].size(), 1u);
  EXPECT_NEAR(j["zeros"][0][0].get<double>(), -3.0, 1e-12);
  EXPECT_NEAR(j["zeros"][0][1].get<double>(), 0.0, 1e-12);
  EXPECT_EQ(j["poles"].size(), 2u);
}

// (s + 1)/((s + 1)(s + 2)) in controllable canonical form: A = [[-3, -2], [1, 0]], B = e1,
// C = [1, 1]; the mode -1 is unobservable (C v = 0 for its eigenvector v = [-1, 1]). The
// Rosenbrock pencil loses rank at s = -1, so the given realisation has the invariant (output-
// decoupling) zero -1; its minimal realisation 1/(s + 2) has no zero and the pole -2 alone.
TEST_F(LtiCli, ZerosOfTheGivenAndOfTheMinimalRealisation) {
  const std::string p =
      write("cancel.json", R"({"A":[[-3,-2],[1,0]],"B":[[1],[0]],"C":[[1,1]],"D":[[0]]})");
  const json given = run_json("zeros " + p);
  EXPECT_EQ(given["realisation"], "given");
  ASSERT_EQ(given["zeros"].size(), 1u);
  EXPECT_NEAR(given["zeros"][0][0].get<double>(), -1.0, 1e-12);
  EXPECT_EQ(given["poles"].size(), 2u);
  const json minimal = run_json("zeros " + p + " --minimal");
  EXPECT_EQ(minimal["realisation"], "minimal");
  EXPECT_EQ(minimal["zeros"].size(), 0u);
  ASSERT_EQ(minimal["poles"].size(), 1u);
  EXPECT_NEAR(minimal["poles"][0][0].get<double>(), -2.0, 1e-12);
  const CliResult human = run_cli("zeros " + p);
  EXPECT_NE(human.out.find("invariant zeros of the given realisation"), std::string::npos)
      << human.out;
  const CliResult help = run_cli("zeros --help");
  EXPECT_NE(help.out.find("--minimal"), std::string::npos) << help.out;
}

// An identically zero system (B = 0, C = 0, or the TF 0/(s + 1)) crashed `zeros` (exit 139):
// its transfer function has no zero; the poles are those of A.
TEST_F(LtiCli, ZerosOfAnIdenticallyZeroSystem) {
  for (const char* model : {R"({"A":[[-1,1],[0,-2]],"B":[[0],[0]],"C":[[1,0]],"D":[[0]]})",
                            R"({"A":[[-1,1],[0,-2]],"B":[[0],[1]],"C":[[0,0]],"D":[[0]]})",
                            R"({"num":[0],"den":[1,1]})"}) {
    SCOPED_TRACE(model);
    for (const char* flag : {"", " --minimal"}) {
      const json j = run_json("zeros " + write("zero.json", model) + flag);
      EXPECT_EQ(j["zeros"].size(), 0u);
      if (std::string(flag).empty()) {
        EXPECT_GE(j["poles"].size(), 1u);
      } else {
        EXPECT_EQ(j["poles"].size(), 0u);  // nothing is minimal
      }
    }
  }
}

// 1/(1e-10 s^2 + s + 1) (issue #27): `ss` returned 0 states and D = 0. Two states, and the
// norms of the closed forms of tests/lti/scaling_test.cpp: H-infinity 1 at w = 0
// (real poles, |G| decreasing), H2^2 = b^2/(2 a1 a2) = 1/2 of 1e10/(s^2 + 1e10 s + 1e10).
TEST_F(LtiCli, SsAndNormOfABadlyScaledLag) {
  const std::string p = write("lag2.json", R"({"num":[1],"den":[1e-10,1,1]})");
  const json s = run_json("ss " + p);
  EXPECT_EQ(s["A"].size(), 2u);
  EXPECT_EQ(s["D"][0][0].get<double>(), 0.0);
  // The same entry beside 1/(s+1) in a transfer matrix still loses a state (2 for 3): the known
  // limitation of docs/lti.md, LtiScaling.DISABLED_TransferMatrixEntriesKeepTheirStates.
  const json n = run_json("norm " + p);
  EXPECT_NEAR(n["hinf"].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(n["h2"].get<double>(), std::sqrt(0.5), 1e-9);
}

TEST_F(LtiCli, ReduceReportsHankelSingularValuesAndBound) {
  // Two decoupled channels 1/(s+1) and 0.1/(s+10) with y = x: diagonal gramians
  // Wc = b^2/(2a), Wo = 1/(2a), so the HSVs are sqrt(Wc Wo) = b/(2a) = 0.5 and 0.005.
  const std::string p =
      write("p.json",
            R"({"A":[[-1,0],[0,-10]],"B":[[1,0],[0,0.1]],"C":[[1,0],[0,1]],"D":[[0,0],[0,0]]})");
  const json j = run_json("reduce " + p + " --order 1");
  ASSERT_EQ(j["hankel_singular_values"].size(), 2u);
  EXPECT_NEAR(j["hankel_singular_values"][0].get<double>(), 0.5, 1e-14);
  EXPECT_NEAR(j["hankel_singular_values"][1].get<double>(), 0.005, 1e-15);
  EXPECT_NEAR(j["error_bound"].get<double>(), 2 * j["hankel_singular_values"][1].get<double>(),
              1e-15);
  EXPECT_EQ(j["model"]["A"].size(), 1u);
}

TEST_F(LtiCli, NormsOfFirstOrderLag) {
  // 3/(s+2): H-infinity 3/2 at w = 0, H2 3/sqrt(4) = 1.5.
  const json j = run_json("norm " + lag());
  EXPECT_NEAR(j["hinf"].get<double>(), 1.5, 1e-12);
  EXPECT_NEAR(j["h2"].get<double>(), 1.5, 1e-14);
  EXPECT_EQ(j["peak_frequency"].get<double>(), 0.0);
  EXPECT_EQ(j["linf"].get<double>(), j["hinf"].get<double>());  // the same for a stable model
  EXPECT_TRUE(j["stable"].get<bool>());
}

TEST_F(LtiCli, BadInputExitsTwoNamingFileAndField) {
  const std::string bad =
      write("bad.json", R"({"A":[[1,0],[0,1]],"B":[[1,0],[1,0,2]],"C":[[1,0]],"D":[[0,0]]})");
  const CliResult r = run_cli("c2d " + bad + " --ts 0.1 --json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(bad + ": B row 2 has 3 entries, expected 2"), std::string::npos) << r.err;
  const CliResult m = run_cli("c2d " + lag() + " --ts 0.1 --method euler --json");
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_NE(m.err.find("unknown method 'euler'"), std::string::npos) << m.err;
  const CliResult missing = run_cli("tf " + (dir_ / "none.json").string() + " --json");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("none.json': No such file or directory"), std::string::npos)
      << missing.err;
}

// d2c inverts c2d on the command line (prewarped Tustin included); dcgain marks the integrating
// entry null; bode reports the continuous phase; gram the Gramians (closed forms in the library
// tests, tests/lti/analysis_test.cpp); each bad request exits 2 naming the option.
TEST_F(LtiCli, D2cDcgainBodeAndGram) {
  const std::string d = write("d.json", run_json("c2d " + lag() +
                                                 " --ts 0.1 --method tustin "
                                                 "--prewarp 2")
                                            .dump());
  const json back = run_json("d2c " + d + " --method tustin --prewarp 2");
  EXPECT_NEAR(back["A"][0][0].get<double>(), -2.0, 1e-12);
  EXPECT_NEAR(back["B"][0][0].get<double>() * back["C"][0][0].get<double>(), 3.0, 1e-12);
  EXPECT_NEAR(back["D"][0][0].get<double>(), 0.0, 1e-12);
  EXPECT_EQ(back["Ts"].get<double>(), 0.0);
  const json dc = run_json("dcgain " + write("m.json", R"({"tf":[[{"num":[1],"den":[1,1]},)"
                                                       R"({"num":[2],"den":[1,0]}]]})"));
  EXPECT_NEAR(dc["dc_gain"][0][0].get<double>(), 1.0, 1e-12);
  EXPECT_TRUE(dc["dc_gain"][0][1].is_null());
  EXPECT_EQ(dc["infinite"], json::parse("[[0, 1]]"));
  const std::string g3 = write("g3.json", R"({"num":[1],"den":[1,3,3,1]})");
  const json b = run_json("bode " + g3 + " --w 1,10");
  EXPECT_NEAR(b["phase_deg"][0][0][0].get<double>(), -135.0, 1e-10);
  EXPECT_NEAR(b["phase_deg"][0][0][1].get<double>(), -3.0 * std::atan(10.0) * 180.0 / M_PI, 1e-10);
  EXPECT_NEAR(b["magnitude_db"][0][0][0].get<double>(), 20.0 * std::log10(std::pow(2.0, -1.5)),
              1e-12);
  const json grid = run_json("bode " + g3 + " --w-min 0.01 --w-max 100 --points 5");
  EXPECT_EQ(grid["w"].size(), 5u);
  EXPECT_NEAR(grid["w"][2].get<double>(), 1.0, 1e-12);
  const json gram = run_json("gram " + lag());
  EXPECT_NEAR(gram["controllability"][0][0].get<double>(), 0.25, 1e-15);  // 1/(2*2)
  EXPECT_NEAR(gram["observability"][0][0].get<double>(), 9.0 / 4.0, 1e-15);
  EXPECT_NEAR(gram["hankel_singular_values"][0].get<double>(), 0.75, 1e-15);  // sqrt(1/4 * 9/4)
  for (const std::string& bad : {"bode " + g3, "bode " + g3 + " --w 1 --w-min 1 --w-max 2",
                                 "bode " + g3 + " --w-min 1 --w-max 2 --points 1", "d2c " + lag(),
                                 "d2c " + d + " --method zoh --prewarp 2"}) {
    const CliResult r = run_cli(bad + " --json");
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
    EXPECT_FALSE(r.err.empty()) << bad;
  }
  EXPECT_EQ(run_cli("gram " + write("u.json", R"({"num":[1],"den":[1,-1]})")).exit_code, 1);
}

// An unstable model's H-infinity and H2 norms are infinite, stated as null with a note; its
// L-infinity norm is finite: 1/(s - 1) peaks at 1 at w = 0 (|G(jw)| = 1/sqrt(1 + w^2)).
TEST_F(LtiCli, UnstablePlantNormsAreStatedInfinite) {
  const json j = run_json("norm " + write("u.json", R"({"num":[1],"den":[1,-1]})"));
  EXPECT_FALSE(j["stable"].get<bool>());
  EXPECT_TRUE(j["hinf"].is_null());
  EXPECT_TRUE(j["h2"].is_null());
  EXPECT_EQ(j["h2_note"], "infinite: the model is unstable");
  EXPECT_NEAR(j["linf"].get<double>(), 1.0, 1e-12);
  EXPECT_EQ(j["linf_peak_frequency"].get<double>(), 0.0);
  // A pole on the axis: the L-infinity norm is infinite too, at the pole's frequency.
  const json axis = run_json("norm " + write("a.json", R"({"num":[4],"den":[1,0,4]})"));
  EXPECT_TRUE(axis["linf"].is_null());
  EXPECT_NEAR(axis["linf_peak_frequency"].get<double>(), 2.0, 1e-12);
  EXPECT_NE(axis["linf_note"].get<std::string>().find("imaginary axis"), std::string::npos);
}

// keelson modred on 10/((s + 1)(s + 10)) (x1' = -x1 + x2, x2' = -10 x2 + 10 u, y = x1): x2' = 0
// gives x2 = u, the lag 1/(s + 1) with the same G(0) = 1 (by hand); reduce --method matchdc keeps
// G(0) = 1 too, where truncation to one state does not.
TEST_F(LtiCli, ModredAndReduceMatchDcKeepTheDcGain) {
  const std::string p = write("p.json", R"({"A":[[-1,1],[0,-10]],"B":[[0],[10]],"C":[[1,0]],)"
                                        R"("D":[[0]],"states":["slow","fast"]})");
  const json r = run_json("modred " + p + " --eliminate fast");
  EXPECT_EQ(r["states"], json({"slow"}));
  EXPECT_EQ(r["A"][0][0].get<double>(), -1.0);
  EXPECT_EQ(r["B"][0][0].get<double>(), 1.0);
  const json t = run_json("modred " + p + " --eliminate 2 --method truncate");
  EXPECT_EQ(t["B"][0][0].get<double>(), 0.0);
  const json m = run_json("reduce " + p + " --order 1 --method matchdc");
  const std::string reduced = write("r.json", m["model"].dump());
  EXPECT_NEAR(run_json("dcgain " + reduced)["dc_gain"][0][0].get<double>(), 1.0, 1e-12);
  const json b = run_json("reduce " + p + " --order 1");
  const std::string truncated = write("t.json", b["model"].dump());
  EXPECT_GT(std::abs(run_json("dcgain " + truncated)["dc_gain"][0][0].get<double>() - 1.0), 1e-3);
  EXPECT_EQ(m["error_bound"], b["error_bound"]);
  // Errors: an unknown state, an unknown method (exit 2); an integrator residualised (exit 1).
  const CliResult bad = run_cli("modred " + p + " --eliminate x9");
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("'x9' is neither a state name nor a position in 1..2"), std::string::npos)
      << bad.err;
  EXPECT_EQ(run_cli("reduce " + p + " --order 1 --method cut").exit_code, 2);
  const std::string integ = write("i.json", R"({"A":[[-1,1],[0,0]],"B":[[1],[1]],"C":[[1,0]],)"
                                            R"("D":[[0]]})");
  const CliResult pole = run_cli("modred " + integ + " --eliminate 2");
  EXPECT_EQ(pole.exit_code, 1) << pole.err;
  EXPECT_NE(pole.err.find("pole at s = 0"), std::string::npos) << pole.err;
}

// reduce with an output weight: the Enns reduction (its weighted error against plain balanced
// truncation is checked in tests/lti/modred_test.cpp); no a-priori error bound (null).
TEST_F(LtiCli, ReduceWithAFrequencyWeight) {
  const std::string p =
      write("p.json", R"({"A":[[-0.1,0,0,0],[0,-1,0,0],[0,0,-10,0],[0,0,0,-100]],)"
                      R"("B":[[1],[1],[1],[1]],"C":[[0.1,1,10,100]],"D":[[0]]})");
  const std::string w = write("w.json", R"({"num":[100,100],"den":[1,100]})");
  const json r = run_json("reduce " + p + " --order 2 --output-weight " + w);
  EXPECT_EQ(r["model"]["A"].size(), 2u);
  EXPECT_TRUE(r["error_bound"].is_null());
  const json plain = run_json("reduce " + p + " --order 2");
  EXPECT_NE(r["hankel_singular_values"][0], plain["hankel_singular_values"][0]);
  const CliResult bad = run_cli("reduce " + p + " --order 2 --method matchdc --output-weight " + w);
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("matchdc is not offered with frequency weights"), std::string::npos)
      << bad.err;
}

}  // namespace
