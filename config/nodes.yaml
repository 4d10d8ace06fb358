# ROS parameters of every node (ros2 run soft_gripper_ros <exe> --ros-args --params-file this).
# Nested device/model parameters are in config/bench.yaml (each node's `bench_config`).
/sim_clock:
  ros__parameters:
    participants: [fault_injector, valve_bank, egripper_plant, bench_sensors, egripper_shape_view,
                   grasp_controller, recorder]
    tick_period_s: 0.02             # must equal bench.yaml tick_period_s
    real_time_factor: 0.0           # 0 = as fast as possible (lockstep), 1.0 = wall-clock pace
    start_paused: false
    max_sim_time_s: 0.0
    startup_grace_s: 0.5
    participant_timeout_s: 30.0     # as fast as possible: drop a participant that keeps a tick waiting this long (wall s)
    ack_timeout_s: 1.0              # real_time_factor > 0: the wall-clock watchdog (wall s)
    rejoin_settle_s: 0.5            # a restarted participant is taken back this long after its ready ack
    heartbeat_period_s: 0.25        # /sim/tick heartbeat while no tick goes out (the participants' clock watchdog)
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
    output: bag
    compression: zstd
    lockstep: true
