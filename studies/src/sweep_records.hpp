// A sweep case's record (its metrics as JSON, what the journal holds), the journal, and the
// outputs made from the records (sweep_study.hpp).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "keelson/studies/sweep_study.hpp"
#include "sweep_plan.hpp"

namespace keelson::studies::detail {

// {"case", "sample", "axes": {..}, "failure": null | text, "runs": [{"controller", "scenario",
// "diverged": null | text, "tracking": [{"signal", "iae", "max_abs_error", "overshoot"}],
// "bound_violation_time"}]}; a number that is not finite is null.
nlohmann::json case_record(const SweepPoint& point, const std::vector<ScenarioRun>& runs,
                           const std::string& failure);

// The journal of one sweep: journal.json (the spec hash and the case count) and case-K.json per
// finished case, each written atomically (common/atomic_file.hpp), so a killed run leaves whole
// records or none.
class SweepJournal {
 public:
  // `folder` empty: no journal. InputError for a journal that exists without `resume`, one of
  // another spec, or a record that is malformed or not of its case.
  SweepJournal(std::filesystem::path folder, const std::string& hash,
               const std::vector<SweepPoint>& points, bool resume);
  // The records found (resume), by case index.
  const std::map<std::uint64_t, nlohmann::json>& found() const { return found_; }
  void record(std::uint64_t index, const nlohmann::json& record) const;

 private:
  std::filesystem::path folder_;
  std::map<std::uint64_t, nlohmann::json> found_;
};

// The statistics and files of a finished sweep, from its records in case order.
struct SweepOutputs {
  nlohmann::json summary;
  std::string table, cases_csv;
  std::vector<SweepRequirementResult> requirements;
};
SweepOutputs sweep_outputs(const SweepPlan& plan, const std::string& spec_path,
                           const std::string& hash, const std::vector<SweepPoint>& points,
                           const std::vector<nlohmann::json>& records,
                           const std::optional<SampleSet>& samples);

}  // namespace keelson::studies::detail
