#include "keelson/linearize/trim.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include <ceres/ceres.h>
#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include "forward_ad.hpp"
#include "keelson/common/error.hpp"
#include "keelson/common/format.hpp"
#include "keelson/modeling/model_impl.hpp"

namespace keelson::linearize {

namespace {

using modeling::Model;

// The trim equations as a function of the unknowns p, for any scalar.
class TrimProblem {
 public:
  TrimProblem(const Model& model, const OperatingPoint& op) : model_(model), op_(op) {
    const modeling::Vehicle& v = model.vehicle();
    for (int d : v.dofs) add_unknown(Kind::kVelocity, d, std::string(modeling::kVelocityNames[d]));
    if (v.models(modeling::kRoll)) add_unknown(Kind::kAngle, 0, "phi");
    if (v.models(modeling::kPitch)) add_unknown(Kind::kAngle, 1, "theta");
    for (int j = 0; j < model.num_inputs(); ++j) {
      const std::string& name = model.input_names()[static_cast<size_t>(j)];
      if (op.fixed_inputs.count(name)) continue;
      add_unknown(Kind::kInput, j, name);
    }
    for (const modeling::Motor& m : v.motors) {
      add_unknown(Kind::kState, model.state_index(m.current), m.current);
      add_unknown(Kind::kState, model.state_index(m.speed), m.speed);
    }
    for (const auto& [name, value] : op.fixed_inputs)
      if (model.input_index(name) < 0)
        model.input_vector({{name, value}});  // throws, listing inputs

    for (int d : v.dofs)
      conditions_.push_back(std::string(modeling::kVelocityNames[d]) + "_dot = 0");
    if (v.models(modeling::kRoll)) conditions_.push_back("phi_dot = 0");
    if (v.models(modeling::kPitch)) conditions_.push_back("theta_dot = 0");
    if (v.models(modeling::kYaw)) conditions_.push_back("psi_dot = turn rate");
    speed_row_ = static_cast<int>(conditions_.size());
    conditions_.push_back("speed = U");
    if (v.models(modeling::kHeave)) conditions_.push_back("z_dot = depth rate");
    for (const modeling::Motor& m : v.motors) {
      conditions_.push_back(m.current + "_dot = 0");
      conditions_.push_back(m.speed + "_dot = 0");
    }
  }

  // The solvers' residuals in each condition's own units: at U = 0 the speed row holds |v_r|^2
  // (residuals below), reported and judged against the tolerance as |v_r| [m/s].
  void to_condition_units(Eigen::VectorXd& r) const {
    if (op_.speed == 0.0) r[speed_row_] = std::sqrt(std::max(r[speed_row_], 0.0));
  }

  int num_unknowns() const { return static_cast<int>(unknowns_.size()); }
  int num_conditions() const { return static_cast<int>(conditions_.size()); }
  const std::vector<std::string>& conditions() const { return conditions_; }

  double lower(int i) const { return bound(i, true); }
  double upper(int i) const { return bound(i, false); }
  bool is_input(int i) const { return unknowns_[static_cast<size_t>(i)].kind == Kind::kInput; }
  int input_of(int i) const { return unknowns_[static_cast<size_t>(i)].index; }
  const std::string& name(int i) const { return unknowns_[static_cast<size_t>(i)].name; }

  // A starting point: surge at the speed, propulsion at `thrust_fraction` of its maximum.
  Eigen::VectorXd start(double thrust_fraction, std::mt19937_64* rng) const {
    Eigen::VectorXd p = Eigen::VectorXd::Zero(num_unknowns());
    std::uniform_real_distribution<double> jitter(-0.1, 0.1);
    for (int i = 0; i < num_unknowns(); ++i) {
      const Unknown& k = unknowns_[static_cast<size_t>(i)];
      if (k.kind == Kind::kVelocity && k.index == modeling::kSurge) p[i] = op_.speed;
      if (k.kind == Kind::kInput) {
        const double lo = lower(i), hi = upper(i);
        double guess = is_propulsion(k.index) ? thrust_fraction * hi : 0.0;
        if (rng && !is_propulsion(k.index)) guess += jitter(*rng) * (hi - lo);
        p[i] = std::clamp(guess, lo, hi);
      }
    }
    return p;
  }

  template <typename T>
  void state_and_input(const T* p, T* x, T* u) const {
    const Eigen::VectorXd x_rest = model_.rest_state();
    for (int i = 0; i < model_.num_states(); ++i) x[i] = T(x_rest[i]);
    for (int j = 0; j < model_.num_inputs(); ++j) {
      const auto it = op_.fixed_inputs.find(model_.input_names()[static_cast<size_t>(j)]);
      u[j] = T(it == op_.fixed_inputs.end() ? 0.0 : it->second);
    }
    T angles[3] = {T(0.0), T(0.0), T(op_.heading)};
    for (int i = 0; i < num_unknowns(); ++i) {
      const Unknown& k = unknowns_[static_cast<size_t>(i)];
      switch (k.kind) {
        case Kind::kVelocity:
          x[model_.velocity_index(k.index)] = p[i];
          break;
        case Kind::kAngle:
          angles[k.index] = p[i];
          break;
        case Kind::kInput:
          u[k.index] = p[i];
          break;
        case Kind::kState:
          x[k.index] = p[i];
          break;
      }
    }
    set_attitude(angles, x);
    if (op_.depth && model_.state_index("z") >= 0) x[model_.state_index("z")] = T(*op_.depth);
    // Actuators at equilibrium sit at their (saturated) command.
    const auto& inputs = model_.vehicle().inputs;
    for (size_t j = 0; j < inputs.size(); ++j)
      if (inputs[j].actuator)
        x[model_.state_index(inputs[j].name)] = clamp(u[j], inputs[j].min, inputs[j].max);
  }

  template <typename T>
  void residuals(const T* p, T* r) const {
    std::vector<T> x(static_cast<size_t>(model_.num_states())),
        u(static_cast<size_t>(model_.num_inputs()));
    state_and_input(p, x.data(), u.data());
    conditions_at(x.data(), u.data(), unknown_angle(p, 0), unknown_angle(p, 1), r);
  }

  // The conditions at a state and input, in the order of conditions(). phi and theta are read
  // only by quaternion vehicles (for their Euler rates).
  template <typename T>
  void conditions_at(const T* x, const T* u, const T& phi, const T& theta, T* r) const {
    std::vector<T> xdot(static_cast<size_t>(model_.num_states()));
    model_.derivative<T>(x, u, op_.environment, xdot.data());
    const modeling::Vehicle& v = model_.vehicle();
    int k = 0;
    for (int d : v.dofs) r[k++] = xdot[static_cast<size_t>(model_.velocity_index(d))];
    auto euler_rate = [&](int axis) -> T {
      if (!model_.uses_quaternion()) {
        static const char* names[3] = {"phi", "theta", "psi"};
        return xdot[static_cast<size_t>(model_.state_index(names[axis]))];
      }
      // Euler rates from body rates: Theta_dot = T(Theta) omega.
      Eigen::Matrix<T, 3, 1> w;
      for (int a = 0; a < 3; ++a)
        w[a] = x[static_cast<size_t>(model_.velocity_index(modeling::kRoll + a))];
      return (modeling::euler_rate_transform<T>(phi, theta) * w)[axis];
    };
    if (v.models(modeling::kRoll)) r[k++] = euler_rate(0);
    if (v.models(modeling::kPitch)) r[k++] = euler_rate(1);
    if (v.models(modeling::kYaw)) r[k++] = euler_rate(2) - T(op_.turn_rate);
    // Speed through the water.
    const Eigen::Matrix<T, 3, 3> R = attitude_of(x);
    Eigen::Matrix<T, 3, 1> v_r;
    for (int a = 0; a < 3; ++a) {
      const int idx = model_.velocity_index(a);
      v_r[a] = idx >= 0 ? x[static_cast<size_t>(idx)] : T(0.0);
    }
    v_r -= R.transpose() * op_.environment.current_n.cast<T>();
    // At U = 0 (hovering) |v_r| is not differentiable at its solution v_r = 0: its gradient there
    // is undefined and Ipopt's minimum-effort solve could stop "at an acceptable level" 1e-9 off
    // the condition with a dual infeasibility of 1e6, depending on the BLAS rounding. The solvers
    // see the squared speed [m^2/s^2] instead, smooth and zero there alone; what is reported and
    // judged is |v_r| again (to_condition_units).
    const T speed_squared = v_r[0] * v_r[0] + v_r[1] * v_r[1] + v_r[2] * v_r[2];
    r[k++] = op_.speed > 0.0 ? safe_sqrt(speed_squared) - T(op_.speed) : speed_squared;
    if (v.models(modeling::kHeave)) {
      const double zdot =
          op_.flight_path_angle ? -op_.speed * std::sin(*op_.flight_path_angle) : op_.depth_rate;
      r[k++] = xdot[static_cast<size_t>(model_.state_index("z"))] - T(zdot);
    }
    for (const modeling::Motor& m : v.motors) {
      r[k++] = xdot[static_cast<size_t>(model_.state_index(m.current))];
      r[k++] = xdot[static_cast<size_t>(model_.state_index(m.speed))];
    }
  }

  // Minimum-effort objective: sum of squared inputs, each relative to its range.
  template <typename T>
  T effort(const T* p) const {
    T sum(0.0);
    for (int i = 0; i < num_unknowns(); ++i)
      if (is_input(i)) {
        const double range = upper(i) - lower(i);
        const double scale = std::isfinite(range) ? range : 1.0;
        sum += (p[i] / T(scale)) * (p[i] / T(scale));
      }
    return sum;
  }

 private:
  enum class Kind { kVelocity, kAngle, kInput, kState };
  struct Unknown {
    Kind kind;
    int index;
    std::string name;
  };

  void add_unknown(Kind kind, int index, std::string name) {
    unknowns_.push_back({kind, index, std::move(name)});
  }

  double bound(int i, bool lower_bound) const {
    const Unknown& k = unknowns_[static_cast<size_t>(i)];
    if (k.kind == Kind::kInput) {
      const modeling::Input& in = model_.vehicle().inputs[static_cast<size_t>(k.index)];
      return lower_bound ? in.min : in.max;
    }
    if (k.kind == Kind::kAngle) return lower_bound ? -M_PI / 2 + 0.05 : M_PI / 2 - 0.05;
    constexpr double inf = std::numeric_limits<double>::infinity();
    return lower_bound ? -inf : inf;
  }

  bool is_propulsion(int input) const {
    const std::string& name = model_.input_names()[static_cast<size_t>(input)];
    for (const auto& p : model_.vehicle().propellers)
      if (p.input == name) return true;
    for (const auto& m : model_.vehicle().motors)
      if (m.input == name) return true;
    return false;
  }

  template <typename T>
  T unknown_angle(const T* p, int axis) const {
    for (int i = 0; i < num_unknowns(); ++i)
      if (unknowns_[static_cast<size_t>(i)].kind == Kind::kAngle &&
          unknowns_[static_cast<size_t>(i)].index == axis)
        return p[i];
    return T(0.0);
  }

  template <typename T>
  void set_attitude(const T* angles, T* x) const {
    if (model_.uses_quaternion()) {
      using std::cos;
      using std::sin;
      const T cr = cos(angles[0] / 2.0), sr = sin(angles[0] / 2.0), cp = cos(angles[1] / 2.0),
              sp = sin(angles[1] / 2.0), cy = cos(angles[2] / 2.0), sy = sin(angles[2] / 2.0);
      const int e0 = model_.state_index("e0");
      x[e0] = cr * cp * cy + sr * sp * sy;
      x[e0 + 1] = sr * cp * cy - cr * sp * sy;
      x[e0 + 2] = cr * sp * cy + sr * cp * sy;
      x[e0 + 3] = cr * cp * sy - sr * sp * cy;
      return;
    }
    static const char* names[3] = {"phi", "theta", "psi"};
    for (int a = 0; a < 3; ++a) {
      const int idx = model_.state_index(names[a]);
      if (idx >= 0) x[idx] = angles[a];
    }
  }

  template <typename T>
  Eigen::Matrix<T, 3, 3> attitude_of(const T* x) const {
    if (model_.uses_quaternion()) {
      Eigen::Matrix<T, 4, 1> q;
      for (int i = 0; i < 4; ++i) q[i] = x[model_.state_index("e0") + i];
      return modeling::rotation_from_quaternion<T>(q);
    }
    auto angle = [&](const char* n) {
      return model_.state_index(n) >= 0 ? x[model_.state_index(n)] : T(0.0);
    };
    return modeling::rotation_from_euler<T>(angle("phi"), angle("theta"), angle("psi"));
  }

  const Model& model_;
  OperatingPoint op_;
  std::vector<Unknown> unknowns_;
  std::vector<std::string> conditions_;
  int speed_row_ = 0;  // the row of "speed = U"
};

struct CeresFunctor {
  const TrimProblem* problem;
  template <typename T>
  bool operator()(T const* const* parameters, T* residuals) const {
    // A term outside its domain (sqrt of a negative argument, ...) at a trial point: Ceres
    // shortens the step. At the final point the same error surfaces from evaluate() below.
    try {
      problem->residuals(parameters[0], residuals);
    } catch (const NumericalError&) {
      return false;
    }
    return true;
  }
};

Eigen::VectorXd evaluate(const TrimProblem& pr, const Eigen::VectorXd& p) {
  Eigen::VectorXd r(pr.num_conditions());
  pr.residuals(p.data(), r.data());
  return r;
}

// Bounded nonlinear least squares (Ceres, trust region with bounds).
Eigen::VectorXd solve_least_squares(const TrimProblem& pr, Eigen::VectorXd p, int max_iterations) {
  ceres::Problem problem;
  auto* cost = new ceres::DynamicAutoDiffCostFunction<CeresFunctor, 4>(new CeresFunctor{&pr});
  cost->AddParameterBlock(pr.num_unknowns());
  cost->SetNumResiduals(pr.num_conditions());
  problem.AddResidualBlock(cost, nullptr, p.data());
  for (int i = 0; i < pr.num_unknowns(); ++i) {
    if (std::isfinite(pr.lower(i))) problem.SetParameterLowerBound(p.data(), i, pr.lower(i));
    if (std::isfinite(pr.upper(i))) problem.SetParameterUpperBound(p.data(), i, pr.upper(i));
  }
  ceres::Solver::Options options;
  options.max_num_iterations = max_iterations;
  options.function_tolerance = 1e-16;
  options.gradient_tolerance = 1e-16;
  options.parameter_tolerance = 1e-16;
  options.linear_solver_type = ceres::DENSE_QR;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  return p;
}

// Minimum effort subject to the trim conditions (Ipopt, exact constraint Jacobian by AD, quasi-
// Newton Hessian).
class MinimumEffortNlp : public Ipopt::TNLP {
 public:
  MinimumEffortNlp(const TrimProblem& pr, Eigen::VectorXd start) : pr_(pr), p_(std::move(start)) {}
  const Eigen::VectorXd& solution() const { return p_; }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = pr_.num_unknowns();
    m = pr_.num_conditions();
    nnz_jac = n * m;
    nnz_h = 0;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* xl, Ipopt::Number* xu, Ipopt::Index m,
                       Ipopt::Number* gl, Ipopt::Number* gu) override {
    for (int i = 0; i < n; ++i) {
      xl[i] = std::isfinite(pr_.lower(i)) ? pr_.lower(i) : -2e19;
      xu[i] = std::isfinite(pr_.upper(i)) ? pr_.upper(i) : 2e19;
    }
    for (int k = 0; k < m; ++k) gl[k] = gu[k] = 0.0;
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool, Ipopt::Number* x, bool, Ipopt::Number*,
                          Ipopt::Number*, Ipopt::Index, bool, Ipopt::Number*) override {
    for (int i = 0; i < n; ++i) x[i] = p_[i];
    return true;
  }
  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& f) override {
    f = pr_.effort(x);
    return true;
  }
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* g) override {
    Eigen::MatrixXd J;
    const auto fun = [this](const auto* in, auto* out) { out[0] = pr_.effort(in); };
    detail::forward_jacobian<4>(fun, Eigen::Map<const Eigen::VectorXd>(x, n), 1, nullptr, J);
    for (int i = 0; i < n; ++i) g[i] = J(0, i);
    return true;
  }
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index,
              Ipopt::Number* g) override {
    try {  // a term outside its domain at a trial point: Ipopt backtracks (as for NaN)
      const Eigen::VectorXd r = evaluate(pr_, Eigen::Map<const Eigen::VectorXd>(x, n));
      for (int k = 0; k < r.size(); ++k) g[k] = r[k];
    } catch (const NumericalError&) {
      return false;
    }
    return true;
  }
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index m, Ipopt::Index,
                  Ipopt::Index* irow, Ipopt::Index* jcol, Ipopt::Number* values) override {
    if (!values) {
      for (int k = 0, e = 0; k < m; ++k)
        for (int i = 0; i < n; ++i, ++e) {
          irow[e] = k;
          jcol[e] = i;
        }
      return true;
    }
    Eigen::MatrixXd J;
    const auto fun = [this](const auto* in, auto* out) { pr_.residuals(in, out); };
    detail::forward_jacobian<4>(fun, Eigen::Map<const Eigen::VectorXd>(x, n), m, nullptr, J);
    for (int k = 0, e = 0; k < m; ++k)
      for (int i = 0; i < n; ++i, ++e) values[e] = J(k, i);
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    p_ = Eigen::Map<const Eigen::VectorXd>(x, n);
  }

 private:
  const TrimProblem& pr_;
  Eigen::VectorXd p_;
};

Eigen::VectorXd solve_minimum_effort(const TrimProblem& pr, const Eigen::VectorXd& start,
                                     int max_iterations) {
  Ipopt::SmartPtr<MinimumEffortNlp> nlp = new MinimumEffortNlp(pr, start);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetStringValue("hessian_approximation", "limited-memory");
  app->Options()->SetNumericValue("tol", 1e-12);
  app->Options()->SetNumericValue("constr_viol_tol", 1e-11);
  app->Options()->SetIntegerValue("max_iter", 20 * max_iterations);
  if (app->Initialize() != Ipopt::Solve_Succeeded)
    throw NumericalError("trim: Ipopt failed to start");
  app->OptimizeTNLP(nlp);
  return nlp->solution();
}

std::string describe_failure(const TrimProblem& pr, const TrimResult& t) {
  // No attempt gave finite residuals (e.g. a term that divides by a state which is zero at the
  // point): there is no residual to blame, only the model's values.
  if (t.residuals.size() == 0 || !t.residuals.allFinite())
    return "no trim at this operating point: the model's forces are not finite there (NaN or "
           "Inf: a term dividing by a state that vanishes, e.g. u/v at v = 0?); check the "
           "vehicle's terms with keelson derivative";
  Eigen::Index worst = 0;
  t.residuals.cwiseAbs().maxCoeff(&worst);
  std::ostringstream msg;
  msg << "no trim at this operating point: condition '"
      << pr.conditions()[static_cast<size_t>(worst)] << "' cannot be met (residual "
      << format_double(t.residuals[worst]) << ", norm " << format_double(t.residual_norm) << ")";
  if (!t.active_limits.empty()) {
    msg << " with";
    for (size_t i = 0; i < t.active_limits.size(); ++i)
      msg << (i ? "," : "") << " " << t.active_limits[i];
    msg << ": the actuators are saturated (e.g. not enough thrust for the speed, or the fins "
           "cannot "
           "hold the attitude); lower the speed or relax the point";
  }
  return msg.str();
}

}  // namespace

TrimResult trim(const Model& model, const OperatingPoint& op, const TrimOptions& options) {
  if (!std::isfinite(op.speed) || op.speed < 0.0)
    throw InputError("trim: the speed must be a finite non-negative number, got " +
                     format_double(op.speed));
  const TrimProblem pr(model, op);
  TrimResult best;
  best.residual_norm = std::numeric_limits<double>::infinity();
  std::mt19937_64 rng(1);
  const bool under = pr.num_unknowns() > pr.num_conditions();
  for (int attempt = 0; attempt <= options.restarts; ++attempt) {
    const double thrust = attempt == 0 ? 0.5 : 0.25 * attempt;
    Eigen::VectorXd p = pr.start(std::min(thrust, 1.0), attempt == 0 ? nullptr : &rng);
    p = solve_least_squares(pr, p, options.max_iterations);
    if (under) p = solve_minimum_effort(pr, p, options.max_iterations);
    Eigen::VectorXd r = evaluate(pr, p);
    pr.to_condition_units(r);
    if (r.norm() < best.residual_norm) {
      best.residual_norm = r.norm();
      best.residuals = r;
      best.x.resize(model.num_states());
      best.u.resize(model.num_inputs());
      pr.state_and_input(p.data(), best.x.data(), best.u.data());
      best.active_limits.clear();
      for (int i = 0; i < pr.num_unknowns(); ++i) {
        if (!pr.is_input(i)) continue;
        const modeling::Input& in = model.vehicle().inputs[static_cast<size_t>(pr.input_of(i))];
        const double tol = 1e-9 * std::max(1.0, in.max - in.min);
        if (p[i] <= in.min + tol)
          best.active_limits.push_back(in.name + " at lower limit " + format_double(in.min) + " " +
                                       in.unit);
        if (p[i] >= in.max - tol)
          best.active_limits.push_back(in.name + " at upper limit " + format_double(in.max) + " " +
                                       in.unit);
      }
    }
    if (best.residual_norm <= options.tolerance) break;
  }
  best.condition_names = pr.conditions();
  best.unknowns = pr.num_unknowns();
  best.conditions = pr.num_conditions();
  best.method = under ? "ipopt (minimum effort, " + std::to_string(best.unknowns) + " unknowns > " +
                            std::to_string(best.conditions) + " conditions)"
                : pr.num_unknowns() < pr.num_conditions() ? "ceres (least squares, over-determined)"
                                                          : "ceres (square)";
  if (!(best.residual_norm <= options.tolerance)) throw NumericalError(describe_failure(pr, best));
  best.point = op;
  return best;
}

Eigen::VectorXd trim_residuals(const Model& model, const OperatingPoint& op,
                               const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
  if (x.size() != model.num_states() || u.size() != model.num_inputs())
    throw InputError("trim residuals: the point has " + std::to_string(x.size()) + " states and " +
                     std::to_string(u.size()) + " inputs; the model has " +
                     std::to_string(model.num_states()) + " and " +
                     std::to_string(model.num_inputs()));
  const TrimProblem pr(model, op);
  Eigen::Vector3d euler = Eigen::Vector3d::Zero();
  if (model.uses_quaternion())
    euler = modeling::euler_from_quaternion(x.segment<4>(model.state_index("e0")));
  Eigen::VectorXd r(pr.num_conditions());
  pr.conditions_at(x.data(), u.data(), euler[0], euler[1], r.data());
  return r;
}

}  // namespace keelson::linearize
