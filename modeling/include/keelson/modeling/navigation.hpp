// keelson/modeling/navigation.hpp: navigation sensor data from simulated motion (Yoon et
// al. 2018, docs/references.md).
//
// A navigation algorithm (alignment, dead reckoning, DVL/INS fusion) is developed on artificial
// sensor data that carries the earth's rotation and curvature. This header provides
//   * the WGS-84 ellipsoid: meridian radius R_M, transverse radius R_N, geodetic rates,
//     geodetic <-> ECEF <-> local NED, earth rate, transport rate, Somigliana normal gravity;
//   * the sensors of Yoon et al. 2018: INS (position, NED velocity, attitude, angular rate
//     w_ib^b, specific force), DVL (body velocity over the bottom or through the water), EM-log
//     (forward speed through the water), depth gauge; each at a lever arm, each channel
//     z = (1 + scale_factor) x + bias + white noise, seeded;
//   * output streams: CSV and a compact binary format.
//
// Example:
//   using namespace keelson::modeling::navigation;
//   const Geodetic origin{deg(59.3), deg(18.1), 0.0};
//   SensorSuite suite({SensorSpec{SensorKind::ins}, SensorSpec{SensorKind::depth_gauge}}, 42);
//   SensorLog log(suite.channel_names());
//   for (const LocalNedSample& s : trajectory) log.append(suite.measure(truth_from_local(s,
//   origin))); write_csv(log, "nav.csv");  write_binary(log, "nav.knav");
//
// Frames: n = local NED at the vehicle, b = body (x forward, y starboard, z down), e = ECEF.
// Attitude Theta = (phi, theta, psi), zyx Euler angles; C_b^n = modeling::rotation_from_euler.
// WARNING: the flat-earth NED frame of the simulator is taken as the local NED frame at the
// vehicle; over a run of length d this misaligns the frames by about d / R (1.6e-4 rad per km).
#pragma once

#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace keelson::modeling::navigation {

// WGS-84 defining and derived constants (NIMA TR8350.2, 3rd ed., tables 3.1 and 3.3).
inline constexpr double kSemiMajorAxis = 6378137.0;                          // a [m]
inline constexpr double kFlattening = 1.0 / 298.257223563;                   // f
inline constexpr double kEccentricity2 = kFlattening * (2.0 - kFlattening);  // e^2
inline constexpr double kEarthRate = 7.292115e-5;                            // omega_ie [rad/s]
inline constexpr double kGM = 3.986004418e14;                                // [m^3/s^2]

inline constexpr double deg(double degrees) {
  return degrees * 3.14159265358979323846 / 180.0;
}

struct Geodetic {
  double latitude, longitude;  // [rad]
  double height;               // above the ellipsoid [m]; depth = -height
};

double meridian_radius(double latitude);    // R_M = a (1 - e^2) / (1 - e^2 sin^2 lat)^(3/2)
double transverse_radius(double latitude);  // R_N = a / sqrt(1 - e^2 sin^2 lat)
// Geodetic rates (dlat, dlon, dh) for the NED velocity v_n (Yoon et al. 2018):
// dlat = v_N / (R_M + h), dlon = v_E / ((R_N + h) cos lat), dh = -v_D.
Eigen::Vector3d geodetic_rates(const Geodetic& p, const Eigen::Vector3d& v_n);
// w_ie^n = omega_ie (cos lat, 0, -sin lat) [rad/s].
Eigen::Vector3d earth_rate_ned(double latitude);
// Transport rate w_en^n = (v_E/(R_N+h), -v_N/(R_M+h), -v_E tan(lat)/(R_N+h)) (Yoon et al. 2018).
Eigen::Vector3d transport_rate_ned(const Geodetic& p, const Eigen::Vector3d& v_n);
// Somigliana normal gravity on the ellipsoid with the second-order height correction
// (TR8350.2 eqs. 4-1 and 4-3) [m/s^2]; g^n = (0, 0, normal_gravity).
double normal_gravity(const Geodetic& p);

Eigen::Vector3d geodetic_to_ecef(const Geodetic& p);
Geodetic ecef_to_geodetic(const Eigen::Vector3d& r_e);  // iterative, to 1e-12 rad and 1e-6 m
// Rotation C_n^e from local NED at (lat, lon) to ECEF.
Eigen::Matrix3d ned_to_ecef_rotation(double latitude, double longitude);
// Position of the point at NED offset p_n [m] from `origin` (exact, through ECEF), and back.
Geodetic ned_to_geodetic(const Eigen::Vector3d& p_n, const Geodetic& origin);
Eigen::Vector3d geodetic_to_ned(const Geodetic& p, const Geodetic& origin);

// The true motion at one instant: what every sensor model reads.
struct NavigationTruth {
  double t = 0.0;
  Geodetic position{0.0, 0.0, 0.0};                       // of the body origin
  Eigen::Vector3d v_n = Eigen::Vector3d::Zero();          // velocity over ground, NED [m/s]
  Eigen::Vector3d Theta = Eigen::Vector3d::Zero();        // (phi, theta, psi) [rad]
  Eigen::Vector3d omega_b = Eigen::Vector3d::Zero();      // w_nb^b: body rate w.r.t. NED [rad/s]
  Eigen::Vector3d omega_dot_b = Eigen::Vector3d::Zero();  // d(w_nb^b)/dt [rad/s^2]
  // Acceleration of the origin w.r.t. NED in body axes: a_b = d(v_b)/dt + w_nb^b x v_b [m/s^2]
  // (so that dv_n/dt = C_b^n a_b).
  Eigen::Vector3d a_b = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_b_water = Eigen::Vector3d::Zero();  // velocity through the water, body [m/s]
  double depth = 0.0;  // of the body origin below the still-water surface [m]
};

// One sample of a simulated trajectory in the simulator's local (flat-earth) NED frame.
struct LocalNedSample {
  double t = 0.0;
  Eigen::Vector3d p_n = Eigen::Vector3d::Zero();    // (x north, y east, z down) from the origin [m]
  Eigen::Vector3d Theta = Eigen::Vector3d::Zero();  // (phi, theta, psi) [rad]
  Eigen::Vector3d v_b = Eigen::Vector3d::Zero();    // (u, v, w) over ground [m/s]
  Eigen::Vector3d omega_b = Eigen::Vector3d::Zero();  // (p, q, r) [rad/s]
  Eigen::Vector3d v_b_dot = Eigen::Vector3d::Zero();  // d(u, v, w)/dt [m/s^2]
  Eigen::Vector3d omega_dot_b = Eigen::Vector3d::Zero();
  Eigen::Vector3d current_n = Eigen::Vector3d::Zero();  // water velocity over ground, NED [m/s]
};
// Truth record of a local sample; `origin` is the geodetic position of the local NED origin
// (its height is the still-water surface, so depth z maps to height origin.height - z).
NavigationTruth truth_from_local(const LocalNedSample& s, const Geodetic& origin);

// z = (1 + scale_factor) x + bias + N(0, noise_std^2), per channel (Yoon et al. 2018).
struct ChannelError {
  double scale_factor = 0.0;
  double bias = 0.0;
  double noise_std = 0.0;
};

// One reading of a channel whose true value is x: (1 + scale_factor) x + bias + noise_std n, n
// the next draw of `normal` (N(0, 1)) from `rng` (Yoon et al. 2018). The one error law of
// SensorSuite::measure and of the sentences of a HIL run (hil/runner.hpp).
double channel_reading(const ChannelError& e, double x, std::normal_distribution<double>& normal,
                       std::mt19937_64& rng);

enum class SensorKind { ins, dvl_bottom, dvl_water, em_log, depth_gauge };

// One sensor: its kind, its lever arm r_s^b from the body origin [m] and its channel errors: one
// ChannelError for all channels, or one per channel (see channel names), or none (perfect).
struct SensorSpec {
  SensorSpec(SensorKind sensor_kind = SensorKind::ins)
      : kind(sensor_kind) {}  // NOLINT: implicit on purpose
  SensorKind kind;
  std::string name;  // prefix of the channel names; default: ins, dvl, emlog, depth
  Eigen::Vector3d lever_arm = Eigen::Vector3d::Zero();
  std::vector<ChannelError> errors;
};

// The error-free reading of one sensor (channels in the order of sensor_channel_names):
//   ins: lat lon h [rad, rad, m], vN vE vD [m/s], phi theta psi [rad], wx wy wz (w_ib^b) [rad/s],
//        fx fy fz (specific force C_n^b (dv/dt + (2 w_ie + w_en) x v - g)) [m/s^2], at the arm;
//   dvl_bottom / dvl_water: u v w over the bottom / through the water at the arm [m/s];
//   em_log: forward speed through the water at the arm [m/s];
//   depth_gauge: depth of the sensor below the surface [m].
Eigen::VectorXd ideal_reading(const SensorSpec& spec, const NavigationTruth& truth);
std::vector<std::string> sensor_channel_names(const SensorSpec& spec);

// A set of sensors with one seeded generator; measure() appends "t" and every sensor's channels.
class SensorSuite {
 public:
  SensorSuite(std::vector<SensorSpec> sensors, std::uint64_t seed);
  std::vector<std::string> channel_names() const;  // "t" first
  Eigen::VectorXd measure(const NavigationTruth& truth);

 private:
  std::vector<SensorSpec> sensors_;
  std::mt19937_64 rng_;
};

// A sensors file (for `keelson simulate ... --sensors FILE`):
//   origin: {latitude_deg: 59.3, longitude_deg: 18.1, height: 0}  # local NED origin, surface
//   seed: 42
//   sensors:
//     - kind: ins                 # ins | dvl_bottom | dvl_water | em_log | depth_gauge
//       lever_arm: [1.2, 0, 0.3]  # r_s^b [m], default 0
//       errors:                   # one entry for every channel, or one per channel; default none
//         - {scale_factor: 1e-4, bias: 0, noise_std: 1e-5}
//     - kind: depth_gauge
//       name: depth               # channel prefix, default per kind
//       errors: [{bias: 0.05, noise_std: 0.02}]
struct SensorConfig {
  Geodetic origin{0.0, 0.0, 0.0};
  std::uint64_t seed = 1;
  std::vector<SensorSpec> sensors;
};
// Errors are InputError "<origin>:<line>: <path>: ..." (modeling/yaml_reader.hpp).
SensorConfig parse_sensor_config(const std::string& yaml_text,
                                 const std::string& origin = "<text>");
// A built-in sensor suite name (modeling/sensors/*.yaml, embedded in the library; the default
// suite is kDefaultSensorSuite) or a file path.
SensorConfig load_sensor_config(const std::string& name_or_path);
inline constexpr const char* kDefaultSensorSuite = "seed000-suite";
// The built-in sensor suites, sorted, and the text of one; an unknown name lists them.
std::vector<std::string> builtin_sensor_config_names();
const std::string& builtin_sensor_config_text(const std::string& name);

// Rows of named channels, written as CSV (header of names, %.17g) or binary:
//   offset 0: magic "KNAV" (4 bytes); 4: uint32 version = 1; 8: uint32 channel count C;
//   then C names, each uint16 byte length + UTF-8 bytes; then records of C float64 each, to the end
//   of the file. All integers and floats little-endian (IEEE 754), whatever the host.
struct SensorLog {
  std::vector<std::string> names;
  std::vector<Eigen::VectorXd> rows;
  void append(const Eigen::VectorXd& row);  // throws InputError on a size mismatch
};
std::string to_csv(const SensorLog& log);
std::string to_binary(const SensorLog& log);
SensorLog from_binary(const std::string& bytes, const std::string& origin = "<bytes>");
// Atomic writes (a temporary renamed over the path): never a partial file.
void write_csv(const SensorLog& log, const std::filesystem::path& path);
void write_binary(const SensorLog& log, const std::filesystem::path& path);

}  // namespace keelson::modeling::navigation
