# Deliberately invalid model: the valve supply pressure is out of range (must be in (0, 1e6]).
valves:
  default:
    proportional:
      supply_pressure_gauge_pa: -2.0e+5
