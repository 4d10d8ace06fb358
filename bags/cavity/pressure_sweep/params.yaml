/bench_all:
  ros__parameters:
    roles:
    - cavity_valves
    - cavity_plant
    - cavity_sensors
    - cavity_shape_view
    - cavity_controller
    mode: graph
    with_recorder: true
/sim_clock:
  ros__parameters:
    tick_period_s: 0.01
    real_time_factor: 0.0
    max_sim_time_s: 0.0
/cavity_controller:
  ros__parameters:
    autostart:
    - pressure_sweep
    stop_when_done: true
/cavity_sensors:
  ros__parameters:
    seed: 1
/recorder:
  ros__parameters:
    output: bags/cavity/pressure_sweep
    topics:
    - /cavity/centerline
    - /cavity/chamber_pressure
    - /cavity/joint_states
    - /cavity/self_contact
    - /cavity/shape
    - /cavity/tip_displacement
    - /cavity/tips
    - /diagnostics
    - /grasp/command
    - /grasp/result
    - /grasp/status
    - /rig/object_mounted
    - /sensors/laser/fingertip
    - /sensors/laser/object
    - /sensors/pressure/p1
    - /sensors/pressure/p2
    - /sensors/pressure/p3
    - /sensors/tension
    - /valves/p1/directional
    - /valves/p1/set_pressure
    - /valves/p2/directional
    - /valves/p2/set_pressure
    - /valves/p3/directional
    - /valves/p3/set_pressure
