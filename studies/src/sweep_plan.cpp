// Reading a sweep spec (sweep_plan.hpp); the format is docs/sweeps.md.
#include "sweep_plan.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <system_error>

#include "keelson/common/format.hpp"
#include "keelson/modeling/waves.hpp"
#include "random_stream.hpp"

namespace keelson::studies::detail {

namespace {

using modeling::Range;

bool integer_axis(const std::string& axis) {
  return axis == "wave_seed" || axis == "sea_state";
}

// One value of `axis`, checked against its range: a speed is not negative, a significant height
// positive, a WMO sea-state code one with an upper bound (1 .. 8), a seed a non-negative integer.
double axis_value(const SpecFile& s, const YAML::Node& node, const std::string& field,
                  const std::string& axis) {
  if (axis == "wave_seed") return s.integer(node, field, 0);
  if (axis == "sea_state") return s.integer(node, field, 1, 8);
  if (axis == "current_speed") return s.number(node, field, Range::non_negative());
  if (axis == "significant_height") return s.number(node, field, Range::positive());
  return s.number(node, field);  // a direction [deg]
}

void read_sampler(const SpecFile& s, const YAML::Node& node, SweepPlan& p) {
  if (!node) return;
  p.sampler_node = node;  // (yaml-cpp refuses to assign a missing node)
  if (node.IsScalar() && node.Scalar() == "none") return;
  s.check_keys(node, {"source", "seed", "first", "count", "ranges"}, "sampler");
  if (!node["source"])
    throw s.error(node, "sampler.source", "missing (uncertainty, ranges or none)");
  const std::string source = s.text(node["source"], "sampler.source");
  if (source != "uncertainty" && source != "ranges" && source != "none")
    throw s.error(node["source"], "sampler.source",
                  "'" + source +
                      "' is not uncertainty (the vehicle's covariance and stated "
                      "deviations, plus any ranges), ranges or none");
  if (source == "none") {
    for (const char* key : {"seed", "first", "count", "ranges"})
      if (node[key])
        throw s.error(node[key], std::string("sampler.") + key, "means nothing with source: none");
    return;
  }
  SamplerOptions o;
  o.use_uncertainty = source == "uncertainty";
  if (node["seed"]) o.seed = static_cast<std::uint64_t>(s.integer(node["seed"], "sampler.seed", 0));
  if (node["first"])
    p.first = static_cast<std::uint64_t>(s.integer(node["first"], "sampler.first", 0));
  if (!node["count"]) throw s.error(node, "sampler.count", "missing (the number of draws)");
  p.count = static_cast<std::uint64_t>(s.integer(node["count"], "sampler.count", 1, 1'000'000));
  const YAML::Node ranges = node["ranges"];
  if (source == "ranges" && !ranges)
    throw s.error(node, "sampler.ranges", "missing (source: ranges draws only these)");
  if (ranges) {
    if (!ranges.IsMap()) throw s.error(ranges, "sampler.ranges", "expected NAME: [min, max]");
    for (const auto& kv : ranges) {
      const std::string name = kv.first.as<std::string>();
      const std::string field = "sampler.ranges." + name;
      if (!kv.second.IsSequence() || kv.second.size() != 2)
        throw s.error(kv.second, field, "expected [min, max]");
      o.ranges.push_back(
          {name, s.number(kv.second[0], field + "[0]"), s.number(kv.second[1], field + "[1]")});
    }
  }
  p.sampler = o;
}

// axes: {NAME: [values]}: the full product.
void read_grid(const SpecFile& s, const YAML::Node& node, SweepPlan& p) {
  if (!node) return;
  const std::vector<std::string>& axes = sweep_axes();
  s.check_keys(node, std::set<std::string>(axes.begin(), axes.end()), "axes");
  for (const std::string& axis : axes) {
    const YAML::Node values = node[axis];
    if (!values) continue;
    const std::string field = "axes." + axis;
    if (!values.IsSequence() || values.size() == 0)
      throw s.error(values, field, "expected a list of values");
    std::vector<double> v;
    for (size_t i = 0; i < values.size(); ++i)
      v.push_back(axis_value(s, values[i], field + "[" + std::to_string(i) + "]", axis));
    p.grid.emplace_back(axis, v);
  }
}

// random: {count: M, seed: S, axes: {NAME: [min, max]}}: M uniform draws.
void read_random(const SpecFile& s, const YAML::Node& node, SweepPlan& p) {
  if (!node) return;
  s.check_keys(node, {"count", "seed", "axes"}, "random");
  if (!node["count"]) throw s.error(node, "random.count", "missing (the number of draws)");
  p.random_count =
      static_cast<std::uint64_t>(s.integer(node["count"], "random.count", 1, 1'000'000));
  if (node["seed"])
    p.random_seed = static_cast<std::uint64_t>(s.integer(node["seed"], "random.seed", 0));
  const YAML::Node axes = node["axes"];
  if (!axes || !axes.IsMap() || axes.size() == 0)
    throw s.error(axes ? axes : node, "random.axes",
                  "expected NAME: [min, max] for each axis drawn");
  const std::vector<std::string>& known = sweep_axes();
  s.check_keys(axes, std::set<std::string>(known.begin(), known.end()), "random.axes");
  for (const std::string& axis : known) {
    const YAML::Node r = axes[axis];
    if (!r) continue;
    const std::string field = "random.axes." + axis;
    if (std::any_of(p.grid.begin(), p.grid.end(), [&](const auto& g) { return g.first == axis; }))
      throw s.error(r, field, "is also listed under axes: an axis is listed or drawn, not both");
    if (!r.IsSequence() || r.size() != 2) throw s.error(r, field, "expected [min, max]");
    const double lo = axis_value(s, r[0], field + "[0]", axis),
                 hi = axis_value(s, r[1], field + "[1]", axis);
    if (!(lo < hi)) throw s.error(r, field, "min must be below max");
    p.random.emplace_back(axis, std::make_pair(lo, hi));
  }
}

// The axes that go together: a current is a speed and a direction; a sea is one height.
void check_axis_pairs(const SpecFile& s, SweepPlan& p) {
  std::set<std::string> given;
  for (const auto& g : p.grid) given.insert(g.first);
  for (const auto& r : p.random) given.insert(r.first);
  if (given.count("current_speed") != given.count("current_towards_deg"))
    throw s.error(s.root()["axes"] ? s.root()["axes"] : s.root()["random"],
                  given.count("current_speed") ? "current_towards_deg" : "current_speed",
                  "a current is swept as a speed and the direction it flows towards: give both "
                  "current_speed and current_towards_deg");
  if (given.count("significant_height") && given.count("sea_state"))
    throw s.error(s.root()["axes"] ? s.root()["axes"] : s.root()["random"], "sea_state",
                  "give the sea as significant_height or as sea_state, not both");
  p.waves = given.count("significant_height") || given.count("sea_state") ||
            given.count("wave_towards_deg") || given.count("wave_seed");
}

SweepRequirement read_requirement(const SpecFile& s, const YAML::Node& node,
                                  const std::string& field) {
  s.check_keys(node, {"metric", "signal", "max", "controller", "scenario"}, field);
  for (const char* key : {"metric", "max"})
    if (!node[key]) throw s.error(node, field + "." + key, "missing");
  SweepRequirement r;
  r.metric = s.text(node["metric"], field + ".metric");
  const std::set<std::string> metrics = {"iae", "max_abs_error", "overshoot",
                                         "bound_violation_time"};
  if (!metrics.count(r.metric))
    throw s.error(
        node["metric"], field + ".metric",
        "'" + r.metric + "' is not iae, max_abs_error, overshoot or bound_violation_time");
  const bool needs_signal = r.metric != "bound_violation_time";
  if (needs_signal != static_cast<bool>(node["signal"]))
    throw s.error(node, field + ".signal",
                  needs_signal ? "missing (the tracked state, e.g. psi)"
                               : "bound_violation_time is of the run, not of a signal");
  if (needs_signal) r.signal = s.text(node["signal"], field + ".signal");
  r.max = s.number(node["max"], field + ".max");
  if (node["controller"]) r.kind = s.text(node["controller"], field + ".controller");
  if (node["scenario"]) r.scenario = s.text(node["scenario"], field + ".scenario");
  r.text = (r.kind.empty() ? "" : r.kind + " ") + (r.scenario.empty() ? "" : r.scenario + " ") +
           r.metric + (r.signal.empty() ? "" : " " + r.signal) + " <= " + format_double(r.max);
  return r;
}

void read_statistics(const SpecFile& s, const YAML::Node& node, SweepPlan& p) {
  if (!node) return;
  s.check_keys(node, {"confidence", "percentiles"}, "statistics");
  if (node["confidence"]) {
    p.confidence = s.number(node["confidence"], "statistics.confidence");
    if (!(p.confidence > 0.0 && p.confidence < 1.0))
      throw s.error(node["confidence"], "statistics.confidence", "must be in (0, 1)");
  }
  if (!node["percentiles"]) return;
  const YAML::Node ps = node["percentiles"];
  if (!ps.IsSequence() || ps.size() == 0)
    throw s.error(ps, "statistics.percentiles", "expected a list of percentages");
  p.percentiles.clear();
  for (size_t i = 0; i < ps.size(); ++i) {
    const std::string field = "statistics.percentiles[" + std::to_string(i) + "]";
    const double v = s.number(ps[i], field);
    if (!(v >= 0.0 && v <= 100.0)) throw s.error(ps[i], field, "must be in [0, 100] (percent)");
    p.percentiles.push_back(v / 100.0);
  }
}

}  // namespace

SweepPlan read_sweep_plan(const SpecFile& s) {
  const YAML::Node& root = s.root();
  s.check_keys(root, {"design", "sampler", "axes", "random", "requirements", "statistics", "worst"},
               "");
  SweepPlan p;
  if (!root["design"]) throw s.error(root, "design", "missing (the design spec to verify)");
  p.design = s.resolve(s.text(root["design"], "design"));
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p.design, ec))
    throw s.error(root["design"], "design",
                  "no design spec " + p.design + " (a path relative to this file's folder)");
  read_sampler(s, root["sampler"], p);
  read_grid(s, root["axes"], p);
  read_random(s, root["random"], p);
  check_axis_pairs(s, p);
  if (root["requirements"]) {
    const YAML::Node reqs = root["requirements"];
    if (!reqs.IsSequence()) throw s.error(reqs, "requirements", "expected a list");
    for (size_t i = 0; i < reqs.size(); ++i) {
      p.requirements.push_back(
          read_requirement(s, reqs[i], "requirements[" + std::to_string(i) + "]"));
      p.requirement_nodes.push_back(reqs[i]);
    }
  }
  read_statistics(s, root["statistics"], p);
  if (root["worst"]) p.worst = s.integer(root["worst"], "worst", 0, 1000);
  return p;
}

namespace {

// Random draw m of the random axes, in sweep_axes() order, from stream (seed, m).
std::vector<std::pair<std::string, double>> random_draw(const SweepPlan& p, std::uint64_t m) {
  std::mt19937_64 rng = stream(p.random_seed, m);
  std::vector<std::pair<std::string, double>> out;
  for (const auto& [axis, range] : p.random) {
    const double u = open_uniform(rng);
    const auto [lo, hi] = range;
    // Integers lo .. hi with equal probability; a continuous value uniform on (lo, hi).
    out.emplace_back(axis, integer_axis(axis) ? std::min(hi, lo + std::floor(u * (hi - lo + 1.0)))
                                              : lo + u * (hi - lo));
  }
  return out;
}

RunConditions conditions(const std::vector<std::pair<std::string, double>>& axes) {
  RunConditions c;
  double speed = 0.0, towards = 0.0;
  bool current = false;
  for (const auto& [axis, v] : axes) {
    if (axis == "current_speed") speed = v, current = true;
    if (axis == "current_towards_deg") towards = v * M_PI / 180.0;
    if (axis == "significant_height") c.significant_height = v;
    if (axis == "sea_state")
      c.significant_height = modeling::waves::sea_state_significant_height(static_cast<int>(v));
    if (axis == "wave_towards_deg") c.wave_direction = v * M_PI / 180.0;
    if (axis == "wave_seed") c.wave_seed = static_cast<std::uint64_t>(v);
  }
  // NED: north, east; a current in the horizontal plane.
  if (current)
    c.current = Eigen::Vector3d(speed * std::cos(towards), speed * std::sin(towards), 0.0);
  return c;
}

}  // namespace

std::vector<SweepPoint> sweep_points(const SweepPlan& p,
                                     const std::vector<std::optional<std::uint64_t>>& samples) {
  size_t grid = 1;
  for (const auto& g : p.grid) grid *= g.second.size();
  const std::uint64_t draws = std::max<std::uint64_t>(1, p.random_count);
  std::vector<SweepPoint> points;
  for (const auto& sample : samples)
    for (size_t gi = 0; gi < grid; ++gi)
      for (std::uint64_t m = 0; m < draws; ++m) {
        SweepPoint pt;
        pt.index = points.size();
        pt.sample = sample;
        // Grid point gi in mixed radix, the last axis fastest.
        std::vector<std::pair<std::string, double>> listed(p.grid.size());
        size_t rest = gi;
        for (size_t a = p.grid.size(); a-- > 0;) {
          listed[a] = {p.grid[a].first, p.grid[a].second[rest % p.grid[a].second.size()]};
          rest /= p.grid[a].second.size();
        }
        std::vector<std::pair<std::string, double>> drawn;
        if (p.random_count > 0) drawn = random_draw(p, m);
        for (const std::string& axis : sweep_axes()) {  // one order for both kinds of axis
          for (const auto& l : listed)
            if (l.first == axis) pt.axes.push_back(l);
          for (const auto& d : drawn)
            if (d.first == axis) pt.axes.push_back(d);
        }
        pt.conditions = conditions(pt.axes);
        points.push_back(std::move(pt));
      }
  return points;
}

}  // namespace keelson::studies::detail
