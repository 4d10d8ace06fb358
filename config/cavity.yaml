# Physical parameters of the inclined-cavity actuator (soft_gripper_ros.models.cavity,
# params_from_config). Source: /work/shared/seeds/003_d32e3da1edaa47ab.txt (Yu & Fu 2023),
# cited "003". SI units. The fitted coefficients per design live in
# config/cavity_calibration.yaml (same key paths, merged on top).
/cavity_plant:
  ros__parameters:
    geometry:
      length_m: 0.160            # L, 003 Sec. 2.1
      height_m: 0.029            # h
      width_m: 0.027             # n
      wall_m: 0.002              # t
      unit_thickness_m: 0.010    # D, cavity unit at centre height
      air_gap_m: 0.006           # d, air gap at centre height
      # chosen (003 omits them): 12 units, gap g = t = 2 mm -> pitch 12 mm, 9 mm end blocks;
      # strain-limiting bottom layer 5 mm -> chamber height 22 mm
      n_units: 12
      unit_gap_m: 0.002
      bottom_layer_m: 0.005
      fillet_radius_m: 0.0035    # r, rounded top corners (003 Sec. 2.1): progressive contact
    material:                    # 003 Sec. 3.1 Eq. (10): Yeoh C10 = 0.11, C20 = 0.02 MPa
      c10_pa: 1.1e+5
      c20_pa: 2.0e+4
    dynamics:                    # 003 is quasi-static: estimates
      inlet_area_m2: 5.0e-7      # IPCU2 output + tube, ~0.8 mm equivalent orifice
      dead_volume_m3: 1.0e-6
      natural_frequency_hz: 5.0  # 160 mm silicone finger
      damping_ratio: 0.7
      substep_s: 1.0e-3
    designs:                     # fitted values: config/cavity_calibration.yaml
      deg0: {strain_length_factor: 1.0, contact_stiffness_nm_rad: 0.5}
      deg5: {strain_length_factor: 1.0, contact_stiffness_nm_rad: 0.5}
      hybrid: {strain_length_factor: 1.0, contact_stiffness_nm_rad: 0.5}
