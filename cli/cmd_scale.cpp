// keelson scale VEHICLE|TRACK.csv --lambda L [--to full|model] [--rho RHO] --out F: Froude scaling
// between model and full scale (modeling/froude_scaling.hpp) of a vehicle description or of a
// track / data CSV, its assumptions written at the head of the output.
//
// A CSV's columns are scaled by their units: t u v w U p q r x y z phi theta psi beta X Y Z K M N
// (and cmd_NAME, measured_NAME of those) in SI by their names, every other column by
// --unit COLUMN=UNIT,... (units.hpp: m/s, rad, deg, rps, rpm, N, 1, ...); a column of unknown unit
// is refused by name. The output CSV starts with three '# ' lines (read it with --skip-lines 3).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "keelson/common/atomic_file.hpp"
#include "keelson/common/error.hpp"
#include "keelson/common/format.hpp"
#include "keelson/common/input_text.hpp"
#include "keelson/identification/data.hpp"
#include "keelson/modeling/froude_scaling.hpp"

namespace keelson::cli {
namespace {

struct ScaleOptions {
  std::string source, to = "full", units, out;
  double lambda = 0.0, rho = 0.0, rho_from = 0.0;
  int skip_lines = 0;
  bool json = false;
  // Given on the command line (a given value is checked whatever it is: --rho -5 is refused).
  bool has_rho = false, has_rho_from = false, has_skip_lines = false;
};

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// A track is a .csv (any case); a vehicle a built-in name or a .yaml/.yml file; anything else
// (a .txt or .mat track, say) is refused here rather than read as a vehicle.
bool is_csv(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".csv") return true;
  if (!ext.empty() && ext != ".yaml" && ext != ".yml")
    throw InputError(echo(path) +
                     ": expected a vehicle (a built-in name, .yaml or .yml) or a "
                     "track .csv, got a '" +
                     echo(ext) + "' file");
  return false;
}

void check_density(bool given, double rho, const std::string& flag) {
  if (given && !(rho > 0.0 && std::isfinite(rho)))
    throw InputError(flag + ": the water density must be a positive number [kg/m^3] (got " +
                     format_double(rho) + ")");
}

// The unit of a track column: --unit, else the SI unit of its SNAME name (also behind cmd_ or
// measured_).
const modeling::Unit* column_unit(const std::string& name,
                                  const std::vector<std::pair<std::string, std::string>>& given) {
  for (const auto& [column, unit] : given)
    if (column == name) {
      if (const modeling::Unit* u = modeling::find_unit(unit)) return u;
      throw InputError("--unit " + echo(column) + ": " + modeling::unknown_unit_message(unit));
    }
  std::string signal = name;
  for (const char* prefix : {"cmd_", "measured_"})
    if (signal.rfind(prefix, 0) == 0) signal = signal.substr(std::string(prefix).size());
  if (const modeling::Quantity* q = modeling::signal_quantity(signal))
    return &modeling::si_unit(*q);
  throw InputError("column '" + echo(name) + "' has no known unit: give it as --unit " +
                   echo(name) +
                   "=UNIT (e.g. rad, rps, "
                   "m/s, N, 1)");
}

std::vector<std::pair<std::string, std::string>> unit_list(const std::string& text) {
  std::vector<std::pair<std::string, std::string>> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    const size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size())
      throw InputError("--unit: expected COLUMN=UNIT, got '" + echo(item) + "'");
    out.emplace_back(item.substr(0, eq), item.substr(eq + 1));
  }
  return out;
}

std::string comment(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += "# " + l + "\n";
  return s;
}

std::string scale_track(const ScaleOptions& o, double k) {
  const auto given = unit_list(o.units);
  identification::DataDescription d;
  d.skip_lines = o.skip_lines;
  std::vector<const modeling::Unit*> units;
  for (const std::string& name : identification::header_names(o.source, d)) {
    identification::ColumnDescription c;
    c.signal = c.column = name;
    d.columns.push_back(c);
    units.push_back(column_unit(name, given));
  }
  for (const auto& [column, unit] : given)
    if (std::none_of(d.columns.begin(), d.columns.end(),
                     [&](const auto& c) { return c.column == column; }))
      throw InputError("--unit " + echo(column) + ": no such column in " + o.source);
  const identification::Table t = identification::read_table(o.source, d);
  std::vector<std::string> names;
  Eigen::MatrixXd values(t.rows(), static_cast<Eigen::Index>(d.columns.size()));
  for (size_t j = 0; j < d.columns.size(); ++j) {
    names.push_back(d.columns[j].signal);
    values.col(static_cast<Eigen::Index>(j)) = t.signal(d.columns[j].signal);
  }
  // A track does not say its water: both densities, or neither (forces x k^3 only).
  if (o.has_rho != o.has_rho_from)
    throw InputError(
        "--rho and --rho-from: give both for a track (its water density is not in "
        "the file), or neither");
  const double rho_ratio = o.has_rho ? o.rho / o.rho_from : 1.0;
  const Eigen::MatrixXd scaled = modeling::froude_scale_columns(values, names, units, k, rho_ratio);
  std::string csv = comment(modeling::froude_assumptions(k, o.rho_from, o.rho));
  for (size_t j = 0; j < names.size(); ++j) csv += (j ? "," : "") + names[j];
  csv += "\n";
  for (Eigen::Index i = 0; i < scaled.rows(); ++i) {
    for (Eigen::Index j = 0; j < scaled.cols(); ++j)
      csv += (j ? "," : "") + format_double(scaled(i, j));
    csv += "\n";
  }
  return csv;
}

void run_scale(const ScaleOptions& o) {
  if (!(o.lambda > 0.0 && std::isfinite(o.lambda)))
    throw InputError("--lambda: the scale ratio must be positive (got " + format_double(o.lambda) +
                     ")");
  if (o.to != "full" && o.to != "model")
    throw InputError("--to: expected full or model, got '" + echo(o.to) + "'");
  check_density(o.has_rho, o.rho, "--rho");
  check_density(o.has_rho_from, o.rho_from, "--rho-from");
  if (o.skip_lines < 0)
    throw InputError("--skip-lines: expected a count >= 0, got " + std::to_string(o.skip_lines));
  const double k = o.to == "full" ? o.lambda : 1.0 / o.lambda;
  std::string text;
  if (is_csv(o.source)) {
    text = scale_track(o, k);
  } else {
    if (!o.units.empty() || o.has_rho_from || o.has_skip_lines)
      throw InputError(
          "--unit, --rho-from and --skip-lines are for a track CSV; a vehicle states "
          "its units and density");
    const modeling::Vehicle source = modeling::load_vehicle(o.source);
    const modeling::Vehicle v = modeling::froude_scale(source, {k, o.rho});
    text =
        comment(modeling::froude_assumptions(k, source.rho, v.rho)) + modeling::vehicle_to_yaml(v);
  }
  write_file_atomically(o.out, text);
  nlohmann::json j = {{"out", o.out}, {"length_ratio", k}};
  print_result(j, "wrote " + o.out + " (length ratio " + format_double(k) + ")\n", o.json);
}

const bool registered = register_command(
    {"scale", "Froude-scale a vehicle or a track between model and full scale", [](CLI::App& app) {
       auto o = std::make_shared<ScaleOptions>();
       app.add_option("source", o->source, "vehicle (built-in or YAML) or track CSV")->required();
       app.add_option("--lambda", o->lambda, "scale ratio full / model (> 0)")->required();
       app.add_option("--to", o->to, "full (lengths x lambda, default) or model (/ lambda)");
       CLI::Option* rho = app.add_option(
           "--rho", o->rho, "water density of the target [kg/m^3] (default: the source's)");
       CLI::Option* rho_from =
           app.add_option("--rho-from", o->rho_from,
                          "track CSV: the water density it was measured in [kg/m^3] (with --rho)");
       app.add_option("--unit", o->units,
                      "track CSV: COLUMN=UNIT,... for columns not named by "
                      "SNAME");
       CLI::Option* skip =
           app.add_option("--skip-lines", o->skip_lines, "track CSV: lines before the header");
       app.add_option("--out", o->out, "output file (written atomically)")->required();
       add_json_flag(app, o->json);
       app.callback([o, rho, rho_from, skip] {
         o->has_rho = rho->count() > 0;
         o->has_rho_from = rho_from->count() > 0;
         o->has_skip_lines = skip->count() > 0;
         run_scale(*o);
       });
     }});

}  // namespace
}  // namespace keelson::cli
