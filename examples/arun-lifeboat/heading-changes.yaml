# Scenario: course changes of the RNLI Arun-class lifeboat (Browning 1990; docs/references.md) at
# 5 m/s (about 10 kn, half its top speed).
name: heading-changes
description: >
  Hold 0 deg, turn to 30 deg at t = 10 s, to -20 deg at t = 70 s, at most 3 deg/s (about half
  the yaw rate of the boat's 35 deg rudder at 5 m/s); in the study's wind and current.
source: >
  keelson's choice for the rudder-and-propeller surface example.
vehicle: arun-lifeboat
speed: 5             # [m/s]
duration: 130        # [s]
initial: {depth: 0, heading_deg: 0}
heading_profile:
  max_rate_deg: 3    # [deg/s]
  setpoints:
    - {t: 10, heading_deg: 30}
    - {t: 70, heading_deg: -20}
