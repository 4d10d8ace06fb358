# Physical parameters of the E-Gripper plant (soft_gripper_ros.models.egripper.EGripperParams)
# and of the bench valves (soft_gripper_ros.devices.valves.load_valve_channels, `valves:`).
# Source paper: /work/shared/seeds/001_48d883bd2c40a80c.txt (Wu, Li, Guo 2019), cited "001".
# SI units everywhere. Calibration results (config/egripper_calibration.yaml, same key paths)
# are merged on top by EGripperParams.from_yaml(path, overrides).
# Numbers use an explicit exponent sign (1.0e-3, 5.0e+3): PyYAML reads "1e-3" as a string.
#
# GEOMETRY: 001 gives no chamber dimensions. Chosen for a finger that envelops the 180 mm
# sphere: 15 joints in 3 segments of 5 (001 Sec. 2.2), segment lengths 55/60/65 mm -> finger
# 180 mm, joints 11/12/13 mm (tip smallest .. root largest: the taper of 001 Fig. 2), r 6-8 mm,
# h 5-7 mm, wall 4-5 mm (inner silicone layer + fibre + outer layer, 001 Sec. 2.3.2, Fig. 5).
# The wall thickens towards the root so that every segment bends about the same angle for the
# same pressure (uniform curl, the enveloping design): with the Yeoh material below the static
# model (001 Eq. 8-13, planar_tension form) predicts per segment
#   p [kPa]      30    43    60    90    120   150
#   theta [deg]  12.7  18.8  27.2  42.9  57.8  70.3   (s1 12.8..71.8, s3 12.6..68.9)
# i.e. ~210 deg of free fingertip bending at 150 kPa ("large bending", 001 Fig. 10; tens of
# degrees per segment) and ~56 deg at the 43 kPa first-contact pressure of 001 Sec. 4.3.1.
segments:
  s1:                                # tip
    radius_m: 6.0e-3                 # r
    height_m: 5.0e-3                 # h
    length_m: 55.0e-3                # L_1 = 5 joints x 11 mm (equivalent chamber, 001 Sec. 3.3)
    wall_thickness_m: 4.0e-3         # t
    # Inlet: the chamber is fed through a thin air tube embedded in the endoskeleton (001 Fig.
    # 5b). Geometric-equivalent area 8e-8 m^2 (0.32 mm equivalent orifice: a ~1 mm tube a few
    # hundred mm long has a much smaller effective area than its bore). Chosen so that a choked
    # fill from a 400 kPa line takes ~2 ms/kPa for the root chamber, the slope of 001 Table 2
    # (66 ms at 30 kPa ... 321 ms at 150 kPa). Calibration target (response_time).
    inlet_area_m2: 8.0e-8
    dead_volume_m3: 0.5e-6           # embedded tube + fitting (~1 mm bore x 0.3 m + fitting)
    # J, C: 001 prints J = 0.025-0.048 kg m^2, C = 0.1 N m s/rad, inconsistent with its own
    # Table 2 (natural periods of seconds with the ~0.1-0.2 N m/rad chamber stiffness). Physical
    # estimates instead: segment mass = silicone wall (1100 kg/m^3, wall cross-section 141/185/
    # 235 mm^2) + PLA endoskeleton strip (1240 kg/m^3, (2r+2t) x 3 mm) = 12.6 / 17.3 / 23.1 g.
    # A segment bending at constant curvature has J_self = m L^2 / 20; the distal segments ride
    # on it as rigid bodies at lever (L_j/2 + distance of their centroid):
    #   J_1 = m1 L1^2/20 = 1.9e-6; J_2 = m2 L2^2/20 + m1 ((L2+L1)/2)^2 + m1 L1^2/12 = 4.8e-5;
    #   J_3 = ... = 2.6e-4 kg m^2.
    # C_j = 2 sqrt(k_j J_j) (critical damping at the small-angle stiffness k_j = dM_theta/dtheta
    # = 0.083 / 0.136 / 0.210 N m/rad): soft silicone fingers settle without visible overshoot.
    # Both are calibration targets (Table 2).
    inertia_kg_m2: 1.9e-6
    damping_nm_s_rad: 8.0e-4
  s2:                                # middle
    radius_m: 7.0e-3
    height_m: 6.0e-3
    length_m: 60.0e-3                # 5 joints x 12 mm
    wall_thickness_m: 4.5e-3
    inlet_area_m2: 8.0e-8
    dead_volume_m3: 0.5e-6
    inertia_kg_m2: 4.8e-5
    damping_nm_s_rad: 5.1e-3
  s3:                                # root
    radius_m: 8.0e-3
    height_m: 7.0e-3
    length_m: 65.0e-3                # 5 joints x 13 mm
    wall_thickness_m: 5.0e-3
    inlet_area_m2: 8.0e-8
    dead_volume_m3: 0.5e-6
    inertia_kg_m2: 2.6e-4
    damping_nm_s_rad: 1.5e-2

material:
  # Yeoh coefficients of PS6600-10A, 001 text after Eq. (26), printed without unit: MPa inferred
  # (mu = 2 C10 = 0.099 MPa, E = 0.30 MPa, right for a Shore 10A silicone). C20 printed
  # "-.75x10^-3".
  c10_pa: 4.94e+4
  c20_pa: -7.5e+2
  c30_pa: 4.41e+4
  # planar_tension: standard Yeoh (I1 only; 001 Eq. 6 prints I2, a misprint) with sigma_3 = 0
  # as 001 states; conservative (M_theta = dU/dtheta). "paper" = 001 Eq. (7) literally.
  strain_energy_form: planar_tension

pneumatics:
  # 001 Eq. (21) c_c = 1.5 is > 1, impossible for a discharge coefficient: c_c A_s is taken as
  # one effective area = discharge_coefficient x inlet_area_m2. 0.8: usual for short passages.
  discharge_coefficient: 0.8
  laminar_ratio: 0.999               # orifice law linearised above this ratio (Simscape value)

load_cylinder:
  # Loading cylinder of 001 Fig. 13 (item 12). Bore not given: 32 mm, a standard ISO 15552 size;
  # 35 N (the largest grip force, 001 Sec. 4.3.1) needs only 44 kPa on it.
  bore_m: 32.0e-3
  dead_volume_m3: 2.0e-5             # cylinder chamber at rest + hose
  inlet_area_m2: 2.0e-6              # hose/fittings; the throttle valve (item 9) is in the valve

integration:
  substep_s: 2.5e-4                  # fixed RK4 substep; 8 per 2 ms tick

# Contact/object/rig parameters: keys and provenance owned by models/contact.py
# (MechanicsParams, provenance in config/egripper_mechanics.yaml). Missing keys = defaults.
mechanics: {}

valves:
  # Emulated bench valves (001 Fig. 9, 11, 13): proportional pressure valve -> 3/2 solenoid.
  default:
    proportional:
      supply_pressure_gauge_pa: 4.0e+5   # line behind the reducing valve (item 3); > 150 kPa
      max_setpoint_gauge_pa: 3.0e+5
      feed_model: line_regulator         # throttles the line (choked fill -> Table 2 shape)
      time_constant_s: 5.0e-3            # setpoint filter of the valve electronics
      rate_limit_pa_s: .inf
      deadband_pa: 2.0e+2                # ~0.1 % of 0.3 MPa full scale, typical spec
      resolution_pa: 1.0e+2              # setpoint quantisation (12-bit of 0.4 MPa ~ 100 Pa)
      flow_area_m2: 2.0e-6               # small proportional regulator, S ~ 2 mm^2
      exhaust_area_m2: 2.0e-6
      sonic_conductance_m3_s_pa: 0.0     # > 0: ISO 6358 C replaces the two areas
      proportional_band_pa: 5.0e+3       # full opening at 5 kPa error
      spool_time_constant_s: 3.0e-3
    directional:
      switching_delay_s: 8.0e-3          # small 3/2 solenoid, 5-15 ms typical
      flow_area_m2: 1.5e-6
      exhaust_area_m2: 1.5e-6
  p1: {}
  p2: {}
  p3: {}
  load:
    proportional:
      time_constant_s: 5.0e-2            # slow first-order loading ramp of 001 Sec. 4.3.1
