// keelson/identification/output_error.hpp: coefficients from free-running manoeuvres and sea
// trials by output-error (simulation-error) minimisation with multiple shooting.
//
// The model is simulated with the recorded inputs and its states compared with the measured ones.
// One long simulation of an unstable or lightly damped ship makes the cost function wildly
// nonlinear; multiple shooting (Bock & Plitt 1984) cuts every trial into segments of
// `segment_samples` samples, each started from its own state s_k (extra parameters, initialised
// from the data), and ties the segments together with continuity residuals w (x_k(end) - s_{k+1}):
//
//   min  sum_trials sum_k [ sum_j |W (x_k(t_j; s_k, c) - y_j)|^2 + |w (x_k(end) - s_{k+1})|^2 ]
//        + sum_priors ((c_i - mu_i) / sd_i)^2,       c_lower <= c <= c_upper
//
// Every segment residual depends on c and two shooting states only, so the Jacobian is sparse;
// it is solved by Ceres with SPARSE_NORMAL_CHOLESKY on SuiteSparse (CHOLMOD). The gradients are
// exact: the one templated model (Model::derivative_with_coefficients) is integrated by RK4 in
// ceres::Jet. Standard errors come from ceres::Covariance (marginal over the shooting states),
// scaled by the a-posteriori residual variance.
//
//   OutputErrorOptions opt;
//   opt.free = {"Yuv", "Nuv", "Yur", "Nur"};
//   opt.measured = {"u", "v", "r", "psi"};
//   OutputErrorFit fit = fit_output_error(model, trials, opt);
//
// WARNING: states that are not measured are held at their recorded (or preprocessed) values at
// every shooting node and take no part in continuity; they must not feed back into the dynamics
// (positions x, y never do). Inputs are held constant over each sample interval (zero-order hold)
// as a data logger records them. Headings must be unwrapped (preprocess.hpp).
#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "keelson/identification/estimate.hpp"
#include "keelson/modeling/model.hpp"

namespace keelson::identification {

struct Trial {
  std::string name;
  double dt = 0.1;         // sample step [s]
  double t0 = 0.0;         // the data's time at the first sample [s] (for messages)
  Eigen::MatrixXd states;  // samples x model.num_states()
  Eigen::MatrixXd inputs;  // samples x model.num_inputs(), held over each step
};

struct Prior {
  double mean = 0.0;
  double standard_deviation = 1.0;
};

struct OutputErrorOptions {
  std::vector<std::string> free;        // coefficients to fit
  std::map<std::string, double> start;  // start values (default: the vehicle file's)
  std::vector<std::string> measured;    // states compared with the data
  std::map<std::string, double> sigma;  // per measured state; default: its standard deviation
  std::map<std::string, std::pair<double, double>> bounds;  // per coefficient [lower, upper]
  std::map<std::string, Prior> priors;  // regularisation towards PMM / empirical values
  int segment_samples = 20;
  int substeps = 1;                 // RK4 steps per sample interval
  double continuity_weight = 30.0;  // multiplies 1/sigma in the continuity residuals
  int max_iterations = 100;
  bool fix_unidentifiable = false;  // fix the last implicated at its start value, refit, repeat
  IdentifiabilityOptions identifiability;
};

struct ChannelMetrics {
  std::string name;
  double rmse = 0.0;  // SI
  double r2 = 0.0;
};

struct OutputErrorFit {
  Estimate estimate;
  modeling::Vehicle vehicle;             // with fitted values and standard errors
  std::vector<std::string> fixed;        // fixed because unidentifiable (fix_unidentifiable)
  std::vector<ChannelMetrics> channels;  // shooting-segment fit, per measured state
  double max_continuity_defect = 0.0;    // max |x_k(end) - s_{k+1}| / sigma
  int iterations = 0;
  std::string solver_report;  // Ceres BriefReport
};

// Throws InputError for unknown names or inconsistent trials, NumericalError if Ceres fails.
OutputErrorFit fit_output_error(const modeling::Model& model, const std::vector<Trial>& trials,
                                const OutputErrorOptions& options);

// Free simulation of a trial from its first recorded state with its recorded inputs (RK4,
// `substeps` per sample, zero-order hold): samples x num_states, for prediction. NumericalError
// "... diverged at t = T s (state S)" (T the data's time, t0 + the elapsed time) on a non-finite
// state.
Eigen::MatrixXd simulate_trial(const modeling::Model& model, const Trial& trial, int substeps = 1);

// RMSE and R^2 of `predicted` against the trial's recorded states for the named states.
std::vector<ChannelMetrics> channel_metrics(const modeling::Model& model, const Trial& trial,
                                            const Eigen::MatrixXd& predicted,
                                            const std::vector<std::string>& names);

}  // namespace keelson::identification
