plant: {num: [200], den: [0.025, 1.0025, 10.1, 1]}
weights:
  W_S: {M_S: 1.5, A_S: 1e-4}
  W_U: {max_gain: 1}
select_bandwidth: {w_min: 0.1, w_max: 100}
reduce_order: 3
