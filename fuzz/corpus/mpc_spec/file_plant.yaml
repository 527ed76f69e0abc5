plant: g.json
Ts: 0.2
horizon: 5
weights: {output: [1], input: [0.1]}
