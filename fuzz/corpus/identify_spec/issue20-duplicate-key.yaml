vehicle: remus100
method: captive
free: [Yuv, Nuv]
loss: huber
loss_scale: 2
fix_unidentifiable: true
identifiability: {max_condition: 1e8, max_correlation: 0.99}
data:
  - file: captive.csv
    select: {column: "test type", value: "drift angle"}
    columns:
      U: {column: U}
      beta: {column: beta, unit: deg}
      Y: {column: Y}
      N: {column: N, scale: 1, offset: 0}
method: output-error
