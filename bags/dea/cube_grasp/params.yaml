/bench_all:
  ros__parameters:
    roles:
    - hv_amplifier
    - dea_plant
    - bench_camera
    - dea_controller
    mode: graph
    with_recorder: true
/sim_clock:
  ros__parameters:
    tick_period_s: 0.01
    real_time_factor: 0.0
    max_sim_time_s: 0.0
/dea_controller:
  ros__parameters:
    autostart:
    - cube_grasp
    stop_when_done: true
/bench_camera:
  ros__parameters:
    seed: 5
/recorder:
  ros__parameters:
    output: bags/dea/cube_grasp
    topics:
    - /camera/bending
    - /camera/image
    - /camera/markers
    - /dea/breakdown
    - /dea/fingertips
    - /dea/grasp
    - /dea/joint_states
    - /dea/object_pose
    - /dea/state
    - /dea/tip_displacement
    - /diagnostics
    - /grasp/command
    - /grasp/result
    - /grasp/status
    - /hv/arm_command
    - /hv/hv/control_v
    - /hv/hv/current
    - /hv/hv/set_voltage
    - /hv/hv/voltage
    - /hv/state
    - /rig/object
    - /rig/payload_kg
    - /rig/support
