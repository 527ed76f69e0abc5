// `keelson hinf SPEC.yaml` (docs/design-specs.md): weights from specifications, a vehicle plant
// (trim + linearisation + subsystem), weight selection, order reduction, and bad specs with the
// messages that name the file, line and field.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"

namespace {

namespace fs = std::filesystem;
using keelson::testing::run_cli;
using keelson::testing::run_json;
using nlohmann::json;

fs::path dir() {
  const fs::path d =
      fs::temp_directory_path() / ("keelson_hinf_spec_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

fs::path write(const std::string& name, const std::string& text) {
  std::ofstream(dir() / name) << text;
  return dir() / name;
}

// Skogestad & Postlethwaite (2005) Example 2.11: G = 200 / ((10 s + 1)(0.05 s + 1)^2),
// W_S = (s/1.5 + 10) / (s + 1e-3), W_U = 1; gamma about 1.37.
const char* kSpExample = R"(plant: {num: [200], den: [0.025, 1.0025, 10.1, 1]}
weights:
  W_S: {M_S: 1.5, w_BS: 10, A_S: 1e-4}
  W_U: 1
)";

TEST(HinfSpecCli, SkogestadPostlethwaiteExampleFromSpecifications) {
  const json j = run_json("hinf " + write("sp.yaml", kSpExample).string());
  EXPECT_NEAR(j["gamma"].get<double>(), 1.37, 0.01);  // SP 2005, Example 2.11
  EXPECT_DOUBLE_EQ(j["norms"]["closed_loop"].get<double>(), j["gamma"].get<double>());
  EXPECT_TRUE(j["margins"]["closed_loop_stable"].get<bool>());
  EXPECT_EQ(j["weights"]["W_S"]["M_S"], 1.5);
  // Second path: the same weights given as model files to the flag form.
  write("g.json", R"({"num": [200], "den": [0.025, 1.0025, 10.1, 1]})");
  write("ws.json", R"({"num": [0.6666666666666666, 10], "den": [1, 1e-3]})");
  const json f = run_json("hinf --plant " + (dir() / "g.json").string() + " --ws " +
                          (dir() / "ws.json").string() + " --wu " + write("wu.json", "1").string());
  EXPECT_NEAR(f["gamma"].get<double>(), j["gamma"].get<double>(), 1e-9);
}

TEST(HinfSpecCli, WeightSelectionAndReduction) {
  const std::string spec = R"(plant: {num: [200], den: [0.025, 1.0025, 10.1, 1]}
weights:
  W_S: {M_S: 1.5, A_S: 1e-4}
  W_U: {max_gain: 1}
select_bandwidth: {w_min: 0.1, w_max: 100}
reduce_order: 3
)";
  const json j = run_json("hinf " + write("select.yaml", spec).string());
  const double w = j["weight_selection"]["w_BS"].get<double>();
  EXPECT_GT(w, 0.1);
  EXPECT_LT(w, 10.0);  // at w_BS = 10 the optimum is 1.37 > 1
  EXPECT_LE(j["reduction"]["gamma_full_order"].get<double>(), 1.0);
  EXPECT_EQ(j["controller"]["A"].size(), 3u);
  EXPECT_EQ(j["reduction"]["full_order"], 4);
  // The reduced controller cannot beat the optimum of the full-order problem.
  EXPECT_GE(j["gamma"].get<double>(), j["gamma_lower"].get<double>() * (1 - 1e-6));
}

// REMUS 100 diving at 1.5 m/s, depth loop delta_s -> z, with the plant from the vehicle.
const char* kRemus = R"(plant:
  vehicle: remus100
  speed: 1.5
  depth: 10
  subsystem: diving
  outputs: [z]
pole_shift: 1e-4
weights:
  W_S: {M_S: 2, w_BS: 0.2, A_S: 1e-4}
  W_U: {max_gain: 10}
)";

TEST(HinfSpecCli, RemusDivingFromTheVehicle) {
  const fs::path out = dir() / "K.json";
  fs::remove(out);
  const json j =
      run_json("hinf " + write("remus.yaml", kRemus).string() + " --out " + out.string());
  EXPECT_EQ(j["plant"]["vehicle"], "remus100");
  EXPECT_LT(j["plant"]["trim"]["residual_norm"].get<double>(), 1e-6);
  EXPECT_EQ(j["plant"]["state_space"]["states"], json({"w", "q", "theta", "z"}));
  EXPECT_EQ(j["plant"]["state_space"]["outputs"], json({"z"}));
  for (const auto& p : j["closed_loop_poles"]) EXPECT_LT(p[0].get<double>(), 0.0) << p;
  EXPECT_TRUE(j["margins"]["closed_loop_stable"].get<bool>());
  EXPECT_GT(j["margins"]["phase_margin_deg"].get<double>(), 0.0);
  const json K = json::parse(std::ifstream(out));
  EXPECT_EQ(K, j["controller"]);
  EXPECT_EQ(K["inputs"], json({"e_z"}));
  EXPECT_EQ(K["outputs"], json({"delta_s"}));
  // The vehicle's trim goes with the controller (docs/export.md, "Signals"): the fin's trim is
  // that of `keelson trim`, the depth error's is 0; H-infinity sets no limits of its own.
  const json trim = run_json("trim remus100 --speed 1.5 --depth 10");
  const json& op = K["operating_point"];
  EXPECT_DOUBLE_EQ(op["depth"].get<double>(), 10.0);
  ASSERT_EQ(op["outputs"].size(), 1u);
  EXPECT_EQ(op["outputs"][0]["name"], "delta_s");
  EXPECT_EQ(op["outputs"][0]["unit"], "rad");
  EXPECT_NEAR(op["outputs"][0]["trim"].get<double>(), trim["input"]["delta_s"].get<double>(),
              1e-12);
  EXPECT_TRUE(op["outputs"][0]["min"].is_null());
  EXPECT_EQ(op["measurements"], json::parse(R"([{"name": "e_z", "unit": "m", "trim": 0.0}])"));
  const fs::path exported = dir() / "K-export";
  fs::remove_all(exported);
  run_json("export " + out.string() + " --out " + exported.string() +
           " --namespace depth_hinf --Ts 0.05");
  std::ifstream in(exported / "depth_hinf.hpp");
  const std::string header((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(header.find("Signals: ABSOLUTE"), std::string::npos) << header.substr(0, 2000);
}

TEST(HinfSpecCli, IntegratingPlantWithoutPoleShiftIsNamed) {
  std::string spec = kRemus;
  spec.replace(spec.find("pole_shift: 1e-4\n"), 17, "");
  const auto r = run_cli("hinf " + write("a4.yaml", spec).string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("assumption A4 fails"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("spec: pole_shift"), std::string::npos) << r.err;
}

void expect_bad(const std::string& name, const std::string& spec, const std::string& message) {
  const auto r = run_cli("hinf " + write(name, spec).string());
  EXPECT_EQ(r.exit_code, 2) << name;
  EXPECT_NE(r.err.find(message), std::string::npos) << name << ": " << r.err;
  EXPECT_TRUE(r.out.empty()) << name;
}

TEST(HinfSpecCli, BadSpecsNameFileLineAndField) {
  const std::string file = (dir() / "unknown.yaml").string();
  expect_bad("unknown.yaml", std::string(kSpExample) + "tolerence: 1e-3\n",
             file + ":5: tolerence: unknown key 'tolerence'");
  expect_bad("missing.yaml", "weights: {W_S: 2, W_U: 1}\n", "plant: missing");
  expect_bad("weight_key.yaml",
             "plant: {num: [1], den: [1, 1]}\nweights:\n  W_S: {M_S: 2, w_B: 1, A_S: 1e-4}\n",
             ":3: weights.W_S.w_B: unknown key 'w_B'");
  expect_bad("weight_value.yaml",
             "plant: {num: [1], den: [1, 1]}\nweights:\n  W_S: {M_S: 0.5, w_BS: 1, A_S: 1e-4}\n",
             ":3: weights.W_S: performance_weight: M_S must be > 1");
  expect_bad("weight_file.yaml", "plant: {num: [1], den: [1, 1]}\nweights: {W_S: nosuch.json}\n",
             ":2: weights.W_S:");
  expect_bad("weight_number.yaml",
             "plant: {num: [1], den: [1, 1]}\nweights:\n  W_S: {M_S: two, w_BS: 1, A_S: 1e-4}\n",
             "weights.W_S.M_S: 'two' is not a number");
  expect_bad("vehicle.yaml", "plant: {vehicle: remus100, sped: 1.5}\nweights: {W_S: 1}\n",
             "plant.sped: unknown key 'sped'");
  expect_bad("subsystem.yaml",
             "plant: {vehicle: remus100, speed: 1.5, subsystem: yaw}\nweights: {W_S: 1}\n",
             ":1: plant.subsystem: unknown subsystem 'yaw'");
  expect_bad("select.yaml", std::string(kSpExample) + "select_bandwidth: {w_min: 0.1}\n",
             "select_bandwidth.w_max: missing");
}

}  // namespace
