// The real-time runner (keelson/hil/runner.hpp): the vehicle model stepped by modeling::simulate,
// whose input law waits for the clock and talks to the autopilot once per cycle.
#include "keelson/hil/runner.hpp"

#include <signal.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <vector>

#include "keelson/common/error.hpp"
#include "keelson/common/format.hpp"
#include "keelson/hil/nmea.hpp"
#include "keelson/modeling/navigation.hpp"

namespace keelson::hil {

namespace {

constexpr double kDegPerRad = 180.0 / M_PI;
constexpr double kMetresPerSecondPerKnot = 1852.0 / 3600.0;  // the international knot

std::int64_t monotonic_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// Sleeps until the absolute monotonic time `due_ns`; a signal ends the sleep early only when
// `stop` is set (the caller checks it).
void sleep_until(std::int64_t due_ns, const volatile std::sig_atomic_t* stop) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(due_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(due_ns % 1'000'000'000);
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR)
    if (stop && *stop) return;
}

IntervalStatistics statistics(std::vector<double> v) {
  IntervalStatistics s;
  s.count = static_cast<long>(v.size());
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  double sum = 0.0;
  for (double e : v) sum += e;
  s.mean = sum / static_cast<double>(v.size());
  s.median = v[v.size() / 2];
  s.p99 = v[std::min(v.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(v.size())))];
  s.max = v.back();
  return s;
}

// Printable ASCII as is, other bytes as \xHH (CR LF of a sentence left out by the caller).
std::string escaped(std::string_view text) {
  std::string out;
  for (unsigned char c : text) {
    if (c >= 0x20 && c < 0x7f && c != '\\') {
      out += static_cast<char>(c);
    } else {
      char hex[5];
      std::snprintf(hex, sizeof hex, "\\x%02X", c);
      out += hex;
    }
  }
  return out;
}

std::string_view without_line_end(std::string_view s) {
  while (!s.empty() && (s.back() == '\r' || s.back() == '\n')) s.remove_suffix(1);
  return s;
}

double wrap_360(double deg) {
  const double w = std::fmod(deg, 360.0);
  return w < 0.0 ? w + 360.0 : w;
}

void validate(const RunnerSetup& s) {
  const auto fail = [](const std::string& field, const std::string& what) {
    throw InputError("hil runner: " + field + ": " + what);
  };
  if (!s.model) fail("model", "missing");
  const modeling::Model& m = *s.model;
  if (s.x0.size() != m.num_states()) fail("x0", "needs one value per state of the model");
  if (s.u0.size() != m.num_inputs()) fail("u0", "needs one value per input of the model");
  if (!(s.dt > 0.0) || !std::isfinite(s.dt)) fail("dt", "must be positive");
  const double hold = s.sample_time / s.dt;
  if (!(s.sample_time > 0.0) || std::fabs(hold - std::round(hold)) > 1e-9 * hold)
    fail("sample_time", "must be a positive multiple of dt = " + format_double(s.dt));
  if (!(s.duration > 0.0) || !std::isfinite(s.duration)) fail("duration", "must be positive");
  if (!(s.time_factor > 0.0) || !std::isfinite(s.time_factor))
    fail("time_factor", "must be positive");
  if (!(s.reply_wait >= 0.0) || s.reply_wait >= s.sample_time * s.time_factor)
    fail("reply_wait", "must be in [0, sample_time time_factor)");
  if (m.state_index("psi") < 0) fail("model", "has no heading state psi to send");
  if (s.rudder_sign != 1.0 && s.rudder_sign != -1.0) fail("rudder_sign", "must be 1 or -1");
  if (!s.rudder_input.empty() && m.input_index(s.rudder_input) < 0)
    fail("rudder_input", "the vehicle has no input '" + s.rudder_input + "'");
  if (!s.thrust_input.empty() && m.input_index(s.thrust_input) < 0)
    fail("thrust_input", "the vehicle has no input '" + s.thrust_input + "'");
  if (s.magll_every < 1) fail("magll_every", "must be at least 1");
  if (s.nmea.position_every < 1) fail("nmea.position_every", "must be at least 1");
  if (s.protocol == HilProtocol::kSeed) {
    if (s.rudder_input.empty()) fail("rudder_input", "the seed protocol steers a rudder");
    s.servo.validate();
  }
}

}  // namespace

GeodeticPoint flat_earth_position(const GeodeticPoint& origin, double north, double east) {
  const double lat0 = origin.latitude_deg / kDegPerRad;
  const double dlat = north / modeling::navigation::meridian_radius(lat0);
  const double dlon = east / (modeling::navigation::transverse_radius(lat0) * std::cos(lat0));
  return {origin.latitude_deg + dlat * kDegPerRad, origin.longitude_deg + dlon * kDegPerRad};
}

SentenceSensors sentence_sensors(const modeling::navigation::SensorConfig& suite,
                                 std::uint64_t seed) {
  namespace nav = modeling::navigation;
  const auto ins =
      std::find_if(suite.sensors.begin(), suite.sensors.end(),
                   [](const nav::SensorSpec& x) { return x.kind == nav::SensorKind::ins; });
  if (ins == suite.sensors.end())
    throw InputError(
        "the sensor suite has no ins: the sentences carry an INS's heading, rate, "
        "position and velocity");
  if (!ins->lever_arm.isZero())
    throw InputError("the ins lever_arm must be [0, 0, 0]: the sentences report the body origin");
  const std::vector<std::string> names = nav::sensor_channel_names(*ins);
  const auto error = [&](const char* channel) {
    if (ins->errors.empty()) return nav::ChannelError{};
    if (ins->errors.size() == 1) return ins->errors.front();
    // Channel names are PREFIX_channel, in the order of the errors.
    const std::string suffix = std::string("_") + channel;
    std::size_t i = 0;
    while (names[i].compare(names[i].size() - suffix.size(), suffix.size(), suffix) != 0) ++i;
    return ins->errors[i];
  };
  SentenceSensors s;
  s.enabled = true;
  s.heading = error("psi");
  s.rate_of_turn = error("wz");
  s.latitude = error("lat");
  s.longitude = error("lon");
  s.north_velocity = error("vN");
  s.east_velocity = error("vE");
  s.seed = seed;
  return s;
}

namespace {

// One run: the state of the loop between the calls of the input law.
class Runner {
 public:
  Runner(const RunnerSetup& s, Link& link)
      : s_(s),
        m_(*s.model),
        link_(link),
        hold_(std::lround(s.sample_time / s.dt)),
        period_ns_(s.sample_time * s.time_factor * 1e9),
        late_ns_(s.late_tolerance >= 0.0 ? s.late_tolerance * 1e9 : 0.1 * period_ns_),
        applied_(s.u0),
        lower_(m_.input_lower()),
        upper_(m_.input_upper()),
        rudder_(s.rudder_input.empty() ? -1 : m_.input_index(s.rudder_input)),
        thrust_(s.thrust_input.empty() ? -1 : m_.input_index(s.thrust_input)),
        rng_(s.sensors.seed) {
    if (s.protocol == HilProtocol::kSeed)
      servo_.emplace(s.servo,
                     std::clamp(s.rudder_sign * s.u0[rudder_], -s.servo.limit, s.servo.limit));
    // The angle the boat's rudder sensor reads: the actuator state if the model has one.
    rudder_state_ = rudder_ < 0 ? -1 : m_.state_index(s.rudder_input);
  }

  RunnerSummary run();

 private:
  Eigen::VectorXd law(double t, const Eigen::VectorXd& x);
  void cycle(double t, const Eigen::VectorXd& x);
  void send(double t, const Eigen::VectorXd& x);
  void send_nmea(double t, const Eigen::VectorXd& x, double rudder_wire_deg);
  void put(double t, const std::string& sentence);
  bool receive(double t);  // true if a command was applied
  bool receive_seed(double t, const std::string& bytes);
  bool receive_nmea(double t, const std::string& bytes);
  bool apply_nmea(double t, const std::string& sentence);
  void event(double t, const char* what, std::string_view text);
  double wall() const { return static_cast<double>(monotonic_ns() - start_ns_) * 1e-9; }
  // What the sensor reads of the true value x (x itself with the sensors off).
  double sensed(const modeling::navigation::ChannelError& e, double x) {
    return s_.sensors.enabled ? modeling::navigation::channel_reading(e, x, normal_, rng_) : x;
  }
  GeodeticPoint sensed_position(const Eigen::VectorXd& x) {
    const GeodeticPoint p = flat_earth_position(s_.origin, state(x, "x"), state(x, "y"));
    if (!s_.sensors.enabled) return p;
    return {sensed(s_.sensors.latitude, p.latitude_deg / kDegPerRad) * kDegPerRad,
            sensed(s_.sensors.longitude, p.longitude_deg / kDegPerRad) * kDegPerRad};
  }
  double state(const Eigen::VectorXd& x, const char* name) const {
    const int i = m_.state_index(name);
    return i < 0 ? 0.0 : x[i];
  }

  const RunnerSetup& s_;
  const modeling::Model& m_;
  Link& link_;
  long hold_;
  double period_ns_, late_ns_;
  Eigen::VectorXd applied_, lower_, upper_;
  int rudder_, thrust_, rudder_state_ = -1;
  std::optional<RudderServo> servo_;
  SentenceReader reader_;
  AutopilotReplyAssembler assembler_;
  std::int64_t start_ns_ = 0;
  long steps_ = 0, cycle_ = 0;
  bool stopped_ = false;
  std::vector<double> lateness_, latency_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  RunnerSummary r_;
};

RunnerSummary Runner::run() {
  modeling::SimulationOptions o;
  o.t_final = s_.duration;
  o.dt = s_.dt;
  o.environment = s_.environment;
  o.keep_samples = s_.keep_trajectory;
  o.stop = [this](double, const Eigen::VectorXd&) { return stopped_; };
  modeling::Trajectory names;
  names.state_names = m_.state_names();
  names.input_names = m_.input_names();
  if (s_.track) {
    names.write_csv_header(*s_.track);
    o.on_sample = [this](double t, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
      modeling::Trajectory::write_csv_row(*s_.track, t, x, u);
    };
  }
  if (s_.log) *s_.log << "# t_wall_s t_model_s event text\n";
  start_ns_ = monotonic_ns();
  r_.trajectory = modeling::simulate(
      m_, s_.x0, [this](double t, const Eigen::VectorXd& x) { return law(t, x); }, o);
  r_.wall_time = wall();
  r_.t_end = r_.trajectory.t.back();
  r_.stopped = stopped_;
  r_.cycles = cycle_;
  r_.miss_budget = s_.miss_budget;
  r_.lateness = statistics(lateness_);
  r_.reply_latency = statistics(latency_);
  for (int i = 1; i < kProtocolStatusCount; ++i) {
    const auto st = static_cast<ProtocolStatus>(i);
    if (reader_.rejected(st) > 0)
      r_.rejected[to_string(st)] += static_cast<long>(reader_.rejected(st));
  }
  r_.trajectory.state_names = names.state_names;
  r_.trajectory.input_names = names.input_names;
  if (s_.log) {
    *s_.log << "# summary cycles " << r_.cycles << " misses " << r_.misses << " budget "
            << r_.miss_budget << " stopped " << (r_.stopped ? 1 : 0) << " t_end "
            << format_double(r_.t_end) << "\n";
    s_.log->flush();
  }
  return r_;
}

Eigen::VectorXd Runner::law(double t, const Eigen::VectorXd& x) {
  if (servo_) {
    // The steering gear moves under the held command between RK4 steps; its angle is the
    // rudder input over the next step.
    if (steps_ > 0) servo_->advance(s_.dt);
    applied_[rudder_] = s_.rudder_sign * servo_->angle();
  }
  if (steps_++ % hold_ == 0) cycle(t, x);
  return applied_;
}

void Runner::cycle(double t, const Eigen::VectorXd& x) {
  if (s_.stop && *s_.stop) {
    stopped_ = true;
    return;
  }
  const std::int64_t due =
      start_ns_ + static_cast<std::int64_t>(std::llround(static_cast<double>(cycle_) * period_ns_));
  sleep_until(due, s_.stop);
  const double late = static_cast<double>(std::max<std::int64_t>(0, monotonic_ns() - due));
  lateness_.push_back(late * 1e-9);
  if (late > late_ns_) {
    ++r_.misses;
    event(t, "miss", format_double(late * 1e-9));
  }
  ++cycle_;
  send(t, x);
  const std::int64_t sent = monotonic_ns();
  bool replied = receive(t);
  const std::int64_t until = sent + static_cast<std::int64_t>(s_.reply_wait * 1e9);
  while (!replied && s_.reply_wait > 0.0) {
    const std::int64_t left = until - monotonic_ns();
    if (left <= 0 || !link_.wait_readable(static_cast<double>(left) * 1e-9)) break;
    replied = receive(t);
  }
  if (s_.reply_wait > 0.0) {
    if (replied)
      latency_.push_back(static_cast<double>(monotonic_ns() - sent) * 1e-9);
    else
      ++r_.replies_missing;
  }
  applied_ = applied_.cwiseMax(lower_).cwiseMin(upper_);
}

void Runner::send(double t, const Eigen::VectorXd& x) {
  const double angle =
      rudder_state_ >= 0 ? x[rudder_state_] : (rudder_ >= 0 ? applied_[rudder_] : 0.0);
  const double rudder_wire_deg = rudder_ >= 0 ? s_.rudder_sign * angle * kDegPerRad : std::nan("");
  if (s_.protocol == HilProtocol::kNmea) return send_nmea(t, x, rudder_wire_deg);
  const double heading_deg = wrap_360(sensed(s_.sensors.heading, state(x, "psi")) * kDegPerRad);
  put(t, format_sentence(ModData{heading_deg, 'T', rudder_wire_deg}));
  if ((cycle_ - 1) % s_.magll_every == 0) {
    const GeodeticPoint p = sensed_position(x);
    put(t, format_sentence(MaGllData{p.latitude_deg, p.longitude_deg}));
  }
}

void Runner::send_nmea(double t, const Eigen::VectorXd& x, double rudder_wire_deg) {
  const NmeaOutputs& n = s_.nmea;
  const double phi = state(x, "phi"), theta = state(x, "theta");
  if (n.hdt) {
    const double psi = sensed(s_.sensors.heading, state(x, "psi"));
    put(t, format_sentence(HdtData{wrap_360(psi * kDegPerRad)}, s_.talker));
  }
  if (n.rot) {
    // psi_dot of the zyx Euler kinematics (Fossen 2011, sec. 2.2.1, T_Theta): (q sin phi + r cos
    // phi) / cos theta; the rate of turn of the heading, not the body yaw rate r.
    const double psi_dot =
        sensed(s_.sensors.rate_of_turn,
               (state(x, "q") * std::sin(phi) + state(x, "r") * std::cos(phi)) / std::cos(theta));
    put(t, format_sentence(RotData{psi_dot * kDegPerRad * 60.0, true}, s_.talker));
  }
  if (n.rsa && std::isfinite(rudder_wire_deg)) {
    RsaData rsa;
    rsa.starboard_deg = rudder_wire_deg;
    put(t, format_sentence(rsa, s_.talker));
  }
  if ((cycle_ - 1) % n.position_every != 0 || !(n.gga || n.vtg)) return;
  const GeodeticPoint p = sensed_position(x);
  if (n.gga) {
    GgaData g;
    g.utc_time_s = std::fmod(t, 86400.0);  // model time as the time of day from midnight UTC
    g.latitude_deg = p.latitude_deg;
    g.longitude_deg = p.longitude_deg;
    g.quality = 8;  // simulator mode
    put(t, format_sentence(g, s_.talker));
  }
  if (n.vtg) {
    // Velocity over ground: the model's own dx/dt, dy/dt (with the current) at this state.
    const Eigen::VectorXd xdot =
        m_.derivative(x, applied_, s_.environment ? s_.environment(t, x) : modeling::Environment{});
    const double vn = sensed(s_.sensors.north_velocity, xdot[m_.state_index("x")]);
    const double ve = sensed(s_.sensors.east_velocity, xdot[m_.state_index("y")]);
    VtgData v;
    v.course_true_deg = wrap_360(std::atan2(ve, vn) * kDegPerRad);
    v.speed_knots = std::hypot(vn, ve) / kMetresPerSecondPerKnot;
    v.speed_kmh = std::hypot(vn, ve) * 3.6;
    v.mode = 'S';  // simulator
    put(t, format_sentence(v, s_.talker));
  }
}

void Runner::put(double t, const std::string& sentence) {
  link_.write(sentence);
  ++r_.sentences_sent;
  r_.bytes_sent += static_cast<long>(sentence.size());
  event(t, "tx", escaped(without_line_end(sentence)));
}

bool Runner::receive(double t) {
  const std::string bytes = link_.read_available();
  if (bytes.empty()) return false;
  r_.bytes_received += static_cast<long>(bytes.size());
  return s_.protocol == HilProtocol::kSeed ? receive_seed(t, bytes) : receive_nmea(t, bytes);
}

bool Runner::receive_seed(double t, const std::string& bytes) {
  std::string hex;
  bool applied = false;
  for (unsigned char b : bytes) {
    char h[4];
    std::snprintf(h, sizeof h, hex.empty() ? "%02X" : " %02X", b);
    hex += h;
  }
  event(t, "rx-bytes", hex);
  for (unsigned char b : bytes) {
    const auto e = assembler_.push(b);
    if (e == AutopilotReplyAssembler::Event::Reply) {
      servo_->command(assembler_.rudder());
      ++r_.commands_applied;
      applied = true;
    } else if (e == AutopilotReplyAssembler::Event::Rejected) {
      ++r_.rejected[to_string(assembler_.reason())];
      char h[3];
      std::snprintf(h, sizeof h, "%02X", b);
      event(t, "reject", std::string(to_string(assembler_.reason())) + " 0 " + h);
    }
  }
  return applied;
}

bool Runner::receive_nmea(double t, const std::string& bytes) {
  const std::size_t logged = reader_.log().size();
  bool applied = false;
  for (const std::string& sentence : reader_.feed(bytes)) {
    event(t, "rx", escaped(sentence));
    applied = apply_nmea(t, sentence) || applied;
  }
  for (std::size_t i = logged; i < reader_.log().size(); ++i) {
    const Rejection& j = reader_.log()[i];
    event(t, "reject",
          std::string(to_string(j.status)) + " " + std::to_string(j.field) + " " + escaped(j.text));
  }
  return applied;
}

// ROR: the starboard (or single) rudder order; $PKLST on shaft 0: the thrust order.
bool Runner::apply_nmea(double, const std::string& sentence) {
  const std::size_t comma = sentence.find(',');
  const std::string address = sentence.substr(1, comma == std::string::npos ? 0 : comma - 1);
  if (address == "PKLST") {
    const Parsed<ThrustOrderData> p = parse_sentence<ThrustOrderData>(sentence);
    if (!p.ok()) return reader_.reject(p.status, p.field, sentence), false;
    if (thrust_ < 0 || p.value.shaft != 0 || !p.value.valid) return ++r_.commands_ignored, false;
    applied_[thrust_] =
        p.value.unit == 'R' ? p.value.demand : p.value.demand / 100.0 * upper_[thrust_];
  } else if (address.size() == 5 && address.compare(2, 3, "ROR") == 0) {
    const Parsed<RorData> p = parse_sentence<RorData>(sentence);
    if (!p.ok()) return reader_.reject(p.status, p.field, sentence), false;
    if (rudder_ < 0 || !p.value.starboard_valid || !std::isfinite(p.value.starboard_deg))
      return ++r_.commands_ignored, false;
    applied_[rudder_] = s_.rudder_sign * p.value.starboard_deg / kDegPerRad;
  } else {
    reader_.reject(ProtocolStatus::UnknownSentence, 0, sentence);
    return false;
  }
  ++r_.commands_applied;
  return true;
}

void Runner::event(double t, const char* what, std::string_view text) {
  if (!s_.log) return;
  char stamp[64];
  std::snprintf(stamp, sizeof stamp, "%.6f ", wall());
  *s_.log << stamp << format_double(t) << ' ' << what << ' ' << text << '\n';
}

volatile std::sig_atomic_t g_stop = 0;
volatile std::sig_atomic_t g_signal = 0;
struct sigaction g_previous_int {
}, g_previous_term{};

void on_stop_signal(int signal_number) {
  g_stop = 1;
  g_signal = signal_number;
}

}  // namespace

RunnerSummary run_hil(const RunnerSetup& setup, Link& link) {
  validate(setup);
  Runner runner(setup, link);
  return runner.run();
}

StopSignals::StopSignals() {
  g_stop = 0;
  g_signal = 0;
  struct sigaction a {};
  a.sa_handler = on_stop_signal;
  sigemptyset(&a.sa_mask);
  a.sa_flags = 0;  // no SA_RESTART: the sleep returns EINTR and the runner stops at once
  if (::sigaction(SIGINT, &a, &g_previous_int) < 0 ||
      ::sigaction(SIGTERM, &a, &g_previous_term) < 0)
    throw InputError("cannot install the SIGINT/SIGTERM handlers");
}

StopSignals::~StopSignals() {
  ::sigaction(SIGINT, &g_previous_int, nullptr);
  ::sigaction(SIGTERM, &g_previous_term, nullptr);
}

const volatile std::sig_atomic_t* StopSignals::flag() const noexcept {
  return &g_stop;
}
int StopSignals::signal() const noexcept {
  return static_cast<int>(g_signal);
}

}  // namespace keelson::hil
