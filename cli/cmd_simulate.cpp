// keelson simulate VEHICLE [--manoeuvre none|turn|zigzag|spiral] ...: open-loop runs and the
// ITTC manoeuvres, a CSV of the trajectory and a summary with the manoeuvre metrics; in wind, in
// a seaway (the RAO superposition of Yoon et al. 2018 or the G4 design disturbance of the
// AUV-disturbance slides), and with the navigation sensor streams of Yoon et al. 2018
// (docs/sensors-format.md; sources: docs/references.md).
#include <cmath>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "input_history.hpp"
#include "keelson/common/atomic_file.hpp"
#include "keelson/common/format.hpp"
#include "keelson/modeling/manoeuvres.hpp"
#include "keelson/modeling/navigation.hpp"
#include "keelson/modeling/rao.hpp"
#include "keelson/modeling/trajectory_mat.hpp"

namespace keelson::cli {
namespace {

using namespace keelson::modeling;

struct SimulateOptions {
  std::string vehicle, state, input, current, out, manoeuvre = "none", integrator = "rk4";
  std::string mat_version = "7.3";  // with --out F.mat
  std::string rudder_input = "delta_r", heading_state = "psi";
  double t_final = 60.0, dt = 0.01, rudder_deg = 20.0, heading_deg = 20.0;
  double rtol = 1e-8, atol = 1e-10;
  std::optional<double> rudder_rate_deg;  // --rudder-rate [deg/s]: overrides the vehicle's
  std::string inputs, input_columns, initial_from;  // a measured run replayed (input_history.hpp)
  int executes = 4;
  bool json = false, summary = false;
  // Sea (first-order wave motion by RAO, Yoon et al. 2018). Empty: not given.
  std::optional<double> hs, period, gamma;
  std::optional<int> sea_state;
  double wave_direction_deg = 180.0;
  std::string spectrum, rao;
  int wave_components = 100;
  long long seed = 1;
  // G4 design disturbance in heave and pitch (AUV-disturbance slides).
  bool g4 = false;
  double g4_hs = 3.0;
  std::string g4_coefficients, wind;
  // Navigation sensors (Yoon et al. 2018).
  std::string sensors, sensors_format = "csv", sensor_config;
};

// Runs `f`, prefixing the message of an InputError with the option it came from.
template <typename F>
auto for_option(const std::string& option, F f) {
  try {
    return f();
  } catch (const InputError& e) {
    throw InputError(option + ": " + e.what());
  }
}

// "a,b,..." -> exactly n finite numbers.
std::vector<double> parse_numbers(const std::string& text, size_t n, const std::string& option,
                                  const std::string& form) {
  std::vector<double> v;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(x))
      throw InputError(option + ": '" + item + "' is not a finite number (expected " + form + ")");
    v.push_back(x);
  }
  if (v.size() != n || text.back() == ',')
    throw InputError(option + ": expected " + form + ", got '" + text + "'");
  return v;
}

// The sea of --hs / --sea-state and its shape options; nullopt without either, and for H_s = 0
// (calm: the wave columns are then zero).
struct Sea {
  modeling::waves::WaveSpectrum spectrum;
  modeling::waves::SeaOptions options;
  std::string spectrum_name;
  double significant_height;
};

// The parameters each spectrum takes, and no others (checked for any height, zero included).
void check_spectrum_parameters(const SimulateOptions& o, const std::string& name) {
  if (name != "jonswap" && o.gamma)
    throw InputError("--gamma: only the jonswap spectrum has a peak enhancement factor");
  if (name == "pierson-moskowitz" && o.period)
    throw InputError(
        "--period: the Pierson-Moskowitz spectrum is fixed by H_s alone; use --spectrum ittc "
        "or jonswap to set a period");
  if (name != "pierson-moskowitz" && !o.period)
    throw InputError("--period: the " + name + " spectrum needs a period (" +
                     (name == "ittc" ? "mean period T1" : "peak period T_p") + " [s])");
}

modeling::waves::WaveSpectrum spectrum_of(const SimulateOptions& o, const std::string& name,
                                          double hs) {
  if (name == "pierson-moskowitz") return modeling::waves::WaveSpectrum::pierson_moskowitz(hs);
  if (name == "ittc")
    return for_option(
        "--period", [&] { return modeling::waves::WaveSpectrum::ittc_mean_period(hs, *o.period); });
  return for_option("--period/--gamma", [&] {
    return modeling::waves::WaveSpectrum::jonswap(hs, *o.period, o.gamma.value_or(3.3));
  });
}

bool sea_given(const SimulateOptions& o) {
  return o.hs || o.sea_state;
}

std::optional<Sea> sea_of(const SimulateOptions& o) {
  const bool shaped = !o.spectrum.empty() || o.period || o.gamma || !o.rao.empty() ||
                      o.wave_components != 100 || o.wave_direction_deg != 180.0;
  if (!sea_given(o)) {
    if (shaped)
      throw InputError(
          "--spectrum, --period, --gamma, --rao, --wave-components and --wave-direction-deg "
          "shape a sea: give its height with --hs or --sea-state");
    return std::nullopt;
  }
  if (o.hs && o.sea_state)
    throw InputError("--hs and --sea-state both give the wave height: use one");
  const double hs =
      o.sea_state
          ? for_option("--sea-state",
                       [&] { return modeling::waves::sea_state_significant_height(*o.sea_state); })
          : *o.hs;
  if (!(hs >= 0.0) || !std::isfinite(hs))
    throw InputError("--hs: the significant wave height must be a finite number >= 0 [m], got " +
                     format_double(hs));
  const std::string name =
      o.spectrum.empty() || o.spectrum == "pm" ? "pierson-moskowitz" : o.spectrum;
  if (name != "pierson-moskowitz" && name != "ittc" && name != "jonswap")
    throw InputError("--spectrum: expected pm, ittc or jonswap, got '" + o.spectrum + "'");
  check_spectrum_parameters(o, name);
  if (o.wave_components < 1)
    throw InputError("--wave-components: needs at least 1 component, got " +
                     std::to_string(o.wave_components));
  if (!std::isfinite(o.wave_direction_deg))
    throw InputError("--wave-direction-deg: must be a finite angle [deg]");
  if (hs == 0.0) return std::nullopt;  // calm: nothing to realise
  modeling::waves::SeaOptions options;
  options.components = o.wave_components;
  options.direction = o.wave_direction_deg * M_PI / 180.0;
  options.seed = static_cast<std::uint64_t>(o.seed);
  return Sea{spectrum_of(o, name, hs), options, name, hs};
}

// The environment every step sees: current and wind, and the G4 disturbance with --g4.
EnvironmentLaw environment_of(const Model& model, const SimulateOptions& o) {
  modeling::Environment env;
  env.current_n = parse_vector3(o.current, "--current");
  if (!o.wind.empty()) {
    if (!model.vehicle().wind)
      throw InputError("--wind: " + model.vehicle().name +
                       " has no wind coefficients (a `wind` section in its vehicle file)");
    const std::vector<double> w = parse_numbers(o.wind, 2, "--wind", "SPEED,FROM_DEG");
    if (w[0] < 0.0) throw InputError("--wind: the wind speed must not be negative [m/s]");
    env.wind_n = wind_from_direction(w[0], w[1] * M_PI / 180.0);
  }
  EnvironmentLaw law = [env](double, const Eigen::VectorXd&) { return env; };
  if (!o.g4) {
    if (!o.g4_coefficients.empty() || o.g4_hs != 3.0)
      throw InputError("--g4-hs and --g4-coefficients set the G4 wave disturbance: add --g4");
    return law;
  }
  modeling::waves::PiersonMoskowitzFilter f;
  if (!(o.g4_hs > 0.0) || !std::isfinite(o.g4_hs))
    throw InputError("--g4-hs: must be a positive significant wave height h13 [m], got " +
                     format_double(o.g4_hs));
  f.significant_height = o.g4_hs;
  if (!o.g4_coefficients.empty()) {
    const std::vector<double> c =
        parse_numbers(o.g4_coefficients, 4, "--g4-coefficients", "a,b,c,d");
    f.a = c[0], f.b = c[1], f.c = c[2], f.d = c[3];
  }
  return for_option("--g4", [&] {
    return with_wave_disturbance(model, law, f, o.dt, static_cast<std::uint64_t>(o.seed));
  });
}

double deg(double rad) {
  return rad * 180.0 / M_PI;
}

std::string fmt(double v, int precision = 4) {
  if (!std::isfinite(v)) return "-";
  std::ostringstream s;
  s << std::fixed << std::setprecision(precision) << v;
  return s.str();
}

ManoeuvreSetup setup_from(const Model& model, const SimulateOptions& o) {
  if (o.seed < 0) throw InputError("--seed: must be a non-negative integer");
  ManoeuvreSetup s;
  const auto named = named_values(o.state, "--state");
  s.initial_state = model.state_vector(named);
  if (!o.initial_from.empty()) {  // the file's first row, then --state on top
    s.initial_state = initial_from(model, o.initial_from, s.initial_state);
    for (const auto& [name, value] : named) s.initial_state[model.state_index(name)] = value;
  }
  s.base_inputs = model.input_vector(named_values(o.input, "--input"));
  s.rudder_input = o.rudder_input;
  s.heading_state = o.heading_state;
  s.dt = o.dt;
  s.integrator = o.integrator == "dopri5" ? Integrator::kDormandPrince : Integrator::kRk4;
  s.environment = environment_of(model, o);
  return s;
}

// The wave columns of the CSV: the elevation at the vehicle, then eta_w and nu_w (rao.hpp).
std::vector<Trajectory::Column> wave_columns(
    const Trajectory& traj, const std::vector<modeling::waves::WaveMotion>& motion,
    const std::optional<modeling::waves::LongCrestedSea>& sea, const Model& model) {
  static const std::array<const char*, 6> velocity = {"u_w", "v_w", "w_w", "p_w", "q_w", "r_w"};
  std::vector<Trajectory::Column> cols(13);
  cols[0].name = "zeta";
  for (int j = 0; j < 6; ++j) {
    cols[1 + j].name = std::string(modeling::waves::kDofNames[j]) + "_w";
    cols[7 + j].name = velocity[j];
  }
  const int ix = model.state_index("x"), iy = model.state_index("y");
  for (size_t k = 0; k < traj.size(); ++k) {
    const double x = ix < 0 ? 0.0 : traj.x[k][ix], y = iy < 0 ? 0.0 : traj.x[k][iy];
    cols[0].values.push_back(sea ? sea->elevation(traj.t[k], x, y) : 0.0);
    for (int j = 0; j < 6; ++j) {
      cols[1 + j].values.push_back(motion.empty() ? 0.0 : motion[k].eta[j]);
      cols[7 + j].values.push_back(motion.empty() ? 0.0 : motion[k].nu[j]);
    }
  }
  return cols;
}

// The G4 Z and M at every sample, re-generated from the same seed (the series is
// deterministic on its grid).
std::vector<Trajectory::Column> disturbance_columns(const Trajectory& traj,
                                                    const EnvironmentLaw& law) {
  std::vector<Trajectory::Column> cols{{"Z_w", {}}, {"M_w", {}}};
  for (size_t k = 0; k < traj.size(); ++k) {
    const modeling::Environment env = law(traj.t[k], traj.x[k]);
    cols[0].values.push_back(env.tau_external[kHeave]);
    cols[1].values.push_back(env.tau_external[kPitch]);
  }
  return cols;
}

void final_state(const Model& model, const Trajectory& tr, nlohmann::json& out,
                 std::ostringstream& human) {
  nlohmann::json fs;
  human << "final state at t = " << fmt(tr.t.back(), 2) << " s:";
  for (int i = 0; i < model.num_states(); ++i) {
    const std::string& n = model.state_names()[static_cast<size_t>(i)];
    fs[n] = tr.x.back()[i];
    human << " " << n << "=" << fmt(tr.x.back()[i]);
  }
  human << "\n";
  out["final_state"] = fs;
}

std::optional<modeling::navigation::SensorConfig> sensor_config_of(const SimulateOptions& o) {
  if (o.sensors.empty()) {
    if (!o.sensor_config.empty() || o.sensors_format != "csv")
      throw InputError(
          "--sensor-config and --sensors-format describe the sensor file: add "
          "--sensors FILE");
    return std::nullopt;
  }
  if (o.sensors_format != "csv" && o.sensors_format != "binary")
    throw InputError("--sensors-format: expected csv or binary, got '" + o.sensors_format + "'");
  return for_option("--sensor-config", [&] {
    return modeling::navigation::load_sensor_config(
        o.sensor_config.empty() ? modeling::navigation::kDefaultSensorSuite : o.sensor_config);
  });
}

modeling::navigation::SensorLog sensor_log(
    const modeling::navigation::SensorConfig& config,
    const std::vector<modeling::navigation::LocalNedSample>& samples) {
  modeling::navigation::SensorSuite suite(config.sensors, config.seed);
  modeling::navigation::SensorLog log;
  log.names = suite.channel_names();
  for (const modeling::navigation::LocalNedSample& s : samples)
    log.append(suite.measure(modeling::navigation::truth_from_local(s, config.origin)));
  return log;
}

nlohmann::json sea_summary(const std::optional<Sea>& sea, const modeling::waves::RaoTable& rao,
                           std::ostringstream& human) {
  if (!sea) {
    human << "calm sea (H_s = 0): wave columns are zero\n";
    return {{"significant_height_m", 0.0}, {"rao", rao.name}};
  }
  human << "sea: " << sea->spectrum_name << ", H_s " << fmt(sea->significant_height, 3)
        << " m, peak " << fmt(sea->spectrum.peak_frequency(), 4) << " rad/s, "
        << sea->options.components << " components (seed " << sea->options.seed
        << "), travelling towards " << fmt(deg(sea->options.direction), 1) << " deg; RAO "
        << rao.name << "\n";
  return {{"spectrum", sea->spectrum_name},
          {"significant_height_m", sea->significant_height},
          {"variance_m2", sea->spectrum.variance()},
          {"peak_frequency_rad_s", sea->spectrum.peak_frequency()},
          {"components", sea->options.components},
          {"direction_deg", deg(sea->options.direction)},
          {"seed", sea->options.seed},
          {"rao", rao.name}};
}

// What the run needs besides the vehicle, read (and refused) before it starts.
struct Inputs {
  std::optional<Sea> sea;
  std::optional<modeling::waves::RaoTable> rao;
  std::optional<modeling::navigation::SensorConfig> sensors;
};

void check_run_options(const SimulateOptions& o) {
  if (!(o.dt > 0.0) || !(o.t_final > 0.0) || !std::isfinite(o.t_final))
    throw InputError("--dt and --t-final must be positive and finite");
  if (o.t_final / o.dt > 1e8)  // 1e8 samples of 12+ doubles: tens of GB in memory or on disk
    throw InputError("--t-final / --dt = " + keelson::format_double(o.t_final / o.dt) +
                     " steps: more than 1e8; shorten the run or lengthen --dt");
  if (!o.inputs.empty() && o.manoeuvre != "none")
    throw InputError("--inputs: replays an input history open loop; it takes no --manoeuvre");
  if (!o.input_columns.empty() && o.inputs.empty())
    throw InputError("--input-columns maps the columns of --inputs FILE: add --inputs");
  if (o.integrator != "rk4" && o.integrator != "dopri5")
    throw InputError("--integrator: expected rk4 or dopri5, got '" + o.integrator + "'");
}

Inputs read_inputs(const SimulateOptions& o) {
  Inputs in;
  in.sea = sea_of(o);
  if (sea_given(o))
    in.rao = for_option("--rao", [&] {
      return modeling::waves::load_rao_table(o.rao.empty() ? "slender-body-airy" : o.rao);
    });
  in.sensors = sensor_config_of(o);
  return in;
}

// One manoeuvre's trajectory, metrics and text. `streamed` holds the CSV when the open-loop run
// wrote it as it went (then `trajectory` keeps only the last sample).
struct Run {
  Trajectory trajectory;
  nlohmann::json metrics;  // null for the open-loop run
  std::ostringstream text;
  std::optional<AtomicFile> streamed;
  size_t samples = 0;
  bool kept = true;  // the trajectory has every sample
};

// A plain run keeps no trajectory when nothing is computed along it afterwards (sensor streams,
// wave or G4 columns) and the CSV, if wanted, goes to a file: its rows are streamed there as they
// are produced and the summary needs only the last sample, so memory stays bounded however long
// the run (docs/reliability.md). Otherwise the trajectory is kept.
void open_loop(const Model& model, const ManoeuvreSetup& setup, const SimulateOptions& o,
               const Inputs& in, bool csv_wanted, Run& run) {
  SimulationOptions so;
  so.t_final = o.t_final;
  so.dt = o.dt;
  so.integrator = setup.integrator;
  so.adaptive.relative_tolerance = o.rtol;
  so.adaptive.absolute_tolerance = o.atol;
  so.environment = setup.environment;
  // A .mat file is written whole from the kept trajectory (matio writes no rows as they come).
  run.kept = in.sensors || (csv_wanted && (in.rao || o.g4 || o.out.empty() || is_mat_path(o.out)));
  if (!run.kept) {
    so.keep_samples = false;
    so.on_sample = [&run](double, const Eigen::VectorXd&, const Eigen::VectorXd&) {
      ++run.samples;
    };
  }
  if (!run.kept && csv_wanted) {
    run.streamed.emplace(o.out);
    Trajectory names{model.state_names(), model.input_names(), {}, {}, {}};
    names.write_csv_header(run.streamed->stream());
    so.on_sample = [&run](double t, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
      Trajectory::write_csv_row(run.streamed->stream(), t, x, u);
      ++run.samples;
    };
  }
  const Eigen::VectorXd u = setup.base_inputs;
  if (!o.inputs.empty()) {
    const InputHistory h = read_input_history(model, o.inputs, o.input_columns, u);
    run.trajectory = simulate(
        model, setup.initial_state, [h](double t, const Eigen::VectorXd&) { return h.at(t); }, so);
    run.text << "open-loop run with the inputs of " << o.inputs << " (" << h.t.size()
             << " samples, linear between them)\n";
    return;
  }
  run.trajectory = simulate(
      model, setup.initial_state, [u](double, const Eigen::VectorXd&) { return u; }, so);
  run.text << "open-loop run with constant inputs\n";
}

void turn(const Model& model, const ManoeuvreSetup& setup, const SimulateOptions& o, Run& run) {
  const TurningCircleResult r =
      turning_circle(model, setup, o.rudder_deg * M_PI / 180.0, o.t_final);
  run.trajectory = r.trajectory;
  run.metrics = {{"rudder_deg", o.rudder_deg},
                 {"advance_m", finite_or_null(r.advance)},
                 {"transfer_m", finite_or_null(r.transfer)},
                 {"tactical_diameter_m", finite_or_null(r.tactical_diameter)},
                 {"steady_diameter_m", finite_or_null(r.steady_diameter)},
                 {"steady_speed_m_s", finite_or_null(r.steady_speed)},
                 {"steady_yaw_rate_deg_s", finite_or_null(deg(r.steady_yaw_rate))},
                 {"time_to_90_s", finite_or_null(r.time_to_90)},
                 {"time_to_180_s", finite_or_null(r.time_to_180)}};
  run.text << "turning circle, rudder " << o.rudder_deg << " deg\n"
           << "  advance " << fmt(r.advance, 2) << " m, transfer " << fmt(r.transfer, 2)
           << " m, tactical diameter " << fmt(r.tactical_diameter, 2) << " m\n"
           << "  steady diameter " << fmt(r.steady_diameter, 2) << " m at "
           << fmt(r.steady_speed, 3) << " m/s, yaw rate " << fmt(deg(r.steady_yaw_rate), 3)
           << " deg/s\n";
}

void zig_zag(const Model& model, const ManoeuvreSetup& setup, const SimulateOptions& o, Run& run) {
  const ZigZagResult r = zigzag(model, setup, o.rudder_deg * M_PI / 180.0,
                                o.heading_deg * M_PI / 180.0, o.executes, o.t_final);
  run.trajectory = r.trajectory;
  std::vector<double> overshoots;
  for (double a : r.overshoot_angles) overshoots.push_back(deg(a));
  run.metrics = {{"rudder_deg", o.rudder_deg},
                 {"heading_change_deg", o.heading_deg},
                 {"overshoot_angles_deg", overshoots},
                 {"execute_times_s", r.execute_times},
                 {"time_to_first_execute_s", finite_or_null(r.time_to_first_execute)},
                 {"period_s", finite_or_null(r.period)}};
  run.text << "Kempf zig-zag " << o.rudder_deg << "/" << o.heading_deg << "\n"
           << "  time to first execute " << fmt(r.time_to_first_execute, 2) << " s, period "
           << fmt(r.period, 2) << " s\n  overshoot angles:";
  for (double a : overshoots) run.text << " " << fmt(a, 2) << " deg";
  run.text << "\n";
}

void spiral_test(const Model& model, const ManoeuvreSetup& setup, const SimulateOptions& o,
                 Run& run) {
  std::vector<double> angles;
  for (double d = o.rudder_deg; d >= -o.rudder_deg - 1e-9; d -= o.rudder_deg / 4)
    angles.push_back(d * M_PI / 180);
  for (double d = -o.rudder_deg * 3 / 4; d <= o.rudder_deg + 1e-9; d += o.rudder_deg / 4)
    angles.push_back(d * M_PI / 180);
  const SpiralResult r = spiral(model, setup, angles, o.t_final);
  nlohmann::json pts = nlohmann::json::array();
  run.text << "Dieudonne spiral, " << angles.size() << " steps of " << o.t_final << " s\n";
  for (const SpiralPoint& p : r.points) {
    pts.push_back({{"rudder_deg", deg(p.rudder)}, {"yaw_rate_deg_s", deg(p.yaw_rate)}});
    run.text << "  rudder " << fmt(deg(p.rudder), 1) << " deg: r = " << fmt(deg(p.yaw_rate), 4)
             << " deg/s\n";
  }
  run.metrics = {{"points", pts}, {"hysteresis_width_deg_s", deg(r.hysteresis_width)}};
}

// The wave-motion and G4 columns beside the states (sea and wave motion into `out` and `run`).
std::vector<Trajectory::Column> extra_columns(const Model& model, const ManoeuvreSetup& setup,
                                              const SimulateOptions& o, const Inputs& in, Run& run,
                                              nlohmann::json& out,
                                              std::vector<modeling::waves::WaveMotion>& motion) {
  std::vector<Trajectory::Column> extra;
  if (in.rao) {
    std::optional<modeling::waves::LongCrestedSea> realised;
    if (in.sea && run.kept) {
      realised.emplace(in.sea->spectrum, in.sea->options);
      motion = wave_motion_along(model, run.trajectory, *realised, *in.rao);
    }
    if (run.kept) extra = wave_columns(run.trajectory, motion, realised, model);
    out["sea"] = sea_summary(in.sea, *in.rao, run.text);
  }
  if (o.g4 && run.kept)
    for (Trajectory::Column& c : disturbance_columns(run.trajectory, setup.environment))
      extra.push_back(std::move(c));
  return extra;
}

void write_sensors(const Model& model, const ManoeuvreSetup& setup, const SimulateOptions& o,
                   const modeling::navigation::SensorConfig& sensors, Run& run,
                   const std::vector<modeling::waves::WaveMotion>& motion, nlohmann::json& out) {
  const modeling::navigation::SensorLog log =
      sensor_log(sensors, navigation_samples(model, run.trajectory, setup.environment, motion));
  if (o.sensors_format == "binary")
    modeling::navigation::write_binary(log, o.sensors);
  else
    modeling::navigation::write_csv(log, o.sensors);
  out["sensors"] = {{"file", o.sensors},
                    {"format", o.sensors_format},
                    {"channels", log.names},
                    {"samples", log.rows.size()}};
  run.text << "sensor streams (" << log.names.size() - 1 << " channels, " << o.sensors_format
           << ") written to " << o.sensors << "\n";
}

// The vehicle with --rudder-rate applied to its rudder input (the manoeuvre's --rudder-input): the
// actuator's rate limit replaced, or, for a rudder without dynamics, an actuator added with a
// 0.05 s lag, short beside any manoeuvre, so that the rate limit is what shapes the rudder.
Model model_of(const SimulateOptions& o) {
  Vehicle v = load_vehicle(o.vehicle);
  if (!o.rudder_rate_deg) return Model(std::move(v));
  if (!(*o.rudder_rate_deg > 0.0) || !std::isfinite(*o.rudder_rate_deg))
    throw InputError("--rudder-rate: must be a positive rate [deg/s], got " +
                     format_double(*o.rudder_rate_deg));
  Input* rudder = nullptr;
  for (Input& in : v.inputs)
    if (in.name == o.rudder_input) rudder = &in;
  if (!rudder)
    throw InputError("--rudder-rate: " + v.name + " has no input '" + o.rudder_input +
                     "' (--rudder-input names the rudder)");
  if (rudder->unit != "rad")
    throw InputError("--rudder-rate: the rudder input '" + o.rudder_input + "' is in " +
                     rudder->unit + ", not an angle in rad");
  if (!rudder->actuator) rudder->actuator = Actuator{0.05, 0.0};
  rudder->actuator->rate_limit = *o.rudder_rate_deg * M_PI / 180.0;
  return Model(std::move(v));
}

void run(const SimulateOptions& o) {
  check_run_options(o);
  if (is_mat_path(o.out)) mat_version(o.mat_version);  // refused before the run, not after it
  const Model model = model_of(o);
  const ManoeuvreSetup setup = setup_from(model, o);
  const Inputs in = read_inputs(o);  // everything that can be refused, before the run
  nlohmann::json out{{"vehicle", model.vehicle().name}, {"manoeuvre", o.manoeuvre}};
  // The CSV is written to --out, or printed when no summary is asked for.
  const bool csv_wanted = !o.out.empty() || (!o.json && !o.summary);
  Run run;
  run.text << model.vehicle().name << ": ";
  if (o.manoeuvre == "none")
    open_loop(model, setup, o, in, csv_wanted, run);
  else if (o.manoeuvre == "turn")
    turn(model, setup, o, run);
  else if (o.manoeuvre == "zigzag")
    zig_zag(model, setup, o, run);
  else if (o.manoeuvre == "spiral")
    spiral_test(model, setup, o, run);
  else
    throw InputError("--manoeuvre: expected none, turn, zigzag or spiral, got '" + o.manoeuvre +
                     "'");
  if (!run.metrics.is_null()) out["metrics"] = run.metrics;
  std::vector<modeling::waves::WaveMotion> motion;
  const std::vector<Trajectory::Column> extra =
      extra_columns(model, setup, o, in, run, out, motion);
  // Both outputs are complete in memory (or streamed to a temporary) before either is written.
  const bool mat = is_mat_path(o.out);
  const std::string csv =
      run.kept && csv_wanted && !mat ? run.trajectory.to_csv(extra) : std::string();
  if (in.sensors) write_sensors(model, setup, o, *in.sensors, run, motion, out);
  if (run.kept) run.samples = run.trajectory.size();
  if (!o.out.empty()) {
    if (mat)
      write_trajectory_mat(o.out, run.trajectory, extra, mat_version(o.mat_version));
    else if (run.streamed)
      run.streamed->commit();
    else
      write_file_atomically(o.out, csv);
    out[mat ? "mat" : "csv"] = o.out;
    run.text << "trajectory written to " << o.out << " (" << run.samples << " samples)\n";
  }
  out["samples"] = run.samples;
  final_state(model, run.trajectory, out, run.text);
  if (!o.json && !o.summary && o.out.empty()) {
    std::cout << csv;  // no summary requested and no file: the CSV is the result
    return;
  }
  print_result(out, run.text.str(), o.json);
}

const bool registered = register_command(
    {"simulate", "open-loop simulation or ITTC manoeuvre (CSV trajectory, metrics)",
     [](CLI::App& app) {
       auto o = std::make_shared<SimulateOptions>();
       app.add_option("vehicle", o->vehicle, "built-in name or YAML path")->required();
       app.add_option("--state", o->state, "initial state, e.g. u=1.54 (others 0)");
       app.add_option("--input", o->input, "inputs held constant, e.g. n=1500");
       app.add_option("--current", o->current, "current velocity in NED [m/s]: N,E,D");
       app.add_option("--manoeuvre", o->manoeuvre, "none | turn | zigzag | spiral");
       app.add_option("--rudder-deg", o->rudder_deg, "manoeuvre rudder angle [deg]");
       app.add_option("--heading-deg", o->heading_deg, "zig-zag heading change [deg]");
       app.add_option("--executes", o->executes, "zig-zag rudder reversals");
       app.add_option("--rudder-input", o->rudder_input, "input used as rudder");
       app.add_option("--inputs", o->inputs,
                      "CSV of input histories (t and input columns), linear between samples");
       app.add_option("--input-columns", o->input_columns,
                      "--inputs columns: NAME=COLUMN[:UNIT],... (e.g. delta=rudder:deg)");
       app.add_option("--initial-from", o->initial_from,
                      "initial state from the first row of this CSV (columns named as states; "
                      "--state overrides)");
       app.add_option("--rudder-rate", o->rudder_rate_deg,
                      "rudder rate limit [deg/s] for this run, replacing the vehicle's (a rudder "
                      "without an actuator gets one with a 0.05 s lag)");
       app.add_option("--heading-state", o->heading_state, "state used as heading");
       app.add_option("--t-final", o->t_final, "duration [s] (spiral: hold per step)");
       app.add_option("--dt", o->dt, "step and output interval [s]");
       app.add_option("--integrator", o->integrator, "rk4 | dopri5");
       app.add_option("--rtol", o->rtol, "dopri5 relative tolerance");
       app.add_option("--atol", o->atol, "dopri5 absolute tolerance");
       app.add_option("--out", o->out,
                      "write the trajectory CSV here; F.mat: a .mat file, one variable a column");
       add_mat_version_option(app, o->mat_version);
       app.add_flag("--summary", o->summary, "print the summary instead of the CSV");
       app.add_option(
           "--hs", o->hs,
           "sea: significant wave height H_s [m]; adds the first-order wave motion "
           "(RAO superposition, Yoon et al. 2018) as CSV columns zeta, <dof>_w, u_w..r_w");
       app.add_option("--sea-state", o->sea_state, "sea: WMO sea state code 0-8 instead of --hs");
       app.add_option("--spectrum", o->spectrum, "sea spectrum: pm (default) | ittc | jonswap");
       app.add_option("--period", o->period,
                      "spectrum period [s]: ittc mean period T1, jonswap peak period T_p");
       app.add_option("--gamma", o->gamma, "jonswap peak enhancement, 1-7 (default 3.3)");
       app.add_option("--wave-direction-deg", o->wave_direction_deg,
                      "direction the waves travel towards, from north [deg] (default 180: a "
                      "head sea for psi = 0)");
       app.add_option("--wave-components", o->wave_components,
                      "regular components of the sea (default 100)");
       app.add_option("--seed", o->seed, "seed of the wave phases and of --g4 (default 1)");
       app.add_option("--rao", o->rao,
                      "RAO set: built-in name (keelson rao) or YAML path (default "
                      "slender-body-airy)");
       app.add_flag("--g4", o->g4,
                    "G4 design disturbance Z = a v + b, M = c v + d in heave and pitch "
                    "(CSV columns Z_w, M_w)");
       app.add_option("--g4-hs", o->g4_hs, "--g4: significant wave height h13 [m] (default 3)");
       app.add_option(
           "--g4-coefficients", o->g4_coefficients,
           "--g4: a,b,c,d (default 0.2,-0.5,2e3,2e3 as printed in the AUV-disturbance slides)");
       app.add_option("--wind", o->wind,
                      "wind SPEED [m/s],FROM_DEG [deg, compass direction it comes from]; for "
                      "vehicles with wind coefficients");
       app.add_option("--sensors", o->sensors,
                      "write the navigation sensor streams here (docs/sensors-format.md)");
       app.add_option("--sensors-format", o->sensors_format, "csv (default) | binary");
       app.add_option("--sensor-config", o->sensor_config,
                      "sensor suite: built-in name (keelson sensors) or YAML path (default "
                      "seed000-suite)");
       add_json_flag(app, o->json);
       app.callback([o] { run(*o); });
     }});

}  // namespace
}  // namespace keelson::cli
