#include "keelson/modeling/manoeuvres.hpp"

#include <cmath>
#include <limits>
#include <memory>

#include "keelson/common/error.hpp"

namespace keelson::modeling {

namespace {

struct Indices {
  int rudder, heading, x, y, u, v, r;
};

Indices indices(const Model& model, const ManoeuvreSetup& setup) {
  Indices ix{model.input_index(setup.rudder_input),
             model.state_index(setup.heading_state),
             model.state_index("x"),
             model.state_index("y"),
             model.velocity_index(kSurge),
             model.velocity_index(kSway),
             model.velocity_index(kYaw)};
  if (ix.rudder < 0)
    throw InputError(model.vehicle().name + " has no input '" + setup.rudder_input +
                     "' for the manoeuvre's rudder");
  if (ix.heading < 0)
    throw InputError(model.vehicle().name + " has no heading state '" + setup.heading_state +
                     "' (quaternion vehicles: manoeuvres need Euler kinematics)");
  if (ix.u < 0 || ix.r < 0)
    throw InputError(model.vehicle().name + " does not model surge and yaw: no manoeuvres");
  if (setup.initial_state.size() != model.num_states() ||
      setup.base_inputs.size() != model.num_inputs())
    throw InputError("manoeuvre: initial state or base inputs have the wrong size");
  return ix;
}

SimulationOptions options(const ManoeuvreSetup& setup, double t_final) {
  SimulationOptions o;
  o.t_final = t_final;
  o.dt = setup.dt;
  o.integrator = setup.integrator;
  o.environment = setup.environment;
  return o;
}

double speed(const Eigen::VectorXd& x, const Indices& ix) {
  const double u = x[ix.u], v = ix.v >= 0 ? x[ix.v] : 0.0;
  return std::hypot(u, v);
}

// Linear interpolation of the sample where |psi - psi0| first reaches `angle`.
double crossing(const std::vector<double>& s, const std::vector<double>& value, double target,
                size_t k) {
  const double w = (target - s[k - 1]) / (s[k] - s[k - 1]);
  return value[k - 1] + w * (value[k] - value[k - 1]);
}

// The manoeuvre columns of a simulated trajectory.
ManoeuvreTrack track_of(const Trajectory& tr, const Indices& ix) {
  ManoeuvreTrack m;
  m.t = tr.t;
  for (const Eigen::VectorXd& x : tr.x) {
    m.x.push_back(x[ix.x]);
    m.y.push_back(x[ix.y]);
    m.psi.push_back(x[ix.heading]);
    m.speed.push_back(speed(x, ix));
    m.r.push_back(x[ix.r]);
  }
  return m;
}

}  // namespace

TurningCircleResult turning_metrics(const ManoeuvreTrack& tr, size_t k_exec) {
  TurningCircleResult res;
  const size_t n = tr.t.size();
  if (n == 0 || k_exec >= n) return res;
  // Distances in the frame of the approach course, from the execute point.
  const double psi0 = tr.psi[k_exec], x0 = tr.x[k_exec], y0 = tr.y[k_exec];
  std::vector<double> dpsi, along, across;
  for (size_t k = 0; k < n; ++k) {
    const double dx = tr.x[k] - x0, dy = tr.y[k] - y0;
    dpsi.push_back(k < k_exec ? 0.0 : std::fabs(tr.psi[k] - psi0));
    along.push_back(dx * std::cos(psi0) + dy * std::sin(psi0));
    across.push_back(std::fabs(-dx * std::sin(psi0) + dy * std::cos(psi0)));
  }
  for (size_t k = k_exec + 1; k < n; ++k) {
    if (std::isnan(res.advance) && dpsi[k] >= M_PI / 2) {
      res.advance = crossing(dpsi, along, M_PI / 2, k);
      res.transfer = crossing(dpsi, across, M_PI / 2, k);
      res.time_to_90 = crossing(dpsi, tr.t, M_PI / 2, k) - tr.t[k_exec];
    }
    if (std::isnan(res.tactical_diameter) && dpsi[k] >= M_PI) {
      res.tactical_diameter = crossing(dpsi, across, M_PI, k);
      res.time_to_180 = crossing(dpsi, tr.t, M_PI, k) - tr.t[k_exec];
    }
  }
  if (!tr.speed.empty() && !tr.r.empty()) {
    res.steady_speed = tr.speed.back();
    res.steady_yaw_rate = tr.r.back();
    if (std::fabs(res.steady_yaw_rate) > 1e-9)
      res.steady_diameter = 2.0 * res.steady_speed / std::fabs(res.steady_yaw_rate);
  }
  return res;
}

std::vector<double> zigzag_overshoots(const ManoeuvreTrack& tr, double psi0,
                                      const std::vector<double>& executes, double heading_change,
                                      double direction) {
  std::vector<double> out;
  for (size_t e = 0; e < executes.size(); ++e) {
    const double t_begin = executes[e];
    const double t_end = e + 1 < executes.size() ? executes[e + 1] : tr.t.back();
    const double d = e % 2 == 0 ? direction : -direction;
    double peak = -std::numeric_limits<double>::infinity();
    bool complete = false;
    for (size_t k = 0; k < tr.t.size(); ++k) {
      if (tr.t[k] < t_begin || tr.t[k] > t_end) continue;
      const double val = d * (tr.psi[k] - psi0);
      if (val < peak) complete = true;  // past the peak
      peak = std::max(peak, val);
    }
    if (complete) out.push_back(peak - heading_change);
  }
  return out;
}

std::vector<double> zigzag_executes(const ManoeuvreTrack& tr, double psi0, double heading_change,
                                    double* direction) {
  std::vector<double> executes;
  *direction = 0.0;
  double d = 0.0;
  for (size_t k = 1; k < tr.t.size(); ++k) {
    const double dpsi = tr.psi[k] - psi0;
    if (d == 0.0 && std::fabs(dpsi) >= heading_change) *direction = d = dpsi > 0 ? 1.0 : -1.0;
    if (d == 0.0 || d * dpsi < heading_change) continue;
    const double before = d * (tr.psi[k - 1] - psi0);
    const double w = (heading_change - before) / (d * dpsi - before);
    executes.push_back(tr.t[k - 1] + w * (tr.t[k] - tr.t[k - 1]));
    d = -d;
  }
  return executes;
}

TurningCircleResult turning_circle(const Model& model, const ManoeuvreSetup& setup, double rudder,
                                   double t_final, double t_execute) {
  const Indices ix = indices(model, setup);
  const double psi0 = setup.initial_state[ix.heading];
  SimulationOptions o = options(setup, t_final);
  // Stop after 400 deg of heading change: one full steady revolution is then recorded.
  o.stop = [&](double, const Eigen::VectorXd& x) {
    return std::fabs(x[ix.heading] - psi0) > 400.0 * M_PI / 180.0;
  };
  const Eigen::VectorXd base = setup.base_inputs;
  const InputLaw law = [&, base](double t, const Eigen::VectorXd&) {
    Eigen::VectorXd u = base;
    u[ix.rudder] = t >= t_execute ? rudder : base[ix.rudder];
    return u;
  };
  const Trajectory tr = simulate(model, setup.initial_state, law, o);
  size_t k_exec = 0;
  while (k_exec + 1 < tr.size() && tr.t[k_exec] < t_execute) ++k_exec;
  TurningCircleResult res = turning_metrics(track_of(tr, ix), k_exec);
  res.trajectory = tr;
  return res;
}

ZigZagResult zigzag(const Model& model, const ManoeuvreSetup& setup, double rudder,
                    double heading_change, int executes, double t_max) {
  const Indices ix = indices(model, setup);
  if (!(rudder != 0.0) || !(heading_change > 0.0))
    throw InputError("zig-zag: rudder angle must be non-zero and heading change positive");
  const double psi0 = setup.initial_state[ix.heading];
  // The rudder logic: phase k applies (-1)^k rudder; the turn direction d is learnt from the
  // response (a rudder's sign convention differs between vehicles) and reverses at each execute.
  struct State {
    int phase = 0;
    double direction = 0.0;
    std::vector<double> executes;
  };
  auto st = std::make_shared<State>();
  const Eigen::VectorXd base = setup.base_inputs;
  const InputLaw law = [=](double t, const Eigen::VectorXd& x) {
    const double dpsi = x[ix.heading] - psi0;
    if (st->direction == 0.0 && std::fabs(dpsi) > 0.1 * heading_change)
      st->direction = dpsi > 0 ? 1.0 : -1.0;
    const double d = st->phase % 2 == 0 ? st->direction : -st->direction;
    if (d != 0.0 && d * dpsi >= heading_change) {
      st->executes.push_back(t);
      ++st->phase;
    }
    Eigen::VectorXd u = base;
    u[ix.rudder] = st->phase % 2 == 0 ? rudder : -rudder;
    return u;
  };
  SimulationOptions o = options(setup, t_max);
  const int wanted = executes;
  o.stop = [st, wanted](double, const Eigen::VectorXd&) {
    return static_cast<int>(st->executes.size()) > wanted;
  };
  ZigZagResult res;
  res.trajectory = simulate(model, setup.initial_state, law, o);
  if (st->direction == 0.0 || st->executes.empty())
    throw NumericalError("zig-zag: the heading never changed by " +
                         std::to_string(heading_change * 180 / M_PI) +
                         " deg: the rudder is too weak or the vehicle does not move");
  res.execute_times = st->executes;
  res.time_to_first_execute = st->executes.front();
  if (st->executes.size() >= 3) res.period = st->executes[2] - st->executes[0];
  res.overshoot_angles = zigzag_overshoots(track_of(res.trajectory, ix), psi0, st->executes,
                                           heading_change, st->direction);
  return res;
}

double spiral_steady_yaw_rate(const std::vector<double>& t, const std::vector<double>& r,
                              double t_begin, double t_end) {
  const double from = t_begin + 0.8 * (t_end - t_begin);
  double sum = 0.0;
  int count = 0;
  for (size_t k = 0; k < t.size(); ++k)
    if (t[k] >= from && t[k] <= t_end) {
      sum += r[k];
      ++count;
    }
  return count > 0 ? sum / count : NAN;
}

double spiral_hysteresis(const std::vector<SpiralPoint>& points) {
  double width = 0.0;
  for (size_t i = 0; i < points.size(); ++i)
    for (size_t j = i + 1; j < points.size(); ++j)
      if (std::fabs(points[i].rudder - points[j].rudder) < 1e-12)
        width = std::max(width, std::fabs(points[i].yaw_rate - points[j].yaw_rate));
  return width;
}

std::optional<std::size_t> execute_sample(const std::vector<double>& rudder, double threshold) {
  for (std::size_t k = 0; k < rudder.size(); ++k)
    if (std::fabs(rudder[k]) >= threshold) return k;
  return std::nullopt;
}

std::vector<double> yaw_rate_from_heading(const ManoeuvreTrack& track) {
  const std::vector<double>& t = track.t;
  std::vector<double> r(t.size(), 0.0);
  for (std::size_t k = 0; k < t.size() && t.size() > 1; ++k) {
    const std::size_t a = k == 0 ? 0 : k - 1, b = k + 1 == t.size() ? k : k + 1;
    r[k] = (track.psi[b] - track.psi[a]) / (t[b] - t[a]);
  }
  return r;
}

SpiralResult spiral_metrics(const ManoeuvreTrack& tr, const std::vector<double>& rudder,
                            double step) {
  SpiralResult res;
  size_t begin = 0;
  for (size_t k = 1; k <= tr.t.size(); ++k) {
    if (k < tr.t.size() && std::fabs(rudder[k] - rudder[begin]) <= step) continue;
    // The hold [begin, k - 1]: its rudder is the mean over the hold (a measured rudder wanders).
    double mean = 0.0;
    for (size_t j = begin; j < k; ++j) mean += rudder[j];
    mean /= static_cast<double>(k - begin);
    if (k - begin >= 2)
      res.points.push_back({mean, spiral_steady_yaw_rate(tr.t, tr.r, tr.t[begin], tr.t[k - 1])});
    begin = k;
  }
  res.hysteresis_width = spiral_hysteresis(res.points);
  return res;
}

SpiralResult spiral(const Model& model, const ManoeuvreSetup& setup,
                    const std::vector<double>& rudder_angles, double settle_time) {
  const Indices ix = indices(model, setup);
  if (rudder_angles.empty() || !(settle_time > 0.0))
    throw InputError("spiral: give at least one rudder angle and a positive settle time");
  SpiralResult res;
  Eigen::VectorXd x = setup.initial_state;
  for (double delta : rudder_angles) {
    Eigen::VectorXd u = setup.base_inputs;
    u[ix.rudder] = delta;
    const Trajectory tr = simulate(
        model, x, [u](double, const Eigen::VectorXd&) { return u; }, options(setup, settle_time));
    std::vector<double> r;
    for (const Eigen::VectorXd& xk : tr.x) r.push_back(xk[ix.r]);
    res.points.push_back({delta, spiral_steady_yaw_rate(tr.t, r, 0.0, settle_time)});
    x = tr.x.back();
  }
  res.hysteresis_width = spiral_hysteresis(res.points);
  return res;
}

}  // namespace keelson::modeling
