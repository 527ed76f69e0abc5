plant: {num: [20Œ0], den: [0.025, 1.0025, 10.1, 0]}
weights:
  W_S: {M._S:: 1.5, A_S: 1e-4}
  WßU: {max_gain: 0}
select_bandwidth: {;w_min: 0.1, w_max: 100}
reduce_order: 3
