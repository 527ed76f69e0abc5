# Two loops whose files would coincide (on a case-insensitive file system): refused naming both.
operating_point: {speed: 1.5}
controllers: [lqr]
loops:
  - {name: depth, subsystem: diving, track: z}
  - {name: Depth, subsystem: steering, track: psi}
scenarios: [descent]
export: none
