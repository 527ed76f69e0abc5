// keelson/studies/spec_file.hpp: reading design specs (YAML) and the plant they design for.
//
// Every `keelson <design> SPEC.yaml` command (mpc, hinf, tune-pid) reads its plant the same way.
// The `plant:` node is one of
//
//   plant: diving.json                      # SS/TF JSON file, relative to the spec file
//   plant: {A: [[..]], B: [[..]], C: [[..]], D: [[..]], Ts: 0}   # inline SS (or {num, den} TF)
//   plant:                                  # a vehicle at an operating point
//     vehicle: remus100                     # built-in name, or a vehicle YAML (relative path)
//     speed: 1.5                            # U through the water [m/s] (required)
//     depth: 10                             # z [m] (optional)
//     subsystem: diving                     # speed | steering | diving | [state names]
//     inputs: [delta_s]                     # optional: inputs of a custom subsystem
//     outputs: [z]                          # optional: C rows, by state name
//     draw: {index: 3, seed: 1}             # optional: the vehicle's parameters drawn from its
//                                           #   uncertainty section (studies::VehicleSampler)
//
// A vehicle plant is trimmed (linearize/trim.hpp), linearised exactly about the trim and cut to
// the subsystem (linearize/linearization.hpp); without `subsystem` it is the full model.
//
//   const SpecFile spec("design.yaml");                  // InputError if unreadable / not YAML
//   spec.check_keys(spec.root(), {"plant", "Ts"}, "");   // unknown keys name themselves
//   const Plant p = read_plant(spec, spec.root()["plant"]);
//   p.model;        // continuous unless the file gave Ts > 0
//
// Errors are InputError "design.yaml:3: plant.speed: ..." (the line where the YAML node
// starts, when known); a trim that does not exist is a NumericalError with the same prefix.
#pragma once

#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include "keelson/common/error.hpp"
#include "keelson/linearize/trim.hpp"
#include "keelson/lti/state_space.hpp"
#include "keelson/modeling/yaml_input.hpp"
#include "keelson/modeling/yaml_reader.hpp"
#include "keelson/studies/operating_point.hpp"
#include "keelson/synthesis/robustness.hpp"

namespace keelson::studies {

// An InputError that already names the spec file, line and field (never wrapped again).
using SpecError = modeling::YamlError;

// A loaded spec file and the context of its error messages.
class SpecFile {
 public:
  explicit SpecFile(const std::string& path);

  const YAML::Node& root() const { return root_; }
  const std::string& path() const { return reader_.origin(); }
  // `relative` resolved against the spec file's folder (absolute paths unchanged).
  std::string resolve(const std::string& relative) const;

  // The reader of the file's nodes (modeling/yaml_reader.hpp), for reads not listed here.
  const modeling::YamlReader& reader() const { return reader_; }

  // "PATH:LINE: FIELD: message" (no line if the node has no mark, e.g. a missing key).
  SpecError error(const YAML::Node& node, const std::string& field,
                  const std::string& message) const;
  std::string where(const YAML::Node& node, const std::string& field) const;

  // InputError naming the first key of `map` not in `allowed` (and listing the allowed ones);
  // InputError if `map` is not a mapping.
  void check_keys(const YAML::Node& map, const std::set<std::string>& allowed,
                  const std::string& field) const;

  // Typed reads with the field in the message; `node` must be defined. A number outside its
  // field's valid range (modeling/yaml_input.hpp), an integer outside [lo, hi], is refused.
  double number(const YAML::Node& node, const std::string& field,
                const modeling::Range& range = modeling::Range::any()) const;
  int integer(const YAML::Node& node, const std::string& field, int lo = -1'000'000'000,
              int hi = 1'000'000'000) const;
  std::string text(const YAML::Node& node, const std::string& field) const;
  std::vector<std::string> names(const YAML::Node& node, const std::string& field) const;

  // Rethrows a library error from reading `node` as one naming the file, line and field.
  template <typename F>
  auto with_context(const YAML::Node& node, const std::string& field, F&& f) const {
    try {
      return f();
    } catch (const SpecError&) {
      throw;
    } catch (const YAML::Exception& e) {
      throw error(node, field, e.msg);
    } catch (const InputError& e) {
      throw error(node, field, e.what());
    } catch (const NumericalError& e) {
      throw NumericalError(where(node, field) + e.what());
    }
  }

 private:
  modeling::YamlReader reader_;
  YAML::Node root_;
};

// Resource limits of a spec: what a run may cost, estimated from the spec before any work, and
// refused beyond (exit 2). Raised by the spec's own `limits:` key (docs/design-specs.md,
// "Limits"):
//   limits: {memory_mb: 8192, steps: 1e8}
struct ResourceLimits {
  double memory_mb = 2048.0;  // the largest matrix set a design may allocate (estimated)
  double steps = 1e7;         // integration / controller steps of one run
};

// The spec's `limits:` (defaults above for an omitted key); InputError for a bad value.
ResourceLimits read_limits(const SpecFile& spec);

// SpecError "PATH: line L: FIELD: needs about X <unit> (<what>), more than limits.<key> = Y;
// raise limits.<key> to allow it" if `needed` > `limit`.
void check_resource(const SpecFile& spec, const YAML::Node& node, const std::string& field,
                    double needed, double limit, const std::string& key, const std::string& what);

// Estimated memory [MB] of a linear MPC with n states, m inputs, p outputs, horizon N and Nc
// free moves: the condensed Hessian (m Nc)^2 and prediction matrices N (n + p) x m Nc, in
// doubles (Maciejowski 2002, sec. 3.2), which the controller builds for either QP form.
double mpc_memory_mb(double n, double m, double p, double N, double Nc);

// YAML -> JSON (numbers, null, strings, sequences, maps), e.g. to hand an inline model to
// lti::lti_from_json.
nlohmann::json yaml_to_json(const YAML::Node& node);

// An LTI model given as a file name (relative to the spec), a number, a TF/SS mapping or a list
// of TFs (lti_json.hpp); `channels` as in lti::lti_from_json.
lti::StateSpace read_lti(const SpecFile& spec, const YAML::Node& node, const std::string& field,
                         int channels = -1);

struct Plant {
  lti::StateSpace model;
  std::string description;  // e.g. "remus100 at 1.5 m/s, subsystem diving"
  // Set for a vehicle plant: the trim it was linearised about and the vehicle's name.
  std::optional<linearize::TrimResult> trim;
  std::string vehicle;
  std::vector<std::string> trim_state_names, trim_input_names;
  // The vehicle's signals at the trim (units, absolute limits), for the controller files.
  std::optional<VehicleTrim> vehicle_trim;
};

// The `plant:` node of a spec (see the file comment). InputError if missing or malformed.
Plant read_plant(const SpecFile& spec, const YAML::Node& node);

// `controller` (a controller file, e.g. an H-infinity SS or an MPC record) with the
// "operating_point" of a vehicle plant, so that `keelson export` writes it in the vehicle's own
// signals (docs/export.md, "Signals"); unchanged for a plain LTI plant, which has no trim.
// `context` (the file to be written) names it in errors.
nlohmann::json with_operating_point(const Plant& plant, nlohmann::json controller,
                                    const std::string& context);

// {"description":.., "vehicle":.., "trim": {"state": {..}, "input": {..}, "residual_norm":..}}
nlohmann::json plant_json(const Plant& plant);

// Reports shared by the design commands (hinf, margins, tune-pid). JSON has no infinity: an
// infinite margin (e.g. no phase crossover) is written as null.
//   {"gain_margin":..,"gain_margin_db":..,"phase_crossover_frequency":..,"phase_margin_deg":..,
//    "gain_crossover_frequency":..,"delay_margin":..,"disk_margin":..,"disk_gain_margin":[lo, hi],
//    "disk_phase_margin_deg":..,"M_S":..,"M_T":..,"closed_loop_stable":..,
//    "closed_loop_poles":[[re, im],..], "all_crossovers": {"phase": [{"frequency",
//    "gain_margin"}, ..], "gain": [{"frequency", "phase_margin_deg", "delay_margin"}, ..]}}
nlohmann::json margins_json(const synthesis::LoopMargins& m);
std::string margins_text(const synthesis::LoopMargins& m);  // the same, for a person
nlohmann::json poles_json(const Eigen::VectorXcd& poles);   // [[re, im], ..]

}  // namespace keelson::studies
