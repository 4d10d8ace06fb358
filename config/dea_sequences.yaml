# Sequences of the DEA gripper bench (schema: soft_gripper_ros/control/sequences.py with the
# voltage step kinds of soft_gripper_ros/control/voltage_steps.py). Units are in the keys (kV, s,
# g, mm) and converted to SI on load. Channel: hv (one amplifier, the three fingers in parallel).
# Protocols from 000_8ebb97c6a9db4847.txt: Fig. 13 (0 -> 5.4 kV), Fig. 14 (grasp of the 20 mm
# cube, 0 -> 3.6 -> 5.4 kV), Sec. 3.3 (maximum grasped mass 11.21 g).
#
# Parameter choices (000 gives none):
# - sweep points every 0.9 kV held 2 s each: the finger rises within ~0.2 s (the amplifier
#   charges the 3 nF at 50 uA in <= 0.33 s) and then creeps with the VHB relaxation (time
#   constant ~2 s, config/dea.yaml); the 5.4 kV point is then held 12 s more (six creep time
#   constants, residual < 0.3 %) so that it can be compared with the statics (the paper's values
#   are the settled ones, and the calibration fits the statics).
# - payload test: 0.5 g every 0.5 s, slip = the object dropped by 2 mm.
sequences:
  open:
    description: Every voltage to 0 (the fingers straighten) and disarm.
    steps:
      - {kind: set_voltage, channels: [hv], voltage_kv: 0}
      - {kind: hold, duration_s: 0.5}
      - {kind: disarm}

  close:
    description: Arm and grasp at 5.4 kV.
    steps:
      - {kind: arm}
      - {kind: ramp_voltage, channels: [hv], to_kv: 5.4, rate_kv_s: 10.8}
      - {kind: hold, duration_s: 1.0}

  voltage_sweep:
    description: >-
      000 Fig. 13: the free fingers bent from 0 to 5.4 kV in 0.9 kV steps; bending (plant and
      camera) at every point, the 5.4 kV point again after settling.
    steps:
      - {kind: rig_object, object: none}
      - {kind: arm}
      - kind: repeat
        for: voltage_kv in [0.9, 1.8, 2.7, 3.6, 4.5, 5.4]
        steps:
          - {kind: set_voltage, channels: [hv], voltage_kv: $voltage_kv}
          - {kind: measure_bending, name: bending, channels: [hv], settle_s: 2.0}
      - {kind: measure_bending, name: bending_settled, channels: [hv], settle_s: 12.0}
      - {kind: set_voltage, channels: [hv], voltage_kv: 0}
      - {kind: hold, duration_s: 1.0}
      - {kind: disarm}

  cube_grasp:
    description: >-
      000 Fig. 14: the 20 mm cube on the rig, 0 V (a), 3.6 kV (b: the fingertips grip it),
      5.4 kV (c: the final grasp); grip force and holding capacity at each.
    steps:
      - {kind: rig_object, object: cube_20mm, support: true}
      - {kind: arm}
      - {kind: measure_grip, name: grip_0kv, settle_s: 0.2}
      - {kind: set_voltage, channels: [hv], voltage_kv: 3.6}
      - {kind: measure_grip, name: grip_3_6kv, settle_s: 2.0}
      - {kind: set_voltage, channels: [hv], voltage_kv: 5.4}
      - {kind: measure_grip, name: grip_5_4kv, settle_s: 3.0}
      - {kind: measure_bending, name: bending_on_cube, channels: [hv]}

  payload_test:
    description: >-
      000 Sec. 3.3: the 20 mm cube gripped at 5.4 kV, the rig's support removed, 0.5 g added
      every 0.5 s until the cube slips; then every voltage back to 0.
    steps:
      - {kind: rig_object, object: cube_20mm, support: true}
      - {kind: arm}
      - {kind: set_voltage, channels: [hv], voltage_kv: 3.6}
      - {kind: hold, duration_s: 1.0}
      - {kind: set_voltage, channels: [hv], voltage_kv: 5.4}
      - {kind: measure_grip, name: grip_before_payload, settle_s: 3.0}
      - {kind: payload_test, step_g: 0.5, interval_s: 0.5, max_g: 40, settle_s: 0.5,
         slip_threshold_mm: 2.0}
      - {kind: set_voltage, channels: [hv], voltage_kv: 0}
      - {kind: hold, duration_s: 0.5}
      - {kind: rig_object, object: none}
      - {kind: disarm}
