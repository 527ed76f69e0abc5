// keelson export --hil (export/src/codegen_hil.cpp): the generated autopilot program compiles at
// the flags generated code promises, and, run as a separate process over loopback UDP, answers
// each heading sentence with the rudder order of the designed PID law. Oracle: the library's
// synthesis::PidController on the same samples, in deviations about the file's trim (the law the
// header's self-test checks the header against), mapped to the wire by hand: wire = -delta_r
// (SNAME), degrees, one decimal. The controller file is the heading PID of
// `keelson design examples/arun-lifeboat/spec.yaml` (controllers/pid-heading.json, copied).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "cli/cli_runner.hpp"
#include "export/compile_helpers.hpp"
#include "keelson/common/json_file.hpp"
#include "keelson/export/internal/steps.hpp"
#include "keelson/hil/link.hpp"
#include "keelson/hil/nmea.hpp"
#include "keelson/lti/lti_json.hpp"
#include "keelson/modeling/model.hpp"
#include "keelson/synthesis/pid_cascade_controller.hpp"
#include "keelson/synthesis/pid_controller.hpp"
#include "keelson/verification/controllers.hpp"
#include "support/scratch_dir.hpp"

namespace {

namespace fs = std::filesystem;
using namespace keelson::hil;
using keelson::testing::run_cli;

const std::string kController =
    std::string(KEELSON_SOURCE_DIR) + "/tests/hil/arun_pid_heading_controller.json";

class HilExport : public keelson::testing::ScratchDirTest {
 protected:
  // Exports with --hil and builds the program; the path of the binary.
  fs::path build() {
    const auto r = run_cli("export " + kController + " --out " + dir_.string() +
                           " --namespace heading_pid --hil");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const fs::path bin = dir_ / "autopilot";
    const auto c = keelson::testing::compile("g++", dir_ / "heading_pid_autopilot.cpp", bin);
    EXPECT_EQ(c.exit_code, 0) << c.out;
    return bin;
  }
};

// A free loopback UDP port (bound and released: the program binds it right after).
std::uint16_t free_port() {
  const UdpLink probe(parse_udp_endpoint("127.0.0.1:0"), parse_udp_endpoint("127.0.0.1:9"));
  return probe.local().port;
}

std::string read_sentence(Link& link, SentenceReader& reader) {
  for (int k = 0; k < 200; ++k)
    if (link.wait_readable(0.01))
      for (const std::string& s : reader.feed(link.read_available())) return s;
  return "";
}

TEST_F(HilExport, TheProgramAnswersHeadingsWithThePidRudderOrder) {
  const fs::path bin = build();
  for (const std::string cxx : {"clang++"})
    if (keelson::testing::have_compiler(cxx)) {
      const auto c = keelson::testing::compile(cxx, dir_ / "heading_pid_autopilot.cpp",
                                               dir_ / "autopilot-clang");
      EXPECT_EQ(c.exit_code, 0) << c.out;
    }
  UdpLink sim(parse_udp_endpoint("127.0.0.1:0"), parse_udp_endpoint("127.0.0.1:9"));
  const std::uint16_t port = free_port();
  sim.set_remote({0x7f000001, port});
  const int samples = 40;
  // The program in another process; its first line says it has bound its port.
  FILE* program =
      popen(("timeout 60 " + bin.string() + " --udp 127.0.0.1:" + std::to_string(port) + " " +
             to_string(sim.local()) + " --course 10 --samples " + std::to_string(samples) + " 2>&1")
                .c_str(),
            "r");
  ASSERT_NE(program, nullptr);
  char line[256] = {};
  ASSERT_NE(std::fgets(line, sizeof line, program), nullptr);
  ASSERT_NE(std::string(line).find("ready on UDP port " + std::to_string(port)), std::string::npos)
      << line;
  const nlohmann::json file = keelson::read_json_file(kController);
  nlohmann::json law = file;  // the designed law, in deviations (the trim is the export's)
  law.erase("operating_point");
  keelson::synthesis::PidController pid(
      keelson::synthesis::pid_controller_config_from_json(law, kController));
  const double u_trim = file["operating_point"]["outputs"][0]["trim"];
  SentenceReader reader;
  for (int k = 0; k < samples; ++k) {
    const double heading_deg = 0.5 * k;  // 0 .. 19.5 deg: no wrap
    sim.write(format_sentence(HdtData{heading_deg}, "II"));
    const std::string reply = read_sentence(sim, reader);
    const Parsed<RorData> ror = parse_sentence<RorData>(reply);
    if (!ror.ok()) keelson::testing::pclose_after_reading(program);
    ASSERT_TRUE(ror.ok()) << k << ": '" << reply << "'";
    // The wire carries heading_deg exactly (0.5 k has one decimal).
    const double du = pid.step(Eigen::VectorXd::Constant(1, 10.0 * M_PI / 180.0),
                               Eigen::VectorXd::Constant(1, heading_deg * M_PI / 180.0))[0];
    const double expected_wire_deg = -(u_trim + du) * 180.0 / M_PI;
    EXPECT_NEAR(ror.value.starboard_deg, expected_wire_deg, 0.05 + 1e-9) << k;
    EXPECT_TRUE(ror.value.starboard_valid);
  }
  EXPECT_EQ(keelson::testing::pclose_after_reading(program), 0);  // it stops after --samples
}

// --seed: $MAMOD in, the seed's two bytes out (Browning 1990, ch. 9.01): the rudder byte
// 0 1 RR VVVV drives towards the PID's order (wire = -delta_r) at the eighths of the servo's
// 10 deg/s that reach it in one 0.1 s sample (1 deg at 8/8), brake when none; the course-error
// byte 1 D EEEEEE has the course minus the heading in whole degrees. Bytes computed by hand from
// the library PID's order, not with the codec.
TEST_F(HilExport, SeedRepliesAreTheTwoBytesOfTheOrder) {
  const fs::path bin = build();
  UdpLink sim(parse_udp_endpoint("127.0.0.1:0"), parse_udp_endpoint("127.0.0.1:9"));
  const std::uint16_t port = free_port();
  sim.set_remote({0x7f000001, port});
  const int samples = 12;
  FILE* program =
      popen(("timeout 60 " + bin.string() + " --udp 127.0.0.1:" + std::to_string(port) + " " +
             to_string(sim.local()) + " --seed --servo-max-rate 10 --course 10 --samples " +
             std::to_string(samples) + " 2>&1")
                .c_str(),
            "r");
  ASSERT_NE(program, nullptr);
  char line[256] = {};
  ASSERT_NE(std::fgets(line, sizeof line, program), nullptr);
  nlohmann::json law = keelson::read_json_file(kController);
  const double u_trim = law["operating_point"]["outputs"][0]["trim"];
  law.erase("operating_point");
  keelson::synthesis::PidController pid(
      keelson::synthesis::pid_controller_config_from_json(law, kController));
  for (int k = 0; k < samples; ++k) {
    const double heading_deg = 4.0 * k, rudder_wire_deg = -2.0 + 0.5 * k;  // 0..44, -2..3.5
    char mod[64];
    std::snprintf(mod, sizeof mod, "$MAMOD,%05.1f,T,%04.1f,%c\r\n", heading_deg,
                  std::fabs(rudder_wire_deg), rudder_wire_deg < 0 ? 'L' : 'R');
    sim.write(mod);
    std::string reply;
    for (int w = 0; w < 200 && reply.size() < 2; ++w)
      if (sim.wait_readable(0.01)) reply += sim.read_available();
    ASSERT_EQ(reply.size(), 2u) << k;
    const double du = pid.step(Eigen::VectorXd::Constant(1, 10.0 * M_PI / 180.0),
                               Eigen::VectorXd::Constant(1, heading_deg * M_PI / 180.0))[0];
    const double error_deg = -(u_trim + du) * 180.0 / M_PI - rudder_wire_deg;
    const long eighths = std::min(8L, std::lround(std::fabs(error_deg) * 8.0));
    const int direction = eighths == 0 ? 3 : (error_deg > 0 ? 2 : 1);  // brake, stbd, port
    EXPECT_EQ(static_cast<unsigned char>(reply[0]), 0x40 | (direction << 4) | eighths) << k;
    const long course_error = std::min(63L, std::lround(std::fabs(10.0 - heading_deg)));
    const int side = 10.0 - heading_deg > 0 && course_error > 0 ? 0x40 : 0;
    EXPECT_EQ(static_cast<unsigned char>(reply[1]), 0x80 | side | course_error) << k;
  }
  EXPECT_EQ(keelson::testing::pclose_after_reading(program), 0);
}

TEST_F(HilExport, BadArgumentsAndALinkThatDoesNotOpenExitTwo) {
  const fs::path bin = build();
  auto r = keelson::testing::run_command(bin.string() + " --course 10");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("give --udp or --serial"), std::string::npos) << r.out;
  r = keelson::testing::run_command(bin.string() + " --udp 127.0.0.1 127.0.0.1:1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("--udp: expected LOCAL and REMOTE"), std::string::npos) << r.out;
  r = keelson::testing::run_command(bin.string() + " --serial /dev/ttyKEELSON9 4800");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("cannot open serial device /dev/ttyKEELSON9: No such file or directory"),
            std::string::npos)
      << r.out;
  r = keelson::testing::run_command(bin.string() + " --udp 127.0.0.1:1 127.0.0.1:2 --seed");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("--seed steers a rudder servo: give --servo-max-rate"), std::string::npos);
}

// ---- the other controller kinds: each program, fed scripted sentences, against the library ----

const std::string kExportDir = std::string(KEELSON_SOURCE_DIR) + "/tests/export/";

nlohmann::json without_operating_point(nlohmann::json j) {
  j.erase("operating_point");
  return j;
}

// The wire's rudder order of the absolute command u [rad]: -u (SNAME) in degrees.
double wire_deg(double u) {
  return -u * 180.0 / M_PI;
}

class HilExportKinds : public HilExport {
 protected:
  // Exports `file` with --hil as namespace `ns`, builds the program with g++ at the strict flags,
  // starts it on loopback UDP (--course 1, `samples` samples) and, for each sample, sends its
  // sentences and reads the ROR reply: the wire's rudder orders [deg].
  std::vector<double> orders(const std::string& file, const std::string& ns,
                             const std::vector<std::vector<std::string>>& samples) {
    const auto e = run_cli("export " + kExportDir + file + " --out " + dir_.string() +
                           " --namespace " + ns + " --hil");
    EXPECT_EQ(e.exit_code, 0) << e.err;
    const fs::path bin = dir_ / (ns + "_program");
    const auto c = keelson::testing::compile("g++", dir_ / (ns + "_autopilot.cpp"), bin);
    EXPECT_EQ(c.exit_code, 0) << c.out;
    UdpLink sim(parse_udp_endpoint("127.0.0.1:0"), parse_udp_endpoint("127.0.0.1:9"));
    const std::uint16_t port = free_port();
    sim.set_remote({0x7f000001, port});
    FILE* program =
        popen(("timeout 60 " + bin.string() + " --udp 127.0.0.1:" + std::to_string(port) + " " +
               to_string(sim.local()) + " --course 1 --samples " + std::to_string(samples.size()) +
               " 2>&1")
                  .c_str(),
              "r");
    EXPECT_NE(program, nullptr);
    char line[256] = {};
    EXPECT_NE(std::fgets(line, sizeof line, program), nullptr);
    SentenceReader reader;
    std::vector<double> out;
    for (const auto& sentences : samples) {
      for (const std::string& sentence : sentences) sim.write(sentence);
      const Parsed<RorData> ror = parse_sentence<RorData>(read_sentence(sim, reader));
      if (!ror.ok()) break;
      out.push_back(ror.value.starboard_deg);
    }
    EXPECT_EQ(keelson::testing::pclose_after_reading(program), 0);
    EXPECT_EQ(out.size(), samples.size());
    return out;
  }
};

// The library's discrete state-space controller on the deviations e (the file's A, B, C, D):
// u = C x + D e, x+ = A x + B e; no output reaches a limit here (checked), so the anti-windup
// term L (u - v) is zero and the header's law is this one.
struct StateSpaceLaw {
  keelson::lti::StateSpace k;
  Eigen::VectorXd x;
  explicit StateSpaceLaw(const std::string& file)
      : k(keelson::lti::lti_from_json(keelson::read_json_file(kExportDir + file), file)),
        x(Eigen::VectorXd::Zero(k.num_states())) {}
  double step(const Eigen::VectorXd& e) {
    const Eigen::VectorXd u = k.C * x + k.D * e;
    x = k.A * x + k.B * e;
    return u[0];
  }
};

double trim_of(const std::string& file, const char* group, std::size_t i) {
  return keelson::read_json_file(kExportDir + file)["operating_point"][group][i]["trim"];
}

constexpr double kLimit = 0.23736477827122882;  // REMUS 100 rudder limit [rad]
constexpr double kCourse = M_PI / 180.0;        // --course 1 [rad]

// H-infinity (state space, input e_psi = psi_ref - psi): HDT only; headings 0 .. 1.9 deg.
TEST_F(HilExportKinds, HinfProgramEqualsTheLibraryLawOnTheErrorOfTheCourse) {
  const std::string file = "abs_hinf_heading_controller.json";
  std::vector<std::vector<std::string>> samples;
  for (int k = 0; k < 20; ++k) samples.push_back({format_sentence(HdtData{0.1 * k}, "II")});
  const std::vector<double> got = orders(file, "hinf_heading", samples);
  StateSpaceLaw law(file);
  const double u_trim = trim_of(file, "outputs", 0);
  for (std::size_t k = 0; k < got.size(); ++k) {
    const double psi = parse_sentence<HdtData>(samples[k][0]).value.heading_deg * M_PI / 180.0;
    const double u = u_trim + law.step(Eigen::VectorXd::Constant(1, kCourse - psi));
    ASSERT_LT(std::fabs(u), kLimit) << k;                // unsaturated: the oracle holds
    EXPECT_NEAR(got[k], wire_deg(u), 0.05 + 1e-9) << k;  // ROR's one decimal
  }
}

// LQR with integral action (state space, inputs v, r, psi, psi_ref): v over ground from VTG
// (speed 5.4 km/h = 1.5 m/s, course over ground 3 deg right of the heading: v = 1.5 sin 3 deg),
// r from ROT (0.5 k deg/min), psi from HDT.
TEST_F(HilExportKinds, LqrProgramEqualsTheLibraryLawOnVtgRotAndHdt) {
  const std::string file = "abs_lqr_heading_controller.json";
  std::vector<std::vector<std::string>> samples;
  for (int k = 0; k < 20; ++k) {
    const double heading = 0.1 * k;
    VtgData v;
    v.course_true_deg = heading + 3.0;
    v.speed_knots = 2.9;  // 5.4 km/h is 2.916 kn: the program reads the km/h field
    v.speed_kmh = 5.4;
    samples.push_back({format_sentence(v, "II"), format_sentence(RotData{0.5 * k, true}, "II"),
                       format_sentence(HdtData{heading}, "II")});
  }
  const std::vector<double> got = orders(file, "lqr_heading", samples);
  // The library's LQR with integral action (the loop `keelson design` verifies): u = -K [v, r,
  // psi - psi_ref, xi], xi the forward-Euler sum of psi - psi_ref, K = -D of the file (as
  // tests/export/absolute_signals_test.cpp), in deviations about the file's trims.
  const keelson::lti::StateSpace gain =
      keelson::lti::lti_from_json(keelson::read_json_file(kExportDir + file), file);
  const keelson::modeling::Model remus = keelson::modeling::load_model("remus100");
  keelson::verification::ClosedLoopSetup setup;
  setup.model = &remus;
  setup.measured = {"v", "r", "psi"};
  setup.tracked = {"psi"};
  setup.commanded = {"delta_r"};
  keelson::verification::StateFeedback law(-gain.D, gain.Ts, setup, {"psi"});
  const double u_trim = trim_of(file, "outputs", 0);
  for (std::size_t k = 0; k < got.size(); ++k) {
    const double psi = 0.1 * static_cast<double>(k) * M_PI / 180.0;
    const double r = 0.5 * static_cast<double>(k) * M_PI / 180.0 / 60.0;
    const double v = 1.5 * std::sin(3.0 * M_PI / 180.0);
    const Eigen::Vector3d y(v - trim_of(file, "measurements", 0),
                            r - trim_of(file, "measurements", 1),
                            psi - trim_of(file, "measurements", 2));
    const double u =
        u_trim +
        law.step(Eigen::VectorXd::Constant(1, kCourse - trim_of(file, "references", 0)), y)[0];
    ASSERT_LT(std::fabs(u), kLimit) << k;
    EXPECT_NEAR(got[k], wire_deg(u), 0.05 + 1e-9) << k;
  }
}

// The heading PID cascade (outer psi, inner r): HDT and ROT; the library's PidCascadeController
// in deviations about the file's trims.
TEST_F(HilExportKinds, CascadeProgramEqualsTheLibraryCascadeOnHdtAndRot) {
  const std::string file = "abs_pid_heading_controller.json";
  std::vector<std::vector<std::string>> samples;
  // Headings about the course (0.9, 1.0, 1.1 deg) and small rates: the order stays inside the
  // rudder limit, where the library and the header agree without the anti-windup's share.
  const auto heading = [](int k) { return 1.0 + 0.1 * (k % 3 - 1); };
  const auto rate = [](int k) { return 0.2 * (k % 5 - 2); };  // [deg/min]
  for (int k = 0; k < 20; ++k)
    samples.push_back({format_sentence(RotData{rate(k), true}, "II"),
                       format_sentence(HdtData{heading(k)}, "II")});
  const std::vector<double> got = orders(file, "cascade_heading", samples);
  keelson::synthesis::PidCascadeController cascade(keelson::synthesis::pid_cascade_config_from_json(
      without_operating_point(keelson::read_json_file(kExportDir + file)), file));
  const double u_trim = trim_of(file, "outputs", 0);
  for (std::size_t k = 0; k < got.size(); ++k) {
    const double psi = heading(static_cast<int>(k)) * M_PI / 180.0;
    const double r = rate(static_cast<int>(k)) * M_PI / 180.0 / 60.0;
    const double u = u_trim + cascade.step(kCourse - trim_of(file, "references", 0),
                                           psi - trim_of(file, "measurements", 0),
                                           r - trim_of(file, "measurements", 1));
    ASSERT_LT(std::fabs(u), kLimit) << k;
    EXPECT_NEAR(got[k], wire_deg(u), 0.05 + 1e-9) << k;
  }
  // $MAMOD carries no rate of turn: --seed is refused for this controller.
  const auto r = keelson::testing::run_command((dir_ / "cascade_heading_program").string() +
                                               " --udp 127.0.0.1:1 127.0.0.1:2 --seed "
                                               "--servo-max-rate 10");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("--seed: $MAMOD carries the heading and the rudder angle only"),
            std::string::npos)
      << r.out;
}

// The heading MPC (plant states v, r, psi, measured by its observer; the course held over the
// horizon): VTG, ROT and HDT as for the LQR; the library's verification::ModelPredictive (the
// MPC and its observer, the loop `keelson design` verifies; r held), in deviations.
TEST_F(HilExportKinds, MpcProgramEqualsTheLibraryMpcOnVtgRotAndHdt) {
  const std::string file = "abs_mpc_heading_controller.json";
  std::vector<std::vector<std::string>> samples;
  for (int k = 0; k < 20; ++k) {
    VtgData v;
    v.course_true_deg = 0.1 * k + 3.0;
    v.speed_knots = 2.9;
    v.speed_kmh = 5.4;
    samples.push_back({format_sentence(v, "II"), format_sentence(RotData{0.5 * k, true}, "II"),
                       format_sentence(HdtData{0.1 * k}, "II")});
  }
  const std::vector<double> got = orders(file, "mpc_heading", samples);
  const keelson::exporting::MpcLoop loop = keelson::exporting::read_mpc_loop(
      without_operating_point(keelson::read_json_file(kExportDir + file)), file);
  const keelson::modeling::Model remus = keelson::modeling::load_model("remus100");
  keelson::verification::ClosedLoopSetup setup;
  setup.model = &remus;
  setup.measured = {"v", "r", "psi"};
  setup.tracked = {"psi"};
  setup.commanded = {"delta_r"};
  keelson::verification::ModelPredictive law(loop.mpc, setup, false, loop.observer);
  const double u_trim = trim_of(file, "outputs", 0);
  for (std::size_t k = 0; k < got.size(); ++k) {
    const double psi = 0.1 * static_cast<double>(k) * M_PI / 180.0;
    const double r = 0.5 * static_cast<double>(k) * M_PI / 180.0 / 60.0;
    const double v = 1.5 * std::sin(3.0 * M_PI / 180.0);
    const Eigen::Vector3d y(v - trim_of(file, "measurements", 0),
                            r - trim_of(file, "measurements", 1),
                            psi - trim_of(file, "measurements", 2));
    const double u =
        u_trim +
        law.step(Eigen::VectorXd::Constant(1, kCourse - trim_of(file, "references", 0)), y)[0];
    ASSERT_LT(std::fabs(u), kLimit) << k;
    EXPECT_NEAR(got[k], wire_deg(u), 0.05 + 1e-9) << k;
  }
}

// Refused by name, exit 2, nothing written: a cascade on depth (no sentence carries z), a speed
// LQR (the program sets no speed reference), an MPC without an observer.
TEST_F(HilExportKinds, WhatTheSentencesCannotFeedIsRefusedByName) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"mpc_depth_controller.json", "--hil: the program feeds an MPC through its observer"},
      {"abs_pid_depth_controller.json",
       "--hil: measurement 'z' is not carried by the sentences of a HIL run"},
      {"abs_lqr_speed_controller.json", "--hil: reference 'u_ref': the program sets a course"},
  };
  for (const auto& [file, expected] : cases) {
    const auto r =
        run_cli("export " + kExportDir + file + " --out " + (dir_ / "x").string() + " --hil");
    EXPECT_EQ(r.exit_code, 2) << file;
    EXPECT_NE(r.err.find(expected), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "x")) << file;
  }
}

}  // namespace
