#include "keelson/identification/output_error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include <ceres/ceres.h>

#include "keelson/common/error.hpp"
#include "keelson/modeling/integrators.hpp"
#include "keelson/modeling/model_impl.hpp"
#include "keelson/modeling/parameters.hpp"

namespace keelson::identification {

namespace {

using modeling::Model;
using modeling::Vehicle;

// Jet width of the segment derivatives. DynamicAutoDiffCostFunction evaluates in passes of this
// many parameters; 10 balances passes against Jet size for 3- and 6-DOF models.
constexpr int kStride = 10;

// One RK4 step of the model (modeling/integrators.hpp) with T-valued coefficients, the inputs u
// held over the step (zero-order hold, as the data logger recorded them). T is ceres::Jet in the
// fit: the simulated trial is differentiated by the coefficients and shooting states.
template <typename T>
void model_step(const Model& model, const T* coefficients, const T* u, double h, std::vector<T>& x,
                modeling::Rk4Workspace<std::vector<T>>& work) {
  const modeling::Environment env;
  const auto f = [&](double, const std::vector<T>& state, std::vector<T>& xdot) {
    model.derivative_with_coefficients<T>(state.data(), u, coefficients, env, xdot.data());
  };
  modeling::rk4_step(f, 0.0, h, x, work);
}

// What every segment shares.
struct Setup {
  const Model* model = nullptr;
  std::vector<double> coefficient_values;  // all coefficients (fixed ones used as they are)
  std::vector<int> free_index;             // into coefficient_values
  std::vector<int> measured;               // state indices
  std::vector<double> weight;              // 1/sigma per state (all states)
  std::vector<bool> shooting;              // states free at shooting nodes (measured)
  double continuity_weight = 1.0;
  int substeps = 1;
};

// Residuals of one shooting segment: samples first .. first+steps of a trial, parameter blocks
// (free coefficients, s_k[, s_{k+1}]).
struct SegmentResidual {
  const Setup* setup;
  const Trial* trial;
  int first, steps;
  bool has_next;

  template <typename T>
  bool operator()(T const* const* p, T* r) const {
    const Model& model = *setup->model;
    const int n = model.num_states(), m = model.num_inputs();
    std::vector<T> c(setup->coefficient_values.begin(), setup->coefficient_values.end());
    for (size_t j = 0; j < setup->free_index.size(); ++j) c[setup->free_index[j]] = p[0][j];
    std::vector<T> x(p[1], p[1] + n), u(m);
    modeling::Rk4Workspace<std::vector<T>> work;
    const double h = trial->dt / setup->substeps;
    int k = 0;
    try {
      for (int j = 0; j <= steps; ++j) {
        if (j < steps || !has_next)
          for (int i : setup->measured)
            r[k++] = (x[i] - T(trial->states(first + j, i))) * T(setup->weight[i]);
        if (j == steps) break;
        for (int l = 0; l < m; ++l) u[l] = T(trial->inputs(first + j, l));
        for (int s = 0; s < setup->substeps; ++s)
          model_step<T>(model, c.data(), u.data(), h, x, work);
      }
    } catch (const NumericalError&) {
      return false;  // Ceres shortens the step
    }
    if (has_next)
      for (int i = 0; i < n; ++i)
        if (setup->shooting[i])
          r[k++] = (x[i] - p[2][i]) * T(setup->weight[i] * setup->continuity_weight);
    for (int i = 0; i < k; ++i)
      if (!std::isfinite(value_of(r[i]))) return false;
    return true;
  }
};

// (c_k - mean) / sd on the coefficient block: linear, exact Jacobian.
class PriorResidual final : public ceres::CostFunction {
 public:
  PriorResidual(int size, int index, Prior prior) : index_(index), prior_(prior) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->assign(1, size);
  }
  bool Evaluate(double const* const* c, double* r, double** J) const override {
    r[0] = (c[0][index_] - prior_.mean) / prior_.standard_deviation;
    if (J && J[0]) {
      std::fill(J[0], J[0] + parameter_block_sizes()[0], 0.0);
      J[0][index_] = 1.0 / prior_.standard_deviation;
    }
    return true;
  }

 private:
  int index_;
  Prior prior_;
};

// Index of a fit parameter (a coefficient or an mmg.<name>: parameters.hpp).
int coefficient_index(const Vehicle& v, const std::string& name, const std::string& what) {
  const int k = modeling::fit_parameter_index(v, name);
  if (k < 0) throw InputError(modeling::unknown_parameter_message(v, name, what));
  return k;
}

int state_index(const Model& model, const std::string& name, const std::string& what) {
  const int i = model.state_index(name);
  if (i < 0) {
    std::string known;
    for (const auto& s : model.state_names()) known += (known.empty() ? "" : " ") + s;
    throw InputError(what + " '" + name + "' is not a state of " + model.vehicle().name +
                     " (states: " + known + ")");
  }
  return i;
}

void check_trials(const Model& model, const std::vector<Trial>& trials, int segment) {
  if (trials.empty()) throw InputError("output-error fit: no trials given");
  for (const Trial& t : trials) {
    if (t.states.cols() != model.num_states() || t.inputs.cols() != model.num_inputs() ||
        t.states.rows() != t.inputs.rows())
      throw InputError(
          "trial '" + t.name + "': expected samples x " + std::to_string(model.num_states()) +
          " states and samples x " + std::to_string(model.num_inputs()) + " inputs, got " +
          std::to_string(t.states.rows()) + "x" + std::to_string(t.states.cols()) + " and " +
          std::to_string(t.inputs.rows()) + "x" + std::to_string(t.inputs.cols()));
    if (t.states.rows() < 2) throw InputError("trial '" + t.name + "' has fewer than 2 samples");
    if (!(t.dt > 0.0)) throw InputError("trial '" + t.name + "': dt must be positive");
    if (!t.states.allFinite() || !t.inputs.allFinite())
      throw InputError("trial '" + t.name + "' contains NaN or Inf");
  }
  if (segment < 1) throw InputError("output-error fit: segment_samples must be at least 1");
}

struct Solution {
  Estimate estimate;
  std::vector<ChannelMetrics> channels;
  double max_defect = 0.0;
  int iterations = 0;
  std::string report;
};

Solution solve(const Model& model, const std::vector<Trial>& trials,
               const OutputErrorOptions& options, const std::vector<std::string>& free) {
  const Vehicle& v = model.vehicle();
  const int n = model.num_states();
  Setup setup;
  setup.model = &model;
  setup.coefficient_values = modeling::fit_parameter_values(v);
  for (const auto& name : free) setup.free_index.push_back(coefficient_index(v, name, "free"));
  for (const auto& [name, value] : options.start)
    if (std::find(free.begin(), free.end(), name) != free.end())
      setup.coefficient_values[coefficient_index(v, name, "start value for")] = value;
  setup.shooting.assign(n, false);
  setup.weight.assign(n, 1.0);
  for (const auto& name : options.measured) {
    const int i = state_index(model, name, "measured state");
    setup.measured.push_back(i);
    setup.shooting[i] = true;
    double sigma = 0.0;
    if (const auto it = options.sigma.find(name); it != options.sigma.end()) {
      sigma = it->second;
    } else {  // the spread of the channel over all trials
      double sum = 0.0, sum2 = 0.0, count = 0.0;
      for (const Trial& t : trials) {
        sum += t.states.col(i).sum();
        sum2 += t.states.col(i).squaredNorm();
        count += static_cast<double>(t.states.rows());
      }
      sigma = std::sqrt(std::max(sum2 / count - (sum / count) * (sum / count), 0.0));
    }
    if (!(sigma > 0.0))
      throw InputError("measured state '" + name +
                       "' is constant over all trials: give its "
                       "sigma explicitly");
    setup.weight[i] = 1.0 / sigma;
  }
  if (setup.measured.empty()) throw InputError("output-error fit: no measured states given");
  setup.continuity_weight = options.continuity_weight;
  setup.substeps = std::max(1, options.substeps);

  const int p = static_cast<int>(free.size());
  std::vector<double> c(p);
  for (int j = 0; j < p; ++j) c[j] = setup.coefficient_values[setup.free_index[j]];

  ceres::Problem problem;
  problem.AddParameterBlock(c.data(), p);
  std::vector<int> constant_states;
  for (int i = 0; i < n; ++i)
    if (!setup.shooting[i]) constant_states.push_back(i);
  std::vector<std::vector<double>> nodes;  // stable storage: reserve before taking pointers
  size_t node_count = 0;
  const int K = options.segment_samples;
  for (const Trial& t : trials) node_count += (t.states.rows() - 2) / K + 1;
  nodes.reserve(node_count);
  int residuals = 0;
  std::vector<double*> node_blocks;
  for (const Trial& t : trials) {
    const int N = static_cast<int>(t.states.rows());
    std::vector<int> starts;
    for (int s = 0; s < N - 1; s += K) starts.push_back(s);
    const size_t first_node = nodes.size();
    for (int s : starts) {
      nodes.emplace_back(n);
      for (int i = 0; i < n; ++i) nodes.back()[i] = t.states(s, i);
      problem.AddParameterBlock(nodes.back().data(), n);
      node_blocks.push_back(nodes.back().data());
      if (!constant_states.empty() && static_cast<int>(constant_states.size()) < n)
        problem.SetManifold(nodes.back().data(), new ceres::SubsetManifold(n, constant_states));
    }
    for (size_t k = 0; k < starts.size(); ++k) {
      const bool has_next = k + 1 < starts.size();
      const int steps = (has_next ? starts[k + 1] : N - 1) - starts[k];
      auto* cost = new ceres::DynamicAutoDiffCostFunction<SegmentResidual, kStride>(
          new SegmentResidual{&setup, &t, starts[k], steps, has_next});
      cost->AddParameterBlock(p);
      cost->AddParameterBlock(n);
      std::vector<double*> blocks = {c.data(), nodes[first_node + k].data()};
      if (has_next) {
        cost->AddParameterBlock(n);
        blocks.push_back(nodes[first_node + k + 1].data());
      }
      const int nr =
          static_cast<int>(has_next ? steps * setup.measured.size() + (n - constant_states.size())
                                    : (steps + 1) * setup.measured.size());
      cost->SetNumResiduals(nr);
      residuals += nr;
      problem.AddResidualBlock(cost, nullptr, blocks);
    }
  }
  for (const auto& [name, prior] : options.priors) {
    const auto it = std::find(free.begin(), free.end(), name);
    if (it == free.end()) continue;  // a prior on a fixed coefficient has no effect
    if (!(prior.standard_deviation > 0.0))
      throw InputError("prior on '" + name + "': standard_deviation must be positive");
    problem.AddResidualBlock(new PriorResidual(p, static_cast<int>(it - free.begin()), prior),
                             nullptr, c.data());
  }
  for (const auto& [name, range] : options.bounds) {
    const auto it = std::find(free.begin(), free.end(), name);
    if (it == free.end()) continue;
    if (!(range.first < range.second))
      throw InputError("bounds on '" + name + "': lower must be below upper");
    const int j = static_cast<int>(it - free.begin());
    if (c[j] < range.first || c[j] > range.second)
      throw InputError("start value of '" + name + "' (" + std::to_string(c[j]) +
                       ") is outside its bounds");
    problem.SetParameterLowerBound(c.data(), j, range.first);
    problem.SetParameterUpperBound(c.data(), j, range.second);
  }

  ceres::Solver::Options so;
  so.logging_type = ceres::SILENT;  // keelson reports the outcome itself
  so.minimizer_progress_to_stdout = false;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = 1e-12;
  so.gradient_tolerance = 1e-12;
  so.parameter_tolerance = 1e-12;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (!summary.IsSolutionUsable())
    throw NumericalError("output-error fit failed: " + summary.message);

  Solution out;
  out.iterations = static_cast<int>(summary.iterations.size());
  out.report = summary.BriefReport();
  Estimate& e = out.estimate;
  e.names = free;
  e.values = Eigen::Map<Eigen::VectorXd>(c.data(), p);
  e.observations = residuals;
  e.residual_rms = std::sqrt(2.0 * summary.final_cost / residuals);

  // Identifiability on the Jacobian with respect to the coefficients (shooting states held).
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = {c.data()};
  eo.apply_loss_function = false;
  ceres::CRSMatrix crs;
  std::vector<double> r;
  problem.Evaluate(eo, nullptr, &r, nullptr, &crs);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int i = 0; i < crs.num_rows; ++i)
    for (int k = crs.rows[i]; k < crs.rows[i + 1]; ++k) J(i, crs.cols[k]) = crs.values[k];
  const Identifiability id = analyse_identifiability(J, free, options.identifiability);
  e.condition_number = id.condition_number;
  e.unidentifiable = id.unidentifiable;
  e.warnings = id.warnings;
  e.standard_errors = Eigen::VectorXd::Constant(p, std::numeric_limits<double>::infinity());
  e.correlation = Eigen::MatrixXd::Constant(p, p, std::numeric_limits<double>::quiet_NaN());
  if (e.unidentifiable.empty()) {
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::SPARSE_QR;
    co.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
    co.num_threads = 1;
    ceres::Covariance covariance(co);
    std::vector<std::pair<const double*, const double*>> blocks = {{c.data(), c.data()}};
    if (covariance.Compute(blocks, &problem)) {
      Eigen::MatrixXd cov(p, p);
      covariance.GetCovarianceBlock(c.data(), c.data(), cov.data());
      int free_parameters = p;
      for (size_t k = 0; k < node_blocks.size(); ++k)
        free_parameters += n - static_cast<int>(constant_states.size());
      const double dof = std::max(1, residuals - free_parameters);
      cov *= 2.0 * summary.final_cost / dof;
      e.standard_errors = cov.diagonal().cwiseSqrt();
      e.correlation = correlation_from_covariance(
          cov, free, options.identifiability.max_correlation, &e.warnings);
    } else {
      e.warnings.push_back(
          "the covariance could not be computed (rank-deficient Jacobian "
          "including the shooting states): standard errors are not available");
    }
  }

  // Fit metrics per channel and continuity defects, from the segment residuals at the solution.
  std::vector<double> sse(n, 0.0), count(n, 0.0), sum(n, 0.0), sum2(n, 0.0);
  for (const Trial& t : trials)
    for (int i : setup.measured) {
      sum[i] += t.states.col(i).sum();
      sum2[i] += t.states.col(i).squaredNorm();
    }
  std::vector<double> all;
  ceres::Problem::EvaluateOptions eo_all;
  problem.Evaluate(eo_all, nullptr, &all, nullptr, nullptr);
  size_t k = 0;
  for (const Trial& t : trials) {
    const int N = static_cast<int>(t.states.rows());
    for (int s = 0; s < N - 1; s += K) {
      const bool has_next = s + K < N - 1;
      const int steps = (has_next ? s + K : N - 1) - s;
      for (int j = 0; j < (has_next ? steps : steps + 1); ++j)
        for (int i : setup.measured) {
          const double d = all[k++] / setup.weight[i];
          sse[i] += d * d;
          count[i] += 1.0;
        }
      if (has_next)
        for (int i = 0; i < n; ++i)
          if (setup.shooting[i])
            out.max_defect =
                std::max(out.max_defect, std::fabs(all[k++]) / setup.continuity_weight);
    }
  }
  for (int i : setup.measured) {
    double total = 0.0;
    for (const Trial& t : trials) total += static_cast<double>(t.states.rows());
    const double var = sum2[i] / total - (sum[i] / total) * (sum[i] / total);
    ChannelMetrics cm{model.state_names()[i], std::sqrt(sse[i] / count[i]), 0.0};
    cm.r2 = var > 0.0 ? 1.0 - (sse[i] / count[i]) / var : 1.0;
    out.channels.push_back(cm);
  }
  return out;
}

}  // namespace

OutputErrorFit fit_output_error(const Model& model, const std::vector<Trial>& trials,
                                const OutputErrorOptions& options) {
  check_trials(model, trials, options.segment_samples);
  if (options.free.empty()) throw InputError("output-error fit: no free coefficients given");
  for (size_t j = 0; j < options.free.size(); ++j)
    for (size_t l = j + 1; l < options.free.size(); ++l)
      if (options.free[j] == options.free[l])
        throw InputError("free coefficient '" + options.free[j] + "' is listed twice");
  for (const auto& [name, value] : options.start)
    if (std::find(options.free.begin(), options.free.end(), name) == options.free.end())
      throw InputError("start value given for '" + name +
                       "', which is not free; add it to the free coefficients or drop the start "
                       "value (fixed coefficients keep their vehicle-file values)");
  std::vector<std::string> free = options.free;
  Solution s = solve(model, trials, options, free);
  OutputErrorFit fit;
  // Fix the last implicated coefficient (in the order given) at its start value and refit, until
  // the rest is identifiable: one of a pair of equal terms, every coefficient of a zero term.
  const std::vector<std::string> first_warnings = s.estimate.warnings;
  while (!s.estimate.identifiable() && options.fix_unidentifiable && free.size() > 1) {
    const auto& bad = s.estimate.unidentifiable;
    auto last = std::find_if(free.rbegin(), free.rend(), [&](const std::string& n) {
      return std::find(bad.begin(), bad.end(), n) != bad.end();
    });
    fit.fixed.push_back(*last);
    free.erase(std::next(last).base());
    s = solve(model, trials, options, free);
  }
  if (!fit.fixed.empty()) {
    s.estimate.warnings.insert(s.estimate.warnings.begin(), first_warnings.begin(),
                               first_warnings.end());
    for (const auto& name : fit.fixed)
      s.estimate.warnings.push_back(name + " fixed at its start value (unidentifiable)");
  }
  fit.estimate = s.estimate;
  fit.channels = s.channels;
  fit.max_continuity_defect = s.max_defect;
  fit.iterations = s.iterations;
  fit.solver_report = s.report;
  fit.vehicle = model.vehicle();
  for (const auto& [name, value] : options.start) {  // coefficients fixed as unidentifiable
    coefficient_index(fit.vehicle, name, "start value for");
    modeling::set_parameter(fit.vehicle, name, value);
  }
  store_estimate(fit.estimate, fit.vehicle);
  return fit;
}

Eigen::MatrixXd simulate_trial(const Model& model, const Trial& trial, int substeps) {
  check_trials(model, {trial}, 1);
  const int n = model.num_states();
  const std::vector<double> c = modeling::fit_parameter_values(model.vehicle());
  Eigen::MatrixXd out(trial.states.rows(), n);
  std::vector<double> x(n);
  modeling::Rk4Workspace<std::vector<double>> work;
  for (int i = 0; i < n; ++i) x[i] = trial.states(0, i);
  const int ss = std::max(1, substeps);
  for (Eigen::Index j = 0; j < trial.states.rows(); ++j) {
    for (int i = 0; i < n; ++i) out(j, i) = x[i];
    if (j + 1 == trial.states.rows()) break;
    const Eigen::VectorXd u = trial.inputs.row(j).transpose();
    for (int s = 0; s < ss; ++s)
      model_step<double>(model, c.data(), u.data(), trial.dt / ss, x, work);
    for (int i = 0; i < n; ++i)
      if (!std::isfinite(x[i]))
        throw NumericalError("simulation of trial '" + trial.name + "' diverged at t = " +
                             std::to_string(trial.t0 + trial.dt * static_cast<double>(j + 1)) +
                             " s (state " + model.state_names()[i] + ")");
  }
  return out;
}

std::vector<ChannelMetrics> channel_metrics(const Model& model, const Trial& trial,
                                            const Eigen::MatrixXd& predicted,
                                            const std::vector<std::string>& names) {
  std::vector<ChannelMetrics> out;
  for (const auto& name : names) {
    const int i = state_index(model, name, "channel");
    const Eigen::VectorXd meas = trial.states.col(i);
    const double sse = (predicted.col(i) - meas).squaredNorm();
    const double sst = (meas.array() - meas.mean()).square().sum();
    out.push_back({name, std::sqrt(sse / static_cast<double>(meas.size())),
                   sst > 0.0 ? 1.0 - sse / sst : 1.0});
  }
  return out;
}

}  // namespace keelson::identification
