// keelson hil SPEC.yaml (cli/cmd_hil.cpp, studies/hil_study.hpp): a short run faster than real
// time writes its log, track and summary; every error class of the spec names FILE:LINE: FIELD
// and exits 2; a missed-deadline budget exits 1 with the record written; SIGTERM stops a run
// cleanly. The runs have no autopilot on the other end (the vehicle holds its trim inputs): the
// closed loops are tests/hil/runner_test.cpp and the two-process test.
#include <signal.h>

#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"
#include "support/scratch_dir.hpp"

namespace {

using keelson::testing::run_cli;

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class HilCli : public keelson::testing::ScratchDirTest {
 protected:
  // A valid spec (the lifeboat's design spec, 1 s at 20 times real time, NMEA over a pty) with
  // `extra` lines appended and the lines starting with a key in `drop` removed.
  std::string spec(const std::string& extra, const std::string& drop = "^$") const {
    const std::string lines = std::string("design: ") + KEELSON_SOURCE_DIR +
                              "/examples/arun-lifeboat/spec.yaml\n"
                              "protocol: nmea\n"
                              "link: {pty: {}}\n"
                              "origin: {latitude_deg: 50.3667, longitude_deg: -4.1333}\n"
                              "duration: 1\n"
                              "time_factor: 0.05\n";
    std::istringstream in(lines);
    std::string kept;
    const std::regex dropped(drop);
    for (std::string line; std::getline(in, line);)
      if (!std::regex_search(line, dropped)) kept += line + "\n";
    return write("hil.yaml", kept + extra);
  }
  std::string log() const { return (dir_ / "hil.log").string(); }
};

TEST_F(HilCli, ARunWritesItsLogTrackAndSummary) {
  // A loaded machine may wake a 5 ms cycle late: this test is about the outputs, not the timing.
  const std::string s =
      spec("nmea: {sentences: [HDT, GGA], position_every: 5}\ndeadlines: {miss_budget: 1000}\n");
  const auto r = run_cli("hil " + s + " --log " + log() + " --track " + (dir_ / "t.csv").string() +
                         " --summary " + (dir_ / "s.json").string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["cycles"], 11);  // t = 0, 0.1, ..., 1 (sample_time 0.1 of the design spec)
  EXPECT_EQ(j["sentences_sent"], 11 + 3);  // HDT every cycle, GGA on cycles 0, 5, 10
  EXPECT_EQ(nlohmann::json::parse(read(dir_ / "s.json")), j);
  const std::string text = read(log());
  EXPECT_NE(text.find(" 0 tx $IIHDT,0.0,T*"), std::string::npos);
  EXPECT_NE(text.find("# summary cycles 11 misses "), std::string::npos);
  EXPECT_NE(r.err.find("hil: pseudo-terminal /dev/pts/"), std::string::npos);
  // The track: a header, then one row every dt = 0.02 s over 1 s.
  const std::string csv = read(dir_ / "t.csv");
  EXPECT_EQ(csv.rfind("t,u,v,p,r,x,y,phi,psi,delta_r,cmd_delta_r,", 0), 0u);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 51);
}

// sensors: the INS errors of a sensors file (the `keelson simulate --sensors` format) on the
// sentences: a psi bias of 2 deg (0.034906585 rad) makes the first heading, 0 deg true at the
// trim heading north, go out as 2.0.
TEST_F(HilCli, TheSpecsSensorSuiteBiasesTheSentHeading) {
  write("ins.yaml",
        "origin: {latitude_deg: 50, longitude_deg: -4}\nseed: 5\nsensors:\n  - kind: ins\n"
        "    errors: [{}, {}, {}, {}, {}, {}, {}, {}, {bias: 0.03490658503988659}, {}, {}, {}, "
        "{}, {}, {}]\n");
  const std::string s = spec(
      "sensors: {suite: ins.yaml, seed: 9}\nnmea: {sentences: [HDT]}\n"
      "deadlines: {miss_budget: 1000}\n");
  const auto r = run_cli("hil " + s + " --log " + log());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(read(log()).find(" 0 tx $IIHDT,2.0,T*"), std::string::npos) << read(log());
}

// A cycle period of 50 ns cannot be kept: every cycle after the first is late, the budget of 2
// is exceeded, the command exits 1 and the log and summary are written all the same.
TEST_F(HilCli, ExceedingTheMissBudgetExitsOneWithTheRecordWritten) {
  const std::string s =
      spec("time_factor: 5e-7\ndeadlines: {late_tolerance: 0, miss_budget: 2}\n", "^time_factor");
  const auto r =
      run_cli("hil " + s + " --log " + log() + " --summary " + (dir_ / "s.json").string());
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("deadline misses, more than the budget of 2"), std::string::npos) << r.err;
  const nlohmann::json j = nlohmann::json::parse(read(dir_ / "s.json"));
  EXPECT_GT(j["misses"].get<int>(), 2);
  EXPECT_FALSE(j["ok"].get<bool>());
  EXPECT_NE(read(log()).find(" miss "), std::string::npos);
}

// SIGTERM during a 60 s run at real time: the run ends at the next cycle, exit 0, stopped.
TEST_F(HilCli, SigtermStopsTheRunCleanly) {
  const std::string s = spec("duration: 60\ntime_factor: 1\n", "^(duration|time_factor)");
  const auto r = run_cli("hil " + s + " --log " + log() +
                         " --json & pid=$!; sleep 0.5; kill -TERM "
                         "$pid; wait $pid");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["stopped"].get<bool>());
  EXPECT_LT(j["t_end"].get<double>(), 10.0);
  EXPECT_NE(read(log()).find("# summary cycles "), std::string::npos);
}

TEST_F(HilCli, ALinkThatDoesNotOpenIsBadInputAndKeepsTheLog) {
  const std::string s = spec("link: {serial: {device: /dev/ttyKEELSON9, baud: 4800}}\n", "^link");
  const auto r = run_cli("hil " + s + " --log " + log());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("cannot open serial device /dev/ttyKEELSON9: No such file or directory"),
            std::string::npos)
      << r.err;
  EXPECT_NE(read(log()).find("# error cannot open serial device"), std::string::npos);
}

// One spec error of each kind: the message names the file, the line and the field.
TEST_F(HilCli, EveryBadFieldIsNamedWithItsLine) {
  struct Case {
    std::string extra, drop, expected;
  };
  const std::vector<Case> cases = {
      {"", "^design", "design: missing: the design spec"},
      {"colour: red\n", "^$", "colour"},
      {"protocol: morse\n", "^protocol", "hil.yaml:6: protocol: 'morse' is not one of seed, nmea"},
      {"link: {pty: {}, serial: {device: /dev/null}}\n", "^link",
       "hil.yaml:6: link: give exactly one of udp, serial, pty"},
      {"link: {udp: {local: 127.0.0.1, remote: 127.0.0.1:10110}}\n", "^link",
       "hil.yaml:6: link.udp.local: UDP endpoint '127.0.0.1': expected an IPv4 address and a port"},
      {"link: {serial: {device: /dev/ttyS0, baud: 4801}}\n", "^link",
       "hil.yaml:6: link.serial.baud: 4801 is not supported"},
      {"origin: {latitude_deg: 95, longitude_deg: 0}\n", "^origin",
       "hil.yaml:6: origin.latitude_deg"},
      {"", "^origin", "origin: missing"},
      {"reply_wait: 0.01\n", "^$", "hil.yaml:7: reply_wait: must be shorter than a cycle"},
      {"deadlines: {miss_budget: -1}\n", "^$", "hil.yaml:7: deadlines.miss_budget"},
      {"actuators: {rudder: delta_x}\n", "^$",
       "hil.yaml:7: actuators.rudder: the vehicle has no input 'delta_x'"},
      {"actuators: {rudder_sign: 2}\n", "^$", "hil.yaml:7: actuators.rudder_sign: must be 1 or -1"},
      {"nmea: {sentences: [HDT, XDR]}\n", "^$",
       "hil.yaml:7: nmea.sentences[1]: 'XDR' is not one of HDT, ROT, RSA, GGA, VTG"},
      {"nmea: {talker: ii}\n", "^$", "hil.yaml:7: nmea.talker: must be two capital letters"},
      {"seed: {magll_every: 50}\n", "^$", "hil.yaml:7: seed: belongs to protocol seed"},
      {"protocol: seed\n", "^protocol", "seed.servo: missing"},
      {"protocol: seed\nseed: {servo: {max_rate_deg_s: 0, limit_deg: 35}}\n", "^protocol",
       "hil.yaml:7: seed.servo.max_rate_deg_s: must be > 0"},
      {"scenario: storm\n", "^$", "hil.yaml:7: scenario: "},
      {"duration: -1\n", "^duration", "hil.yaml:6: duration: must be > 0"},
      {"sensors: {seed: 3}\n", "^$", "hil.yaml:7: sensors.suite: missing"},
      {"sensors: {suite: seed000-suite, seed: -3}\n", "^$", "hil.yaml:7: sensors.seed"},
      {"sensors: {suite: no-such-suite}\n", "^$", "hil.yaml:7: sensors.suite: "},
      // The built-in suite's INS has no lever arm; a suite of a depth gauge alone has no INS.
      {"sensors: {suite: gauge.yaml}\n", "^$",
       "hil.yaml:7: sensors.suite: the sensor suite has no ins"},
  };
  write("gauge.yaml",
        "origin: {latitude_deg: 50, longitude_deg: -4}\nsensors:\n  - kind: depth_gauge\n");
  for (const Case& c : cases) {
    const auto r = run_cli("hil " + spec(c.extra, c.drop) + " --log " + log());
    EXPECT_EQ(r.exit_code, 2) << c.expected << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << c.expected << "\n" << r.err;
    EXPECT_FALSE(std::filesystem::exists(log())) << c.expected;  // bad input writes nothing
  }
}

}  // namespace
