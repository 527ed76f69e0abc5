plant: {A: [[0, 1], [0, 0]], B: [[0], [1]], C: [[1, 0]], D: [[0]], Ts: 0}
Ts: 0.1
horizon: 1000000
weights: {output: [10], input: [1]}
bounds: {u_min: [-0.5], u_max: [0.5], y_max: [1.2]}
evaluate: {x0: [0, 0], reference: [1], steps: 30}
