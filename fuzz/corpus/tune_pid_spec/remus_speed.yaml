Ts: 0.05
loops:
  - name: speed
    plant: {vehicle: remus100, speed: 1.5, subsystem: speed}
    measurement: u
    structure: PI
    max_peak_sensitivity: 1.4
    step: 0.1
    max_overshoot: 0.1
    load_weight: 0
    setpoint_weight: 1
    global_evaluations: 20
    local_evaluations: 10
