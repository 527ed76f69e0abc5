// keelson.Vehicle (modeling::Model: a vehicle file or a built-in, and its nonlinear model),
// simulation, trim and linearisation (keelson/modeling, keelson/linearize). States, inputs and
// results in SI units and the vehicle's own input units (rpm for REMUS's n), angles in rad.
#include <map>
#include <optional>
#include <tuple>

#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "keelson/common/error.hpp"
#include "keelson/linearize/linearization.hpp"
#include "keelson/linearize/trim.hpp"
#include "keelson/modeling/simulation.hpp"

namespace py = pybind11;
using keelson::modeling::Environment;
using keelson::modeling::Model;

namespace keelson::python {
namespace {

void bind_environment(py::module_& m) {
  py::class_<Environment>(m, "Environment",
                          "What the water and the world do to the vehicle: a constant current "
                          "(NED velocity [m/s]), wind (NED velocity of the air [m/s], where it "
                          "blows TO) and an extra body-axis force/moment tau_external [N, N m].")
      .def(py::init([](Eigen::Vector3d current_n, Eigen::Vector3d wind_n,
                       modeling::Vector6d tau_external) {
             return Environment{current_n, tau_external, wind_n};
           }),
           py::arg("current_n") = Eigen::Vector3d::Zero(),
           py::arg("wind_n") = Eigen::Vector3d::Zero(),
           py::arg("tau_external") = modeling::Vector6d::Zero())
      .def_readwrite("current_n", &Environment::current_n)
      .def_readwrite("wind_n", &Environment::wind_n)
      .def_readwrite("tau_external", &Environment::tau_external);
}

// The input law: a Python callable law(t, x) -> u (called with the GIL held), or the schedule
// of constant inputs and steps (name, t [s], value).
modeling::InputLaw input_law(const Model& model, const std::map<std::string, double>& inputs,
                             const std::vector<std::tuple<std::string, double, double>>& steps,
                             const std::function<Eigen::VectorXd(double, Eigen::VectorXd)>& law) {
  if (law) {
    // The simulator reads as many inputs as the model has: a law returning another count is
    // refused here, before the model reads past it.
    return [law, m = model.num_inputs()](double t, const Eigen::VectorXd& x) {
      py::gil_scoped_acquire locked;
      Eigen::VectorXd u = law(t, x);
      if (u.size() != m)
        throw InputError("simulate: law(t, x) returned " + std::to_string(u.size()) +
                         " inputs, the vehicle has " + std::to_string(m));
      return u;
    };
  }
  modeling::InputSchedule schedule;
  for (const auto& [name, value] : inputs) schedule.set_constant(name, value);
  for (const auto& [name, t, value] : steps) schedule.add_step(name, t, value);
  return schedule.law(model);
}

modeling::Integrator integrator(const std::string& name) {
  if (name == "rk4") return modeling::Integrator::kRk4;
  if (name == "dormand-prince") return modeling::Integrator::kDormandPrince;
  throw InputError("integrator '" + name + "': expected 'rk4' or 'dormand-prince'");
}

py::dict simulate(const Model& model, const Eigen::VectorXd& x0,
                  const std::map<std::string, double>& inputs,
                  const std::vector<std::tuple<std::string, double, double>>& steps,
                  const std::function<Eigen::VectorXd(double, Eigen::VectorXd)>& law,
                  double t_final, double dt, const std::string& method,
                  const std::optional<Environment>& environment) {
  modeling::SimulationOptions options;
  options.t_final = t_final;
  options.dt = dt;
  options.integrator = integrator(method);
  if (environment) {
    const Environment env = *environment;
    options.environment = [env](double, const Eigen::VectorXd&) { return env; };
  }
  const modeling::InputLaw u = input_law(model, inputs, steps, law);
  modeling::Trajectory tr;
  {
    py::gil_scoped_release unlocked;
    tr = modeling::simulate(model, x0, u, options);
  }
  return columns(tr);
}

linearize::TrimResult trim(const Model& model, double speed, std::optional<double> depth,
                           double heading, double turn_rate, double depth_rate,
                           std::optional<double> flight_path_angle,
                           std::map<std::string, double> fixed_inputs,
                           const Environment& environment) {
  linearize::OperatingPoint op;
  op.speed = speed;
  op.depth = depth;
  op.heading = heading;
  op.turn_rate = turn_rate;
  op.depth_rate = depth_rate;
  op.flight_path_angle = flight_path_angle;
  op.fixed_inputs = std::move(fixed_inputs);
  op.environment = environment;
  py::gil_scoped_release unlocked;
  return linearize::trim(model, op);
}

void bind_model_methods(py::class_<Model>& c) {
  using Names = std::vector<std::string>;
  using Steps = std::vector<std::tuple<std::string, double, double>>;
  using Law = std::function<Eigen::VectorXd(double, Eigen::VectorXd)>;
  using Derivative = Eigen::VectorXd (Model::*)(const Eigen::VectorXd&, const Eigen::VectorXd&,
                                                const Environment&) const;
  c.def("derivative", static_cast<Derivative>(&Model::derivative), py::arg("x"), py::arg("u"),
        py::arg("environment") = Environment{},
        "xdot = f(x, u): the state derivative (SI units per second) at state x and input u "
        "(numpy vectors in the order of `states` and `inputs`).");
  c.def("simulate", &simulate, py::arg("x0"), py::arg("inputs") = std::map<std::string, double>{},
        py::arg("steps") = Steps{}, py::arg("law") = Law{}, py::arg("t_final") = 60.0,
        py::arg("dt") = 0.01, py::arg("integrator") = "rk4", py::arg("environment") = std::nullopt,
        "Integrates from x0 over [0, t_final] s, output every dt s. Inputs: constants by name "
        "(others 0) and steps (name, t [s], value), or law(t, x) -> u. Returns a dict of numpy "
        "arrays: 't' [s], each state, 'cmd_<input>' (the columns of `keelson simulate --out`).");
  c.def("trim", &trim, py::arg("speed"), py::arg("depth") = std::nullopt, py::arg("heading") = 0.0,
        py::arg("turn_rate") = 0.0, py::arg("depth_rate") = 0.0,
        py::arg("flight_path_angle") = std::nullopt,
        py::arg("fixed_inputs") = std::map<std::string, double>{},
        py::arg("environment") = Environment{},
        "Equilibrium at speed U through the water [m/s], depth z [m], heading psi [rad], turn "
        "rate [rad/s], depth rate z_dot [m/s] or flight-path angle [rad], with inputs held "
        "at given values, in an environment. NumericalError if the point is unreachable.");
  c.def(
      "linearize",
      [](const Model& m, const linearize::TrimResult& t, const Names& outputs, double max_res) {
        py::gil_scoped_release unlocked;
        return linearize::linearize(m, t, outputs, max_res);
      },
      py::arg("trim"), py::arg("outputs") = Names{}, py::arg("max_residual") = 1e-6,
      "Exact (automatic-differentiation) linear model about a trim, in the trim's environment; "
      "outputs are the named states (all if empty).");
  c.def(
      "jacobians",
      [](const Model& m, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
         const Environment& env) {
        const linearize::Jacobians j = linearize::jacobians(m, x, u, env);
        return py::make_tuple(j.A, j.B);
      },
      py::arg("x"), py::arg("u"), py::arg("environment") = Environment{},
      "(df/dx, df/du) at any (x, u) by automatic differentiation.");
}

void bind_vehicle_class(py::module_& m) {
  py::class_<Model> c(m, "Vehicle",
                      "A vehicle and its nonlinear 6-DOF model. Vehicle(name_or_path): a "
                      "built-in name (keelson.vehicles()) or a YAML vehicle file.");
  c.def(py::init(&modeling::load_model), py::arg("name_or_path"));
  c.def_static(
      "from_yaml",
      [](const std::string& text, const std::string& source) {
        return Model(modeling::parse_vehicle(text, source));
      },
      py::arg("text"), py::arg("source_name") = "<text>",
      "A vehicle from YAML text; source_name prefixes every error message.");
  c.def_property_readonly("name", [](const Model& md) { return md.vehicle().name; });
  c.def_property_readonly("states", &Model::state_names);
  c.def_property_readonly("inputs", &Model::input_names);
  c.def_property_readonly("input_lower", &Model::input_lower);
  c.def_property_readonly("input_upper", &Model::input_upper);
  c.def_property_readonly("mass_matrix", &Model::mass_matrix, "M_RB + M_A (6 x 6, SI)");
  c.def_property_readonly(
      "yaml", [](const Model& md) { return modeling::vehicle_to_yaml(md.vehicle()); },
      "The canonical vehicle file (what `keelson show` prints).");
  c.def("state", &Model::state_vector, py::arg("values"),
        "State vector from named values (others at rest; phi theta psi also for quaternions).");
  c.def("input", &Model::input_vector, py::arg("values"), "Input vector from named values.");
  bind_model_methods(c);
}

void bind_trim_result(py::module_& m) {
  py::class_<linearize::TrimResult>(m, "TrimResult", "An equilibrium and the point it solves.")
      .def_readonly("x", &linearize::TrimResult::x)
      .def_readonly("u", &linearize::TrimResult::u)
      .def_readonly("condition_names", &linearize::TrimResult::condition_names)
      .def_readonly("residuals", &linearize::TrimResult::residuals, "per condition, SI units")
      .def_readonly("residual_norm", &linearize::TrimResult::residual_norm)
      .def_readonly("active_limits", &linearize::TrimResult::active_limits)
      .def_readonly("method", &linearize::TrimResult::method)
      .def_readonly("unknowns", &linearize::TrimResult::unknowns)
      .def_readonly("conditions", &linearize::TrimResult::conditions)
      .def_property_readonly("speed", [](const linearize::TrimResult& t) { return t.point.speed; })
      .def_property_readonly("environment",
                             [](const linearize::TrimResult& t) { return t.point.environment; });
}

void bind_subsystems(py::module_& m) {
  using Names = std::vector<std::string>;
  m.def("vehicles", &modeling::builtin_vehicle_names, "The built-in vehicles' names.");
  m.def("subsystem_names", &linearize::subsystem_names);
  m.def("subsystem",
        py::overload_cast<const lti::StateSpace&, const std::string&>(&linearize::subsystem),
        py::arg("full"), py::arg("name"),
        "A decoupled subsystem by name: 'speed' (u; n), 'steering' (v r psi; delta_r), "
        "'diving' (w q theta z; delta_s).");
  m.def(
      "subsystem",
      py::overload_cast<const lti::StateSpace&, const Names&, const Names&>(&linearize::subsystem),
      py::arg("full"), py::arg("states"), py::arg("inputs"), "Any split, by names.");
  m.def("select_outputs", &linearize::select_outputs, py::arg("sys"), py::arg("outputs"));
}

}  // namespace

// The trajectory as the columns of `keelson simulate --out`: "t", the states, "cmd_<input>".
py::dict columns(const modeling::Trajectory& tr) {
  const auto n = static_cast<py::ssize_t>(tr.size());
  py::dict out;
  out["t"] = py::array_t<double>(n, tr.t.data());
  const auto add = [&](const std::string& name, const std::vector<Eigen::VectorXd>& v, int i) {
    py::array_t<double> a(n);
    auto view = a.mutable_unchecked<1>();
    for (py::ssize_t k = 0; k < n; ++k) view(k) = v[static_cast<std::size_t>(k)][i];
    out[py::str(name)] = a;
  };
  for (std::size_t i = 0; i < tr.state_names.size(); ++i)
    add(tr.state_names[i], tr.x, static_cast<int>(i));
  for (std::size_t i = 0; i < tr.input_names.size(); ++i)
    add("cmd_" + tr.input_names[i], tr.u, static_cast<int>(i));
  return out;
}

void bind_vehicle(py::module_& m) {
  bind_environment(m);
  bind_trim_result(m);
  bind_vehicle_class(m);
  bind_subsystems(m);
}

}  // namespace keelson::python
