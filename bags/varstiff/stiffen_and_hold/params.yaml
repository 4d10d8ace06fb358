/sim_clock:
  ros__parameters:
    participants:
    - varstiff_valve_bank
    - vacuum_valve
    - varstiff_plant
    - varstiff_sensors
    - varstiff_shape_view
    - varstiff_controller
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
    output: out/ref_varstiff_stiffen_and_hold/bag
    compression: zstd
    lockstep: true
    topics:
    - /diagnostics
    - /grasp/command
    - /grasp/result
    - /grasp/status
    - /rig/container
    - /rig/mass_kg
    - /rig/module_attached
    - /rig/probe_moment_nm
    - /sensors/pressure/pa
    - /sensors/pressure/vac
    - /valves/pa/directional
    - /valves/pa/set_pressure
    - /valves/vac/directional
    - /valves/vac/set_pressure
    - /varstiff/centerline
    - /varstiff/container_pose
    - /varstiff/joint_states
    - /varstiff/load
    - /varstiff/shape
    - /varstiff/state
/varstiff_controller:
  ros__parameters:
    autostart:
    - stiffen_and_hold
    stop_when_done: true
    bench_config: varstiff_bench.yaml
    cancel_action: vent
/varstiff_sensors:
  ros__parameters:
    seed: 1
    bench_config: varstiff_bench.yaml
/varstiff_valve_bank:
  ros__parameters:
    bench_config: varstiff_bench.yaml
/vacuum_valve:
  ros__parameters:
    bench_config: varstiff_bench.yaml
/varstiff_plant:
  ros__parameters:
    bench_config: varstiff_bench.yaml
/varstiff_shape_view:
  ros__parameters:
    bench_config: varstiff_bench.yaml
