// `keelson simulate` in a seaway, in wind and with navigation sensors; the built-in scenario, RAO
// and sensor-suite commands. Oracles: Airy wave theory (the slender-body RAO set follows the
// surface: heave = -zeta, pitch = the surface slope), the spectrum's closed-form moments, the
// G4 filter's variance by quadrature of |G4(j w)|^2, WGS-84 published values for the
// sensors at rest, and the documented binary layout decoded here byte by byte.
#include <cmath>
#include <complex>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <sstream>
#include <vector>

#include "cli/cli_runner.hpp"

namespace keelson::testing {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.81;  // the wave formulas' gravity (waves.hpp)

fs::path temp_dir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("keelson_waves_" + name + "_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A CSV file as its header names and columns.
struct Csv {
  std::vector<std::string> names;
  std::map<std::string, std::vector<double>> columns;
  std::vector<std::vector<double>> rows;
  const std::vector<double>& operator[](const std::string& name) const {
    const auto it = columns.find(name);
    if (it == columns.end()) throw std::runtime_error("no column " + name);
    return it->second;
  }
};

Csv parse_csv(const std::string& text) {
  Csv csv;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  std::stringstream header(line);
  for (std::string name; std::getline(header, name, ',');) csv.names.push_back(name);
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::vector<double> values;
    for (std::string v; std::getline(row, v, ',');) values.push_back(std::stod(v));
    EXPECT_EQ(values.size(), csv.names.size()) << line;
    for (size_t i = 0; i < values.size() && i < csv.names.size(); ++i)
      csv.columns[csv.names[i]].push_back(values[i]);
    csv.rows.push_back(values);
  }
  return csv;
}

// Runs `simulate ARGS` with the CSV on stdout.
Csv simulate_csv(const std::string& args) {
  const CliResult r = run_cli("simulate " + args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return parse_csv(r.out);
}

double mean(const std::vector<double>& x) {
  return std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
}

double variance(const std::vector<double>& x) {
  const double m = mean(x);
  double s = 0.0;
  for (double v : x) s += (v - m) * (v - m);
  return s / static_cast<double>(x.size());
}

double max_abs_difference(const std::vector<double>& a, const std::vector<double>& b) {
  EXPECT_EQ(a.size(), b.size());
  double d = 0.0;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) d = std::max(d, std::fabs(a[i] - b[i]));
  return d;
}

// Pierson-Moskowitz in H_s (Fossen 2011, eq. 8.15), for quadratures independent of the library.
double pm_density(double hs, double w) {
  return 8.1e-3 * kG * kG * std::pow(w, -5.0) *
         std::exp(-0.0324 * kG * kG / (hs * hs * w * w * w * w));
}

// Simpson's rule of f over [a, b] in n (even) intervals.
template <typename F>
double simpson(F f, double a, double b, int n) {
  const double h = (b - a) / n;
  double s = f(a) + f(b);
  for (int i = 1; i < n; ++i) s += (i % 2 ? 4.0 : 2.0) * f(a + i * h);
  return s * h / 3.0;
}

const std::string kRest = "remus100 --t-final 3600 --dt 0.5";  // at rest, 7201 samples

// The slender-body set puts a body at the surface on the water: heave_w = -zeta at every sample
// (RAO heave = -1, exp(-k z) = 1); the elevation's sample variance is the spectrum's
// m0 = H_s^2 / 16 less the 0.1 % outside the band of SeaOptions. Statistical tolerance: with 100
// equal-energy components of random phase, the one-hour sample variance spreads by 0.75 %
// (standard deviation over 40 seeds, measured), so 3 % is 4 sigma.
TEST(WavesCli, SurfaceHeaveIsMinusTheElevationWithTheSpectrumsVariance) {
  const Csv c = simulate_csv(kRest + " --hs 2 --seed 7");
  EXPECT_EQ(c.names.back(), "r_w");
  std::vector<double> minus_zeta;
  for (double z : c["zeta"]) minus_zeta.push_back(-z);
  EXPECT_LT(max_abs_difference(c["heave_w"], minus_zeta), 1e-12);
  EXPECT_NEAR(variance(c["zeta"]) / (0.999 * 2.0 * 2.0 / 16.0), 1.0, 0.03);
  // The manoeuvring motion is untouched by the superposition (Yoon et al. 2018).
  const Csv calm = simulate_csv(kRest);
  for (const std::string& s : calm.names) EXPECT_EQ(c[s], calm[s]) << s;
}

// At depth z the slender-body heave is -sum zeta_i exp(-k_i z) cos(.): its variance is
// integral S(w) exp(-2 w^2 z / g) dw (Airy attenuation), here by Simpson's rule on the closed-form
// PM spectrum, relative to m0. The ratio of the two runs (same phases) spreads by 0.26 % over 40
// seeds (measured) and its mean is within 0.03 % of the quadrature: tolerance 1 %, 4 sigma.
TEST(WavesCli, HeaveAtDepthIsAttenuatedAsAiryTheorySays) {
  const double hs = 3.0, z = 6.0;
  const Csv surface = simulate_csv(kRest + " --hs 3 --seed 11");
  const Csv deep = simulate_csv(kRest + " --state z=6 --hs 3 --seed 11");
  const double m0 = simpson([&](double w) { return pm_density(hs, w); }, 0.05, 6.0, 4000);
  const double mz =
      simpson([&](double w) { return pm_density(hs, w) * std::exp(-2.0 * w * w * z / kG); }, 0.05,
              6.0, 4000);
  EXPECT_NEAR(m0, hs * hs / 16.0, 3e-4);  // the quadrature itself (the band holds 99.97 %)
  const double ratio = variance(deep["heave_w"]) / variance(surface["heave_w"]);
  EXPECT_NEAR(ratio / (mz / m0), 1.0, 0.01) << "expected " << mz / m0;
  EXPECT_LT(mz / m0, 0.6);  // the oracle does attenuate noticeably
}

// Head sea (waves travel south, the body heads north): the slender-body pitch is the surface
// slope along the body, theta_w = d zeta / dx (bow up where the surface rises ahead). Oracle: the
// central difference of the elevation column of two runs placed 1 cm ahead and astern (error
// k^2 h^2 / 6 < 1e-4 for k < 1 rad/m).
TEST(WavesCli, HeadSeaPitchIsTheSurfaceSlope) {
  const std::string sea = " --t-final 200 --dt 0.5 --hs 2.5 --seed 3 --wave-direction-deg 180";
  const Csv mid = simulate_csv("remus100" + sea);
  const Csv ahead = simulate_csv("remus100 --state x=0.01" + sea);
  const Csv astern = simulate_csv("remus100 --state x=-0.01" + sea);
  std::vector<double> slope;
  for (size_t k = 0; k < mid["t"].size(); ++k)
    slope.push_back((ahead["zeta"][k] - astern["zeta"][k]) / 0.02);
  double peak = 0.0;
  for (double s : slope) peak = std::max(peak, std::fabs(s));
  EXPECT_GT(peak, 0.01);
  EXPECT_LT(max_abs_difference(mid["pitch_w"], slope), 2e-4 * peak);
  // Long-crested and head on: no sway, roll or yaw.
  for (const char* lateral : {"sway_w", "roll_w", "yaw_w", "v_w", "p_w", "r_w"})
    EXPECT_LT(max_abs_difference(mid[lateral], std::vector<double>(mid["t"].size(), 0.0)), 1e-12)
        << lateral;
}

TEST(WavesCli, SameSeedRepeatsOtherSeedDiffersZeroHeightIsCalm) {
  const std::string base = "remus100 --state u=1.54 --input n=1500 --t-final 30 --dt 0.05 ";
  const CliResult a = run_cli("simulate " + base + "--sea-state 4 --spectrum ittc --period 6");
  const CliResult b = run_cli("simulate " + base + "--sea-state 4 --spectrum ittc --period 6");
  const CliResult c =
      run_cli("simulate " + base + "--sea-state 4 --spectrum ittc --period 6 --seed 2");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(a.out, b.out);
  EXPECT_NE(a.out, c.out);
  const Csv zero = simulate_csv(base + "--hs 0");
  const Csv calm = simulate_csv(base);
  for (const std::string& s : calm.names) EXPECT_EQ(zero[s], calm[s]) << s;
  for (const char* w : {"zeta", "heave_w", "pitch_w", "w_w", "q_w"})
    EXPECT_EQ(zero[w], std::vector<double>(zero["t"].size(), 0.0)) << w;
  // Sea state 0 is calm too (WMO code 0: H_s = 0).
  EXPECT_EQ(run_cli("simulate " + base + "--sea-state 0").out,
            run_cli("simulate " + base + "--hs 0").out);
}

TEST(WavesCli, RaoByNameOrByCopiedFileGivesTheSameRun) {
  const fs::path dir = temp_dir("rao");
  const CliResult shown = run_cli("rao slender-body-airy");
  ASSERT_EQ(shown.exit_code, 0) << shown.err;
  EXPECT_EQ(shown.out, read_text(KEELSON_SOURCE_DIR "/modeling/rao/slender-body-airy.yaml"));
  std::ofstream(dir / "copy.yaml") << shown.out;
  const std::string run = "simulate remus100 --state u=1 --t-final 20 --dt 0.1 --hs 1 ";
  const CliResult by_default = run_cli(run);
  const CliResult by_name = run_cli(run + "--rao slender-body-airy");
  const CliResult by_file = run_cli(run + "--rao " + (dir / "copy.yaml").string());
  EXPECT_EQ(by_default.out, by_name.out);
  EXPECT_EQ(by_default.out, by_file.out);
  fs::remove_all(dir);
}

// AUV-disturbance slides: Z = a v + b, M = c v + d with v the G4-filtered white noise. Oracles: M -
// d = (c / a)(Z - b) exactly; the variance of v is integral |G4(j w)|^2 dw / pi (unit-intensity
// white noise, one-sided), by Simpson's rule on the printed transfer function. Over 10^4 s the
// sample variance spreads by 2.6 % and the sample mean of v by 8e-5 m (40 seeds, measured):
// tolerances 10 % and 5e-4 m, about 4 and 6 sigma. The disturbance
// acts in the vertical plane only: a symmetric body (REMUS 100) keeps v, p, r, phi, psi at zero
// and differs from calm water in w, q, z, theta. The printed c, d are for a large vehicle; here
// scaled to REMUS 100.
TEST(WavesCli, G4DisturbanceHasTheFiltersVarianceAndActsInHeaveAndPitch) {
  const double a = 0.2, b = -0.5, c = 2.0, d = 0.1;
  const Csv run = simulate_csv(
      "remus100 --t-final 10000 --dt 0.5 --g4 --g4-coefficients 0.2,-0.5,2,0.1 --seed 5");
  std::vector<double> v, m_from_z;
  for (size_t k = 0; k < run["Z_w"].size(); ++k) {
    v.push_back((run["Z_w"][k] - b) / a);
    m_from_z.push_back(c * v.back() + d);
  }
  EXPECT_LT(max_abs_difference(run["M_w"], m_from_z), 1e-9);
  const double wM = std::pow(0.8 * 3.11 / 9.0, 0.25), K = 1.11;  // the slides, h13 = 3 m
  const double var_v = simpson(
                           [&](double w) {
                             const std::complex<double> s(0.0, w / wM);
                             return std::norm(K * s * s / std::pow(s * s + s + 1.0, 2));
                           },
                           0.0, 60.0, 60000) /
                       kPi;
  EXPECT_NEAR(variance(v) / var_v, 1.0, 0.10) << "expected " << var_v;
  EXPECT_NEAR(mean(v), 0.0, 5e-4);  // G4(0) = 0: no mean
  for (const char* lateral : {"v", "p", "r", "phi", "psi", "y"})
    EXPECT_EQ(run[lateral], std::vector<double>(run["t"].size(), 0.0)) << lateral;
  const Csv calm = simulate_csv("remus100 --t-final 10000 --dt 0.5");
  for (const char* vertical : {"w", "q", "z", "theta"})
    EXPECT_GT(max_abs_difference(run[vertical], calm[vertical]), 1e-6) << vertical;
}

// WGS-84 on the equator: earth rate 7.292115e-5 rad/s (NIMA TR8350.2 table 3.1), all about the
// north axis there; normal gravity 9.7803253359 m/s^2 (TR8350.2 table 3.4, equatorial). An ideal
// INS on a body at rest, level, heading north, reads the earth rate and f = (0, 0, -g) (at the
// surface: no height correction); the DVL over the bottom and the log read zero, the gauge its
// own depth.
TEST(WavesCli, IdealSensorsAtRestReadEarthRateAndGravity) {
  const fs::path dir = temp_dir("rest");
  std::ofstream(dir / "ideal.yaml")
      << "origin: {latitude_deg: 0, longitude_deg: 10}\n"
         "sensors:\n  - kind: ins\n  - kind: dvl_bottom\n"
         "  - kind: em_log\n  - kind: depth_gauge\n    lever_arm: [0, 0, 0.5]\n";
  const std::string file = (dir / "nav.csv").string();
  const nlohmann::json j = run_json("simulate remus100 --t-final 5 --dt 0.1 --sensors " + file +
                                    " --sensor-config " + (dir / "ideal.yaml").string());
  EXPECT_EQ(j["sensors"]["samples"], 51);
  const Csv nav = parse_csv(read_text(file));
  const double omega = 7.292115e-5;
  for (size_t k = 0; k < nav["t"].size(); ++k) {
    EXPECT_NEAR(nav["ins_wx"][k], omega, 1e-18);
    EXPECT_NEAR(nav["ins_wy"][k], 0.0, 1e-18);
    EXPECT_NEAR(nav["ins_wz"][k], 0.0, 1e-18);
    EXPECT_NEAR(nav["ins_fx"][k], 0.0, 1e-12);
    EXPECT_NEAR(nav["ins_fy"][k], 0.0, 1e-12);
    EXPECT_NEAR(nav["ins_fz"][k], -9.7803253359, 1e-10);
    EXPECT_NEAR(nav["ins_lat"][k], 0.0, 1e-12);
    EXPECT_NEAR(nav["ins_lon"][k], 10.0 * kPi / 180.0, 1e-12);
    EXPECT_NEAR(nav["ins_h"][k], 0.0, 1e-6);
    EXPECT_EQ(nav["dvl_u"][k], 0.0);
    EXPECT_EQ(nav["emlog_V"][k], 0.0);
    EXPECT_NEAR(nav["gauge_depth"][k], 0.5, 1e-15);  // 0.5 m below the origin
  }
  fs::remove_all(dir);
}

// The documented layout (docs/sensors-format.md), decoded here without the library: magic, version,
// channel count, length-prefixed names, little-endian float64 records equal to the CSV values.
TEST(WavesCli, BinarySensorFileDecodesToTheCsvValues) {
  const fs::path dir = temp_dir("binary");
  const std::string run =
      "simulate remus100 --state u=1.54,z=3 --input n=1500 --t-final 10 --dt 0.1 --hs 1.5 "
      "--summary --sensors ";
  ASSERT_EQ(run_cli(run + (dir / "nav.csv").string()).exit_code, 0);
  ASSERT_EQ(run_cli(run + (dir / "nav.knav").string() + " --sensors-format binary").exit_code, 0);
  ASSERT_EQ(run_cli(run + (dir / "again.knav").string() + " --sensors-format binary").exit_code, 0);
  const Csv csv = parse_csv(read_text(dir / "nav.csv"));
  const std::vector<std::string> expected = {
      "t",       "ins_lat",   "ins_lon", "ins_h",  "ins_vN", "ins_vE",  "ins_vD",
      "ins_phi", "ins_theta", "ins_psi", "ins_wx", "ins_wy", "ins_wz",  "ins_fx",
      "ins_fy",  "ins_fz",    "dvl_u",   "dvl_v",  "dvl_w",  "emlog_V", "gauge_depth"};
  EXPECT_EQ(csv.names, expected);
  const std::string bin = read_text(dir / "nav.knav");
  EXPECT_EQ(bin, read_text(dir / "again.knav"));  // the noise is seeded
  ASSERT_GE(bin.size(), 12u);
  EXPECT_EQ(bin.substr(0, 4), "KNAV");
  auto u32 = [&](size_t at) {
    std::uint32_t v = 0;
    for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(bin[at + i]);
    return v;
  };
  EXPECT_EQ(u32(4), 1u);
  ASSERT_EQ(u32(8), expected.size());
  size_t at = 12;
  for (const std::string& name : expected) {
    const size_t length = static_cast<unsigned char>(bin[at]) |
                          (static_cast<size_t>(static_cast<unsigned char>(bin[at + 1])) << 8);
    EXPECT_EQ(bin.substr(at + 2, length), name);
    at += 2 + length;
  }
  ASSERT_EQ((bin.size() - at), csv.rows.size() * expected.size() * 8);
  for (const std::vector<double>& row : csv.rows) {
    for (double value : row) {
      std::uint64_t bits = 0;
      for (int i = 7; i >= 0; --i) bits = (bits << 8) | static_cast<unsigned char>(bin[at + i]);
      double decoded;
      std::memcpy(&decoded, &bits, 8);
      EXPECT_EQ(decoded, value);
      at += 8;
    }
  }
  fs::remove_all(dir);
}

// Browning 1990: a head wind slows the lifeboat, a following wind speeds it up; its turning circle
// and zig-zag metrics in waves and wind are finite and repeat exactly.
TEST(WavesCli, LifeboatInWindAndWaves) {
  const std::string base =
      "simulate arun-lifeboat --state u=7 --input n=700 --t-final 200 --dt 0.05 --summary";
  auto final_u = [&](const std::string& extra) {
    return run_json(base + extra)["final_state"]["u"].get<double>();
  };
  const double calm = final_u(""), head = final_u(" --wind 20,0"),
               astern = final_u(" --wind 20,180");
  EXPECT_LT(head, calm - 0.2);
  EXPECT_GT(astern, calm);
  const std::string sea = " --hs 1.5 --wind 10,45 --wave-direction-deg 200";
  for (const char* manoeuvre : {"turn", "zigzag"}) {
    const nlohmann::json a = run_json(base + " --manoeuvre " + manoeuvre + sea);
    const nlohmann::json b = run_json(base + " --manoeuvre " + manoeuvre + sea);
    EXPECT_EQ(a["metrics"], b["metrics"]) << manoeuvre;
    // A metric that was not reached, or not finite, is null in the JSON (cmd_simulate.cpp).
    for (const auto& [key, value] : a["metrics"].items()) {
      EXPECT_FALSE(value.is_null()) << manoeuvre << " " << key;
      for (const auto& element : value.is_array() ? value : nlohmann::json::array({value}))
        EXPECT_TRUE(element.is_number()) << manoeuvre << " " << key;
    }
    EXPECT_EQ(a["sea"]["significant_height_m"], 1.5);
  }
}

TEST(WavesCli, BuiltinScenariosRaoSetsAndSensorSuites) {
  const nlohmann::json s = run_json("scenarios");
  std::vector<std::string> names;
  for (const auto& e : s["scenarios"]) names.push_back(e["name"]);
  EXPECT_EQ(names, (std::vector<std::string>{"descent", "descent-obstacles", "mariana-trench",
                                             "poseidon"}));
  for (const std::string& n : names) {
    const CliResult shown = run_cli("scenarios " + n);
    ASSERT_EQ(shown.exit_code, 0) << shown.err;
    EXPECT_EQ(shown.out, read_text(KEELSON_SOURCE_DIR "/modeling/scenarios/" + n + ".yaml")) << n;
  }
  EXPECT_EQ(run_json("rao")["rao_sets"][0]["name"], "slender-body-airy");
  const nlohmann::json suites = run_json("sensors");
  EXPECT_EQ(suites["sensor_suites"][0]["name"], "seed000-suite");
  EXPECT_EQ(suites["sensor_suites"][0]["description"], "4 sensors: ins, dvl, emlog, gauge");
  EXPECT_EQ(run_json("sensors seed000-suite")["yaml"],
            read_text(KEELSON_SOURCE_DIR "/modeling/sensors/seed000-suite.yaml"));
  const CliResult unknown = run_cli("scenarios atlantis");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("'atlantis' is not a built-in scenario (descent, descent-obstacles, "
                             "mariana-trench, poseidon)"),
            std::string::npos)
      << unknown.err;
}

// Every refused option, with the message that names it. None of them leaves an output file.
TEST(WavesCli, BadOptionsNameTheOption) {
  const fs::path dir = temp_dir("bad");
  std::ofstream(dir / "bad-rao.yaml") << "name: x\nspeeds: [0]\nheadings_deg: [0]\n";
  std::ofstream(dir / "bad-sensors.yaml") << "origin: {latitude_deg: 95, longitude_deg: 0}\n";
  const std::string out = (dir / "run.csv").string(), nav = (dir / "nav.csv").string();
  const std::string rao = (dir / "bad-rao.yaml").string();
  const std::string sensors = (dir / "bad-sensors.yaml").string();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--hs -1", "--hs: the significant wave height must be a finite number >= 0 [m], got -1"},
      {"--hs 1 --sea-state 3", "--hs and --sea-state both give the wave height: use one"},
      {"--sea-state 9", "--sea-state: sea state 9 (phenomenal, H_s over 14 m)"},
      {"--sea-state 12", "--sea-state: sea state code 12 is not a WMO code"},
      {"--hs 1 --spectrum bretschneider",
       "--spectrum: expected pm, ittc or jonswap, got 'bretschneider'"},
      {"--hs 1 --spectrum ittc", "--period: the ittc spectrum needs a period (mean period T1 [s])"},
      {"--hs 1 --spectrum jonswap",
       "--period: the jonswap spectrum needs a period (peak period T_p [s])"},
      {"--hs 1 --period 7", "--period: the Pierson-Moskowitz spectrum is fixed by H_s alone"},
      {"--hs 1 --spectrum ittc --period -2", "--period: "},
      {"--hs 1 --gamma 2", "--gamma: only the jonswap spectrum has a peak enhancement factor"},
      {"--hs 1 --spectrum jonswap --period 8 --gamma 9", "--period/--gamma: "},
      {"--hs 1 --wave-components 0", "--wave-components: needs at least 1 component, got 0"},
      {"--spectrum ittc --period 6", "shape a sea: give its height with --hs or --sea-state"},
      {"--rao slender-body-airy", "shape a sea: give its height with --hs or --sea-state"},
      {"--hs 1 --rao nosuch",
       "--rao: 'nosuch' is neither a built-in RAO set (slender-body-airy) nor a readable file"},
      {"--hs 1 --rao " + rao, "--rao: " + rao + ":1: frequencies: missing"},
      {"--hs 1 --seed -3", "--seed: must be a non-negative integer"},
      {"--wind 5,0", "--wind: remus100 has no wind coefficients"},
      {"--g4-hs 2", "--g4-hs and --g4-coefficients set the G4 wave disturbance: add --g4"},
      {"--g4 --g4-hs 0", "--g4-hs: must be a positive significant wave height h13 [m], got 0"},
      {"--g4 --g4-coefficients 1,2,3", "--g4-coefficients: expected a,b,c,d, got '1,2,3'"},
      {"--g4 --g4-coefficients 1,2,3,x",
       "--g4-coefficients: 'x' is not a finite number (expected a,b,c,d)"},
      {"--sensor-config seed000-suite",
       "--sensor-config and --sensors-format describe the sensor file: add --sensors FILE"},
      {"--sensors " + nav + " --sensors-format xml",
       "--sensors-format: expected csv or binary, got 'xml'"},
      {"--sensors " + nav + " --sensor-config nosuch",
       "--sensor-config: 'nosuch' is neither a built-in sensor suite (seed000-suite) nor a "
       "readable file"},
      {"--sensors " + nav + " --sensor-config " + sensors,
       "--sensor-config: " + sensors + ":1: origin.latitude_deg: must lie strictly"},
  };
  for (const auto& [args, message] : cases) {
    const CliResult r = run_cli("simulate remus100 --t-final 1 --out " + out + " " + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
    EXPECT_FALSE(fs::exists(nav)) << args;
  }
  const std::vector<std::pair<std::string, std::string>> lifeboat = {
      {"--wind 5", "--wind: expected SPEED,FROM_DEG, got '5'"},
      {"--wind 5,north", "--wind: 'north' is not a finite number (expected SPEED,FROM_DEG)"},
      {"--wind -5,0", "--wind: the wind speed must not be negative [m/s]"},
      {"--g4",
       "--g4: the G4 wave disturbance acts in heave and pitch, which arun-lifeboat "
       "does not model"},
  };
  for (const auto& [args, message] : lifeboat) {
    const CliResult r = run_cli("simulate arun-lifeboat --t-final 1 " + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << "\n" << r.err;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace keelson::testing
