# Values the papers report, used ONLY to print the comparison table and to check the "done"
# criteria; no model parameter is read from here. Calibration targets are marked.
001_48d883bd2c40a80c.txt:
  response_time:
    # Table 2, E-Gripper row (ms). Calibration target of the response-time fit (J, C, inlet area).
    source: "Table 2, E-Gripper row"
    unit: s
    role: calibration
    tolerance: 0.10
    points:
      - {pressure_kpa: 30, value: 0.066}
      - {pressure_kpa: 60, value: 0.138}
      - {pressure_kpa: 90, value: 0.192}
      - {pressure_kpa: 120, value: 0.277}
      - {pressure_kpa: 150, value: 0.321}
  gripping_force:
    # Section 4.3.1 / Fig. 14: 35 N at 150 kPa. Calibration target of the friction coefficient.
    source: "Sec. 4.3.1, Fig. 14"
    unit: N
    role: calibration
    tolerance: 0.10
    points:
      - {pressure_kpa: 150, value: 35.0}
  first_contact_pressure:
    # Sec. 4.3.1: "the enveloping grip of the sphere is accomplished at approximately 43 kPa".
    # A prediction: nothing is fitted to it.
    source: "Sec. 4.3.1"
    unit: Pa
    role: prediction
    tolerance_abs: 5000.0
    value: 43000.0
  gripping_force_linearity:
    # Sec. 4.3.1: "quasilinear relation with the input pressure"; the issue asks R^2 >= 0.98
    # from first contact to 150 kPa.
    source: "Sec. 4.3.1"
    unit: "-"
    role: prediction
    min_r2: 0.98
