// WGS-84 geodesy, the navigation sensors of Yoon et al. 2018 and their output streams
// (navigation.hpp).
#include "keelson/modeling/navigation.hpp"

#include <bit>
#include <cmath>
#include <cstdio>

#include <Eigen/Geometry>

#include "keelson/common/atomic_file.hpp"
#include "keelson/common/error.hpp"
#include "keelson/modeling/kinematics.hpp"
#include "yaml_field.hpp"

namespace keelson::modeling::navigation {
namespace {

double sin2(double x) {
  return std::sin(x) * std::sin(x);
}

Eigen::Matrix3d C_bn(const Eigen::Vector3d& Theta) {
  return modeling::rotation_from_euler(Theta(0), Theta(1), Theta(2));
}

// Geodetic position of the point at NED offset d_n from p (through ECEF, exact).
Geodetic offset(const Geodetic& p, const Eigen::Vector3d& d_n) {
  return ecef_to_geodetic(geodetic_to_ecef(p) +
                          ned_to_ecef_rotation(p.latitude, p.longitude) * d_n);
}

std::size_t channel_count(SensorKind kind) {
  switch (kind) {
    case SensorKind::ins:
      return 15;
    case SensorKind::dvl_bottom:
    case SensorKind::dvl_water:
      return 3;
    case SensorKind::em_log:
    case SensorKind::depth_gauge:
      return 1;
  }
  return 0;
}

void put_u16(std::string& out, std::uint16_t v) {
  for (int i = 0; i < 2; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void put_u32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void put_f64(std::string& out, double x) {
  const auto v = std::bit_cast<std::uint64_t>(x);
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
std::uint64_t get_le(const std::string& in, std::size_t& at, int bytes, const std::string& origin) {
  if (at + bytes > in.size()) {
    throw InputError(origin + ": truncated navigation binary at byte " + std::to_string(at));
  }
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) {
    v |= static_cast<std::uint64_t>(static_cast<unsigned char>(in[at + i])) << (8 * i);
  }
  at += bytes;
  return v;
}

}  // namespace

double meridian_radius(double latitude) {
  return kSemiMajorAxis * (1.0 - kEccentricity2) /
         std::pow(1.0 - kEccentricity2 * sin2(latitude), 1.5);
}

double transverse_radius(double latitude) {
  return kSemiMajorAxis / std::sqrt(1.0 - kEccentricity2 * sin2(latitude));
}

Eigen::Vector3d geodetic_rates(const Geodetic& p, const Eigen::Vector3d& v_n) {
  return {v_n(0) / (meridian_radius(p.latitude) + p.height),
          v_n(1) / ((transverse_radius(p.latitude) + p.height) * std::cos(p.latitude)), -v_n(2)};
}

Eigen::Vector3d earth_rate_ned(double latitude) {
  return {kEarthRate * std::cos(latitude), 0.0, -kEarthRate * std::sin(latitude)};
}

Eigen::Vector3d transport_rate_ned(const Geodetic& p, const Eigen::Vector3d& v_n) {
  const double RN = transverse_radius(p.latitude) + p.height;
  return {v_n(1) / RN, -v_n(0) / (meridian_radius(p.latitude) + p.height),
          -v_n(1) * std::tan(p.latitude) / RN};
}

// Somigliana's closed formula and its Taylor expansion in height (NIMA TR8350.2, eqs. 4-1, 4-3).
double normal_gravity(const Geodetic& p) {
  constexpr double gamma_e = 9.7803253359, k = 0.00193185265241, m = 0.00344978650684;
  const double s2 = sin2(p.latitude);
  const double gamma = gamma_e * (1.0 + k * s2) / std::sqrt(1.0 - kEccentricity2 * s2);
  const double h = p.height, a = kSemiMajorAxis;
  return gamma * (1.0 - 2.0 / a * (1.0 + kFlattening + m - 2.0 * kFlattening * s2) * h +
                  3.0 * h * h / (a * a));
}

Eigen::Vector3d geodetic_to_ecef(const Geodetic& p) {
  const double N = transverse_radius(p.latitude), cl = std::cos(p.latitude);
  return {(N + p.height) * cl * std::cos(p.longitude), (N + p.height) * cl * std::sin(p.longitude),
          (N * (1.0 - kEccentricity2) + p.height) * std::sin(p.latitude)};
}

// Fixed-point iteration on the latitude (Hofmann-Wellenhof et al., GNSS 2008, sec. 10.2.1); the
// height uses the form that stays well conditioned at the poles.
Geodetic ecef_to_geodetic(const Eigen::Vector3d& r) {
  const double p = std::hypot(r(0), r(1));
  double lat = std::atan2(r(2), p * (1.0 - kEccentricity2)), h = 0.0;
  for (int i = 0; i < 10; ++i) {
    const double N = transverse_radius(lat);
    h = p * std::cos(lat) + r(2) * std::sin(lat) - kSemiMajorAxis * kSemiMajorAxis / N;
    lat = std::atan2(r(2), p * (1.0 - kEccentricity2 * N / (N + h)));
  }
  const double N = transverse_radius(lat);
  h = p * std::cos(lat) + r(2) * std::sin(lat) - kSemiMajorAxis * kSemiMajorAxis / N;
  return {lat, std::atan2(r(1), r(0)), h};
}

Eigen::Matrix3d ned_to_ecef_rotation(double lat, double lon) {
  const double sl = std::sin(lat), cl = std::cos(lat), so = std::sin(lon), co = std::cos(lon);
  Eigen::Matrix3d C;
  C << -sl * co, -so, -cl * co,  //
      -sl * so, co, -cl * so,    //
      cl, 0.0, -sl;
  return C;
}

Geodetic ned_to_geodetic(const Eigen::Vector3d& p_n, const Geodetic& origin) {
  return offset(origin, p_n);
}

Eigen::Vector3d geodetic_to_ned(const Geodetic& p, const Geodetic& origin) {
  return ned_to_ecef_rotation(origin.latitude, origin.longitude).transpose() *
         (geodetic_to_ecef(p) - geodetic_to_ecef(origin));
}

NavigationTruth truth_from_local(const LocalNedSample& s, const Geodetic& origin) {
  const Eigen::Matrix3d C = C_bn(s.Theta);
  NavigationTruth truth;
  truth.t = s.t;
  truth.position = ned_to_geodetic(s.p_n, origin);
  truth.v_n = C * s.v_b;
  truth.Theta = s.Theta;
  truth.omega_b = s.omega_b;
  truth.omega_dot_b = s.omega_dot_b;
  truth.a_b = s.v_b_dot + s.omega_b.cross(s.v_b);
  truth.v_b_water = s.v_b - C.transpose() * s.current_n;
  truth.depth = s.p_n(2);
  return truth;
}

std::vector<std::string> sensor_channel_names(const SensorSpec& spec) {
  static const std::vector<std::string> ins = {"lat", "lon", "h",  "vN", "vE", "vD", "phi", "theta",
                                               "psi", "wx",  "wy", "wz", "fx", "fy", "fz"};
  std::vector<std::string> channels;
  std::string prefix = spec.name;
  switch (spec.kind) {
    case SensorKind::ins:
      channels = ins, prefix = prefix.empty() ? "ins" : prefix;
      break;
    case SensorKind::dvl_bottom:
    case SensorKind::dvl_water:
      channels = {"u", "v", "w"}, prefix = prefix.empty() ? "dvl" : prefix;
      break;
    case SensorKind::em_log:
      channels = {"V"}, prefix = prefix.empty() ? "emlog" : prefix;
      break;
    case SensorKind::depth_gauge:
      channels = {"depth"}, prefix = prefix.empty() ? "gauge" : prefix;
      break;
  }
  for (std::string& c : channels) c = prefix + "_" + c;
  return channels;
}

// Yoon et al. 2018: w_ib^b = w_nb^b + C_n^b w_in^n; f^b = C_n^b (dv^n/dt + (2 w_ie + w_en) x v^n -
// g^n), moved to the lever arm r with w_dot x r + w x (w x r) (their sensor-position formula).
Eigen::VectorXd ideal_reading(const SensorSpec& spec, const NavigationTruth& x) {
  const Eigen::Matrix3d C = C_bn(x.Theta);
  const Eigen::Vector3d& r = spec.lever_arm;
  const Eigen::Vector3d w_x_r = x.omega_b.cross(r);
  Eigen::VectorXd z(channel_count(spec.kind));
  switch (spec.kind) {
    case SensorKind::ins: {
      const Geodetic p = offset(x.position, C * r);
      const Eigen::Vector3d w_ie = earth_rate_ned(x.position.latitude);
      const Eigen::Vector3d w_en = transport_rate_ned(x.position, x.v_n);
      const Eigen::Vector3d g_n(0.0, 0.0, normal_gravity(x.position));
      const Eigen::Vector3d f_b =
          C.transpose() * (C * x.a_b + (2.0 * w_ie + w_en).cross(x.v_n) - g_n) +
          x.omega_dot_b.cross(r) + x.omega_b.cross(w_x_r);
      z << p.latitude, p.longitude, p.height, x.v_n + C * w_x_r, x.Theta,
          x.omega_b + C.transpose() * (w_ie + w_en), f_b;
      break;
    }
    case SensorKind::dvl_bottom:
      z = C.transpose() * x.v_n + w_x_r;
      break;
    case SensorKind::dvl_water:
      z = x.v_b_water + w_x_r;
      break;
    case SensorKind::em_log:
      z << x.v_b_water(0) + w_x_r(0);
      break;
    case SensorKind::depth_gauge:
      z << x.depth + (C * r)(2);
      break;
  }
  return z;
}

double channel_reading(const ChannelError& e, double x, std::normal_distribution<double>& normal,
                       std::mt19937_64& rng) {
  return (1.0 + e.scale_factor) * x + e.bias + e.noise_std * normal(rng);
}

SensorSuite::SensorSuite(std::vector<SensorSpec> sensors, std::uint64_t seed)
    : sensors_(std::move(sensors)), rng_(seed) {
  for (const SensorSpec& s : sensors_) {
    const std::size_t n = channel_count(s.kind), e = s.errors.size();
    if (e > 1 && e != n) {
      throw InputError("sensor '" + sensor_channel_names(s).front() + "': errors lists " +
                       std::to_string(e) + " channel errors, the sensor has " + std::to_string(n) +
                       " channels; give one error for all channels or one per channel");
    }
  }
}

std::vector<std::string> SensorSuite::channel_names() const {
  std::vector<std::string> names = {"t"};
  for (const SensorSpec& s : sensors_) {
    for (const std::string& c : sensor_channel_names(s)) names.push_back(c);
  }
  return names;
}

Eigen::VectorXd SensorSuite::measure(const NavigationTruth& truth) {
  std::vector<double> out = {truth.t};
  std::normal_distribution<double> normal(0.0, 1.0);
  for (const SensorSpec& s : sensors_) {
    const Eigen::VectorXd x = ideal_reading(s, truth);
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      if (s.errors.empty()) {
        out.push_back(x(i));
        continue;
      }
      const ChannelError& e = s.errors.size() == 1 ? s.errors[0] : s.errors[i];
      out.push_back(channel_reading(e, x(i), normal, rng_));
    }
  }
  return Eigen::Map<const Eigen::VectorXd>(out.data(), static_cast<Eigen::Index>(out.size()));
}

void SensorLog::append(const Eigen::VectorXd& row) {
  if (static_cast<std::size_t>(row.size()) != names.size()) {
    throw InputError("sensor log: a row of " + std::to_string(row.size()) + " values for " +
                     std::to_string(names.size()) + " channels");
  }
  rows.push_back(row);
}

std::string to_csv(const SensorLog& log) {
  std::string out;
  for (std::size_t i = 0; i < log.names.size(); ++i) {
    if (i) out += ',';
    out += log.names[i];
  }
  out += '\n';
  char buffer[32];
  for (const Eigen::VectorXd& row : log.rows) {
    for (Eigen::Index i = 0; i < row.size(); ++i) {
      std::snprintf(buffer, sizeof buffer, "%.17g", row(i));
      if (i) out += ',';
      out += buffer;
    }
    out += '\n';
  }
  return out;
}

std::string to_binary(const SensorLog& log) {
  std::string out = "KNAV";
  put_u32(out, 1);
  put_u32(out, static_cast<std::uint32_t>(log.names.size()));
  for (const std::string& name : log.names) {
    put_u16(out, static_cast<std::uint16_t>(name.size()));
    out += name;
  }
  for (const Eigen::VectorXd& row : log.rows) {
    for (double x : row) put_f64(out, x);
  }
  return out;
}

SensorLog from_binary(const std::string& in, const std::string& origin) {
  if (in.compare(0, 4, "KNAV") != 0) {
    throw InputError(origin + ": not a keelson navigation binary (magic 'KNAV' missing)");
  }
  std::size_t at = 4;
  const auto version = get_le(in, at, 4, origin);
  if (version != 1) {
    throw InputError(origin + ": navigation binary version " + std::to_string(version) +
                     " is not supported (this build reads version 1)");
  }
  SensorLog log;
  const auto count = get_le(in, at, 4, origin);
  for (std::uint64_t c = 0; c < count; ++c) {
    const auto length = get_le(in, at, 2, origin);
    if (at + length > in.size()) throw InputError(origin + ": truncated channel name");
    log.names.push_back(in.substr(at, length));
    at += length;
  }
  if (count == 0 || (in.size() - at) % (8 * count) != 0) {
    throw InputError(origin + ": the record section is not a whole number of records of " +
                     std::to_string(count) + " float64 values");
  }
  while (at < in.size()) {
    Eigen::VectorXd row(count);
    for (auto& x : row) x = std::bit_cast<double>(get_le(in, at, 8, origin));
    log.rows.push_back(row);
  }
  return log;
}

void write_csv(const SensorLog& log, const std::filesystem::path& path) {
  write_file_atomically(path, to_csv(log));
}

void write_binary(const SensorLog& log, const std::filesystem::path& path) {
  write_file_atomically(path, to_binary(log));
}

}  // namespace keelson::modeling::navigation

namespace keelson::modeling::navigation {
namespace {

using modeling::detail::Field;

SensorKind read_kind(const Field& f) {
  static const std::vector<std::pair<std::string, SensorKind>> kinds = {
      {"ins", SensorKind::ins},
      {"dvl_bottom", SensorKind::dvl_bottom},
      {"dvl_water", SensorKind::dvl_water},
      {"em_log", SensorKind::em_log},
      {"depth_gauge", SensorKind::depth_gauge}};
  const std::string name = f.as_string();
  for (const auto& [key, kind] : kinds) {
    if (key == name) return kind;
  }
  f.fail("unknown sensor kind '" + echo(name) +
         "'; use ins, dvl_bottom, dvl_water, em_log or depth_gauge");
}

ChannelError read_error(const Field& f) {
  if (!f.node.IsMap()) f.fail("must be {scale_factor: ..., bias: ..., noise_std: ...}");
  ChannelError e;
  if (f.has("scale_factor")) e.scale_factor = f.child("scale_factor").as_double();
  if (f.has("bias")) e.bias = f.child("bias").as_double();
  if (f.has("noise_std")) e.noise_std = f.child("noise_std").as_double();
  if (f.has("noise_std")) f.child("noise_std").as_double(modeling::Range::non_negative());
  return e;
}

SensorSpec read_sensor(const Field& f) {
  SensorSpec spec(
      read_kind(f.required("kind", "give ins, dvl_bottom, dvl_water, em_log or depth_gauge")));
  if (f.has("name")) spec.name = f.child("name").as_string();
  if (f.has("lever_arm")) {
    const Field arm = f.child("lever_arm");
    const std::vector<double> r = arm.as_vector();
    if (r.size() != 3) arm.fail("must be [x, y, z] in body axes [m]");
    spec.lever_arm = Eigen::Vector3d(r[0], r[1], r[2]);
  }
  if (f.has("errors")) {
    const Field errors = f.child("errors");
    if (!errors.node.IsSequence()) errors.fail("must be a list of {scale_factor, bias, noise_std}");
    for (std::size_t i = 0; i < errors.size(); ++i)
      spec.errors.push_back(read_error(errors.item(i)));
    const std::size_t n = channel_count(spec.kind);
    if (spec.errors.size() > 1 && spec.errors.size() != n) {
      errors.fail("has " + std::to_string(spec.errors.size()) + " entries; give one for all " +
                  std::to_string(n) + " channels or one per channel");
    }
  }
  return spec;
}

}  // namespace

SensorConfig parse_sensor_config(const std::string& text, const std::string& origin) {
  const Field root = modeling::detail::parse_root(text, origin);
  SensorConfig config;
  const Field o = root.required("origin", "give {latitude_deg: ..., longitude_deg: ...}");
  const Field lat = o.required("latitude_deg", "give the latitude of the NED origin in degrees");
  config.origin.latitude = deg(lat.as_double());
  if (std::abs(config.origin.latitude) >= deg(90)) lat.fail("must lie strictly between -90 and 90");
  config.origin.longitude =
      deg(o.required("longitude_deg", "give the longitude in degrees").as_double());
  if (o.has("height")) config.origin.height = o.child("height").as_double();
  if (root.has("seed")) {
    const Field seed = root.child("seed");
    config.seed = static_cast<std::uint64_t>(seed.as_whole(0.0, 0x1p53));
  }
  const Field list = root.required("sensors", "list the sensors, e.g. - kind: ins");
  if (!list.node.IsSequence() || list.size() == 0) list.fail("must be a non-empty list of sensors");
  for (std::size_t i = 0; i < list.size(); ++i) config.sensors.push_back(read_sensor(list.item(i)));
  return config;
}

SensorConfig load_sensor_config(const std::string& name_or_path) {
  const auto source = modeling::detail::read_builtin_or_file(
      modeling::detail::builtin_sensor_files(), name_or_path, "sensor suite");
  return parse_sensor_config(source.text, source.origin);
}

std::vector<std::string> builtin_sensor_config_names() {
  return modeling::detail::builtin_names(modeling::detail::builtin_sensor_files());
}

const std::string& builtin_sensor_config_text(const std::string& name) {
  return modeling::detail::builtin_text(modeling::detail::builtin_sensor_files(), name,
                                        "sensor suite");
}

}  // namespace keelson::modeling::navigation
