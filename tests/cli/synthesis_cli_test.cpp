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
#include "keelson/lti/lti.hpp"
#include "keelson/lti/lti_json.hpp"
#include "keelson/lti/norms.hpp"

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

// keelson lqe against scipy 1.10 (P = solve_continuous_are(A', C', G Qn G', Rn), L = P C'/Rn;
// discrete: P = solve_discrete_are(A', C', Qn, Rn), the predictor L = A P C' (C P C' + Rn)^-1).
TEST_F(SynthesisCli, LqeMatchesScipy) {
  const std::string plant = write("p.json", R"({"A":[[0,1],[-2,-3]],"B":[[0],[1]],"C":[[1,0]],)"
                                            R"("D":[[0]]})");
  const json c = run_json("lqe --plant " + plant + " --Qn 2 --Rn 0.1 --G '[[0],[1]]'");
  EXPECT_NEAR(c["P"][0][0].get<double>(), 0.08468115330924013, 1e-12);
  EXPECT_NEAR(c["P"][0][1].get<double>(), 0.03585448862891511, 1e-12);
  EXPECT_NEAR(c["P"][1][1].get<double>(), 0.30728776698932186, 1e-12);
  EXPECT_NEAR(c["L"][0][0].get<double>(), 0.8468115330924013, 1e-11);
  EXPECT_NEAR(c["L"][1][0].get<double>(), 0.3585448862891511, 1e-11);
  EXPECT_FALSE(c["discrete"].get<bool>());
  const std::string sampled = write("d.json", R"({"A":[[0.9,0.1],[0,0.8]],"B":[[0],[1]],)"
                                              R"("C":[[1,0]],"D":[[0]],"Ts":0.1})");
  const json d = run_json("lqe --plant " + sampled + " --Qn 1 --Rn 0.5");
  EXPECT_NEAR(d["P"][0][0].get<double>(), 1.3343574351239709, 1e-11);
  EXPECT_NEAR(d["P"][1][1].get<double>(), 2.7092908287037485, 1e-11);
  EXPECT_NEAR(d["L"][0][0].get<double>(), 0.6691743178238382, 1e-11);
  EXPECT_NEAR(d["L"][1][0].get<double>(), 0.11593462941773156, 1e-11);
  // The discrete LQR of the same plant reports its margins at the plant input now; the loop's
  // closed-loop poles are the regulator's eig(A - B K), a second computation.
  const json r = run_json("lqr --plant " + sampled + " --Q 1 --R 1");
  ASSERT_FALSE(r["margins"].is_null());
  EXPECT_TRUE(r["margins"]["closed_loop_stable"].get<bool>());
  for (int i = 0; i < 2; ++i) {
    bool found = false;
    for (const json& p : r["margins"]["closed_loop_poles"])
      found |= std::abs(p[0].get<double>() - r["closed_loop_poles"][i][0].get<double>()) < 1e-9;
    EXPECT_TRUE(found) << r;
  }
  const CliResult bad = run_cli("lqe --plant " + plant + " --Qn 1 --Rn 1 --G '[[1],[2],[3]]'");
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("(G): expected 2 rows"), std::string::npos) << bad.err;
}

// Weights as a comma list: --Q 1,10,100 is the diagonal list [1,10,100]. Oracle: three
// decoupled integrators x_i' = u_i with R = 1 have the scalar Riccati equation
// -x^2 + q = 0, so K = diag(sqrt(q_i)) = diag(1, sqrt(10), 10).
TEST_F(SynthesisCli, LqrWeightsAsCommaList) {
  const std::string plant = write("p.json", R"({"A":[[0,0,0],[0,0,0],[0,0,0]],
      "B":[[1,0,0],[0,1,0],[0,0,1]],"C":[[1,0,0],[0,1,0],[0,0,1]],"D":[[0,0,0],[0,0,0],[0,0,0]]})");
  const double expected[3] = {1.0, std::sqrt(10.0), 10.0};
  for (const std::string q : {"1,10,100", "'[1,10,100]'"}) {
    const json j = run_json("lqr --plant " + plant + " --Q " + q + " --R 1,1,1");
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(j["K"][i][k].get<double>(), i == k ? expected[i] : 0.0, 1e-12) << q;
    EXPECT_TRUE(j["margins"].is_null());  // three inputs: no SISO margins
  }
  // A comma list that is not numbers is refused, naming the text.
  const CliResult bad = run_cli("lqr --plant " + plant + " --Q 1,x,100 --R 1");
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("1,x,100: neither a file nor a JSON number/list nor a comma list"),
            std::string::npos)
      << bad.err;
}

// The loop margins at the plant input, L(s) = K (sI - A)^-1 B, as `keelson margins` reports them.
// Oracles, closed forms: the integrator x' = u with Q = 4, R = 1 has K = 2 and L = 2/s: phase
// margin 90 deg at 2 rad/s, delay margin (pi/2)/2 s, no phase crossover (gain margin infinite),
// S = s/(s + 2) with M_S = 1 and S - 1/2 all-pass of gain 1/2 (disk margin alpha = 2). The double
// integrator with Q = I, R = 1 has K = [1, sqrt(3)] (scipy.linalg.solve_continuous_are), so
// |L(jw)| = 1 at w^4 = 3 w^2 + 1, w = sqrt((3 + sqrt(13))/2) = 1.8173540210239707 rad/s, and the
// phase margin is atan(sqrt(3) w) = 72.37560911906891 deg; its M_S <= 1 (Kalman's inequality).
TEST_F(SynthesisCli, LqrReportsLoopMargins) {
  const std::string integrator = write("p1.json", R"({"A":[[0]],"B":[[1]],"C":[[1]],"D":[[0]]})");
  const json j = run_json("lqr --plant " + integrator + " --Q 4 --R 1");
  const json& m = j["margins"];
  EXPECT_NEAR(m["phase_margin_deg"].get<double>(), 90.0, 1e-9);
  EXPECT_NEAR(m["gain_crossover_frequency"].get<double>(), 2.0, 1e-9);
  EXPECT_NEAR(m["delay_margin"].get<double>(), M_PI / 4.0, 1e-9);
  EXPECT_TRUE(m["gain_margin"].is_null());
  EXPECT_NEAR(m["M_S"].get<double>(), 1.0, 1e-6);
  EXPECT_NEAR(m["disk_margin"].get<double>(), 2.0, 1e-6);
  EXPECT_TRUE(m["closed_loop_stable"].get<bool>());

  const std::string double_integrator =
      write("p2.json", R"({"A":[[0,1],[0,0]],"B":[[0],[1]],"C":[[1,0]],"D":[[0]]})");
  const json d = run_json("lqr --plant " + double_integrator + " --Q 1,1 --R 1");
  EXPECT_NEAR(d["margins"]["phase_margin_deg"].get<double>(), 72.37560911906891, 1e-8);
  EXPECT_NEAR(d["margins"]["gain_crossover_frequency"].get<double>(), 1.8173540210239707, 1e-9);
  EXPECT_LE(d["margins"]["M_S"].get<double>(), 1.0 + 1e-9);
  // The human form says so too.
  const CliResult text = run_cli("lqr --plant " + double_integrator + " --Q 1,1 --R 1");
  EXPECT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("loop margins at the plant input"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("phase margin 72.37"), std::string::npos) << text.out;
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

TEST_F(SynthesisCli, MarginsOfASampledLoop) {
  // L = 0.2/(z - 1), Ts = 0.1 (the integrator 2/s sampled): the phase reaches -180 deg only at
  // the Nyquist frequency pi/Ts, where L = -0.1: gain margin 10 (closed form in
  // tests/synthesis/robustness_test.cpp).
  const json j =
      run_json("margins --loop " + write("l.json", R"({"num":[0.2],"den":[1,-1],"Ts":0.1})"));
  EXPECT_NEAR(j["gain_margin"].get<double>(), 10.0, 1e-9);
  EXPECT_NEAR(j["phase_crossover_frequency"].get<double>(), M_PI / 0.1, 1e-9);
  EXPECT_TRUE(j["closed_loop_stable"].get<bool>());
  ASSERT_EQ(j["all_crossovers"]["phase"].size(), 1u);
  EXPECT_NEAR(j["all_crossovers"]["phase"][0]["gain_margin"].get<double>(), 10.0, 1e-9);
  ASSERT_EQ(j["all_crossovers"]["gain"].size(), 1u);
  EXPECT_EQ(j["all_crossovers"]["gain"][0]["phase_margin_deg"], j["phase_margin_deg"]);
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

// keelson place / acker on the double integrator: (s + 1)(s + 2) = s^2 + 3 s + 2 gives K = [2, 3]
// by hand; the companion form s^3 + 2 s^2 + 3 s + 4 placed at (s^2 + 2 s + 5)(s + 3) needs
// K = [11, 8, 3] (tests/synthesis/place_test.cpp).
TEST_F(SynthesisCli, PlaceAndAckerByHand) {
  const std::string di =
      write("di.json", R"({"A":[[0,1],[0,0]],"B":[[0],[1]],"C":[[1,0]],"D":[[0]]})");
  const std::string out = (dir_ / "k.json").string();
  const json p = run_json("place --plant " + di + " --poles=-1,-2 --out " + out);
  EXPECT_NEAR(p["K"][0][0].get<double>(), 2.0, 1e-12);
  EXPECT_NEAR(p["K"][0][1].get<double>(), 3.0, 1e-12);
  EXPECT_EQ(p["closed_loop_poles"].size(), 2u);
  std::ifstream in(out);
  EXPECT_NEAR(json::parse(in)["D"][0][1].get<double>(), -3.0, 1e-12);
  const std::string companion = write(
      "c.json", R"({"A":[[0,1,0],[0,0,1],[-4,-3,-2]],"B":[[0],[0],[1]],"C":[[1,0,0]],"D":[[0]]})");
  const json a = run_json("acker --plant " + companion + " --poles '[[-1,2],[-1,-2],-3]'");
  EXPECT_NEAR(a["K"][0][0].get<double>(), 11.0, 1e-11);
  EXPECT_NEAR(a["K"][0][1].get<double>(), 8.0, 1e-11);
  EXPECT_NEAR(a["K"][0][2].get<double>(), 3.0, 1e-11);
}

TEST_F(SynthesisCli, PlaceErrorsExitTwoNamingTheCause) {
  const std::string stuck =
      write("u.json", R"({"A":[[-1,0],[0,-2]],"B":[[1],[0]],"C":[[1,1]],"D":[[0]]})");
  const CliResult unc = run_cli("place --plant " + stuck + " --poles=-3,-4");
  EXPECT_EQ(unc.exit_code, 2) << unc.err;
  EXPECT_NE(unc.err.find("not controllable"), std::string::npos) << unc.err;
  const std::string di =
      write("di.json", R"({"A":[[0,1],[0,0]],"B":[[0],[1]],"C":[[1,0]],"D":[[0]]})");
  const CliResult rep = run_cli("place --plant " + di + " --poles=-1,-1");
  EXPECT_EQ(rep.exit_code, 2) << rep.err;
  EXPECT_NE(rep.err.find("requested 2 times but B has rank 1"), std::string::npos) << rep.err;
  const CliResult conj = run_cli("acker --plant " + di + " --poles '[[-1,1],-2]'");
  EXPECT_EQ(conj.exit_code, 2) << conj.err;
  EXPECT_NE(conj.err.find("without its conjugate"), std::string::npos) << conj.err;
  const CliResult form = run_cli("place --plant " + di + " --poles '[\"a\",-2]'");
  EXPECT_EQ(form.exit_code, 2) << form.err;
  EXPECT_NE(form.err.find("--poles: expected a list of poles"), std::string::npos) << form.err;
}

// keelson augw -> hinfsyn on Skogestad & Postlethwaite 2005, Example 2.11 (gamma ~ 1.37 with
// W_S = (s/1.5 + 10)/(s + 1e-3), W_U = 1): the reported gamma is the H-infinity norm of
// lft(P, K), recomputed here from the files the commands wrote.
TEST_F(SynthesisCli, AugwThenHinfsynOnAGeneralPlant) {
  const std::string g = write("g.json", R"({"num":[200],"den":[0.025,1.0025,10.1,1]})");
  const std::string w1 = write("w1.json", R"({"num":[0.6666666666666666,10],"den":[1,0.001]})");
  const json P = run_json("augw --plant " + g + " --w1 " + w1 + " --w2 1");
  EXPECT_EQ(P["inputs"].size(), 2u);
  EXPECT_EQ(P["outputs"].size(), 3u);  // [W1 e; W2 u; e]
  const std::string p = write("p.json", P.dump());
  const std::string out = (dir_ / "k.json").string();
  const json h = run_json("hinfsyn " + p + " --nmeas 1 --ncon 1 --out " + out);
  EXPECT_NEAR(h["gamma"].get<double>(), 1.37, 0.01);
  const keelson::lti::StateSpace cl =
      keelson::lti::lft(keelson::lti::load_lti_file(p), keelson::lti::load_lti_file(out), 1, 1);
  EXPECT_NEAR(keelson::lti::hinf_norm(cl).value, h["gamma"].get<double>(),
              1e-6 * h["gamma"].get<double>());
  EXPECT_LE(h["gamma_lower"].get<double>(), h["gamma"].get<double>());
}

// keelson h2syn on the scalar LQG plant x' = x + w1 + u, z = [x; u], y = x + w2: both Riccati
// equations are 2 X - X^2 + 1 = 0, and the optimal cost is sqrt(X + X^3), X = 1 + sqrt(2)
// (tests/synthesis/general_plant_test.cpp).
TEST_F(SynthesisCli, H2synScalarLqgClosedForm) {
  const std::string p = write("p.json", R"({"A":[[1]],"B":[[1,0,1]],"C":[[1],[0],[1]],)"
                                        R"("D":[[0,0,0],[0,0,1],[0,1,0]]})");
  const json h = run_json("h2syn " + p + " --nmeas 1 --ncon 1");
  const double X = 1.0 + std::sqrt(2.0);
  EXPECT_NEAR(h["gamma"].get<double>(), std::sqrt(X + X * X * X), 1e-10);
  EXPECT_EQ(h["controller"]["A"].size(), 1u);
}

TEST_F(SynthesisCli, GeneralPlantErrorsExitTwoNamingTheCause) {
  const std::string d11 = write("d11.json", R"({"A":[[1]],"B":[[1,0,1]],"C":[[1],[0],[1]],)"
                                            R"("D":[[1,0,0],[0,0,1],[0,1,0]]})");
  const CliResult h2 = run_cli("h2syn " + d11 + " --nmeas 1 --ncon 1");
  EXPECT_EQ(h2.exit_code, 2) << h2.err;
  EXPECT_NE(h2.err.find("h2syn: D11"), std::string::npos) << h2.err;
  const CliResult part = run_cli("hinfsyn " + d11 + " --nmeas 0 --ncon 1");
  EXPECT_EQ(part.exit_code, 2) << part.err;
  EXPECT_NE(part.err.find("hinfsyn: need 1 <= ncon < inputs and 1 <= nmeas < outputs"),
            std::string::npos)
      << part.err;
  const CliResult none = run_cli("augw --plant " + d11);
  EXPECT_EQ(none.exit_code, 2) << none.err;
  EXPECT_NE(none.err.find("at least one of --w1, --w2, --w3"), std::string::npos) << none.err;
}

// keelson margins on a MIMO loop: Doyle's spinning satellite (tests/synthesis/
// disk_margins_test.cpp): each loop alone is 1/s (alpha = 2), both at once alpha = 0.0997512
// (scipy brute-force mu, committed there); a non-square loop is exit 2.
TEST_F(SynthesisCli, MimoDiskMarginsOfTheSpinningSatellite) {
  const std::string L = write("l.json", R"({"A":[[0,10],[-10,0]],"B":[[1,0],[0,1]],)"
                                        R"("C":[[1,10],[-10,1]],"D":[[0,0],[0,0]]})");
  const json m = run_json("margins --loop " + L);
  ASSERT_EQ(m["loop_at_a_time"].size(), 2u);
  EXPECT_NEAR(m["loop_at_a_time"][0]["alpha"].get<double>(), 2.0, 1e-6);
  // Any gain in (0, inf): alpha = 2 to rounding, so gain_low = (2 - alpha)/(2 + alpha) ~ 0.
  EXPECT_LT(m["loop_at_a_time"][0]["gain_low"].get<double>(), 1e-12);
  EXPECT_NEAR(m["multiloop"]["alpha"].get<double>(), 0.09975124224178056, 1e-6);
  // 2 atan(alpha / 2) in degrees.
  EXPECT_NEAR(m["multiloop"]["phase_deg"].get<double>(), 5.71059, 1e-4);
  const std::string wide = write("w.json", R"({"A":[[-1]],"B":[[1,1]],"C":[[1]],"D":[[0,0]]})");
  const CliResult bad = run_cli("margins --loop " + wide);
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("L must be square"), std::string::npos) << bad.err;
}

}  // namespace
