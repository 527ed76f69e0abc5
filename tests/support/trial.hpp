// A free-running trial simulated for the output-error tests: the modeling simulator with the
// Dormand-Prince integrator (another integrator than the fit's RK4), every state and input
// recorded at the sample step.
#pragma once

#include <string>

#include "keelson/identification/output_error.hpp"
#include "keelson/modeling/simulation.hpp"

namespace keelson::testing {

inline identification::Trial simulated_trial(const modeling::Model& model,
                                             const Eigen::VectorXd& x0,
                                             const modeling::InputSchedule& schedule,
                                             double t_final, double dt, const std::string& name) {
  modeling::SimulationOptions opt;
  opt.t_final = t_final;
  opt.dt = dt;
  opt.integrator = modeling::Integrator::kDormandPrince;
  const modeling::Trajectory traj = modeling::simulate(model, x0, schedule.law(model), opt);
  identification::Trial trial;
  trial.name = name;
  trial.dt = dt;
  trial.states.resize(static_cast<Eigen::Index>(traj.size()), model.num_states());
  trial.inputs.resize(static_cast<Eigen::Index>(traj.size()), model.num_inputs());
  for (size_t k = 0; k < traj.size(); ++k) {
    trial.states.row(static_cast<Eigen::Index>(k)) = traj.x[k].transpose();
    trial.inputs.row(static_cast<Eigen::Index>(k)) = traj.u[k].transpose();
  }
  return trial;
}

}  // namespace keelson::testing
