# Physical parameters of the E-Gripper plant (soft_gripper_ros.models.egripper.EGripperParams)
# and of the bench valves (soft_gripper_ros.devices.valves.load_valve_channels, `valves:`).
# Source paper: /work/shared/seeds/001_48d883bd2c40a80c.txt (Wu, Li, Guo 2019), cited "001".
# SI units everywhere. Calibration results (config/egripper_calibration.yaml, same key paths)
# are merged on top by EGripperParams.from_yaml(path, overrides).
# Numbers use an explicit exponent sign (1.0e-3, 5.0e+3): PyYAML reads "1e-3" as a string.
#
# GEOMETRY: 001 gives no chamber dimensions. One consistent design, chosen by the rules below
# (nothing here is fitted to a paper result; the calibration file only rescales the inlet area
# and sets mu_static):
# 1. Envelope: the finger wraps the 180 mm sphere (001 Sec. 4.3.1). 15 joints in 3 segments of 5
#    (001 Sec. 2.2); segment lengths 55/60/65 mm (tip .. root, the taper of 001 Fig. 2) -> a
#    180 mm finger. Laid on the sphere (hinge line at R + skin = 95 mm) it covers ~108 deg of
#    arc: from the root tangent point (55 deg from the palm-side pole, set by the 35 deg tilt of
#    001 Sec. 2.2.2) to ~163 deg, well past the equator, so the pull is also held by the wedge.
# 2. Curl: free bending must stay within the finger's range (001 Sec. 2.2.1, joints -45..180 deg):
#    the whole free finger <= ~180 deg at the 150 kPa maximum working pressure. To first order
#    the free angle ~ p L / (E t) does not depend on the chamber size, so the wall t fixes it:
#    t = 6 / 6.5 / 7 mm (inner silicone layer + fibre + outer layer, 001 Sec. 2.3.2, Fig. 5;
#    thicker towards the root, like the taper) with L/t ~ 9.2 gives, from the static model
#    (001 Eq. 8-13, planar_tension form), per segment
#      p [kPa]      30    60    90    120   150
#      theta [deg]  10.1  22.0  33.5  42.6  49.4   (s1; s2, s3 within 1.5 deg)
#    i.e. ~150 deg for the free finger at 150 kPa.
# 3. Load: the chamber (r, h) sets the moment M_p = p S (S = first moment of the end face,
#    001 Eq. 9/20). Design load 35 N (3.5 kg) with a silicone/aluminium friction coefficient
#    inside its physical range (0.6-1.0): the quasi-static grip capacity at rest
#    sum N (mu |t_z| + n_z) must reach the design load at 150 kPa with mu <= 0.8. Chambers
#    r = 12 / 14 / 16 mm, h = 10 / 11 / 12 mm (S = 4.6 / 6.9 / 9.9 cm^3, M_p = 0.69 / 1.04 /
#    1.48 N m at 150 kPa) give a capacity of 34.6 N at mu = 0.8. The finger is then
#    2 (r + t) = 36-46 mm wide and ~30-35 mm thick: a finger proportioned to a 180 mm sphere;
#    chamber volumes 25.6 / 37.0 / 51.1 cm^3.
# First-contact pressure, force-pressure linearity and the response-time shape are predictions
# of this design (see config/egripper_calibration.yaml `fit:` and the report).
segments:
  s1:                                # tip
    radius_m: 12.0e-3                # r
    height_m: 10.0e-3                # h
    length_m: 55.0e-3                # L_1 = 5 joints x 11 mm (equivalent chamber, 001 Sec. 3.3)
    wall_thickness_m: 6.0e-3         # t
    # Inlet: the chamber is fed through a short air tube embedded in the endoskeleton (001 Fig.
    # 5b): 6e-6 m^2 before the discharge coefficient (a ~2.8 mm equivalent orifice, a 3 mm bore
    # tube). Not fitted: the flow restriction that carries the response time is the
    # regulator's main stage (valves.default.proportional, calibrated on 001 Table 2); a
    # larger inlet would make the tip chamber's pressure mode too stiff for the 1 ms RK4 step
    # (EGripperPlant constructor check).
    inlet_area_m2: 6.0e-6
    dead_volume_m3: 0.5e-6           # embedded tube + fitting (~1 mm bore x 0.3 m + fitting)
    # J, C: 001 prints J = 0.025-0.048 kg m^2, C = 0.1 N m s/rad, inconsistent with its own
    # Table 2 (natural periods of seconds with the ~1 N m/rad chamber stiffness). Physical
    # estimates instead: segment mass = silicone wall (1100 kg/m^3, wall cross-section 403/495/
    # 597 mm^2) + PLA endoskeleton strip (1240 kg/m^3, (2r+2t) x 3 mm) = 31.7 / 41.8 / 53.8 g.
    # A segment bending at constant curvature has J_self = m L^2 / 20; the distal segments ride
    # on it as rigid bodies at lever (L_j/2 + distance of their centroid):
    #   J_1 = m1 L1^2/20 = 4.8e-6; J_2 = m2 L2^2/20 + m1 ((L2+L1)/2)^2 + m1 L1^2/12 = 1.2e-4;
    #   J_3 = ... = 6.5e-4 kg m^2.
    # C_j = 2 sqrt(k_j J_j) (critical damping at the small-angle stiffness k_j = dM_theta/dtheta
    # = 0.86 / 1.24 / 1.72 N m/rad): soft silicone fingers settle without visible overshoot.
    inertia_kg_m2: 4.8e-6
    damping_nm_s_rad: 4.1e-3
  s2:                                # middle
    radius_m: 14.0e-3
    height_m: 11.0e-3
    length_m: 60.0e-3                # 5 joints x 12 mm
    wall_thickness_m: 6.5e-3
    inlet_area_m2: 6.0e-6
    dead_volume_m3: 0.5e-6
    inertia_kg_m2: 1.2e-4
    damping_nm_s_rad: 2.4e-2
  s3:                                # root
    radius_m: 16.0e-3
    height_m: 12.0e-3
    length_m: 65.0e-3                # 5 joints x 13 mm
    wall_thickness_m: 7.0e-3
    inlet_area_m2: 6.0e-6
    dead_volume_m3: 0.5e-6
    inertia_kg_m2: 6.5e-4
    damping_nm_s_rad: 6.7e-2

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
  # Orifice (and ISO 6358) law linearised above this pressure ratio: a laminar regime for
  # |dp| < 1 % of the upstream pressure (Simscape uses 0.999). 0.99 keeps the steepest slope of
  # the flow law (and so the pressure eigenvalue of the tip chamber behind its wide inlet) at a
  # third of the 0.999 value, inside the 1 ms RK4 step (EGripperPlant constructor check).
  laminar_ratio: 0.99

load_cylinder:
  # Loading cylinder of 001 Fig. 13 (item 12). Bore not given: 32 mm, a standard ISO 15552 size;
  # 35 N (the largest grip force, 001 Sec. 4.3.1) needs only 44 kPa on it.
  bore_m: 32.0e-3
  dead_volume_m3: 2.0e-5             # cylinder chamber at rest + hose
  inlet_area_m2: 2.0e-6              # hose/fittings; the throttle valve (item 9) is in the valve

integration:
  # Fixed RK4 substeps, chosen per step from the state (EGripperPlant.substep_now_s): substep_s
  # while no contact point is within contact_margin_m of the sphere, contact_substep_s near and in
  # contact (absent = substep_s). The four hoses (regulator outlet volumes, modes of -1.3e3 to
  # -3.0e3 1/s: RK4 alone is stable below ~0.93 ms for them) take exponential time differencing
  # within each substep (ETDRK4, Cox and Matthews 2002: integrators.etdrk4_step), so the
  # substep is bound by the contact mechanics (RK4 stable to 1.59-1.73 ms there) and the tip
  # chambers (EGripperPlant constructor check: 1.51 of the 1.6 accepted at this step). 10/7 ms:
  # seven substeps per 10 ms tick (session 10; 1 ms with RK4 on the hoses before). Error bound,
  # against the same model at step / 10 over the demo's sphere grasp and load test
  # (soft-gripper benchmark, plant_angle_error_rad): 3.5e-4 rad on every joint angle at the
  # 50 Hz control period, with start_substeps 2 below and the bristles' 2 ms relaxation
  # (config/egripper_mechanics.yaml), at all 21 friction coefficients within +-0.5 % of the
  # calibrated one (session 13; without them the load test's breakaway at 16.5 s started early:
  # 1.03-1.15e-3 rad at 10 of 21 on session 12's calibration, bench/plant_accuracy_scan.py).
  # The largest error left is the grasp's valve switch at 3.98 s, first order in the step.
  # 1 ms with RK4 on the hoses: 1.7e-4 rad at 10 ms ticks; 10/6 ms: 2.5e-2 rad, the load test's
  # contact past its stability. On the stiffest case, a 150 kPa step grasp, grip capacity and
  # segment angles against a 4x finer step: test_egripper_plant.py asserts 0.3 %.
  # The calibrated quantities are claimed to 10 %.
  substep_s: 1.4285714285714286e-3  # 10 ms / 7
  hose_exponential: true
  # The first substep of every plant step (a drive segment: the valves' set points change at its
  # start, at nearly every 20 ms tick) in this many equal parts. A set-point change opens or
  # closes a regulator's main stage within that substep; ETDRK4 takes the hose's linear part
  # exactly but not the opening's change inside the substep: ~1 kPa of hose error in the first
  # substep, ~0.13 N on the loading cylinder, which started the load test's breakaway at 16.5 s
  # early (1.14e-3 rad; split in 2: 3.5e-4, +7 % RK4 steps; session 13, docs/PERFORMANCE.md).
  start_substeps: 2
  contact_margin_m: 0.005

# Contact/object/rig parameters: keys and provenance owned by models/contact.py
# (MechanicsParams, provenance in config/egripper_mechanics.yaml). Missing keys = defaults.
mechanics: {}

valves:
  # Emulated bench valves (001 Fig. 9, 11, 13): proportional pressure valve -> 3/2 solenoid.
  default:
    proportional:
      supply_pressure_gauge_pa: 4.0e+5   # line behind the reducing valve (item 3); > 150 kPa
      max_setpoint_gauge_pa: 3.0e+5
      # main_stage: the plant integrates the regulator's main stage (ISO 6358 conductance from
      # the supply, relief to atmosphere, opening = clip((set - outlet) / band, 0, 1)), the hose
      # and the directional valve with the chambers (models/regulator.py). The main stage,
      # choked from the 400 kPa supply while it is open, is the flow restriction that carries
      # the response time (001 Sec. 4.2: "the flow resistance"): its conductance is CALIBRATED
      # on Table 2 (config/egripper_calibration.yaml, valves.p1/p2/p3).
      feed_model: main_stage
      time_constant_s: 5.0e-3            # setpoint filter of the valve electronics
      rate_limit_pa_s: .inf
      deadband_pa: 2.0e+2                # ~0.1 % of 0.3 MPa full scale, typical spec
      resolution_pa: 1.0e+2              # setpoint quantisation (12-bit of 0.4 MPa ~ 100 Pa)
      flow_area_m2: 2.0e-6               # used when sonic_conductance_m3_s_pa = 0 (ISO C = S / 5)
      exhaust_area_m2: 2.0e-6
      # ISO 6358 C of the main stage (and relief), 1e-9 m^3/(s Pa) = 0.1 dm^3/(s bar) ~ 30 l/min
      # ANR choked from 400 kPa: a miniature proportional regulator (SMC ITV00x0 / ITV10x0 lie
      # at 6 / 150 l/min). Nominal; the calibration scales it for p1-p3.
      sonic_conductance_m3_s_pa: 1.0e-9
      critical_ratio: 0.3                # ISO 6358 b, typical of a poppet main stage
      proportional_band_pa: 2.0e+3       # main stage fully open at 2 kPa below set
      spool_time_constant_s: 3.0e-3      # legacy port path only (line_regulator)
      # Regulator outlet + hose (6 mm OD / 4 mm ID, ~2 m) + manifold up to the directional
      # valve. With C, band and supply it sets the regulator loop's eigenvalue (~700 1/s).
      hose_volume_m3: 5.0e-5
    directional:
      # 001 Sec. 4.2: "the open response time of the directional valve can be ignored because it
      # is much shorter than that of the finger": a fast 3/2 solenoid (2-5 ms class), not fitted.
      switching_delay_s: 3.0e-3
      # a 3/2 solenoid of ~5 mm orifice (shared by the three chambers of a channel): wide, so
      # the chambers follow the hose and the main stage carries the response time
      flow_area_m2: 2.0e-5
      exhaust_area_m2: 2.0e-5
  p1: {}
  p2: {}
  p3: {}
  load:
    proportional:
      time_constant_s: 5.0e-2            # slow first-order loading ramp of 001 Sec. 4.3.1
      # the loading cylinder's own regulator: the former 2 mm^2 effective area (C = S / 5)
      sonic_conductance_m3_s_pa: 4.0e-9
