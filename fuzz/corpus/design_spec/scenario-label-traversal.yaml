# A scenario whose label (a name without extension) would leave the output folder, and two
# scenario files with one base name.
operating_point: {speed: 1.5}
controllers: [lqr]
loops:
  - {name: depth, subsystem: diving, track: z}
scenarios: [../../victim, a/descent.yaml, b/descent.yaml]
export: none
