# Sequences of the variable-stiffness gripper bench (002_355e6b7c7f7f9547.txt, "002"). Schema:
# soft_gripper_ros/control/sequences.py on the bench's channels (pa: actuator, vac: particle
# cavity; load_sequences(..., channels=("pa", "vac"))) with the step kinds of
# soft_gripper_ros/control/varstiff_steps.py. Units are in the keys (kPa gauge, s, g, N m) and
# converted to SI on load; a vacuum is a negative gauge pressure.
# Protocols from 002: Sec. 7.2 (stiffness of the variable-stiffness finger: bend at Pa, then
# apply Pv), Sec. 7.3 / Fig. 20 (load capacity: the general gripper at 60 kPa holds 710.9 g, the
# variable-stiffness gripper at Pa = 60 kPa, Pv = -30 kPa 1313 g).
#
# Parameter choices (002 gives none):
# - holds of 0.5 s: the finger settles within ~0.3 s of the chamber pressure (J, C of
#   config/varstiff.yaml); the pressure waits end within 2 kPa of the setpoint;
# - stiffness probe 0.05 N m (~2 deg of opening at the free finger's 1.3 N m/rad, below the
#   jammed lock's 0.16 N m capacity at 60/-30 kPa: the elastic, not the slipping, response);
# - load test: 10 g every 50 ms (the finger follows a 10 g step in ~20 ms), i.e. a 1 % step at
#   1 kg; slip = the finger opened 10 deg past its contact angle (the plant's `detached`).
sequences:
  open:
    description: Vent the cavity and the actuator (the finger straightens).
    steps:
      - {kind: release, channels: [vac, pa]}
      - {kind: hold, duration_s: 0.5}

  close:
    description: Bend at 60 kPa, then jam at -30 kPa.
    steps:
      - {kind: set_pressure, channels: [pa], pressure_kpa: 60, charge: true}
      - {kind: wait, condition: pressure_reached, channels: [pa], timeout_s: 3.0}
      - {kind: hold, duration_s: 0.5}
      - {kind: set_vacuum, channels: [vac], vacuum_kpa: -30, connect: true}
      - {kind: wait, condition: pressure_reached, channels: [vac], timeout_s: 3.0}

  stiffen_and_hold:
    description: >-
      002 Sec. 7.2: the variable-stiffness finger bent at Pa = 60 kPa (the loose particles let
      it bend), then stiffened with Pv = -30 kPa and held; bending and stiffness (probe test
      and model) free, jammed and after the hold; then vented.
    steps:
      - {kind: rig_module, attached: true}
      - {kind: rig_container, present: false}
      - {kind: set_pressure, channels: [pa], pressure_kpa: 60, charge: true}
      - {kind: wait, condition: pressure_reached, channels: [pa], timeout_s: 3.0}
      - {kind: hold, duration_s: 0.5}
      - {kind: measure_bend, name: bent}
      - {kind: measure_stiffness, name: stiffness_free, probe_nm: 0.05}
      - {kind: set_vacuum, channels: [vac], vacuum_kpa: -30, connect: true}
      - {kind: wait, condition: pressure_reached, channels: [vac], timeout_s: 3.0}
      - {kind: hold, duration_s: 0.3}
      - {kind: measure_bend, name: jammed}
      - {kind: measure_stiffness, name: stiffness_jammed, probe_nm: 0.05}
      - {kind: hold, duration_s: 1.0}
      - {kind: measure_bend, name: held}
      - {kind: release, channels: [vac, pa]}
      - {kind: wait, condition: pressure_reached, channels: [pa, vac], timeout_s: 3.0}
      - {kind: hold, duration_s: 0.5}
      - {kind: measure_bend, name: released}

  load_test_general:
    description: >-
      002 Sec. 7.3, Fig. 20a: the general gripper (module detached) grips the container at
      60 kPa; mass added until it slips out.
    steps:
      - {kind: rig_module, attached: false}
      - {kind: rig_container, present: true}
      - {kind: set_pressure, channels: [pa], pressure_kpa: 60, charge: true}
      - {kind: wait, condition: pressure_reached, channels: [pa], timeout_s: 3.0}
      - {kind: hold, duration_s: 0.5}
      - {kind: add_mass, step_g: 10, interval_s: 0.05}
      - {kind: release, channels: [pa]}
      - {kind: rig_container, present: false}
      - {kind: wait, condition: pressure_reached, channels: [pa], timeout_s: 3.0}
      - {kind: hold, duration_s: 0.3}

  load_test_vs:
    description: >-
      002 Sec. 7.3, Fig. 20b: the variable-stiffness gripper grips the container at Pa = 60
      kPa, jams at Pv = -30 kPa; mass added until it slips out.
    steps:
      - {kind: rig_module, attached: true}
      - {kind: rig_container, present: true}
      - {kind: set_pressure, channels: [pa], pressure_kpa: 60, charge: true}
      - {kind: wait, condition: pressure_reached, channels: [pa], timeout_s: 3.0}
      - {kind: hold, duration_s: 0.5}
      - {kind: set_vacuum, channels: [vac], vacuum_kpa: -30, connect: true}
      - {kind: wait, condition: pressure_reached, channels: [vac], timeout_s: 3.0}
      - {kind: hold, duration_s: 0.3}
      - {kind: add_mass, step_g: 10, interval_s: 0.05}
      - {kind: release, channels: [vac, pa]}
      - {kind: rig_container, present: false}
      - {kind: wait, condition: pressure_reached, channels: [pa, vac], timeout_s: 3.0}
      - {kind: hold, duration_s: 0.3}
