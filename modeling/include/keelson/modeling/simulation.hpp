// keelson/modeling/simulation.hpp: time simulation of a Model under an input law.
//
// The input law is evaluated once per step at (t_k, x_k) and held over the step (a sampled
// controller, a schedule, or manoeuvre logic such as zig-zag rudder switching), so open-loop
// schedules, manoeuvres and closed loops share one simulator:
//
//   const Model model = load_model("remus100");
//   InputSchedule schedule;
//   schedule.set_constant("n", 1500);
//   schedule.add_step("delta_r", 10.0, 0.1);           // 0.1 rad from t = 10 s
//   SimulationOptions opt;  opt.t_final = 60;  opt.dt = 0.01;
//   Trajectory traj = simulate(model, model.state_vector({{"u", 1.54}}), schedule.law(model), opt);
//   traj.write_csv("run.csv");                           // header "t,u,v,...,delta_s,..."
//
// In a seaway (Yoon et al. 2018) the trajectory stays the manoeuvring (calm-water) motion and the
// first-order wave motion is superposed on it afterwards; the navigation sensors read the sum:
//
//   const waves::LongCrestedSea sea(waves::WaveSpectrum::pierson_moskowitz(2.0), {});
//   const std::vector<waves::WaveMotion> w =
//       wave_motion_along(model, traj, sea, waves::load_rao_table("slender-body-airy"));
//   const auto samples = navigation_samples(model, traj, opt.environment, w);
//
// The G4 design disturbance (AUV-disturbance slides) instead acts as a force in the dynamics:
//   opt.environment = with_wave_disturbance(model, {}, waves::PiersonMoskowitzFilter{}, opt.dt, 1);
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "keelson/modeling/integrators.hpp"
#include "keelson/modeling/model.hpp"
#include "keelson/modeling/navigation.hpp"
#include "keelson/modeling/rao.hpp"
#include "keelson/modeling/wave_loads.hpp"
#include "keelson/modeling/waves.hpp"

namespace keelson::modeling {

// u_k = law(t_k, x_k).
using InputLaw = std::function<Eigen::VectorXd(double, const Eigen::VectorXd&)>;
// The environment (current, external forces such as waves) at (t, x); held over a step.
using EnvironmentLaw = std::function<Environment(double, const Eigen::VectorXd&)>;

// Piecewise-constant or piecewise-linear input histories by name; unnamed inputs are 0.
class InputSchedule {
 public:
  void set_constant(const std::string& input, double value);
  // Holds `value` from time t on (piecewise constant).
  void add_step(const std::string& input, double t, double value);
  // Breakpoints (t_i, v_i), linear in between, constant outside. t must increase.
  void set_linear(const std::string& input, std::vector<double> t, std::vector<double> values);
  // Throws InputError for names the model does not have.
  InputLaw law(const Model& model) const;

 private:
  struct Channel {
    std::vector<double> t, v;
    bool linear = false;
  };
  std::map<std::string, Channel> channels_;
};

enum class Integrator { kRk4, kDormandPrince };

struct SimulationOptions {
  double t_final = 60.0;  // [s]
  double dt = 0.01;       // RK4 step and output interval [s]
  Integrator integrator = Integrator::kRk4;
  AdaptiveOptions adaptive;    // for kDormandPrince (integrates between output samples)
  EnvironmentLaw environment;  // empty: calm water, no current
  // Stop early when this returns true at a sample (e.g. a manoeuvre is complete).
  std::function<bool(double, const Eigen::VectorXd&)> stop;
  // Called with every sample (t, x, u) as it is produced, e.g. to stream a long run to disk.
  std::function<void(double, const Eigen::VectorXd&, const Eigen::VectorXd&)> on_sample;
  // false: the returned trajectory keeps only the last sample, so memory does not grow with the
  // length of the run (use on_sample for the others).
  bool keep_samples = true;
};

// Sampled states and the inputs applied from each sample to the next.
struct Trajectory {
  std::vector<std::string> state_names, input_names;
  std::vector<double> t;
  std::vector<Eigen::VectorXd> x, u;

  // A signal to write beside the states and inputs (e.g. the wave motion), one value per sample.
  struct Column {
    std::string name;
    std::vector<double> values;
  };

  size_t size() const { return t.size(); }
  // The time history of a state or input by name; throws InputError if unknown.
  std::vector<double> column(const std::string& name) const;
  // CSV with header "t,<states>,cmd_<inputs>,<extra>", numbers in round-trip form. Written
  // atomically. Throws InputError if an extra column's length is not size().
  void write_csv(const std::string& path, const std::vector<Column>& extra = {}) const;
  std::string to_csv(const std::vector<Column>& extra = {}) const;
  // The header and one sample row of that CSV (to_csv is made of them; for streaming).
  void write_csv_header(std::ostream& out, const std::vector<Column>& extra = {}) const;
  static void write_csv_row(std::ostream& out, double t, const Eigen::VectorXd& x,
                            const Eigen::VectorXd& u, const std::vector<double>& extra = {});
};

// Integrates from x0 over [0, t_final]. Throws NumericalError if the state becomes non-finite,
// naming the time and the first offending state.
Trajectory simulate(const Model& model, const Eigen::VectorXd& x0, const InputLaw& law,
                    const SimulationOptions& options);

// First-order wave-induced motion (rao.hpp, the superposition of Yoon et al. 2018) at every sample
// of a trajectory, met at the sample's position (x, y), depth (the z state; 0, the surface, for a
// vehicle that does not model heave), surge speed u and heading psi.
std::vector<waves::WaveMotion> wave_motion_along(const Model& model, const Trajectory& trajectory,
                                                 const waves::LongCrestedSea& sea,
                                                 const waves::RaoTable& rao);

// The motion the navigation sensors read at every sample: the trajectory's states (unmodelled
// ones at rest), the accelerations from the model's derivative at (t_k, x_k, u_k) under
// `environment` (calm water when empty), the current of that environment, and, when `wave` holds
// one motion per sample, the wave motion superposed linearly (Yoon et al. 2018; small wave motion):
// p_n += C_b^n eta_w(0:3), Theta += eta_w(3:6), nu += nu_w, nu_dot += nu_dot_w.
std::vector<navigation::LocalNedSample> navigation_samples(
    const Model& model, const Trajectory& trajectory, const EnvironmentLaw& environment,
    const std::vector<waves::WaveMotion>& wave = {});

// The G4 heave force Z and pitch moment M (waves.hpp, constant bias b, d) on the grid
// t_k = k dt. Each sample is generated once, in grid order, so every evaluation at t_k sees the
// same value whatever the order of the calls (RK4 stages, the runs of a spiral). The filter
// starts at rest: v(0) = 0, Z(0) = b, M(0) = d.
class WaveDisturbanceSeries {
 public:
  WaveDisturbanceSeries(const waves::PiersonMoskowitzFilter& filter, double dt, std::uint64_t seed);
  // The sample at the grid point nearest t >= 0.
  const waves::WaveDisturbanceSample& at(double t);

 private:
  waves::WaveDisturbanceGenerator generator_;
  double dt_;
  std::vector<waves::WaveDisturbanceSample> samples_;
};

// `base` (calm water when empty) with the G4 Z and M added to tau_external (heave and
// pitch, body axes) from a WaveDisturbanceSeries(filter, dt, seed). Throws InputError if the
// model does not model heave and pitch.
EnvironmentLaw with_wave_disturbance(const Model& model, EnvironmentLaw base,
                                     const waves::PiersonMoskowitzFilter& filter, double dt,
                                     std::uint64_t seed);

// `base` (calm water when empty) with the horizontal-plane loads of a realised sea
// (wave_loads.hpp: first order and Newman's slowly varying second order) added to tau_external in
// surge, sway and yaw, met at the vehicle's position (x, y) and heading psi, so at the encounter
// frequency of its motion. Throws InputError if the vehicle has no wave_loads section or does not
// model surge, sway and yaw: the sea would act on none of its degrees of freedom. `model` must
// outlive the law.
EnvironmentLaw with_sea_wave_loads(const Model& model, EnvironmentLaw base,
                                   const waves::LongCrestedSea& sea);

}  // namespace keelson::modeling
