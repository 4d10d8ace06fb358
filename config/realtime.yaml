# Wall-clock pace for the E-Gripper bench in one process (bench_all's graph mode), on top of
# config/nodes.yaml (a later params file wins):
#   bench_all --ros-args --params-file config/nodes.yaml --params-file config/realtime.yaml
# Holds real_time_factor 1.0 on ~0.6 core of this 2-core machine (soft-gripper benchmark,
# wallclock_rtf_one_process); with every node its own process the bench is CPU-bound at ~x0.6.
# The lockstep still holds: a bench that cannot keep up runs slower, never differently.
/sim_clock:
  ros__parameters:
    real_time_factor: 1.0
/bench_all:
  ros__parameters:
    mode: graph
    roles: [fault_injector, valve_bank, plant, sensors, shape_view, controller]
    with_recorder: false   # true: the /recorder section of nodes.yaml (no topics = every topic)
