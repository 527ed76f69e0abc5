// SweepStudy (sweep_study.hpp): the sweep spec -> the cases -> the runs on a thread pool, each
// case recorded in the journal as it finishes -> the outputs from the records.
#include <algorithm>
#include <filesystem>
#include <optional>
#include <stdexcept>

#include "keelson/common/content_hash.hpp"
#include "keelson/common/error.hpp"
#include "keelson/common/input_file.hpp"
#include "keelson/studies/sweep_study.hpp"
#include "progress_meter.hpp"
#include "sweep_cases.hpp"
#include "sweep_mpi.hpp"
#include "sweep_plan.hpp"
#include "sweep_records.hpp"

namespace keelson::studies {

using nlohmann::json;

struct SweepStudy::Impl {
  std::unique_ptr<const SpecFile> spec;
  std::string spec_path, hash;
  detail::SweepPlan plan;
  std::unique_ptr<DesignStudy> design;
  std::optional<VehicleSampler> sampler;
  std::optional<SampleSet> samples;
  std::vector<SweepPoint> points;

  modeling::Vehicle vehicle(const SweepPoint& p) const {
    return p.sample ? sampler->vehicle(samples->draws[*p.sample - plan.first].values)
                    : design->vehicle();
  }
  json run_point(const StudyDesigns& designs, const SweepPoint& p) const {
    try {
      return detail::case_record(p, designs.run(vehicle(p), p.conditions), "");
    } catch (const NumericalError& e) {
      return detail::case_record(p, {}, e.what());
    }
  }
  void check_requirements(const StudyDesigns& designs) const;
  void check_threads(const StudyDesigns& designs, int threads) const;
  StudyDesigns designed(int threads, const Progress& progress) const;
  std::vector<std::size_t> run_cases(const StudyDesigns& designs,
                                     const std::vector<std::size_t>& todo,
                                     const detail::SweepJournal& journal, int threads,
                                     SweepProcesses* processes, const Progress& progress,
                                     std::vector<json>& records) const;
};

namespace {

// The accepted draws (by index), or the design vehicle alone.
std::vector<std::optional<std::uint64_t>> sample_list(const std::optional<SampleSet>& samples) {
  if (!samples) return {std::nullopt};
  std::vector<std::optional<std::uint64_t>> out;
  for (const ParameterDraw& d : samples->draws)
    if (d.accepted()) out.emplace_back(d.index);
  return out;
}

}  // namespace

SweepStudy::SweepStudy(const std::string& spec_path) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.spec = std::make_unique<const SpecFile>(spec_path);
  m.spec_path = spec_path;
  m.plan = detail::read_sweep_plan(*m.spec);
  const YAML::Node design_node = m.spec->root()["design"];
  m.design = m.spec->with_context(design_node, "design",
                                  [&] { return std::make_unique<DesignStudy>(m.plan.design); });
  const SpecFile design_spec(m.plan.design);
  if (m.plan.waves && !design_spec.root()["waves"])
    throw m.spec->error(m.spec->root()["axes"] ? m.spec->root()["axes"] : m.spec->root()["random"],
                        "axes",
                        "the waves are swept, but design spec " + m.plan.design +
                            " has no waves: section (the G4 load constants a, b, c, d "
                            "that the sea's height, seed and direction act on)");
  if (m.plan.sampler) {
    m.sampler = m.spec->with_context(m.plan.sampler_node, "sampler", [&] {
      return VehicleSampler(m.design->vehicle(), *m.plan.sampler);
    });
    m.samples = m.sampler->draw(m.plan.first, m.plan.count);
  }
  m.points = detail::sweep_points(m.plan, sample_list(m.samples));
  m.hash = content_hash(read_input_file(spec_path) + '\0' + read_input_file(m.plan.design));
}

SweepStudy::~SweepStudy() = default;
SweepStudy::SweepStudy(SweepStudy&&) noexcept = default;
SweepStudy& SweepStudy::operator=(SweepStudy&&) noexcept = default;

const std::vector<SweepPoint>& SweepStudy::points() const {
  return impl_->points;
}
const std::string& SweepStudy::spec_hash() const {
  return impl_->hash;
}

// A requirement naming a kind, scenario or signal the study does not have is refused at its line
// (the design spec's kinds are known only once designed: a kind that failed a loop is not run).
void SweepStudy::Impl::check_requirements(const StudyDesigns& designs) const {
  for (size_t i = 0; i < plan.requirements.size(); ++i) {
    const SweepRequirement& r = plan.requirements[i];
    const std::string field = "requirements[" + std::to_string(i) + "]";
    const YAML::Node& node = plan.requirement_nodes[i];
    auto known = [](const std::vector<std::string>& names, const std::string& name) {
      return name.empty() || std::find(names.begin(), names.end(), name) != names.end();
    };
    auto list = [](const std::vector<std::string>& names) {
      std::string out;
      for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
      return out;
    };
    if (!known(designs.kinds(), r.kind))
      throw spec->error(node["controller"], field + ".controller",
                        "'" + r.kind + "' is not a controller the design study ran (" +
                            list(designs.kinds()) + ")");
    if (!known(designs.scenarios(), r.scenario))
      throw spec->error(node["scenario"], field + ".scenario",
                        "'" + r.scenario + "' is not a scenario of the design study (" +
                            list(designs.scenarios()) + ")");
    if (!known(designs.tracked(), r.signal))
      throw spec->error(node["signal"], field + ".signal",
                        "'" + r.signal + "' is not a tracked state of the design study (" +
                            list(designs.tracked()) + ")");
  }
}

void SweepStudy::Impl::check_threads(const StudyDesigns& designs, int threads) const {
  const std::vector<std::string>& kinds = designs.kinds();
  if (threads > 1 && std::find(kinds.begin(), kinds.end(), "nmpc") != kinds.end())
    throw InputError(
        "sweep: the nmpc kind's controller instances share one Ipopt application, so its cases "
        "cannot run on several threads; use --threads 1 or leave nmpc out of the study");
}

// The controllers designed, and the checks that need them: on rank 0 and on every worker, so a
// worker refuses what rank 0 refuses.
StudyDesigns SweepStudy::Impl::designed(int threads, const Progress& progress) const {
  if (samples && samples->accepted == 0)
    throw NumericalError("sweep: all " + std::to_string(plan.count) +
                         " draws were rejected as invalid vehicles (" +
                         samples->to_json()["rejected"].dump() + ")");
  StudyDesigns designs = design->design(progress);
  check_requirements(designs);
  check_threads(designs, threads);
  return designs;
}

// The cases `todo` on `threads` threads (and the other processes of `processes`), each record
// written to its slot of `records` and to the journal as it finishes; returns how many each
// process ran. Cancelled when progress says so.
std::vector<std::size_t> SweepStudy::Impl::run_cases(const StudyDesigns& designs,
                                                     const std::vector<std::size_t>& todo,
                                                     const detail::SweepJournal& journal,
                                                     int threads, SweepProcesses* processes,
                                                     const Progress& progress,
                                                     std::vector<json>& records) const {
  detail::MpiJob* job = processes ? &processes->impl_->job : nullptr;
  if (job && job->processes() == 1) job = nullptr;
  std::vector<std::size_t> done(job ? static_cast<std::size_t>(job->processes()) : 1, 0);
  std::size_t total = 0;
  const detail::ProgressMeter meter(progress, static_cast<double>(todo.size()));
  detail::CaseQueue queue(todo, progress.cancelled);
  // Journalled outside the lock: the threads' fsyncs overlap.
  const detail::FinishRecord finish = [&](std::size_t k, json record, int process) {
    journal.record(k, record);
    records[k] = std::move(record);
    queue.locked([&] {
      ++done[static_cast<std::size_t>(process)];
      meter.report("case " + std::to_string(k), static_cast<double>(++total));
    });
  };
  detail::run_case_loop(
      queue, threads, [&](std::size_t k) { finish(k, run_point(designs, points[k]), 0); }, job,
      finish);
  return done;
}

SweepStudyResult SweepStudy::run(const SweepRunOptions& options, const Progress& progress) const {
  const Impl& m = *impl_;
  const bool others = options.processes && options.processes->size() > 1;
  if (options.threads < 0 || (options.threads == 0 && !others))
    throw InputError(
        "sweep: threads must be at least 1 (0, rank 0 only handing out the cases, needs other "
        "processes: mpirun -n 2 or more)");
  if (options.processes && options.processes->rank() != 0)
    throw std::logic_error("sweep: SweepStudy::run on a rank other than 0; it serves instead");
  const StudyDesigns designs = m.designed(options.threads, progress);
  // After the checks (the other processes' included): a refused spec leaves no journal behind.
  if (others) options.processes->impl_->job.greet(m.hash, m.points.size());
  const detail::SweepJournal journal(options.journal, m.hash, m.points, options.resume);
  SweepStudyResult r;
  r.points = m.points;
  r.records.resize(m.points.size());
  std::vector<std::size_t> todo;
  for (const SweepPoint& p : m.points) {
    const auto it = journal.found().find(p.index);
    if (it == journal.found().end())
      todo.push_back(p.index);
    else
      r.records[p.index] = it->second;
  }
  r.resumed = m.points.size() - todo.size();
  r.computed_by =
      m.run_cases(designs, todo, journal, options.threads, options.processes, progress, r.records);
  r.computed = todo.size();
  // The outputs from the records as the journal holds them (a number read back is the same
  // double: nlohmann::json writes the shortest form that round-trips), so a resumed run and an
  // uninterrupted one write the same bytes.
  for (json& rec : r.records) rec = json::parse(rec.dump());
  detail::SweepOutputs o =
      detail::sweep_outputs(m.plan, m.spec_path, m.hash, m.points, r.records, m.samples);
  r.requirements = std::move(o.requirements);
  if (m.samples) r.samples = *m.samples;
  r.summary = std::move(o.summary);
  r.table = std::move(o.table);
  r.files = {{"summary.json", r.summary.dump(2) + "\n"},
             {"cases.csv", o.cases_csv},
             {"table.md", r.table}};
  return r;
}

std::map<std::string, std::string> SweepStudy::run_case(std::uint64_t index,
                                                        const Progress& progress) const {
  const Impl& m = *impl_;
  if (index >= m.points.size())
    throw InputError("sweep: --case " + std::to_string(index) + " is not a case of " + m.spec_path +
                     " (it has cases 0 .. " + std::to_string(m.points.size() - 1) + ")");
  const StudyDesigns designs = m.design->design(progress);
  const SweepPoint& p = m.points[index];
  std::map<std::string, std::string> files;
  std::vector<ScenarioRun> runs;
  std::string failure;
  try {
    runs = designs.run(m.vehicle(p), p.conditions, true);
  } catch (const NumericalError& e) {
    failure = e.what();
  }
  for (const ScenarioRun& run : runs)
    files["runs/" + run.kind + "-" + run.scenario + ".csv"] =
        run.trajectory.to_csv(designs.references(run.scenario, run.trajectory.t));
  files["case.json"] = json::parse(detail::case_record(p, runs, failure).dump()).dump(2) + "\n";
  return files;
}

SweepProcesses::SweepProcesses() : impl_(std::make_unique<Impl>()) {}
SweepProcesses::~SweepProcesses() = default;

int SweepProcesses::rank() const {
  return impl_->job.rank();
}
int SweepProcesses::size() const {
  return impl_->job.processes();
}

void SweepProcesses::serve(const std::string& spec_path) {
  std::optional<SweepStudy> study;
  std::optional<StudyDesigns> designs;
  try {
    study.emplace(spec_path);
    designs.emplace(study->impl_->designed(1, {}));  // one case at a time
  } catch (...) {
    impl_->job.refuse(std::current_exception());
    return;
  }
  const SweepStudy::Impl& m = *study->impl_;
  impl_->job.work(m.hash, m.points.size(),
                  [&](std::size_t k) { return m.run_point(*designs, m.points[k]); });
}

std::string sweep_journal_folder(const std::string& out) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(out).lexically_normal();
  const fs::path name = dir.has_filename() ? dir.filename() : dir.parent_path().filename();
  const fs::path parent = dir.has_filename() ? dir.parent_path() : dir.parent_path().parent_path();
  return (parent / ("." + name.string() + ".keelson-sweep-journal")).string();
}

void remove_sweep_journal(const std::string& folder, std::size_t cases) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (std::size_t k = 0; k < cases; ++k)
    fs::remove(fs::path(folder) / ("case-" + std::to_string(k) + ".json"), ec);
  fs::remove(fs::path(folder) / "journal.json", ec);
  fs::remove(folder, ec);  // only if empty: never a recursive delete
}

}  // namespace keelson::studies
