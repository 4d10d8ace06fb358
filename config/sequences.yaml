# Grasp and test sequences of the E-Gripper bench (schema: soft_gripper_ros/control/sequences.py).
# Units are in the keys (kPa gauge, s, m, N m, rad/s, deg) and converted to SI on load.
# Channels: p1 (tip segments), p2 (middle), p3 (root) of all three fingers, load (loading cylinder).
# Protocols from 001_48d883bd2c40a80c.txt: Sec. 4.2 / Table 2 (response time) and
# Sec. 4.3.1 / Fig. 13-14 (gripping force). Simulated durations are kept short but physical:
# response_time_test ~10 s, sphere_grasp_load_test ~20 s.
#
# Parameter choices (the paper gives none of these):
# - regulator settle 0.15 s: the proportional valve output settles with the line vented before
#   the directional valve switches (the paper ignores the directional valve's own opening time).
# - charged 0.6 s: about twice the slowest Table 2 response (321 ms at 150 kPa), so the final
#   value averaged by metrics.response_time_s (last 10 % of the record) is settled.
# - vented 1.2 s: venting is slower than charging (the line exhausts through the directional
#   valve, then the rubber returns the finger); on the simulated bench the fingertip is back
#   within 0.1 mm of its rest position about 1.0 s after venting from 150 kPa, and the next
#   point needs that rest position as its baseline.
# - contact: a segment moment of 0.02 N m (~0.4 N at a 50 mm lever) held for 10 ms, or a stall:
#   every filtered segment speed (20 ms low-pass) below 0.05 rad/s for 0.1 s above 5 kPa. A free
#   finger on the 50 kPa/s ramp turns at roughly 0.3-0.5 rad/s, ten times the stall threshold.
# - load test: grip settle 0.3 s; first-order pull, time constant 0.3 s, towards 75 kPa in the
#   cylinder line: with the 32 mm bore of config/egripper.yaml (8.0e-4 m^2) that is ~60 N, above
#   the 35 N of Fig. 14, so every pressure ends in a slip. Slip = object laser moved by > 5 mm
#   (the rig counts the sphere separated at 20 mm); reseat = back within 2 mm for 50 ms.
sequences:
  open:
    description: Vent every finger segment and wait for the lines to reach atmosphere.
    steps:
      - {kind: release, channels: [p1, p2, p3]}
      - {kind: wait, condition: pressure_reached, channels: [p1, p2, p3], tolerance_kpa: 2,
         timeout_s: 1.0, on_timeout: continue}

  close:
    description: Grasp with all segments at 100 kPa; GRASPED when contact or stall is detected.
    steps:
      - {kind: ramp, channels: [p1, p2, p3], to_kpa: 100, rate_kpa_s: 300, charge: true,
         detect_contact: {moment_threshold_nm: 0.02, velocity_threshold_rad_s: 0.05,
                          stall_time_s: 0.1, min_pressure_kpa: 5}}
      - {kind: wait, condition: pressure_reached, channels: [p1, p2, p3], tolerance_kpa: 3,
         timeout_s: 1.0, on_timeout: continue}

  vent_all:
    description: Every setpoint to 0 and every line (fingers and loading cylinder) vented.
    steps:
      - {kind: release, channels: [p1, p2, p3, load]}

  response_time_test:
    description: >-
      001 Sec. 4.2 / Table 2: all three segments stepped through the directional valves at
      30, 60, 90, 120, 150 kPa; the fingertip laser gives the 90 % response time. The test is
      on free fingers: the rig takes the sphere out of the workspace first.
    steps:
      - {kind: release, channels: [p1, p2, p3, load]}
      - {kind: rig, object: unmounted}
      - {kind: hold, duration_s: 0.2}
      - kind: repeat
        for: pressure_kpa in [30, 60, 90, 120, 150]
        steps:
          - {kind: measure_response_time, channels: [p1, p2, p3], pressure_kpa: $pressure_kpa,
             settle_s: 0.15, hold_s: 0.6, vent_s: 1.2, laser: fingertip}
      - {kind: release, channels: [p1, p2, p3]}

  sphere_grasp_load_test:
    description: >-
      001 Sec. 4.3.1 / Fig. 14: reseat the 180 mm sphere, slow ramp 0 -> 150 kPa recording the
      first-contact pressure, vent, then the pull-off load test at 0, 10, ..., 150 kPa.
    steps:
      - {kind: release, name: reseat, channels: [p1, p2, p3, load]}
      - {kind: hold, name: fingers_open, duration_s: 0.8}
      - {kind: rig, object: mounted}
      - {kind: wait, name: wait_seated, condition: settled, laser: object, tolerance_m: 0.0005,
         window_s: 0.1, timeout_s: 2.0, on_timeout: continue}
      - {kind: set_pressure, channels: [p1, p2, p3], pressure_kpa: 0, charge: true}
      - {kind: ramp, name: contact_ramp, channels: [p1, p2, p3], to_kpa: 150, rate_kpa_s: 50,
         detect_contact: {moment_threshold_nm: 0.02, velocity_threshold_rad_s: 0.05,
                          stall_time_s: 0.1, min_pressure_kpa: 5}}
      - {kind: vent, channels: [p1, p2, p3]}
      - {kind: wait, condition: pressure_reached, channels: [p1, p2, p3], tolerance_kpa: 2,
         timeout_s: 1.0, on_timeout: continue}
      - kind: load_test
        grip_channels: [p1, p2, p3]
        pull_channel: load
        pressures_kpa: {from_kpa: 0, to_kpa: 150, step_kpa: 10}
        settle_s: 0.3
        pull_target_kpa: 75
        pull_time_constant_s: 0.3
        pull_timeout_s: 1.5
        slip_threshold_m: 0.005
        laser: object
        reseat_tolerance_m: 0.002
        reseat_hold_s: 0.05
        reseat_timeout_s: 1.0
        on_reseat_timeout: continue
      - {kind: release, channels: [p1, p2, p3, load]}
      - {kind: hold, duration_s: 0.3}

  load_test_150:
    description: >-
      Calibration point of 001 Sec. 4.3.1 / Fig. 14 (35 N at 150 kPa): reseat the sphere, close
      the grip on the same slow 50 kPa/s ramp as the contact ramp to 150 kPa, then one pull-off
      point at 150 kPa with the load-test settings of sphere_grasp_load_test (soft-gripper
      calibrate fits mu_static on it).
    steps:
      - {kind: release, name: reseat, channels: [p1, p2, p3, load]}
      - {kind: hold, name: fingers_open, duration_s: 0.8}
      - {kind: rig, object: mounted}
      - {kind: wait, name: wait_seated, condition: settled, laser: object, tolerance_m: 0.0005,
         window_s: 0.1, timeout_s: 2.0, on_timeout: continue}
      - {kind: ramp, name: close_ramp, channels: [p1, p2, p3], from_kpa: 0, to_kpa: 150,
         rate_kpa_s: 50, charge: true}
      - kind: load_test
        grip_channels: [p1, p2, p3]
        pull_channel: load
        pressures_kpa: [150]
        settle_s: 0.3
        pull_target_kpa: 75
        pull_time_constant_s: 0.3
        pull_timeout_s: 1.5
        slip_threshold_m: 0.005
        laser: object
        reseat_tolerance_m: 0.002
        reseat_hold_s: 0.05
        reseat_timeout_s: 1.0
        on_reseat_timeout: continue
      - {kind: release, channels: [p1, p2, p3, load]}
