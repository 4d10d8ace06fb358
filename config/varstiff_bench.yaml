# The variable-stiffness (vacuum-jamming) gripper bench (002_355e6b7c7f7f9547.txt, "002": fiber-
# reinforced actuator + Velcro-attached particle-jamming module, Zhao et al. 2024) as the nodes
# and the in-process bench build it (soft_gripper_ros.sim.participants.grippers, gripper
# "varstiff"): valve bank + vacuum valve -> plant -> sensors (same tick), controller one tick away.
# 002 describes no bench hardware: the valves, the vacuum channel and the transducers are the
# E-Gripper bench's kind (chosen, values with their reasons below).
# Numbers use an explicit exponent sign (1.0e-3): PyYAML reads "1e-3" as a string.
gripper: varstiff
tick_period_s: 0.01               # control period (100 Hz), the E-Gripper bench's
diagnostics_period_s: 1.0
model: varstiff.yaml              # finger physics (soft_gripper_ros.models.varstiff)
calibration: varstiff_calibration.yaml  # load lever fitted on 710.9 g (calibration.varstiff)
actuator_channel: pa              # valve-bank channel of the actuator (positive Pa)
vacuum_channel: vac               # vacuum channel of the particle cavity (Pv <= 0)
valves:
  # soft_gripper_ros.devices.valves.load_valve_channels: proportional pressure valve -> 3/2
  # solenoid, the E-Gripper bench's (config/egripper.yaml `valves.default`, uncalibrated).
  default:
    proportional:
      supply_pressure_gauge_pa: 4.0e+5   # line behind the reducing valve; > the 90 kPa of 002 Fig. 13
      max_setpoint_gauge_pa: 3.0e+5
      feed_model: main_stage             # regulator main stage + hose integrated in the plant
      time_constant_s: 5.0e-3
      rate_limit_pa_s: .inf
      deadband_pa: 2.0e+2
      resolution_pa: 1.0e+2
      flow_area_m2: 2.0e-6
      exhaust_area_m2: 2.0e-6
      sonic_conductance_m3_s_pa: 1.0e-9  # 0.1 dm^3/(s bar), a miniature proportional regulator
      critical_ratio: 0.3
      proportional_band_pa: 2.0e+3
      spool_time_constant_s: 3.0e-3
      hose_volume_m3: 5.0e-5             # regulator outlet + ~2 m of 4 mm tube + manifold
    directional:
      switching_delay_s: 3.0e-3
      flow_area_m2: 2.0e-5
      exhaust_area_m2: 2.0e-5
  pa: {}
vacuum:
  # soft_gripper_ros.devices.vacuum.VacuumChannelConfig: vacuum pump -> vacuum proportional
  # regulator -> 3/2 solenoid on the cavity. 002 Sec. 7: Pv from 0 to -60 kPa; an ITV2090-class
  # regulator (-1.3 .. -100 kPa) behind a diaphragm pump holding -90 kPa covers it (chosen).
  default:
    pump_pressure_gauge_pa: -9.0e+4
    min_setpoint_gauge_pa: -8.0e+4     # commands below are rejected (field, value, range)
    time_constant_s: 5.0e-3
    resolution_pa: 1.0e+2
    pump_conductance_m3_s_pa: 1.0e-9   # ~ the pressure regulator's main stage
    bleed_conductance_m3_s_pa: 1.0e-9
    critical_ratio: 0.3
    proportional_band_pa: 2.0e+3
    bleed_offset_pa: 0.0
    # outlet line + filter (a vacuum line carries a particle filter before the cavity): 100 cm^3
    # keeps the line/cavity pair's laminar eigenvalue inside RK4's 1 ms stability region
    hose_volume_m3: 1.0e-4
    switching_delay_s: 3.0e-3
    connect_area_m2: 2.0e-5
    vent_area_m2: 2.0e-5
  vac: {}
plant:
  state_period_s: 0.01            # /varstiff/state at 100 Hz
  # RK4 substep of the finger and both lines: 2 ms (the model default is 1 ms): the load tests
  # give the same 720 / 880 g, the stiffen_and_hold angle is within 5.7e-4 rad of a 0.25 ms run
  # (1 ms: 1.2e-4 rad), and the plant costs half
  substep_s: 2.0e-3
sensors:
  seed: 1
  # soft_gripper_ros.devices.sensors.PressureTransducerConfig: the E-Gripper bench's 0-1 MPa
  # absolute transducers (its defaults), one on the actuator and one on the cavity.
  pressure:
    rate_hz: 1000.0
    noise_sigma_pa: 200.0
controller:
  sequences: varstiff_sequences.yaml
  cancel_action: vent             # a canceled or failed sequence vents both chambers
  status_period_s: 0.5
  max_pressure_kpa: {pa: 100.0}   # the actuator's setpoint limit (above 002 Fig. 13's 90 kPa)
# 3-D view (role shape_view, node varstiff_shape_view, /varstiff/shape MarkerArray, frame palm):
# the plant publishes /varstiff/centerline (the 4 identical fingers' constant-curvature neutral
# lines, 002 Sec. 4) and /varstiff/container_pose (the load-test container, nan when none) every
# 0.04 s; the view's section is derived from the model (sim/participants/varstiff_plant.py
# varstiff_shape_view_section: fingers 100 mm from the axis, container as an upright cylinder).
# A `shape_view:` section here (same keys as config/cavity_bench.yaml's) overrides it once the
# bench-file schema (grippers._varstiff_fields) declares the key.
