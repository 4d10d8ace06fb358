# The DEA gripper bench (000_8ebb97c6a9db4847.txt, "000": rigid-flexible DEA fingers, Ouyang et al.
# 2022) as the nodes and the in-process bench build it (soft_gripper_ros.sim.participants.grippers,
# gripper "dea"): HV amplifier -> DEA plant -> camera (same tick), controller one tick away.
# Numbers use an explicit exponent sign (1.0e-3): PyYAML reads "1e-3" as a string.
gripper: dea
tick_period_s: 0.01               # control period (100 Hz), the E-Gripper bench's
diagnostics_period_s: 1.0
model: dea.yaml                   # plant physics (soft_gripper_ros.models.dea_plant)
calibration: dea_calibration.yaml # fitted spring bending stiffness (soft-gripper calibrate --gripper dea)
amplifier:
  # 000 Sec. 3.2.3: one EMCO Q101-5 amplifier, 0-5.4 kV, 50 uA; the three fingers in parallel.
  channels: [hv]
  finger_channels: [hv, hv, hv]   # the channel feeding f0, f1, f2
  control_full_scale_v: 5.0       # the Q101's 0-5 V control input = 0-5.4 kV
  # Not in 000: switching ripple 0.1 % p-p of the output (a typical DC-DC HV module figure).
  ripple_fraction_pp: 1.0e-3
  segments_per_tick: 10           # 1 ms voltage segments, the plant's RK4 substep
  # Not in 000: current limit active without a break for 1 s = a shorted load (charging the three
  # fingers, 3 nF, to 5.4 kV at 50 uA takes 0.33 s).
  overcurrent_trip_s: 1.0
  seed: 3
  device:                         # soft_gripper_ros.devices.hv_amplifier.HighVoltageAmplifierConfig
    max_voltage_v: 5400.0
    current_limit_a: 5.0e-5
    sink_current_limit_a: 5.0e-5
    time_constant_s: 0.01
plant:
  state_period_s: 0.01            # /dea/state at 100 Hz
  floor_drop_m: 0.05
# The objects of 000 Fig. 15 (sizes from the caption). Masses and friction are not in 000:
# chosen, with their reasons; mount_gap_m: the fingertip gap at 0 V after the fingers are
# "flexibly adjusted" to the object (000 Sec. 3.3). Friction 0.8: a fingertip covered by the
# tacky VHB membrane on a dry printed / plastic surface (not fitted; the payload test reports the
# resulting holding mass beside the paper's 11.21 g).
objects:
  cube_20mm:     {half_width_m: 0.010,  mass_kg: 3.0e-3, friction: 0.8, mount_gap_m: 1.5e-3}  # printed PLA, ~20 % infill
  cylinder_24mm: {half_width_m: 0.012,  mass_kg: 4.0e-3, friction: 0.8, mount_gap_m: 1.5e-3}
  cylinder_31mm: {half_width_m: 0.0155, mass_kg: 5.0e-3, friction: 0.8, mount_gap_m: 1.5e-3}
  ball_30mm:     {half_width_m: 0.015,  mass_kg: 2.7e-3, friction: 0.6, mount_gap_m: 1.5e-3}  # table-tennis ball, 2.7 g (ITTF)
  balloon_55mm:  {half_width_m: 0.0275, mass_kg: 1.5e-3, friction: 0.8, mount_gap_m: 1.5e-3}  # rigid here (compliance not modelled)
camera:
  seed: 5
  # 30 fps (the papers' HDTV camera) on its own grid, 20 ms latency (frame transfer + centroiding).
  latency_s: 0.02
  image: {width: 160, height: 120}  # the /camera/image frames (mono8), for Foxglove
  polyline_markers: 3             # root, section end, tip of each finger
  device:                         # soft_gripper_ros.devices.camera.MarkerCameraConfig
    width_px: 1920
    height_px: 1080
    frame_rate_hz: 30.0
    # 0.25 m in front of finger 0's plane (the palm x-z plane), looking at the fingers' middle:
    # field of view 0.12 m x 0.068 m at the plane, 0.06 mm/px.
    focal_length_px: 4000.0
    position_m: [0.0, -0.25, -0.03]
    look_at_m: [0.0, 0.0, -0.03]
    down_hint: [0.0, 0.0, -1.0]
    plane_point_m: [0.0, 0.0, 0.0]
    plane_normal: [0.0, 1.0, 0.0]
    pixel_noise_sigma_px: 0.3
  chains:
    # finger 0's markers (0 root, 1 end of the electroded section, 2 tip): theta from the
    # distal part, delta = 35 mm tan(theta) (000's pairs 12.51 mm <-> 19.66 deg)
    - {name: f0, markers: [0, 1, 2], method: distal_link, root_direction: [0.0, 0.0, -1.0],
       hinge_axis: [0.0, 1.0, 0.0], lever_m: 0.035}
controller:
  sequences: dea_sequences.yaml
  cancel_action: vent             # a canceled or failed sequence sets every voltage to 0
  channels: [hv]
# Optional participants (sim/participants/grippers.py OPTIONAL_ROLES): the fault injector (faults
# by config below or at run time on /bench/fault, docs/SAFETY.md), the camera and the 3-D view
# (/<gripper>/shape). List any of faults, camera, shape_view here to leave it out.
disabled_roles: []
fault_injection: true             # false = no injector, no device reads /_bench/faults
fault_seed: 0                     # seed of the faults' random parts (start windows, drops)
fault_period_s: 0.1               # the injector's step (config/bench.yaml): users' commands take effect at its next step
faults: []                        # scheduled faults, e.g. {kind: chamber_leak, target: f0_s1, start_s: 2.0, params: {area_mm2: 0.5}}
