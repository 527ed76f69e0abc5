// `keelson export --hil`: beside an exported controller (PID, PID cascade, state space, MPC with
// an observer of its states), an autopilot program that talks to a
// hardware-in-the-loop run (keelson hil, docs/hil.md) over UDP or a serial port. The program
// embeds hil/nmea_codec.inc (the sentences) and hil/link_posix.inc (the system calls) verbatim,
// the texts the library itself compiles, so the simulation and the autopilot cannot disagree on
// a byte or a termios flag; it adds only the mapping from sentences to the controller's signals.
#include <array>
#include <string>
#include <vector>

#include "codegen.hpp"
#include "keelson/common/error.hpp"
#include "keelson/export/export.hpp"

namespace keelson::exporting::detail {

namespace {

// The program; @NS@ the controller's namespace, @...@ the tables below.
constexpr const char* kProgram = R"autopilot(#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <csignal>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <system_error>
#include <vector>

#include "@NS@.hpp"

namespace @NS@_hil {

// ---- hil/nmea_codec.inc (verbatim) ----
@CODEC@
// ---- hil/link_posix.inc (verbatim) ----
@LINK@
// ---- the autopilot ----

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadPerDeg = kPi / 180.0;
// Where each input of the controller's step() comes from: 0 psi (HDT, MAMOD), 1 r (ROT), 2
// delta_r (RSA, MAMOD), 3 u and 4 v over ground (VTG's speed and course with the heading), 5 the
// set course psi_ref, 6 the course error e_psi = psi_ref - psi. Sentences: 0 heading, 1 ROT,
// 2 rudder angle, 3 VTG; a sample waits for each one that kNeeds. Each command: 0 rudder order
// (ROR; the seed's two bytes), 1 thrust (PKLST).
constexpr int kNumInputs = @NI@;
constexpr std::array<int, kNumInputs> kInputSource{{@SOURCES@}};
constexpr int kNumSentences = 4;
constexpr std::array<bool, kNumSentences> kNeeds{{@NEEDS@}};
constexpr int kNumCommands = @NC@;
constexpr std::array<int, kNumCommands> kCommandKind{{@KINDS@}};
constexpr int kRudderCommand = @RUDDER@;  // index of the rudder command, -1: none

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_signal(int) { g_stop = 1; }

struct Options {
  bool udp = false, seed = false;
  std::uint32_t local_address = 0, remote_address = 0;
  std::uint16_t local_port = 0, remote_port = 0;
  const char* device = nullptr;
  int baud = 38400;
  double course_deg = 0.0;
  std::vector<double> course_t, course_value;  // --course-file knots [s], [deg]
  double rudder_sign = -1.0;     // wire angle = rudder_sign * delta_r (SNAME: -1)
  double servo_max_rate = 0.0;   // [rad/s] seed: the steering gear's full speed
  long samples = -1;             // stop after this many samples; -1: at SIGINT / SIGTERM
  const char* talker = "AP";
};

int usage(const char* why) {
  std::fprintf(stderr,
               "@NS@_autopilot: %s\n"
               "usage: @NS@_autopilot (--udp LOCAL REMOTE | --serial DEVICE BAUD) [--seed]\n"
               "  [--course DEG | --course-file FILE] [--rudder-sign 1|-1]\n"
               "  [--servo-max-rate DEG_S] [--talker XX] [--samples N]\n",
               why);
  return 2;
}

bool read_number(const char* text, double* value) {
  const char* end = text + std::strlen(text);
  const auto r = std::from_chars(text, end, *value);
  return r.ec == std::errc() && r.ptr == end && std::isfinite(*value);
}

bool read_endpoint(const char* text, std::uint32_t* address, std::uint16_t* port) {
  const char* colon = std::strrchr(text, ':');
  if (!colon || colon - text > 15) return false;
  char host[16] = {};
  std::memcpy(host, text, static_cast<std::size_t>(colon - text));
  in_addr a{};
  unsigned p = 0;
  const char* end = text + std::strlen(text);
  const auto r = std::from_chars(colon + 1, end, p);
  if (::inet_pton(AF_INET, host, &a) != 1 || r.ec != std::errc() || r.ptr != end || p > 65535)
    return false;
  *address = ntohl(a.s_addr);
  *port = static_cast<std::uint16_t>(p);
  return true;
}

// "t_s course_deg" per line, t increasing; '#' starts a comment.
bool read_course_file(const char* path, Options& o) {
  std::FILE* f = std::fopen(path, "r");
  if (!f) return false;
  char line[256];
  bool ok = true;
  while (ok && std::fgets(line, sizeof line, f)) {
    if (line[0] == '#' || line[0] == '\n') continue;
    char* space = std::strchr(line, ' ');
    char* nl = std::strchr(line, '\n');
    if (nl) *nl = 0;
    if (!space) {
      ok = false;
      break;
    }
    *space = 0;
    double t = 0.0, v = 0.0;
    ok = read_number(line, &t) && read_number(space + 1, &v) &&
         (o.course_t.empty() || t > o.course_t.back());
    o.course_t.push_back(t);
    o.course_value.push_back(v);
  }
  std::fclose(f);
  return ok && !o.course_t.empty();
}

int parse(int argc, char** argv, Options& o) {
  bool link = false;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const bool has1 = i + 1 < argc, has2 = i + 2 < argc;
    double v = 0.0;
    if (!std::strcmp(a, "--udp") && has2) {
      if (!read_endpoint(argv[i + 1], &o.local_address, &o.local_port) ||
          !read_endpoint(argv[i + 2], &o.remote_address, &o.remote_port))
        return usage("--udp: expected LOCAL and REMOTE as a.b.c.d:port");
      o.udp = link = true;
      i += 2;
    } else if (!std::strcmp(a, "--serial") && has2) {
      o.device = argv[i + 1];
      if (!read_number(argv[i + 2], &v) || link_speed(static_cast<int>(v)) == B0)
        return usage("--serial: baud must be 4800, 9600, 19200, 38400, 57600 or 115200");
      o.baud = static_cast<int>(v);
      link = true;
      i += 2;
    } else if (!std::strcmp(a, "--seed")) {
      o.seed = true;
    } else if (!std::strcmp(a, "--course") && has1 && read_number(argv[i + 1], &v)) {
      o.course_deg = v;
      ++i;
    } else if (!std::strcmp(a, "--course-file") && has1) {
      if (!read_course_file(argv[++i], o)) return usage("--course-file: cannot read its knots");
    } else if (!std::strcmp(a, "--rudder-sign") && has1 && read_number(argv[i + 1], &v) &&
               (v == 1.0 || v == -1.0)) {
      o.rudder_sign = v;
      ++i;
    } else if (!std::strcmp(a, "--servo-max-rate") && has1 && read_number(argv[i + 1], &v) &&
               v > 0.0) {
      o.servo_max_rate = v * kRadPerDeg;
      ++i;
    } else if (!std::strcmp(a, "--samples") && has1 && read_number(argv[i + 1], &v) && v >= 0) {
      o.samples = static_cast<long>(v);
      ++i;
    } else if (!std::strcmp(a, "--talker") && has1 && std::strlen(argv[i + 1]) == 2) {
      o.talker = argv[++i];
    } else {
      return usage(a);
    }
  }
  if (!link) return usage("give --udp or --serial");
  if (o.seed && (kRudderCommand < 0 || !(o.servo_max_rate > 0.0)))
    return usage("--seed steers a rudder servo: give --servo-max-rate");
  if (o.seed && (kNeeds[1] || kNeeds[3]))
    return usage("--seed: $MAMOD carries the heading and the rudder angle only, and this "
                 "controller needs ROT or VTG");
  return 0;
}

// The set course at t [s]: --course, or the --course-file knots, linear in between [deg].
double course_deg(const Options& o, double t) {
  const std::vector<double>& k = o.course_t;
  if (k.empty()) return o.course_deg;
  if (t <= k.front()) return o.course_value.front();
  for (std::size_t i = 1; i < k.size(); ++i)
    if (t <= k[i])
      return o.course_value[i - 1] +
             (o.course_value[i] - o.course_value[i - 1]) * (t - k[i - 1]) / (k[i] - k[i - 1]);
  return o.course_value.back();
}

struct Link {
  int fd = -1;
  const Options* o = nullptr;
  bool send(const char* bytes, std::size_t size) const {
    bool no_room = false;
    const LinkResult r =
        o->udp ? link_udp_send(fd, o->remote_address, o->remote_port, bytes, size, &no_room)
               : link_write_all(fd, bytes, size, &no_room);
    if (!r.ok()) std::fprintf(stderr, "@NS@_autopilot: %s the link: %s\n", r.what, std::strerror(r.error));
    if (no_room) std::fprintf(stderr, "@NS@_autopilot: no room on the link for 1 s\n");
    return r.ok() && !no_room;
  }
};

class Autopilot {
 public:
  Autopilot(const Options& o, const Link& link) : o_(o), link_(link) {}

  // One sentence from the simulation; false if a reply could not be sent.
  bool sentence(const char* text, std::size_t length) {
    if (o_.seed) {
      ModData m;
      if (nmea_parse(text, length, &m).ok()) {
        heading_deg_ = m.heading_deg;
        rudder_wire_deg_ = m.rudder_deg;
        fresh_[0] = fresh_[2] = true;
      }
    } else {
      HdtData h;
      RotData r;
      RsaData s;
      VtgData v;
      if (nmea_parse(text, length, &h).ok()) {
        heading_deg_ = h.heading_deg;
        fresh_[0] = true;
      } else if (nmea_parse(text, length, &r).ok() && r.valid) {
        rate_ = r.rate_deg_per_min * kRadPerDeg / 60.0;
        fresh_[1] = true;
      } else if (nmea_parse(text, length, &s).ok() && s.starboard_valid) {
        rudder_wire_deg_ = s.starboard_deg;
        fresh_[2] = true;
      } else if (nmea_parse(text, length, &v).ok() && std::isfinite(v.course_true_deg) &&
                 (std::isfinite(v.speed_kmh) || std::isfinite(v.speed_knots))) {
        // km/h when given: its one decimal is the finer (0.028 m/s against 0.051 m/s).
        speed_ = std::isfinite(v.speed_kmh) ? v.speed_kmh / 3.6 : v.speed_knots * 1852.0 / 3600.0;
        course_over_ground_deg_ = v.course_true_deg;
        fresh_[3] = true;
      }
    }
    for (std::size_t i = 0; i < fresh_.size(); ++i)
      if (kNeeds[i] && !fresh_[i]) return true;
    return step();
  }
  long samples() const { return k_; }

 private:
  // The value of input source `source` (kInputSource) from the latest sentences [SI].
  double input(int source, double course_rad) const {
    const double psi = heading_deg_ * kRadPerDeg;
    const double drift = (course_over_ground_deg_ - heading_deg_) * kRadPerDeg;
    switch (source) {
      case 0: return psi;
      case 1: return rate_;
      case 2: return o_.rudder_sign * rudder_wire_deg_ * kRadPerDeg;
      case 3: return speed_ * std::cos(drift);
      case 4: return speed_ * std::sin(drift);
      case 5: return course_rad;
      default: return course_rad - psi;
    }
  }

  // Sample k at t_k = k kSampleTime: the controller's absolute step() and the replies.
  bool step() {
    fresh_.fill(false);
    const double t = static_cast<double>(k_++) * @NS@::Controller<double>::kSampleTime;
    const double course = course_deg(o_, t);
    std::array<double, kNumInputs> in{};
    for (std::size_t i = 0; i < in.size(); ++i) in[i] = input(kInputSource[i], course * kRadPerDeg);
@CALL@
    if (o_.seed) return send_seed(u[static_cast<std::size_t>(kRudderCommand)], course);
    for (int j = 0; j < kNumCommands; ++j) {
      const double v = u[static_cast<std::size_t>(j)];
      char out[kNmeaMaxSentence];
      CodecResult c;
      if (kCommandKind[static_cast<std::size_t>(j)] == 0) {
        RorData ror;
        ror.starboard_deg = o_.rudder_sign * v / kRadPerDeg;
        c = nmea_format(out, sizeof out, o_.talker, ror);
      } else {
        ThrustOrderData thrust;
        thrust.demand = v;
        c = nmea_format(out, sizeof out, o_.talker, thrust);
      }
      if (!c.ok() || !link_.send(out, c.length)) return false;
    }
    return true;
  }

  // The seed's two bytes: drive towards the ordered angle at the speed (in eighths of the
  // servo's maximum) that reaches it in one sample, then the course error.
  bool send_seed(double order, double course) {
    const double error_deg = o_.rudder_sign * order / kRadPerDeg - rudder_wire_deg_;
    const double full_deg = o_.servo_max_rate / kRadPerDeg *
                            @NS@::Controller<double>::kSampleTime;  // one sample at 8/8
    RudderCommand c;
    c.drive = true;
    c.speed_eighths = static_cast<int>(std::lround(std::fabs(error_deg) / full_deg * 8.0));
    if (c.speed_eighths > 8) c.speed_eighths = 8;
    c.direction = c.speed_eighths == 0 ? RudderDirection::Brake
                  : error_deg > 0.0    ? RudderDirection::Starboard
                                       : RudderDirection::Port;
    const double course_error = std::remainder(course - heading_deg_, 360.0);
    std::uint8_t bytes[2] = {encode_rudder_command(c), 0};
    if (!encode_course_error(course_error, &bytes[1]).ok()) return false;
    return link_.send(reinterpret_cast<const char*>(bytes), 2);
  }

  const Options& o_;
  const Link& link_;
  @NS@::Controller<double> controller_;
  std::array<bool, kNumSentences> fresh_{};
  double heading_deg_ = 0.0, rudder_wire_deg_ = 0.0, rate_ = 0.0, speed_ = 0.0;
  double course_over_ground_deg_ = 0.0;
  long k_ = 0;
};

int open_link(const Options& o, int* fd) {
  std::uint16_t bound = 0;
  const LinkResult r = o.udp ? link_udp_open(o.local_address, o.local_port, fd, &bound)
                             : link_serial_open(o.device, o.baud, fd);
  if (!r.ok()) {
    std::fprintf(stderr, "@NS@_autopilot: %s %s: %s\n", r.what, o.udp ? "UDP" : o.device,
                 std::strerror(r.error));
    return 2;
  }
  if (o.udp)
    std::fprintf(stderr, "@NS@_autopilot: ready on UDP port %u\n", static_cast<unsigned>(bound));
  else
    std::fprintf(stderr, "@NS@_autopilot: ready on %s\n", o.device);
  return 0;
}

int run(const Options& o) {
  Link link;
  link.o = &o;
  if (open_link(o, &link.fd) != 0) return 2;
  Autopilot pilot(o, link);
  NmeaLineAssembler lines;
  static char buffer[65536];
  while (!g_stop && (o.samples < 0 || pilot.samples() < o.samples)) {
    bool ready = false;
    LinkResult r = link_wait(link.fd, POLLIN, 100, &ready);
    for (std::size_t got = 1; r.ok() && ready && got > 0;) {
      r = link_read_some(link.fd, buffer, sizeof buffer, true, &got);
      for (std::size_t i = 0; r.ok() && i < got; ++i)
        if (lines.push(buffer[i]) == NmeaLineAssembler::Event::Sentence &&
            !pilot.sentence(lines.text(), lines.length()))
          return ::close(link.fd), 1;
    }
    if (!r.ok() && !g_stop) {
      std::fprintf(stderr, "@NS@_autopilot: %s the link: %s\n", r.what, std::strerror(r.error));
      return ::close(link.fd), 2;
    }
  }
  ::close(link.fd);
  std::fprintf(stderr, "@NS@_autopilot: %ld samples\n", pilot.samples());
  return 0;
}

}  // namespace @NS@_hil

int main(int argc, char** argv) {
  @NS@_hil::Options o;
  const int bad = @NS@_hil::parse(argc, argv, o);
  if (bad != 0) return bad;
  struct sigaction a {};
  a.sa_handler = @NS@_hil::on_signal;
  sigemptyset(&a.sa_mask);
  sigaction(SIGINT, &a, nullptr);
  sigaction(SIGTERM, &a, nullptr);
  return @NS@_hil::run(o);
}
)autopilot";

void replace_all(std::string& s, const std::string& from, const std::string& to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
}

std::string names_of(const nlohmann::json& signals) {
  std::string s;
  for (const auto& v : signals) s += (s.empty() ? "" : ", ") + v.at("name").get<std::string>();
  return s;
}

// The program's signal tables from the operating point: for each input of step() its source
// (kInputSource), the sentences a sample waits for, for each command its sentence (0 ROR, 1
// PKLST), the rudder's command index (-1 none). The inputs of step(): a PID's and a cascade's
// measurements (one per loop; outer, inner) and an MPC's (its plant states, which its observer
// measures), a state-space controller's measurements then references. `refuse` throws for a
// signal no sentence carries.
struct SignalTables {
  std::string sources, kinds;
  std::array<bool, 4> needs{};  // heading, ROT, rudder angle, VTG
  int inputs = 0, rudder = -1, commands = 0;
};

template <class Refuse>
void add_input(SignalTables& t, const std::string& n, bool reference, const Refuse& refuse) {
  static const std::vector<std::string> measured = {"psi", "r", "delta_r", "u", "v", "", "e_psi"};
  int source = -1;
  for (int i = 0; i < static_cast<int>(measured.size()); ++i)
    if (!reference && n == measured[static_cast<std::size_t>(i)]) source = i;
  if (reference && n == "psi_ref") source = 5;
  if (source < 0 && reference)
    refuse("reference '" + n + "': the program sets a course (psi_ref) only");
  if (source < 0)
    refuse("measurement '" + n +
           "' is not carried by the sentences of a HIL run (psi: HDT or MAMOD, r: ROT, delta_r: "
           "RSA or MAMOD, u and v over ground: VTG with HDT, e_psi: the course minus HDT)");
  if (source == 0 || source == 3 || source == 4 || source == 6) t.needs[0] = true;
  if (source == 1) t.needs[1] = true;
  if (source == 2) t.needs[2] = true;
  if (source == 3 || source == 4) t.needs[3] = true;
  t.sources += std::string(t.sources.empty() ? "" : ", ") + std::to_string(source);
  ++t.inputs;
}

template <class Refuse>
SignalTables signal_tables(const std::string& kind, const nlohmann::json& op,
                           const Refuse& refuse) {
  SignalTables t;
  for (const auto& m : op.at("measurements")) add_input(t, m.at("name"), false, refuse);
  const nlohmann::json& refs = op.at("references");
  for (std::size_t i = 0; i < refs.size(); ++i) {
    const std::string n = refs[i].at("name");
    if (kind == "state_space") {
      add_input(t, n, true, refuse);
    } else if (n != "psi_ref" && !(kind == "pid_cascade" && i == 1)) {
      // A cascade's second reference is its inner setpoint, the outer loop's output.
      refuse("reference '" + n + "': the program sets a course (psi_ref) only");
    }
  }
  for (const auto& u : op.at("outputs")) {
    const std::string n = u.at("name");
    if (n != "delta_r" && n != "n")
      refuse("command '" + n + "' has no sentence (delta_r: ROR, n: PKLST)");
    if (n == "delta_r") t.rudder = t.commands;
    t.kinds += std::string(t.kinds.empty() ? "" : ", ") + (n == "delta_r" ? "0" : "1");
    ++t.commands;
  }
  return t;
}

// The call of the controller's absolute step() on the inputs `in` (kInputSource order) and the
// course [deg], for each kind (export/src/codegen_pid.cpp, codegen_state_space.cpp,
// codegen_mpc.cpp).
std::string step_call(const std::string& kind) {
  if (kind == "pid")
    return "    @NS@::Controller<double>::Loops r{}, y{};\n"
           "    r.fill(course * kRadPerDeg);\n"
           "    for (int i = 0; i < kNumInputs; ++i)\n"
           "      y[static_cast<std::size_t>(i)] = in[static_cast<std::size_t>(i)];\n"
           "    const auto& u = controller_.step(r, y);";
  if (kind == "pid_cascade")
    return "    const @NS@::Controller<double>::Measurements y{{in[0], in[1]}};  // outer, inner\n"
           "    const auto& u = controller_.step(course * kRadPerDeg, y);";
  if (kind == "mpc")
    return "    @NS@::Controller<double>::Measurement y{};  // the observer's: the states\n"
           "    for (int i = 0; i < kNumInputs; ++i)\n"
           "      y[static_cast<std::size_t>(i)] = in[static_cast<std::size_t>(i)];\n"
           "    @NS@::Controller<double>::Preview r{};  // the course held over the horizon\n"
           "    r.fill(course * kRadPerDeg);\n"
           "    const auto& u = controller_.step(y, r);";
  return "    @NS@::Controller<double>::Input y{};  // measurements, then references\n"
         "    for (int i = 0; i < kNumInputs; ++i)\n"
         "      y[static_cast<std::size_t>(i)] = in[static_cast<std::size_t>(i)];\n"
         "    const auto& u = controller_.step(y);";
}

}  // namespace

GeneratedFile hil_autopilot(const nlohmann::json& report, const std::string& context) {
  const auto refuse = [&](const std::string& why) {
    throw InputError(context + ": --hil: " + why);
  };
  const std::string kind = report.value("kind", "?");
  if (kind == "mpc" && !report.value("observer_measures_states", false))
    refuse(
        "the program feeds an MPC through its observer when that measures the plant's states "
        "themselves (C = [I 0]); this MPC has " +
        std::string(report.value("observer_measurements", 0) > 0 ? "another observer"
                                                                 : "no observer") +
        " (design it with every state measured, or export the PID, cascade or state-space "
        "design)");
  if (kind != "pid" && kind != "pid_cascade" && kind != "state_space" && kind != "mpc")
    refuse("unknown controller kind '" + kind + "'");
  if (!report.contains("operating_point"))
    refuse(
        "the controller file has no \"operating_point\": the program exchanges the vehicle's "
        "absolute signals, so it needs the trim (keelson design writes it)");
  const nlohmann::json& op = report.at("operating_point");
  const SignalTables t = signal_tables(kind, op, refuse);
  const std::string ns = report.at("namespace");
  std::string text = banner(
      ns + "_autopilot.cpp: the " + ns +
          " controller as an autopilot program for a "
          "hardware-in-the-loop run",
      {"Build (POSIX, C++17, beside " + ns + ".hpp):",
       "  c++ -std=c++17 -O2 " + ns + "_autopilot.cpp -o " + ns + "_autopilot",
       "Run: ./" + ns + "_autopilot --udp 127.0.0.1:10110 127.0.0.1:10111 --course 30",
       "  or --serial /dev/ttyUSB0 38400; --seed for $MAMOD and the two-byte replies",
       "  (with --servo-max-rate DEG_S); --course-file FILE (\"t_s course_deg\" knots, linear);",
       "  --rudder-sign (wire angle = sign * delta_r, default -1, SNAME); --samples N.",
       "Inputs of step() (" + kind + "): " + names_of(op.at("measurements")) +
           (kind == "state_space" && !op.at("references").empty()
                ? ", " + names_of(op.at("references"))
                : std::string()) +
           " (psi from HDT or MAMOD, r from ROT,",
       "  delta_r from RSA or MAMOD, u and v over ground from VTG and HDT, psi_ref the course,",
       "  e_psi the course minus psi); sample k (t_k = k kSampleTime) is taken when each",
       "  sentence they need has arrived since sample k-1; the course is psi_ref.",
       "Commands: " + names_of(op.at("outputs")) + " (delta_r as ROR, n as $PKLST on shaft 0 in",
       "  the vehicle's unit; with --seed the rudder byte drives towards the order at the speed",
       "  that reaches it in one sample, then the course-error byte).",
       "Exit: 0 after --samples or at SIGINT/SIGTERM; 1 a reply not sent; 2 bad arguments or a",
       "  link that does not open."});
  std::string needs;
  for (bool n : t.needs) needs += std::string(needs.empty() ? "" : ", ") + (n ? "true" : "false");
  std::string program = kProgram;
  replace_all(program, "@CODEC@", embedded_sources().at("nmea_codec"));
  replace_all(program, "@LINK@", embedded_sources().at("link_posix"));
  replace_all(program, "@CALL@", step_call(kind));
  replace_all(program, "@NI@", std::to_string(t.inputs));
  replace_all(program, "@SOURCES@", t.sources);
  replace_all(program, "@NEEDS@", needs);
  replace_all(program, "@NC@", std::to_string(t.commands));
  replace_all(program, "@KINDS@", t.kinds);
  replace_all(program, "@RUDDER@", std::to_string(t.rudder));
  replace_all(program, "@NS@", ns);
  return {ns + "_autopilot.cpp", text + program};
}

}  // namespace keelson::exporting::detail
