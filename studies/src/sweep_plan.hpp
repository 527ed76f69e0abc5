// The sweep spec read into a plan, and the cases it makes (sweep_study.hpp, docs/sweeps.md).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "keelson/studies/spec_file.hpp"
#include "keelson/studies/sweep_study.hpp"
#include "keelson/studies/vehicle_sampler.hpp"

namespace keelson::studies::detail {

struct SweepPlan {
  std::string design;  // the design spec, resolved against the sweep spec's folder
  std::optional<SamplerOptions> sampler;
  YAML::Node sampler_node;
  std::uint64_t first = 0, count = 1;
  std::vector<std::pair<std::string, std::vector<double>>> grid;  // listed, sweep_axes() order
  std::vector<std::pair<std::string, std::pair<double, double>>> random;  // [min, max]
  std::uint64_t random_count = 0, random_seed = 1;
  std::vector<SweepRequirement> requirements;
  std::vector<YAML::Node> requirement_nodes;
  double confidence = 0.95;
  std::vector<double> percentiles = {0.05, 0.5, 0.95};
  int worst = 3;
  bool waves = false;  // an axis of the waves is swept
};

SweepPlan read_sweep_plan(const SpecFile& spec);

// The cases: the samples (empty optional: the design vehicle) x the grid x the random draws.
std::vector<SweepPoint> sweep_points(const SweepPlan& plan,
                                     const std::vector<std::optional<std::uint64_t>>& samples);

}  // namespace keelson::studies::detail
