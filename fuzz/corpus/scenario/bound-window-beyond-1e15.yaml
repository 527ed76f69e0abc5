name: m
speed: 1.5
duration: 100
initial: {depth: 0}
depth_bounds:
  - {t_start: 1e16, t_end: 2e16, min_depth: -1, max_depth: 1}
