// The studies (keelson/studies): a design, PID-tuning, identification or sweep study run from its
// spec file, as `keelson design|tune-pid|identify|sweep` run it, with the result as Python values:
// numbers and matrices as numpy, the files' JSON as dicts, trajectories as named columns. A study
// runs with the GIL released; `progress(report)` and `cancelled()` are called with it held.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <cmath>
#include <filesystem>

#include "bindings.hpp"
#include "convert.hpp"
#include "keelson/common/output_folder.hpp"
#include "keelson/studies/design_study.hpp"
#include "keelson/studies/identify_study.hpp"
#include "keelson/studies/sweep_study.hpp"
#include "keelson/studies/tune_pid_study.hpp"

namespace py = pybind11;

namespace keelson::python {

py::object to_python(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

namespace {

// A float as JSON; infinity only as the unbounded side of a bound the export reads null as
// unbounded (null there: u_min, du_min, y_min, an operating point's min, and the max sides,
// terminal_box), every other non-finite number refused by its key path.
nlohmann::json number_of(double x, const std::string& key, const std::string& path) {
  if (std::isfinite(x)) return x;
  const bool lower = key == "u_min" || key == "du_min" || key == "y_min" || key == "min";
  const bool upper =
      key == "u_max" || key == "du_max" || key == "y_max" || key == "max" || key == "terminal_box";
  if ((lower && x < 0.0) || (upper && x > 0.0)) return nullptr;
  throw InputError(path + ": " + py::repr(py::float_(x)).cast<std::string>() +
                   " is not a JSON number (only the unbounded side of a bound may be inf)");
}

// `key` is the nearest dict key above (an entry of a list keeps its list's key).
nlohmann::json json_of(const py::handle& v, const std::string& key, const std::string& path) {
  if (v.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>();
  if (py::isinstance<py::int_>(v)) return v.cast<long long>();
  if (py::isinstance<py::float_>(v)) return number_of(v.cast<double>(), key, path);
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (py::isinstance<py::dict>(v)) {
    nlohmann::json out = nlohmann::json::object();
    for (const auto& [k, item] : v.cast<py::dict>()) {
      if (!py::isinstance<py::str>(k))
        throw InputError(path + ": key " + py::repr(k).cast<std::string>() + " is not a str");
      const std::string name = k.cast<std::string>();
      out[name] = json_of(item, name, path.empty() ? name : path + "." + name);
    }
    return out;
  }
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    nlohmann::json out = nlohmann::json::array();
    std::size_t i = 0;
    for (const auto& item : v)
      out.push_back(json_of(item, key, path + "[" + std::to_string(i++) + "]"));
    return out;
  }
  // numpy arrays and scalars: their Python values (nested lists, int, float, bool).
  if (py::hasattr(v, "tolist") && (py::isinstance<py::array>(v) || py::hasattr(v, "dtype")))
    return json_of(v.attr("tolist")(), key, path);
  throw InputError(path + ": a " + py::str(v.get_type().attr("__name__")).cast<std::string>() +
                   " is not a JSON value (dict, list, str, number, bool, None)");
}

}  // namespace

nlohmann::json from_python(const py::handle& value, const std::string& context) {
  try {
    return json_of(value, "", "");
  } catch (const InputError& e) {
    throw InputError(context + ": " + e.what());
  }
}

py::dict file_bytes(const std::map<std::string, std::string>& files) {
  py::dict out;
  for (const auto& [path, content] : files) out[py::str(path)] = py::bytes(content);
  return out;
}

studies::Progress progress_of(const Report& report, const Cancel& cancelled) {
  studies::Progress p;
  if (report)
    p.report = [report](const studies::ProgressReport& r) {
      py::gil_scoped_acquire locked;
      report(r);
    };
  if (cancelled)
    p.cancelled = [cancelled] {
      py::gil_scoped_acquire locked;
      return cancelled();
    };
  return p;
}

std::vector<std::string> publish(const std::map<std::string, std::string>& files,
                                 const std::string& dir) {
  py::gil_scoped_release unlocked;
  return publish_output_folder(std::filesystem::path(dir), files);
}

namespace {

using studies::DesignStudy;
using studies::DesignStudyResult;

// study.run(progress) without the GIL, the callbacks called with it: every study's `run`.
template <typename Study>
auto run_unlocked(const Study& study, const Report& report, const Cancel& cancelled) {
  const studies::Progress p = progress_of(report, cancelled);
  py::gil_scoped_release unlocked;
  return study.run(p);
}

py::list tracking_of(const studies::ScenarioRun& r) {
  py::list out;
  for (const auto& t : r.tracking)
    out.append(py::dict(py::arg("signal") = t.signal, py::arg("iae") = t.iae,
                        py::arg("ise") = t.ise, py::arg("max_abs_error") = t.max_abs_error,
                        py::arg("overshoot") = t.overshoot,
                        py::arg("settling_time") = t.settling_time));
  return out;
}

py::list inputs_of(const studies::ScenarioRun& r) {
  py::list out;
  for (const auto& u : r.inputs)
    out.append(py::dict(py::arg("input") = u.input, py::arg("rms") = u.rms,
                        py::arg("max_abs") = u.max_abs,
                        py::arg("saturation_time") = u.saturation_time));
  return out;
}

void bind_progress(py::module_& m) {
  using studies::ProgressReport;
  py::class_<ProgressReport>(m, "ProgressReport",
                             "What a running study says as a stage begins (progress= of run).")
      .def_readonly("stage", &ProgressReport::stage, "what begins: 'design lqr', 'case 17', ...")
      .def_readonly("fraction", &ProgressReport::fraction,
                    "share of the study's units of work done, in [0, 1]; nan: not counted")
      .def_readonly("elapsed", &ProgressReport::elapsed, "[s] since the run began")
      .def_readonly("remaining", &ProgressReport::remaining,
                    "[s] estimate of what is left by the rate so far; nan until a unit is done")
      .def("__repr__", [](const ProgressReport& r) {
        return "ProgressReport('" + r.stage + "', fraction=" + std::to_string(r.fraction) +
               ", elapsed=" + std::to_string(r.elapsed) + ")";
      });
}

void bind_design_records(py::module_& m) {
  bind_progress(m);
  using studies::DesignFailure;
  using studies::LoopDesign;
  using studies::ScenarioRun;
  using studies::StudyLoop;
  py::class_<StudyLoop>(m, "StudyLoop", "A loop's plant: continuous, deviations from the trim.")
      .def_readonly("name", &StudyLoop::name)
      .def_readonly("track", &StudyLoop::track, "the state it tracks")
      .def_readonly("plant", &StudyLoop::plant);
  py::class_<LoopDesign>(m, "LoopDesign", "One controller kind designed for one loop.")
      .def_readonly("kind", &LoopDesign::kind)
      .def_readonly("loop", &LoopDesign::loop)
      .def_property_readonly(
          "record", [](const LoopDesign& d) { return to_python(d.record); },
          "controllers/<kind>-<loop>.json, what `keelson export` reads")
      .def_readonly("feedback", &LoopDesign::feedback,
                    "u = -K(y) from the loop's states to its inputs, where linear; else None")
      .def_property_readonly(
          "margins",
          [](const LoopDesign& d) { return d.margins ? to_python(*d.margins) : py::none(); },
          "margins at the plant input (as `keelson margins`), where linear; else None");
  py::class_<DesignFailure>(m, "DesignFailure", "A kind that could not design a loop.")
      .def_readonly("kind", &DesignFailure::kind)
      .def_readonly("loop", &DesignFailure::loop)
      .def_readonly("cause", &DesignFailure::cause);
  py::class_<ScenarioRun>(m, "ScenarioRun", "One kind closed around the nonlinear model.")
      .def_readonly("kind", &ScenarioRun::kind)
      .def_readonly("scenario", &ScenarioRun::scenario)
      .def_property_readonly(
          "tracking", [](const ScenarioRun& r) { return tracking_of(r); },
          "per loop: signal, iae, ise, max_abs_error, overshoot (fraction), "
          "settling_time [s] (SI units of the signal)")
      .def_property_readonly(
          "inputs", [](const ScenarioRun& r) { return inputs_of(r); },
          "per input: input, rms, max_abs (of the deviation from trim), "
          "saturation_time [s]")
      .def_readonly("bound_violation_time", &ScenarioRun::bound_violation_time, "[s]")
      .def_readonly("bound_violation_max", &ScenarioRun::bound_violation_max, "[m]")
      .def_property_readonly(
          "trajectory", [](const ScenarioRun& r) { return columns(r.trajectory); },
          "at the controller samples: t, the states, cmd_<input>")
      .def_readonly("divergence", &ScenarioRun::divergence, "'' unless the run diverged");
}

void bind_design_study(py::module_& m) {
  py::class_<DesignStudyResult>(m, "DesignStudyResult", "A design study's outcome, as data.")
      .def_readonly("vehicle", &DesignStudyResult::vehicle)
      .def_readonly("trim", &DesignStudyResult::trim)
      .def_readonly("loops", &DesignStudyResult::loops)
      .def_readonly("designs", &DesignStudyResult::designs)
      .def_readonly("failures", &DesignStudyResult::failures)
      .def_readonly("runs", &DesignStudyResult::runs)
      .def_readonly("table", &DesignStudyResult::table, "table.md")
      .def_property_readonly("summary",
                             [](const DesignStudyResult& r) { return to_python(r.summary); })
      .def_property_readonly(
          "files", [](const DesignStudyResult& r) { return file_bytes(r.files); },
          "the output folder's files: relative path -> bytes")
      .def("ok", &DesignStudyResult::ok, "every kind designed and no run diverged")
      .def(
          "write",
          [](const DesignStudyResult& r, const std::string& dir) { return publish(r.files, dir); },
          py::arg("out"),
          "Writes the files into the folder `out` as `keelson design --out` does (only a folder "
          "keelson wrote is replaced; InputError otherwise, nothing touched).");
  py::class_<DesignStudy>(m, "DesignStudy",
                          "A design study read from its spec (docs/design-specs.md).")
      .def(py::init<const std::string&, const std::string&>(), py::arg("spec"),
           py::arg("vehicle") = "", "InputError naming the file, line and field.")
      .def("run", &run_unlocked<DesignStudy>, py::arg("progress") = nullptr,
           py::arg("cancelled") = nullptr,
           "Trim, linearise, design every kind, verify on the nonlinear model. Cancelled if "
           "cancelled() returned True.")
      .def_static("default_spec", &DesignStudy::default_spec,
                  "the built-in study (REMUS 100 at 1.5 m/s) as spec text");
}

void bind_tune_pid_study(py::module_& m) {
  using studies::TunePidStudy;
  py::class_<TunePidStudy>(m, "TunePidStudy", "PID tuning from its spec (docs/tune-pid.md).")
      .def(py::init<const std::string&>(), py::arg("spec"))
      .def(
          "run",
          [](const TunePidStudy& s, const Report& progress, const Cancel& cancelled) {
            const studies::TunePidStudyResult r = run_unlocked(s, progress, cancelled);
            py::dict out = to_python(r.to_json());
            out["text"] = r.text;
            return out;
          },
          py::arg("progress") = nullptr, py::arg("cancelled") = nullptr,
          "The `keelson tune-pid --json` object as a dict (controller, loops, mimo, "
          "operating_point) and `text`, the report for a person.");
}

void bind_identify_study(py::module_& m) {
  using studies::IdentifyStudy;
  using studies::IdentifyStudyResult;
  py::class_<IdentifyStudyResult>(m, "IdentifyStudyResult", "An identification's outcome.")
      .def_readonly("method", &IdentifyStudyResult::method)
      .def_readonly("fixed", &IdentifyStudyResult::fixed, "coefficients fixed to identify the rest")
      .def_property_readonly("names", [](const IdentifyStudyResult& r) { return r.estimate.names; })
      .def_property_readonly("values",
                             [](const IdentifyStudyResult& r) { return r.estimate.values; })
      .def_property_readonly(
          "standard_errors",
          [](const IdentifyStudyResult& r) { return r.estimate.standard_errors; })
      .def_property_readonly("correlation",
                             [](const IdentifyStudyResult& r) { return r.estimate.correlation; })
      .def_property_readonly(
          "vehicle_yaml",
          [](const IdentifyStudyResult& r) {
            return r.identified ? py::object(py::str(modeling::vehicle_to_yaml(*r.identified)))
                                : py::none();
          },
          "the identified vehicle file (None for Nomoto)")
      .def_property_readonly(
          "json", [](const IdentifyStudyResult& r) { return to_python(r.json); },
          "`keelson identify --json`")
      .def_readonly("text", &IdentifyStudyResult::text)
      .def_readonly("files", &IdentifyStudyResult::files,
                    "`keelson identify --out DIR`'s files: relative path -> content")
      .def(
          "write",
          [](const IdentifyStudyResult& r) { return studies::write_identified_vehicle(r); },
          "Writes the vehicle to the spec's output: (atomically); returns the path, '' if none.");
  py::class_<IdentifyStudy>(m, "IdentifyStudy", "An identification from its spec.")
      .def(py::init([](const std::string& spec, const std::string& output,
                       const std::string& vehicle, const std::string& priors_from,
                       const std::vector<std::string>& predict) {
             return IdentifyStudy(spec,
                                  studies::SpecOverrides{output, vehicle, priors_from, predict});
           }),
           py::arg("spec"), py::arg("output") = "", py::arg("vehicle") = "",
           py::arg("priors_from") = "", py::arg("predict") = std::vector<std::string>{},
           "The overrides are `keelson identify`'s --output, --vehicle, --priors-from, "
           "--predict.")
      .def("run", &run_unlocked<IdentifyStudy>, py::arg("progress") = nullptr,
           py::arg("cancelled") = nullptr);
}

void bind_sweep_result(py::module_& m) {
  using studies::SweepPoint;
  using studies::SweepStudyResult;
  py::class_<SweepPoint>(m, "SweepPoint", "One case of a sweep: its vehicle sample and world.")
      .def_readonly("index", &SweepPoint::index)
      .def_readonly("sample", &SweepPoint::sample, "the vehicle draw; None: the design vehicle")
      .def_readonly("axes", &SweepPoint::axes,
                    "(axis, value) pairs: current_speed [m/s], current_towards_deg [deg], "
                    "significant_height [m], sea_state, wave_towards_deg [deg], wave_seed");
  py::class_<SweepStudyResult>(m, "SweepStudyResult", py::dynamic_attr(),
                               "A sweep's outcome (docs/sweeps.md).")
      .def_readonly("points", &SweepStudyResult::points)
      .def_property_readonly(
          "records",
          [](const SweepStudyResult& r) {
            py::list out;
            for (const auto& j : r.records) out.append(to_python(j));
            return out;
          },
          "per case, in case order: its metrics")
      .def_readonly("computed", &SweepStudyResult::computed, "cases run")
      .def_readonly("resumed", &SweepStudyResult::resumed, "cases taken from the journal")
      .def_property_readonly(
          "summary", [](const SweepStudyResult& r) { return to_python(r.summary); }, "summary.json")
      .def_readonly("table", &SweepStudyResult::table, "table.md")
      .def_property_readonly(
          "files", [](const SweepStudyResult& r) { return file_bytes(r.files); },
          "summary.json, cases.csv, table.md: name -> bytes")
      .def(
          "write",
          [](const py::object& self, const std::string& dir) {
            const auto& r = self.cast<const SweepStudyResult&>();
            const std::vector<std::string> notes = publish(r.files, dir);
            // As `keelson sweep` once its outputs are published: the journal of the run that
            // gave this result goes (its files by name, the folder if that empties it).
            if (py::hasattr(self, "journal"))
              studies::remove_sweep_journal(self.attr("journal").cast<std::string>(),
                                            r.points.size());
            return notes;
          },
          py::arg("out"),
          "Writes the files into `out` as `keelson sweep --out` does, then removes the journal "
          "the run kept (journal.json and case-K.json by name, the folder if left empty): a "
          "later run with the same journal starts afresh.");
}

void bind_sweep_study(py::module_& m) {
  bind_sweep_result(m);
  using studies::SweepStudy;
  py::class_<SweepStudy>(m, "SweepStudy",
                         "A sweep spec (docs/sweeps.md): a design study's controllers over vehicle "
                         "samples, currents, seas and seeds.")
      .def(py::init<const std::string&>(), py::arg("spec"),
           "InputError naming the file, line and field.")
      .def_property_readonly("points", &SweepStudy::points)
      .def(
          "run",
          [](const SweepStudy& s, int threads, const std::string& journal, bool resume,
             const Report& progress, const Cancel& cancelled) {
            const studies::SweepRunOptions o{threads, journal, resume};
            const studies::Progress p = progress_of(progress, cancelled);
            studies::SweepStudyResult r;
            {
              py::gil_scoped_release unlocked;
              r = s.run(o, p);
            }
            py::object out = py::cast(std::move(r));
            if (!journal.empty()) out.attr("journal") = journal;  // write() removes it
            return out;
          },
          py::arg("threads") = 1, py::arg("journal") = "", py::arg("resume") = false,
          py::arg("progress") = nullptr, py::arg("cancelled") = nullptr,
          "Designs once, runs every case on `threads` threads (the result does not depend on "
          "it). journal: a folder where each finished case is kept (resume=True takes them from "
          "there); '' keeps none; the result's write() removes it. Cancelled if cancelled() "
          "returned "
          "True.")
      .def(
          "run_case",
          [](const SweepStudy& s, std::uint64_t index, const Report& progress,
             const Cancel& cancelled) {
            const studies::Progress p = progress_of(progress, cancelled);
            std::map<std::string, std::string> files;
            {
              py::gil_scoped_release unlocked;
              files = s.run_case(index, p);
            }
            return file_bytes(files);
          },
          py::arg("index"), py::arg("progress") = nullptr, py::arg("cancelled") = nullptr,
          "Case K alone with its trajectories: case.json and runs/<kind>-<scenario>.csv "
          "(`keelson sweep --case K`), name -> bytes.");
}

}  // namespace

void bind_studies(py::module_& m) {
  py::register_exception<studies::Cancelled>(m, "Cancelled", PyExc_RuntimeError);
  bind_design_records(m);
  bind_design_study(m);
  bind_tune_pid_study(m);
  bind_identify_study(m);
  bind_sweep_study(m);
}

}  // namespace keelson::python
