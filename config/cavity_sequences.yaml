# Sequences of the inclined-cavity actuator bench (schema: soft_gripper_ros/control/sequences.py;
# run by the grasp controller, sim/participants/cavity_bench.py CavityController).
# Channels: p1 = 0 deg, p2 = 5 deg, p3 = hybrid actuator (config/cavity_bench.yaml actuators).
# Protocol from 003_d32e3da1edaa47ab.txt Sec. 3.2 / Fig. 8-9: the seven loads 4, 6, ..., 16 kPa.
# 003 applies each load quasi-statically (FEM) or by turning the IPCU2's knob and reading the
# settled angle (experiment); here every load is held until settled:
# - the chamber transducer within 0.1 kPa of the setpoint (5 sigma of its 20 Pa noise), then
# - "stall" = every actuator's bend rate (20 ms low-pass) below 0.2 deg/s (3.5e-3 rad/s) for
#   0.2 s: with the bending mode of config/cavity.yaml (5 Hz, zeta 0.7) the angle is then within
#   ~0.05 deg of its equilibrium. The settled angle is read at the end of that step
#   (soft_gripper_ros/cavity_report.py).
# Timeouts fail the sweep (a load that does not settle in 3 s is a bench fault, not a result).
sequences:
  vent_all:
    description: Every setpoint to 0 and every actuator vented.
    steps:
      - {kind: release, channels: [p1, p2, p3]}

  pressure_sweep:
    description: >-
      003 Sec. 3.2 / Fig. 8-9: the three designs side by side, each load 4 -> 16 kPa in 2 kPa
      steps held until every actuator has settled, then vented.
    steps:
      - {kind: release, channels: [p1, p2, p3]}
      - {kind: hold, name: at_rest, duration_s: 0.1}
      - kind: repeat
        for: pressure_kpa in [4, 6, 8, 10, 12, 14, 16]
        steps:
          - {kind: set_pressure, name: load, channels: [p1, p2, p3], pressure_kpa: $pressure_kpa,
             charge: true}
          - {kind: wait, name: pressure, condition: pressure_reached, channels: [p1, p2, p3],
             tolerance_kpa: 0.1, timeout_s: 3.0, on_timeout: fail}
          - {kind: wait, name: settled, condition: stall, channels: [p1, p2, p3],
             velocity_threshold_rad_s: 3.5e-3, stall_time_s: 0.2, min_pressure_kpa: 1.0,
             filter_time_constant_s: 0.02, timeout_s: 3.0, on_timeout: fail}
      - {kind: release, name: vent, channels: [p1, p2, p3]}
      - {kind: wait, name: vented, condition: pressure_reached, channels: [p1, p2, p3],
         tolerance_kpa: 0.2, timeout_s: 3.0, on_timeout: continue}

  pressure_sweep_deg0:
    description: The 4 -> 16 kPa sweep of the 0 deg actuator alone (p1), the others vented.
    steps:
      - {kind: release, channels: [p1, p2, p3]}
      - kind: repeat
        for: pressure_kpa in [4, 6, 8, 10, 12, 14, 16]
        steps:
          - {kind: set_pressure, name: load, channels: [p1], pressure_kpa: $pressure_kpa,
             charge: true}
          - {kind: wait, name: pressure, condition: pressure_reached, channels: [p1],
             tolerance_kpa: 0.1, timeout_s: 3.0, on_timeout: fail}
          - {kind: wait, name: settled, condition: stall, channels: [p1],
             velocity_threshold_rad_s: 3.5e-3, stall_time_s: 0.2, min_pressure_kpa: 1.0,
             filter_time_constant_s: 0.02, timeout_s: 3.0, on_timeout: fail}
      - {kind: release, name: vent, channels: [p1]}
