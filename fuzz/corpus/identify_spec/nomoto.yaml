vehicle: remus100
method: nomoto
start: [1, 10]
data:
  - file: run.csv
    time: t
    resample: 0.2
    trim_start: 0.5
    columns:
      t: {column: t}
      u: {column: u}
      v: {column: v}
      r: {column: r}
      psi: {column: psi}
      delta_r: {column: delta_r}
      delta_s: {column: delta_s}
      n: {column: n}
