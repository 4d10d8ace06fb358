# Deliberately invalid bench: its model file has a negative valve supply pressure.
tick_period_s: 0.002
channels: [p1, p2, p3, load]
model: invalid_egripper.yaml
calibration: none.yaml
chamber_channels: [p1, p2, p3, p1, p2, p3, p1, p2, p3, load]
plant: {}
sensors: {}
controller: {sequences: sequences.yaml}
