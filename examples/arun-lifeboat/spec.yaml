# keelson design: heading and speed autopilots of the RNLI Arun-class lifeboat (Browning 1990,
# docs/references.md), a surface vessel with rudders and propellers (one rudder command delta_r
# for both rudders, one shaft speed n for both propellers), in 4 DOF (surge, sway, roll, yaw).
#   keelson design examples/arun-lifeboat/spec.yaml --out lifeboat-out
# Heading: the rudder servo (0.2 s lag, 10 deg/s) is a state of the loop (delta_r), and roll
# (p, phi) couples into sway and yaw through the rudder's roll moment. Weights by Bryson's rule:
# v 0.5 m/s, p 0.1 rad/s, r 0.05 rad/s, phi 0.1 rad, psi 0.05 rad, rudder 0.6 rad; u 0.2 m/s,
# shaft speed 100 rpm. The trim is solved in the current and the wind (5 m/s through the water,
# heading north), the runs are in them too.
vehicle: arun-lifeboat
operating_point: {speed: 5}
sample_time: 0.1
dt: 0.02
controllers: [lqr, mpc, pid, hinf]
loops:
  - name: heading
    states: [v, p, r, phi, psi, delta_r]
    inputs: [delta_r]
    track: psi
    lqr: {Q: [4, 100, 400, 100, 400, 2.8], R: [2.8], integral: 40}
    mpc: {horizon: 50, output_weight: 400, input_weight: 2.8, input_rate_weight: 10}
    pid: {structure: single, type: PID}   # on psi through the rudder servo and the hold
  - name: speed
    states: [u]
    inputs: [n]
    track: u
    lqr: {Q: [25], R: [1e-4], integral: 10}
    mpc: {horizon: 30, output_weight: 25, input_weight: 1e-4, input_rate_weight: 1e-3}
scenarios: [heading-changes.yaml]
scenario_speed: operating_point   # u over ground at the trim: 5 m/s through the water + the current
current: [0.3, 0.2, 0]
wind: {speed: 10, from_deg: 70}   # a fresh breeze (Beaufort 5) from east-north-east
