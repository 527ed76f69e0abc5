// The real-time runner (keelson/hil/runner.hpp) on the Arun lifeboat model: a scripted link
// (replies, stalls and bad input chosen by the test) for the accounting, and an autopilot thread
// over loopback UDP whose closed loop must equal the same law closed in process (the oracle: a
// modeling::simulate run with the law applied at the cycle times to the wire's rounded values).
// Runs are short and faster than real time (time_factor 0.05 .. 0.2): about 2 s in all.
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "keelson/common/error.hpp"
#include "keelson/hil/nmea.hpp"
#include "keelson/hil/runner.hpp"
#include "keelson/modeling/model.hpp"
#include "keelson/modeling/navigation.hpp"

namespace {

using namespace keelson::hil;
using keelson::modeling::Model;

const Model& lifeboat() {
  static const Model m = keelson::modeling::load_model("arun-lifeboat");
  return m;
}

RunnerSetup base_setup() {
  RunnerSetup s;
  s.model = &lifeboat();
  s.x0 = lifeboat().state_vector({{"u", 5.0}});
  s.u0 = Eigen::VectorXd::Zero(lifeboat().num_inputs());
  s.u0[lifeboat().input_index("n")] = 600.0;
  s.sample_time = 0.1;
  s.dt = 0.02;
  s.duration = 2.0;
  s.time_factor = 0.05;    // 5 ms of wall time per cycle
  s.late_tolerance = 1.0;  // the accounting tests set their own
  return s;
}

// A link whose replies the test scripts: reply(k, sent) gives the bytes that arrive after the
// k-th write (0-based); stall(k) sleeps inside that write.
class ScriptedLink final : public Link {
 public:
  std::function<std::string(int, const std::string&)> reply;
  std::function<double(int)> stall;
  std::vector<std::string> written;
  std::string read_available() override {
    std::string out;
    out.swap(pending_);
    return out;
  }
  void write(std::string_view bytes) override {
    written.emplace_back(bytes);
    const int k = static_cast<int>(written.size()) - 1;
    if (stall) std::this_thread::sleep_for(std::chrono::duration<double>(stall(k)));
    if (reply) pending_ += reply(k, written.back());
  }
  int fd() const noexcept override { return -1; }
  const std::string& name() const noexcept override { return name_; }

 private:
  std::string pending_, name_ = "scripted link";
};

int count_lines(const std::string& log, const std::string& what) {
  std::istringstream in(log);
  int n = 0;
  for (std::string line; std::getline(in, line);)
    if (line.find(what) != std::string::npos) ++n;
  return n;
}

// Second method: the exact NED -> geodetic conversion through ECEF (navigation.hpp). The flat
// earth holds the radii and cos(lat) at the origin, so it differs by the second-order terms,
// bounded here by (N^2 + E^2 + |N E| tan|lat|) / R: 0.2 m for 800 m N, 600 m E at 70 deg.
TEST(FlatEarth, AgreesWithTheEcefConversionToSecondOrder) {
  namespace nav = keelson::modeling::navigation;
  const double north = 800.0, east = -600.0, R = 6.371e6;
  for (const double lat0 : {0.0, 50.4, -33.9, 70.0}) {
    const GeodeticPoint origin{lat0, -4.1};
    const GeodeticPoint p = flat_earth_position(origin, north, east);
    const nav::Geodetic exact = nav::ned_to_geodetic(Eigen::Vector3d(north, east, 0.0),
                                                     {nav::deg(lat0), nav::deg(-4.1), 0.0});
    const double bound = (north * north + east * east +
                          std::fabs(north * east) * std::tan(nav::deg(std::fabs(lat0)))) /
                         R;
    const double metres_per_deg = R * M_PI / 180.0;
    EXPECT_LT(std::fabs(p.latitude_deg - exact.latitude * 180.0 / M_PI) * metres_per_deg, bound)
        << lat0;
    EXPECT_LT(std::fabs(p.longitude_deg - exact.longitude * 180.0 / M_PI) * metres_per_deg *
                  std::cos(nav::deg(lat0)),
              bound)
        << lat0;
  }
  // Closed form at the equator: R_N(0) = a, 1000 m east is 1000 / 6378137 rad.
  EXPECT_NEAR(flat_earth_position({0.0, 0.0}, 0.0, 1000.0).longitude_deg,
              1000.0 / 6378137.0 * 180.0 / M_PI, 1e-15);
}

// Seed protocol: drive, starboard, full speed (0x68) and a course error (0xC5) every cycle; the
// servo moves the rudder at max_rate until the limit, the vehicle's delta_r is minus the wire
// angle (SNAME), $MAMOD goes every cycle and $MAGLL on cycles 0 and 50.
TEST(Runner, SeedRepliesDriveTheRudderServo) {
  RunnerSetup s = base_setup();
  s.protocol = HilProtocol::kSeed;
  s.servo = {0.1, 0.3};  // 0.1 rad/s, 0.3 rad
  s.duration = 6.0;
  ScriptedLink link;
  link.reply = [](int, const std::string&) { return std::string("\x68\xC5", 2); };
  std::ostringstream log;
  s.log = &log;
  const RunnerSummary r = run_hil(s, link);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.cycles, 61);
  EXPECT_EQ(count_lines(log.str(), " tx $MAMOD,"), 61);
  EXPECT_EQ(count_lines(log.str(), " tx $MAGLL,"), 2);  // cycles 0 and 50
  EXPECT_EQ(count_lines(log.str(), " rx-bytes 68 C5"), 61);
  EXPECT_EQ(r.commands_applied, 63);  // a reply after each write: 61 $MAMOD, 2 $MAGLL
  const int dr = lifeboat().input_index("delta_r");
  for (std::size_t k = 0; k < r.trajectory.size(); ++k) {
    const double t = r.trajectory.t[k];
    EXPECT_NEAR(r.trajectory.u[k][dr], -std::min(0.1 * t, 0.3), 1e-12) << t;
  }
  EXPECT_EQ(link.written.front().rfind("$MAMOD,000.0,T,00.0,R\r\n", 0), 0u);
}

// Absolute deadlines: a write that stalls 1.5 periods makes the next cycle late by half a
// period (the one after it is due at its own time, so the run catches up); every late cycle
// counted and logged.
TEST(Runner, CountsEveryLateCycleAgainstAbsoluteDeadlines) {
  RunnerSetup s = base_setup();
  s.time_factor = 0.2;                             // 20 ms of wall time per cycle
  s.late_tolerance = 0.005;                        // 5 ms
  s.nmea = {true, false, false, false, false, 1};  // one sentence (HDT) per cycle
  ScriptedLink link;
  link.stall = [](int k) { return k == 4 || k == 11 ? 0.030 : 0.0; };
  std::ostringstream log;
  s.log = &log;
  s.miss_budget = 1;
  const RunnerSummary r = run_hil(s, link);
  EXPECT_EQ(r.cycles, 21);
  // The cycles after the two stalls are late (a loaded machine may add others, never fewer).
  EXPECT_GE(r.misses, 2);
  EXPECT_FALSE(r.ok());  // more than the budget of 1
  EXPECT_EQ(count_lines(log.str(), " miss "), r.misses);
  EXPECT_EQ(count_lines(log.str(), " 0.5 miss "), 1);
  EXPECT_EQ(count_lines(log.str(), " 1.2 miss "), 1);
  EXPECT_GE(r.lateness.max, 0.009);
  // The run cannot end before its last cycle is due (0.4 s), and it catches up after the stalls:
  // sleeping a period after each wake-up instead would take at least 0.4 + 2 x 0.03 = 0.46 s.
  EXPECT_GE(r.wall_time, 20 * 0.02);
  EXPECT_LT(r.wall_time, 0.45);
}

// Bad input is counted and logged and the run goes on; a valid ROR is applied (wire -> delta_r
// with the sign), a PKLST on shaft 0 sets n, one on shaft 2 is ignored.
TEST(Runner, CountsBadInputAndAppliesValidOrders) {
  RunnerSetup s = base_setup();
  s.thrust_input = "n";
  ScriptedLink link;
  link.reply = [](int k, const std::string&) -> std::string {
    if (k == 0) return "$APROR,-3.5,A,,V,B*00\r\n";                 // bad checksum
    if (k == 3) return "$APXXX,1*00\r\ngarbage$APROR,5.0,A,,V,B*";  // unknown, garbage, partial
    if (k == 4) return "5A\r\n";  // completes nothing valid: the ROR's checksum is wrong
    if (k == 6) return format_sentence(RorData{-3.5, true, std::nan(""), false, 'B'}, "AP");
    if (k == 9)
      return format_sentence(ThrustOrderData{0, 750.0, 'R', true}, "") +
             format_sentence(ThrustOrderData{2, 100.0, 'R', true}, "");
    return "";
  };
  std::ostringstream log;
  s.log = &log;
  const RunnerSummary r = run_hil(s, link);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.rejected.at("bad-checksum"), 2);
  EXPECT_EQ(r.rejected.at("unknown-sentence"), 1);
  EXPECT_EQ(r.rejected.at("garbage"), 1);
  EXPECT_EQ(r.commands_applied, 2);
  EXPECT_EQ(r.commands_ignored, 1);
  EXPECT_EQ(count_lines(log.str(), " reject "), 4);
  const Eigen::VectorXd& u_end = r.trajectory.u.back();
  EXPECT_NEAR(u_end[lifeboat().input_index("delta_r")], 3.5 * M_PI / 180.0, 1e-15);
  EXPECT_EQ(u_end[lifeboat().input_index("n")], 750.0);
}

// A stop request (as from SIGINT) ends the run at the next cycle; the log has its summary.
TEST(Runner, StopsCleanlyAtTheNextCycle) {
  RunnerSetup s = base_setup();
  volatile std::sig_atomic_t stop = 0;
  s.stop = &stop;
  s.nmea = {true, false, false, false, false, 1};
  ScriptedLink link;
  link.reply = [&stop](int k, const std::string&) {
    if (k == 7) stop = 1;
    return std::string();
  };
  std::ostringstream log;
  s.log = &log;
  const RunnerSummary r = run_hil(s, link);
  EXPECT_TRUE(r.stopped);
  EXPECT_EQ(r.cycles, 8);
  EXPECT_NEAR(r.t_end, 0.8, 1e-12);
  EXPECT_EQ(count_lines(log.str(), "# summary cycles 8 "), 1);
}

// SIGINT raised in the process sets StopSignals' flag (the handler, not a test double).
TEST(StopSignals, SigintSetsTheFlag) {
  StopSignals signals;
  EXPECT_EQ(*signals.flag(), 0);
  std::raise(SIGINT);
  EXPECT_EQ(*signals.flag(), 1);
  EXPECT_EQ(signals.signal(), SIGINT);
}

std::string message_of(const RunnerSetup& s) {
  ScriptedLink link;
  try {
    run_hil(s, link);
  } catch (const keelson::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Runner, RefusesASetupThatCannotRun) {
  RunnerSetup s = base_setup();
  s.sample_time = 0.05 + 1e-3;
  EXPECT_NE(message_of(s).find("sample_time: must be a positive multiple of dt"),
            std::string::npos);
  s = base_setup();
  s.reply_wait = 0.1;
  EXPECT_NE(message_of(s).find("reply_wait"), std::string::npos);
  s = base_setup();
  s.rudder_input = "delta_x";
  EXPECT_NE(message_of(s).find("rudder_input: the vehicle has no input 'delta_x'"),
            std::string::npos);
  s = base_setup();
  s.rudder_sign = 0.5;
  EXPECT_NE(message_of(s).find("rudder_sign"), std::string::npos);
  s = base_setup();
  s.protocol = HilProtocol::kSeed;  // servo parameters left at 0
  EXPECT_NE(message_of(s).find("max_rate"), std::string::npos);
  s = base_setup();
  s.time_factor = 0.0;
  EXPECT_NE(message_of(s).find("time_factor"), std::string::npos);
  s = base_setup();
  s.x0.resize(2);
  EXPECT_NE(message_of(s).find("x0"), std::string::npos);
}

// The sensors: a lifeboat turning (delta_r held at 0.1 rad) from a heading of 1 rad, no
// autopilot; the sentences written are read back and compared with the true state at each cycle
// (the trajectory at t_k). The suite goes through the sensors-file reader of `keelson simulate
// --sensors` (modeling::navigation::parse_sensor_config).
namespace nav = keelson::modeling::navigation;

RunnerSetup turning_setup(double duration) {
  RunnerSetup s = base_setup();
  s.x0[lifeboat().state_index("psi")] = 1.0;
  s.u0[lifeboat().input_index("delta_r")] = 0.1;
  s.duration = duration;
  s.time_factor = 0.005;  // 0.5 ms of wall time per cycle
  s.nmea = {true, true, false, false, false, 1};
  return s;
}

// One INS with an error for each of its 15 channels (lat lon h vN vE vD phi theta psi wx wy wz fx
// fy fz): `psi` and `wz` as given, every other channel a bias the sentences must not show.
SentenceSensors ins_errors(const std::string& psi, const std::string& wz, std::uint64_t seed) {
  std::string errors;
  for (const char* c : {"lat", "lon", "h", "vN", "vE", "vD", "phi", "theta", "psi", "wx", "wy",
                        "wz", "fx", "fy", "fz"})
    errors += std::string("      - ") +
              (std::string(c) == "psi"  ? psi
               : std::string(c) == "wz" ? wz
                                        : "{bias: 0.5}") +
              "\n";
  return sentence_sensors(
      nav::parse_sensor_config("origin: {latitude_deg: 50, longitude_deg: -4}\nsensors:\n"
                               "  - kind: ins\n    errors:\n" +
                               errors),
      seed);
}

struct SentError {
  std::vector<double> heading_deg, rate_deg_per_min;  // sent minus true, per cycle
};

SentError sent_minus_true(const ScriptedLink& link, const RunnerSummary& r) {
  const Model& m = lifeboat();
  const int psi = m.state_index("psi"), yaw_rate = m.state_index("r"), roll = m.state_index("phi");
  SentError e;
  std::size_t k = 0;
  for (const std::string& line : link.written) {
    const Eigen::VectorXd& x = r.trajectory.x[k * 5];  // cycle k at t = k sample_time
    const Parsed<HdtData> hdt = parse_sentence<HdtData>(line);
    const Parsed<RotData> rot = parse_sentence<RotData>(line);
    if (hdt.ok())
      e.heading_deg.push_back(std::remainder(hdt.value.heading_deg - x[psi] * 180.0 / M_PI, 360.0));
    if (rot.ok()) {
      // The 4-DOF lifeboat has roll but no pitch: psi_dot = r cos(phi) (Fossen 2011, sec. 2.2.1).
      e.rate_deg_per_min.push_back(rot.value.rate_deg_per_min -
                                   x[yaw_rate] * std::cos(x[roll]) * 180.0 / M_PI * 60.0);
      ++k;
    }
  }
  EXPECT_EQ(static_cast<long>(k), r.cycles);
  return e;
}

// Bias only: the sent heading is the true heading + the psi bias, the rate the true rate + the wz
// bias (closed form), to the wire's half resolution (0.05 deg, 0.05 deg/min); the other channels'
// biases do not leak in.
TEST(Sensors, ABiasOnlyShiftsTheSentValuesByTheBias) {
  RunnerSetup s = turning_setup(2.0);
  const double heading_bias = 2.0 * M_PI / 180.0, rate_bias = 0.5 * M_PI / 180.0 / 60.0;
  s.sensors = ins_errors("{bias: 0.03490658503988659}", "{bias: 1.454441043328608e-04}", 7);
  ScriptedLink link;
  const RunnerSummary r = run_hil(s, link);
  const SentError e = sent_minus_true(link, r);
  ASSERT_EQ(e.heading_deg.size(), 21u);
  for (std::size_t k = 0; k < e.heading_deg.size(); ++k) {
    EXPECT_NEAR(e.heading_deg[k], heading_bias * 180.0 / M_PI, 0.05 + 1e-9) << k;
    EXPECT_NEAR(e.rate_deg_per_min[k], rate_bias * 180.0 / M_PI * 60.0, 0.05 + 1e-9) << k;
  }
  // Exactly: the first HDT is the true heading (1 rad) + the bias, formatted.
  EXPECT_EQ(link.written[0], format_sentence(HdtData{(1.0 + heading_bias) * (180.0 / M_PI)}, "II"));
}

// Noise only (sigma 1 deg on psi, N = 401 cycles): the sample mean m and standard deviation sd
// of sent minus true against 4-sigma bounds of their sampling distributions, widened by the
// wire's rounding (|rounding| <= q/2, q = 0.1 deg, which moves m and sd by at most q/2):
//   |m| <= 4 sigma / sqrt(N) + q/2 (m ~ N(0, sigma^2 / N)),
//   |sd - sigma| <= 4 sigma / sqrt(2 (N - 1)) + q/2 ((N - 1) sd^2 / sigma^2 ~ chi^2(N - 1), whose
//   square root has standard deviation sigma / sqrt(2 (N - 1)) to first order).
// Each bound fails a correct sampler with probability about 6e-5; the seed fixes the draws, and a
// second run with the same seed repeats them exactly, another seed does not.
TEST(Sensors, NoiseHasTheStatedStandardDeviationAndRepeatsWithItsSeed) {
  RunnerSetup s = turning_setup(40.0);
  const double sigma = 1.0, q = 0.1;
  s.sensors = ins_errors("{noise_std: 0.017453292519943295}", "{}", 11);
  ScriptedLink link;
  const RunnerSummary r = run_hil(s, link);
  const std::vector<double> e = sent_minus_true(link, r).heading_deg;
  const double n = static_cast<double>(e.size());
  ASSERT_EQ(e.size(), 401u);
  double mean = 0.0, ss = 0.0;
  for (double v : e) mean += v / n;
  for (double v : e) ss += (v - mean) * (v - mean);
  const double sd = std::sqrt(ss / (n - 1.0));
  EXPECT_LT(std::fabs(mean), 4.0 * sigma / std::sqrt(n) + q / 2.0);
  EXPECT_LT(std::fabs(sd - sigma), 4.0 * sigma / std::sqrt(2.0 * (n - 1.0)) + q / 2.0);
  ScriptedLink again, other;
  run_hil(s, again);
  EXPECT_EQ(again.written, link.written);
  s.sensors.seed = 12;
  run_hil(s, other);
  EXPECT_NE(other.written, link.written);
}

TEST(Sensors, ASuiteWithoutAnInsOrWithALeverArmIsRefused) {
  const auto message = [](const std::string& text) {
    try {
      sentence_sensors(nav::parse_sensor_config(text), 1);
    } catch (const keelson::InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string origin = "origin: {latitude_deg: 50, longitude_deg: -4}\n";
  EXPECT_NE(message(origin + "sensors:\n  - kind: depth_gauge\n").find("has no ins"),
            std::string::npos);
  EXPECT_NE(message(origin + "sensors:\n  - kind: ins\n    lever_arm: [1, 0, 0]\n")
                .find("lever_arm must be [0, 0, 0]"),
            std::string::npos);
}

// The autopilot's law: a proportional rudder order on the wire's heading, in wire units.
double rudder_order_deg(double heading_deg) {
  double e = 10.0 - heading_deg;  // course 10 deg
  e = std::fmod(e + 540.0, 360.0) - 180.0;
  return std::clamp(1.5 * e, -35.0, 35.0);  // wire sign: positive turns the bow to starboard
}

// Two ends over loopback UDP: the runner in this thread, the autopilot in another (reads HDT,
// answers ROR). With every reply inside reply_wait the track is the in-process loop's.
TEST(Runner, ClosedLoopOverUdpEqualsTheInProcessLoop) {
  RunnerSetup s = base_setup();
  s.duration = 5.0;
  s.time_factor = 0.2;  // 20 ms per cycle, 1 s of wall time
  s.reply_wait = 0.015;
  s.nmea = {true, false, false, false, false, 1};
  UdpLink sim(parse_udp_endpoint("127.0.0.1:0"), parse_udp_endpoint("127.0.0.1:9"));
  UdpLink pilot(parse_udp_endpoint("127.0.0.1:0"), sim.local());
  sim.set_remote(pilot.local());
  std::atomic<bool> done{false};
  std::thread autopilot([&] {
    SentenceReader reader;
    while (!done)
      if (pilot.wait_readable(0.01))
        for (const std::string& line : reader.feed(pilot.read_available())) {
          const Parsed<HdtData> hdt = parse_sentence<HdtData>(line);
          if (hdt.ok())
            pilot.write(format_sentence(
                RorData{rudder_order_deg(hdt.value.heading_deg), true, std::nan(""), false, 'B'},
                "AP"));
        }
  });
  const RunnerSummary r = run_hil(s, sim);
  done = true;
  autopilot.join();
  ASSERT_EQ(r.replies_missing, 0) << "a reply took longer than reply_wait on this machine";
  // The in-process loop: the same law at the cycle times on the values the wire carries.
  const Model& m = lifeboat();
  const int psi = m.state_index("psi"), dr = m.input_index("delta_r");
  long step = 0;
  Eigen::VectorXd u = s.u0;
  keelson::modeling::SimulationOptions o;
  o.t_final = s.duration;
  o.dt = s.dt;
  const auto ref = keelson::modeling::simulate(
      m, s.x0,
      [&](double, const Eigen::VectorXd& x) {
        if (step++ % 5 == 0) {
          const double hdg =
              parse_sentence<HdtData>(
                  format_sentence(HdtData{std::fmod(x[psi] * 180.0 / M_PI + 360.0, 360.0)}))
                  .value.heading_deg;
          const double order =
              parse_sentence<RorData>(
                  format_sentence(RorData{rudder_order_deg(hdg), true, std::nan(""), false, 'B'}))
                  .value.starboard_deg;
          u[dr] = -order * M_PI / 180.0;
        }
        return u;
      },
      o);
  ASSERT_EQ(ref.size(), r.trajectory.size());
  for (std::size_t k = 0; k < ref.size(); ++k)
    ASSERT_LT((ref.x[k] - r.trajectory.x[k]).cwiseAbs().maxCoeff(), 1e-12) << ref.t[k];
  // The loop did steer: the heading moved towards 10 deg.
  EXPECT_GT(ref.x.back()[psi], 5.0 * M_PI / 180.0);
}

}  // namespace
