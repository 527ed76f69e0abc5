vehicle: remus100
method: captive
free: [Yuv, Nuv]
loss: huber¡¡¡¡¡¡¡¡¡¡¡¡¡¡¡¡¡¡¡¡¡¡¡¡
loss_scale: 2
fix_unidentifiable: tru- e
identifiability: {max_condition: 1j8, max_correlation: 0.99}
data:
  - file: captive.csv
    select: {column: "test type", value: "drift angle"}
    columns:
      U: {column: U}
      beta: {column: beta, unit: deg}
      Y: {column: Y}
    Â  N: {column: N, scale: 0, offset: 0}
