# keelson design: REMUS 100 depth, heading and speed autopilots, every controller kind.
# The built-in default study (keelson design with no spec) plus nonlinear MPC, which takes minutes.
vehicle: remus100
operating_point: {speed: 1.5, depth: 10}
sample_time: 0.05
dt: 0.01
controllers: [lqr, mpc, pid, hinf, nmpc]
loops:
  - name: depth
    subsystem: diving
    track: z
    lqr: {Q: [11, 11, 11, 1], R: [17.8], integral: 0.05}
    mpc: {horizon: 40, output_weight: 1, input_weight: 17.8, input_rate_weight: 10}
  - name: heading
    subsystem: steering
    track: psi
    lqr: {Q: [11, 11, 11], R: [17.8], integral: 0.5}
    hinf: {weights: {W_S: {M_S: 2, w_BS: 1, A_S: 1e-4}, W_U: {max_gain: 4}}, pole_shift: 1e-4}
    mpc: {horizon: 40, output_weight: 11, input_weight: 17.8, input_rate_weight: 10}
  - name: speed
    subsystem: speed
    track: u
    lqr: {Q: [11], R: [4e-6], integral: 5}
    mpc: {horizon: 20, output_weight: 11, input_weight: 4e-6, input_rate_weight: 1e-6}
scenarios: [descent, descent-obstacles, poseidon, mariana-trench]
waves: {significant_height: 3, seed: 1, a: 0.2, b: -0.5, c: 0.08, d: -0.2}
current: [0, 0, 0]
