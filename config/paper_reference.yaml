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
  grip_onset:
    # Sec. 4.3: "the enveloping grip of the sphere is accomplished at approximately 43 kPa,
    # where there is a minimum gripping force" = the onset of the held-force curve of the load
    # test (zero of the line through the held points, report.grip_onset_kpa), not the first
    # touch (issue 6 decision). CALIBRATION target of the rig's workspace (seat) height.
    source: "Sec. 4.3.1, Fig. 14"
    unit: Pa
    role: calibration
    tolerance: 0.10
    value: 43000.0
  first_contact_pressure:
    # The first touch of any segment and the pressure at which every segment touches: shown
    # beside the grip onset with no claim (role reported).
    source: "Sec. 4.3.1"
    unit: Pa
    role: reported
    value: 43000.0
  gripping_force_linearity:
    # Sec. 4.3.1: "quasilinear relation with the input pressure": R^2 >= 0.98 of the held
    # points from the grip onset to 150 kPa (issue 6). A prediction.
    source: "Sec. 4.3.1"
    unit: "-"
    role: prediction
    min_r2: 0.98
  segment_response_time:
    # Sec. 4.2 / Fig. 12: "with the smallest volume of chamber at the tip the first finger
    # segment has the shortest response time while ... the third finger segment has the
    # longest": per-segment times are reported, with whether tip < middle < root holds.
    source: "Sec. 4.2, Fig. 12"
    unit: s
    role: reported
