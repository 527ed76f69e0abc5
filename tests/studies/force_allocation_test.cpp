// Force virtual inputs of a design study (docs/design-specs.md, "Force virtual inputs"): loops
// on the Otter USV's surge force X and yaw moment N, allocated to its two propellers.
// Oracles: the closed form X = T1 + T2, N = 0.395 (T1 - T2) of the vehicle file's geometry
// (port propeller n1 at y = -0.395 m) and T = T_nn n|n|; the model's own generalised force
// M nu_dot at the allocated shaft speeds (the demand met exactly within saturation); the closed
// form of the saturated QP and redistributed pseudo-inverse under a strong priority on N; central
// differences of the nonlinear chain tau -> allocation -> u -> model for the loops' plants.
// Cost: about 3 s (the Otter's trim, two short LQR/PID studies, the error specs).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>

#include "keelson/common/error.hpp"
#include "keelson/linearize/trim.hpp"
#include "keelson/modeling/model.hpp"
#include "keelson/studies/design_study.hpp"
#include "keelson/studies/force_allocation.hpp"
#include "keelson/verification/closed_loop.hpp"
#include "support/otter_turn_study.hpp"

namespace {

using keelson::studies::DesignStudy;
using keelson::studies::DesignStudyResult;
using keelson::studies::ForceAllocation;

constexpr double kTnn = 0.4374208670562803;  // otter.yaml, T_nn [N/rps^2]
constexpr double kArm = 0.395;               // otter.yaml, |y| of each propeller [m]

constexpr const char* kForces = R"(virtual_inputs:
  X: {force: X}
  N: {force: N}
allocation:
  method: qp
  actuators: [n1, n2]
  priorities: {X: 1, N: 10}
)";
constexpr const char* kLoops = R"(loops:
  - name: heading
    states: [v, r, psi, n1, n2]
    inputs: [N]
    track: psi
    lqr: {Q: [11, 25, 1000, 0.04, 0.04], R: [0.0025], integral: 100}
    pid: {structure: single, type: PID, max_peak_sensitivity: 2}
  - name: speed
    states: [u, n1, n2]
    inputs: [X]
    track: u
    lqr: {Q: [100, 0.04, 0.04], R: [0.0004], integral: 100}
)";

// Header lines 1-5; virtual_inputs: is line 6, allocation: line 9 (with kForces).
std::string spec_text(const std::string& forces = kForces, const std::string& loops = kLoops,
                      const std::string& vehicle = "otter") {
  return "vehicle: " + vehicle +
         "\noperating_point: {speed: 1.5}\nsample_time: 0.1\ndt: 0.02\ncontrollers: [lqr, pid]\n" +
         forces + loops + "scenarios: [turn.yaml]\nscenario_speed: operating_point\n" +
         "current: [0.2, 0.1, 0]\n";
}

class ForceInputs : public keelson::testing::OtterTurnStudy {
 protected:
  // The allocation of kForces (with `priorities`) at the Otter's trim in the current.
  ForceAllocation allocation(const keelson::modeling::Model& model,
                             const keelson::linearize::TrimResult& trim, const std::string& method,
                             const std::string& priorities, const std::string& more = "") const {
    const keelson::studies::SpecFile spec(
        write("alloc.yaml",
              "virtual_inputs: {X: {force: X}, N: {force: N}}\nallocation: {method: " + method +
                  ", actuators: [n1, n2], priorities: " + priorities + more + "}\n"));
    const auto fa = keelson::studies::read_force_allocation(spec, spec.root()["virtual_inputs"],
                                                            spec.root()["allocation"], model);
    return ForceAllocation(spec, fa, model, trim, 0.1);
  }
};

// A controller that returns a fixed command.
class Constant : public keelson::verification::SampledController {
 public:
  explicit Constant(Eigen::VectorXd v) : v_(std::move(v)) {}
  double sample_time() const override { return 0.1; }
  Eigen::VectorXd step(const Eigen::VectorXd&, const Eigen::VectorXd&) override { return v_; }

 private:
  Eigen::VectorXd v_;
};

keelson::linearize::TrimResult otter_trim(const keelson::modeling::Model& model) {
  keelson::linearize::OperatingPoint op;
  op.speed = 1.5;
  op.environment.current_n = Eigen::Vector3d(0.2, 0.1, 0.0);
  return keelson::linearize::trim(model, op);
}

// The model's X and N at the state x with the propellers' lagged speeds at u (their steady
// state): M nu_dot, every other force module held, so differences are the propellers' alone.
Eigen::Vector2d model_X_N(const keelson::modeling::Model& model, const Eigen::VectorXd& x,
                          const Eigen::VectorXd& u, const keelson::modeling::Environment& env) {
  Eigen::VectorXd xs = x;
  for (const char* n : {"n1", "n2"}) xs[model.state_index(n)] = u[model.input_index(n)];
  const Eigen::VectorXd xdot = model.derivative(xs, u, env);
  keelson::modeling::Vector6d nu_dot;
  for (int d = 0; d < 6; ++d) nu_dot[d] = xdot[model.velocity_index(d)];
  const keelson::modeling::Vector6d tau = model.mass_matrix() * nu_dot;
  return {tau[0], tau[5]};
}

TEST_F(ForceInputs, OtterAllocationIsTheClosedFormAndMeetsTheDemandWithinSaturation) {
  const keelson::modeling::Model model = keelson::modeling::load_model("otter");
  const auto trim = otter_trim(model);
  ForceAllocation qp = allocation(model, trim, "qp", "{X: 1, N: 10}");
  // Effectiveness per newton of thrust: the model's sign, N = -y T, port (y < 0) turns to +N.
  Eigen::Matrix2d B;
  B << 1, 1, kArm, -kArm;
  EXPECT_LT((qp.effectiveness() - B).cwiseAbs().maxCoeff(), 1e-12) << qp.effectiveness();
  // d n / d tau = diag(1 / (2 T_nn n*)) B^-1 at the trim's shaft speeds n* > 0.
  const Eigen::Vector2d n_trim = trim.u;
  ASSERT_GT(n_trim.minCoeff(), 5.0);
  Eigen::Matrix2d map = B.inverse();
  for (int i = 0; i < 2; ++i) map.row(i) /= 2 * kTnn * n_trim[i];
  EXPECT_LT((qp.linear_map() - map).cwiseAbs().maxCoeff(), 1e-12 * map.cwiseAbs().maxCoeff());
  // Within the limits the allocated n give the model's X, N of the trim plus the demand exactly
  // (the thrust is inverted exactly), by either method.
  ForceAllocation pinv = allocation(model, trim, "pseudo_inverse", "{X: 1, N: 10}");
  const Eigen::Vector2d tau_trim = model_X_N(model, trim.x, trim.u, trim.point.environment);
  for (const Eigen::Vector2d& dtau : {Eigen::Vector2d(30, -10), Eigen::Vector2d(-150, 12)})
    for (ForceAllocation* a : {&qp, &pinv}) {
      bool attained = false;
      const Eigen::VectorXd u = a->allocate(dtau, trim.u, attained);
      EXPECT_TRUE(attained) << dtau.transpose();
      const Eigen::Vector2d got = model_X_N(model, trim.x, u, trim.point.environment) - tau_trim;
      // To the QP's preference bias, eps = 1e-10 relative.
      EXPECT_LT((got - dtau).cwiseAbs().maxCoeff(), 1e-9 * dtau.cwiseAbs().maxCoeff())
          << got.transpose() << " for " << dtau.transpose();
    }
}

TEST_F(ForceInputs, BeyondSaturationThePriorityKeepsTheYawMoment) {
  const keelson::modeling::Model model = keelson::modeling::load_model("otter");
  const auto trim = otter_trim(model);
  const double n_max = model.input_upper()[0], T_max = kTnn * n_max * n_max;
  const Eigen::Vector2d T_trim(kTnn * trim.u[0] * trim.u[0], kTnn * trim.u[1] * trim.u[1]);
  const double N_trim = kArm * (T_trim[0] - T_trim[1]);
  // X* + 100 N with N* + 20 N m drives T1 past T_max (T2 stays inside): with N a million times
  // more important, both allocators keep N and give up X: T1 = T_max, T2 = T_max - N / 0.395
  // (the pseudo-inverse clips T1 and re-solves T2 under the priorities).
  const Eigen::Vector2d dtau(100.0, 20.0);
  const double T2 = T_max - (N_trim + 20.0) / kArm;
  for (const char* method : {"qp", "pseudo_inverse"}) {
    ForceAllocation a = allocation(model, trim, method, "{X: 1, N: 1e6}");
    bool attained = true;
    const Eigen::VectorXd u = a.allocate(dtau, trim.u, attained);
    EXPECT_FALSE(attained) << method;
    EXPECT_NEAR(u[0], n_max, 1e-9) << method;
    EXPECT_NEAR(u[1], std::sqrt(T2 / kTnn), 1e-4) << method;
  }
  // Closed around the model with that demand held, every controller sample is counted.
  ForceAllocation a = allocation(model, trim, "qp", "{X: 1, N: 1e6}");
  keelson::verification::ClosedLoopSetup s;
  s.model = &model;
  s.x_trim = trim.x;
  s.u_trim = trim.u;
  s.commanded = {"X", "N"};
  s.allocation = a.linear_map();
  s.allocator = [&a](const Eigen::VectorXd& v, const Eigen::VectorXd& u_prev, bool& attained) {
    return a.allocate(v, u_prev, attained);
  };
  s.t_final = 0.5;
  s.dt = 0.02;
  Constant hold(dtau);
  const auto run = keelson::verification::run_closed_loop(s, hold);
  EXPECT_EQ(run.unattainable_samples, static_cast<int>(run.sample_times.size()));
  EXPECT_EQ(run.commands.front()[0], model.input_upper()[0]);
  // n1 held at its limit by the allocator is saturated throughout; n2, inside its limits, never.
  ASSERT_EQ(run.inputs.size(), 2u);
  EXPECT_DOUBLE_EQ(run.inputs[0].saturation_time,
                   run.sample_times.back() - run.sample_times.front());
  EXPECT_EQ(run.inputs[1].saturation_time, 0.0);
}

// Rate limits of 50 N/s on each propeller's thrust at Ts = 0.1 s: a held surge demand of 30 N
// (15 N per propeller) is reached in three samples of 5 N, the first two unattained, and the
// commanded speeds are the exact inverses n = sqrt(T / T_nn) of the limited thrusts.
TEST_F(ForceInputs, RateLimitsStepTheThrustsAndCountTheSamplesThatFallShort) {
  const keelson::modeling::Model model = keelson::modeling::load_model("otter");
  const auto trim = otter_trim(model);
  ForceAllocation a =
      allocation(model, trim, "qp", "{X: 1, N: 1}", ", rate_limits: {n1: 50, n2: 50}");
  keelson::verification::ClosedLoopSetup s;
  s.model = &model;
  s.x_trim = trim.x;
  s.u_trim = trim.u;
  s.commanded = {"X", "N"};
  s.allocation = a.linear_map();
  s.allocator = [&a](const Eigen::VectorXd& v, const Eigen::VectorXd& u_prev, bool& attained) {
    return a.allocate(v, u_prev, attained);
  };
  s.t_final = 0.5;
  s.dt = 0.02;
  Constant hold(Eigen::Vector2d(30.0, 0.0));
  const auto run = keelson::verification::run_closed_loop(s, hold);
  EXPECT_EQ(run.unattainable_samples, 2);
  for (int k = 0; k < 4; ++k)
    for (Eigen::Index i = 0; i < 2; ++i) {
      const double T = kTnn * trim.u[i] * trim.u[i] + std::min(5.0 * (k + 1), 15.0);
      EXPECT_NEAR(run.commands[static_cast<size_t>(k)][i], std::sqrt(T / kTnn), 1e-9)
          << k << " " << i;
    }
}

TEST_F(ForceInputs, LoopPlantsAreTheChainByDifferencesAndTheLoopsTrackInTheCurrent) {
  const DesignStudyResult r = DesignStudy(write("spec.yaml", spec_text())).run();
  const keelson::modeling::Model model = keelson::modeling::load_model("otter");
  ForceAllocation a = allocation(model, r.trim, "qp", "{X: 1, N: 10}");
  ASSERT_EQ(r.loops.size(), 2u);
  for (const auto& loop : r.loops) {
    const Eigen::Index f = loop.name == "heading" ? 1 : 0;  // N or X
    // Central differences of x_dot(x*, u(tau* + h e_f)) through the nonlinear allocation.
    const double h = loop.name == "heading" ? 1e-3 : 3e-3;
    bool attained = false;
    const auto xdot = [&](double s) {
      Eigen::Vector2d dtau = Eigen::Vector2d::Zero();
      dtau[f] = s;
      return model.derivative(r.trim.x, a.allocate(dtau, r.trim.u, attained),
                              r.trim.point.environment);
    };
    const Eigen::VectorXd d = (xdot(h) - xdot(-h)) / (2 * h);
    EXPECT_TRUE(attained);
    for (size_t i = 0; i < loop.plant.states.size(); ++i) {
      const double want = d[model.state_index(loop.plant.states[i])];
      EXPECT_NEAR(loop.plant.B(static_cast<Eigen::Index>(i), 0), want,
                  1e-8 * std::max(1.0, std::fabs(want)))
          << loop.name << " B(" << loop.plant.states[i] << ")";
    }
  }
  // LQR and PID on X, N closed on the nonlinear model in the current: the heading step is
  // tracked, the speed held, the allocation met every demand.
  ASSERT_EQ(r.runs.size(), 2u);
  for (const auto& run : r.runs) {
    EXPECT_TRUE(run.divergence.empty()) << run.kind;
    EXPECT_LT(run.tracking[0].max_abs_error, 0.2) << run.kind;   // psi [rad], the 10 deg step
    EXPECT_LT(run.tracking[1].max_abs_error, 0.05) << run.kind;  // u [m/s]
    EXPECT_EQ(run.unattainable_samples, 0) << run.kind;
  }
  EXPECT_NE(r.table.find("| unattainable [samples] |"), std::string::npos) << r.table;
  // Exported: each loop's header and the allocation header (tests/studies/force_export_test.cpp).
  EXPECT_EQ(r.files.count("code/allocation.hpp"), 1u) << r.table;
  EXPECT_EQ(r.files.count("code/lqr-heading/keelson_lqr_heading.hpp"), 1u) << r.table;
}

// The Arun lifeboat's propellers have K_T tables (arun-lifeboat.yaml): the speed loop on X
// exports its header (it returns dtau only), the allocation header is listed as not exported
// with its reason, and the controller file carries kt_table with null coefficients, not zeros
// that a reader could take for a bilinear law.
TEST_F(ForceInputs, KtTablePropellersExportTheLoopsAndListTheAllocationAsNotExported) {
  write("hold.yaml", R"(name: hold
vehicle: arun-lifeboat
speed: 5
duration: 5
initial: {depth: 0, heading_deg: 0}
)");
  const std::string spec = R"(vehicle: arun-lifeboat
operating_point: {speed: 5}
sample_time: 0.1
dt: 0.02
controllers: [lqr]
virtual_inputs:
  X: {force: X}
allocation: {method: qp, actuators: [n]}
loops:
  - {name: speed, states: [u], inputs: [X], track: u, lqr: {Q: [25], R: [1e-4], integral: 10}}
scenarios: [hold.yaml]
scenario_speed: operating_point
)";
  const DesignStudyResult r = DesignStudy(write("spec.yaml", spec)).run();
  EXPECT_EQ(r.files.count("code/lqr-speed/keelson_lqr_speed.hpp"), 1u) << r.table;
  EXPECT_EQ(r.files.count("code/allocation.hpp"), 0u);
  // The loop header's comment says what the allocation does with this vehicle's actuators.
  const std::string& loop = r.files.at("code/lqr-speed/keelson_lqr_speed.hpp");
  EXPECT_NE(loop.find("K_T-table propellers: the allocation header is not generated."),
            std::string::npos);
  EXPECT_EQ(loop.find("thrust is inverted"), std::string::npos);
  ASSERT_TRUE(r.summary.contains("allocation")) << r.summary.dump(2);
  const std::string why = r.summary["allocation"]["not_exported"].get<std::string>();
  EXPECT_NE(why.find("K_T-table propeller"), std::string::npos) << why;
  EXPECT_NE(r.table.find("- allocation, the virtual commands"), std::string::npos) << r.table;
  const auto controller = nlohmann::json::parse(r.files.at("controllers/lqr-speed.json"));
  const auto& thrust = controller["operating_point"]["allocation"]["actuators"][0]["thrust"];
  EXPECT_EQ(thrust["model"], "kt_table");
  for (const char* key : {"T_nn", "T_nn_astern", "T_nVa"})
    EXPECT_TRUE(thrust[key].is_null()) << key << ": " << thrust.dump();
  EXPECT_GT(thrust["advance_speed"].get<double>(), 0.0);
}

TEST_F(ForceInputs, BadForceInputsAreNamedByFileLineAndField) {
  const auto forces = [](const std::string& virtuals, const std::string& alloc) {
    return "virtual_inputs:\n" + virtuals + "allocation:\n" + alloc;
  };
  const std::string two = "  X: {force: X}\n  N: {force: N}\n";
  const std::string alloc = "  method: qp\n  actuators: [n1, n2]\n";
  expect_error(spec_text(forces("  X: {force: Q}\n", alloc)),
               "7: virtual_inputs.X.force: 'Q' is not a generalised force");
  expect_error(spec_text(forces("  Z: {force: Z}\n", alloc), kLoops, "arun-lifeboat"),
               "7: virtual_inputs.Z.force: the vehicle does not model heave");
  expect_error(spec_text(forces("  X: {force: X}\n  X2: {force: X}\n", alloc)),
               "8: virtual_inputs.X2.force: the force X is already the virtual input 'X'");
  expect_error(spec_text(forces("  X: {force: X}\n  n_diff: {n1: 0.5, n2: -0.5}\n", alloc)),
               "8: virtual_inputs.n_diff: a force virtual input is written {force: X}");
  expect_error(spec_text(forces("  n1: {force: X}\n", alloc)),
               "7: virtual_inputs.n1: 'n1' is already an input of the vehicle");
  expect_error(spec_text("virtual_inputs:\n" + two),
               "7: allocation: missing: force virtual inputs need an allocation: block");
  expect_error(spec_text("virtual_inputs:\n  n_diff: {n1: 0.5, n2: -0.5}\nallocation:\n" + alloc),
               "9: allocation: an allocation maps force virtual inputs");
  expect_error(spec_text(forces(two, "  method: lsq\n  actuators: [n1, n2]\n")),
               "10: allocation.method: 'lsq' is not an allocation method: qp or pseudo_inverse");
  expect_error(spec_text(forces(two, "  actuators: [n1, n2]\n")), "10: allocation.method: missing");
  expect_error(spec_text(forces(two, "  method: qp\n  actuators: [n1, n3]\n")),
               "11: allocation.actuators: 'n3' is not one of the vehicle's inputs");
  expect_error(spec_text(forces(two, "  method: qp\n  actuators: [n1, n1]\n")),
               "11: allocation.actuators: 'n1' is given twice");
  expect_error(spec_text(forces(two, alloc + "  weights: {n1: 0}\n")),
               "12: allocation.weights.n1:");
  expect_error(spec_text(forces(two, alloc + "  weights: {n3: 1}\n")),
               "12: allocation.weights.n3: 'n3' is not one of the actuators (n1 n2)");
  expect_error(spec_text(forces(two, alloc + "  priorities: {Y: 1}\n")),
               "12: allocation.priorities.Y: 'Y' is not one of the forces (X N)");
  expect_error(spec_text(forces(two, alloc + "  rate_limits: {n2: -5}\n")),
               "12: allocation.rate_limits.n2:");
  expect_error(spec_text(forces(two, alloc + "  gain: 1\n")),
               "12: allocation.gain: unknown key 'gain'");
  // One propeller cannot give X and N independently.
  expect_error(spec_text(forces(two, "  method: qp\n  actuators: [n1]\n")),
               "11: allocation.actuators: these actuators cannot produce the 2 forces");
  // A loop on a vehicle input beside the allocated forces.
  std::string loops = kLoops;
  loops.replace(loops.find("inputs: [X]"), 11, "inputs: [n1]");
  expect_error(spec_text(kForces, loops), "22: loops[1].inputs: 'n1' is not a force virtual input");
}

}  // namespace
