# Calibrated parameter of the DEA finger, written by `soft-gripper calibrate --gripper dea`
# (soft_gripper_ros/calibration/dea.py). Same key paths as config/dea.yaml, merged on top of it by
# DEAGripperParams.from_yaml; the `fit:` section records what the value was fitted to
# (000_8ebb97c6a9db4847.txt, the 2-layer 325 % finger at 5.4 kV) and is ignored by the model.
# Do not edit by hand: rerun the command.
finger:
  spring:
    bending_stiffness_n_m2: 0.000188274
fit:
  paper: 000_8ebb97c6a9db4847.txt
  command: soft-gripper calibrate --gripper dea
  date: '2026-12-15'
  wall_s: 11.5
  bending_stiffness:
    fitted:
    - finger.spring.bending_stiffness_n_m2
    target: tip displacement of the 2-layer 325 % finger at 5.4 kV, 12.51 mm (000 Sec. 3.2.2, Fig. 11;
      angle 19.66 deg, Sec. 3.2.3)
    model: static, soft_gripper_ros.models.dea.equilibrium (ramp 0 -> 5.4 kV)
    paper_mm: 12.51
    model_mm: 12.51
    tolerance: 0.05
    value_n_m2: 0.000188274
    bounds_n_m2:
    - 1.0e-05
    - 0.01
    optimizer: scipy.optimize.brentq on log10(B), residual theta_model - atan(12.51 mm / 35 mm) (the
      displacement, in angle)
    evaluations: 14
    status: brentq converged, xtol 1e-07 in log10(B)
  not_fitted: the 1-layer 325 % and 350 % points are predictions, the 2-layer 350 % point is reported;
    every other parameter is chosen in config/dea.yaml
  rows_at_fit:
  - quantity: DEA 2-layer 325 % tip displacement at 5.4 kV
    paper: 12.51
    model: 12.51
    unit: mm
    role: calibration
  - quantity: DEA 2-layer 325 % bending angle at 5.4 kV (theta = atan(delta / 35 mm))
    paper: 19.66
    model: 19.668
    unit: deg
    role: reported
  - quantity: DEA 2-layer 325 % electroded half slack (wrinkling) from
    paper: null
    model: 4540.43
    unit: V
    role: reported
  - quantity: DEA 1-layer 325 % tip displacement at 5.4 kV
    paper: 6.05
    model: 6.272
    unit: mm
    role: prediction
  - quantity: DEA 1-layer 325 % electroded half slack (wrinkling) from
    paper: null
    model: 4392.773
    unit: V
    role: reported
  - quantity: DEA 1-layer 350 % tip displacement at 5.4 kV
    paper: 6.91
    model: 5.959
    unit: mm
    role: prediction
  - quantity: DEA 1-layer 350 % electroded half slack (wrinkling) from
    paper: null
    model: 3970.898
    unit: V
    role: reported
  - quantity: DEA 2-layer 350 % tip displacement at 5.4 kV (breakdown at 4.73 kV)
    paper: 9.02
    model: 11.865
    unit: mm
    role: reported
  - quantity: DEA 2-layer 350 % breakdown voltage
    paper: null
    model: 4729.752
    unit: V
    role: reported
  - quantity: DEA 2-layer 350 % electroded half slack (wrinkling) from
    paper: null
    model: 4097.461
    unit: V
    role: reported
