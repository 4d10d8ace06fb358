# Fitted coefficients of the inclined-cavity actuator, written by
# `python -m soft_gripper_ros.calibration.cavity` (003_d32e3da1edaa47ab.txt).
# Same key paths as config/cavity.yaml (merged on top); `fit:` records what each
# value was fitted to and is ignored by the model. Do not edit by hand.
designs:
  deg0:
    strain_length_factor: 15.8837844
    contact_stiffness_nm_rad: 18.3799025
  deg5:
    strain_length_factor: 21.6569662
    contact_stiffness_nm_rad: 3.17074316
  hybrid:
    strain_length_factor: 19.1979422
    contact_stiffness_nm_rad: 6.23866661
fit:
  paper: 003_d32e3da1edaa47ab.txt
  command: python -m soft_gripper_ros.calibration.cavity
  date: '2026-12-15'
  fitted:
  - 'designs.<d>.strain_length_factor (kappa: l = kappa d_top)'
  - designs.<d>.contact_stiffness_nm_rad (k_c)
  target: '003 Sec. 4 / Fig. 8 (FEM): each design''s 4 kPa and 16 kPa angles only'
  optimizer: scipy.optimize.least_squares (trf, log-parameters, relative residuals)
  tolerance: 0.05
  designs:
    deg0:
      strain_length_factor: 15.883784389721573
      contact_stiffness_nm_rad: 18.379902511791247
      pressures_kpa:
      - 4.0
      - 16.0
      paper_deg:
      - 35.35
      - 75.18
      model_deg:
      - 35.35
      - 75.18
      relative_residuals:
      - -2.88e-09
      - 2.26e-08
      nfev: 6
      status: '`gtol` termination condition is satisfied.'
    deg5:
      strain_length_factor: 21.656966248785647
      contact_stiffness_nm_rad: 3.170743155327961
      pressures_kpa:
      - 4.0
      - 16.0
      paper_deg:
      - 26.92
      - 78.97
      model_deg:
      - 26.92
      - 78.97
      relative_residuals:
      - -1.85e-11
      - -4.12e-12
      nfev: 9
      status: '`gtol` termination condition is satisfied.'
    hybrid:
      strain_length_factor: 19.19794220829299
      contact_stiffness_nm_rad: 6.238666608037225
      pressures_kpa:
      - 4.0
      - 16.0
      paper_deg:
      - 28.06
      - 69.59
      model_deg:
      - 28.06
      - 69.59
      relative_residuals:
      - -2.59e-12
      - -1.8e-13
      nfev: 8
      status: '`gtol` termination condition is satisfied.'
