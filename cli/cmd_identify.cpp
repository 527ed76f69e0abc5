// keelson identify SPEC.yaml [--output F] [--vehicle V] [--priors-from P] [--predict FILE ...]
// [--out DIR] [--json]: fit hydrodynamic coefficients from captive or free-running data as the
// spec says (keelson/studies/identify_study.hpp), print them with standard errors, warnings and
// fit metrics, write the identified vehicle file, and with --out publish the report and the
// open-loop trajectory of every fitted and predicted run to DIR (common/output_folder.hpp).
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "keelson/common/output_folder.hpp"
#include "keelson/studies/identify_study.hpp"

namespace {

struct Options {
  std::string spec;
  keelson::studies::SpecOverrides overrides;
  std::string out;  // empty: no report folder
  bool json = false, quiet = false;
};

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
       app.callback([opts] {
         if (!opts->out.empty()) keelson::check_output_folder(opts->out);  // before the fit
         keelson::studies::IdentifyStudyResult r =
             keelson::studies::IdentifyStudy(opts->spec, opts->overrides)
                 .run(keelson::cli::progress_on_stderr("identify", opts->json || opts->quiet));
         if (const std::string path = keelson::studies::write_identified_vehicle(r);
             !path.empty()) {
           r.json["output"] = path;
           r.text += "wrote " + path + "\n";
         }
         if (!opts->out.empty()) {
           for (const std::string& note : keelson::publish_output_folder(opts->out, r.files))
             std::cerr << "keelson identify: " << note << "\n";
           r.json["out"] = opts->out;
           r.text += "wrote " + opts->out + "/ (report and " + std::to_string(r.files.size() - 2) +
                     " trajectories)\n";
         }
         keelson::cli::print_result(r.json, r.text, opts->json);
       });
     }});

}  // namespace
