Ts: 0.05
plant: g.json
loops:
  - name: x
    max_peak_sensitivity: 1.4
    global_evaluations: 30
    local_evaluations: 15
