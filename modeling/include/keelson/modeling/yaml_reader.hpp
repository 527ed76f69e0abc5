// keelson/modeling/yaml_reader.hpp: typed reads of a loaded YAML document, with one error format.
//
// Every keelson YAML file (vehicle, design / tune-pid / mpc / hinf / identify spec, scenario,
// sensor suite, RAO set) is loaded by load_yaml (yaml_input.hpp) and read through a YamlReader,
// so a bad field reads the same whichever file it is in, in the compiler's form:
//
//   v.yaml:3: mass.m: 'ten' is not a number
//   spec.yaml:5: loops[0].Tf: must be > 0 (got -1)
//   d.yaml: operating_point.speed: required field is missing      (no line: the key is absent)
//
//   const YamlReader r("v.yaml");
//   r.check_keys(root, "", {"name", "mass"});                 // unknown keys name themselves
//   const double m = r.number(root["mass"], "m", "mass", std::nullopt, Range::positive());
//   const int n = r.integer(node, "steps", 1, 1000);
//
// Fields are dotted paths ("mass.m", "loops[0].hinf"); join and index build them. The line is
// where the YAML node starts (a missing key has none: the caller passes the parent mapping when
// its line helps). The errors are YamlError, an InputError that already says where it is: a
// wrapper that adds context passes it on unchanged.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "keelson/common/error.hpp"
#include "keelson/modeling/yaml_input.hpp"

namespace keelson::modeling {

// An InputError whose message already names the file, line and field, which it also keeps apart
// for callers that show them as data (the Python module's InputError.file, .line and .field).
class YamlError : public InputError {
 public:
  // `message` is the whole text ("ORIGIN:LINE: FIELD: what"); `line` 0 and `field` "" for none.
  YamlError(const std::string& message, std::string origin, int line, std::string field)
      : InputError(message), origin_(std::move(origin)), line_(line), field_(std::move(field)) {}

  const std::string& origin() const noexcept { return origin_; }
  int line() const noexcept { return line_; }  // 1-based; 0: the message names no line
  const std::string& field() const noexcept { return field_; }  // dotted path; "": none

 private:
  std::string origin_;
  int line_ = 0;
  std::string field_;
};

class YamlReader {
 public:
  explicit YamlReader(std::string origin) : origin_(std::move(origin)) {}

  const std::string& origin() const { return origin_; }

  // "ORIGIN:LINE: FIELD: " (no LINE for a node without one, no FIELD when empty).
  std::string where(const YAML::Node& node, const std::string& field) const;
  std::string where_line(int line, const std::string& field) const;  // line 0: none
  YamlError error(const YAML::Node& node, const std::string& field, const std::string& what) const;
  YamlError error_at(int line, const std::string& field, const std::string& what) const;  // 0: none
  [[noreturn]] void fail(const YAML::Node& node, const std::string& field,
                         const std::string& what) const;

  // "parent.key" ("key" under the top level) and "field[i]".
  static std::string join(const std::string& parent, const std::string& key);
  static std::string index(const std::string& field, std::size_t i);

  // The name of a mapping key under `field`: YAML allows a list or a mapping as a key ("? [a]"),
  // no keelson field does.
  std::string key(const YAML::Node& node, const std::string& field) const;
  // `node`, refused unless it is a mapping (of names to values).
  const YAML::Node& mapping(const YAML::Node& node, const std::string& field) const;
  // Refuses a node that is not a mapping, and the first key not in `allowed` (listing them).
  void check_keys(const YAML::Node& map, const std::string& field,
                  const std::vector<std::string>& allowed) const;

  // The finite number at `node`, inside `range`.
  double number(const YAML::Node& node, const std::string& field,
                const Range& range = Range::any()) const;
  // map[key] read as above, `fallback` when the key is absent (refused without one).
  double number(const YAML::Node& map, const std::string& key, const std::string& parent,
                std::optional<double> fallback = std::nullopt,
                const Range& range = Range::any()) const;
  // A whole number in [lo, hi] (counts, seeds, iterations: hi bounds the work it asks for).
  int integer(const YAML::Node& node, const std::string& field, int lo, int hi) const;
  int integer(const YAML::Node& map, const std::string& key, const std::string& parent,
              int fallback, int lo, int hi) const;  // `fallback` when the key is absent
  std::vector<double> numbers(const YAML::Node& node, const std::string& field) const;
  std::vector<double> numbers(const YAML::Node& map, const std::string& key,
                              const std::string& parent) const;  // required

  std::string text(const YAML::Node& node, const std::string& field) const;
  std::string text(const YAML::Node& map, const std::string& key, const std::string& parent,
                   std::optional<std::string> fallback = std::nullopt) const;
  bool flag(const YAML::Node& node, const std::string& field) const;  // true or false
  bool flag(const YAML::Node& map, const std::string& key, const std::string& parent,
            bool fallback) const;
  // A non-empty list of names, e.g. [z, theta].
  std::vector<std::string> names(const YAML::Node& node, const std::string& field) const;

 private:
  std::string origin_;
};

}  // namespace keelson::modeling
