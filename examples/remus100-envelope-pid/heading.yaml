# The REMUS 100 heading cascade (psi -> r -> delta_r) tuned ONCE for the speed envelope 1.0-2.0
# m/s: one outer PI and one inner PI meeting M_S <= 1.6 at 1.0, 1.5 and 2.0 m/s, the worst
# model's IAE minimised (docs/tune-pid.md, "One controller for several models").
Ts: 0.05
loops:
  - name: heading
    plant: {vehicle: remus100, speed: 1.5, subsystem: steering, outputs: [r, psi]}
    models:
      - {vehicle: remus100, speed: 1.0, subsystem: steering, outputs: [r, psi]}
      - {vehicle: remus100, speed: 2.0, subsystem: steering, outputs: [r, psi]}
    multi_model: worst_case
    measurement: psi
    inner: r
    inner_limit: 0.3              # [rad/s] yaw-rate reference limit
    structure: PI
    max_peak_sensitivity: 1.6
    step: 0.2                     # [rad] heading step of the nonlinear check (at 1.5 m/s)
