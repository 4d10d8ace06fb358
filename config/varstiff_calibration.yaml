# Calibrated parameters of the variable-stiffness gripper, written by
# `python -m soft_gripper_ros.calibration.varstiff` (002_355e6b7c7f7f9547.txt).
# Same key paths as config/varstiff.yaml (merged on top); `fit:` records what each
# value was fitted to and is ignored by the model. Do not edit by hand.
load:
  lever_m: 0.0905409446
fit:
  paper: 002_355e6b7c7f7f9547.txt
  command: python -m soft_gripper_ros.calibration.varstiff
  date: '2026-12-15'
  load_lever:
    fitted:
    - load.lever_m
    target: '002 Sec. 7.3, Fig. 20a: general gripper holds 710.9 g at 60 kPa'
    method: 'closed form: lever = n_f M_hold(60 kPa) / (g m)'
    paper_kg: 0.7109
    model_kg: 0.7109
    tolerance: 0.1
  reported_not_fitted:
    quantity: VS gripper at Pa = 60 kPa, Pv = -30 kPa (002 Fig. 20b)
    paper_kg: 1.313
    model_kg: 0.871509
    friction_mobilisation_used: 0.01
    friction_mobilisation_for_1313_g: 0.05126
