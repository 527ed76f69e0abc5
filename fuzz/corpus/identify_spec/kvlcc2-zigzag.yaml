# KVLCC2 manoeuvring coefficients from six HSVA free-running zig-zags (SIMMAN 2008 data, see
# ../shared/data/kvlcc2/README.md; not part of this repository), predicted on the other seven.
# PMM first, trials second: run kvlcc2-captive.yaml first; its fitted vehicle (hull drift
# derivatives with standard errors) is the model here and its standard errors are the priors of
# the output-error fit (docs/identification.md, "KVLCC2 zig-zags": without them the zig-zags put
# Y'v > 0, Y'v and Y'r being nearly collinear in zig-zag data).
#   keelson identify identification/specs/kvlcc2-captive.yaml
#   keelson identify identification/specs/kvlcc2-zigzag.yaml
# Columns of the HSVA files: 1 t [s], 2 x, 3 y [m] (of midship: the test report's origin),
# 4 psi [deg], 9 rudder [deg, positive to port, as SNAME], 10 propeller [rps]; u, v, r are derived
# from x, y, psi (Savitzky-Golay, 3 s window).
vehicle: kvlcc2-captive-fitted.yaml
method: output-error
free: [Xuu, Yv, Yr, Nv, Nr, Yd, Nd]
priors_from: kvlcc2-captive-fitted.yaml
measured: [u, v, r, psi]
segment_samples: 20
substeps: 2
output: kvlcc2-zigzag-fitted.yaml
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
      delta_r: {index: 9, unit: deg}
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
      delta_r: {index: 9, unit: deg}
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
      delta_r: {index: 9, unit: deg}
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
      delta_r: {index: 9, unit: deg}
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
      delta_r: {index: 9, unit: deg}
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
      delta_r: {index: 9, unit: deg}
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
      delta_r: {index: 9, unit: deg}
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
      delta_r: {index: 9, unit: deg}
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
      delta_r: {index: 9, unit: deg}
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
      delta_r: {index: 9, unit: deg}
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
      delta_r: {index: 9, unit: deg}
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
      delta_r: {index: 9, unit: deg}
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
      delta_r: {index: 9, unit: deg}
      n: {index: 10, unit: rps}
