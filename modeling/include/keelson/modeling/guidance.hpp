// keelson/modeling/guidance.hpp: reference generators every controller evaluation uses.
//
//   * LineOfSight: waypoint following by line-of-sight guidance (Fossen 2011, sec. 10.3.2; seeds
//     001 and 002), lookahead- or enclosure-based, with waypoint switching on a circle of
//     acceptance. Gives the desired heading, the cross-track error and a depth interpolated
//     between the waypoints' depths.
//   * RateLimitedProfile: a schedule of setpoints (depth, heading) followed at a bounded rate,
//     evaluated in closed form at any time; RateLimiter is its online form for live commands.
//   * Scenario: a mission file (speed, depth and heading profiles, obstacle depth bounds,
//   waypoints,
//     sea) such as the four trajectories of the AUV-disturbance slides in
//     modeling/scenarios/.
//
// Example:
//   using namespace keelson::modeling::guidance;
//   const Scenario s = load_scenario("poseidon");  // built-in, or a path to a copy
//   for (double t = 0; t < s.duration; t += 0.1) {
//     const double z_ref = s.depth.value(t), psi_ref = s.heading.value(t);
//     ...
//   }
//
// Positions are NED (x north, y east) [m], depth positive down [m], headings [rad] from north.
// WARNING: heading references are continuous (unwrapped): after two right turns the heading
// reference reads 2 pi + ..., not a wrapped angle; wrap the heading ERROR, not the reference.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "keelson/modeling/waves.hpp"

namespace keelson::modeling::guidance {

struct Waypoint {
  double x_north = 0.0, y_east = 0.0;
  double depth = 0.0;
};

enum class LosMethod {
  lookahead,  // chi_d = alpha_k + atan(-e / Delta) (Fossen 2011, sec. 10.3.2)
  enclosure,  // steer to the path point at distance R from the vehicle (same section)
};

struct LosOptions {
  LosMethod method = LosMethod::lookahead;
  double lookahead = 20.0;          // Delta [m]
  double enclosure_radius = 20.0;   // R [m]
  double acceptance_radius = 10.0;  // R_k of the circle of acceptance [m]
};

struct LosCommand {
  double heading;            // desired heading (course) [rad], in (-pi, pi]
  double cross_track_error;  // e: positive to starboard of the path [m]
  double along_track;        // s: distance along the active segment from its start [m]
  double depth;              // depth interpolated along the active segment [m]
  std::size_t segment;       // active segment k (from waypoint k to k + 1)
  bool finished;             // the last waypoint has been reached
};

class LineOfSight {
 public:
  // Needs at least two waypoints; throws InputError naming the problem otherwise.
  LineOfSight(std::vector<Waypoint> waypoints, const LosOptions& options);
  // Advances the active segment while the vehicle is inside the circle of acceptance of its end
  // point (or has passed it along the track), then returns the command.
  LosCommand update(double x_north, double y_east);
  // The command for segment k without switching (pure function of the geometry).
  LosCommand command(std::size_t k, double x_north, double y_east) const;

 private:
  std::vector<Waypoint> waypoints_;
  LosOptions options_;
  std::size_t k_ = 0;
  bool finished_ = false;
};

struct Setpoint {
  double t;      // time at which the setpoint becomes active [s]
  double value;  // [m] or [rad]
};

// The output starts at `initial`, and from each setpoint's time on moves towards it at
// `max_rate` until it arrives or the next setpoint takes over. For angles the output takes the
// shorter way round. Piecewise linear: value(t) is exact at any t.
class RateLimitedProfile {
 public:
  RateLimitedProfile() = default;
  RateLimitedProfile(double initial, std::vector<Setpoint> setpoints, double max_rate,
                     bool is_angle = false);
  double value(double t) const;
  double rate(double t) const;  // d value / dt (right derivative)
  // The times in [t0, t1] (t0 <= t1) at which value() is least and greatest. Piecewise linear,
  // the profile takes both at an end or a knot, so they are exact, whatever the interval's length.
  struct Extremes {
    double t_min, t_max;
  };
  Extremes extremes(double t0, double t1) const;

 private:
  std::vector<double> t_, y_;  // knots of the piecewise-linear output
};

// Online rate limiter: y moves towards each command by at most max_rate * dt per step.
class RateLimiter {
 public:
  RateLimiter(double initial, double max_rate, bool is_angle = false);
  double step(double command, double dt);
  double value() const { return y_; }

 private:
  double y_, max_rate_;
  bool is_angle_;
};

// An interval of time in which the depth must stay within [min_depth, max_depth]: an obstacle
// written as a state constraint (AUV-disturbance slides, "descent avoiding obstacles"). For a
// vehicle at constant speed U the window [t_start, t_end] is the stretch U t_start .. U t_end along
// track.
struct DepthBound {
  double t_start, t_end;
  double min_depth, max_depth;  // [m]; -inf / +inf when the file omits one
};

// The sea of a scenario: a spectrum name and its parameters (see waves.hpp).
struct SeaSpec {
  std::string spectrum = "pierson-moskowitz";  // pierson-moskowitz | ittc | jonswap
  double significant_height = 0.0;             // [m]
  double period = 0.0;                         // ittc: T1, jonswap: T_p [s]
  double gamma = 3.3;                          // jonswap
  waves::SeaOptions options;                   // components, spacing, direction, seed
  waves::WaveSpectrum spectrum_model() const;
};

struct Scenario {
  std::string name, description, source, vehicle;
  double speed = 0.0;     // surge speed reference [m/s]
  double duration = 0.0;  // [s]
  RateLimitedProfile depth, heading;
  std::vector<DepthBound> depth_bounds;
  std::vector<Waypoint> waypoints;  // optional; with them, heading comes from LOS guidance
  LosOptions los;
  std::optional<SeaSpec> sea;

  // True if the vehicle depth z [m] satisfies every bound active at time t.
  bool within_bounds(double t, double z) const;
};

// Parses a scenario file's text. Errors are InputError "<origin>:<line>: <path>: ...",
// and a file whose own depth profile breaks its depth bounds is refused (at the time it does).
Scenario parse_scenario(const std::string& yaml_text, const std::string& origin = "<text>");
// A built-in scenario name (modeling/scenarios/*.yaml, embedded in the library) or a file path.
Scenario load_scenario(const std::string& name_or_path);
// The built-in scenarios, sorted, and the text of one (to copy and edit); an unknown name is an
// InputError listing them.
std::vector<std::string> builtin_scenario_names();
const std::string& builtin_scenario_text(const std::string& name);

}  // namespace keelson::modeling::guidance
