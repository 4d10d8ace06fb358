# Deliberately invalid: tick_period_s below its range. The node must exit 2 naming it.
/sim_clock:
  ros__parameters:
    participants: [valve_bank]
    tick_period_s: -0.5
