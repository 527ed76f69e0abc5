// Froude scaling (froude_scaling.hpp). Oracles: up and back down is the identity (1e-12) for every
// built-in vehicle; values of each dimension against factors computed by hand (python3, below);
// the scaled KVLCC2 (7 m model, lambda 45.7: L_pp 319.9 m, published 320 m) turns like the model,
// its metrics equal in ship lengths and its times x sqrt(lambda).
#include <cmath>
#include <functional>
#include <random>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "keelson/common/error.hpp"
#include "keelson/modeling/froude_scaling.hpp"
#include "keelson/modeling/manoeuvres.hpp"
#include "keelson/modeling/model.hpp"

namespace keelson::modeling {
namespace {

constexpr double kLambda = 45.7;

// Every number of two vehicle files equal to `tol` relative, every other scalar identical; the
// notes (which say how a file was scaled) and the name (NAME-scaled) apart.
void expect_same_numbers(const YAML::Node& a, const YAML::Node& b, const std::string& at,
                         double tol) {
  ASSERT_EQ(a.Type(), b.Type()) << at;
  if (a.IsScalar()) {
    double x = 0, y = 0;
    if (YAML::convert<double>::decode(a, x) && YAML::convert<double>::decode(b, y))
      EXPECT_NEAR(x, y, tol * std::max(1.0, std::fabs(x))) << at;
    else
      EXPECT_EQ(a.Scalar(), b.Scalar()) << at;
  } else if (a.IsSequence()) {
    ASSERT_EQ(a.size(), b.size()) << at;
    for (size_t i = 0; i < a.size(); ++i)
      expect_same_numbers(a[i], b[i], at + "[" + std::to_string(i) + "]", tol);
  } else if (a.IsMap()) {
    for (const auto& kv : a) {
      const std::string key = kv.first.Scalar();
      if (key == "notes" || key == "name") continue;
      ASSERT_TRUE(b[key]) << at << "." << key;
      expect_same_numbers(kv.second, b[key], at + "." + key, tol);
    }
  }
}

TEST(FroudeScaling, UpAndBackDownIsTheIdentityForEveryBuiltInVehicle) {
  for (const std::string& name : builtin_vehicle_names()) {
    const Vehicle v = load_vehicle(name);
    const Vehicle ship = froude_scale(v, {kLambda, 1025.0});
    const Vehicle back = froude_scale(ship, {1.0 / kLambda, v.rho});
    expect_same_numbers(YAML::Load(vehicle_to_yaml(v)), YAML::Load(vehicle_to_yaml(back)), name,
                        1e-12);
    EXPECT_EQ(back.notes.size(), v.notes.size() + 6) << name;  // the assumptions, twice
    EXPECT_EQ(ship.name, v.name + "-scaled");
    EXPECT_EQ(back.name, v.name + "-scaled");  // once
  }
}

// remus100 (dimensional, its sea water 1030 -> fresh 1000 kg/m^3): factors by hand, k = 45.7,
// r = 1000 / 1030: m 30.48 k^3 r, Izz 3.45 k^5 r, Xuu (N per (m/s)^2) k^2 r, Yuv k^2 r, Nrr (N m
// per (rad/s)^2) k^5 r, T_nn (N per rpm^2) k^4 r, n max 2500 / sqrt(k) rpm, a rate limit of
// 15.8 deg/s x pi / 180 / sqrt(k) rad/s (python3: 45.7**3*1000/1030*30.48, ...).
TEST(FroudeScaling, DimensionalValuesScaleByTheirDimension) {
  const Vehicle v = load_vehicle("remus100");
  const Vehicle s = froude_scale(v, {kLambda, 1000.0});
  EXPECT_DOUBLE_EQ(s.rho, 1000.0);
  EXPECT_NEAR(s.m, 2824400.8802330103, 1e-6);
  EXPECT_NEAR(s.inertia(2, 2), 667671549.5582201, 1e-4);
  const auto coefficient = [&](const std::string& n) { return *parameter_value(s, n); };
  EXPECT_NEAR(coefficient("Xuu"), -7907.874757281555, 1e-8);
  EXPECT_NEAR(coefficient("Yuv"), -57991.08155339807, 1e-7);
  EXPECT_NEAR(coefficient("Nrr"), -18191630625.644257, 1e-2);
  EXPECT_NEAR(s.propellers[0].T_nn, 17.409519715609495, 1e-11);
  EXPECT_NEAR(s.find_input("n")->max, 369.8127742047171, 1e-10);
  EXPECT_NEAR(s.r_G[2], v.r_G[2] * kLambda, 1e-15);
  // kvlcc2-mmg (primed hull): the ship data x lambda, A_R x lambda^2, primed values as they were.
  const Vehicle k = load_vehicle("kvlcc2-mmg");
  const Vehicle ks = froude_scale(k, {kLambda, 0.0});
  EXPECT_NEAR(ks.mmg->L, 319.9, 1e-12);  // published L_pp 320 m
  EXPECT_NEAR(ks.mmg->A_R, 0.0539 * kLambda * kLambda, 1e-12);
  EXPECT_EQ(ks.mmg->hull.N_r, k.mmg->hull.N_r);
  EXPECT_EQ(ks.mmg->kappa, k.mmg->kappa);
  EXPECT_NEAR(ks.find_input("delta")->actuator->rate_limit, 0.040792127323098136, 1e-15);
}

// The ship's RK4 step is the model's x sqrt(lambda): the scaled equations are the model's in
// scaled time, so the turn is similar to rounding, not only to the integrator's error.
TEST(FroudeScaling, TheScaledKvlcc2TurnsLikeTheModel) {
  const Model model = load_model("kvlcc2-mmg");
  const Model ship(froude_scale(model.vehicle(), {kLambda, 1025.0}));
  const double s = std::sqrt(kLambda);
  const auto turn = [](const Model& m, double u, double n, double dt, double t_final) {
    ManoeuvreSetup setup;
    setup.initial_state = m.state_vector({{"u", u}});
    setup.base_inputs = m.input_vector({{"n", n}});
    setup.rudder_input = "delta";
    setup.dt = dt;
    return turning_circle(m, setup, 35 * M_PI / 180, t_final);
  };
  const TurningCircleResult a = turn(model, 1.179, 11.85, 0.05, 400.0);
  const TurningCircleResult b = turn(ship, 1.179 * s, 11.85 / s, 0.05 * s, 400.0 * s);
  const double L = 7.0, Ls = 7.0 * kLambda;
  ASSERT_TRUE(std::isfinite(a.tactical_diameter));
  EXPECT_NEAR(b.advance / Ls, a.advance / L, 1e-9);
  EXPECT_NEAR(b.transfer / Ls, a.transfer / L, 1e-9);
  EXPECT_NEAR(b.tactical_diameter / Ls, a.tactical_diameter / L, 1e-9);
  EXPECT_NEAR(b.steady_diameter / Ls, a.steady_diameter / L, 1e-9);
  EXPECT_NEAR(b.time_to_90, a.time_to_90 * s, 1e-7);
  EXPECT_NEAR(b.time_to_180, a.time_to_180 * s, 1e-7);
  EXPECT_NEAR(b.steady_speed, a.steady_speed * s, 1e-9);
}

// The similarity law itself (rho_r = 1): at any state and input, the ship's derivative at the
// scaled point is the model's scaled by (its state's factor) / (the time factor). A field left
// unscaled, or scaled wrongly, breaks it: unlike the round trip, this has the physics as oracle.
void expect_similar(const Vehicle& v, double k) {
  const Model model(v), ship(froude_scale(v, {k, 0.0}));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const auto input_factor = [&](const std::string& name) {
    return froude_factor(find_unit(v.find_input(name)->unit)->quantity, k, 1.0);
  };
  Eigen::VectorXd sx(model.num_states()), su(model.num_inputs());
  for (int i = 0; i < model.num_states(); ++i) {
    const std::string& n = model.state_names()[i];
    sx[i] = std::string("uvw").find(n) != std::string::npos && n.size() == 1   ? std::sqrt(k)
            : std::string("pqr").find(n) != std::string::npos && n.size() == 1 ? 1.0 / std::sqrt(k)
            : n == "x" || n == "y" || n == "z"                                 ? k
            : v.find_input(n)                                                  ? input_factor(n)
                                                                               : 1.0;  // angles
  }
  for (int j = 0; j < model.num_inputs(); ++j) su[j] = input_factor(model.input_names()[j]);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd x(model.num_states()), u(model.num_inputs());
    for (int i = 0; i < x.size(); ++i) {
      const std::string& n = model.state_names()[i];
      const Input* in = v.find_input(n);
      x[i] = n == "u"   ? 1.0 + 0.5 * unit(rng)
             : in       ? 0.5 * (in->min + in->max) + 0.4 * (in->max - in->min) * unit(rng)
             : n == "z" ? 2.0 + unit(rng)
                        : 0.2 * unit(rng);
    }
    for (int j = 0; j < u.size(); ++j) {
      const Input& in = v.inputs[static_cast<size_t>(j)];
      u[j] = 0.5 * (in.min + in.max) + 0.4 * (in.max - in.min) * unit(rng);
    }
    const Eigen::VectorXd a = model.derivative(x, u),
                          b = ship.derivative(sx.cwiseProduct(x), su.cwiseProduct(u));
    for (int i = 0; i < x.size(); ++i) {
      const double expected = a[i] * sx[i] / std::sqrt(k);
      EXPECT_NEAR(b[i], expected, 1e-9 * std::fabs(expected) + 1e-12 * sx[i])
          << v.name << ": d" << model.state_names()[i] << "/dt at trial " << trial;
    }
  }
}

TEST(FroudeScaling, EveryBuiltInVehicleObeysTheSimilarityLaw) {
  int tested = 0;
  for (const std::string& name : builtin_vehicle_names()) {
    const Vehicle v = load_vehicle(name);
    if (!v.motors.empty()) continue;  // refused by name (RefusesWhatHasNoFroudeScaleByName)
    expect_similar(v, kLambda);
    expect_similar(v, 1.0 / 20.0);
    ++tested;
  }
  EXPECT_GE(tested, 4);
}

// A primed coefficient whose term reads an input: inputs enter primed terms raw, so a primed
// X'_nn n^2 (n in rpm, n^2 x 1/lambda) must scale by lambda for the ship's surge acceleration to
// stay similar.
TEST(FroudeScaling, APrimedTermOfAnInputObeysTheSimilarityLaw) {
  YAML::Node lifeboat = YAML::Load(builtin_vehicle_text("arun-lifeboat"));
  lifeboat["hydrodynamics"]["coefficients"]["Xnn"] = YAML::Load("{value: 1.0e-9, term: \"n*n\"}");
  const Vehicle v = parse_vehicle(YAML::Dump(lifeboat), "lifeboat-nn.yaml");
  expect_similar(v, kLambda);
  const Vehicle s = froude_scale(v, {kLambda, 0.0});
  EXPECT_NEAR(*parameter_value(s, "Xnn"), 1.0e-9 * kLambda, 1e-21);
}

void expect_refused(const std::function<void()>& f, const std::string& what) {
  try {
    f();
    ADD_FAILURE() << "accepted; expected: " << what;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(FroudeScaling, RefusesWhatHasNoFroudeScaleByName) {
  const Vehicle v = load_vehicle("remus100");
  expect_refused([&] { froude_scale(v, {-45.7, 0.0}); }, "length ratio must be a positive");
  expect_refused([&] { froude_scale(v, {45.7, -1.0}); }, "water density must be positive");
  expect_refused([&] { froude_factor(Quantity::kForce, 45.7, -1.0); },
                 "the density ratio must be a positive number (got -1)");
  expect_refused(
      [&] {
        froude_scale_columns(Eigen::MatrixXd::Ones(2, 1), {"Y"}, {&si_unit(Quantity::kForce)}, 45.7,
                             std::nan(""));
      },
      "the density ratio must be a positive number (got nan)");
  const std::string base =
      "name: box\nconstants: {rho: 1000, g: 9.81}\nmass: {m: 100, inertia: {Ixx: 10, Iyy: 50, "
      "Izz: 50}}\n";
  expect_refused(
      [&] {
        froude_scale(parse_vehicle(base + "hydrodynamics:\n  coefficients:\n    Yx: {value: 1, "
                                          "term: \"v + r\"}\n",
                                   "box.yaml"),
                     {45.7, 0.0});
      },
      "hydrodynamics.coefficients.Yx: the dimension of its term 'v + r' is unknown");
  expect_refused(
      [&] {
        froude_scale(parse_vehicle(base + "inputs:\n  u_a: {min: -48, max: 48, unit: V}\n"
                                          "motors:\n  - {name: m1, input: u_a, speed: n, current: "
                                          "i_a, La: 0.001, Ra: 0.5, KM: 0.2, Jm: 0.01}\n",
                                   "box.yaml"),
                     {45.7, 0.0});
      },
      "motors.m1: a DC motor's electrical constants have no Froude scale");
  expect_refused(
      [&] {
        froude_scale(parse_vehicle(base + "inputs:\n  e: {min: -48, max: 48, unit: V}\n"
                                          "hydrodynamics:\n  coefficients:\n    Ye: {value: 1, "
                                          "term: \"e*u\"}\n",
                                   "box.yaml"),
                     {45.7, 0.0});
      },
      "hydrodynamics.coefficients.Ye: its term reads 'e', an input without a Froude scale");
  expect_refused(
      [&] {
        froude_scale(
            parse_vehicle(base + "inputs:\n  e: {min: -48, max: 48, unit: V}\n", "box.yaml"),
            {45.7, 0.0});
      },
      "inputs.e: a voltage has no Froude scale");
}

}  // namespace
}  // namespace keelson::modeling
