plant:
  vehicle: remus100
  speed: 1.5
  depth: 10
  subsystem: diving
  outputs: [z]
pole_shift: 1e-4
weights:
  W_S: {M_S: 2, w_BS: 0.2, A_S: 1e-4}
  W_U: {max_gain: 10}
