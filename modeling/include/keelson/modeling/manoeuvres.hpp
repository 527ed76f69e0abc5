// keelson/modeling/manoeuvres.hpp: the standard ITTC manoeuvres and their metrics
// (ITTC Recommended Procedures 7.5-04-02-01, "Full scale manoeuvring trials"; seeds 001 and 003).
//
//   turning circle   rudder step at t = t_execute; advance and transfer at 90 deg heading change,
//                    tactical diameter (transfer at 180 deg), steady turning diameter, speed loss;
//   Kempf zig-zag    rudder +delta until the heading has changed by psi_c, then -delta, ...:
//                    overshoot angles, time to first execute, period;
//   Dieudonne spiral steady yaw rate at each rudder angle, stepped down then up (hysteresis shows
//   an
//                    unstable ship).
// Each runs on any vehicle with a rudder-like input and a heading state (by default delta_r and
// psi); the vehicle starts from `initial_state` with `base_inputs` (propulsion) held.
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "keelson/modeling/simulation.hpp"

namespace keelson::modeling {

struct ManoeuvreSetup {
  Eigen::VectorXd initial_state;  // e.g. straight run at the approach speed
  Eigen::VectorXd base_inputs;    // held throughout (propeller etc.)
  std::string rudder_input = "delta_r";
  std::string heading_state = "psi";
  double dt = 0.01;
  Integrator integrator = Integrator::kRk4;
  EnvironmentLaw environment;
};

struct TurningCircleResult {
  Trajectory trajectory;
  double advance = NAN, transfer = NAN, tactical_diameter = NAN;  // [m]; NaN: not reached
  double steady_diameter = NAN;                // 2 U / |r| over the last recorded revolution [m]
  double steady_speed = NAN;                   // [m/s]
  double steady_yaw_rate = NAN;                // [rad/s]
  double time_to_90 = NAN, time_to_180 = NAN;  // [s]
};

// Rudder `rudder` [rad] from t_execute on, for t_final seconds (stops after 360 deg + margin).
TurningCircleResult turning_circle(const Model& model, const ManoeuvreSetup& setup, double rudder,
                                   double t_final, double t_execute = 0.0);

struct ZigZagResult {
  Trajectory trajectory;
  std::vector<double> overshoot_angles;  // [rad], beyond psi_c at each heading peak
  std::vector<double> execute_times;     // [s], each rudder reversal
  double time_to_first_execute = NAN;    // [s] (ITTC: initial turning time)
  double period = NAN;                   // [s], first to third execute
};

// Kempf zig-zag delta/psi_c (e.g. 20/20: both 20 deg, in rad); runs `executes` rudder reversals.
ZigZagResult zigzag(const Model& model, const ManoeuvreSetup& setup, double rudder,
                    double heading_change, int executes = 4, double t_max = 600.0);

// The metrics from any track, simulated or measured (keelson metrics): one place computes them,
// turning_circle and zigzag call the same functions. Samples in time order, SI, heading
// unwrapped (continuous); speed and r may be empty (then the steady values are NaN).
struct ManoeuvreTrack {
  std::vector<double> t, x, y, psi, speed, r;
};

// The execute of a measured turn or zig-zag (the rudder order): the first sample at which
// |rudder| >= threshold [rad]; nullopt if the rudder never gets there.
std::optional<std::size_t> execute_sample(const std::vector<double>& rudder, double threshold);

// The yaw rate of a track that has none: central differences of its (unwrapped) heading,
// one-sided at the two ends; exact for a heading quadratic in time between samples.
std::vector<double> yaw_rate_from_heading(const ManoeuvreTrack& track);

// Advance, transfer and tactical diameter from the execute sample `execute` (the approach course
// is the heading there; distances from the position there), each interpolated linearly at the
// sample pair where the heading change first reaches 90 and 180 deg; steady diameter, speed and
// yaw rate from the last sample.
TurningCircleResult turning_metrics(const ManoeuvreTrack& track, size_t execute);

// The heading peaks of a Kempf zig-zag: after each execute time (rudder reversal), the extreme of
// direction * (psi - psi0) until the next execute (directions alternate from `direction`, the sign
// of the first turn), less psi_c; a peak not yet passed at the end of the track is left out.
std::vector<double> zigzag_overshoots(const ManoeuvreTrack& track, double psi0,
                                      const std::vector<double>& executes, double heading_change,
                                      double direction);

// A zig-zag's executes from its heading alone, the definition of the manoeuvre: the times at which
// the heading change from psi0 first reaches +-psi_c, alternating (interpolated between samples);
// the first turn's direction in *direction (0 if the heading never got there).
std::vector<double> zigzag_executes(const ManoeuvreTrack& track, double psi0, double heading_change,
                                    double* direction);

struct SpiralPoint {
  double rudder;    // [rad]
  double yaw_rate;  // steady [rad/s]
};
struct SpiralResult {
  std::vector<SpiralPoint> points;  // in the order run
  double hysteresis_width = 0.0;    // max |r_down - r_up| at equal rudder [rad/s]
};

// The steady yaw rate of a hold from t_begin to t_end: the mean of r over its last 20 %.
double spiral_steady_yaw_rate(const std::vector<double>& t, const std::vector<double>& r,
                              double t_begin, double t_end);
// The largest |r_i - r_j| of two points at the same rudder angle (0 if none repeats).
double spiral_hysteresis(const std::vector<SpiralPoint>& points);
// A spiral from any track with r: a new hold starts where the rudder departs from the hold's first
// value by more than `step` [rad]; each hold's rudder is its mean, its yaw rate the steady one
// above. Holds are paired for the hysteresis by equal rudder (1e-12 rad): give a measured rudder
// rounded to its steps.
SpiralResult spiral_metrics(const ManoeuvreTrack& track, const std::vector<double>& rudder,
                            double step);

// Dieudonne spiral: the rudder angles in order, each held `settle_time` s; the steady yaw rate is
// the mean over the last 20 % of each hold.
SpiralResult spiral(const Model& model, const ManoeuvreSetup& setup,
                    const std::vector<double>& rudder_angles, double settle_time);

}  // namespace keelson::modeling
