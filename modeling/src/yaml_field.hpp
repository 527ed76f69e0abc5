// yaml_field.hpp (private): a YAML node with its file and field path, read through YamlReader.
//
// Used by the RAO, scenario and sensor-suite loaders, with the lookup of their built-in files.
// Every field failure is a keelson::modeling::YamlError in the one format of yaml_reader.hpp,
//   "<file>:<line>: <path>: <what is wrong>; <how to fix>".
#pragma once

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "keelson/common/error.hpp"
#include "keelson/common/input_text.hpp"
#include "keelson/modeling/yaml_input.hpp"
#include "keelson/modeling/yaml_reader.hpp"

namespace keelson::modeling::detail {

// A YAML node with the file it came from and its dotted field path, for messages.
struct Field {
  YAML::Node node;
  std::string origin;  // file name, or "<text>"
  std::string path;    // e.g. "depth_profile.setpoints[2].t"

  // Line (1-based) of this node, or of its parent when the node is missing.
  int line = 0;

  YamlReader reader() const { return YamlReader(origin); }

  [[noreturn]] void fail(const std::string& message) const {
    throw reader().error_at(line, path, message);
  }

  bool has(const std::string& key) const { return node.IsMap() && node[key]; }

  Field child(const std::string& key) const {
    const YAML::Node c = node.IsMap() ? node[key] : YAML::Node();
    const int l = c && c.Mark().line >= 0 ? c.Mark().line + 1 : line;
    return {c, origin, path.empty() ? key : path + "." + key, l};
  }

  Field item(std::size_t i) const {
    const YAML::Node c = node[i];
    return {c, origin, path + "[" + std::to_string(i) + "]", c.Mark().line + 1};
  }

  Field required(const std::string& key, const std::string& hint) const {
    if (!node.IsMap()) fail("must be a mapping (key: value lines); " + hint);
    Field c = child(key);
    if (!c.node) c.fail("missing; " + hint);
    return c;
  }

  // The number at this node, which must lie in `range` (yaml_input.hpp).
  double as_double(const Range& range = Range::any()) const {
    return reader().number(node, path, range);
  }

  // A whole number in [lo, hi] (counts, seeds); hi keeps it exact in a double and in range of
  // the integer it is cast to (a seed may exceed an int, hence no YamlReader::integer).
  double as_whole(double lo, double hi) const {
    const double v = as_double(Range::between(lo, hi));
    if (v != std::floor(v)) fail("must be a whole number (got " + echo(node.Scalar()) + ")");
    return v;
  }

  std::string as_string() const { return reader().text(node, path); }
  std::vector<double> as_vector() const { return reader().numbers(node, path); }

  std::size_t size() const { return node.IsSequence() ? node.size() : 0; }
};

// Parses `text` through the checked loader (yaml_input.hpp: UTF-8, alias expansion, duplicate
// keys); a syntax error becomes an InputError naming origin and line.
inline Field parse_root(const std::string& text, const std::string& origin) {
  return {load_yaml(text, origin), origin, "", 1};
}

// "a, b, c": the names of the built-ins, sorted.
inline std::string joined_names(const std::map<std::string, std::string>& builtins) {
  std::string list;
  for (const auto& entry : builtins) list += (list.empty() ? "" : ", ") + entry.first;
  return list;
}

// The text of a data file given as a built-in name (a key of `builtins`) or a path, and the
// origin to name in messages ("<name> (built-in)" or the path). A name that is neither lists the
// built-ins: "'x' is neither a built-in <kind> (a, b) nor a readable file".
struct SourceText {
  std::string text, origin;
};
inline SourceText read_builtin_or_file(const std::map<std::string, std::string>& builtins,
                                       const std::string& name_or_path, const std::string& kind) {
  if (const auto it = builtins.find(name_or_path); it != builtins.end())
    return {it->second, name_or_path + " (built-in)"};
  if (!std::ifstream(name_or_path, std::ios::binary)) {
    throw InputError("'" + name_or_path + "' is neither a built-in " + kind + " (" +
                     joined_names(builtins) + ") nor a readable file");
  }
  return {read_input_file(name_or_path), name_or_path};
}

// Names of the built-ins, sorted.
inline std::vector<std::string> builtin_names(const std::map<std::string, std::string>& builtins) {
  std::vector<std::string> names;
  for (const auto& entry : builtins) names.push_back(entry.first);
  return names;
}

// The built-in file's text; an unknown name lists the built-ins.
inline const std::string& builtin_text(const std::map<std::string, std::string>& builtins,
                                       const std::string& name, const std::string& kind) {
  const auto it = builtins.find(name);
  if (it == builtins.end()) {
    throw InputError("'" + name + "' is not a built-in " + kind + " (" + joined_names(builtins) +
                     ")");
  }
  return it->second;
}

// Generated at build time from modeling/scenarios, modeling/rao and modeling/sensors
// (modeling/CMakeLists.txt, cmake/embed_files.cmake).
const std::map<std::string, std::string>& builtin_scenario_files();
const std::map<std::string, std::string>& builtin_rao_files();
const std::map<std::string, std::string>& builtin_sensor_files();

}  // namespace keelson::modeling::detail
