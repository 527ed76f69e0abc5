vehicle: remus100
method: output-error
free: [Yuv, Nuv]
measured: [u, v, r, psi]
sigma: {u: 0.01, v: 0.01, r: 0.01, psi: 0.01}
priors: {Nuv: {mean: 1.0, standard_deviation: 7.0}}
max_iterations: 5
data:
  - file: run.csv
    time: t
    columns:
      t: {column: t}
      u: {column: u}
      v: {column: v}
      r: {column: r}
      psi: {column: psi}
      delta_r: {column: delta_r}
      delta_s: {column: delta_s}
      n: {column: n}
