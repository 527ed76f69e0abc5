// keelson/studies/sweep_study.hpp: a Monte Carlo sweep as a library call: the designed controllers
// of a design study closed around sampled vehicles (docs/uncertainty.md, "Sweeps").
//
//   namespace st = keelson::studies;
//   const st::StudyDesigns designs = st::DesignStudy("design.yaml").design();
//   const st::VehicleSampler sampler(keelson::modeling::load_vehicle("fit.yaml"), {});
//   st::SweepOptions options;
//   options.count = 1000;
//   options.threads = 2;
//   const st::SweepResult r = st::run_sweep(designs, sampler, options);
//   r.metrics[0].percentiles, r.metrics[0].mean;  // per kind, scenario, loop and metric
//   r.violations[0].probability.upper;            // Clopper-Pearson
//
// The cases are the accepted draws first .. first + count - 1 of the sampler (rejected draws are
// counted in `samples`, not run). Each case runs every kind in every scenario on its own model,
// controller instances and environment; cases are spread over `threads` worker threads and
// gathered in sample order, so the result is identical for any number of threads. A case whose run
// diverges (a NumericalError, or a run flagged by verification::divergence) is kept with its
// message and counts as a violation ("diverged"); its figures are left out of the metrics.
// Violations per kind and scenario: "diverged", and "depth_bounds" (time outside the scenario's
// depth bounds > 0, or diverged).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "keelson/studies/design_study.hpp"
#include "keelson/studies/statistics.hpp"
#include "keelson/studies/vehicle_sampler.hpp"

namespace keelson::studies {

struct SweepOptions {
  std::uint64_t first = 0, count = 100;  // sample indices drawn
  int threads = 1;
  double confidence = 0.95;                             // of every interval
  std::vector<double> percentiles = {0.05, 0.5, 0.95};  // as fractions
};

struct SweepCase {
  std::uint64_t sample = 0;
  std::vector<ScenarioRun> runs;  // StudyDesigns::run order; empty if `failure`
  std::string failure;            // the NumericalError of a diverged run
};

// One metric of one loop of one kind in one scenario over the cases that did not diverge.
struct SweepMetric {
  std::string kind, scenario, signal, metric;  // metric: "iae", "max_abs_error"
  std::vector<double> values;                  // in case order
  std::vector<double> percentiles;             // at SweepOptions::percentiles
  MeanInterval mean;                           // n = 0 when fewer than 2 values
};

struct SweepViolation {
  std::string kind, scenario, what;  // what: "diverged" | "depth_bounds"
  ProportionInterval probability;    // of the cases run
};

struct SweepResult {
  SampleSet samples;  // every draw, with the rejections
  std::vector<SweepCase> cases;
  std::vector<SweepMetric> metrics;
  std::vector<SweepViolation> violations;
  nlohmann::json json;  // samples, metrics and violations (not the cases)
};

// InputError: count 0, threads < 1, an option outside its range, or threads > 1 with the nmpc
// kind (its instances share one Ipopt application).
SweepResult run_sweep(const StudyDesigns& designs, const VehicleSampler& sampler,
                      const SweepOptions& options);

// ---------------------------------------------------------------------------------------------
// SweepStudy: a sweep spec (docs/sweeps.md) as a library call, what `keelson sweep` runs.
//
//   const keelson::studies::SweepStudy study("sweep.yaml");  // InputError: FILE:LINE: FIELD
//   keelson::studies::SweepRunOptions options;
//   options.threads = 2;
//   options.journal = ".out.keelson-sweep-journal";  // resume: the finished cases are kept there
//   const keelson::studies::SweepStudyResult r = study.run(options, progress);
//   r.files;  // summary.json, cases.csv, table.md: path -> content
//
// The cases are the product of the vehicle samples (the accepted draws of the sampler, or the
// design vehicle alone), the listed values of the axes, and `random.count` random draws of the
// random axes, case K = (sample s, grid point g, draw m) with m fastest, then g (the last axis in
// kSweepAxes order fastest), then s. The controllers are those the design spec designs once, at
// its operating point (gain scheduling is not part of a sweep): every case verifies them there.
// Each case's record (its metrics) goes to the journal as it finishes, one file per case written
// atomically; the outputs are made from the records only, in case order, so they are
// byte-identical for any thread count and for a run resumed from its journal.

// The environment axes, in the order of the case index (the last fastest).
inline const std::vector<std::string>& sweep_axes() {
  static const std::vector<std::string> axes = {"current_speed",      "current_towards_deg",
                                                "significant_height", "sea_state",
                                                "wave_towards_deg",   "wave_seed"};
  return axes;
}

// One case: its vehicle sample (none: the design vehicle) and its world.
struct SweepPoint {
  std::uint64_t index = 0;
  std::optional<std::uint64_t> sample;
  std::vector<std::pair<std::string, double>> axes;  // sweep_axes() order, the given ones
  RunConditions conditions;
};

// `metric` (iae | max_abs_error | overshoot of `signal`, or bound_violation_time) <= `max` in
// every run of the matching kinds and scenarios (empty: all); a diverged run violates it.
struct SweepRequirement {
  std::string kind, scenario, signal, metric;
  double max = 0.0;
  std::string text;  // "lqr short max_abs_error psi <= 0.1"
};

class SweepProcesses;

struct SweepRunOptions {
  int threads = 1;
  std::string journal;  // folder of the finished cases; empty: none (nothing is resumable)
  bool resume = false;  // take the journal's cases instead of running them again
  // Rank 0 of an MPI job of several processes: the other ranks run cases too, while `threads`
  // threads of this process compute beside them (0: this process only hands out and records).
  SweepProcesses* processes = nullptr;
};

struct SweepRequirementResult {
  SweepRequirement requirement;
  std::string kind, scenario;  // one row per matching kind and scenario
  ProportionInterval probability;
  std::vector<std::uint64_t> worst;  // case indices, worst first (diverged first)
  std::vector<double> worst_values;  // their metric values (NaN: diverged)
};

struct SweepStudyResult {
  std::vector<SweepPoint> points;
  std::vector<nlohmann::json> records;  // per case, in case order: what the journal holds
  std::vector<SweepRequirementResult> requirements;
  SampleSet samples;  // the sampler's draws (empty without a sampler)
  std::size_t computed = 0, resumed = 0;
  std::vector<std::size_t> computed_by;      // of `computed`, per process of the job, rank 0 first
  nlohmann::json summary;                    // summary.json
  std::string table;                         // table.md
  std::map<std::string, std::string> files;  // summary.json, cases.csv, table.md
};

// Removes a journal folder of `cases` cases once its outputs are published: its journal.json and
// case-K.json files by name, then the folder if that left it empty (never a recursive delete).
void remove_sweep_journal(const std::string& folder, std::size_t cases);
// Where the journal of a sweep published to `out` lives: the folder .NAME.keelson-sweep-journal
// beside it, never in it (`out` is replaced whole when the sweep is published).
std::string sweep_journal_folder(const std::string& out);

// ---------------------------------------------------------------------------------------------
// SweepProcesses: the processes of `mpirun -n N keelson sweep` (docs/scaling.md).
//
//   keelson::studies::SweepProcesses processes;  // MPI_Init only when started by mpirun
//   if (processes.rank() > 0) return processes.serve("sweep.yaml");
//   options.processes = &processes;               // rank 0: SweepStudy::run as without MPI
//
// Rank 0 hands the cases out one at a time as the processes ask and writes each record to the
// journal as it comes back; the outputs are made from the records in case order, so they are
// byte-identical for any number of processes. Every process reads the spec files itself and
// designs the controllers itself.
// WARNING: MPI is initialised only when this process was started by mpirun (OMPI_COMM_WORLD_SIZE,
// PMIX_RANK, PMI_RANK or PMI_SIZE in the environment); otherwise this is a job of one process and
// MPI is never touched. A subprocess of an mpirun-started program inherits those variables and
// would join as its parent's rank: clear them in its environment. One per process (MPI is
// initialised once), alive for the whole sweep; constructed, run or served, and destroyed on one
// thread (MPI_THREAD_FUNNELED).
class SweepProcesses {
 public:
  // InputError where each process would run the whole sweep: under mpirun -n N > 1 in a build
  // without MPI (KEELSON_MPI=OFF), or under a launcher whose rank and size are not MPI's; and
  // (on rank 0) when MPI offers no MPI_THREAD_FUNNELED.
  SweepProcesses();
  ~SweepProcesses();  // rank 0: stops the ranks still waiting (after a failure too)
  SweepProcesses(const SweepProcesses&) = delete;
  SweepProcesses& operator=(const SweepProcesses&) = delete;

  int rank() const;
  int size() const;
  // A rank > 0: reads the sweep spec, designs, and runs the cases rank 0 hands out until it says
  // stop. Every failure, a refused spec included, goes to rank 0, which reports it (with this
  // rank): nothing is thrown or printed here.
  void serve(const std::string& spec_path);

 private:
  friend class SweepStudy;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class SweepStudy {
 public:
  // Reads and checks the sweep spec and the design spec it names (DesignStudy); InputError
  // "FILE:LINE: FIELD: ..." for the first problem.
  explicit SweepStudy(const std::string& spec_path);
  ~SweepStudy();
  SweepStudy(SweepStudy&&) noexcept;
  SweepStudy& operator=(SweepStudy&&) noexcept;

  const std::vector<SweepPoint>& points() const;
  // The hash of the sweep spec's and the design spec's text: a journal of another spec is
  // refused.
  const std::string& spec_hash() const;

  // Designs once, then runs every case not in the journal. InputError: a journal of another
  // spec, one that exists without `resume`, a malformed record, threads 0 without other
  // processes; Cancelled (the journal keeps the finished cases); NumericalError if every draw of
  // the sampler is rejected; a process's failure as its own kind, naming the process.
  SweepStudyResult run(const SweepRunOptions& options, const Progress& progress = {}) const;
  // Case K alone, with trajectories: case.json (its record) and runs/<kind>-<scenario>.csv (the
  // trajectory at the controller samples, with the references). InputError for K out of range.
  std::map<std::string, std::string> run_case(std::uint64_t index,
                                              const Progress& progress = {}) const;

 private:
  friend class SweepProcesses;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace keelson::studies
