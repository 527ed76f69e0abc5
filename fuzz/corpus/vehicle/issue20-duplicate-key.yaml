name: box
mass: {m: 100, m: 200, inertia: {Ixx: 10, Iyy: 20, Izz: 20}, r_G: [0, 0, 0.02]}
hydrodynamics:
  coefficients:
    Xuu: {value: -3.9, term: "u*abs(u)"}
inputs:
  delta_r: {min: -0.24, max: 0.24, unit: rad}
