// The checked YAML loader (yaml_input.hpp).
#include "keelson/modeling/yaml_input.hpp"

#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>
#include <vector>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include "keelson/common/error.hpp"
#include "keelson/common/format.hpp"
#include "keelson/common/input_text.hpp"
#include "keelson/modeling/yaml_reader.hpp"

namespace keelson::modeling {

namespace {

// One pass over the parser's events, before any node is built: counts the nodes of the document
// with every alias expanded (an alias costs the size of its anchored node, recorded when that
// node ends) and checks the keys of each mapping. Linear in the text, whatever the aliases.
class DocumentCheck : public YAML::EventHandler {
 public:
  DocumentCheck(const std::string& origin, std::size_t max_nodes)
      : origin_(origin), max_nodes_(max_nodes) {}

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    leaf(mark, anchor, nullptr);
  }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    key_or_value(mark, nullptr);
    const auto it = sizes_.find(anchor);
    const std::size_t n = it == sizes_.end() ? 1 : it->second;
    add(mark, n);
    credit_parent(n);
  }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                const std::string& value) override {
    leaf(mark, anchor, &value);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    open(mark, anchor, false);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    open(mark, anchor, true);
  }
  void OnMapEnd() override { close(); }

 private:
  struct Frame {
    bool is_map = false;
    bool at_key = true;  // a mapping's next child is a key
    YAML::anchor_t anchor = 0;
    std::size_t nodes = 1;            // this node and its expanded children
    std::map<std::string, int> keys;  // key -> line, for a mapping
  };

  // `n` more nodes in the document (an alias counts its anchored node's size).
  void add(const YAML::Mark& mark, std::size_t n) {
    total_ += n;  // no overflow: both terms are at most max_nodes_ + 1
    if (total_ > max_nodes_)
      throw InputError(origin_ + ":" + std::to_string(mark.line + 1) +
                       ": the document expands to more than " + std::to_string(max_nodes_) +
                       " YAML nodes (through its aliases, *name); write the values out or use "
                       "fewer aliases");
  }
  void credit_parent(std::size_t n) {
    if (!stack_.empty()) stack_.back().nodes += n;
  }

  // A child of the innermost collection: a mapping key is checked against the earlier ones.
  void key_or_value(const YAML::Mark& mark, const std::string* scalar) {
    if (stack_.empty() || !stack_.back().is_map) return;
    Frame& f = stack_.back();
    if (f.at_key && scalar) {
      const auto [it, inserted] = f.keys.emplace(*scalar, mark.line + 1);
      if (!inserted)
        throw YamlReader(origin_).error_at(
            mark.line + 1, "",
            "duplicate key '" + echo(*scalar) + "' (first given at line " +
                std::to_string(it->second) + "); give each key once");
    }
    f.at_key = !f.at_key;
  }

  void leaf(const YAML::Mark& mark, YAML::anchor_t anchor, const std::string* scalar) {
    key_or_value(mark, scalar);
    add(mark, 1);
    credit_parent(1);
    if (anchor) sizes_[anchor] = 1;
  }

  void open(const YAML::Mark& mark, YAML::anchor_t anchor, bool is_map) {
    key_or_value(mark, nullptr);
    add(mark, 1);
    Frame f;
    f.is_map = is_map;
    f.anchor = anchor;
    stack_.push_back(std::move(f));
  }

  void close() {
    const Frame f = std::move(stack_.back());
    stack_.pop_back();
    if (f.anchor) sizes_[f.anchor] = f.nodes;
    credit_parent(f.nodes);
  }

  const std::string& origin_;
  std::size_t max_nodes_;
  std::size_t total_ = 0;
  std::vector<Frame> stack_;
  std::map<YAML::anchor_t, std::size_t> sizes_;
};

}  // namespace

YAML::Node load_yaml(const std::string& text, const std::string& origin, const YamlLimits& limits) {
  if (text.size() > limits.max_bytes)
    throw InputError(origin + ": " + std::to_string(text.size()) + " bytes, more than the " +
                     std::to_string(limits.max_bytes) + " a keelson YAML file may have");
  if (const auto bad = first_invalid_utf8(text))
    throw InputError(origin + ":" + std::to_string(line_of_offset(text, *bad)) +
                     ": not valid UTF-8 text (byte " + std::to_string(*bad) +
                     "); save the file as UTF-8");
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    DocumentCheck check(origin, limits.max_nodes);
    parser.HandleNextDocument(check);
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw YamlReader(origin).error_at(e.mark.line + 1, "", "YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw InputError(origin + ": YAML error: " + e.msg);
  }
}

YAML::Node load_yaml_file(const std::string& path, const YamlLimits& limits) {
  return load_yaml(read_input_file(path, limits.max_bytes), path, limits);
}

std::string describe(const Range& r) {
  const bool has_lo = std::isfinite(r.lo), has_hi = std::isfinite(r.hi);
  if (has_lo && has_hi)
    return std::string("in ") + (r.lo_open ? "(" : "[") + format_double(r.lo) + ", " +
           format_double(r.hi) + (r.hi_open ? ")" : "]");
  if (has_lo) return std::string(r.lo_open ? "> " : ">= ") + format_double(r.lo);
  if (has_hi) return std::string(r.hi_open ? "< " : "<= ") + format_double(r.hi);
  return "a finite number";
}

std::optional<std::string> range_violation(double v, const Range& r) {
  const bool below = r.lo_open ? !(v > r.lo) : !(v >= r.lo);
  const bool above = r.hi_open ? !(v < r.hi) : !(v <= r.hi);
  if (std::isfinite(v) && !below && !above) return std::nullopt;
  return "must be " + describe(r) + " (got " + format_double(v) + ")";
}

std::optional<double> scalar_number(const YAML::Node& node) {
  if (!node.IsDefined() || !node.IsScalar()) return std::nullopt;
  const std::string& s = node.Scalar();
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  // strtod also reads "nan", "inf" and hexadecimal; YAML's own .inf / .nan are not numbers here.
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

int line_of(const YAML::Node& node) {
  return node.IsDefined() && node.Mark().line >= 0 ? node.Mark().line + 1 : 0;
}

}  // namespace keelson::modeling
