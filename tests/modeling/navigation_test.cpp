// Tests of keelson/modeling/navigation.hpp against published WGS-84 values and closed forms.
#include "keelson/modeling/navigation.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "keelson/common/error.hpp"
#include "keelson/modeling/kinematics.hpp"

namespace keelson::modeling::navigation {
namespace {

TEST(Wgs84, RadiiMatchPublishedValues) {
  // NIMA TR8350.2 / Torge, Geodesy: R_M(0) = a (1 - e^2) = 6335439.327 m, R_N(0) = a,
  // polar radius of curvature c = a / sqrt(1 - e^2) = 6399593.626 m.
  EXPECT_NEAR(meridian_radius(0.0), 6335439.327, 1e-3);
  EXPECT_NEAR(transverse_radius(0.0), 6378137.0, 1e-9);
  EXPECT_NEAR(meridian_radius(deg(90)), 6399593.626, 1e-3);
  EXPECT_NEAR(transverse_radius(deg(90)), 6399593.626, 1e-3);
  EXPECT_NEAR(kEccentricity2, 6.69437999014e-3, 1e-14);
}

TEST(Wgs84, EcefOfReferencePointsAndRoundTrip) {
  EXPECT_NEAR((geodetic_to_ecef({0, 0, 0}) - Eigen::Vector3d(6378137.0, 0, 0)).norm(), 0.0, 1e-6);
  // Semi-minor axis b = a (1 - f) = 6356752.3142 m.
  EXPECT_NEAR(geodetic_to_ecef({deg(90), 0, 0})(2), 6356752.3142, 1e-4);
  for (const Geodetic& p :
       {Geodetic{deg(59.3), deg(18.1), -150.0}, Geodetic{deg(-33.9), deg(151.2), 20.0},
        Geodetic{deg(89.999), deg(-70.0), 0.0}}) {
    const Geodetic q = ecef_to_geodetic(geodetic_to_ecef(p));
    EXPECT_NEAR(q.latitude, p.latitude, 1e-12);
    EXPECT_NEAR(q.longitude, p.longitude, 1e-12);
    EXPECT_NEAR(q.height, p.height, 1e-6);
  }
  const Geodetic origin{deg(45), deg(10), 0.0};
  const Eigen::Vector3d d(1200.0, -800.0, 75.0);
  EXPECT_NEAR((geodetic_to_ned(ned_to_geodetic(d, origin), origin) - d).norm(), 0.0, 1e-6);
}

TEST(Wgs84, GeodeticRatesMatchAnExactDisplacement) {
  // A 1 m step north / east through ECEF changes lat / lon by 1/(R_M+h) and 1/((R_N+h) cos lat)
  // to second order (1e-7 relative for 1 m).
  const Geodetic p{deg(50), deg(5), -40.0};
  const Eigen::Vector3d rates = geodetic_rates(p, {1.0, 1.0, 2.0});
  const Geodetic north = ned_to_geodetic({1.0, 0.0, 0.0}, p),
                 east = ned_to_geodetic({0.0, 1.0, 0.0}, p);
  EXPECT_NEAR((north.latitude - p.latitude) / rates(0), 1.0, 1e-7);
  EXPECT_NEAR((east.longitude - p.longitude) / rates(1), 1.0, 1e-7);
  EXPECT_DOUBLE_EQ(rates(2), -2.0);
}

TEST(Wgs84, NormalGravityMatchesPublishedValues) {
  EXPECT_NEAR(normal_gravity({0, 0, 0}), 9.7803253359, 1e-10);  // TR8350.2 table 3.4
  EXPECT_NEAR(normal_gravity({deg(90), 0, 0}), 9.8321849378, 1e-9);
  // International Gravity Formula 1980 (GRS80, Moritz 1980), a second, series form: within
  // 3e-6 m/s^2 (GRS80's gamma_e is 1.4e-6 above WGS-84's; the series is truncated at sin^4).
  for (double lat : {15.0, 45.0, 70.0}) {
    const double s = std::sin(deg(lat)), s2 = std::sin(2 * deg(lat));
    EXPECT_NEAR(normal_gravity({deg(lat), 0, 0}),
                9.780327 * (1 + 0.0053024 * s * s - 0.0000058 * s2 * s2), 3e-6);
  }
  // Free-air gradient -0.3086 mGal/m (Heiskanen & Moritz): 100 m deeper is 3.086e-4 m/s^2 more.
  EXPECT_NEAR(normal_gravity({deg(45), 0, -100.0}) - normal_gravity({deg(45), 0, 0}), 3.086e-4,
              2e-6);
}

NavigationTruth at_rest(double lat, const Eigen::Vector3d& Theta) {
  NavigationTruth x;
  x.position = {lat, deg(10), 0.0};
  x.Theta = Theta;
  return x;
}

TEST(Ins, GyroAtRestReadsTheEarthRate) {
  const double lat = deg(60);
  const Eigen::VectorXd z = ideal_reading({SensorKind::ins}, at_rest(lat, Eigen::Vector3d::Zero()));
  EXPECT_NEAR(z(9), kEarthRate * std::cos(lat), 1e-18);
  EXPECT_NEAR(z(10), 0.0, 1e-18);
  EXPECT_NEAR(z(11), -kEarthRate * std::sin(lat), 1e-18);
  // Heading east: body x is east, body y south: (0, -W cos lat, -W sin lat).
  const Eigen::VectorXd e = ideal_reading({SensorKind::ins}, at_rest(lat, {0, 0, deg(90)}));
  EXPECT_NEAR(e(9), 0.0, 1e-18);
  EXPECT_NEAR(e(10), -kEarthRate * std::cos(lat), 1e-18);
  EXPECT_NEAR(e(11), -kEarthRate * std::sin(lat), 1e-18);
}

TEST(Ins, AccelerometerAtRestReadsMinusG) {
  const double lat = deg(35), g = normal_gravity({lat, 0, 0});
  const Eigen::VectorXd z = ideal_reading({SensorKind::ins}, at_rest(lat, Eigen::Vector3d::Zero()));
  EXPECT_NEAR(z(12), 0.0, 1e-15);
  EXPECT_NEAR(z(13), 0.0, 1e-15);
  EXPECT_NEAR(z(14), -g, 1e-15);
  // Pitched and rolled: f_b = C_n^b (0, 0, -g) = -g (-sin th, cos th sin ph, cos th cos ph).
  const double ph = 0.1, th = 0.2;
  const Eigen::VectorXd t = ideal_reading({SensorKind::ins}, at_rest(lat, {ph, th, 1.0}));
  EXPECT_NEAR(t(12), g * std::sin(th), 1e-14);
  EXPECT_NEAR(t(13), -g * std::cos(th) * std::sin(ph), 1e-14);
  EXPECT_NEAR(t(14), -g * std::cos(th) * std::cos(ph), 1e-14);
}

// Skew-symmetric part of C_e^n dC_n^e/dt along a path, by central differences: the transport rate.
Eigen::Vector3d transport_rate_by_differences(const Geodetic& p, const Eigen::Vector3d& v_n) {
  const double h = 0.5;
  const Geodetic a = ned_to_geodetic(-h * v_n, p), b = ned_to_geodetic(h * v_n, p);
  const Eigen::Matrix3d dC = (ned_to_ecef_rotation(b.latitude, b.longitude) -
                              ned_to_ecef_rotation(a.latitude, a.longitude)) /
                             (2 * h);
  const Eigen::Matrix3d W = ned_to_ecef_rotation(p.latitude, p.longitude).transpose() * dC;
  return {W(2, 1), W(0, 2), W(1, 0)};
}

TEST(Ins, TransportRateForSteadyNorthAndEastMotion) {
  const Geodetic p{deg(45), deg(0), -50.0};
  const Eigen::Vector3d north(10.0, 0.0, 0.0), east(0.0, 10.0, 0.0);
  // Closed forms: north: (0, -v/(R_M+h), 0); east: (v/(R_N+h), 0, -v tan(lat)/(R_N+h)).
  const double RM = meridian_radius(p.latitude) + p.height,
               RN = transverse_radius(p.latitude) + p.height;
  EXPECT_NEAR((transport_rate_ned(p, north) - Eigen::Vector3d(0, -10.0 / RM, 0)).norm(), 0.0,
              1e-20);
  EXPECT_NEAR((transport_rate_ned(p, east) - Eigen::Vector3d(10.0 / RN, 0, -10.0 / RN)).norm(), 0.0,
              1e-19);
  // Second method: rotation rate of the NED frame carried along the path (1e-12 rad/s).
  EXPECT_NEAR((transport_rate_ned(p, north) - transport_rate_by_differences(p, north)).norm(), 0.0,
              1e-12);
  EXPECT_NEAR((transport_rate_ned(p, east) - transport_rate_by_differences(p, east)).norm(), 0.0,
              1e-12);
}

TEST(Ins, LeverArmAddsCentripetalAccelerationAndVelocity) {
  NavigationTruth x = at_rest(deg(20), Eigen::Vector3d::Zero());
  x.omega_b = {0.0, 0.0, 0.1};
  x.omega_dot_b = {0.0, 0.0, 0.05};
  SensorSpec arm{SensorKind::ins};
  arm.lever_arm = {2.0, 0.0, 0.0};
  const Eigen::VectorXd at0 = ideal_reading({SensorKind::ins}, x), at2 = ideal_reading(arm, x);
  EXPECT_NEAR(at2(12) - at0(12), -0.1 * 0.1 * 2.0, 1e-12);  // -w^2 r
  EXPECT_NEAR(at2(13) - at0(13), 0.05 * 2.0, 1e-12);        // w_dot r
  EXPECT_NEAR(at2(4) - at0(4), 0.1 * 2.0, 1e-12);           // v_E = w r (heading north)
  // The sensor sits 2 m north of the origin.
  EXPECT_NEAR((at2(0) - at0(0)) * (meridian_radius(deg(20))), 2.0, 1e-6);
}

TEST(Ins, SteadyTurnFromALocalTrajectory) {
  // Turning at u = 2 m/s, r = 0.05 rad/s: a_b = (0, u r, 0); the accelerometer adds the Coriolis
  // term 2 w_ie x v (< 3e-4 m/s^2) and reads the centripetal 0.1 m/s^2 in y.
  LocalNedSample s;
  s.v_b = {2.0, 0.0, 0.0};
  s.omega_b = {0.0, 0.0, 0.05};
  s.p_n = {100.0, 50.0, 20.0};
  const Geodetic origin{deg(60), deg(5), 0.0};
  const NavigationTruth x = truth_from_local(s, origin);
  EXPECT_NEAR((x.a_b - Eigen::Vector3d(0, 0.1, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR(x.position.height, -20.0, 1e-3);
  EXPECT_DOUBLE_EQ(x.depth, 20.0);
  const Eigen::VectorXd z = ideal_reading({SensorKind::ins}, x);
  EXPECT_NEAR(z(13), 0.1, 3e-4);
  const Eigen::Vector3d coriolis = 2.0 * earth_rate_ned(x.position.latitude).cross(x.v_n) +
                                   transport_rate_ned(x.position, x.v_n).cross(x.v_n);
  EXPECT_NEAR(z(13), 0.1 + coriolis(1), 1e-12);
}

TEST(AidingSensors, DvlLogAndDepthGauge) {
  LocalNedSample s;
  s.v_b = {2.0, 0.1, 0.05};
  s.Theta = {0.0, 0.1, 0.3};
  s.omega_b = {0.0, 0.02, 0.0};
  s.current_n = {0.5, -0.2, 0.0};
  s.p_n = {0.0, 0.0, 30.0};
  const NavigationTruth x = truth_from_local(s, {deg(40), 0, 0});
  const Eigen::Vector3d r(1.5, 0.0, 0.5);
  SensorSpec bottom{SensorKind::dvl_bottom}, water{SensorKind::dvl_water}, log{SensorKind::em_log},
      gauge{SensorKind::depth_gauge};
  bottom.lever_arm = water.lever_arm = log.lever_arm = gauge.lever_arm = r;
  const Eigen::Vector3d wxr = s.omega_b.cross(r);  // (0.01, 0, -0.03)
  EXPECT_NEAR((ideal_reading(bottom, x) - (s.v_b + wxr)).norm(), 0.0, 1e-14);
  const Eigen::Matrix3d C = modeling::rotation_from_euler(s.Theta(0), s.Theta(1), s.Theta(2));
  const Eigen::Vector3d v_water = s.v_b - C.transpose() * s.current_n;
  EXPECT_NEAR((ideal_reading(water, x) - (v_water + wxr)).norm(), 0.0, 1e-14);
  EXPECT_NEAR(ideal_reading(log, x)(0), v_water(0) + wxr(0), 1e-14);
  // Depth of a point 1.5 m forward, 0.5 m below the origin, pitched 0.1 rad bow up.
  EXPECT_NEAR(ideal_reading(gauge, x)(0), 30.0 - 1.5 * std::sin(0.1) + 0.5 * std::cos(0.1), 1e-12);
}

TEST(SensorSuite, ErrorModelScaleBiasAndSeededNoise) {
  NavigationTruth x;
  x.v_b_water = {2.0, 0.0, 0.0};
  SensorSpec log{SensorKind::em_log};
  log.errors = {{0.01, 0.05, 0.0}};
  SensorSuite exact({log}, 1);
  EXPECT_NEAR(exact.measure(x)(1), 1.01 * 2.0 + 0.05, 1e-15);
  EXPECT_EQ(exact.channel_names(), (std::vector<std::string>{"t", "emlog_V"}));

  log.errors = {{0.0, 0.0, 0.1}};
  SensorSuite a({log}, 9), b({log}, 9), c({log}, 10);
  double sum = 0.0, sum2 = 0.0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double za = a.measure(x)(1);
    EXPECT_EQ(za, b.measure(x)(1));
    sum += za - 2.0;
    sum2 += (za - 2.0) * (za - 2.0);
  }
  EXPECT_NE(a.measure(x)(1), c.measure(x)(1));
  // Mean within 4 sigma/sqrt(n) = 0.0028; std within 4 x 0.5 % (its relative s.e. 1/sqrt(2n)).
  EXPECT_NEAR(sum / n, 0.0, 4 * 0.1 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sum2 / n) / 0.1, 1.0, 4.0 / std::sqrt(2.0 * n));

  SensorSpec dvl{SensorKind::dvl_bottom};
  dvl.errors = {{}, {}};
  try {
    SensorSuite bad({dvl}, 1);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "sensor 'dvl_u': errors lists 2 channel errors, the sensor has 3 channels; give one "
              "error for all channels or one per channel");
  }
}

TEST(SensorLog, CsvAndBinaryLayout) {
  SensorLog log{{"t", "gauge_depth"}, {}};
  log.append(Eigen::Vector2d(0.0, 1.0));
  log.append(Eigen::Vector2d(0.1, 0.1 + 0.2));
  EXPECT_THROW(log.append(Eigen::Vector3d::Zero()), InputError);
  EXPECT_EQ(to_csv(log), "t,gauge_depth\n0,1\n0.10000000000000001,0.30000000000000004\n");

  const std::string bin = to_binary(log);
  // 4 magic + 4 version + 4 count + (2 + 1) + (2 + 11) names + 4 x 8 values.
  ASSERT_EQ(bin.size(), 4u + 4 + 4 + 3 + 13 + 32);
  EXPECT_EQ(bin.substr(0, 4), "KNAV");
  EXPECT_EQ(bin.substr(4, 4), std::string("\x01\x00\x00\x00", 4));
  EXPECT_EQ(bin.substr(8, 4), std::string("\x02\x00\x00\x00", 4));
  EXPECT_EQ(bin.substr(12, 3), std::string("\x01\x00t", 3));
  // 1.0 is 0x3FF0000000000000: little-endian bytes 00 .. 00 F0 3F (second value of record 0).
  EXPECT_EQ(bin.substr(28 + 8, 8), std::string("\x00\x00\x00\x00\x00\x00\xf0\x3f", 8));
  const SensorLog back = from_binary(bin);
  EXPECT_EQ(back.names, log.names);
  ASSERT_EQ(back.rows.size(), 2u);
  EXPECT_EQ(back.rows[1](1), 0.1 + 0.2);
  EXPECT_THROW(from_binary("KNOT"), InputError);
  try {
    from_binary(bin.substr(0, bin.size() - 3), "nav.knav");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "nav.knav: the record section is not a whole number of records of 2 float64 values");
  }

  const auto dir = std::filesystem::temp_directory_path() / "keelson_nav_test";
  write_binary(log, dir / "nav.knav");
  write_csv(log, dir / "nav.csv");
  std::ifstream in(dir / "nav.knav", std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  EXPECT_EQ(bytes.str(), bin);
  std::filesystem::remove_all(dir);
}

std::string config_error(const std::string& text) {
  try {
    parse_sensor_config(text, "sensors.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(SensorConfig, ParsesAFileAndNamesBadFields) {
  const SensorConfig c = parse_sensor_config(
      "origin: {latitude_deg: 59.3, longitude_deg: 18.1}\nseed: 42\nsensors:\n"
      "  - kind: ins\n    lever_arm: [1.2, 0, 0.3]\n    errors:\n"
      "      - {scale_factor: 1e-4, noise_std: 1e-5}\n"
      "  - kind: depth_gauge\n    name: depth\n    errors: [{bias: 0.05}]\n");
  EXPECT_NEAR(c.origin.latitude, deg(59.3), 1e-15);
  EXPECT_EQ(c.seed, 42u);
  ASSERT_EQ(c.sensors.size(), 2u);
  EXPECT_EQ(c.sensors[0].lever_arm, Eigen::Vector3d(1.2, 0, 0.3));
  EXPECT_DOUBLE_EQ(c.sensors[0].errors[0].scale_factor, 1e-4);
  EXPECT_EQ(sensor_channel_names(c.sensors[1]), std::vector<std::string>{"depth_depth"});
  EXPECT_DOUBLE_EQ(c.sensors[1].errors[0].bias, 0.05);

  const std::string origin = "origin: {latitude_deg: 10, longitude_deg: 0}\n";
  EXPECT_EQ(config_error(origin + "sensors:\n  - kind: gps\n"),
            "sensors.yaml:3: sensors[0].kind: unknown sensor kind 'gps'; use ins, "
            "dvl_bottom, dvl_water, em_log or depth_gauge");
  EXPECT_EQ(config_error(origin + "sensors:\n  - kind: dvl_water\n    errors: [{}, {}]\n"),
            "sensors.yaml:4: sensors[0].errors: has 2 entries; give one for all 3 "
            "channels or one per channel");
  EXPECT_EQ(config_error(origin + "sensors:\n  - kind: em_log\n    lever_arm: [1, 2]\n"),
            "sensors.yaml:4: sensors[0].lever_arm: must be [x, y, z] in body axes [m]");
  EXPECT_EQ(config_error("origin: {latitude_deg: 90, longitude_deg: 0}\nsensors: []\n"),
            "sensors.yaml:1: origin.latitude_deg: must lie strictly between -90 and 90");
  EXPECT_EQ(config_error("origin: {latitude_deg: 9, longitude_deg: 0}\n"),
            "sensors.yaml:1: sensors: missing; list the sensors, e.g. - kind: ins");
}

// The built-in suite is the sensor set of Yoon et al. 2018 with an error entry for every INS
// channel.
TEST(SensorConfig, BuiltInSuiteLoadsByName) {
  EXPECT_EQ(builtin_sensor_config_names(), std::vector<std::string>{kDefaultSensorSuite});
  const SensorConfig c = load_sensor_config(kDefaultSensorSuite);
  ASSERT_EQ(c.sensors.size(), 4u);
  EXPECT_EQ(c.sensors[0].kind, SensorKind::ins);
  EXPECT_EQ(c.sensors[0].errors.size(), 15u);
  EXPECT_EQ(c.sensors[1].kind, SensorKind::dvl_water);
  EXPECT_EQ(c.sensors[2].kind, SensorKind::em_log);
  EXPECT_EQ(c.sensors[3].kind, SensorKind::depth_gauge);
  EXPECT_NEAR(c.origin.latitude, deg(35.0), 1e-15);
  EXPECT_NE(builtin_sensor_config_text(kDefaultSensorSuite).find("kind: em_log"),
            std::string::npos);
  EXPECT_THROW(load_sensor_config("nosuch"), InputError);
}

}  // namespace
}  // namespace keelson::modeling::navigation
