# Calibrated parameters of the E-Gripper plant, written by `soft-gripper calibrate`
# (soft_gripper_ros/calibration/egripper.py). Same key paths as config/egripper.yaml, merged on
# top of it by the bench and EGripperParams.from_yaml; the `fit:` section records what each value
# was fitted to (001_48d883bd2c40a80c.txt Table 2 and Sec. 4.3.1) and is ignored by the model.
# Do not edit by hand: rerun the command.
segments:
  s1:
    damping_nm_s_rad: 0.00123
  s2:
    damping_nm_s_rad: 0.0072
  s3:
    damping_nm_s_rad: 0.0201
valves:
  p1:
    proportional:
      sonic_conductance_m3_s_pa: 1.21154228e-09
  p2:
    proportional:
      sonic_conductance_m3_s_pa: 1.21154228e-09
  p3:
    proportional:
      sonic_conductance_m3_s_pa: 1.21154228e-09
mechanics:
  mu_static: 0.715946467
  mu_kinetic: 0.536959851
  palm_pad_offset_m: 0.005
fit:
  paper: 001_48d883bd2c40a80c.txt
  command: soft-gripper calibrate
  date: '2026-12-25'
  bench: soft_gripper_ros.sim.bench.Bench (valves -> plant -> sensors -> controller)
  runs: 24
  wall_s: 7.6
  response_time:
    fitted:
    - valves.p1/p2/p3.proportional.sonic_conductance_m3_s_pa = conductance_scale x config/egripper.yaml
      valves.default
    held:
    - 'segments.s1/s2/s3.damping_nm_s_rad = damping_scale x config/egripper.yaml (damping ratio 0.3,
      not fitted: calibration.egripper.DAMPING_RATIO)'
    target: 001 Sec. 4.2, Table 2, E-Gripper row
    sequence: 'response_time_test (mechanics.object_mounted: false, 001 Fig. 11)'
    conductance_scale: 1.211542
    damping_scale: 0.3
    pressures_kpa:
    - 30.0
    - 60.0
    - 90.0
    - 120.0
    - 150.0
    paper_s:
    - 0.066
    - 0.138
    - 0.192
    - 0.277
    - 0.321
    model_s:
    - 0.0721
    - 0.14376
    - 0.19781
    - 0.25537
    - 0.30446
    relative_residuals:
    - 0.0924
    - 0.0418
    - 0.0303
    - -0.0781
    - -0.0515
    tolerance: 0.1
    optimizer: scipy.optimize.least_squares (trf, log-scaled conductance factor, bounds [0.05, 20.0],
      forward-difference Jacobian, step 0.05 in log; residual t_model/t_paper - 1)
    at_bound: []
    nfev: 5
    status: '`xtol` termination condition is satisfied.'
    segment_response_s:
      30 kPa:
      - 0.0355
      - 0.0489
      - 0.0721
      60 kPa:
      - 0.0662
      - 0.0974
      - 0.1438
      90 kPa:
      - 0.0951
      - 0.1425
      - 0.1978
      120 kPa:
      - 0.1227
      - 0.1808
      - 0.2554
      150 kPa:
      - 0.1481
      - 0.2179
      - 0.3045
    segment_order_tip_middle_root:
      30 kPa: true
      60 kPa: true
      90 kPa: true
      120 kPa: true
      150 kPa: true
  gripping_force:
    fitted:
    - mechanics.mu_static
    - mechanics.mu_kinetic = 0.75 x mu_static (fixed ratio)
    target: '001 Sec. 4.3.1, Fig. 14: 35 N at 150 kPa'
    sequence: load_test_150
    pressure_kpa: 150.0
    paper_n: 35.0
    model_n: 35.24
    residual_n: 0.24
    tolerance: 0.1
    mu_static: 0.71595
    mu_bounds:
    - 0.2
    - 1.0
    optimizer: scipy.optimize.brentq on F(mu_static) - 35 N, then the better of root -/+ xtol
    evaluations: 11
    status: brentq root 0.7134; F = 33.89 / 35.24 N at mu -/+ 0.0025; the closer one is kept
  not_fitted: first-contact pressure, all-segments contact, the force at the other pressures (linearity
    from the grip onset) and the response-time shape are predictions of config/egripper.yaml
  workspace_height:
    fitted:
    - 'mechanics.palm_pad_offset_m (the rig''s seat: sphere against the palm face, this far above the
      finger-base plane)'
    target: '001 Sec. 4.3: enveloping grip at approximately 43 kPa, read as the grip onset (zero of the
      straight line through the held load-test points, 001 Fig. 14)'
    sequence: sphere_grasp_load_test
    paper_kpa: 43.0
    model_kpa: 74.38
    tolerance: 0.1
    seat_offset_m: 0.005
    bounds_m:
    - 0.0
    - 0.045
    optimizer: scipy.optimize.brentq on onset(seat) - 43 kPa
    evaluations: 3
    status: target 43 kPa not reached by the seat in [0, 45] mm (onset 76.5 / 68.2 kPa there); the nominal
      5 mm is kept; with the fitted mu_static the onset is 74.4 kPa
