// Monte Carlo sweeps over sampled vehicles (sweep_study.hpp).
#include "keelson/studies/sweep_study.hpp"

#include <algorithm>
#include <numeric>

#include "keelson/common/error.hpp"
#include "keelson/common/format.hpp"
#include "sweep_cases.hpp"

namespace keelson::studies {

namespace {

void check_options(const SweepOptions& o) {
  if (o.count == 0) throw InputError("sweep: count must be at least 1");
  if (o.threads < 1)
    throw InputError("sweep: threads must be at least 1 (got " + std::to_string(o.threads) + ")");
  for (double p : o.percentiles)
    if (!(p >= 0.0 && p <= 1.0))
      throw InputError("sweep: percentiles are fractions in [0, 1] (got " + format_double(p) + ")");
  if (!(o.confidence > 0.0 && o.confidence < 1.0))
    throw InputError("sweep: confidence must be in (0, 1) (got " + format_double(o.confidence) +
                     ")");
}

// The cases, each written to its own slot: the order is the samples', whatever thread ran it.
std::vector<SweepCase> run_cases(const StudyDesigns& designs, const VehicleSampler& sampler,
                                 const std::vector<const ParameterDraw*>& draws, int threads) {
  std::vector<SweepCase> cases(draws.size());
  std::vector<std::size_t> order(draws.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  detail::CaseQueue queue(std::move(order), {});
  detail::run_case_loop(queue, threads, [&](std::size_t i) {
    SweepCase& c = cases[i];
    c.sample = draws[i]->index;
    try {
      c.runs = designs.run(sampler.vehicle(draws[i]->values));
    } catch (const NumericalError& e) {
      c.failure = e.what();
    }  // anything else (bad input) fails the sweep, after the other threads stop
  });
  return cases;
}

SweepMetric metric(const std::vector<SweepCase>& cases, size_t run, size_t loop, bool iae,
                   const SweepOptions& o) {
  SweepMetric m;
  for (const SweepCase& c : cases) {
    if (!c.failure.empty() || !c.runs[run].divergence.empty()) continue;
    const ScenarioRun& r = c.runs[run];
    m.kind = r.kind;
    m.scenario = r.scenario;
    m.signal = r.tracking[loop].signal;
    m.values.push_back(iae ? r.tracking[loop].iae : r.tracking[loop].max_abs_error);
  }
  m.metric = iae ? "iae" : "max_abs_error";
  if (!m.values.empty()) m.percentiles = quantiles(m.values, o.percentiles);
  if (m.values.size() >= 2) m.mean = mean_interval(m.values, o.confidence);
  return m;
}

nlohmann::json result_json(const SweepResult& r) {
  nlohmann::json metrics = nlohmann::json::array(), violations = nlohmann::json::array();
  for (const SweepMetric& m : r.metrics)
    metrics.push_back({{"controller", m.kind},
                       {"scenario", m.scenario},
                       {"signal", m.signal},
                       {"metric", m.metric},
                       {"percentiles", m.percentiles},
                       {"mean", m.mean.mean},
                       {"mean_interval", {m.mean.lower, m.mean.upper}}});
  for (const SweepViolation& v : r.violations)
    violations.push_back({{"controller", v.kind},
                          {"scenario", v.scenario},
                          {"violation", v.what},
                          {"cases", v.probability.n},
                          {"count", v.probability.k},
                          {"probability", v.probability.estimate},
                          {"interval", {v.probability.lower, v.probability.upper}}});
  return {{"samples", r.samples.to_json()}, {"metrics", metrics}, {"violations", violations}};
}

}  // namespace

SweepResult run_sweep(const StudyDesigns& designs, const VehicleSampler& sampler,
                      const SweepOptions& o) {
  check_options(o);
  const std::vector<std::string>& kinds = designs.kinds();
  if (o.threads > 1 && std::find(kinds.begin(), kinds.end(), "nmpc") != kinds.end())
    throw InputError(
        "sweep: the nmpc kind's controller instances share one Ipopt application, so its cases "
        "cannot run on several threads; use threads: 1 or leave nmpc out of the study");
  SweepResult r;
  r.samples = sampler.draw(o.first, o.count);
  std::vector<const ParameterDraw*> accepted;
  for (const ParameterDraw& d : r.samples.draws)
    if (d.accepted()) accepted.push_back(&d);
  if (accepted.empty())
    throw NumericalError("sweep: all " + std::to_string(o.count) +
                         " draws were rejected as invalid vehicles (" +
                         r.samples.to_json()["rejected"].dump() + ")");
  r.cases = run_cases(designs, sampler, accepted, o.threads);
  // Every case that ran has the same runs in the same order (kinds x scenarios).
  const SweepCase* first = nullptr;
  for (const SweepCase& c : r.cases)
    if (c.failure.empty() && !first) first = &c;
  const std::vector<std::string>& scenarios = designs.scenarios();
  for (size_t j = 0; j < kinds.size() * scenarios.size(); ++j) {
    const std::string& kind = kinds[j % kinds.size()];
    const std::string& scenario = scenarios[j / kinds.size()];
    size_t diverged = 0, outside = 0;
    for (const SweepCase& c : r.cases) {
      // A run flagged as diverged (verification::divergence) has no figures, as a case whose
      // simulation threw: both count.
      const bool lost = !c.failure.empty() || !c.runs[j].divergence.empty();
      diverged += lost ? 1 : 0;
      outside += lost || c.runs[j].bound_violation_time > 0.0 ? 1 : 0;
    }
    r.violations.push_back(
        {kind, scenario, "diverged", clopper_pearson(diverged, r.cases.size(), o.confidence)});
    r.violations.push_back(
        {kind, scenario, "depth_bounds", clopper_pearson(outside, r.cases.size(), o.confidence)});
    if (!first) continue;
    for (size_t loop = 0; loop < first->runs[j].tracking.size(); ++loop)
      for (bool iae : {true, false}) r.metrics.push_back(metric(r.cases, j, loop, iae, o));
  }
  r.json = result_json(r);
  return r;
}

}  // namespace keelson::studies
