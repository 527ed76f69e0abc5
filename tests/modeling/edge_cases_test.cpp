// Numerical edge cases of the model (issue 11): the pitch singularity on the quaternion path, the
// fin effective angle and the primed terms as the speed goes to zero, hovering.
#include <cmath>
#include <vector>

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "keelson/modeling/model.hpp"
#include "keelson/modeling/model_impl.hpp"  // derivative<Jet> for any Jet size
#include "keelson/modeling/simulation.hpp"
#include "keelson/modeling/vehicle.hpp"

namespace keelson::modeling {
namespace {

// A pitch loop through theta = 90 deg: with no propeller, no rudder and only w, q excited, REMUS
// moves in its vertical plane (port/starboard symmetry), so the attitude is a rotation about y by
// theta(t) = theta_0 + int q dt. The quaternion path integrates through 90 deg to that oracle; the
// Euler path stops there with a message (EulerSingularityIsReported in simulation_test.cpp).
TEST(QuaternionPath, IntegratesAPitchLoopThroughNinetyDegrees) {
  Vehicle v = load_vehicle("remus100");
  v.kinematics = Kinematics::kQuaternion;
  const Model m(v);
  const double theta0 = 89.0 * M_PI / 180.0;
  const Eigen::VectorXd x0 = m.state_vector({{"u", 1.0}, {"theta", theta0}, {"q", 6.0}});
  SimulationOptions o;
  o.t_final = 1.0;
  o.dt = 0.001;
  const Eigen::VectorXd rest = Eigen::VectorXd::Zero(m.num_inputs());  // no thrust, fins at 0
  const Trajectory tr = simulate(
      m, x0, [&](double, const Eigen::VectorXd&) { return rest; }, o);
  const int e0 = m.state_index("e0");
  const std::vector<double> q = tr.column("q");
  double theta = theta0;  // trapezoidal integral of q
  for (size_t k = 0; k < tr.size(); ++k) {
    ASSERT_TRUE(tr.x[k].allFinite()) << "t = " << tr.t[k];
    if (k > 0) theta += 0.5 * (q[k] + q[k - 1]) * (tr.t[k] - tr.t[k - 1]);
    const Eigen::Vector4d e = tr.x[k].segment<4>(e0);
    EXPECT_NEAR(e.norm(), 1.0, 1e-8);  // RK4 drift, no renormalisation
    EXPECT_NEAR(e[1], 0.0, 1e-12);     // no roll and no yaw component
    EXPECT_NEAR(e[3], 0.0, 1e-12);
    // 1e-4 rad: the trapezoidal rule's O(dt^2) error on the fast-decaying q (8e-6 at q_0 = 2).
    EXPECT_NEAR(2.0 * std::atan2(e[2], e[0]), theta, 1e-4) << "t = " << tr.t[k];
  }
  EXPECT_GT(theta, 95.0 * M_PI / 180.0);  // well past the singularity
}

std::vector<Eigen::VectorXd> jet_jacobian_rows(const Model& m, const Eigen::VectorXd& x,
                                               const Eigen::VectorXd& u) {
  using Jet = ceres::Jet<double, 32>;
  const int n = m.num_states(), nu = m.num_inputs();
  EXPECT_LE(n + nu, 32);
  std::vector<Jet> xj(n), uj(nu), fj(n);
  for (int i = 0; i < n; ++i) xj[i] = Jet(x[i], i);
  for (int j = 0; j < nu; ++j) uj[j] = Jet(u[j], n + j);
  m.derivative<Jet>(xj.data(), uj.data(), fj.data());
  std::vector<Eigen::VectorXd> rows;
  for (const Jet& f : fj) rows.push_back(f.v.head(n + nu));
  return rows;
}

// The fin lift is evaluated as u^2 alpha_e = sign delta u^2 - u v_perp (vehicle.hpp, Fin) and
// primed terms hold their reference speed at 1 mm/s (model_impl.hpp): as u -> 0 from either side
// the derivative and its Jacobian stay finite, and the derivative is continuous at u = 0.
TEST(ZeroSpeed, DerivativeAndJacobianAreFiniteAndContinuousAsUGoesToZero) {
  for (const std::string& name : builtin_vehicle_names()) {
    const Model m = load_model(name);
    Eigen::VectorXd u = Eigen::VectorXd::Zero(m.num_inputs());  // fins deflected, no thrust
    for (const char* fin : {"delta_r", "delta_s"})
      if (m.input_index(fin) >= 0) u[m.input_index(fin)] = 0.2;
    auto state = [&](double speed) {
      Eigen::VectorXd x = m.rest_state();
      for (auto [s, value] :
           {std::pair{"u", speed}, {"v", 0.1}, {"w", 0.05}, {"q", 0.02}, {"r", 0.03}})
        if (m.state_index(s) >= 0) x[m.state_index(s)] = value;
      return x;
    };
    const Eigen::VectorXd f0 = m.derivative(state(0.0), u);
    ASSERT_TRUE(f0.allFinite()) << name;
    for (double speed : {1e-2, 1e-4, 1e-6, 1e-9, -1e-9, -1e-6}) {
      const Eigen::VectorXd f = m.derivative(state(speed), u);
      ASSERT_TRUE(f.allFinite()) << name << " u = " << speed;
      for (const Eigen::VectorXd& row : jet_jacobian_rows(m, state(speed), u))
        ASSERT_TRUE(row.allFinite()) << name << " u = " << speed;
      if (std::fabs(speed) <= 1e-6) {  // Lipschitz in u: the jump is of the order of u itself
        EXPECT_LT((f - f0).norm(), 1e3 * std::fabs(speed) * (1.0 + f0.norm()))
            << name << " u = " << speed;
      }
    }
  }
}

}  // namespace
}  // namespace keelson::modeling
