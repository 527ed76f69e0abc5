// keelson identify SPEC.yaml [--output F] [--vehicle V] [--priors-from P] [--predict FILE ...]
// [--out DIR] [--json]: fit hydrodynamic coefficients from captive or free-running data as the
// spec says (keelson/studies/identify_study.hpp), print them with standard errors, warnings and
// fit metrics, write the identified vehicle file, and with --out publish the report and the
// open-loop trajectory of every fitted and predicted run to DIR (common/output_folder.hpp).
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <iterator>
#include <memory>

#include "commands.hpp"
#include "keelson/common/error.hpp"
#include "keelson/common/output_folder.hpp"
#include "keelson/studies/identify_study.hpp"

namespace {

namespace fs = std::filesystem;

struct Options {
  std::string spec;
  keelson::studies::SpecOverrides overrides;
  std::string out;  // empty: no report folder
  bool json = false, quiet = false;
};

// True when `path` lies inside the folder `dir` (both made absolute, lexically normal).
bool inside(const fs::path& path, const fs::path& dir) {
  const fs::path p = fs::absolute(path).lexically_normal(),
                 d = fs::absolute(dir).lexically_normal();
  const auto [end, at] = std::mismatch(d.begin(), d.end(), p.begin(), p.end());
  return end == d.end() || (std::next(end) == d.end() && end->empty());
}

void run_identify(Options& o) {
  const keelson::studies::IdentifyStudy study(o.spec, o.overrides);
  if (!o.out.empty()) {  // before the fit
    keelson::check_output_folder(o.out);
    // publish_output_folder replaces DIR as a whole: a vehicle written into it would be a file
    // keelson's marker does not list, and the publish refused after the fit.
    if (const std::string v = study.output_path(); !v.empty() && inside(v, o.out))
      throw keelson::InputError("the identified vehicle '" + v +
                                "' would be written inside --out " + o.out +
                                ", a folder keelson replaces as a whole: write it elsewhere");
  }
  keelson::studies::IdentifyStudyResult r =
      study.run(keelson::cli::progress_on_stderr("identify", o.json || o.quiet));
  if (const std::string path = keelson::studies::write_identified_vehicle(r); !path.empty()) {
    r.json["output"] = path;
    r.text += "wrote " + path + "\n";
  }
  if (!o.out.empty()) {
    r.json["out"] = o.out;
    r.text += "wrote " + o.out + "/ (report and " + std::to_string(r.files.size() - 2) +
              " trajectories)\n";
    // The published report is what is printed: the --json object and the text, these lines too.
    r.files["report.txt"] = r.text;
    r.files["report.json"] = r.json.dump(2) + "\n";
    for (const std::string& note : keelson::publish_output_folder(o.out, r.files))
      std::cerr << "keelson identify: " << note << "\n";
  }
  keelson::cli::print_result(r.json, r.text, o.json);
}

const bool registered = keelson::cli::register_command(
    {"identify", "fit hydrodynamic coefficients from captive (PMM) or free-running data",
     [](CLI::App& app) {
       auto opts = std::make_shared<Options>();
       app.add_option("spec", opts->spec, "identification spec (YAML)")->required();
       app.add_option("--output", opts->overrides.output,
                      "write the identified vehicle here instead of the spec's output:");
       app.add_option("--vehicle", opts->overrides.vehicle,
                      "start from this vehicle file instead of the spec's vehicle:");
       app.add_option(
           "--priors-from", opts->overrides.priors_from,
           "take the priors from this fitted vehicle instead of the spec's priors_from:");
       app.add_option("--predict", opts->overrides.predict,
                      "add a held-out run to the spec's predict: (repeatable): a data file read "
                      "as the spec's data entries read theirs, or a YAML data entry (.yaml)");
       app.add_option("--out", opts->out,
                      "publish report.txt, report.json and the runs' trajectories (fit/, "
                      "predict/) to this folder");
       keelson::cli::add_json_flag(app, opts->json);
       keelson::cli::add_quiet_flag(app, opts->quiet);
       app.callback([opts] { run_identify(*opts); });
     }});

}  // namespace
