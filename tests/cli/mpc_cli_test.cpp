// `keelson mpc SPEC.yaml`: design, closed-loop evaluation, controller JSON, and bad input.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int exit_code;
  std::string out;
};

CliRun run_cli(const std::string& args) {
  const std::string cmd = std::string(KEELSON_CLI) + " " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (size_t n = fread(buf.data(), 1, buf.size(), pipe)) out.append(buf.data(), n);
  const int status = pclose(pipe);
  return {WEXITSTATUS(status), out};
}

fs::path write_spec(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "keelson_mpc_cli_test";
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return dir / name;
}

// A continuous double integrator (p'' = u) inline; the CLI discretises it at Ts.
const char* kSpec = R"(plant: {A: [[0, 1], [0, 0]], B: [[0], [1]], C: [[1, 0]], D: [[0]], Ts: 0}
Ts: 0.1
horizon: 30
weights: {output: [10], input: [1]}
bounds: {u_min: [-0.5], u_max: [0.5], y_max: [1.2]}
evaluate: {x0: [0, 0], reference: [1], steps: 300}
)";

TEST(MpcCli, DesignsEvaluatesAndWritesTheController) {
  const fs::path spec = write_spec("ok.yaml", kSpec);
  const fs::path out = spec.parent_path() / "controller.json";
  fs::remove(out);
  const CliRun r = run_cli("mpc " + spec.string() + " --json --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["horizon"], 30);
  // The closed loop settles on the reference (the discretised integrator has no offset).
  EXPECT_NEAR(j["evaluation"]["final_output"][0].get<double>(), 1.0, 1e-6);
  EXPECT_LE(j["evaluation"]["max_output_bound_violation"].get<double>(), 1e-9);
  EXPECT_EQ(j["evaluation"]["non_optimal_steps"], 0);
  const auto controller = nlohmann::json::parse(std::ifstream(out));
  EXPECT_EQ(controller["type"], "mpc");
  EXPECT_DOUBLE_EQ(controller["Ts"].get<double>(), 0.1);
  EXPECT_NEAR(controller["B"][0][0].get<double>(), 0.005, 1e-15);  // ZOH: Ts^2 / 2
  EXPECT_EQ(controller["qp"]["n"], 31);                            // 30 moves + 1 slack
  EXPECT_TRUE(controller["u_min"][0].is_number());
  EXPECT_TRUE(controller["y_min"][0].is_null());  // unbounded
}

TEST(MpcCli, BadSpecsExitWithCodeTwoAndTheCause) {
  std::string typo = kSpec;
  typo.replace(typo.find("horizon"), 7, "horizn");
  CliRun r = run_cli("mpc " + write_spec("typo.yaml", typo).string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("unknown key 'horizn'"), std::string::npos) << r.out;
  std::string no_ts = kSpec;
  no_ts.replace(no_ts.find("Ts: 0.1"), 7, "");
  r = run_cli("mpc " + write_spec("nots.yaml", no_ts).string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("give the sample time Ts"), std::string::npos) << r.out;
  r = run_cli("mpc /nonexistent/spec.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("cannot read"), std::string::npos) << r.out;
}

// A vehicle plant's controller is written with its operating point, and exports in the
// vehicle's own signals: REMUS 100's speed loop at 1.5 m/s, where the propeller turns at the trim
// of `keelson trim` (about 1461 rpm), within the vehicle file's absolute limits.
TEST(MpcCli, AVehiclePlantsControllerCarriesItsOperatingPoint) {
  const fs::path spec =
      write_spec("speed.yaml", R"(plant: {vehicle: remus100, speed: 1.5, subsystem: speed}
Ts: 0.1
horizon: 20
weights: {output: [100], input: [1e-6]}
bounds: {u_min: [-500], u_max: [200]}
)");
  const fs::path out = spec.parent_path() / "speed-mpc.json";
  fs::remove(out);
  const CliRun r = run_cli("mpc " + spec.string() + " --json --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const CliRun t = run_cli("trim remus100 --speed 1.5 --json");
  ASSERT_EQ(t.exit_code, 0) << t.out;
  const double n_trim = nlohmann::json::parse(t.out)["input"]["n"].get<double>();
  EXPECT_NEAR(n_trim, 1461.0, 1.0);
  const auto op = nlohmann::json::parse(std::ifstream(out))["operating_point"];
  EXPECT_EQ(op["vehicle"], "remus100");
  EXPECT_DOUBLE_EQ(op["speed"].get<double>(), 1.5);
  ASSERT_EQ(op["outputs"].size(), 1u);
  EXPECT_EQ(op["outputs"][0]["name"], "n");
  EXPECT_EQ(op["outputs"][0]["unit"], "rpm");
  EXPECT_NEAR(op["outputs"][0]["trim"].get<double>(), n_trim, 1e-6 * n_trim);
  // The design's limits about the trim, made absolute: trim - 500 and trim + 200 rpm.
  EXPECT_NEAR(op["outputs"][0]["min"].get<double>(), n_trim - 500.0, 1e-6 * n_trim);
  EXPECT_NEAR(op["outputs"][0]["max"].get<double>(), n_trim + 200.0, 1e-6 * n_trim);
  const fs::path exported = spec.parent_path() / "speed-export";
  fs::remove_all(exported);
  const CliRun e =
      run_cli("export " + out.string() + " --out " + exported.string() + " --namespace speed_mpc");
  ASSERT_EQ(e.exit_code, 0) << e.out;
  std::ifstream in(exported / "speed_mpc.hpp");
  const std::string header((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(header.find("Signals: ABSOLUTE"), std::string::npos) << header.substr(0, 2000);
  EXPECT_NE(header.find("n [rpm]: trim 1460.9"), std::string::npos) << header.substr(0, 2000);
}

}  // namespace
