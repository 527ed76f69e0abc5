// cli/cli_common.hpp: small conversions shared by the command implementations.
#pragma once

#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "keelson/common/atomic_file.hpp"
#include "keelson/common/error.hpp"
#include "keelson/common/json_file.hpp"
#include "keelson/common/mat_file.hpp"
#include "keelson/lti/lti_json.hpp"
#include "keelson/lti/lti_mat.hpp"
#include "keelson/lti/state_space.hpp"

namespace keelson::cli {

// "a=1,b=2" -> {a: 1, b: 2}; a name given twice is an error.
inline std::map<std::string, double> named_values(const std::string& text,
                                                  const std::string& option) {
  std::map<std::string, double> out;
  for (const auto& [name, value] : parse_assignments(text, option))
    if (!out.emplace(name, value).second) throw InputError(option + ": '" + name + "' given twice");
  return out;
}

// "N,E,D" -> vector; empty -> zero.
inline Eigen::Vector3d parse_vector3(const std::string& text, const std::string& option) {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  if (text.empty()) return v;
  std::vector<std::string> items;
  size_t start = 0;
  for (size_t end; (end = text.find(',', start)) != std::string::npos; start = end + 1)
    items.push_back(text.substr(start, end - start));
  items.push_back(text.substr(start));
  if (items.size() != 3)
    throw InputError(option + ": expected three numbers N,E,D, got '" + text + "'");
  for (int i = 0; i < 3; ++i) {
    char* parse_end = nullptr;
    v[i] = std::strtod(items[i].c_str(), &parse_end);
    if (items[i].empty() || *parse_end != '\0' || !std::isfinite(v[i]))
      throw InputError(option + ": '" + items[i] + "' is not a finite number (in '" + text + "')");
  }
  return v;
}

// A value given on the command line: the JSON file `text` names or, when no such file exists and
// the text starts like a number or a list, the text itself as JSON. A comma list without
// brackets is the list: `--Q 1,10,100` is `--Q [1,10,100]` (no brackets for the shell to
// expand). The one reader of every option that takes a number, a vector or a matrix.
inline nlohmann::json read_json_argument(const std::string& text) {
  std::ifstream in(text);
  const bool inline_value = !text.empty() && (std::isdigit(static_cast<unsigned char>(text[0])) ||
                                              text[0] == '[' || text[0] == '-' || text[0] == '.');
  if (in || !inline_value) return read_json_file(text);
  const bool comma_list = text[0] != '[' && text.find(',') != std::string::npos;
  try {
    return nlohmann::json::parse(comma_list ? "[" + text + "]" : text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(text +
                     ": neither a file nor a JSON number/list nor a comma list of numbers (" +
                     std::string(e.what()) + ")");
  }
}

// `--mat-version` of every command whose --out may name a .mat file (docs/matlab.md).
inline void add_mat_version_option(CLI::App& app, std::string& version) {
  app.add_option("--mat-version", version,
                 "with --out F.mat: 7.3 (HDF5, the default), 7 (v5 format, compressed) or 6 (v5 "
                 "format, uncompressed)");
}

inline MatVersion mat_version(const std::string& text) {
  return mat_version_named(text, "--mat-version");
}

// `--out` of a state-feedback design (lqr, place, acker): u = -K x as a gain model whose inputs
// are the plant's states and outputs its inputs, with the plant's sample time, written
// atomically (the file keelson export and the LTI commands read). A .mat file holds that model
// as the struct sys and the gain itself as K (MATLAB's u = -K x).
inline void write_state_feedback(const std::string& path, const Eigen::MatrixXd& K,
                                 const lti::StateSpace& plant, const std::string& version = "7.3") {
  lti::StateSpace k = lti::StateSpace::gain(-K, plant.Ts);
  k.inputs = plant.states;
  k.outputs = plant.inputs;
  if (!is_mat_path(path)) return write_file_atomically(path, lti::to_json(k).dump(2) + "\n");
  MatFile file;
  file.variables = {{"sys", lti::to_mat(k)}, {"K", MatValue::matrix(K)}};
  write_mat_file(path, file, mat_version(version));
}

// JSON has no infinity: an infinite or NaN value (no crossover, a peak at w -> infinity) is
// written as null.
inline nlohmann::json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

inline std::vector<double> to_std(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

}  // namespace keelson::cli
