# A loop name that would leave the output folder (issue #20): refused by field and line.
operating_point: {speed: 1.5}
controllers: [lqr]
loops:
  - {name: ../../../victim, subsystem: diving, track: z}
scenarios: [descent]
export: none
