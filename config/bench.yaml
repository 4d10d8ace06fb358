# The E-Gripper test bench (001_48d883bd2c40a80c.txt Fig. 9, 11, 13) as the nodes and the
# in-process bench (soft_gripper_ros.sim.bench) build it. Node-level ROS parameters are in
# config/nodes.yaml; this file holds the nested device/model configuration they reference.
gripper: egripper                 # which gripper's participants (soft_gripper_ros.sim.participants.grippers)
# Control period [s]: one lockstep tick. Couplings inside the bench hardware (valves -> plant ->
# instruments) are same-tick; controller <-> bench hops cost one period each way, as in a
# sampled-data controller: 50 Hz, a usual rate for pneumatic grasp control, ~10x the bandwidth
# of the fastest response here (Table 2's 66 ms rise, ~5 Hz). The plant integrates with its own
# step inside a tick (model.integrator), so the period sets only the sampling: Table 2's
# response times at 100 Hz and 50 Hz differ by <= 0.9 ms (docs/PERFORMANCE.md, session 12),
# while every node its own process costs per tick, not per message: 0.01 halves the speed.
tick_period_s: 0.02
diagnostics_period_s: 1.0         # /diagnostics of the device participants [s simulated]
channels: [p1, p2, p3, load]      # valve channels (proportional + directional valve each)
model: egripper.yaml              # plant physics + valves (valves: section)
calibration: egripper_calibration.yaml   # fitted parameters merged on top (soft-gripper calibrate)
# valve channel of each chamber, in the plant's chamber order f0_s1, f0_s2, f0_s3, f1_s1, ...
chamber_channels: [p1, p2, p3, p1, p2, p3, p1, p2, p3, load]
plant:
  state_period_s: 0.02            # /egripper/chamber_pressure at the control rate (the response and hold-ripple figures)
  # The mechanics' ground truth no instrument of the real bench measures (/egripper/contact,
  # /fingertips, /object_pose, /load_line) at 25 Hz, the camera's frame rate (001 Sec. 4.1); the
  # instruments (/sensors/*) and /egripper/joint_states (the controller reads it) go out at the
  # control rate. 0.02 publishes it every tick (more messages per tick with every node its own
  # process: docs/PERFORMANCE.md).
  truth_period_s: 0.04
  markers_period_s: 0.04          # /egripper/markers at 25 Hz (the camera's frame rate)
sensors:
  seed: 1
  # Instruments sample at the control rate (50 Hz): the DAQ of the bench reads every
  # transducer, both lasers and the tension cell once per control period (the lasers' heads
  # sample faster internally; the DAQ takes one reading per period).
  pressure: {rate_hz: 50.0}      # PressureTransducerConfig (0-1 MPa abs)
  laser_fingertip:
    # Looks at finger 0's fingertip horizontally from outside, towards the palm axis (-x);
    # long-range triangulation head (50-350 mm). Reading = 0.25 m - x_tip: the free fingertip's
    # x falls monotonically over the whole bending range (x_tip = 158 mm straight, 4 mm at
    # 90 kPa, -34 mm at 150 kPa where the free finger has curled ~150 deg), so the reading rises
    # monotonically from 0.092 to 0.284 m, inside the measuring range with margin for overshoot.
    origin_m: [0.25, 0.0, 0.15]
    beam_direction: [-1.0, 0.0, 0.0]
    min_range_m: 0.05
    max_range_m: 0.35
    rate_hz: 50.0
    noise_sigma_m: 2.0e-5
    resolution_m: 1.0e-5
  laser_object:
    # Looks down the palm axis through the palm at the sphere's rod target (the sphere centre
    # moves with the sphere): the distance grows when the sphere slips away from the palm.
    origin_m: [0.0, 0.0, 0.0]
    beam_direction: [0.0, 0.0, 1.0]
    min_range_m: 0.03
    max_range_m: 0.20
    rate_hz: 50.0
    noise_sigma_m: 2.0e-5
    resolution_m: 1.0e-5
  tension: {rate_hz: 50.0}       # JHBM-10 kg (98 N capacity)
controller:
  sequences: sequences.yaml
  cancel_action: hold
  # bench-fault detection thresholds (control/supervision.py defaults but this one): a lost
  # sensor is 5 periods of the 50 Hz DAQ without a valid sample (the default 0.05 s is 5 at 100 Hz)
  supervision: {sensor_timeout_s: 0.1}
camera_config: egripper_camera.yaml  # the E-Gripper camera (001 Sec. 4.1: 15 marks along finger 0)
# Optional participants (sim/participants/grippers.py OPTIONAL_ROLES): the fault injector (faults
# by config below or at run time on /bench/fault, docs/SAFETY.md), the camera and the 3-D view
# (/<gripper>/shape). List any of faults, camera, shape_view here to leave it out.
disabled_roles: [camera]           # the E-Gripper camera is off by default (one more process and 25 fps images in every run); [] turns it on
fault_injection: true             # false = no injector, no device reads /_bench/faults
fault_seed: 0                     # seed of the faults' random parts (start windows, drops)
# The injector steps every 100 ms: a user's /bench/fault command takes effect at its next step
# (<= 100 ms later, one tick later before); scheduled faults still show from their first tick
# (the injector sends each fault with its start and end, the devices read them by time). Across
# processes it then wakes once in 10 ticks, not every tick (docs/PERFORMANCE.md, session 12).
fault_period_s: 0.1
faults: []                        # scheduled faults, e.g. {kind: chamber_leak, target: f0_s1, start_s: 2.0, params: {area_mm2: 0.5}}
