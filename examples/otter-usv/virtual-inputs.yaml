# keelson design: the Otter USV (Fossen 2021; docs/references.md) with a heading loop and a
# speed loop on VIRTUAL inputs of its two propellers n1 (port), n2 (starboard):
#   keelson design examples/otter-usv/virtual-inputs.yaml --out otter-virtual-out
# n_diff turns (n1 = n1* + 0.5 n_diff, n2 = n2* - 0.5 n_diff: the yaw moment 0.395 (T1 - T2)
# with no first-order change of the surge thrust, the propellers being symmetric at the trim),
# n_sum drives ahead (both + 0.5 n_sum). Each loop is single-input, so PID and H-infinity apply
# as well as LQR and MPC; the loops share the propellers and superpose,
# u = u_trim + T_diff n_diff + T_sum n_sum, clamped to the propellers' limits.
# The propeller speeds (0.1 s lag) are states of both loops. Weights by Bryson's rule: u 0.1 m/s,
# v 0.3 m/s, r 0.2 rad/s, psi 0.03 rad, propeller speed 5 rev/s, virtual command 5 rev/s.
# The speed loop holds the trim's surge speed through the heading changes (scenario_speed).
vehicle: otter
operating_point: {speed: 1.5}
sample_time: 0.1
dt: 0.02
controllers: [lqr, pid, hinf, mpc]
virtual_inputs:
  n_diff: {n1: 0.5, n2: -0.5}
  n_sum: {n1: 0.5, n2: 0.5}
loops:
  - name: heading
    states: [v, r, psi, n1, n2]
    inputs: [n_diff]
    track: psi
    lqr: {Q: [11, 25, 1000, 0.04, 0.04], R: [0.04], integral: 100}
    mpc: {horizon: 40, output_weight: 100, input_weight: 0.04, input_rate_weight: 0.01}
    pid: {structure: single, type: PID, max_peak_sensitivity: 2}
    hinf: {weights: {W_S: {M_S: 2, w_BS: 0.5, A_S: 1e-4}, W_U: {max_gain: 20}}, pole_shift: 1e-4}
  - name: speed
    states: [u, n1, n2]
    inputs: [n_sum]
    track: u
    lqr: {Q: [100, 0.04, 0.04], R: [0.04], integral: 100}
    mpc: {horizon: 20, output_weight: 100, input_weight: 0.04, input_rate_weight: 0.01}
scenarios: [heading-changes.yaml]
scenario_speed: operating_point
current: [0.2, 0.1, 0]
