# The inclined-cavity actuator bench (003_d32e3da1edaa47ab.txt, "003": Yu & Fu 2023, Sec. 2.4,
# Fig. 6: compressor -> IPCU2 drive control unit -> soft actuator on a stand, angle read on a
# board) as the nodes and the in-process bench build it (gripper "cavity",
# soft_gripper_ros/sim/participants/cavity_bench.py): valve bank -> actuator stand -> sensors
# (same tick), controller one tick away. Numbers use an explicit exponent sign (1.0e-3).
gripper: cavity
tick_period_s: 0.01               # control period (100 Hz), the other benches'
diagnostics_period_s: 1.0
model: cavity.yaml                # actuator physics (soft_gripper_ros.models.cavity)
calibration: cavity_calibration.yaml   # fitted per design (python -m soft_gripper_ros.calibration.cavity)
# One valve channel per actuator: p1 = 0 deg, p2 = 5 deg, p3 = hybrid. E-Gripper channel names
# because the grasp sequencer commands only those (control/sequencer.py keys its setpoints by
# control.types.CHANNELS); the actuators' own names are the joint names.
channels: [p1, p2, p3]
# The stand: one actuator per design side by side (003 tests the three actuators of Fig. 5 on
# one platform), 50 mm apart (27 mm wide bodies), fixed end up, hanging along -z, bending
# towards +x (gravity ignored, as in 003 Sec. 3.2). Any list of designs works (one alone, ...).
actuators:
  - {name: deg0,   design: deg0,   channel: p1, mount_m: [0.0, -0.05, 0.0]}
  - {name: deg5,   design: deg5,   channel: p2, mount_m: [0.0, 0.0, 0.0]}
  - {name: hybrid, design: hybrid, channel: p3, mount_m: [0.0, 0.05, 0.0]}
plant:
  state_period_s: 0.01            # chamber pressure, tip displacement, contact, tips at 100 Hz
  laser_actuator: deg0            # the fingertip laser watches the 0 deg actuator's tip
  # /cavity/centerline (the actuators' neutral lines for the 3-D view) every 0.04 s: none =
  # shape_view.period_s
  centerline_period_s: 0.04
# The 3-D view (sim/participants/shape_view.py, /cavity/shape, visualization_msgs/MarkerArray):
# one line per actuator from the plant's /cavity/centerline (fixed end, base block, every cavity
# unit's end, tip point A), in the stand frame; no object (003's stand holds none).
shape_view:
  frame_id: stand
  period_s: 0.04                  # 25 Hz, the centerline's period: every array a new state
  line_width_m: 0.006
  marker_diameter_m: 0.004        # the unit ends
  centerlines:
    - topic: /cavity/centerline
      timing: next_tick
      fingers: [deg0, deg5, hybrid]   # actuator order of `actuators:`
valves:
  # The IPCU2 (003 Sec. 2.4: -90..300 kPa, displays set and chamber pressure) emulated by the
  # bench's proportional valve + 3/2 directional valve (devices/valves.py). 003 gives no flow
  # data: a miniature regulator (the E-Gripper bench's nominal main stage, not its calibration).
  default:
    proportional:
      supply_pressure_gauge_pa: 3.0e+5   # the IPCU2's upper end
      # the static table of the plant ends at 30 kPa (sim/participants/cavity_plant.py): the
      # valve refuses larger setpoints, naming the range
      max_setpoint_gauge_pa: 3.0e+4
      feed_model: main_stage
      time_constant_s: 5.0e-3
      rate_limit_pa_s: .inf
      deadband_pa: 5.0e+1                # relief opens 50 Pa above set: the sweep's 2 kPa steps
      resolution_pa: 1.0e+1              # 16-bit of 0.3 MPa ~ 5 Pa, rounded up
      flow_area_m2: 2.0e-6
      exhaust_area_m2: 2.0e-6
      sonic_conductance_m3_s_pa: 1.0e-9  # 0.1 dm^3/(s bar), the E-Gripper bench's nominal
      critical_ratio: 0.3
      proportional_band_pa: 2.0e+3       # fully open 2 kPa below set (regulator loop ~560 1/s)
      hose_volume_m3: 5.0e-5             # ~2 m of 4 mm ID tube + manifold (the E-Gripper bench's)
    directional:
      switching_delay_s: 3.0e-3
      flow_area_m2: 2.0e-5
      exhaust_area_m2: 2.0e-5
  p1: {}
  p2: {}
  p3: {}
sensors:
  seed: 1
  # The IPCU2's chamber-pressure display as a low-range transducer: 0-200 kPa abs, sigma 20 Pa
  # (0.01 % FS), 16-bit (3 Pa), sampled at the control rate.
  pressure: {rate_hz: 100.0, noise_sigma_pa: 20.0, resolution_pa: 3.0, max_pa: 2.0e+5}
  laser_fingertip:
    # Looks at the 0 deg actuator's tip point A along -x from 0.25 m beside it: the reading
    # 0.25 m - x_tip (the target projected on the beam, no lateral cut-off) falls as the tip moves
    # sideways (003 Fig. 9 "lateral displacement": 0.25 m at rest, ~0.16 m at 16 kPa), inside the
    # 50-350 mm range of the triangulation head.
    origin_m: [0.25, -0.05, -0.12]
    beam_direction: [-1.0, 0.0, 0.0]
    min_range_m: 0.05
    max_range_m: 0.35
    rate_hz: 100.0
    noise_sigma_m: 2.0e-5
    resolution_m: 1.0e-5
  laser_object:
    # no object on this bench: the plant reports none (nan), the reading is out of range
    origin_m: [0.0, 0.0, -0.3]
    beam_direction: [0.0, 0.0, 1.0]
    rate_hz: 100.0
  tension: {rate_hz: 100.0}       # no pull line: reads 0 N (the controller's required input)
controller:
  sequences: cavity_sequences.yaml
  cancel_action: vent             # a canceled or failed sweep vents every actuator
  status_period_s: 0.5
