# Loop names shaped like paths (tune-pid writes only --out; the names stay data).
Ts: 0.05
plant: g.json
loops:
  - name: ../../../victim
    max_peak_sensitivity: 1.4
    global_evaluations: 10
    local_evaluations: 5
