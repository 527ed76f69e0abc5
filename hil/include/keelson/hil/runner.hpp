// keelson/hil/runner.hpp: the real-time runner of a hardware-in-the-loop run. It steps the
// nonlinear vehicle model (modeling::simulate, the same RK4 and environment as every other run)
// against the monotonic clock, one control cycle every sample_time of model time, and talks to
// an autopilot over a Link (link.hpp): every cycle it sends what the boat's sensors would send
// and applies what the autopilot has answered.
//
//   keelson::hil::RunnerSetup s;
//   s.model = &model;  s.x0 = trim.x;  s.u0 = trim.u;  s.environment = ...;
//   s.sample_time = 0.1;  s.duration = 60;  s.time_factor = 0.1;  // ten times faster
//   s.protocol = HilProtocol::kSeed;                                // $MAMOD, two-byte replies
//   keelson::hil::UdpLink link(parse_udp_endpoint("127.0.0.1:0"), autopilot);
//   std::ostringstream log;  s.log = &log;
//   const RunnerSummary r = run_hil(s, link);   // r.misses, r.lateness, r.reply_latency, ...
//
// Timing: cycle k is due at the absolute wall time start + k sample_time time_factor; the
// runner sleeps until then with clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME), so a late
// cycle does not shift the ones after it. A cycle that begins more than `late_tolerance` [s,
// wall] after it was due is a deadline miss: counted, logged, and the run fails (ok() false)
// when there are more than `miss_budget`. The lateness of every cycle is the jitter figure.
// Per cycle, at model time t_k = k sample_time:
//   1. wait until due; 2. send the sentences of the state x(t_k); 3. read what has arrived and,
//   with reply_wait > 0, wait up to reply_wait [s, wall] for the reply to this cycle; 4. apply
//   the commands received from t_k on (zero-order hold, as verification::run_closed_loop).
// With a reply inside reply_wait every cycle the loop is the in-process closed loop with the
// autopilot's law, except for the rounding of the wire's fields; without (reply_wait = 0) the
// command acts one cycle later. Between cycles the vehicle's inputs are held.
//
// Protocols (docs/hil.md lists every field):
//   kSeed (Browning 1990, ch. 9.01): sends $MAMOD (heading [deg], T; the rudder angle) every
//     cycle and $MAGLL every `magll_every`-th cycle; receives the two-byte replies, which drive
//     a RudderServo (rudder_servo.hpp) whose angle becomes the rudder input at every RK4 step.
//   kNmea: sends HDT, ROT, RSA, GGA, VTG as `nmea` chooses; receives ROR (the rudder order,
//     starboard or single field) and $PKLST (thrust order on shaft 0) and applies them to
//     rudder_input and thrust_input, clamped to the vehicle's input limits.
// Sign: wire angles are negative when the bow turns to port; wire = rudder_sign * input, so
// for an SNAME vehicle (positive delta_r, the trailing edge to port, turns the bow to port)
// rudder_sign is -1 (the default).
// Position: the model's x (north), y (east) [m] about `origin`, flat earth (flat_earth_position).
//
// Stop: `stop` (set from a SIGINT/SIGTERM handler, StopSignals) ends the run at the next cycle;
// the log is complete to that cycle and the summary says stopped. The log (one line per event,
// "t_wall t_model event text", below) and the track (CSV as Trajectory::write_csv) go to
// streams the caller owns and commits (AtomicFile: the file appears whole or not at all).
//   0.100012 0.1 tx $IIHDT,12.3,T*1F        (a sentence sent; CR LF not shown)
//   0.100250 0.1 rx $APROR,-3.2,A,,V,B*..   (a sentence received)
//   0.100251 0.1 rx-bytes 68 C5             (seed reply bytes, hex)
//   0.100300 0.1 reject bad-checksum 0 $APROR,...   (refused input, field, text escaped \xHH)
//   0.104000 0.1 miss 0.0040                (a late cycle and its lateness [s wall])
// WARNING: the runner blocks for the whole run (duration time_factor of wall time).
// WARNING: a real serial port paces bytes at its baud rate (docs/hil.md): at 4800 baud a cycle
// of 0.1 s has room for 48 bytes; choose the sentences, the rate or 38400 baud accordingly.
#pragma once

#include <csignal>
#include <cstdint>
#include <map>
#include <ostream>
#include <string>

#include <Eigen/Dense>

#include "keelson/hil/link.hpp"
#include "keelson/hil/rudder_servo.hpp"
#include "keelson/modeling/navigation.hpp"
#include "keelson/modeling/simulation.hpp"

namespace keelson::hil {

enum class HilProtocol { kSeed, kNmea };

struct GeodeticPoint {
  double latitude_deg = 0.0;   // North positive
  double longitude_deg = 0.0;  // East positive
};

// The position `north`, `east` [m] from `origin` on a flat earth tangent at the origin: the
// geodetic rates dlat = v_N / R_M, dlon = v_E / (R_N cos lat) (navigation.hpp, Yoon et al. 2018)
// integrated with the WGS-84 radii of curvature held at the origin's latitude:
//   lat = lat0 + north / R_M(lat0),  lon = lon0 + east / (R_N(lat0) cos lat0).
// Error: second order, (N^2 + E^2 + |N E| tan|lat0|) / R, 0.1 m at 1 km in mid latitudes
// (tests/hil/runner_test.cpp checks it against the exact conversion through ECEF); WARNING: not
// near the poles, and keep the origin within a few km of the run.
GeodeticPoint flat_earth_position(const GeodeticPoint& origin, double north, double east);

// Which standard sentences go out (kNmea); position sentences every `position_every` cycles.
struct NmeaOutputs {
  bool hdt = true, rot = true, rsa = true, gga = false, vtg = false;
  int position_every = 1;  // GGA and VTG every n-th cycle (n >= 1)
};

// The navigation sensor between the model and the sentences: the channel errors of an INS
// (modeling/navigation.hpp, z = (1 + scale_factor) x + bias + noise, Yoon et al. 2018) applied to
// the true values the sentences carry, with a generator seeded by `seed`, so that a run repeats.
// Drawn in a fixed order per cycle, one draw for each value sent. The rudder angle (RSA, MAMOD)
// is sent true: modeling/ has no rudder angle sensor. There is no lag model; the wire's decimals
// are the quantisation.
struct SentenceSensors {
  bool enabled = false;
  modeling::navigation::ChannelError heading;              // psi [rad]: HDT, MAMOD (the INS's psi)
  modeling::navigation::ChannelError rate_of_turn;         // psi_dot [rad/s]: ROT (the INS's wz)
  modeling::navigation::ChannelError latitude, longitude;  // [rad]: GGA, MAGLL
  modeling::navigation::ChannelError north_velocity, east_velocity;  // [m/s]: VTG
  std::uint64_t seed = 1;
};

// The INS of a sensor suite (its psi, wz, lat, lon, vN, vE channel errors) as SentenceSensors.
// The earth rate that an INS adds to wz is not added: ROT is the rate of turn of the heading.
// InputError if the suite has no INS or its lever arm is not zero (the sentences report the body
// origin).
SentenceSensors sentence_sensors(const modeling::navigation::SensorConfig& suite,
                                 std::uint64_t seed);

struct RunnerSetup {
  const modeling::Model* model = nullptr;
  Eigen::VectorXd x0, u0;                // the initial state; inputs held until commanded
  modeling::EnvironmentLaw environment;  // waves, current, wind; empty: calm water
  double sample_time = 0.1;              // model time of one cycle [s]; a multiple of dt
  double dt = 0.02;                      // RK4 step [s]
  double duration = 60.0;                // model time [s]
  double time_factor = 1.0;              // wall time per model time (0.1: ten times faster)
  double reply_wait = 0.0;               // [s wall] wait for this cycle's reply (< the period)
  double late_tolerance = -1.0;          // [s wall]; < 0: a tenth of the wall period
  long miss_budget = 0;                  // late cycles allowed before the run fails
  HilProtocol protocol = HilProtocol::kNmea;
  NmeaOutputs nmea;
  std::string talker = "II";             // of the standard sentences
  int magll_every = 50;                  // kSeed: $MAGLL every n-th cycle (the seed's 50)
  GeodeticPoint origin;                  // where x = y = 0 is
  std::string rudder_input = "delta_r";  // the vehicle input the rudder commands drive
  double rudder_sign = -1.0;             // wire angle = rudder_sign * input (+1 or -1)
  std::string thrust_input;              // kNmea: the input $PKLST drives; empty: none
  RudderServoParameters servo;           // kSeed: the steering gear
  SentenceSensors sensors;               // disabled: the true values are sent
  std::ostream* log = nullptr;           // events (above); null: none
  std::ostream* track = nullptr;         // CSV of every RK4 step; null: none
  bool keep_trajectory = true;           // false: the summary keeps only the last sample
  const volatile std::sig_atomic_t* stop = nullptr;  // non-zero: end at the next cycle
};

// Order statistics of a set of wall-time intervals [s].
struct IntervalStatistics {
  long count = 0;
  double mean = 0.0, median = 0.0, p99 = 0.0, max = 0.0;
};

struct RunnerSummary {
  long cycles = 0;  // cycles run (the last one at t_end)
  long misses = 0;  // cycles later than late_tolerance
  long miss_budget = 0;
  IntervalStatistics lateness;       // how late each cycle began [s wall], >= 0
  IntervalStatistics reply_latency;  // send -> reply received within reply_wait [s wall]
  long replies_missing = 0;          // cycles whose reply did not come within reply_wait (> 0)
  long sentences_sent = 0, bytes_sent = 0, bytes_received = 0;
  long commands_applied = 0;             // ROR, PKLST or two-byte replies used
  std::map<std::string, long> rejected;  // refused input by reason (to_string(ProtocolStatus))
  long commands_ignored = 0;        // valid but not applicable (other shaft, status V, no input)
  bool stopped = false;             // ended by `stop` before duration
  double t_end = 0.0;               // model time reached [s]
  double wall_time = 0.0;           // [s]
  modeling::Trajectory trajectory;  // states and applied inputs every dt
  bool ok() const { return misses <= miss_budget; }
};

// Runs the loop. InputError for a setup that cannot run (naming the field), or a link failure;
// NumericalError (from the simulator) if the model diverges.
RunnerSummary run_hil(const RunnerSetup& setup, Link& link);

// SIGINT and SIGTERM set flag() while the object lives (the previous handlers come back on
// destruction); one at a time.
class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  const volatile std::sig_atomic_t* flag() const noexcept;
  int signal() const noexcept;  // the signal received, 0 if none
};

}  // namespace keelson::hil
