#include "keelson/modeling/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "keelson/common/atomic_file.hpp"
#include "keelson/common/error.hpp"
#include "keelson/common/format.hpp"
#include "keelson/modeling/kinematics.hpp"

namespace keelson::modeling {

void InputSchedule::set_constant(const std::string& input, double value) {
  channels_[input] = Channel{{0.0}, {value}, false};
}

void InputSchedule::add_step(const std::string& input, double t, double value) {
  Channel& c = channels_[input];
  if (c.t.empty()) {
    c.t.push_back(0.0);
    c.v.push_back(0.0);
  }
  if (t < c.t.back())
    throw InputError("input schedule for " + input + ": steps must be in time order");
  c.t.push_back(t);
  c.v.push_back(value);
}

void InputSchedule::set_linear(const std::string& input, std::vector<double> t,
                               std::vector<double> values) {
  if (t.empty() || t.size() != values.size())
    throw InputError("input schedule for " + input + ": times and values differ in length");
  for (size_t i = 1; i < t.size(); ++i)
    if (!(t[i] > t[i - 1]))
      throw InputError("input schedule for " + input + ": times must increase");
  channels_[input] = Channel{std::move(t), std::move(values), true};
}

namespace {
double channel_value(const std::vector<double>& ts, const std::vector<double>& vs, bool linear,
                     double t) {
  if (t <= ts.front()) return vs.front();
  if (t >= ts.back()) return vs.back();
  size_t k = 1;
  while (ts[k] <= t) ++k;  // ts[k-1] <= t < ts[k]
  if (!linear) return vs[k - 1];
  const double s = (t - ts[k - 1]) / (ts[k] - ts[k - 1]);
  return vs[k - 1] + s * (vs[k] - vs[k - 1]);
}
}  // namespace

InputLaw InputSchedule::law(const Model& model) const {
  std::vector<std::pair<int, Channel>> bound;
  for (const auto& [name, channel] : channels_) {
    const int j = model.input_index(name);
    if (j < 0) model.input_vector({{name, 0.0}});  // throws the message listing the inputs
    bound.emplace_back(j, channel);
  }
  const int m = model.num_inputs();
  return [bound, m](double t, const Eigen::VectorXd&) {
    Eigen::VectorXd u = Eigen::VectorXd::Zero(m);
    for (const auto& [j, c] : bound) u[j] = channel_value(c.t, c.v, c.linear, t);
    return u;
  };
}

std::vector<double> Trajectory::column(const std::string& name) const {
  std::vector<double> out;
  out.reserve(t.size());
  if (name == "t") return t;
  for (size_t i = 0; i < state_names.size(); ++i)
    if (state_names[i] == name) {
      for (const auto& xi : x) out.push_back(xi[static_cast<Eigen::Index>(i)]);
      return out;
    }
  for (size_t j = 0; j < input_names.size(); ++j)
    if (input_names[j] == name) {
      for (const auto& uj : u) out.push_back(uj[static_cast<Eigen::Index>(j)]);
      return out;
    }
  throw InputError("trajectory has no signal '" + name + "'");
}

std::string Trajectory::to_csv(const std::vector<Column>& extra) const {
  for (const Column& c : extra)
    if (c.values.size() != t.size())
      throw InputError("trajectory CSV: column '" + c.name + "' has " +
                       std::to_string(c.values.size()) + " values for " + std::to_string(t.size()) +
                       " samples");
  std::ostringstream out;
  write_csv_header(out, extra);
  std::vector<double> row_extra(extra.size());
  for (size_t k = 0; k < t.size(); ++k) {
    for (size_t c = 0; c < extra.size(); ++c) row_extra[c] = extra[c].values[k];
    write_csv_row(out, t[k], x[k], u[k], row_extra);
  }
  return out.str();
}

void Trajectory::write_csv_header(std::ostream& out, const std::vector<Column>& extra) const {
  out << "t";
  for (const auto& n : state_names) out << "," << n;
  for (const auto& n : input_names) out << ",cmd_" << n;
  for (const Column& c : extra) out << "," << c.name;
  out << "\n";
}

void Trajectory::write_csv_row(std::ostream& out, double t, const Eigen::VectorXd& x,
                               const Eigen::VectorXd& u, const std::vector<double>& extra) {
  // Formatted into a stack buffer and handed on in one write (a few for a very wide row): an
  // insertion and a string per number cost more than the numbers (write_double) themselves.
  char buffer[4096];
  char* p = buffer;
  const auto put = [&](double value, char separator) {
    if (buffer + sizeof buffer - p < kMaxDoubleChars + 2) {
      out.write(buffer, p - buffer);
      p = buffer;
    }
    if (separator != '\0') *p++ = separator;
    p = write_double(p, value);
  };
  put(t, '\0');
  for (Eigen::Index i = 0; i < x.size(); ++i) put(x[i], ',');
  for (Eigen::Index j = 0; j < u.size(); ++j) put(u[j], ',');
  for (double e : extra) put(e, ',');
  *p++ = '\n';
  out.write(buffer, p - buffer);
}

void Trajectory::write_csv(const std::string& path, const std::vector<Column>& extra) const {
  write_file_atomically(path, to_csv(extra));
}

Trajectory simulate(const Model& model, const Eigen::VectorXd& x0, const InputLaw& law,
                    const SimulationOptions& options) {
  if (x0.size() != model.num_states())
    throw InputError("simulate: initial state has " + std::to_string(x0.size()) + " values, " +
                     model.vehicle().name + " has " + std::to_string(model.num_states()) +
                     " states");
  if (!(options.dt > 0.0) || !(options.t_final > 0.0))
    throw InputError("simulate: dt and t_final must be positive");
  Trajectory traj;
  traj.state_names = model.state_names();
  traj.input_names = model.input_names();
  const long steps = std::lround(options.t_final / options.dt);
  const size_t kept = options.keep_samples ? static_cast<size_t>(steps) + 1 : 1;
  traj.t.reserve(kept);
  traj.x.reserve(kept);
  traj.u.reserve(kept);
  DormandPrince54 adaptive(options.adaptive);
  Rk4Workspace<Eigen::VectorXd> rk4;
  Eigen::VectorXd x = x0;
  const int theta = model.state_index("e0") >= 0 ? -1 : model.state_index("theta");
  for (long k = 0;; ++k) {
    const double t = static_cast<double>(k) * options.dt;
    // The sample is stored first and the step reads its input from there (reserved above, so the
    // reference stays valid); without keep_samples the one stored sample is overwritten in place,
    // so that a step allocates nothing but what the input law returns.
    if (options.keep_samples || k == 0) {
      traj.t.push_back(t);
      traj.x.push_back(x);
      traj.u.push_back(law(t, x));
    } else {
      traj.t[0] = t;
      traj.x[0] = x;
      traj.u[0] = law(t, x);
    }
    const Eigen::VectorXd& u = traj.u.back();
    if (options.on_sample) options.on_sample(t, x, u);
    if (k == steps || (options.stop && options.stop(t, x))) break;
    const Environment env = options.environment ? options.environment(t, x) : Environment{};
    const auto rhs = [&](double, const Eigen::VectorXd& xs, Eigen::VectorXd& xdot) {
      model.derivative<double>(xs.data(), u.data(), env, xdot.data());
    };
    if (options.integrator == Integrator::kRk4)
      rk4_step(rhs, t, options.dt, x, rk4);
    else
      x = adaptive.integrate(OdeFunction(rhs), t, x, t + options.dt);
    for (Eigen::Index i = 0; i < x.size(); ++i)
      if (!std::isfinite(x[i]))
        throw NumericalError("simulation diverged: " + model.state_names()[static_cast<size_t>(i)] +
                             " is not finite at t = " + format_double(t + options.dt) + " s");
    // zyx Euler angles hold only for |theta| < 90 deg; a step that passed the singularity lands
    // beyond it, where the model's own check (|cos theta| < 1e-6) never fires. (Not in the model:
    // optimisers may try such points and must get values back, not an exception.)
    if (theta >= 0 && !(std::cos(x[theta]) > 0.0))
      throw NumericalError(
          "simulation passed theta = +-90 deg at t = " + format_double(t + options.dt) +
          " s, where zyx Euler angles are singular: use `kinematics: quaternion` "
          "in the vehicle file for motions that loop");
  }
  return traj;
}

namespace {

// The rigid-body motion of one sample, unmodelled states at rest.
struct BodyMotion {
  Eigen::Vector3d p_n = Eigen::Vector3d::Zero(), Theta = Eigen::Vector3d::Zero();
  Vector6d nu = Vector6d::Zero();
};

double state_or_zero(const Model& model, const Eigen::VectorXd& x, const char* name) {
  const int i = model.state_index(name);
  return i < 0 ? 0.0 : x[i];
}

BodyMotion body_motion(const Model& model, const Eigen::VectorXd& x) {
  BodyMotion m;
  m.p_n << state_or_zero(model, x, "x"), state_or_zero(model, x, "y"), state_or_zero(model, x, "z");
  if (model.uses_quaternion()) {
    m.Theta = euler_from_quaternion(x.segment<4>(model.state_index("e0")));
  } else {
    m.Theta << state_or_zero(model, x, "phi"), state_or_zero(model, x, "theta"),
        state_or_zero(model, x, "psi");
  }
  for (int dof = 0; dof < 6; ++dof)
    if (model.velocity_index(dof) >= 0) m.nu[dof] = x[model.velocity_index(dof)];
  return m;
}

}  // namespace

std::vector<waves::WaveMotion> wave_motion_along(const Model& model, const Trajectory& trajectory,
                                                 const waves::LongCrestedSea& sea,
                                                 const waves::RaoTable& rao) {
  std::vector<waves::WaveMotion> out;
  out.reserve(trajectory.size());
  for (size_t k = 0; k < trajectory.size(); ++k) {
    const BodyMotion m = body_motion(model, trajectory.x[k]);
    out.push_back(waves::wave_induced_motion(sea, rao, trajectory.t[k], m.p_n[0], m.p_n[1],
                                             m.p_n[2], m.nu[kSurge], m.Theta[2]));
  }
  return out;
}

std::vector<navigation::LocalNedSample> navigation_samples(
    const Model& model, const Trajectory& trajectory, const EnvironmentLaw& environment,
    const std::vector<waves::WaveMotion>& wave) {
  if (!wave.empty() && wave.size() != trajectory.size())
    throw InputError("navigation samples: " + std::to_string(wave.size()) + " wave motions for " +
                     std::to_string(trajectory.size()) + " samples");
  std::vector<navigation::LocalNedSample> out;
  out.reserve(trajectory.size());
  for (size_t k = 0; k < trajectory.size(); ++k) {
    const Eigen::VectorXd& x = trajectory.x[k];
    const Environment env = environment ? environment(trajectory.t[k], x) : Environment{};
    const Eigen::VectorXd xdot = model.derivative(x, trajectory.u[k], env);
    BodyMotion m = body_motion(model, x);
    Vector6d nu_dot = Vector6d::Zero();
    for (int dof = 0; dof < 6; ++dof)
      if (model.velocity_index(dof) >= 0) nu_dot[dof] = xdot[model.velocity_index(dof)];
    if (!wave.empty()) {
      const waves::WaveMotion& w = wave[k];
      m.p_n += rotation_from_euler(m.Theta[0], m.Theta[1], m.Theta[2]) * w.eta.head<3>();
      m.Theta += w.eta.tail<3>();
      m.nu += w.nu;
      nu_dot += w.nu_dot;
    }
    navigation::LocalNedSample s;
    s.t = trajectory.t[k];
    s.p_n = m.p_n;
    s.Theta = m.Theta;
    s.v_b = m.nu.head<3>();
    s.omega_b = m.nu.tail<3>();
    s.v_b_dot = nu_dot.head<3>();
    s.omega_dot_b = nu_dot.tail<3>();
    s.current_n = env.current_n;
    out.push_back(s);
  }
  return out;
}

WaveDisturbanceSeries::WaveDisturbanceSeries(const waves::PiersonMoskowitzFilter& filter, double dt,
                                             std::uint64_t seed)
    : generator_(filter, dt, seed), dt_(dt), samples_{{0.0, 0.0, filter.b, filter.d}} {}

const waves::WaveDisturbanceSample& WaveDisturbanceSeries::at(double t) {
  const auto k = static_cast<size_t>(std::max(0L, std::lround(t / dt_)));
  while (samples_.size() <= k) samples_.push_back(generator_.step());
  return samples_[k];
}

EnvironmentLaw with_wave_disturbance(const Model& model, EnvironmentLaw base,
                                     const waves::PiersonMoskowitzFilter& filter, double dt,
                                     std::uint64_t seed) {
  if (!model.vehicle().models(kHeave) || !model.vehicle().models(kPitch))
    throw InputError("the G4 wave disturbance acts in heave and pitch, which " +
                     model.vehicle().name + " does not model");
  // Shared so that the copies std::function makes of the law read one series.
  auto series = std::make_shared<WaveDisturbanceSeries>(filter, dt, seed);
  return [series, base = std::move(base)](double t, const Eigen::VectorXd& x) {
    Environment env = base ? base(t, x) : Environment{};
    const waves::WaveDisturbanceSample& s = series->at(t);
    env.tau_external[kHeave] += s.Z;
    env.tau_external[kPitch] += s.M;
    return env;
  };
}

EnvironmentLaw with_sea_wave_loads(const Model& model, EnvironmentLaw base,
                                   const waves::LongCrestedSea& sea) {
  const Vehicle& v = model.vehicle();
  if (!v.wave_loads)
    throw InputError("waves: " + v.name +
                     " has no wave_loads section (its wall-sided hull, docs/vehicle-format.md): "
                     "the sea would act on none of its degrees of freedom");
  if (!v.models(kSurge) || !v.models(kSway) || !v.models(kYaw))
    throw InputError("waves: the horizontal wave loads act in surge, sway and yaw, which " +
                     v.name + " does not all model");
  return [&model, hull = *v.wave_loads, sea, base = std::move(base)](double t,
                                                                     const Eigen::VectorXd& x) {
    Environment env = base ? base(t, x) : Environment{};
    const BodyMotion m = body_motion(model, x);
    const waves::HorizontalWaveLoads w =
        waves::sea_wave_loads(hull, sea, t, m.p_n[0], m.p_n[1], m.Theta[2]);
    const Eigen::Vector3d tau = w.first_order + w.second_order;
    env.tau_external[kSurge] += tau[0];
    env.tau_external[kSway] += tau[1];
    env.tau_external[kYaw] += tau[2];
    return env;
  };
}

}  // namespace keelson::modeling
