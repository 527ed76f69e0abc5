// Identification fits as functions (keelson/identification) and the export of controller records
// as dependency-free C++ (keelson/export): the fits take numpy arrays and return an Estimate
// (values, standard errors, correlation and covariance); export takes a controller record (a dict
// or a JSON file's path) and gives the files `keelson export` writes, byte for byte, written
// through the safe output folder. Fits and exports run without the GIL.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "bindings.hpp"
#include "convert.hpp"
#include "keelson/common/error.hpp"
#include "keelson/common/json_file.hpp"
#include "keelson/export/export.hpp"
#include "keelson/identification/data.hpp"
#include "keelson/identification/estimate.hpp"
#include "keelson/identification/nomoto.hpp"
#include "keelson/identification/pmm.hpp"

namespace py = pybind11;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace keelson::python {
namespace {

namespace id = identification;
namespace ex = exporting;

void bind_estimate(py::module_& m) {
  using id::Estimate;
  py::class_<Estimate>(m, "Estimate",
                       "Fitted coefficients: values, standard errors (inf where the data do not "
                       "determine a coefficient), correlation, covariance, in the units of the "
                       "coefficients.")
      .def_readonly("names", &Estimate::names)
      .def_readonly("values", &Estimate::values)
      .def_readonly("standard_errors", &Estimate::standard_errors)
      .def_readonly("correlation", &Estimate::correlation)
      .def_property_readonly(
          "covariance",
          [](const Estimate& e) {
            const VectorXd& s = e.standard_errors;
            return MatrixXd(s.asDiagonal() * e.correlation * s.asDiagonal());
          },
          "se_i se_j corr_ij")
      .def_readonly("condition_number", &Estimate::condition_number,
                    "of the column-scaled Jacobian")
      .def_readonly("unidentifiable", &Estimate::unidentifiable)
      .def_readonly("warnings", &Estimate::warnings)
      .def_readonly("observations", &Estimate::observations)
      .def_readonly("residual_rms", &Estimate::residual_rms, "of the weighted residuals")
      .def("identifiable", &Estimate::identifiable)
      .def("to_json", [](const Estimate& e) { return to_python(e.to_json()); });
}

void bind_fits(py::module_& m) {
  const auto release = py::call_guard<py::gil_scoped_release>();
  m.def(
      "linear_regression",
      [](const MatrixXd& A, const VectorXd& b, const std::vector<std::string>& names,
         const std::string& loss, double loss_scale) {
        const id::Loss l = choice<id::Loss>("loss", loss,
                                            {{"none", id::Loss::kNone},
                                             {"huber", id::Loss::kHuber},
                                             {"cauchy", id::Loss::kCauchy}});
        py::gil_scoped_release unlocked;
        return id::solve_linear_regression(A, b, names, l, loss_scale);
      },
      py::arg("A"), py::arg("b"), py::arg("names"), py::arg("loss") = "none",
      py::arg("loss_scale") = 1.0,
      "b ~ A c, c named by `names` (a column each): covariance s^2 (A'A)^-1, s^2 = |r|^2/(m - p); "
      "loss 'huber' or 'cauchy' (scale in b's unit) for outliers. The fit of captive (PMM, "
      "rotating-arm) tables linear in the coefficients.");
  py::class_<id::PureSwayDerivatives>(m, "PureSwayDerivatives", "Y [N], N [N m] per v, v_dot.")
      .def_readonly("Y_v", &id::PureSwayDerivatives::Y_v)
      .def_readonly("Y_vdot", &id::PureSwayDerivatives::Y_vdot)
      .def_readonly("N_v", &id::PureSwayDerivatives::N_v)
      .def_readonly("N_vdot", &id::PureSwayDerivatives::N_vdot);
  py::class_<id::PureYawDerivatives>(m, "PureYawDerivatives", "Y [N], N [N m] per r, r_dot.")
      .def_readonly("Y_r", &id::PureYawDerivatives::Y_r)
      .def_readonly("Y_rdot", &id::PureYawDerivatives::Y_rdot)
      .def_readonly("N_r", &id::PureYawDerivatives::N_r)
      .def_readonly("N_rdot", &id::PureYawDerivatives::N_rdot);
  m.def("pmm_pure_sway", &id::pure_sway, py::arg("t"), py::arg("Y"), py::arg("N"), py::arg("y0"),
        py::arg("omega"), release,
        "Linear derivatives from a pure-sway PMM record y = -y0 sin(omega t): t [s] uniform over "
        "whole periods, hydrodynamic Y [N] and N [N m], y0 [m], omega [rad/s] (Browning 1990).");
  m.def("pmm_pure_yaw", &id::pure_yaw, py::arg("t"), py::arg("Y"), py::arg("N"), py::arg("psi0"),
        py::arg("omega"), release,
        "As pmm_pure_sway for pure yaw psi = psi0 sin(omega t), psi0 [rad].");
  m.def(
      "fit_nomoto",
      [](const std::vector<std::tuple<double, VectorXd, VectorXd>>& runs,
         const std::vector<double>& start) {
        std::vector<id::SteeringRun> rs;
        for (const auto& [dt, delta, r] : runs) rs.push_back({dt, delta, r});
        py::gil_scoped_release unlocked;
        return id::fit_nomoto(rs, start);
      },
      py::arg("runs"), py::arg("start"),
      "Nomoto steering model by output error on the yaw rate: runs [(dt [s], delta [rad], "
      "r [rad/s]), ...]; start [K, T] (first order) or [K, T1, T2, T3] (second order, gains "
      "[1/s], times [s]). residual_rms is the yaw-rate RMSE [rad/s].");
}

// A column of read_table from its dict: signal, column or index, unit, scale, offset (others
// refused by name: a misspelt key must not leave a unit unconverted).
id::ColumnDescription column_of(const py::dict& d) {
  id::ColumnDescription c;
  for (const auto& [key, value] : d) {
    const std::string k = py::str(key);
    const std::string option = "read_table: columns: " + k;
    if (k == "signal")
      c.signal = as<std::string>(value, option);
    else if (k == "column")
      c.column = as<std::string>(value, option);
    else if (k == "index")
      c.index = as<int>(value, option);
    else if (k == "unit")
      c.unit = as<std::string>(value, option);
    else if (k == "scale")
      c.scale = as<double>(value, option);
    else if (k == "offset")
      c.offset = as<double>(value, option);
    else
      throw InputError("read_table: columns: unknown key '" + k + "'");
  }
  if (c.signal.empty()) throw InputError("read_table: columns: every column needs a 'signal'");
  return c;
}

void bind_read_table(py::module_& m) {
  m.def(
      "read_table",
      [](const std::string& path, const std::vector<py::dict>& columns,
         const std::string& delimiter, const std::string& time, int skip_lines, bool header,
         const std::string& select_column, const std::string& select_value) {
        id::DataDescription d;
        for (const auto& c : columns) d.columns.push_back(column_of(c));
        d.delimiter = delimiter;
        d.time = time;
        d.skip_lines = skip_lines;
        d.header = header;
        d.select_column = select_column;
        d.select_value = select_value;
        id::Table t;
        {
          py::gil_scoped_release unlocked;
          t = id::read_table(path, d);
        }
        py::dict out;
        for (std::size_t i = 0; i < t.names.size(); ++i)
          out[py::str(t.names[i])] = VectorXd(t.values.col(static_cast<Eigen::Index>(i)));
        return out;
      },
      py::arg("path"), py::arg("columns"), py::arg("delimiter") = ",", py::arg("time") = "",
      py::arg("skip_lines") = 0, py::arg("header") = true, py::arg("select_column") = "",
      py::arg("select_value") = "",
      "A towing-tank table or trial log (CSV, whitespace text or .mat) as SI signals: name -> "
      "array. columns: [{signal, column (header name) or index (1-based), unit (deg, rpm, kN, "
      "...), scale, offset}]; time: the signal that is time (checked increasing, no gaps); "
      "select_column/select_value keep the rows of one test. InputError naming file, line and "
      "column for a bad value.");
}

// A record given as a dict (context "record") or as a JSON file's path (read and named by it).
std::pair<nlohmann::json, std::string> record_of(const py::handle& record) {
  if (py::isinstance<py::str>(record)) {
    const std::string path = record.cast<std::string>();
    return {read_json_file(path), path};
  }
  return {from_python(record), "record"};
}

ex::ExportOptions export_options(const std::string& name_space, const std::string& scalar) {
  ex::ExportOptions o;
  o.name_space = name_space;
  o.scalar = scalar;
  return o;
}

// The export's files in their order, and its report.
struct Exported {
  std::map<std::string, std::string> files;
  std::vector<std::string> order;
  nlohmann::json report;
};

Exported exported(const ex::ExportResult& r) {
  Exported e;
  for (const auto& f : r.files) {
    e.files[f.name] = f.content;
    e.order.push_back(f.name);
  }
  e.report = r.report;
  return e;
}

void bind_export_controller(py::module_& m) {
  m.def(
      "export_controller",
      [](const py::handle& record, const std::string& name_space, const std::string& scalar,
         double Ts, const std::string& discretisation, double prewarp, const std::string& windup,
         const std::map<std::string, double>& u_min, const std::map<std::string, double>& u_max,
         bool hil) {
        const auto [j, context] = record_of(record);
        ex::ExportOptions o = export_options(name_space, scalar);
        o.discretisation =
            ex::discretisation_named(Ts, discretisation, prewarp, "Ts", "discretisation");
        o.discretisation.anti_windup_option = "anti_windup";
        o.anti_windup = ex::anti_windup_named(windup, "anti_windup");
        o.bounds_option = "u_min/u_max";
        o.u_min = u_min;
        o.u_max = u_max;
        o.hil = hil;
        py::gil_scoped_release unlocked;
        return exported(ex::export_controller(j, context, o));
      },
      py::arg("record"), py::arg("namespace") = "keelson_controller", py::arg("scalar") = "double",
      py::arg("Ts") = 0.0, py::arg("discretisation") = "tustin", py::arg("prewarp") = -1.0,
      py::arg("anti_windup") = "auto", py::arg("u_min") = std::map<std::string, double>(),
      py::arg("u_max") = std::map<std::string, double>(), py::arg("hil") = false,
      "A controller record (a dict, or the path of its JSON file) as the files `keelson export` "
      "writes: NAME.hpp, NAME_selftest.cpp[, NAME_autopilot.cpp], NAME_export.json. Ts [s] for "
      "a continuous controller, prewarp [rad/s] (-1: the file's crossover, 0: none). u_min/u_max: "
      "limits by output name in the header's coordinates: deviations from the trim for a "
      "record without an operating_point (as its own u_min/u_max), ABSOLUTE values when it has "
      "one (the export subtracts the trim; the record's own u_min/u_max stay deviations). "
      "InputError naming the file (or 'record') and field.");
  m.def(
      "export_allocation",
      [](const std::vector<py::object>& records, const std::string& name_space,
         const std::string& scalar) {
        std::vector<std::pair<nlohmann::json, std::string>> files;
        for (const auto& r : records) files.push_back(record_of(r));
        const ex::ExportOptions o = export_options(name_space, scalar);
        py::gil_scoped_release unlocked;
        ex::ExportResult r;
        r.files = {ex::export_allocation(files, o)};
        return exported(r);
      },
      py::arg("records"), py::arg("namespace") = "keelson_allocation", py::arg("scalar") = "double",
      "NAME.hpp mapping the virtual commands of loops on virtual inputs (records: dicts or JSON "
      "paths) to the actuators' absolute commands, as `keelson export --allocation`.");
}

void bind_export(py::module_& m) {
  py::class_<Exported>(m, "Exported", "Generated files and the export's report.")
      .def_property_readonly(
          "files", [](const Exported& e) { return file_bytes(e.files); }, "name -> bytes")
      .def_readonly("names", &Exported::order, "header first")
      .def_property_readonly(
          "report", [](const Exported& e) { return to_python(e.report); },
          "NAME_export.json as a dict (None for an allocation)")
      .def(
          "write", [](const Exported& e, const std::string& dir) { return publish(e.files, dir); },
          py::arg("out"),
          "Writes the files into the folder `out` through the output folder of the keelson "
          "commands: a new folder, or one keelson wrote, is replaced whole; any other existing "
          "path is refused (InputError) and nothing is touched. Returns notes on leftovers.");
  bind_export_controller(m);
}

}  // namespace

void bind_identify_export(py::module_& m) {
  bind_estimate(m);
  bind_fits(m);
  bind_read_table(m);
  bind_export(m);
}

}  // namespace keelson::python
