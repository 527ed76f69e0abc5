// keelson.StateSpace and the LTI toolbox (keelson/lti/*.hpp): realisation, conversion,
// interconnection, frequency and time responses, norms. Matrices are numpy float64 arrays; names
// are lists of str; frequencies are in rad/s and times in s.
#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>
#include <nlohmann/json.hpp>

#include "bindings.hpp"
#include "convert.hpp"
#include "keelson/common/error.hpp"
#include "keelson/lti/lti.hpp"
#include "keelson/lti/lti_json.hpp"
#include "keelson/lti/norms.hpp"
#include "keelson/lti/transfer_function.hpp"

namespace py = pybind11;
using keelson::lti::StateSpace;

namespace keelson::python {

namespace {

lti::Discretization discretization(const std::string& method) {
  if (method == "zoh") return lti::Discretization::Zoh;
  if (method == "foh") return lti::Discretization::Foh;
  if (method == "tustin") return lti::Discretization::Tustin;
  throw InputError("method '" + method + "': expected 'zoh', 'foh' or 'tustin'");
}

StateSpace make_state_space(Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::MatrixXd C,
                            Eigen::MatrixXd D, double Ts, std::vector<std::string> states,
                            std::vector<std::string> inputs, std::vector<std::string> outputs) {
  StateSpace sys{std::move(A), std::move(B),      std::move(C),      std::move(D),
                 Ts,           std::move(states), std::move(inputs), std::move(outputs)};
  lti::assign_default_names(sys);
  sys.validate();
  return sys;
}

void bind_state_space(py::module_& m) {
  py::class_<StateSpace>(m, "StateSpace",
                         "x' = A x + B u, y = C x + D u (Ts = 0) or x[k+1] = A x[k] + B u[k] "
                         "(sample time Ts > 0 [s]), with a name for every state, input and "
                         "output. Build one with keelson.ss().")
      .def(py::init(&make_state_space), py::arg("A"), py::arg("B"), py::arg("C"), py::arg("D"),
           py::arg("Ts") = 0.0, py::arg("states") = std::vector<std::string>{},
           py::arg("inputs") = std::vector<std::string>{},
           py::arg("outputs") = std::vector<std::string>{},
           "Validated model (InputError naming a mismatched matrix or a non-finite entry); "
           "empty name lists become x1.., u1.., y1...")
      .def_readwrite("A", &StateSpace::A)
      .def_readwrite("B", &StateSpace::B)
      .def_readwrite("C", &StateSpace::C)
      .def_readwrite("D", &StateSpace::D)
      .def_readwrite("Ts", &StateSpace::Ts, "sample time [s]; 0 for continuous time")
      .def_readwrite("states", &StateSpace::states)
      .def_readwrite("inputs", &StateSpace::inputs)
      .def_readwrite("outputs", &StateSpace::outputs)
      .def_property_readonly("num_states", &StateSpace::num_states)
      .def_property_readonly("num_inputs", &StateSpace::num_inputs)
      .def_property_readonly("num_outputs", &StateSpace::num_outputs)
      .def_property_readonly("is_discrete", &StateSpace::is_discrete)
      .def("validate", &StateSpace::validate, py::arg("context") = "state-space model")
      .def(
          "to_json", [](const StateSpace& s) { return lti::to_json(s).dump(); },
          "The state-space JSON of DESIGN.md (what `keelson linearize --out` writes).")
      .def_static(
          "from_json",
          [](const std::string& text, const std::string& context) {
            nlohmann::json j;
            try {
              j = nlohmann::json::parse(text);
            } catch (const nlohmann::json::parse_error& e) {
              throw InputError(context + ": not JSON: " + e.what());
            }
            return lti::lti_from_json(j, context);
          },
          py::arg("text"), py::arg("context") = "<json>",
          "A model from any LTI JSON form keelson reads (state space, transfer function, gain).")
      .def_static(
          "load", [](const std::string& path) { return lti::load_lti_file(path); }, py::arg("path"),
          "A model from an LTI JSON file.");
}

void bind_transfer_functions(py::module_& m) {
  py::class_<lti::TransferFunction>(m, "TransferFunction",
                                    "num(s)/den(s), coefficients in DESCENDING powers of s (z).")
      .def(py::init([](Eigen::VectorXd num, Eigen::VectorXd den, double Ts) {
             return lti::TransferFunction{std::move(num), std::move(den), Ts};
           }),
           py::arg("num"), py::arg("den"), py::arg("Ts") = 0.0)
      .def_readwrite("num", &lti::TransferFunction::num)
      .def_readwrite("den", &lti::TransferFunction::den)
      .def_readwrite("Ts", &lti::TransferFunction::Ts);
  py::class_<lti::TransferMatrix>(m, "TransferMatrix",
                                  "g[i][j]: the TransferFunction from input j to output i.")
      .def_readonly("g", &lti::TransferMatrix::g)
      .def_readonly("inputs", &lti::TransferMatrix::inputs)
      .def_readonly("outputs", &lti::TransferMatrix::outputs)
      .def_readonly("Ts", &lti::TransferMatrix::Ts);
  m.def(
      "ss_tf", [](const lti::TransferFunction& tf) { return lti::ss(tf); }, py::arg("tf"),
      "Balanced controllable canonical realisation of a SISO transfer function.");
  m.def("tf", &lti::tf, py::arg("sys"), "Entry-wise transfer functions of a model.");
}

void bind_analysis(py::module_& m) {
  const auto release = py::call_guard<py::gil_scoped_release>();
  m.def("poles", &lti::poles, py::arg("sys"), release, "Eigenvalues of A.");
  m.def("zeros", &lti::transmission_zeros, py::arg("sys"), release,
        "Invariant zeros of the realisation as given (transmission zeros of minreal(sys)).");
  m.def("dcgain", &lti::dc_gain, py::arg("sys"), release,
        "G(0) (discrete: G(1)); NumericalError at a pole there.");
  m.def("is_stable", &lti::is_stable, py::arg("sys"), py::arg("margin") = 0.0, release);
  m.def("minreal", &lti::minreal, py::arg("sys"), py::arg("tol") = 1e-9, release,
        "Removes uncontrollable, then unobservable states.");
  m.def("ssbal", &lti::ssbal, py::arg("sys"), release);
  m.def(
      "c2d",
      [](const StateSpace& s, double Ts, const std::string& method, double prewarp) {
        return lti::c2d(s, Ts, discretization(method), prewarp);
      },
      py::arg("sys"), py::arg("Ts"), py::arg("method") = "zoh", py::arg("prewarp") = 0.0,
      "Continuous to discrete at sample time Ts [s]: 'zoh', 'foh' or 'tustin' (prewarp "
      "frequency [rad/s]).");
  m.def(
      "d2c",
      [](const StateSpace& s, const std::string& method, double prewarp) {
        return lti::d2c(s, discretization(method), prewarp);
      },
      py::arg("sys"), py::arg("method") = "zoh", py::arg("prewarp") = 0.0);
  m.def("series", &lti::series, py::arg("first"), py::arg("second"), "second * first.");
  m.def("parallel", &lti::parallel, py::arg("a"), py::arg("b"));
  m.def("feedback", &lti::feedback, py::arg("G"), py::arg("K"), py::arg("sign") = -1,
        "u = r + sign K y.");
  m.def("lft", &lti::lft, py::arg("P"), py::arg("K"), py::arg("nmeas"), py::arg("ncon"),
        "Lower LFT; the last ncon inputs of P are controls, its last nmeas outputs measurements.");
}

void bind_responses(py::module_& m) {
  m.def(
      "bode",
      [](const StateSpace& s, const std::vector<double>& w) {
        lti::Bode b;
        {
          py::gil_scoped_release unlocked;
          b = lti::bode(s, w);
        }
        const auto p = s.num_outputs(), q = s.num_inputs();
        py::dict out;
        out["w"] = b.w;
        out["response"] = stack(b.response, p, q);
        out["magnitude"] = stack(b.magnitude, p, q);
        out["phase"] = stack(b.phase, p, q);
        return out;
      },
      py::arg("sys"), py::arg("w"),
      "Frequency response at w [rad/s]: a dict of 'w', 'response' G(jw) (complex, shape "
      "(len(w), outputs, inputs)), 'magnitude' |G| and 'phase' [rad] (unwrapped along w).");
  const auto time_response = [](lti::Response (*f)(const StateSpace&, double, int)) {
    return [f](const StateSpace& s, double t_final, int samples) {
      lti::Response r;
      {
        py::gil_scoped_release unlocked;
        r = f(s, t_final, samples);
      }
      return py::make_tuple(r.t, stack(r.y, s.num_outputs(), s.num_inputs()));
    };
  };
  m.def("step", time_response(&lti::step), py::arg("sys"), py::arg("t_final"), py::arg("samples"),
        "Unit step on each input: (t [s], y of shape (samples, outputs, inputs)).");
  m.def("impulse", time_response(&lti::impulse), py::arg("sys"), py::arg("t_final"),
        py::arg("samples"));
}

void bind_norms(py::module_& m) {
  const auto release = py::call_guard<py::gil_scoped_release>();
  const auto pair = [](const lti::HinfNorm& n) {
    return std::make_pair(n.value, n.peak_frequency);
  };
  m.def(
      "hinfnorm", [pair](const StateSpace& s, double tol) { return pair(lti::hinf_norm(s, tol)); },
      py::arg("sys"), py::arg("rel_tol") = 1e-9, release,
      "(H-infinity norm, peak frequency [rad/s]) of a stable model; NumericalError otherwise.");
  m.def(
      "linfnorm", [pair](const StateSpace& s, double tol) { return pair(lti::linf_norm(s, tol)); },
      py::arg("sys"), py::arg("rel_tol") = 1e-9, release,
      "(L-infinity norm, peak frequency [rad/s]) of any model (inf at a pole on the axis).");
  m.def("h2norm", &lti::h2_norm, py::arg("sys"), release);
  m.def("sigma", &lti::sigma, py::arg("sys"), py::arg("w"), release,
        "Singular values of G(jw), descending; w [rad/s].");
}

}  // namespace

void bind_lti(py::module_& m) {
  bind_state_space(m);
  bind_transfer_functions(m);
  bind_analysis(m);
  bind_responses(m);
  bind_norms(m);
}

}  // namespace keelson::python
