/sim_clock:
  ros__parameters:
    participants:
    - dea_fault_injector
    - hv_amplifier
    - dea_plant
    - bench_camera
    - dea_shape_view
    - dea_controller
    - recorder
    tick_period_s: 0.01
    real_time_factor: 0.0
    start_paused: false
    max_sim_time_s: 0.0
    startup_grace_s: 0.5
    participant_timeout_s: 30.0
    ack_timeout_s: 1.0
    rejoin_settle_s: 0.5
    heartbeat_period_s: 0.25
/valve_bank:
  ros__parameters:
    bench_config: bench.yaml
    diagnostics_period_s: 1.0
/egripper_plant:
  ros__parameters:
    bench_config: bench.yaml
    frame_id: palm
/bench_sensors:
  ros__parameters:
    bench_config: bench.yaml
    seed: 1
    diagnostics_period_s: 1.0
/grasp_controller:
  ros__parameters:
    sequences_file: sequences.yaml
    cancel_action: hold
    status_period_s: 0.5
/recorder:
  ros__parameters:
    output: out/ref_dea/bag
    compression: zstd
    lockstep: true
    topics:
    - /bench/fault
    - /camera/bending
    - /camera/image
    - /camera/markers
    - /dea/breakdown
    - /dea/fingertips
    - /dea/grasp
    - /dea/joint_states
    - /dea/object_pose
    - /dea/shape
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
/dea_controller:
  ros__parameters:
    autostart:
    - cube_grasp
    stop_when_done: true
    bench_config: dea_bench.yaml
    cancel_action: vent
/bench_camera:
  ros__parameters:
    seed: 5
    bench_config: dea_bench.yaml
/dea_fault_injector:
  ros__parameters:
    bench_config: dea_bench.yaml
/hv_amplifier:
  ros__parameters:
    bench_config: dea_bench.yaml
/dea_plant:
  ros__parameters:
    bench_config: dea_bench.yaml
/dea_shape_view:
  ros__parameters:
    bench_config: dea_bench.yaml
/bench_all:
  ros__parameters:
    roles:
    - dea_fault_injector
    - hv_amplifier
    - dea_plant
    - bench_camera
    - dea_shape_view
    - dea_controller
    mode: graph
    with_clock: true
    with_recorder: true
