// The small design study that the sweep tests verify (tests/studies/sweep_spec_test.cpp,
// tests/cli/sweep_cli_test.cpp): the REMUS 100 LQR depth and heading loops in a 40 s scenario
// (a 0.5 m depth step, the heading held at north), in the G4 waves; each case costs about 20 ms.
#pragma once

#include <string>

namespace keelson::testing {

inline constexpr const char* kSweepScenario = R"(name: short
vehicle: remus100
speed: 1.5
duration: 40
initial: {depth: 10, heading_deg: 0}
depth_profile: {max_rate: 0.3, setpoints: [{t: 2, depth: 10.5}]}
depth_bounds: [{t_start: 0, t_end: 40, min_depth: 9.6, max_depth: 10.7}]
)";

// `waves` is the design spec's waves: line (empty: calm water).
inline std::string sweep_design_spec(const std::string& waves =
                                         "waves: {significant_height: 2, seed: 1, a: 0.2, b: "
                                         "-0.5, c: 0.08, d: -0.2}\n") {
  return std::string(R"(vehicle: remus100
operating_point: {speed: 1.5, depth: 10}
controllers: [lqr]
loops:
  - {name: depth, subsystem: diving, track: z, lqr: {Q: [11, 11, 11, 1], R: [17.8], integral: 0.05}}
  - {name: heading, subsystem: steering, track: psi, lqr: {Q: [11, 11, 11], R: [17.8], integral: 0.5}}
scenarios: [short.yaml]
scenario_speed: operating_point
export: none
)") + waves;
}

// Two vehicle samples x two current speeds (towards the east) x two random draws of the sea's
// height and seed: 8 cases.
inline constexpr const char* kSweepSpec = R"(design: design.yaml
sampler:
  source: ranges
  seed: 11
  count: 2
  ranges: {Mqq: [-244.4, -131.6], Nrr: [-122.2, -65.8]}
axes:
  current_speed: [0, 0.2]
  current_towards_deg: [90]
random:
  count: 2
  seed: 5
  axes: {significant_height: [1, 3], wave_seed: [1, 1000]}
requirements:
  - {metric: max_abs_error, signal: z, max: 1e9}
  - {controller: lqr, scenario: short, metric: max_abs_error, signal: psi, max: -1}
  - {metric: bound_violation_time, max: 0}
worst: 2
)";

}  // namespace keelson::testing
