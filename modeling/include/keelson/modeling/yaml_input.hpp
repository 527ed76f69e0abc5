// keelson/modeling/yaml_input.hpp: the one checked way keelson reads a YAML file.
//
// Every YAML reader (vehicle files, design / tune-pid / mpc / hinf / identify specs, scenarios,
// sensor suites, RAO sets) loads through load_yaml, which refuses before any reader sees the
// document:
//   - text that is not UTF-8 (its strings reach JSON, whose serialiser throws on anything else);
//   - more than YamlLimits::max_bytes of text;
//   - a document whose aliases expand to more than YamlLimits::max_nodes nodes ("billion laughs":
//     675 bytes of nested aliases expand to 10^9 nodes, which every walk over the tree pays);
//   - a mapping with the same key twice (yaml-cpp keeps both; a lookup sees the first, a loop
//     over the entries the last), naming both lines.
// Messages are InputError "<origin>:<line>: <what>; <how to fix>".
//
// Numbers read from a node are checked against the field's valid range with one helper:
//   const std::optional<std::string> bad = range_violation(v, Range::positive());
//   if (bad) fail(node, "mass.m", *bad);   // "must be > 0 (got -3)"
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <string>

#include <yaml-cpp/yaml.h>

#include "keelson/common/input_file.hpp"

namespace keelson::modeling {

struct YamlLimits {
  std::size_t max_bytes = kMaxTextInputBytes;  // 64 MiB of text
  std::size_t max_nodes = 1'000'000;           // nodes after expanding every alias
};

// Parses `text` (named `origin` in messages) after the checks above. InputError on failure.
YAML::Node load_yaml(const std::string& text, const std::string& origin,
                     const YamlLimits& limits = {});

// load_yaml of the file at `path`.
YAML::Node load_yaml_file(const std::string& path, const YamlLimits& limits = {});

inline constexpr double kUnbounded = std::numeric_limits<double>::infinity();

// The valid range of a number field: [lo, hi], each end open or closed (infinite: unbounded).
struct Range {
  double lo = -kUnbounded, hi = kUnbounded;
  bool lo_open = false, hi_open = false;

  static Range any() { return {}; }
  static Range positive() { return {0.0, kUnbounded, true, false}; }
  static Range non_negative() { return {0.0, kUnbounded, false, false}; }
  static Range at_least(double lo) { return {lo, kUnbounded, false, false}; }
  static Range between(double lo, double hi) { return {lo, hi, false, false}; }
  // [lo, hi)
  static Range from_below(double lo, double hi) { return {lo, hi, false, true}; }
};

// "must be > 0 (got -3)" if `value` is outside `range` (or not finite), nullopt if inside.
std::optional<std::string> range_violation(double value, const Range& range);

// The range as text: "> 0", ">= 1", "in [0, 1)", "any finite number".
std::string describe(const Range& range);

// The finite number a scalar node holds (decimal or exponent form, as strtod reads it), or
// nullopt if it holds something else.
std::optional<double> scalar_number(const YAML::Node& node);

// The 1-based line of `node`, or 0 if it has none (a missing key).
int line_of(const YAML::Node& node);

}  // namespace keelson::modeling
