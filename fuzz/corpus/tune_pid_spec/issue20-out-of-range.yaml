Ts: 0.05
plant: g.json
loops:
  - name: x
    Tf: -1
    t_final: 0
    decay_margin: -0.1
    global_evaluations: -1
    local_evaluations: 15
