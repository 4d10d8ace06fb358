# Grasp mechanics of the E-Gripper load test (soft_gripper_ros/models/contact.py,
# MechanicsParams.from_dict). Included into config/egripper.yaml as its `mechanics:` section.
# Flat keys, SI units (angles in deg at this edge only). Every key is optional (missing -> the
# default in contact.py, which equals the value here); unknown keys and out-of-range values are
# rejected with the field name, value and allowed range.
# Paper: /work/shared/seeds/001_48d883bd2c40a80c.txt (Wu et al. 2019), cited as 001.
mechanics:
  # --- gripper geometry -----------------------------------------------------------------------
  # Radius of the finger-base circle. Not given in 001 (design value). 55 mm: the palm must be
  # smaller than the 90 mm sphere radius so the sphere seats on the palm face while the 35 deg
  # outward-tilted finger roots lie almost tangent to it (root gap ~4.6 mm when straight, see
  # skin/pad below). First-contact pressure sensitivity ~ +2-4 kPa per mm of palm radius
  # (bench/contact_sensitivity.py).
  palm_radius_m: 0.055
  # Angle between finger axis and palm axis, 001 Sec. 2.2.2 ("the angle between the axis of a
  # finger and that of the palm is 35 deg"), tilted outward (Fig. 4).
  finger_tilt_deg: 35.0
  # Height of the palm face (pad) above the finger-base plane. Not given in 001; 5 mm = a printed
  # palm plate with a rubber pad around the finger sockets (estimate).
  palm_pad_offset_m: 0.005
  # Hinge line (D-H chain, marker line) to the inner finger surface. 001 Fig. 1: the hinge sits
  # on the inner side under a silicone layer; 5 mm = endoskeleton half-rim + rubber (estimate).
  skin_thickness_m: 0.005
  # --- test object (001 Sec. 4.3.1: "an aluminous sphere of 180-mm diameter") ----------------
  # true: the sphere hangs in the loading rig (001 Fig. 13, the load test). false: no object on
  # the bench, the free-finger rig of the response-time test (001 Sec. 4.2, Fig. 11); the plant
  # can also switch it at run time (EGripperPlant.set_object_mounted).
  object_mounted: true
  sphere_diameter_m: 0.18
  # Hollow sphere: a solid 180 mm aluminium sphere weighs 8.2 kg, more than the 35 N (~3.5 kg)
  # maximum grip, so it could not be the gripped reference object of Fig. 14/15b. 2 mm is a
  # typical spun/pressed aluminium hollow-sphere wall -> 0.54 kg (5.3 N weight).
  sphere_shell_thickness_m: 0.002
  # Aluminium density [kg/m^3] (handbook value).
  sphere_density_kg_m3: 2700.0
  # --- normal contact: linear Hunt-Crossley penalty per contact point -------------------------
  # 31 points per finger (joint + link midpoint of each of the 15 links + fingertip). Stiffness
  # of a soft silicone skin patch: E ~ 0.2 MPa (Shore 10A, 001 Sec. 2.3.1) x patch 6 mm x 20 mm /
  # 5 mm thickness -> ~5e3 N/m (mm-scale indentation at a few N, as the soft skin really does).
  contact_stiffness_n_m: 5000.0
  # Hunt-Crossley damping factor: N = k d (1 + c d_dot). Restitution ~0.5 at 0.1 m/s impact
  # (c = 1.5 (1 - e) / v ~ 7 s/m) lowered to 2 s/m to keep the explicit RK4 substep
  # (config/egripper.yaml integration.substep_s, 0.5 ms) stable with light joint inertias.
  contact_damping_s_m: 2.0
  # Upper bound of the damping coefficient (normal and friction) per contact point. The tip
  # joints are light (5 J_1 ~ 2.4e-5 kg m^2 per joint, J_1 in config/egripper.yaml): the
  # explicit RK4 substep h stays stable while h * n_points * cap * lever^2 / J < ~2 (~5 points
  # in contact, lever ~ 30 mm, h = 0.5 ms -> cap < ~20 N s/m; set when the lumped tip segment
  # had J_1 and h = 1 ms: cap < ~2). Without it a fast tip impact diverges.
  damping_cap_n_s_m: 1.0
  # Palm face: rigid printed plate behind a thin pad (estimate); damping ~0.9 of critical for
  # the 0.54 kg sphere (2 sqrt(k m) = 330 N s/m).
  palm_stiffness_n_m: 100000.0
  palm_damping_n_s_m: 300.0
  # --- friction along the sphere surface (elasto-plastic bristles, Dupont et al. 2002) --------
  # CALIBRATED on the 150 kPa / 35 N point of 001 Fig. 14 by the lead's calibration command
  # (config/egripper_calibration.yaml overrides it). Physical default: silicone rubber on
  # clean aluminium, 0.6-1.0. Must be > 0 (frictionless: use a small value).
  mu_static: 0.8
  # Kinetic coefficient (silicone sliding is ~20-30 % below static).
  mu_kinetic: 0.6
  # Stribeck velocity: the transition from static to kinetic friction (typical 1-10 mm/s).
  stribeck_velocity_m_s: 0.005
  # Pre-sliding (stick) compliance: tangential stiffness per point = N / this, i.e. full static
  # friction after mu_static x 1 mm of elastic shear of the soft skin (shear modulus ~E/3).
  stick_displacement_m: 0.001
  # Purely elastic bristle range (no creep under a static pull) as a fraction of
  # mu_kinetic * stick_displacement_m (Dupont's z_ba).
  breakaway_ratio: 0.8
  # Bristle damping: friction = N (z / stick + this * dz/dt); ~2 ms relative time constant.
  friction_damping_s_m: 2.0
  # Bristle reset time constant out of contact, and of the relaxation of a deflection beyond the
  # Coulomb limit (numerical: a regularisation of that limit, fast vs the ~3 ms tip contact
  # oscillation). 2 ms (session 13; 1 ms before): with the plant's 10/7 ms RK4 substep
  # (config/egripper.yaml integration) a 1 ms relaxation is shorter than one substep (h/tau =
  # 1.43: RK4's factor 0.27 per substep against the exact 0.24), and that error in the bristles
  # beyond the limit, with the first substep's hose error (integration.start_substeps), moved the
  # load test's breakaway at 16.5 s: 1.03-1.15e-3 rad against step / 10 at 10 of 21 friction
  # coefficients within +-0.5 % of session 12's calibrated one; at 2 ms (h/tau 0.71) with the
  # split first substep 3.5e-4 at all 21 (bench/plant_accuracy_scan.py). It lowers the grip
  # capacity of a 150 kPa step grasp by ~6 % (32.9 -> 31.0 N), which the friction fit takes up
  # (mu_static 0.7225 -> 0.7159 for the paper's 35 N; docs/PERFORMANCE.md, session 13).
  bristle_relax_time_s: 0.002
  # --- loading rig (001 Fig. 13: tension sensor + cylinder below the sphere) ------------------
  # Below this pull the rig holds the sphere at the seat (or brings it back); above it, the
  # sphere is free. 2 N: above the tension-sensor noise of a JHBM 10 kg cell, well below the
  # 35 N of interest.
  rig_release_force_n: 2.0
  # The rod pulls through a throttle (001 Fig. 13 lists a throttle valve, item 9, in the loading
  # circuit without saying where; assumed here as a meter-out speed control on the cylinder), so
  # a moving rod is a damper: the sensor carries pull - this * slip velocity. 300 N s/m lowers a
  # sphere nothing holds at (5.3 N + pull) / 300 ~ 25-135 mm/s for pulls of 2-35 N (a slow
  # throttled stroke) and stays well inside the explicit-RK4 limit (damping / mass x substep =
  # 0.28 at 0.5 ms). Estimate; 0 = an ideal force source (what the rig was before).
  rig_damping_n_s_m: 300.0
  # Slip beyond which the sphere has left the grip ("separated from the gripper and moved
  # downward", 001 Sec. 4.3.1); it then rests on the rig and the tension line is slack.
  release_slip_m: 0.02
  # Speed of the cylinder lifting the sphere back to the seat between pressure steps (estimate).
  reseat_speed_m_s: 0.05
  # Seat capture distance: reseat slows down inside it; the separation latch resets in it.
  seat_tolerance_m: 0.001
  # First-order servo of the rig-driven motion and of the separation latch (numerical; fast vs
  # the 10 kPa pressure steps, >= 4 RK4 substeps of 0.5 ms).
  rig_time_constant_s: 0.002
  latch_time_constant_s: 0.001
