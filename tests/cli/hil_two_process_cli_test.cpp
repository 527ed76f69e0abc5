// The two-process HIL test (issue 26, item 5): the Arun lifeboat of examples/arun-lifeboat
// (`keelson hil`, its trim, current and wind, the heading-changes scenario: hold 0 deg, turn to
// 30 deg from t = 10 s) against its exported PID heading autopilot (`keelson export --hil`) in
// ANOTHER PROCESS, over loopback UDP and over a pseudo-terminal at 38400 baud.
//
// Oracle: the in-process verification run (verification::run_closed_loop, the loop `keelson
// design` verifies) with the library's synthesis::PidController, its heading and rudder order
// rounded as the wire rounds them (0.1 deg, through the codec). The run is exact in model time:
// the wall clock decides only whether a reply makes its cycle (reply_wait), and every one must
// (replies_missing = 0), so latency and jitter do not enter the track. What remains is the
// generated header against the library PID (its self-test: 1e-12) and the last bits of the
// degree/radian conversions: tolerance 1e-9 rad and m/s on every state. Without the rounding
// in the oracle the tracks differ by up to 0.05 deg of heading (the wire's half step), which
// the last test states.
// The seed protocol ($MAMOD out, the two reply bytes into the runner's rudder servo) runs the same
// course change against the program's --seed mode, compared with the servo loop in process.
// Cost: 20 s of model time at 5 times real time, three times (4 s each), plus one g++ build
// (~3 s) per test.
// HilWaves (below): course keeping in waves on the REMUS 100 (why not the lifeboat: there), 4 s
// and one build.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "cli/cli_runner.hpp"
#include "export/compile_helpers.hpp"
#include "keelson/common/format.hpp"
#include "keelson/common/json_file.hpp"
#include "keelson/hil/link.hpp"
#include "keelson/hil/nmea.hpp"
#include "keelson/hil/rudder_servo.hpp"
#include "keelson/modeling/simulation.hpp"
#include "keelson/studies/design_study.hpp"
#include "keelson/synthesis/pid_cascade_controller.hpp"
#include "keelson/synthesis/pid_controller.hpp"
#include "keelson/verification/closed_loop.hpp"
#include "support/scratch_dir.hpp"

namespace {

namespace fs = std::filesystem;
using namespace keelson::hil;
using keelson::testing::run_cli;

const std::string kSource = KEELSON_SOURCE_DIR;
const std::string kController = kSource + "/tests/hil/arun_pid_heading_controller.json";
const std::string kDesign = kSource + "/examples/arun-lifeboat/spec.yaml";
constexpr double kDuration = 20.0, kTs = 0.1;
constexpr long kCycles = 201;  // t = 0, 0.1, ..., 20

std::string read_file(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::uint16_t free_port() {
  const UdpLink probe(parse_udp_endpoint("127.0.0.1:0"), parse_udp_endpoint("127.0.0.1:9"));
  return probe.local().port;
}

double wire_heading_continuous(double psi) {
  const double deg = psi * 180.0 / M_PI;
  const double wrapped = std::fmod(std::fmod(deg, 360.0) + 360.0, 360.0);
  const double h = parse_sentence<HdtData>(format_sentence(HdtData{wrapped})).value.heading_deg;
  return (h + 360.0 * std::round((deg - h) / 360.0)) * M_PI / 180.0;
}

double wire_rudder(double delta_r) {
  const double wire = parse_sentence<RorData>(format_sentence(RorData{-delta_r * 180.0 / M_PI}))
                          .value.starboard_deg;
  return -wire * M_PI / 180.0;
}

// The PID law as the autopilot program runs it, in process: on the wire's heading, its order
// rounded as ROR carries it (`quantise` false: the exact law).
class WirePid final : public keelson::verification::SampledController {
 public:
  WirePid(const keelson::synthesis::PidControllerConfig& cfg, double u_trim, bool quantise)
      : pid_(cfg), u_trim_(u_trim), quantise_(quantise) {}
  double sample_time() const override { return kTs; }
  Eigen::VectorXd step(const Eigen::VectorXd& r, const Eigen::VectorXd& y) override {
    // The trims of psi and psi_ref are 0 (controllers/pid-heading.json): y and r are absolute.
    const double psi = quantise_ ? wire_heading_continuous(y[0]) : y[0];
    const double u = u_trim_ + pid_.step(r, Eigen::VectorXd::Constant(1, psi))[0];
    return Eigen::VectorXd::Constant(1, (quantise_ ? wire_rudder(u) : u) - u_trim_);
  }

 private:
  keelson::synthesis::PidController pid_;
  double u_trim_;
  bool quantise_;
};

// Reads the runner's --track CSV: rows of (t, states...).
std::vector<std::vector<double>> read_track(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream s(line);
    for (std::string cell; std::getline(s, cell, ',');) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

class HilTwoProcess : public keelson::testing::ScratchDirTest {
 protected:
  void SetUp() override {
    ScratchDirTest::SetUp();
    const auto e = run_cli("export " + kController + " --out " + dir_.string() +
                           " --namespace heading_pid --hil");
    ASSERT_EQ(e.exit_code, 0) << e.err;
    program_ = dir_ / "autopilot";
    const auto c = keelson::testing::compile("g++", dir_ / "heading_pid_autopilot.cpp", program_);
    ASSERT_EQ(c.exit_code, 0) << c.out;
    study_ = std::make_unique<keelson::studies::DesignStudy>(kDesign);
    world_ = study_->scenario_world("heading-changes");
    // The scenario's course at every sample as the program's knots (linear in between: the
    // profile is piecewise linear, so the samples carry it exactly).
    std::ofstream course(dir_ / "course.txt");
    for (long k = 0; k <= kCycles; ++k) {
      const double t = static_cast<double>(k) * kTs;
      course << keelson::format_double(t) << " "
             << keelson::format_double(world_.heading_reference(t) * 180.0 / M_PI) << "\n";
    }
  }

  std::string spec(const std::string& link,
                   const std::string& protocol = "protocol: nmea\nnmea: {sentences: [HDT]}") const {
    return write("hil.yaml", "design: " + kDesign + "\nscenario: heading-changes\n" + protocol +
                                 "\nlink: " + link +
                                 "\norigin: {latitude_deg: 50.3667, longitude_deg: -4.1333}\n"
                                 "duration: 20\ntime_factor: 0.2\nreply_wait: 0.015\n"
                                 "deadlines: {late_tolerance: 0.01, miss_budget: 20}\n");
  }

  std::string autopilot(const std::string& link, const std::string& extra = "") const {
    return "timeout 60 " + program_.string() + " " + link + extra + " --course-file " +
           (dir_ / "course.txt").string() + " --samples " + std::to_string(kCycles) + " 2>&1";
  }

  keelson::verification::ClosedLoopRun in_process(bool quantise) const {
    keelson::verification::ClosedLoopSetup s;
    s.model = world_.model;
    s.x_trim = world_.trim.x;
    s.u_trim = world_.trim.u;
    s.x0 = world_.x0;
    s.measured = {"psi"};
    s.tracked = {"psi"};
    s.commanded = {"delta_r"};
    s.reference = [this](double t) {
      return Eigen::VectorXd::Constant(1, world_.heading_reference(t));
    };
    s.t_final = kDuration;
    s.dt = world_.dt;
    s.environment = world_.environment;
    nlohmann::json law = keelson::read_json_file(kController);
    law.erase("operating_point");
    WirePid pid(keelson::synthesis::pid_controller_config_from_json(law, kController),
                world_.trim.u[world_.model->input_index("delta_r")], quantise);
    return keelson::verification::run_closed_loop(s, pid);
  }

  // The runner's track against the in-process run; the largest difference of any state.
  double compare(const fs::path& track, const keelson::verification::ClosedLoopRun& ref) const {
    const auto rows = read_track(track);
    EXPECT_EQ(rows.size(), ref.trajectory.size());
    double worst = 0.0;
    for (std::size_t k = 0; k < std::min(rows.size(), ref.trajectory.size()); ++k) {
      EXPECT_NEAR(rows[k][0], ref.trajectory.t[k], 1e-12);
      for (Eigen::Index i = 0; i < ref.trajectory.x[k].size(); ++i)
        worst = std::max(
            worst, std::fabs(rows[k][static_cast<std::size_t>(i) + 1] - ref.trajectory.x[k][i]));
    }
    return worst;
  }

  void expect_summary(const fs::path& summary) const {
    const nlohmann::json j = keelson::read_json_file(summary.string());
    EXPECT_EQ(j["cycles"], kCycles);
    EXPECT_EQ(j["replies_missing"], 0) << "a reply took longer than reply_wait on this machine";
    EXPECT_EQ(j["commands_applied"], kCycles);
    std::printf(
        "[ figures  ] lateness median %.3g s p99 %.3g s max %.3g s; reply latency median "
        "%.3g s p99 %.3g s max %.3g s\n",
        j["lateness_s"]["median"].get<double>(), j["lateness_s"]["p99"].get<double>(),
        j["lateness_s"]["max"].get<double>(), j["reply_latency_s"]["median"].get<double>(),
        j["reply_latency_s"]["p99"].get<double>(), j["reply_latency_s"]["max"].get<double>());
  }

  keelson::modeling::Trajectory seed_in_process() const;

  fs::path program_;
  std::unique_ptr<keelson::studies::DesignStudy> study_;
  keelson::studies::ScenarioWorld world_;
};

TEST_F(HilTwoProcess, CourseChangeOverUdpEqualsTheInProcessRun) {
  const std::uint16_t pilot = free_port(), sim = free_port();
  FILE* p = popen(
      autopilot("--udp 127.0.0.1:" + std::to_string(pilot) + " 127.0.0.1:" + std::to_string(sim))
          .c_str(),
      "r");
  ASSERT_NE(p, nullptr);
  char line[256] = {};
  ASSERT_NE(std::fgets(line, sizeof line, p), nullptr);
  ASSERT_NE(std::string(line).find("ready on UDP port"), std::string::npos) << line;
  const auto r =
      run_cli("hil " +
              spec("{udp: {local: \"127.0.0.1:" + std::to_string(sim) +
                   "\", remote: \"127.0.0.1:" + std::to_string(pilot) + "\"}}") +
              " --log " + (dir_ / "udp.log").string() + " --track " + (dir_ / "udp.csv").string() +
              " --summary " + (dir_ / "udp.json").string());
  EXPECT_EQ(keelson::testing::pclose_after_reading(p), 0);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_summary(dir_ / "udp.json");
  const auto ref = in_process(true);
  EXPECT_LT(compare(dir_ / "udp.csv", ref), 1e-9);
  // The loop turned the boat: psi went from 0 towards the 30 deg set from t = 10 s (8.5 deg by
  // t = 20 s: the PID design is slow, see the design table).
  EXPECT_GT(ref.trajectory.x.back()[world_.model->state_index("psi")], 5.0 * M_PI / 180.0);
  // The wire's rounding alone, against the exact law: within a few of its 0.05 deg half steps.
  const double unrounded = compare(dir_ / "udp.csv", in_process(false));
  std::printf("[ figures  ] rounding of the wire: largest state difference %.3g\n", unrounded);
  EXPECT_GT(unrounded, 1e-9);
}

// The seed protocol's loop in process, as the runner and the program run it between them
// (hil/runner.cpp, export/src/codegen_hil.cpp; docs/hil.md): the steering gear (hil::RudderServo,
// 10 deg/s, 35 deg) moves under the held two-byte command at every RK4 step and its angle is the
// rudder input; every cycle $MAMOD carries the heading and the actuator state delta_r, rounded as
// the codec writes them (0.1 deg), the library PID orders a rudder angle on that heading, and the
// rudder byte drives towards the order at the eighths of the full speed that reach it in one
// sample (rounded, at most 8/8), braking at 0.
keelson::modeling::Trajectory HilTwoProcess::seed_in_process() const {
  const keelson::modeling::Model& m = *world_.model;
  const int psi = m.state_index("psi"), rudder = m.state_index("delta_r");
  const int dr = m.input_index("delta_r");
  const double deg = 180.0 / M_PI, u_trim = world_.trim.u[dr];
  nlohmann::json law = keelson::read_json_file(kController);
  law.erase("operating_point");
  keelson::synthesis::PidController pid(
      keelson::synthesis::pid_controller_config_from_json(law, kController));
  const RudderServoParameters gear{10.0 / deg, 35.0 / deg};
  RudderServo servo(gear, std::clamp(-u_trim, -gear.limit, gear.limit));
  Eigen::VectorXd u = world_.trim.u;
  const Eigen::VectorXd lower = m.input_lower(), upper = m.input_upper();
  long step = 0;
  keelson::modeling::SimulationOptions o;
  o.t_final = kDuration;
  o.dt = world_.dt;
  o.environment = world_.environment;
  const auto input = [&](double t, const Eigen::VectorXd& x) {
    if (step > 0) servo.advance(world_.dt);
    u[dr] = -servo.angle();
    if (step++ % 5 == 0) {
      const Parsed<ModData> mod = parse_sentence<ModData>(format_sentence(ModData{
          std::fmod(std::fmod(x[psi] * deg, 360.0) + 360.0, 360.0), 'T', -x[rudder] * deg}));
      const double heading = wire_heading_continuous(x[psi]);
      EXPECT_NEAR(std::remainder(heading * deg - mod.value.heading_deg, 360.0), 0.0, 1e-9);
      const double order =
          u_trim + pid.step(Eigen::VectorXd::Constant(1, world_.heading_reference(t)),
                            Eigen::VectorXd::Constant(1, heading))[0];
      const double error_deg = -order * deg - mod.value.rudder_deg;
      RudderCommand c;
      c.drive = true;
      c.speed_eighths = static_cast<int>(std::min(8L, std::lround(std::fabs(error_deg) * 8.0)));
      c.direction = c.speed_eighths == 0 ? RudderDirection::Brake
                    : error_deg > 0.0    ? RudderDirection::Starboard
                                         : RudderDirection::Port;
      servo.command(c);
      u = u.cwiseMax(lower).cwiseMin(upper);
    }
    return u;
  };
  return keelson::modeling::simulate(m, world_.x0, input, o);
}

// The seed protocol end to end (Browning 1990, ch. 9): $MAMOD (and $MAGLL every 50th cycle) to
// the exported PID autopilot in --seed mode in another process over loopback UDP, its two bytes
// back into the runner's rudder servo. Equal to the in-process loop above to 1e-9 on every state:
// as in the NMEA runs, every reply makes its cycle, so the wall clock does not enter the track;
// what remains is the generated header against the library PID (1e-12) and the radian/degree
// conversions. (A speed exactly half an eighth from a rounding boundary could round differently
// in the two: none of the 201 samples is within 1e-9 of one, or the track would differ by the
// 1/16 deg that eighth moves the rudder.)
TEST_F(HilTwoProcess, SeedProtocolCourseChangeEqualsTheInProcessServoLoop) {
  const std::uint16_t pilot = free_port(), sim = free_port();
  FILE* p = popen(
      autopilot("--udp 127.0.0.1:" + std::to_string(pilot) + " 127.0.0.1:" + std::to_string(sim),
                " --seed --servo-max-rate 10")
          .c_str(),
      "r");
  ASSERT_NE(p, nullptr);
  char line[256] = {};
  ASSERT_NE(std::fgets(line, sizeof line, p), nullptr);
  ASSERT_NE(std::string(line).find("ready on UDP port"), std::string::npos) << line;
  const auto r = run_cli(
      "hil " +
      spec("{udp: {local: \"127.0.0.1:" + std::to_string(sim) +
               "\", remote: \"127.0.0.1:" + std::to_string(pilot) + "\"}}",
           "protocol: seed\nseed: {magll_every: 50, servo: {max_rate_deg_s: 10, limit_deg: 35}}") +
      " --log " + (dir_ / "seed.log").string() + " --track " + (dir_ / "seed.csv").string() +
      " --summary " + (dir_ / "seed.json").string());
  EXPECT_EQ(keelson::testing::pclose_after_reading(p), 0);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_summary(dir_ / "seed.json");
  const keelson::modeling::Trajectory ref = seed_in_process();
  const auto rows = read_track(dir_ / "seed.csv");
  ASSERT_EQ(rows.size(), ref.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < rows.size(); ++k)
    for (Eigen::Index i = 0; i < ref.x[k].size(); ++i)
      worst = std::max(worst, std::fabs(rows[k][static_cast<std::size_t>(i) + 1] - ref.x[k][i]));
  EXPECT_LT(worst, 1e-9);
  // The servo loop turned the boat towards the 30 deg set from t = 10 s.
  EXPECT_GT(ref.x.back()[world_.model->state_index("psi")], 5.0 * M_PI / 180.0);
  const std::string log = read_file(dir_ / "seed.log");
  EXPECT_NE(log.find(" tx $MAMOD,"), std::string::npos);
  EXPECT_NE(log.find(" tx $MAGLL,"), std::string::npos);
  EXPECT_NE(log.find(" rx-bytes "), std::string::npos);
}

TEST_F(HilTwoProcess, CourseChangeOverAPseudoTerminalEqualsTheInProcessRun) {
  // keelson hil first: it opens the pty, names its slave on stderr and waits for the peer.
  FILE* hil = popen((std::string(KEELSON_CLI) + " hil " + spec("{pty: {wait: 20}}") + " --log " +
                     (dir_ / "pty.log").string() + " --track " + (dir_ / "pty.csv").string() +
                     " --summary " + (dir_ / "pty.json").string() + " 2>&1 >/dev/null")
                        .c_str(),
                    "r");
  ASSERT_NE(hil, nullptr);
  char line[256] = {};
  ASSERT_NE(std::fgets(line, sizeof line, hil), nullptr);
  const std::string notice = line;
  const std::size_t at = notice.find("/dev/pts/");
  ASSERT_NE(at, std::string::npos) << notice;
  const std::string slave = notice.substr(at, notice.find(' ', at) - at);
  FILE* p = popen(autopilot("--serial " + slave + " 38400").c_str(), "r");
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(keelson::testing::pclose_after_reading(hil), 0);
  EXPECT_EQ(keelson::testing::pclose_after_reading(p), 0);
  expect_summary(dir_ / "pty.json");
  EXPECT_LT(compare(dir_ / "pty.csv", in_process(true)), 1e-9);
}

// ---- course keeping in waves ----
// The Arun lifeboat cannot be run in waves: the design spec's `waves:` are the G4 loads, a heave
// force and a pitch moment (verification::wave_load_environment), and the lifeboat is a 4-DOF
// model (surge, sway, roll, yaw) that has neither, so its run in waves is its calm-water run
// (modeling::with_wave_disturbance refuses such a vehicle for that reason). The REMUS 100 of
// examples/remus100-autopilots (6 DOF, waves of H_s 3 m in its spec) is used instead: the descent
// scenario's start (5 m, heading 0), course keeping at 0 deg for 10 s with its heading PID cascade
// (psi outer, r inner; tests/export/abs_pid_heading_controller.json, designed at this spec's
// operating point) exported with --hil in another process over loopback UDP, HDT and ROT out.
// In waves the boat pitches and rolls, so ROT's psi_dot = (q sin phi + r cos phi) / cos theta is
// not the yaw rate r the cascade was designed on: the program is fed what the sentence carries,
// and so is the in-process oracle below.
const std::string kRemusDesign = kSource + "/examples/remus100-autopilots/spec.yaml";
const std::string kRemusCascade = kSource + "/tests/export/abs_pid_heading_controller.json";

class HilWaves : public keelson::testing::ScratchDirTest {
 protected:
  void SetUp() override {
    ScratchDirTest::SetUp();
    const auto e = run_cli("export " + kRemusCascade + " --out " + dir_.string() +
                           " --namespace remus_heading --hil");
    ASSERT_EQ(e.exit_code, 0) << e.err;
    program_ = dir_ / "autopilot";
    const auto c = keelson::testing::compile("g++", dir_ / "remus_heading_autopilot.cpp", program_);
    ASSERT_EQ(c.exit_code, 0) << c.out;
    study_ = std::make_unique<keelson::studies::DesignStudy>(kRemusDesign);
    world_ = study_->scenario_world("descent");
  }

  // The loop in process: every 5th RK4 step (Ts 0.05 s, dt 0.01 s) the library cascade on the
  // heading and psi_dot as HDT and ROT round them, its order as ROR rounds it, held; the model,
  // its waves (the same seeded G4 series: world_.environment; `waves` false: calm water, the
  // spec's current being 0) and initial state as the runner's.
  keelson::modeling::Trajectory in_process(bool waves) const {
    const keelson::modeling::Model& m = *world_.model;
    const auto index = [&m](const char* n) { return m.state_index(n); };
    const int dr = m.input_index("delta_r");
    const nlohmann::json file = keelson::read_json_file(kRemusCascade);
    const nlohmann::json& op = file["operating_point"];
    nlohmann::json law = file;
    law.erase("operating_point");
    keelson::synthesis::PidCascadeController cascade(
        keelson::synthesis::pid_cascade_config_from_json(law, kRemusCascade));
    const double u_trim = op["outputs"][0]["trim"];
    Eigen::VectorXd u = world_.trim.u;
    const Eigen::VectorXd lower = m.input_lower(), upper = m.input_upper();
    long step = 0;
    keelson::modeling::SimulationOptions o;
    o.t_final = 10.0;
    o.dt = world_.dt;
    if (waves) o.environment = world_.environment;
    const auto input = [&](double, const Eigen::VectorXd& x) {
      if (step++ % 5 == 0) {
        const double phi = x[index("phi")], theta = x[index("theta")];
        const double psi_dot =
            (x[index("q")] * std::sin(phi) + x[index("r")] * std::cos(phi)) / std::cos(theta);
        const double rot =
            parse_sentence<RotData>(format_sentence(RotData{psi_dot * 180.0 / M_PI * 60.0, true}))
                .value.rate_deg_per_min *
            M_PI / 180.0 / 60.0;
        const double order =
            u_trim + cascade.step(0.0 - op["references"][0]["trim"].get<double>(),
                                  wire_heading_continuous(x[index("psi")]) -
                                      op["measurements"][0]["trim"].get<double>(),
                                  rot - op["measurements"][1]["trim"].get<double>());
        u[dr] = wire_rudder(order);
        u = u.cwiseMax(lower).cwiseMin(upper);
      }
      return u;
    };
    return keelson::modeling::simulate(m, world_.x0, input, o);
  }

  fs::path program_;
  std::unique_ptr<keelson::studies::DesignStudy> study_;
  keelson::studies::ScenarioWorld world_;
};

// Tolerance 1e-9 on every state, for the reason of the course change above (every reply makes
// its cycle; the header against the library cascade, 1e-12, and the unit conversions remain).
// Cost: 10 s of model time at 0.4 times real time (4 s), one g++ build.
TEST_F(HilWaves, CourseKeepingInWavesOverUdpEqualsTheInProcessRun) {
  const std::uint16_t pilot = free_port(), sim = free_port();
  FILE* p = popen(("timeout 60 " + program_.string() + " --udp 127.0.0.1:" + std::to_string(pilot) +
                   " 127.0.0.1:" + std::to_string(sim) + " --course 0 --samples 201 2>&1")
                      .c_str(),
                  "r");
  ASSERT_NE(p, nullptr);
  char line[256] = {};
  ASSERT_NE(std::fgets(line, sizeof line, p), nullptr);
  const std::string spec = write(
      "hil.yaml", "design: " + kRemusDesign +
                      "\nscenario: descent\nprotocol: nmea\nnmea: {sentences: [HDT, ROT]}\n"
                      "link: {udp: {local: \"127.0.0.1:" +
                      std::to_string(sim) + "\", remote: \"127.0.0.1:" + std::to_string(pilot) +
                      "\"}}\norigin: {latitude_deg: 41.5, longitude_deg: -70.7}\n"
                      "duration: 10\ntime_factor: 0.4\nreply_wait: 0.015\n"
                      "deadlines: {late_tolerance: 0.01, miss_budget: 20}\n");
  const auto r =
      run_cli("hil " + spec + " --track " + (dir_ / "waves.csv").string() + " --summary " +
              (dir_ / "waves.json").string() + " --log " + (dir_ / "waves.log").string());
  EXPECT_EQ(keelson::testing::pclose_after_reading(p), 0);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = keelson::read_json_file((dir_ / "waves.json").string());
  EXPECT_EQ(j["cycles"], 201);
  EXPECT_EQ(j["replies_missing"], 0) << "a reply took longer than reply_wait on this machine";
  const keelson::modeling::Trajectory ref = in_process(true);
  const auto rows = read_track(dir_ / "waves.csv");
  ASSERT_EQ(rows.size(), ref.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < rows.size(); ++k)
    for (Eigen::Index i = 0; i < ref.x[k].size(); ++i)
      worst = std::max(worst, std::fabs(rows[k][static_cast<std::size_t>(i) + 1] - ref.x[k][i]));
  EXPECT_LT(worst, 1e-9);
  // The waves act: the same loop in calm water flies another track.
  const keelson::modeling::Trajectory calm = in_process(false);
  const int q = world_.model->state_index("q"), psi = world_.model->state_index("psi");
  double dq = 0.0, dpsi = 0.0;
  for (std::size_t k = 0; k < ref.size(); ++k) {
    dq = std::max(dq, std::fabs(ref.x[k][q] - calm.x[k][q]));
    dpsi = std::max(dpsi, std::fabs(ref.x[k][psi] - calm.x[k][psi]));
  }
  std::printf(
      "[ figures  ] waves against calm: pitch rate %.3g rad/s, heading %.3g rad; "
      "two-process against in-process: %.3g\n",
      dq, dpsi, worst);
  EXPECT_GT(dq, 1e-3);
}

}  // namespace
