#include "keelson/identification/nomoto.hpp"

#include <cmath>
#include <limits>
#include <string>

#include <ceres/ceres.h>

#include "keelson/common/error.hpp"

namespace keelson::identification {

namespace {

// r of a first-order lag gain/(1 + tau s) under zero-order-hold input: exact discretisation.
template <typename T>
void lag_step(const T& gain, const T& tau, double dt, double delta, T& r) {
  using std::exp;
  const T a = exp(T(-dt) / tau);
  r = a * r + gain * (T(1.0) - a) * T(delta);
}

template <typename T>
void simulate(const SteeringRun& run, const T* p, int size, T* r_out) {
  const Eigen::Index n = run.r.size();
  if (size == 2) {
    T r(run.r[0]);
    for (Eigen::Index k = 0; k < n; ++k) {
      r_out[k] = r;
      lag_step(p[0], p[1], run.dt, run.delta[k], r);
    }
    return;
  }
  const T& K = p[0];
  const T &T1 = p[1], &T2 = p[2], &T3 = p[3];
  const T A = K * (T1 - T3) / (T1 - T2), B = K * (T3 - T2) / (T1 - T2);
  T r1 = T(run.r[0]) * (T1 - T3) / (T1 - T2), r2 = T(run.r[0]) * (T3 - T2) / (T1 - T2);
  for (Eigen::Index k = 0; k < n; ++k) {
    r_out[k] = r1 + r2;
    lag_step(A, T1, run.dt, run.delta[k], r1);
    lag_step(B, T2, run.dt, run.delta[k], r2);
  }
}

struct YawRateResidual {
  const SteeringRun* run;
  int size;
  template <typename T>
  bool operator()(T const* const* p, T* residual) const {
    std::vector<T> r(run->r.size());
    simulate(*run, p[0], size, r.data());
    for (Eigen::Index k = 0; k < run->r.size(); ++k) residual[k] = r[k] - T(run->r[k]);
    return true;
  }
};

}  // namespace

Eigen::VectorXd simulate_nomoto(const SteeringRun& run, const std::vector<double>& p) {
  if (p.size() != 2 && p.size() != 4)
    throw InputError("Nomoto model: expected 2 (K, T) or 4 (K, T1, T2, T3) parameters, got " +
                     std::to_string(p.size()));
  Eigen::VectorXd r(run.r.size());
  simulate(run, p.data(), static_cast<int>(p.size()), r.data());
  return r;
}

Estimate fit_nomoto(const std::vector<SteeringRun>& runs, const std::vector<double>& start) {
  const int size = static_cast<int>(start.size());
  if (size != 2 && size != 4)
    throw InputError(
        "Nomoto fit: start must hold K, T (first order) or K, T1, T2, T3 (second "
        "order), got " +
        std::to_string(size) + " values");
  for (int j = 1; j < size; ++j)
    if (!(start[j] > 0.0)) throw InputError("Nomoto fit: time constants must start positive");
  if (size == 4 && start[1] == start[2])
    throw InputError(
        "Nomoto fit: T1 and T2 must start different (the partial fractions are "
        "singular at T1 = T2)");
  if (runs.empty()) throw InputError("Nomoto fit: no runs given");
  std::vector<double> p = start;
  ceres::Problem problem;
  int m = 0;
  for (const SteeringRun& run : runs) {
    if (run.r.size() != run.delta.size() || run.r.size() < 3 || !(run.dt > 0.0))
      throw InputError("Nomoto fit: each run needs dt > 0 and equal-length delta and r (>= 3)");
    auto* cost =
        new ceres::DynamicAutoDiffCostFunction<YawRateResidual, 4>(new YawRateResidual{&run, size});
    cost->AddParameterBlock(size);
    cost->SetNumResiduals(static_cast<int>(run.r.size()));
    problem.AddResidualBlock(cost, nullptr, p.data());
    m += static_cast<int>(run.r.size());
  }
  for (int j = 1; j < size; ++j) problem.SetParameterLowerBound(p.data(), j, 1e-3);
  ceres::Solver::Options so;
  so.logging_type = ceres::SILENT;  // keelson reports the outcome itself
  so.minimizer_progress_to_stdout = false;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 200;
  so.function_tolerance = 1e-14;
  so.gradient_tolerance = 1e-14;
  so.parameter_tolerance = 1e-14;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (!summary.IsSolutionUsable()) throw NumericalError("Nomoto fit failed: " + summary.message);

  Estimate e;
  e.names = size == 2 ? std::vector<std::string>{"K", "T"}
                      : std::vector<std::string>{"K", "T1", "T2", "T3"};
  e.values = Eigen::Map<Eigen::VectorXd>(p.data(), size);
  e.observations = m;
  e.residual_rms = std::sqrt(2.0 * summary.final_cost / m);
  ceres::Problem::EvaluateOptions eo;
  ceres::CRSMatrix crs;
  problem.Evaluate(eo, nullptr, nullptr, nullptr, &crs);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int i = 0; i < crs.num_rows; ++i)
    for (int k = crs.rows[i]; k < crs.rows[i + 1]; ++k) J(i, crs.cols[k]) = crs.values[k];
  const Identifiability id = analyse_identifiability(J, e.names);
  e.condition_number = id.condition_number;
  e.unidentifiable = id.unidentifiable;
  e.warnings = id.warnings;
  e.standard_errors = Eigen::VectorXd::Constant(size, std::numeric_limits<double>::infinity());
  e.correlation = Eigen::MatrixXd::Constant(size, size, std::numeric_limits<double>::quiet_NaN());
  if (e.identifiable()) {
    const Eigen::MatrixXd cov =
        (J.transpose() * J).inverse() * (2.0 * summary.final_cost / std::max(1, m - size));
    e.standard_errors = cov.diagonal().cwiseSqrt();
    e.correlation = correlation_from_covariance(cov, e.names, 0.99, &e.warnings);
  }
  return e;
}

}  // namespace keelson::identification
