# Physical parameters of the variable-stiffness finger (soft_gripper_ros.models.varstiff,
# VarStiffParams.from_dict). Source: /work/shared/seeds/002_355e6b7c7f7f9547.txt (Zhao et al.
# 2024), cited "002". SI units. Calibration (config/varstiff_calibration.yaml, same key paths)
# is merged on top by soft_gripper_ros.calibration.varstiff.load_params.
# Numbers use an explicit exponent sign (1.0e-3): PyYAML reads "1e-3" as a string.
/varstiff_plant:
  ros__parameters:
    # general (module detached, 002 Fig. 12a) or variable_stiffness (attached, Fig. 12b)
    mode: general
    # exact: neo-Hookean moment integrals 002 Eq. (7)-(8); series: P = k1 th + k2 th^2,
    # Eq. (10)-(13) with k2 < 0 (limit point P* = k1^2 / (4 |k2|))
    statics_form: exact
    # mobilised: 002 Eq. (20)-(23) x friction_mobilisation; paper: literal (~20-60x M_a)
    jamming_form: mobilised
    # actuator_fabric: neutral axis at the hook (constraint) layer, module compressed;
    # module_face: 002 Eq. (28) literally (module's lower face)
    neutral_axis: actuator_fabric
    # neo-Hookean mu: 002 gives none. Chosen 0.3 MPa (E = 0.9 MPa, Shore ~30A casting
    # silicone): series limit point of the Table 1 design at P* = 98 kPa, just above the
    # 90 kPa top of Fig. 13 where the angle "increases exponentially" (Sec. 7.1).
    shear_modulus_pa: 3.0e+5
    # delta of the stiffness test, 002 Eq. (16), (29): not given; 5 deg chosen
    test_rotation_rad: 0.0872664626
    geometry:                    # 002 Table 1 (GA optimum), n = 35 coils (radial expansion ignored)
      length_m: 0.200
      chamber_radius_m: 15.0e-3
      wall_thickness_m: 2.5e-3
      bottom_thickness_m: 3.0e-3
    module:                      # 002 gives no module dimensions: chosen
      bottom_wall_m: 2.0e-3      # b1, silicone wall facing the object
      cavity_height_m: 8.0e-3    # b2, particle cavity (width 2 r0, Eq. (20))
      middle_layer_m: 5.0e-3     # b3 = 2 mm module top wall + b0 (Eq. (30) subtracts b0)
      friction_coefficient: 0.5  # mu_f, plastic particles on silicone (typical 0.4-0.6)
      # eta: the literal M_k sums fully mobilised sliding friction over the whole cavity
      # (~20-60x the pressure moment). 0.01 = inverse of that over-prediction, an order-of-
      # magnitude choice, NOT fitted (the fit section records the eta 1313 g would need).
      friction_mobilisation: 0.01
      porosity: 0.4              # air fraction of the particle bed (random loose packing)
    load:
      n_fingers: 4               # 002 Fig. 12 (cancels in the calibration)
      contact_pressure_pa: 2.0e+4  # fingers touch the container at 20 kPa (chosen)
      lever_m: 0.08              # CALIBRATED on 710.9 g at 60 kPa (varstiff_calibration.yaml)
      detach_rotation_rad: 0.174532925  # 10 deg opening loses the container (chosen)
    dynamics:                    # 002 has no dynamics: estimates
      inertia_kg_m2: 2.5e-4      # ~52 g body + module, m L0^2 / 20 of a bending finger, x2
      damping_nm_s_rad: 1.2e-2   # ~critical at the 0.14 N m/rad small-angle stiffness
      actuator_inlet_area_m2: 1.0e-6   # ~1.1 mm equivalent orifice (valve + 4 mm tube)
      vacuum_inlet_area_m2: 1.0e-6     # vacuum valve channel + filter
      actuator_dead_volume_m3: 2.0e-6
      vacuum_dead_volume_m3: 2.0e-6
      substep_s: 1.0e-3
      lock_rotation_rad: 0.0872664626  # = test rotation (the lock's stiffness = M_k / delta)
