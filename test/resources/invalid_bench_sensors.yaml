# Deliberately invalid bench: a laser sampling at 0 Hz. load_bench_config must fail naming the
# file, the key path sensors.laser_object.rate_hz, the value, the range and the unit.
gripper: egripper
tick_period_s: 0.01
channels: [p1, p2, p3, load]
model: egripper.yaml
calibration: egripper_calibration.yaml
chamber_channels: [p1, p2, p3, p1, p2, p3, p1, p2, p3, load]
plant: {state_period_s: 0.01}
sensors:
  seed: 1
  laser_object: {rate_hz: 0.0}
controller: {sequences: sequences.yaml}
