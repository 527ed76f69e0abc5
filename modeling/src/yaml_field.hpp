// yaml_field.hpp (private): read YAML fields with errors that name file, line and field.
//
// Used by the RAO, scenario and sensor-suite loaders, with the lookup of their built-in files.
// Every field failure is a keelson::InputError of the form
//   "<file>:<line>: field '<path>': <what is wrong>; <how to fix>".
#pragma once

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "keelson/common/error.hpp"
#include "keelson/common/file_identity.hpp"

namespace keelson::modeling::detail {

// A YAML node with the file it came from and its dotted field path, for messages.
struct Field {
  YAML::Node node;
  std::string origin;  // file name, or "<text>"
  std::string path;    // e.g. "depth_profile.setpoints[2].t"

  // Line (1-based) of this node, or of its parent when the node is missing.
  int line = 0;

  [[noreturn]] void fail(const std::string& message) const {
    throw InputError(origin + ":" + std::to_string(line) + ": field '" + path + "': " + message);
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

  double as_double() const {
    if (!node.IsScalar()) fail("must be a number");
    double value = 0.0;
    if (!YAML::convert<double>::decode(node, value) || !std::isfinite(value)) {
      fail("must be a finite number (got '" + node.Scalar() + "')");
    }
    return value;
  }

  std::string as_string() const {
    if (!node.IsScalar()) fail("must be a text value");
    return node.Scalar();
  }

  std::vector<double> as_vector() const {
    if (!node.IsSequence()) fail("must be a list of numbers, e.g. [0.2, 0.4]");
    std::vector<double> values;
    for (std::size_t i = 0; i < node.size(); ++i) values.push_back(item(i).as_double());
    return values;
  }

  std::size_t size() const { return node.IsSequence() ? node.size() : 0; }
};

// Parses `text`; a syntax error becomes an InputError naming origin and line.
inline Field parse_root(const std::string& text, const std::string& origin) {
  try {
    const YAML::Node root = YAML::Load(text);
    return {root, origin, "", 1};
  } catch (const YAML::ParserException& e) {
    throw InputError(origin + ":" + std::to_string(e.mark.line + 1) +
                     ": YAML syntax error: " + e.msg);
  }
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
  std::ifstream in(name_or_path, std::ios::binary);
  if (!in) {
    throw InputError("'" + name_or_path + "' is neither a built-in " + kind + " (" +
                     joined_names(builtins) + ") nor a readable file");
  }
  note_input_file(name_or_path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return {buffer.str(), name_or_path};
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
