# A NUL byte, a separator and a leading dot in names that become file names.
operating_point: {speed: 1.5}
controllers: [lqr]
loops:
  - {name: "a\0b", subsystem: diving, track: z}
  - {name: "a/b", subsystem: steering, track: psi}
  - {name: .hidden, subsystem: speed, track: u}
scenarios: [descent]
export: none
