// keelson sweep SPEC.yaml --out DIR [--threads N] [--resume] [--case K] [--json]: a sweep study
// (keelson/studies/sweep_study.hpp; spec format docs/sweeps.md) run and written to DIR.
//
// DIR is replaced as a whole (common/output_folder.hpp). The finished cases are recorded in the
// journal .NAME.keelson-sweep-journal beside DIR as they finish; --resume takes them from there
// after a killed or failed run, and the journal is removed once DIR is published. --case K runs
// case K alone and writes its record and trajectories (the worst cases name this command).
// Under `mpirun -n N` (docs/scaling.md) rank 0 does all of this; the other ranks only run the
// cases it hands out, and print nothing.
#include <iostream>

#include "commands.hpp"
#include "keelson/common/error.hpp"
#include "keelson/common/output_folder.hpp"
#include "keelson/studies/sweep_study.hpp"

namespace {

struct Options {
  std::string spec, out;
  int threads = 1;
  bool resume = false, json = false, quiet = false;
  long long single = -1;  // --case
};

// "8 cases run" or, in a job of several processes, "8 cases run (3 + 5 by 2 processes)".
std::string computed_text(const keelson::studies::SweepStudyResult& r) {
  std::string text = std::to_string(r.computed) + " cases run";
  if (r.computed_by.size() < 2) return text;
  std::string parts;
  for (std::size_t n : r.computed_by) parts += (parts.empty() ? "" : " + ") + std::to_string(n);
  return text + " (" + parts + " by " + std::to_string(r.computed_by.size()) + " processes)";
}

void run(const Options& o) {
  keelson::studies::SweepProcesses processes;  // MPI only when mpirun started this process
  if (processes.rank() > 0) return processes.serve(o.spec);
  keelson::check_output_folder(o.out);  // before any work
  const keelson::studies::SweepStudy study(o.spec);
  const keelson::studies::Progress progress =
      keelson::cli::progress_on_stderr("sweep", o.json || o.quiet);
  if (o.single >= 0) {
    if (o.resume) throw keelson::InputError("sweep: --resume means nothing with --case");
    const auto files = study.run_case(static_cast<std::uint64_t>(o.single), progress);
    for (const std::string& note : keelson::publish_output_folder(o.out, files))
      std::cerr << "keelson sweep: " << note << "\n";
    const nlohmann::json record = nlohmann::json::parse(files.at("case.json"));
    keelson::cli::print_result(record, files.at("case.json") + "written to " + o.out + "/\n",
                               o.json);
    return;
  }
  keelson::studies::SweepRunOptions options;
  options.threads = o.threads;
  options.journal = keelson::studies::sweep_journal_folder(o.out);
  options.resume = o.resume;
  options.processes = &processes;
  const keelson::studies::SweepStudyResult r = study.run(options, progress);
  for (const std::string& note : keelson::publish_output_folder(o.out, r.files))
    std::cerr << "keelson sweep: " << note << "\n";
  keelson::studies::remove_sweep_journal(options.journal, r.points.size());
  nlohmann::json printed = r.summary;
  printed["out"] = o.out;
  printed["computed"] = r.computed;
  printed["resumed"] = r.resumed;
  printed["computed_by"] = r.computed_by;
  keelson::cli::print_result(printed,
                             r.table + "\n" + computed_text(r) + ", " + std::to_string(r.resumed) +
                                 " taken from the journal; written to " + o.out + "/\n",
                             o.json);
}

const bool registered = keelson::cli::register_command(
    {"sweep", "a design study's controllers over vehicle samples, currents, seas and seeds",
     [](CLI::App& app) {
       auto o = std::make_shared<Options>();
       app.add_option("spec", o->spec, "sweep spec (YAML, docs/sweeps.md)")->required();
       app.add_option("--out", o->out, "output folder (replaced when the sweep succeeds)")
           ->required();
       app.add_option("--threads", o->threads,
                      "worker threads (the output does not depend on it); under mpirun, of rank 0 "
                      "(0: it only hands out the cases)")
           ->check(CLI::Range(0, 1024));
       app.add_flag("--resume", o->resume,
                    "take the finished cases of an interrupted run from its journal");
       app.add_option("--case", o->single, "run case K alone and write its trajectories")
           ->check(CLI::NonNegativeNumber);
       keelson::cli::add_json_flag(app, o->json);
       keelson::cli::add_quiet_flag(app, o->quiet);
       app.callback([o] { run(*o); });
     }});

}  // namespace
