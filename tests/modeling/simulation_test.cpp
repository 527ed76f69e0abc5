// Integrators and simulation: convergence orders, tolerances, parameterisation independence,
// energy dissipation, currents, and the manoeuvres.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "keelson/modeling/manoeuvres.hpp"
#include "keelson/modeling/model_impl.hpp"
#include "support/derivative_oracles.hpp"

namespace keelson::modeling {
namespace {

Eigen::VectorXd remus_cruise_state(const Model& m) {
  return m.state_vector(
      {{"u", 1.5}, {"v", 0.1}, {"w", -0.05}, {"p", 0.2}, {"q", 0.05}, {"r", 0.1}});
}

InputLaw constant(const Eigen::VectorXd& u) {
  return [u](double, const Eigen::VectorXd&) { return u; };
}

Eigen::VectorXd run(const Model& m, double dt, Integrator integ, double t_final = 10.0) {
  SimulationOptions o;
  o.t_final = t_final;
  o.dt = dt;
  o.integrator = integ;
  o.adaptive.relative_tolerance = 1e-12;
  o.adaptive.absolute_tolerance = 1e-14;
  const Eigen::VectorXd u = m.input_vector({{"n", 1500}, {"delta_r", 0.1}, {"delta_s", -0.05}});
  return simulate(m, remus_cruise_state(m), constant(u), o).x.back();
}

TEST(Integrators, Rk4ConvergesAtFourthOrder) {
  const Model m = load_model("remus100");
  const Eigen::VectorXd ref = run(m, 0.1, Integrator::kDormandPrince);
  const double e1 = (run(m, 0.2, Integrator::kRk4) - ref).norm();
  const double e2 = (run(m, 0.1, Integrator::kRk4) - ref).norm();
  const double order = std::log2(e1 / e2);
  EXPECT_NEAR(order, 4.0, 0.3) << e1 << " " << e2;
}

TEST(Integrators, DormandPrinceMeetsItsToleranceOnAClosedForm) {
  // Damped oscillator x'' + 2 zeta w x' + w^2 x = 0, exact solution known.
  const double w = 3.0, zeta = 0.1, wd = w * std::sqrt(1 - zeta * zeta);
  const OdeFunction f = [&](double, const Eigen::VectorXd& x, Eigen::VectorXd& xd) {
    xd[0] = x[1];
    xd[1] = -2 * zeta * w * x[1] - w * w * x[0];
  };
  for (double rtol : {1e-6, 1e-9, 1e-12}) {
    AdaptiveOptions opt;
    opt.relative_tolerance = rtol;
    opt.absolute_tolerance = rtol * 1e-2;
    DormandPrince54 dp(opt);
    const double T = 5.0;
    const Eigen::VectorXd x = dp.integrate(f, 0.0, Eigen::Vector2d(1.0, 0.0), T);
    const double exact =
        std::exp(-zeta * w * T) * (std::cos(wd * T) + zeta * w / wd * std::sin(wd * T));
    EXPECT_LT(std::fabs(x[0] - exact), 100 * rtol) << rtol;
    EXPECT_GT(dp.stats().accepted, 0);
  }
}

TEST(Simulation, QuaternionAndEulerKinematicsGiveTheSameMotion) {
  const Model euler = load_model("remus100");
  Vehicle v = load_vehicle("remus100");
  v.kinematics = Kinematics::kQuaternion;
  const Model quat(v);
  SimulationOptions o;
  o.t_final = 20.0;
  o.dt = 0.01;
  const Eigen::VectorXd u = euler.input_vector({{"n", 1500}, {"delta_r", 0.15}, {"delta_s", 0.1}});
  std::map<std::string, double> s0 = {
      {"u", 1.5}, {"p", 0.3}, {"phi", 0.2}, {"theta", 0.1}, {"psi", 1.0}};
  const Trajectory a = simulate(euler, euler.state_vector(s0), constant(u), o);
  const Trajectory b = simulate(quat, quat.state_vector(s0), constant(u), o);
  for (const char* n : {"u", "v", "w", "p", "q", "r", "x", "y", "z"})
    EXPECT_NEAR(a.column(n).back(), b.column(n).back(), 1e-7) << n;
  Eigen::Vector4d q;
  for (int i = 0; i < 4; ++i) q[i] = b.x.back()[quat.state_index("e0") + i];
  const Eigen::Vector3d eul = euler_from_quaternion(q);
  EXPECT_NEAR(eul[0], a.column("phi").back(), 1e-7);
  EXPECT_NEAR(eul[1], a.column("theta").back(), 1e-7);
  EXPECT_NEAR(std::remainder(eul[2] - a.column("psi").back(), 2 * M_PI), 0.0, 1e-7);
  EXPECT_NEAR(q.norm(), 1.0, 1e-9);
}

// A passive vehicle: Fossen C_A (energy-neutral), pure damping terms, restoring with zG > 0.
const char* kPassive = R"yaml(name: passive
mass: {m: 50, inertia: {Ixx: 2, Iyy: 8, Izz: 8}, r_G: [0, 0, 0.05]}
added_mass:
  coriolis: computed
  derivatives: {Xudot: -2, Yvdot: -40, Zwdot: -40, Kpdot: -0.2, Mqdot: -6, Nrdot: -6, Yrdot: 1, Nvdot: 1}
hydrodynamics:
  coefficients:
    Xu: {value: -5, term: "u"}
    Xuu: {value: -4, term: "u*abs(u)"}
    Yv: {value: -30, term: "v"}
    Zw: {value: -30, term: "w"}
    Kp: {value: -1, term: "p"}
    Mq: {value: -10, term: "q"}
    Nr: {value: -10, term: "r"}
    Mqq: {value: -20, term: "q*abs(q)"}
)yaml";

// Streaming (on_sample, keep_samples = false) writes the same CSV, byte for byte, as the kept
// trajectory, and keeps only the last sample in memory.
TEST(Simulation, StreamedRunEqualsTheKeptTrajectory) {
  const Model m = load_model("remus100");
  SimulationOptions o;
  o.t_final = 5.0;
  o.dt = 0.01;
  const Eigen::VectorXd u = m.input_vector({{"n", 1500}, {"delta_r", 0.1}});
  const Eigen::VectorXd x0 = m.state_vector({{"u", 1.5}});
  const Trajectory kept = simulate(m, x0, constant(u), o);
  std::ostringstream streamed;
  kept.write_csv_header(streamed);
  o.keep_samples = false;
  o.on_sample = [&](double t, const Eigen::VectorXd& x, const Eigen::VectorXd& uk) {
    Trajectory::write_csv_row(streamed, t, x, uk);
  };
  const Trajectory last = simulate(m, x0, constant(u), o);
  EXPECT_EQ(streamed.str(), kept.to_csv());
  ASSERT_EQ(last.size(), 1u);
  EXPECT_EQ(last.t[0], kept.t.back());
  EXPECT_EQ(last.x[0], kept.x.back());
}

// A REMUS 100 run (600 s, RK4, dt = 0.01 s, constant fins and propeller, a sway, roll and pitch
// excursion) against the trajectory the implementation before issue 25's speed-up produced:
// every state bit for bit at every 1000th sample (t = 0, 10, ..., 600 s). The reference is
// tests/modeling/reference/remus100_600s_rk4.csv, made at 56dcb26 with `keelson simulate remus100
// --state u=1.54,v=0.05,p=0.01 --input n=1500,delta_r=0.1,delta_s=0.03 --t-final 600 --dt 0.01
// --out full.csv` and `awk 'NR==1 || (NR-2)%1000==0' full.csv`; it is read back with strtod
// (shortest round-trip numbers), so a changed last bit anywhere in the model, the evaluator or
// the integrator fails here.
TEST(Simulation, Remus600sRunEqualsTheReferenceOfThePreviousImplementationBitForBit) {
  std::ifstream in(std::string(KEELSON_SOURCE_DIR) +
                   "/tests/modeling/reference/remus100_600s_rk4.csv");
  ASSERT_TRUE(in) << "reference trajectory missing";
  std::vector<std::vector<double>> reference;
  std::string line;
  std::getline(in, line);
  ASSERT_EQ(line, "t,u,v,w,p,q,r,x,y,z,phi,theta,psi,cmd_delta_s,cmd_delta_r,cmd_n");
  while (std::getline(in, line)) {
    reference.emplace_back();
    std::stringstream cells(line);
    for (std::string c; std::getline(cells, c, ',');)
      reference.back().push_back(std::strtod(c.c_str(), nullptr));
  }
  ASSERT_EQ(reference.size(), 61u);
  const Model m = load_model("remus100");
  SimulationOptions o;
  o.t_final = 600.0;
  o.dt = 0.01;
  const Eigen::VectorXd u = m.input_vector({{"n", 1500}, {"delta_r", 0.1}, {"delta_s", 0.03}});
  const Trajectory tr =
      simulate(m, m.state_vector({{"u", 1.54}, {"v", 0.05}, {"p", 0.01}}), constant(u), o);
  ASSERT_EQ(tr.size(), 60001u);
  const auto bits = [](double v) {
    std::uint64_t b = 0;
    std::memcpy(&b, &v, sizeof b);
    return b;
  };
  for (size_t r = 0; r < reference.size(); ++r) {
    const size_t k = 1000 * r;
    ASSERT_EQ(reference[r].size(), 16u);
    EXPECT_EQ(bits(tr.t[k]), bits(reference[r][0])) << "t at sample " << k;
    for (int i = 0; i < 12; ++i)
      EXPECT_EQ(bits(tr.x[k][i]), bits(reference[r][1 + static_cast<size_t>(i)]))
          << m.state_names()[static_cast<size_t>(i)] << " at t = " << tr.t[k];
  }
}

TEST(Simulation, EnergyDecaysWithoutThrustForAPassiveVehicle) {
  const Model m(parse_vehicle(kPassive, "passive"));
  const Vehicle& v = m.vehicle();
  SimulationOptions o;
  o.t_final = 30.0;
  o.dt = 0.01;
  const Trajectory tr = simulate(
      m,
      m.state_vector({{"u", 2.0}, {"v", 0.5}, {"p", 0.5}, {"q", 0.4}, {"r", -0.3}, {"phi", 0.3}}),
      constant(Eigen::VectorXd::Zero(0)), o);
  double previous = INFINITY;
  for (size_t k = 0; k < tr.size(); k += 10) {
    Vector6d nu;
    for (int d = 0; d < 6; ++d) nu[d] = tr.x[k][m.velocity_index(d)];
    const double phi = tr.x[k][m.state_index("phi")], theta = tr.x[k][m.state_index("theta")];
    // Potential of weight and buoyancy about CO (W = B): W zG (1 - cos phi cos theta) - W xG
    // sin(theta)...
    const Eigen::Matrix3d R = rotation_from_euler<double>(phi, theta, 0.0);
    const double potential = v.W * (R * v.r_G)[2] * -1.0;  // -W z_G^n of the CG height
    const double energy = 0.5 * nu.dot(m.mass_matrix() * nu) + potential;
    EXPECT_LE(energy, previous + 1e-9) << "t = " << tr.t[k];
    previous = energy;
  }
}

TEST(Simulation, BodyDriftingWithTheCurrentFeelsNoHydrodynamicForce) {
  const Model m(parse_vehicle(kPassive, "passive"));
  Environment env;
  env.current_n = Eigen::Vector3d(0.5, -0.3, 0.0);
  // Heading 30 deg: the current in body axes is R' v_c.
  const double psi = M_PI / 6;
  const Eigen::Vector3d vb = rotation_from_euler<double>(0, 0, psi).transpose() * env.current_n;
  const Eigen::VectorXd x = m.state_vector({{"u", vb[0]}, {"v", vb[1]}, {"psi", psi}});
  const Eigen::VectorXd xdot = m.derivative(x, Eigen::VectorXd::Zero(0), env);
  for (int d = 0; d < 6; ++d) EXPECT_NEAR(xdot[m.velocity_index(d)], 0.0, 1e-12) << d;
  EXPECT_NEAR(xdot[m.state_index("x")], 0.5, 1e-12);
  EXPECT_NEAR(xdot[m.state_index("y")], -0.3, 1e-12);
  // Released at rest, the vehicle is carried to the current's velocity.
  SimulationOptions o;
  o.t_final = 60;
  o.dt = 0.02;
  o.environment = [env](double, const Eigen::VectorXd&) { return env; };
  const Trajectory tr =
      simulate(m, m.state_vector({{"psi", psi}}), constant(Eigen::VectorXd::Zero(0)), o);
  const Eigen::VectorXd last = m.derivative(tr.x.back(), Eigen::VectorXd::Zero(0), env);
  EXPECT_NEAR(last[m.state_index("x")], 0.5, 1e-3);
  EXPECT_NEAR(last[m.state_index("y")], -0.3, 1e-3);
}

TEST(Model, JetComplexStepAndCentralDifferencesAgreeOnRemus) {
  const Model m = load_model("remus100");
  const int n = m.num_states(), nu = m.num_inputs();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(-1, 1);
  using Jet = ceres::Jet<double, 15>;
  ASSERT_EQ(n + nu, 15);
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd x = m.state_vector({{"u", 1.5 + 0.3 * U(rng)},
                                        {"v", 0.2 * U(rng)},
                                        {"w", 0.2 * U(rng)},
                                        {"p", 0.3 * U(rng)},
                                        {"q", 0.2 * U(rng)},
                                        {"r", 0.2 * U(rng)},
                                        {"phi", 0.3 * U(rng)},
                                        {"theta", 0.3 * U(rng)},
                                        {"psi", U(rng)}});
    Eigen::VectorXd u = m.input_vector(
        {{"delta_s", 0.1 * U(rng)}, {"delta_r", 0.1 * U(rng)}, {"n", 1500 + 300 * U(rng)}});
    std::vector<Jet> xj(n), uj(nu), fj(n);
    for (int i = 0; i < n; ++i) xj[i] = Jet(x[i], i);
    for (int j = 0; j < nu; ++j) uj[j] = Jet(u[j], n + j);
    m.derivative<Jet>(xj.data(), uj.data(), fj.data());
    const Eigen::MatrixXd cs = testing::complex_step_jacobian(m, x, u, {}, 1e-20);
    const Eigen::MatrixXd fd = testing::central_difference_jacobian(m, x, u);
    for (int k = 0; k < n + nu; ++k)
      for (int i = 0; i < n; ++i) {
        const double ad = fj[i].v[k];
        EXPECT_NEAR(ad, cs(i, k), 1e-12 * (1 + std::fabs(cs(i, k)))) << "d f" << i << " / d v" << k;
        EXPECT_NEAR(ad, fd(i, k), 1e-6 * (1 + std::fabs(fd(i, k)))) << "d f" << i << " / d v" << k;
      }
  }
}

TEST(Model, EulerSingularityIsReported) {
  const Model m = load_model("remus100");
  const Eigen::VectorXd x = m.state_vector({{"theta", M_PI / 2}});
  EXPECT_THROW(m.derivative(x, Eigen::VectorXd::Zero(3)), NumericalError);
  // A simulation whose step jumps over the singularity (here: starting at 89 deg and pitching
  // up fast) is stopped with the time, not integrated on as if the angles were still zyx.
  SimulationOptions o;
  o.t_final = 10.0;
  o.dt = 0.05;
  const Eigen::VectorXd up = m.state_vector({{"theta", 89 * M_PI / 180}, {"q", 2.0}});
  try {
    simulate(m, up, constant(Eigen::VectorXd::Zero(3)), o);
    FAIL() << "no error";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("simulation passed theta = +-90 deg at t = 0.05 s"),
              std::string::npos)
        << e.what();
  }
}

ManoeuvreSetup remus_setup(const Model& m) {
  ManoeuvreSetup s;
  s.initial_state = m.state_vector({{"u", std::sqrt(9.25 / 3.9)}});
  s.base_inputs = m.input_vector({{"n", 1500}});
  s.dt = 0.02;
  return s;
}

TEST(Manoeuvres, RemusZigZagIsFiniteAndRepeatable) {
  const Model m = load_model("remus100");
  const double d20 = 20 * M_PI / 180, d10 = 10 * M_PI / 180;
  const ZigZagResult a = zigzag(m, remus_setup(m), d10, d20, 4);
  const ZigZagResult b = zigzag(m, remus_setup(m), d10, d20, 4);
  ASSERT_GE(a.overshoot_angles.size(), 3u);
  EXPECT_EQ(a.overshoot_angles, b.overshoot_angles);
  for (double o : a.overshoot_angles) {
    EXPECT_GT(o, 0.0);
    EXPECT_LT(o, d20);
  }
  EXPECT_GT(a.time_to_first_execute, 0.0);
  EXPECT_GT(a.period, a.time_to_first_execute);
}

TEST(Manoeuvres, RemusTurningCircleGeometryIsConsistent) {
  const Model m = load_model("remus100");
  const TurningCircleResult r = turning_circle(m, remus_setup(m), 10 * M_PI / 180, 300);
  ASSERT_TRUE(std::isfinite(r.tactical_diameter));
  EXPECT_GT(r.advance, 0.0);
  EXPECT_GT(r.transfer, 0.0);
  EXPECT_GT(r.tactical_diameter, r.transfer);
  // In the steady turn the trajectory is a circle of diameter 2 U / r: the tactical diameter
  // (which includes the transient) is of the same size.
  EXPECT_NEAR(r.tactical_diameter / r.steady_diameter, 1.0, 0.35);
  EXPECT_LT(r.steady_speed, std::sqrt(9.25 / 3.9));  // speed loss in the turn
}

TEST(Manoeuvres, SpiralIsSymmetricForASymmetricVehicle) {
  const Model m = load_model("remus100");
  const double d = 10 * M_PI / 180;
  const SpiralResult s = spiral(m, remus_setup(m), {d, -d}, 60);
  ASSERT_EQ(s.points.size(), 2u);
  EXPECT_NEAR(s.points[0].yaw_rate, -s.points[1].yaw_rate, 0.02 * std::fabs(s.points[0].yaw_rate));
}

// The series is the generator's sequence on the grid, whatever order it is read in.
// psi = 0.1 t^2 on uneven samples: central differences are exact for a quadratic at equal
// spacing and give 0.1 (t_a + t_b) in general; one-sided at the ends. The execute is the first
// sample at or above the threshold.
TEST(Manoeuvres, YawRateFromHeadingAndExecuteSampleOfAMeasuredTrack) {
  ManoeuvreTrack track;
  track.t = {0.0, 0.5, 1.0, 2.0, 2.5};
  for (double t : track.t) track.psi.push_back(0.1 * t * t);
  const std::vector<double> r = yaw_rate_from_heading(track);
  ASSERT_EQ(r.size(), 5u);
  EXPECT_NEAR(r[0], 0.1 * (0.0 + 0.5), 1e-15);
  EXPECT_NEAR(r[1], 0.1 * (0.0 + 1.0), 1e-15);
  EXPECT_NEAR(r[2], 0.1 * (0.5 + 2.0), 1e-15);
  EXPECT_NEAR(r[3], 0.1 * (1.0 + 2.5), 1e-15);
  EXPECT_NEAR(r[4], 0.1 * (2.0 + 2.5), 1e-15);
  const std::vector<double> rudder{0.0, 0.01, -0.03, 0.6};
  EXPECT_EQ(execute_sample(rudder, 0.02), std::optional<std::size_t>(2));
  EXPECT_EQ(execute_sample(rudder, 0.01), std::optional<std::size_t>(1));
  EXPECT_FALSE(execute_sample(rudder, 1.0).has_value());
}

TEST(WaveDisturbance, SeriesIsTheGeneratorSequenceInAnyReadingOrder) {
  const modeling::waves::PiersonMoskowitzFilter f;
  modeling::waves::WaveDisturbanceGenerator g(f, 0.1, 9);
  WaveDisturbanceSeries forwards(f, 0.1, 9), backwards(f, 0.1, 9);
  EXPECT_EQ(forwards.at(0.0).Z, f.b);  // the filter starts at rest: Z = b, M = d
  EXPECT_EQ(forwards.at(0.0).M, f.d);
  EXPECT_EQ(backwards.at(5.0).Z, forwards.at(5.0).Z);
  for (int k = 1; k <= 50; ++k) {
    const modeling::waves::WaveDisturbanceSample s = g.step();
    EXPECT_EQ(backwards.at(5.0 - 0.1 * (50 - k)).M, s.M) << k;
    EXPECT_EQ(forwards.at(0.1 * k + 0.01).Z, s.Z) << k;  // nearest grid point
  }
}

TEST(WaveDisturbance, EntersTauExternalInHeaveAndPitchOnly) {
  const Model m = load_model("remus100");
  const modeling::waves::PiersonMoskowitzFilter f;
  Environment base;
  base.current_n = Eigen::Vector3d(0.1, 0.0, 0.0);
  const EnvironmentLaw law = with_wave_disturbance(
      m, [base](double, const Eigen::VectorXd&) { return base; }, f, 0.1, 3);
  WaveDisturbanceSeries series(f, 0.1, 3);
  const Environment env = law(2.0, m.rest_state());
  EXPECT_EQ(env.current_n, base.current_n);
  EXPECT_EQ(env.tau_external[kHeave], series.at(2.0).Z);
  EXPECT_EQ(env.tau_external[kPitch], series.at(2.0).M);
  for (int dof : {kSurge, kSway, kRoll, kYaw}) EXPECT_EQ(env.tau_external[dof], 0.0);
  try {
    with_wave_disturbance(load_model("arun-lifeboat"), {}, f, 0.1, 3);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("arun-lifeboat does not model"), std::string::npos);
  }
}

// Superposition (Yoon et al. 2018): at rest the sensors' motion is the wave motion itself, with the
// body-axis displacement rotated to NED by the heading.
TEST(NavigationSamples, WaveMotionIsSuperposedOnTheManoeuvringMotion) {
  const Model m = load_model("remus100");
  SimulationOptions o;
  o.t_final = 1.0;
  o.dt = 0.5;
  const Eigen::VectorXd x0 = m.state_vector({{"z", 3.0}, {"psi", M_PI / 2}});
  const Trajectory tr = simulate(m, x0, constant(Eigen::VectorXd::Zero(m.num_inputs())), o);
  modeling::waves::WaveMotion w;
  w.eta << 0.1, 0.2, 0.3, 0.01, 0.02, 0.03;
  w.nu << 1, 2, 3, 4, 5, 6;
  w.nu_dot << -1, -2, -3, -4, -5, -6;
  const std::vector<modeling::navigation::LocalNedSample> calm = navigation_samples(m, tr, {});
  const std::vector<modeling::navigation::LocalNedSample> wavy =
      navigation_samples(m, tr, {}, std::vector<modeling::waves::WaveMotion>(tr.size(), w));
  ASSERT_EQ(wavy.size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR((calm[k].p_n - Eigen::Vector3d(0, 0, 3)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((calm[k].v_b_dot).norm(), 0.0, 1e-12);  // at rest: an equilibrium
    // Heading east: body x is east, body y is south.
    EXPECT_NEAR((wavy[k].p_n - calm[k].p_n - Eigen::Vector3d(-0.2, 0.1, 0.3)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((wavy[k].Theta - calm[k].Theta - w.eta.tail<3>()).norm(), 0.0, 1e-15);
    EXPECT_EQ(wavy[k].v_b - calm[k].v_b, w.nu.head<3>());
    EXPECT_EQ(wavy[k].omega_dot_b - calm[k].omega_dot_b, w.nu_dot.tail<3>());
  }
  EXPECT_THROW(navigation_samples(m, tr, {}, std::vector<modeling::waves::WaveMotion>(2, w)),
               InputError);
}

}  // namespace
}  // namespace keelson::modeling
