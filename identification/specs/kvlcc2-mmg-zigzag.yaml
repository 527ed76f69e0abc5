# The MMG model of KVLCC2 refined on six HSVA free-running zig-zags (SIMMAN 2008 data, see
# ../shared/data/kvlcc2/README.md; not part of this repository) and predicted on the other seven
# (leave-runs-out validation). Captive first, trials second: kvlcc2-mmg-captive.yaml's fitted
# vehicle (the hull v'-derivatives, t_R, a_H, x'_H, f_alpha with their covariance) is the model
# here; the zig-zags fit what static tests cannot see: the resistance at the run's propeller
# loading (R_0) and the yaw-rate derivatives (docs/identification.md, "Identifying the MMG model").
#   keelson identify identification/specs/kvlcc2-mmg-captive.yaml
#   keelson identify identification/specs/kvlcc2-mmg-zigzag.yaml
# Columns of the HSVA files: 1 t [s], 2 x, 3 y [m] (of midship), 4 psi [deg], 9 rudder [deg,
# positive to port: scale -1 gives the MMG sign], 10 propeller [rps]; u, v, r from x, y, psi.
vehicle: kvlcc2-mmg-captive-fitted.yaml
method: output-error
free: [mmg.R_0, mmg.Y_r, mmg.N_r, mmg.N_rrr, mmg.N_vvr, mmg.l_R_prime, mmg.gamma_R_plus,
       mmg.gamma_R_minus]
measured: [u, v, r, psi]
segment_samples: 20
substeps: 2
output: kvlcc2-mmg-zigzag-fitted.yaml
data:
  - file: ../../../shared/data/kvlcc2/hsva_zigzag/HSVA_CPMC_KVLCC2_Z_10_05.dat
    name: "10_05"
    delimiter: whitespace
    header: false
    skip_lines: 4
    time: t
    resample: 0.5
    velocities: {window: 3.0}
    trim_start: 3
    columns:
      t: {index: 1}
      x: {index: 2}
      y: {index: 3}
      psi: {index: 4, unit: deg}
      delta: {index: 9, unit: deg, scale: -1}
      n: {index: 10, unit: rps}
  - file: ../../../shared/data/kvlcc2/hsva_zigzag/HSVA_CPMC_KVLCC2_Z_20_05.dat
    name: "20_05"
    delimiter: whitespace
    header: false
    skip_lines: 4
    time: t
    resample: 0.5
    velocities: {window: 3.0}
    trim_start: 3
    columns:
      t: {index: 1}
      x: {index: 2}
      y: {index: 3}
      psi: {index: 4, unit: deg}
      delta: {index: 9, unit: deg, scale: -1}
      n: {index: 10, unit: rps}
  - file: ../../../shared/data/kvlcc2/hsva_zigzag/HSVA_CPMC_KVLCC2_Z_30_05.dat
    name: "30_05"
    delimiter: whitespace
    header: false
    skip_lines: 4
    time: t
    resample: 0.5
    velocities: {window: 3.0}
    trim_start: 3
    columns:
      t: {index: 1}
      x: {index: 2}
      y: {index: 3}
      psi: {index: 4, unit: deg}
      delta: {index: 9, unit: deg, scale: -1}
      n: {index: 10, unit: rps}
  - file: ../../../shared/data/kvlcc2/hsva_zigzag/HSVA_CPMC_KVLCC2_Z_10_10_P.dat
    name: "10_10_P"
    delimiter: whitespace
    header: false
    skip_lines: 4
    time: t
    resample: 0.5
    velocities: {window: 3.0}
    trim_start: 3
    columns:
      t: {index: 1}
      x: {index: 2}
      y: {index: 3}
      psi: {index: 4, unit: deg}
      delta: {index: 9, unit: deg, scale: -1}
      n: {index: 10, unit: rps}
  - file: ../../../shared/data/kvlcc2/hsva_zigzag/HSVA_CPMC_KVLCC2_Z_20_10_P.dat
    name: "20_10_P"
    delimiter: whitespace
    header: false
    skip_lines: 4
    time: t
    resample: 0.5
    velocities: {window: 3.0}
    trim_start: 3
    columns:
      t: {index: 1}
      x: {index: 2}
      y: {index: 3}
      psi: {index: 4, unit: deg}
      delta: {index: 9, unit: deg, scale: -1}
      n: {index: 10, unit: rps}
  - file: ../../../shared/data/kvlcc2/hsva_zigzag/HSVA_CPMC_KVLCC2_Z_15_01.dat
    name: "15_01"
    delimiter: whitespace
    header: false
    skip_lines: 4
    time: t
    resample: 0.5
    velocities: {window: 3.0}
    trim_start: 3
    columns:
      t: {index: 1}
      x: {index: 2}
      y: {index: 3}
      psi: {index: 4, unit: deg}
      delta: {index: 9, unit: deg, scale: -1}
      n: {index: 10, unit: rps}
predict:
  - file: ../../../shared/data/kvlcc2/hsva_zigzag/HSVA_CPMC_KVLCC2_Z_05_01.dat
    name: "05_01"
    delimiter: whitespace
    header: false
    skip_lines: 4
    time: t
    resample: 0.5
    velocities: {window: 3.0}
    trim_start: 3
    columns:
      t: {index: 1}
      x: {index: 2}
      y: {index: 3}
      psi: {index: 4, unit: deg}
      delta: {index: 9, unit: deg, scale: -1}
      n: {index: 10, unit: rps}
  - file: ../../../shared/data/kvlcc2/hsva_zigzag/HSVA_CPMC_KVLCC2_Z_10_01.dat
    name: "10_01"
    delimiter: whitespace
    header: false
    skip_lines: 4
    time: t
    resample: 0.5
    velocities: {window: 3.0}
    trim_start: 3
    columns:
      t: {index: 1}
      x: {index: 2}
      y: {index: 3}
      psi: {index: 4, unit: deg}
      delta: {index: 9, unit: deg, scale: -1}
      n: {index: 10, unit: rps}
  - file: ../../../shared/data/kvlcc2/hsva_zigzag/HSVA_CPMC_KVLCC2_Z_15_05.dat
    name: "15_05"
    delimiter: whitespace
    header: false
    skip_lines: 4
    time: t
    resample: 0.5
    velocities: {window: 3.0}
    trim_start: 3
    columns:
      t: {index: 1}
      x: {index: 2}
      y: {index: 3}
      psi: {index: 4, unit: deg}
      delta: {index: 9, unit: deg, scale: -1}
      n: {index: 10, unit: rps}
  - file: ../../../shared/data/kvlcc2/hsva_zigzag/HSVA_CPMC_KVLCC2_Z_25_05.dat
    name: "25_05"
    delimiter: whitespace
    header: false
    skip_lines: 4
    time: t
    resample: 0.5
    velocities: {window: 3.0}
    trim_start: 3
    columns:
      t: {index: 1}
      x: {index: 2}
      y: {index: 3}
      psi: {index: 4, unit: deg}
      delta: {index: 9, unit: deg, scale: -1}
      n: {index: 10, unit: rps}
  - file: ../../../shared/data/kvlcc2/hsva_zigzag/HSVA_CPMC_KVLCC2_Z_35_05.dat
    name: "35_05"
    delimiter: whitespace
    header: false
    skip_lines: 4
    time: t
    resample: 0.5
    velocities: {window: 3.0}
    trim_start: 3
    columns:
      t: {index: 1}
      x: {index: 2}
      y: {index: 3}
      psi: {index: 4, unit: deg}
      delta: {index: 9, unit: deg, scale: -1}
      n: {index: 10, unit: rps}
  - file: ../../../shared/data/kvlcc2/hsva_zigzag/HSVA_CPMC_KVLCC2_Z_10_10_S.dat
    name: "10_10_S"
    delimiter: whitespace
    header: false
    skip_lines: 4
    time: t
    resample: 0.5
    velocities: {window: 3.0}
    trim_start: 3
    columns:
      t: {index: 1}
      x: {index: 2}
      y: {index: 3}
      psi: {index: 4, unit: deg}
      delta: {index: 9, unit: deg, scale: -1}
      n: {index: 10, unit: rps}
  - file: ../../../shared/data/kvlcc2/hsva_zigzag/HSVA_CPMC_KVLCC2_Z_20_10_S.dat
    name: "20_10_S"
    delimiter: whitespace
    header: false
    skip_lines: 4
    time: t
    resample: 0.5
    velocities: {window: 3.0}
    trim_start: 3
    columns:
      t: {index: 1}
      x: {index: 2}
      y: {index: 3}
      psi: {index: 4, unit: deg}
      delta: {index: 9, unit: deg, scale: -1}
      n: {index: 10, unit: rps}
