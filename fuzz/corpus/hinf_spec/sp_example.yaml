plant: {num: [200], den: [0.025, 1.0025, 10.1, 1]}
weights:
  W_S: {M_S: 1.5, w_BS: 10, A_S: 1e-4}
  W_U: 1
