# Physical parameters of the DEA gripper plant (soft_gripper_ros.models.dea_plant.DEAGripperParams,
# one finger: soft_gripper_ros.models.dea.DEAFingerParams). Source paper:
# /work/shared/seeds/000_8ebb97c6a9db4847.txt (Ouyang et al. 2022, Micromachines 13, 2030), "000".
# SI units everywhere. The calibration (config/dea_calibration.yaml, same key paths) is merged on
# top by DEAGripperParams.from_yaml(path, overrides): it sets finger.spring.bending_stiffness_n_m2
# only (fitted to the 2-layer 325 % finger at 5.4 kV, 12.51 mm). Everything else is given by the
# paper or chosen here with its reason. Keys starting with `source`/`note` are provenance text.
# Numbers use an explicit exponent sign (1.0e-3, 5.0e+3): PyYAML reads "1e-3" as a string.
finger:
  membrane:
    layers: 2                        # 000 Sec. 2.3.4 / 3.3: the gripper's fingers (2 layers)
    prestretch: 3.25                 # 000 Sec. 3.2.3: optimum "325 %" (lambda_p = 3.25)
    thickness_0_m: 1.0e-3            # 000 Sec. 2.1: VHB 4910, initial thickness 1 mm
    # Not in 000. VHB 4910: eps_r = 4.7 unstretched (3M data; Kofod et al. 2003), lower under
    # equibiaxial pre-stretch (Qiang, Chen, Li 2012, Smart Mater. Struct. 21 025006). 4.5 chosen.
    # With wrinkling on, the 5.4 kV bending does not depend on it (the electroded half is slack
    # there, see soft_gripper_ros/models/dea.py); it sets the capacitance and the wrinkle voltage.
    relative_permittivity: 4.5
    density_kg_m3: 960.0             # not in 000: VHB 4910 datasheet value (3M), 0.96 g/cm^3
    # Eq. (7) viscous branch, not in 000 (000 Sec. 2.3 ignores viscoelasticity): one Maxwell
    # branch, neo-Hookean mu_B = 2 mu_0 (mu_0 = 15.9 kPa, the small-strain shear modulus of Table 1)
    # so that the instantaneous modulus is ~3x the long-term one, the order reported for VHB 4910
    # (e.g. Hong 2011; Foo, Cai, Koh, Suo 2012); eta = 4 mu_B tau with tau = 2 s, i.e. a creep time
    # eta / (2 mu_B) of 2 s inside the 0.1-100 s relaxation spectrum of VHB. Not fitted.
    viscous_shear_modulus_pa: 3.18e+4
    viscosity_pa_s: 1.272e+5
    ogden:                           # 000 Table 1 (3-term Ogden, COMSOL fit of VHB 4910)
      mu_pa: [2.494e+4, 5.734e+4, -5.740e+4]
      alpha: [1.2814, 3.0164, 3.0158]
  spring:
    free_length_m: 0.080             # 000 Sec. 2.3.2: 80 mm
    wire_diameter_m: 0.6e-3          # 000 Sec. 2.3.2: 0.6 mm
    # Not in 000 directly: one electrode covers half the circumference and is 20 mm wide
    # (000 Sec. 3.1 step 2 and Sec. 2.2, "half areas ... coated"), so the circumference is 40 mm:
    # D = 40 mm / pi (000 Eq. (2), lambda_2 L2 = pi R with R the outer diameter).
    outer_diameter_m: 12.732e-3
    compression_m: 0.030             # 000 Sec. 2.3.3 / 3.2.1: optimum 30 mm (range 20-40 mm)
    # Not in 000. Chosen from 000 Eq. (6) at U = 0 with Eq. (1)'s kinematics holding after the
    # release: the paper's optimal finger (2 layers, 325 %, 30 mm) keeps its wound length, i.e.
    # K c = n t0 L2 s_1(lambda_p) = 0.841 N -> K = 28.0 N/m (balanced_spring_rate_n_m; tested).
    # Check: with G = 81.7 GPa that is N_a = G d^4 / (8 D_m^3 K) = 26 active coils (pitch 3 mm,
    # solid length 16 mm < the 40 mm of the largest compression): a plausible spring.
    # SENSITIVE: the 1-layer predictions depend on it (see the DEA report of issue 9).
    axial_rate_n_m: 28.0
    # CALIBRATED (config/dea_calibration.yaml); nominal value only. B = the spring's equivalent
    # flexural rigidity at its wound length: the rotational stiffness of the coils under the
    # electrode is B / 35 mm and stays constant as the section lengthens (helical spring, Wahl).
    bending_stiffness_n_m2: 3.0e-4
    shear_modulus_pa: 81.7e+9        # music wire (Shigley, Table 10-5); for the coil count/mass
    density_kg_m3: 7850.0            # steel
  breakdown:
    # E_b(t) = strength_ref (t / thickness_ref)^exponent multilayer_factor^(layers - 1).
    # Not in 000 numerically. 000 Sec. 3.2.2: the breakdown voltage falls as the membrane gets
    # thinner and with 2 layers (carbon paste squeezed between them); the 2-layer 350 % finger was
    # limited by early breakdown, the others reached 5.4 kV. Chosen: exponent 1 (the simplest
    # strength that falls with the thickness), 200 MV/m at 100 um (the upper range of pre-stretched
    # VHB 4910 breakdown fields, ~100-220 MV/m; Kofod et al. 2003), multilayer factor 0.63: the
    # middle of the interval (0.52, 0.72) in which, with the model's 5.4 kV states, the 2-layer
    # 325 % finger survives 5.4 kV and the 2-layer 350 % one does not (the qualitative statements
    # above; no displacement is fitted by it). The 1-layer fingers survive 5.4 kV with >= 15 %
    # margin (1-layer 350 %: 15.7 %; 2-layer 325 %: 20 %).
    strength_ref_v_m: 200.0e+6
    thickness_ref_m: 100.0e-6
    exponent: 1.0
    multilayer_factor: 0.63
  electrode_length_m: 0.035          # 000 Sec. 3.1 step 2: electrode 35 mm long
  lever_length_m: 0.035              # delta = 35 mm tan(theta): 000's 12.51 mm <-> 19.66 deg
  # Not in 000: a printed/turned end cover of ~13 mm diameter. Finger mass = membrane 0.37 g +
  # spring 2.2 g + cap 1.0 g = 3.6 g; three fingers 10.8 g, under the 13.04 g gripper of 000 Sec.
  # 3.3 (which also holds the struts and nuts).
  end_cap_mass_kg: 1.0e-3
  # Not in 000: structural damping ratio of the two mechanical modes (the membrane's own loss is
  # the Eq. (7) branch). 0.2: a finger that rings for a few cycles, as thin VHB actuators do.
  damping_ratio: 0.2
  # Modelled: a slack membrane carries no compression (tension-field theory): a 50-70 um film
  # across the ~1.3 mm coil gap buckles under ~1 kPa. Without it the electroded half would carry
  # -100 to -230 kPa at 5.4 kV; that solid finger reaches 12.51 mm mechanically but breaks down at
  # 5.29 kV with the breakdown law below (tested; soft_gripper_ros/models/dea.py "Wrinkling").
  wrinkling: true
gripper:
  palm_radius_m: 0.020               # not in 000 (Fig. 1b, adjustable): finger roots on a 20 mm circle
  finger_azimuth_deg: [0.0, 120.0, 240.0]   # 000 Sec. 2.1: fingers at 120 deg
  # A broken-down finger shorts its electrodes: 1 uS is 5.4 mA at 5.4 kV, far above the 50 uA
  # limit, so an amplifier model current-limits and trips on it.
  short_conductance_s: 1.0e-6
integration:
  substep_s: 1.0e-3                  # RK4; 0.25 ms gives the same step response to 1e-6 mm
