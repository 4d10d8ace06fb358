# Calibrated parameters of the E-Gripper plant, written by `soft-gripper calibrate`
# (soft_gripper_ros/calibration/egripper.py). Same key paths as config/egripper.yaml, merged on
# top of it by the bench and EGripperParams.from_yaml; the `fit:` section records what each value
# was fitted to (001_48d883bd2c40a80c.txt Table 2 and Sec. 4.3.1) and is ignored by the model.
# Do not edit by hand: rerun the command.
segments:
  s1:
    damping_nm_s_rad: 0.00020500008
  s2:
    damping_nm_s_rad: 0.00120000047
  s3:
    damping_nm_s_rad: 0.0033500013
mechanics:
  mu_static: 0.666779801
  mu_kinetic: 0.500084851
fit:
  paper: 001_48d883bd2c40a80c.txt
  command: soft-gripper calibrate
  date: '2026-12-12'
  bench: soft_gripper_ros.sim.bench.Bench (valves -> plant -> sensors -> controller)
  runs: 34
  wall_s: 224.5
  response_time:
    fitted:
    - segments.s1/s2/s3.inlet_area_m2 = inlet_area_scale x config/egripper.yaml
    - segments.s1/s2/s3.damping_nm_s_rad = damping_scale x config/egripper.yaml
    target: 001 Sec. 4.2, Table 2, E-Gripper row
    sequence: 'response_time_test (mechanics.object_mounted: false, 001 Fig. 11)'
    inlet_area_scale: 1.078765
    damping_scale: 0.05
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
    - 0.0698
    - 0.14253
    - 0.20204
    - 0.25995
    - 0.29507
    relative_residuals:
    - 0.0575
    - 0.0329
    - 0.0523
    - -0.0615
    - -0.0808
    tolerance: 0.1
    optimizer: scipy.optimize.least_squares (trf, log-scaled factors, bounds inlet [0.05, 20.0], damping
      [0.05, 2.0] (= damping ratio), forward-difference Jacobian, step 0.05 in log; residual t_model/t_paper
      - 1)
    at_bound:
    - damping_scale
    nfev: 9
    status: '`xtol` termination condition is satisfied.'
  gripping_force:
    fitted:
    - mechanics.mu_static
    - mechanics.mu_kinetic = 0.75 x mu_static (fixed ratio)
    target: '001 Sec. 4.3.1, Fig. 14: 35 N at 150 kPa'
    sequence: load_test_150
    pressure_kpa: 150.0
    paper_n: 35.0
    model_n: 35.12
    residual_n: 0.12
    tolerance: 0.1
    mu_static: 0.66678
    mu_bounds:
    - 0.2
    - 1.0
    optimizer: scipy.optimize.brentq on F(mu_static) - 35 N, then the better of root -/+ xtol
    evaluations: 7
    status: brentq root 0.6643; F = 34.87 / 35.12 N at mu -/+ 0.0025; the closer one is kept
  not_fitted: first-contact pressure, force at the other pressures (linearity) and the response-time
    shape are predictions of config/egripper.yaml
