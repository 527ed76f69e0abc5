# The REMUS 100 depth cascade (z -> theta -> delta_s) tuned ONCE for the speed envelope 1.0-2.0
# m/s. The pitch loop's fin authority grows as U^2 (4x over the envelope) on a hull unstable in
# pitch: no PID on theta meets M_S <= 1.8 at 1.0, 1.5 and 2.0 m/s together (keelson reports the
# nearest candidate, M_S 1.95 at 1.0 m/s), so the inner bound is 2.2; the outer PI keeps 1.6.
Ts: 0.05
loops:
  - name: depth
    plant: {vehicle: remus100, speed: 1.5, subsystem: diving, outputs: [theta, z]}
    models:
      - {vehicle: remus100, speed: 1.0, subsystem: diving, outputs: [theta, z]}
      - {vehicle: remus100, speed: 2.0, subsystem: diving, outputs: [theta, z]}
    multi_model: worst_case
    measurement: z
    inner: theta
    inner_structure: PID
    inner_max_peak_sensitivity: 2.2
    inner_limit: 0.3              # [rad] pitch reference limit
    structure: PI
    max_peak_sensitivity: 1.6
    step: 1.0                     # [m] depth step of the nonlinear check (at 1.5 m/s)
