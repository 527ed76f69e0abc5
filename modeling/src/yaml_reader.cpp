// Typed reads of YAML nodes with located errors (yaml_reader.hpp).
#include "keelson/modeling/yaml_reader.hpp"

#include <algorithm>
#include <cmath>

#include "keelson/common/format.hpp"
#include "keelson/common/input_text.hpp"

namespace keelson::modeling {

std::string YamlReader::where_line(int line, const std::string& field) const {
  std::string out = origin_;  // appended: ":" + ... trips GCC 12's -Wrestrict false positive
  if (line > 0) out.append(":").append(std::to_string(line));
  out.append(": ");
  if (!field.empty()) out.append(echo(field)).append(": ");
  return out;
}

std::string YamlReader::where(const YAML::Node& node, const std::string& field) const {
  return where_line(line_of(node), field);
}

YamlError YamlReader::error(const YAML::Node& node, const std::string& field,
                            const std::string& what) const {
  return error_at(line_of(node), field, what);
}

YamlError YamlReader::error_at(int line, const std::string& field, const std::string& what) const {
  return YamlError(where_line(line, field) + what, origin_, line > 0 ? line : 0, field);
}

void YamlReader::fail(const YAML::Node& node, const std::string& field,
                      const std::string& what) const {
  throw error(node, field, what);
}

std::string YamlReader::join(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string YamlReader::index(const std::string& field, std::size_t i) {
  return field + "[" + std::to_string(i) + "]";
}

std::string YamlReader::key(const YAML::Node& node, const std::string& field) const {
  if (!node.IsScalar()) {
    const char* kind = node.IsNull() ? "null" : node.IsSequence() ? "a list" : "a mapping";
    fail(node, field.empty() ? "(top level)" : field,
         std::string("a key must be a plain name, not ") + kind);
  }
  return node.Scalar();
}

const YAML::Node& YamlReader::mapping(const YAML::Node& node, const std::string& field) const {
  if (!node.IsMap()) fail(node, field, "expected a mapping of names");
  return node;
}

void YamlReader::check_keys(const YAML::Node& map, const std::string& field,
                            const std::vector<std::string>& allowed) const {
  if (!map.IsMap()) fail(map, field, "expected a mapping (key: value)");
  for (const auto& kv : map) {
    const std::string name = key(kv.first, field);
    if (std::find(allowed.begin(), allowed.end(), name) != allowed.end()) continue;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    fail(kv.first, join(field, name), "unknown key '" + echo(name) + "' (allowed: " + list + ")");
  }
}

double YamlReader::number(const YAML::Node& node, const std::string& field,
                          const Range& range) const {
  if (!node.IsDefined()) fail(node, field, "required field is missing");
  if (!node.IsScalar()) fail(node, field, "expected a number");
  const std::optional<double> value = scalar_number(node);
  if (!value) {
    double v = 0.0;  // YAML's .nan and .inf are numbers, but not finite ones
    if (YAML::convert<double>::decode(node, v))
      fail(node, field, "must be finite, got '" + echo(node.Scalar()) + "'");
    std::string what = "'";  // appended: "'" + ... trips GCC 12's -Wrestrict false positive
    what.append(echo(node.Scalar())).append("' is not a number");
    fail(node, field, what);
  }
  if (const auto bad = range_violation(*value, range)) fail(node, field, *bad);
  return *value;
}

double YamlReader::number(const YAML::Node& map, const std::string& key, const std::string& parent,
                          std::optional<double> fallback, const Range& range) const {
  const YAML::Node node = map[key];
  if (!node) {
    if (fallback) return *fallback;
    fail(map, join(parent, key), "required field is missing");
  }
  return number(node, join(parent, key), range);
}

int YamlReader::integer(const YAML::Node& node, const std::string& field, int lo, int hi) const {
  const double v = number(node, field, Range::between(lo, hi));
  if (v != std::floor(v))
    fail(node, field, "must be a whole number (got " + echo(node.Scalar()) + ")");
  return static_cast<int>(v);
}

int YamlReader::integer(const YAML::Node& map, const std::string& key, const std::string& parent,
                        int fallback, int lo, int hi) const {
  const YAML::Node node = map[key];
  return node ? integer(node, join(parent, key), lo, hi) : fallback;
}

std::vector<double> YamlReader::numbers(const YAML::Node& node, const std::string& field) const {
  if (!node.IsDefined()) fail(node, field, "required field is missing");
  if (!node.IsSequence()) fail(node, field, "expected a list of numbers, e.g. [0.2, 0.4]");
  std::vector<double> out;
  for (std::size_t i = 0; i < node.size(); ++i) out.push_back(number(node[i], index(field, i)));
  return out;
}

std::vector<double> YamlReader::numbers(const YAML::Node& map, const std::string& key,
                                        const std::string& parent) const {
  const YAML::Node node = map[key];
  if (!node) fail(map, join(parent, key), "required field is missing");
  return numbers(node, join(parent, key));
}

std::string YamlReader::text(const YAML::Node& node, const std::string& field) const {
  if (!node.IsDefined()) fail(node, field, "required field is missing");
  if (!node.IsScalar()) fail(node, field, "expected a text value");
  return node.Scalar();
}

std::string YamlReader::text(const YAML::Node& map, const std::string& key,
                             const std::string& parent, std::optional<std::string> fallback) const {
  const YAML::Node node = map[key];
  if (!node) {
    if (fallback) return *fallback;
    fail(map, join(parent, key), "required field is missing");
  }
  return text(node, join(parent, key));
}

bool YamlReader::flag(const YAML::Node& node, const std::string& field) const {
  bool value = false;
  if (!node.IsScalar() || !YAML::convert<bool>::decode(node, value))
    fail(node, field, "expected true or false");
  return value;
}

bool YamlReader::flag(const YAML::Node& map, const std::string& key, const std::string& parent,
                      bool fallback) const {
  const YAML::Node node = map[key];
  return node ? flag(node, join(parent, key)) : fallback;
}

std::vector<std::string> YamlReader::names(const YAML::Node& node, const std::string& field) const {
  if (!node.IsSequence() || node.size() == 0)
    fail(node, field, "expected a list of names, e.g. [z, theta]");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < node.size(); ++i) out.push_back(text(node[i], index(field, i)));
  return out;
}

}  // namespace keelson::modeling
