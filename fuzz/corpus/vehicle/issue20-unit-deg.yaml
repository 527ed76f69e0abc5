name: box
mass: {m: 100, inertia: {Ixx: 10, Iyy: 20, Izz: 20}, r_G: [0, 0, 0.02]}
hydrodynamics:
  coefficients:
    Xuu: {value: -3.9, term: "u*abs(u)"}
inputs:
  delta_r: {min: -13.6, max: 13.6, unit: deg, actuator: {time_constant: 0.1, rate_limit: 30}}
  n: {min: -1500, max: 1500, unit: rpm}
