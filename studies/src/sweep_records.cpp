// Sweep records, journal and outputs (sweep_records.hpp).
#include "sweep_records.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <system_error>

#include "keelson/common/atomic_file.hpp"
#include "keelson/common/error.hpp"
#include "keelson/common/format.hpp"
#include "keelson/common/input_file.hpp"

namespace keelson::studies::detail {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json number(double v) {
  return std::isfinite(v) ? json(v) : json();
}
double number(const json& j) {
  return j.is_number() ? j.get<double>() : std::numeric_limits<double>::quiet_NaN();
}
json text_or_null(const std::string& text) {
  return text.empty() ? json() : json(text);
}

json axes_json(const SweepPoint& p) {
  json axes = json::object();
  for (const auto& [axis, v] : p.axes) axes[axis] = v;
  return axes;
}

}  // namespace

json case_record(const SweepPoint& p, const std::vector<ScenarioRun>& runs,
                 const std::string& failure) {
  json out = json::array();
  for (const ScenarioRun& r : runs) {
    json tracking = json::array();
    for (const auto& m : r.tracking)
      tracking.push_back({{"signal", m.signal},
                          {"iae", number(m.iae)},
                          {"max_abs_error", number(m.max_abs_error)},
                          {"overshoot", number(m.overshoot)}});
    out.push_back({{"controller", r.kind},
                   {"scenario", r.scenario},
                   {"diverged", text_or_null(r.divergence)},
                   {"tracking", tracking},
                   {"bound_violation_time", number(r.bound_violation_time)}});
  }
  return {{"case", p.index},
          {"sample", p.sample ? json(*p.sample) : json()},
          {"axes", axes_json(p)},
          {"failure", text_or_null(failure)},
          {"runs", out}};
}

// ---------------------------------------------------------------------------------------------
// The journal.

namespace {

std::string case_file(std::uint64_t index) {
  return "case-" + std::to_string(index) + ".json";
}

json read_json_file(const fs::path& path) {
  try {
    return json::parse(read_input_file(path.string()));
  } catch (const json::exception& e) {
    throw InputError(path.string() + ": not a sweep journal record (" + e.what() +
                     "); it was not written by this sweep: remove the journal folder to start "
                     "again");
  }
}

}  // namespace

SweepJournal::SweepJournal(fs::path folder, const std::string& hash,
                           const std::vector<SweepPoint>& points, bool resume)
    : folder_(std::move(folder)) {
  if (folder_.empty()) return;
  const json header = {{"spec_hash", hash}, {"cases", points.size()}};
  std::error_code ec;
  if (!fs::exists(folder_ / "journal.json", ec)) {
    if (fs::exists(folder_, ec) && !fs::is_empty(folder_, ec))
      throw InputError(folder_.string() +
                       ": not empty and not a sweep journal; keelson "
                       "writes its journal only into a new folder");
    fs::create_directories(folder_, ec);
    if (ec)
      throw InputError("cannot create the sweep journal " + folder_.string() + ": " + ec.message());
    write_file_atomically(folder_ / "journal.json", header.dump() + "\n");
    return;
  }
  if (!resume)
    throw InputError(folder_.string() +
                     " holds the journal of an earlier run of a sweep: add "
                     "--resume to continue it (its finished cases are kept), or remove it");
  const json old = read_json_file(folder_ / "journal.json");
  if (old != header)
    throw InputError(folder_.string() + ": the journal is of another sweep spec (spec hash " +
                     old.value("spec_hash", std::string("?")) + ", " +
                     std::to_string(old.value("cases", 0)) + " cases; this spec: " + hash + ", " +
                     std::to_string(points.size()) +
                     " cases): its cases cannot be resumed; remove it to start again");
  for (const SweepPoint& p : points) {
    const fs::path file = folder_ / case_file(p.index);
    if (!fs::exists(file, ec)) continue;
    json r = read_json_file(file);
    if (!r.is_object() || r.value("case", json()) != json(p.index) ||
        r.value("axes", json()) != axes_json(p) ||
        r.value("sample", json()) != (p.sample ? json(*p.sample) : json()) || !r.contains("runs"))
      throw InputError(file.string() + ": not the record of case " + std::to_string(p.index) +
                       " of this sweep; remove the journal folder to start again");
    found_.emplace(p.index, std::move(r));
  }
}

void SweepJournal::record(std::uint64_t index, const json& record) const {
  if (!folder_.empty()) write_file_atomically(folder_ / case_file(index), record.dump() + "\n");
}

// ---------------------------------------------------------------------------------------------
// The outputs.

namespace {

std::string cell(double v) {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

// A path as one word of a POSIX shell command: quoted unless made of safe characters only.
std::string shell_word(const std::string& s) {
  const bool safe = !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) ||
           std::string("_./-+=:,").find(c) != std::string::npos;
  });
  if (safe) return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string reproduce(const std::string& spec, std::uint64_t index) {
  return "keelson sweep " + shell_word(spec) + " --case " + std::to_string(index) + " --out case-" +
         std::to_string(index);
}

// The value of `metric` in one run; NaN: the run diverged (or its case failed).
double run_metric(const json& run, const SweepRequirement& r) {
  if (!run["diverged"].is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (r.metric == "bound_violation_time") return number(run["bound_violation_time"]);
  for (const json& t : run["tracking"])
    if (t["signal"] == r.signal) return number(t[r.metric]);
  return std::numeric_limits<double>::quiet_NaN();
}

const json* find_run(const json& record, const std::string& kind, const std::string& scenario) {
  for (const json& run : record["runs"])
    if (run["controller"] == kind && run["scenario"] == scenario) return &run;
  return nullptr;
}

// The kinds x scenarios of the sweep (from the first record that ran).
std::vector<std::pair<std::string, std::string>> run_keys(const std::vector<json>& records) {
  std::vector<std::pair<std::string, std::string>> keys;
  for (const json& r : records) {
    if (r["runs"].empty()) continue;
    for (const json& run : r["runs"]) keys.emplace_back(run["controller"], run["scenario"]);
    break;
  }
  return keys;
}

SweepRequirementResult requirement_result(const SweepPlan& plan, const SweepRequirement& req,
                                          const std::string& kind, const std::string& scenario,
                                          const std::vector<json>& records) {
  SweepRequirementResult out{req, kind, scenario, {}, {}, {}};
  std::vector<std::pair<double, std::uint64_t>> ranked;  // (value, case); NaN = +inf (worst)
  size_t violations = 0;
  for (const json& rec : records) {
    const json* run = find_run(rec, kind, scenario);
    const double v = run ? run_metric(*run, req) : std::numeric_limits<double>::quiet_NaN();
    violations += !(v <= req.max) ? 1 : 0;  // NaN (diverged) violates
    ranked.emplace_back(std::isnan(v) ? std::numeric_limits<double>::infinity() : v,
                        rec["case"].get<std::uint64_t>());
  }
  out.probability = clopper_pearson(violations, records.size(), plan.confidence);
  // Worst first; equal values by case index, so the order is the same for any run.
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  for (size_t i = 0; i < ranked.size() && i < static_cast<size_t>(plan.worst); ++i) {
    out.worst.push_back(ranked[i].second);
    out.worst_values.push_back(
        std::isinf(ranked[i].first) ? std::numeric_limits<double>::quiet_NaN() : ranked[i].first);
  }
  return out;
}

struct Distribution {
  std::string kind, scenario, signal, metric;
  std::vector<double> values;
};

std::vector<Distribution> distributions(const std::vector<json>& records) {
  std::vector<Distribution> out;
  for (const auto& [kind, scenario] : run_keys(records)) {
    std::vector<std::string> signals;
    for (const json& r : records)
      if (const json* run = find_run(r, kind, scenario); run && signals.empty())
        for (const json& t : (*run)["tracking"]) signals.push_back(t["signal"]);
    for (const std::string& signal : signals)
      for (const char* metric : {"iae", "max_abs_error"}) {
        Distribution d{kind, scenario, signal, metric, {}};
        const SweepRequirement probe{kind, scenario, signal, metric, 0.0, ""};
        for (const json& r : records)
          if (const json* run = find_run(r, kind, scenario)) {
            const double v = run_metric(*run, probe);
            if (std::isfinite(v)) d.values.push_back(v);
          }
        out.push_back(std::move(d));
      }
  }
  return out;
}

json distribution_json(const Distribution& d, const SweepPlan& plan, std::string& table) {
  json j = {{"controller", d.kind},
            {"scenario", d.scenario},
            {"signal", d.signal},
            {"metric", d.metric},
            {"cases", d.values.size()}};
  std::vector<double> q;
  if (!d.values.empty()) q = quantiles(d.values, plan.percentiles);
  json percentiles = json::object();
  for (size_t i = 0; i < q.size(); ++i)
    percentiles[format_double(100 * plan.percentiles[i])] = q[i];
  j["percentiles"] = percentiles;
  table += "| " + markdown_cell(d.kind) + " | " + markdown_cell(d.scenario) + " | " +
           markdown_cell(d.signal) + " | " + d.metric + " | " + std::to_string(d.values.size()) +
           " |";
  for (size_t i = 0; i < plan.percentiles.size(); ++i)
    table.append(" ").append(i < q.size() ? cell(q[i]) : "-").append(" |");
  if (d.values.size() >= 2) {
    const MeanInterval m = mean_interval(d.values, plan.confidence);
    j["mean"] = m.mean;
    j["mean_interval"] = {m.lower, m.upper};
    table += " " + cell(m.mean) + " | [" + cell(m.lower) + ", " + cell(m.upper) + "] |\n";
  } else {
    j["mean"] = nullptr;
    j["mean_interval"] = nullptr;
    table += " - | - |\n";
  }
  return j;
}

std::string axes_text(const json& axes) {
  std::string out;
  for (const auto& [axis, v] : axes.items())
    out += (out.empty() ? "" : ", ") + axis + " = " + format_double(v.get<double>());
  return out.empty() ? "-" : out;
}

// cases.csv: case, sample, the axes, then per kind and scenario its metrics.
std::string cases_csv(const std::vector<SweepPoint>& points, const std::vector<json>& records) {
  std::string csv = "case,sample";
  for (const auto& [axis, v] :
       points.empty() ? std::vector<std::pair<std::string, double>>{} : points[0].axes)
    csv += "," + axis;
  const std::vector<Distribution> columns = distributions(records);
  for (const Distribution& d : columns)
    csv += "," + d.kind + "." + d.scenario + "." + d.signal + "." + d.metric;
  for (const auto& [kind, scenario] : run_keys(records))
    csv += "," + kind + "." + scenario + ".bound_violation_time," + kind + "." + scenario +
           ".diverged";
  csv += "\n";
  for (const json& r : records) {
    csv += std::to_string(r["case"].get<std::uint64_t>()) + "," +
           (r["sample"].is_null() ? "" : r["sample"].dump());
    // The point's axes, in sweep_axes() order (the record's JSON object sorts them by name).
    for (const auto& [axis, v] : points[r["case"].get<std::size_t>()].axes)
      csv.append(",").append(format_double(v));
    for (const Distribution& d : columns) {
      const json* run = find_run(r, d.kind, d.scenario);
      const double v = run ? run_metric(*run, {d.kind, d.scenario, d.signal, d.metric, 0.0, ""})
                           : std::numeric_limits<double>::quiet_NaN();
      csv.append(",").append(std::isfinite(v) ? format_double(v) : std::string());
    }
    for (const auto& [kind, scenario] : run_keys(records)) {
      const json* run = find_run(r, kind, scenario);
      const double t = run ? run_metric(*run, {kind, scenario, "", "bound_violation_time", 0.0, ""})
                           : std::numeric_limits<double>::quiet_NaN();
      csv.append(",").append(std::isfinite(t) ? format_double(t) : std::string());
      csv.append(run && (*run)["diverged"].is_null() ? ",0" : ",1");
    }
    csv += "\n";
  }
  return csv;
}

// One requirement row: its summary.json entry, and its rows of the requirements and worst-case
// tables.
json requirement_json(const SweepRequirementResult& r, const std::string& spec_path,
                      const std::vector<json>& records, std::string& req_table,
                      std::string& worst_table) {
  json worst = json::array();
  for (size_t i = 0; i < r.worst.size(); ++i) {
    const json& rec = records[r.worst[i]];
    worst.push_back({{"case", r.worst[i]},
                     {"value", number(r.worst_values[i])},
                     {"sample", rec["sample"]},
                     {"axes", rec["axes"]},
                     {"command", reproduce(spec_path, r.worst[i])}});
    worst_table +=
        "| " + markdown_cell(r.requirement.text) + " | " + markdown_cell(r.kind) + " | " +
        markdown_cell(r.scenario) + " | " + std::to_string(r.worst[i]) + " | " +
        (std::isnan(r.worst_values[i]) ? std::string("diverged") : cell(r.worst_values[i])) +
        " | " + (rec["sample"].is_null() ? std::string("-") : rec["sample"].dump()) + " | " +
        markdown_cell(axes_text(rec["axes"])) + " | `" +
        markdown_cell(reproduce(spec_path, r.worst[i])) + "` |\n";
  }
  const ProportionInterval& p = r.probability;
  const json out = {{"requirement", r.requirement.text},
                    {"controller", r.kind},
                    {"scenario", r.scenario},
                    {"metric", r.requirement.metric},
                    {"signal", r.requirement.signal},
                    {"max", r.requirement.max},
                    {"cases", p.n},
                    {"violations", p.k},
                    {"probability", p.estimate},
                    {"interval", {p.lower, p.upper}},
                    {"confidence", p.confidence},
                    {"worst", worst}};
  req_table += "| " + markdown_cell(r.requirement.text) + " | " + markdown_cell(r.kind) + " | " +
               markdown_cell(r.scenario) + " | " + std::to_string(p.k) + " | " +
               std::to_string(p.n) + " | " + cell(p.estimate) + " | [" + cell(p.lower) + ", " +
               cell(p.upper) + "] |\n";
  return out;
}

}  // namespace

SweepOutputs sweep_outputs(const SweepPlan& plan, const std::string& spec_path,
                           const std::string& hash, const std::vector<SweepPoint>& points,
                           const std::vector<json>& records,
                           const std::optional<SampleSet>& samples) {
  SweepOutputs o;
  std::string dist_table = "| controller | scenario | signal | metric | cases |";
  for (double p : plan.percentiles) dist_table += " p" + format_double(100 * p) + " |";
  dist_table +=
      " mean | mean " + format_double(100 * plan.confidence) + " % CI |\n|---|---|---|---|---|";
  for (size_t i = 0; i < plan.percentiles.size() + 2; ++i) dist_table += "---|";
  dist_table += "\n";
  json metrics = json::array();
  for (const Distribution& d : distributions(records))
    metrics.push_back(distribution_json(d, plan, dist_table));
  std::string req_table =
      "| requirement | controller | scenario | violations | cases | "
      "probability | " +
      format_double(100 * plan.confidence) +
      " % Clopper-Pearson |\n|---|---|---|---|---|---|---|\n";
  std::string worst_table =
      "| requirement | controller | scenario | case | value | sample | axes | "
      "reproduce |\n|---|---|---|---|---|---|---|---|\n";
  json reqs = json::array();
  for (const SweepRequirement& req : plan.requirements)
    for (const auto& [kind, scenario] : run_keys(records)) {
      if ((!req.kind.empty() && req.kind != kind) ||
          (!req.scenario.empty() && req.scenario != scenario))
        continue;
      SweepRequirementResult r = requirement_result(plan, req, kind, scenario, records);
      reqs.push_back(requirement_json(r, spec_path, records, req_table, worst_table));
      o.requirements.push_back(std::move(r));
    }
  size_t failed = 0;
  for (const json& r : records) failed += r["failure"].is_null() ? 0 : 1;
  o.summary = {{"spec_hash", hash},
               {"cases", points.size()},
               {"failed_cases", failed},
               {"samples", samples ? samples->to_json() : json()},
               {"design_point",
                "the controllers are designed once, at the design spec's "
                "operating point; every case verifies them there"},
               {"metrics", metrics},
               {"requirements", reqs}};
  o.table = "# keelson sweep: " + markdown_cell(spec_path) + "\n\n" +
            std::to_string(points.size()) +
            " cases; the controllers are designed once, at the design spec's operating point.\n\n"
            "## Distributions (runs that did not diverge)\n\n" +
            dist_table +
            (reqs.empty() ? ""
                          : "\n## Requirements (a diverged run violates)\n\n" + req_table +
                                "\n## Worst cases\n\n" + worst_table);
  o.cases_csv = cases_csv(points, records);
  return o;
}

}  // namespace keelson::studies::detail
