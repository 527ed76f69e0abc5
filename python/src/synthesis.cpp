// Riccati equations, LQR / Kalman / LQG and H-infinity synthesis (keelson/synthesis). Weights and
// covariances are numpy matrices; plants are keelson.StateSpace. Long solves release the GIL.
#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "keelson/synthesis/hinf.hpp"
#include "keelson/synthesis/lqr.hpp"
#include "keelson/synthesis/riccati.hpp"

namespace py = pybind11;
using Eigen::MatrixXd;
using keelson::lti::StateSpace;

namespace keelson::python {
namespace {

void bind_riccati(py::module_& m) {
  using synthesis::RiccatiSolution;
  py::class_<RiccatiSolution>(m, "RiccatiSolution",
                              "Stabilising solution X of an algebraic Riccati equation, the "
                              "gain K (u = -K x) and the eigenvalues of A - B K.")
      .def_readonly("X", &RiccatiSolution::X)
      .def_readonly("K", &RiccatiSolution::K)
      .def_readonly("closed_loop_eigenvalues", &RiccatiSolution::closed_loop_eigenvalues)
      .def_readonly("relative_residual", &RiccatiSolution::relative_residual)
      .def_readonly("refinement_steps", &RiccatiSolution::refinement_steps);
  const auto release = py::call_guard<py::gil_scoped_release>();
  m.def(
      "care",
      [](const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
         const MatrixXd& S) { return synthesis::care(A, B, Q, R, S); },
      py::arg("A"), py::arg("B"), py::arg("Q"), py::arg("R"), py::arg("S") = MatrixXd(), release,
      "A'X + XA - (XB + S) R^-1 (B'X + S') + Q = 0; NumericalError unless a stabilising "
      "solution is found (the reason by name).");
  m.def(
      "dare",
      [](const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
         const MatrixXd& S) { return synthesis::dare(A, B, Q, R, S); },
      py::arg("A"), py::arg("B"), py::arg("Q"), py::arg("R"), py::arg("S") = MatrixXd(), release,
      "The discrete-time Riccati equation; as care.");
}

void bind_lqr(py::module_& m) {
  using synthesis::KalmanFilter;
  using synthesis::LqrDesign;
  py::class_<LqrDesign>(m, "LqrDesign", "u = -K x; X the Riccati solution (cost-to-go x'X x).")
      .def_readonly("K", &LqrDesign::K)
      .def_readonly("X", &LqrDesign::X)
      .def_readonly("closed_loop_poles", &LqrDesign::closed_loop_poles)
      .def_readonly("relative_residual", &LqrDesign::relative_residual);
  py::class_<KalmanFilter>(m, "KalmanFilter", "Estimator gain L, error covariance P.")
      .def_readonly("L", &KalmanFilter::L)
      .def_readonly("P", &KalmanFilter::P)
      .def_readonly("estimator_poles", &KalmanFilter::estimator_poles);
  const auto release = py::call_guard<py::gil_scoped_release>();
  m.def("lqr", &synthesis::lqr, py::arg("plant"), py::arg("Q"), py::arg("R"),
        py::arg("N") = MatrixXd(), release,
        "Minimises the integral (Ts = 0) or sum (Ts > 0) of x'Qx + u'Ru + 2x'Nu.");
  m.def("lqe", &synthesis::lqe, py::arg("plant"), py::arg("G"), py::arg("Qn"), py::arg("Rn"),
        py::arg("Nn") = MatrixXd(), release,
        "Steady-state Kalman gain for x' = Ax + Bu + Gw, y = Cx + Du + v, E[ww'] = Qn, "
        "E[vv'] = Rn (discrete: the one-step predictor form).");
  m.def("lqg", &synthesis::lqg, py::arg("plant"), py::arg("K"), py::arg("L"), release,
        "The observer-based controller y -> u (u = -K x_hat).");
  m.def("with_integrators", &synthesis::with_integrators, py::arg("plant"), py::arg("outputs"),
        "The plant with one integrator state 'int_<output>' per listed output index.");
}

synthesis::HinfOptions hinf_options(double relative_tolerance, double plant_pole_shift) {
  synthesis::HinfOptions o;
  o.relative_tolerance = relative_tolerance;
  o.plant_pole_shift = plant_pole_shift;
  return o;
}

void bind_hinf(py::module_& m) {
  using synthesis::HinfDesign;
  py::class_<HinfDesign>(m, "HinfDesign", "An H-infinity controller and its closed loop.")
      .def_readonly("controller", &HinfDesign::controller, "u = K y")
      .def_readonly("gamma", &HinfDesign::gamma, "closed-loop H-infinity norm, recomputed")
      .def_readonly("gamma_design", &HinfDesign::gamma_design)
      .def_readonly("gamma_lower", &HinfDesign::gamma_lower)
      .def_readonly("iterations", &HinfDesign::iterations)
      .def_readonly("closed_loop_poles", &HinfDesign::closed_loop_poles)
      .def_readonly("closed_loop", &HinfDesign::closed_loop, "lft(P, K): w -> z")
      .def_readonly("notes", &HinfDesign::notes);
  m.def(
      "hinfsyn",
      [](const StateSpace& P, int nmeas, int ncon, double tol) {
        py::gil_scoped_release unlocked;
        return synthesis::hinfsyn(P, nmeas, ncon, hinf_options(tol, 0.0));
      },
      py::arg("P"), py::arg("nmeas"), py::arg("ncon"), py::arg("relative_tolerance") = 1e-3,
      "Gamma iteration on the general plant P (last nmeas outputs measured, last ncon inputs "
      "controlled).");
  m.def(
      "mixsyn",
      [](const StateSpace& G, const std::optional<StateSpace>& Ws,
         const std::optional<StateSpace>& Wu, const std::optional<StateSpace>& Wt, double tol,
         double shift) {
        py::gil_scoped_release unlocked;
        return synthesis::mixsyn(G, Ws ? &*Ws : nullptr, Wu ? &*Wu : nullptr, Wt ? &*Wt : nullptr,
                                 hinf_options(tol, shift));
      },
      py::arg("G"), py::arg("Ws") = std::nullopt, py::arg("Wu") = std::nullopt,
      py::arg("Wt") = std::nullopt, py::arg("relative_tolerance") = 1e-3,
      py::arg("plant_pole_shift") = 0.0,
      "Mixed sensitivity: minimises ||[Ws S; Wu K S; Wt T]||_inf; controller input e = r - y.");
  m.def("performance_weight", &synthesis::performance_weight, py::arg("M_S"), py::arg("w_BS"),
        py::arg("A_S"), py::arg("order") = 1,
        "W_S = (s/M_S + w_BS)/(s + w_BS A_S) (Skogestad & Postlethwaite 2005 eq. 2.105); w_BS "
        "[rad/s].");
  m.def("complementary_weight", &synthesis::complementary_weight, py::arg("M_T"), py::arg("w_BT"),
        py::arg("A_T"), py::arg("order") = 1);
  m.def("effort_weight", &synthesis::effort_weight, py::arg("max_gain"));
}

}  // namespace

void bind_synthesis(py::module_& m) {
  bind_riccati(m);
  bind_lqr(m);
  bind_hinf(m);
}

}  // namespace keelson::python
