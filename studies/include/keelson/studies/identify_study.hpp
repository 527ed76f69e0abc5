// keelson/studies/identify_study.hpp: identification as a library call, the study behind
// `keelson identify`.
//
// A spec names the model template, the free coefficients, the data files with their descriptions,
// and the method; running it fits, checks identifiability, and returns the estimate and the
// identified vehicle (only when every free coefficient is identifiable or fixed on request). The
// caller writes the vehicle where the spec's `output:` says (write_identified_vehicle):
//
//   const keelson::studies::IdentifyStudyResult r = keelson::studies::IdentifyStudy(spec).run();
//   r.estimate.values, r.estimate.standard_errors, r.estimate.correlation;
//   keelson::studies::write_identified_vehicle(r);  // to the spec's output:, if it names one
//
//   vehicle: ../templates/kvlcc2-3dof.yaml    # a built-in name or a path (relative to the spec)
//   method: captive                           # captive | output-error | nomoto
//   free: [Yv, Yvvv, Nv, Nvvv]
//   output: kvlcc2-fitted.yaml                # relative to the spec; omit to write nothing
//   loss: none                                # captive: none | huber | cauchy (loss_scale: 1)
//   fix_unidentifiable: false                 # true: fix implicated ones until identifiable
//   data:
//     - file: /path/captive.csv
//       select: {column: "test type", value: "drift angle"}
//       reference_length: 7.0                 # for primed columns (with rho and speed_signal)
//       rho: 1000
//       columns:                              # signal: {column | index, unit, scale, offset,
//         U: {column: "Speed(m/s)"}           #          normalisation: force_primed | ...}
//         beta: {column: "beta(deg)", unit: deg}
//         Y: {column: "Y'", normalisation: force_primed}
//
// Captive rows give the state by state names (u, v, r, ...) or by U and drift angle beta
// (u = U cos beta, v = -U sin beta, the SNAME/MMG beta = atan(-v/u)); inputs by input names;
// forces by X Y Z K M N. Output-error data files are time series (delimiter, skip_lines, header,
// time) with optional preprocessing (resample: dt, velocities: {window: s} for u v r from x y psi,
// trim_start: s) and the options measured, segment_samples, substeps, sigma, start, bounds,
// priors ({name: {mean, standard_deviation}}), priors_from (a vehicle file with standard errors,
// e.g. the output of a captive spec: every free coefficient with a standard error there gets the
// prior value +- prior_scale x standard error; explicit priors override), max_iterations;
// velocities may name the body-axis point the track x, y belongs to (reference_point: [x, y] m,
// default the origin); `predict:` lists further data
// files that are simulated with the identified model and scored (RMSE, R^2). Nomoto: time series
// with delta_r and r (or psi), start: [K, T] or [K, T1, T2, T3].
//
// The result's `files` are what `keelson identify --out DIR` publishes: report.txt, report.json
// and, for output error, the open-loop trajectory of every fitted run (fit/NAME.csv) and every
// predicted run (predict/NAME.csv), simulated from its first sample with its recorded inputs:
// header "t,<states>,cmd_<inputs>,measured_<recorded states>" (t the data's time column). NAME
// is the run's label (its `name:`, free text, or its file's stem) with every character outside
// [A-Za-z0-9_.+-] made '_' ("run_" before one still refused); a clash in one folder gets "_2",
// "_3", .... A run whose open-loop simulation diverges is reported ("diverged") without a file.
//
// Every unknown key is an error naming the spec file and the key.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include "keelson/identification/estimate.hpp"
#include "keelson/identification/output_error.hpp"
#include "keelson/modeling/vehicle.hpp"
#include "keelson/studies/progress.hpp"

namespace keelson::studies {

struct IdentifyStudyResult {
  std::string method, vehicle;        // "captive" | "output-error" | "nomoto"; template name
  identification::Estimate estimate;  // values, standard errors, correlation, warnings
  std::vector<std::string> fixed;     // coefficients fixed to make the rest identifiable
  std::vector<identification::ChannelMetrics> channels;  // fit per channel (RMSE, R^2)
  struct Prediction {
    std::string trial;
    std::vector<identification::ChannelMetrics> channels;
  };
  std::vector<Prediction> predictions;          // `predict:` trials simulated with the fit
  std::optional<modeling::Vehicle> identified;  // the fitted vehicle (none for Nomoto)
  std::string output_path;                      // the spec's output: resolved; empty: write nothing
  nlohmann::json json;                          // keelson identify --json (without "output")
  std::string text;                             // the report for a person
  std::map<std::string, std::string> files;     // relative path -> content (see above)
};

// Spec keys given on the command line instead (`keelson identify SPEC --output F --vehicle V
// --priors-from P --predict FILE`): paths relative to the working directory, so that one spec
// serves several studies without writing into the folder it lives in.
//
// `predict` adds held-out runs after the spec's `predict:` list (output error only). A FILE
// ending in .yaml or .yml is one data entry (the keys of a `data:` entry; its `file:` relative to
// the entry file). Any other FILE is a data file read as the spec's data entries read theirs: their
// keys other than file and name must then be the same in every entry, else it is refused as
// ambiguous, naming the entries that differ. Its trial name is FILE as given.
struct SpecOverrides {
  std::string output, vehicle, priors_from;  // empty: as the spec says
  std::vector<std::string> predict;          // held-out runs added to predict:
};

class IdentifyStudy {
 public:
  // Reads the spec; InputError for an unreadable file or an unknown key.
  explicit IdentifyStudy(const std::string& spec_path, const SpecOverrides& overrides = {});

  // InputError for bad specs or data; NumericalError when the fit fails or a free coefficient is
  // unidentifiable (the message names them); Cancelled.
  IdentifyStudyResult run(const Progress& progress = {}) const;

  // Where the identified vehicle goes (the spec's output: or SpecOverrides::output, resolved);
  // "" for none. Known before run(), so that a caller can refuse a place it must not write.
  std::string output_path() const;

 private:
  std::string spec_path_;
  YAML::Node root_;
  std::vector<std::string> predict_;  // SpecOverrides::predict
};

// Writes r.identified to r.output_path (atomically: keelson/common/atomic_file.hpp) and returns
// the path; "" (nothing written) when the spec names no output or the method has no vehicle.
std::string write_identified_vehicle(const IdentifyStudyResult& r);

}  // namespace keelson::studies
