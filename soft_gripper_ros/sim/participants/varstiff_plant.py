"""The variable-stiffness finger on the bench (002_355e6b7c7f7f9547.txt): valve drives in, physics out.

Physics: :class:`soft_gripper_ros.models.varstiff.VarStiffPlant` (bending J theta'' + C theta' =
M_a(Pa) - M_e(theta) + M_lock + M_contact - M_ext, the jamming lock of 002 Sec. 5, the load test
of Sec. 7.3), here coupled to the bench's valves and integrated with them in one RK4 loop:

* the actuator chamber fills through the proportional pressure valve + directional valve of the
  valve bank (``/_bench/valve_drive``, the E-Gripper bench's :class:`ValveBank` as is): the
  regulator's main stage, relief and outlet hose of :mod:`soft_gripper_ros.models.regulator`
  are integrated with the chamber; charged, the chamber fills from the hose, vented, it empties
  to atmosphere, through the plant's actuator inlet (the directional valve's 20 mm^2 path in
  series with the 1 mm^2 inlet is 0.1 % wider than the inlet alone: neglected);
* the particle cavity through the vacuum channel (``/_bench/vacuum_drive``,
  :mod:`soft_gripper_ros.devices.vacuum`: pump path, bleed and the outlet line integrated here
  likewise), through the plant's vacuum inlet;
* the 4 fingers of 002 Fig. 12 are identical and symmetric: one finger is integrated, the load
  moment is the held mass's m g lever / n_f (:class:`LoadParams`).

Inputs: the two drives (same tick), ``/rig/module_attached`` (Bool: the Velcro-attached jamming
module on = variable-stiffness gripper, off = general gripper, 002 Fig. 12a/b; the model's two
configurations), ``/rig/container`` (Bool: the container of the load test between the fingers,
at ``load.contact_pressure_pa``'s free angle), ``/rig/mass_kg`` (Float64: mass in the container
[kg]; once the container is lost it falls, and is released by a new ``/rig/container`` true),
``/rig/probe_moment_nm`` (Float64: an opening test moment on the finger [N m], the stiffness
test of 002 Eq. (16)).

Outputs (stamped with the tick's simulated time, frame ``palm``): ``/varstiff/joint_states``
(JointState ``finger``: bending angle [rad], rate [rad/s], effort = squeeze on the container
[N m]), ``/varstiff/state`` (Float64MultiArray, labelled: gauge pressures of the actuator,
cavity and both lines [Pa], bending angle [rad], model stiffness K(Pa, Pv) of 002 Eq. (29)/(31)
[N m/rad], lock moment and capacity [N m], jammed, module_attached), ``/varstiff/load``
(labelled: container, mass [kg], load moment [N m], contact moment [N m], held, detached) and
``/_bench/varstiff_truth`` (same tick, internal: the absolute chamber pressures the transducers
see, :class:`VarStiffTruth`).

For the 3-D view (:mod:`soft_gripper_ros.sim.participants.shape_view`), every
``centerline_every_ticks`` (0.04 s on the 10 ms tick): ``/varstiff/centerline`` (PoseArray,
palm frame [m], finger-major: ``centerline_points`` points from root to tip of each of the
``load.n_fingers`` identical fingers, :func:`finger_centerlines_m`) and
``/varstiff/container_pose`` (PoseStamped: the load-test container's centre, nan while there is
none or once it is lost, :func:`container_centre_m`). The fingers hang from the palm (z = 0)
along -z at ``mount_radius_m`` from the gripper axis, evenly spaced in azimuth, and bend towards
the axis (the fabric, their neutral axis, faces the object).

:class:`VarStiffSensors` (a participant in this file; ``bench_sensors`` is the E-Gripper's):
pressure transducers on the actuator and on the cavity (``/sensors/pressure/<ch>``, absolute Pa,
the E-Gripper bench's message and device class).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from soft_gripper_ros.devices.noise import make_generator
from soft_gripper_ros.devices.sensors import PressureTransducer, PressureTransducerConfig
from soft_gripper_ros.devices.vacuum import VacuumDrive
from soft_gripper_ros.models import varstiff_kernel as VK
from soft_gripper_ros.models.constants import (
    KAPPA_AIR,
    KAPPA_CRITICAL_PRESSURE_RATIO,
    P_ATM_PA,
    R_AIR_J_PER_KG_K,
    T_SOURCE_K,
    ModelError,
)
from soft_gripper_ros.models.integrators import rk4_step, substeps
from soft_gripper_ros.models.pneumatics import (
    _EXP_A,
    _EXP_B,
    _MASS_FLOW_COEFF,
    _PHI_LAMINAR,
    DEFAULT_LAMINAR_RATIO,
)
from soft_gripper_ros.models.regulator import ISO6358_SCALE, ValveDrive
from soft_gripper_ros.models.varstiff import (
    MIN_STRETCH,
    VarStiffParams,
    VarStiffPlant,
    centerline_m,
)
from soft_gripper_ros.sim.participants.base import Participant, TickInfo
from soft_gripper_ros.sim.participants.bench_sensors import pressure_topic
from soft_gripper_ros.sim.participants.common import DIAGNOSTICS_TOPIC, diagnostics
from soft_gripper_ros.sim.participants.ports import (
    Joints,
    LabelledArray,
    Points,
    PortKind,
    PortSpec,
    PressureSample,
    Published,
    TickInputs,
    Timing,
)
from soft_gripper_ros.sim.participants.vacuum_valve import VACUUM_DRIVE_TOPIC, VacuumSchedule
from soft_gripper_ros.sim.participants.valve_bank import DRIVE_TOPIC, drive_input

JOINT_STATES_TOPIC = "/varstiff/joint_states"
STATE_TOPIC = "/varstiff/state"
LOAD_TOPIC = "/varstiff/load"
TRUTH_TOPIC = "/_bench/varstiff_truth"
CENTERLINE_TOPIC = "/varstiff/centerline"
CONTAINER_POSE_TOPIC = "/varstiff/container_pose"
MODULE_TOPIC = "/rig/module_attached"
CONTAINER_TOPIC = "/rig/container"
MASS_TOPIC = "/rig/mass_kg"
PROBE_TOPIC = "/rig/probe_moment_nm"
JOINT_NAMES = ("finger",)
STATE_LABELS = (
    "actuator_pressure_pa",
    "cavity_pressure_pa",
    "actuator_line_pa",
    "vacuum_line_pa",
    "bending_angle_rad",
    "stiffness_nm_rad",
    "lock_moment_nm",
    "lock_capacity_nm",
    "jammed",
    "module_attached",
)
"""Labels of ``/varstiff/state`` (pressures gauge [Pa])."""
LOAD_LABELS = (
    "container",
    "mass_kg",
    "load_moment_nm",
    "contact_moment_nm",
    "held",
    "detached",
)
"""Labels of ``/varstiff/load``."""

MOUNT_RADIUS_M: float = 0.10
"""Distance of each finger's root from the gripper axis [m]. 002 Fig. 12 gives no palm
dimension: chosen so that the free fingers at the sequences' 60 kPa (54.6 deg, tips 88 mm
towards the axis) stop short of the axis instead of crossing (the model has no finger-finger
contact), and the fingers touching the container at the general gripper's 20 kPa contact angle
(tips 43 mm in) hold a ~113 mm container (the view's only use of it)."""
CENTERLINE_PERIOD_S: float = 0.04
"""Default period of the view topics [s] (25 Hz)."""
CENTERLINE_POINTS: int = 21
"""Points per finger on ``/varstiff/centerline``."""
CONTAINER_HEIGHT_M: float = 0.06
"""Drawn height of the load-test container [m] (002 Fig. 20 shows a cup; not given: chosen)."""

_KRT = KAPPA_AIR * R_AIR_J_PER_KG_K * T_SOURCE_K
_MODES = {False: "general", True: "variable_stiffness"}
_LAMINAR = DEFAULT_LAMINAR_RATIO


def orifice_flow_kg_s(p_a: float, p_b: float, area_m2: float) -> float:
    """Scalar twin of :func:`pneumatics._orifice_kernel` (001_48d883bd2c40a80c.txt Eq. (21)-(22),
    signed mass flow a -> b [kg/s]); tested equal. The numpy kernel costs ~90 us per call on
    one element, this ~2 us: the plant's hot loop is scalar."""
    hi = max(p_a, p_b, 1.0e-9)
    sigma = min(p_a, p_b) / hi
    if sigma > _LAMINAR:
        phi = (_PHI_LAMINAR / (1.0 - _LAMINAR)) * (1.0 - sigma)
    else:
        log_s = math.log(max(sigma, KAPPA_CRITICAL_PRESSURE_RATIO))
        phi = math.sqrt(max(math.exp(_EXP_A * log_s) - math.exp(_EXP_B * log_s), 0.0))
    sign = 1.0 if p_a > p_b else (-1.0 if p_a < p_b else 0.0)
    return sign * area_m2 * _MASS_FLOW_COEFF * hi * phi


def iso6358_flow_scalar_kg_s(
    p_a: float, p_b: float, conductance_m3_s_pa: float, critical_ratio: float
) -> float:
    """Scalar twin of :func:`regulator.iso6358_flow_kg_s` (ISO 6358-1, laminar end as there),
    signed a -> b [kg/s]; tested equal."""
    hi = max(p_a, p_b, 1.0e-9)
    sigma = min(p_a, p_b) / hi
    b = critical_ratio
    if sigma > _LAMINAR:
        x_l = min(max((_LAMINAR - b) / (1.0 - b), 0.0), 1.0)
        f = math.sqrt(1.0 - x_l * x_l) * (1.0 - sigma) / (1.0 - _LAMINAR)
    else:
        x = min(max((sigma - b) / (1.0 - b), 0.0), 1.0)
        f = math.sqrt(1.0 - x * x)
    sign = 1.0 if p_a > p_b else (-1.0 if p_a < p_b else 0.0)
    return sign * conductance_m3_s_pa * ISO6358_SCALE * hi * f


def openings(
    set_pa: float, outlet_pa: float, band_pa: float, offset_pa: float
) -> tuple[float, float]:
    """Scalar twin of :func:`regulator.regulator_openings`: (opening towards the set pressure
    from above it, ... from below) = (supply, relief) of a pressure regulator."""
    err = set_pa - outlet_pa
    return min(max(err / band_pa, 0.0), 1.0), min(max((-err - offset_pa) / band_pa, 0.0), 1.0)


def finger_azimuths_rad(n_fingers: int) -> NDArray[np.float64]:
    """Azimuth of each finger's root about the gripper axis [rad], shape (n_fingers,): evenly
    spaced from +x (002 Fig. 12's four fingers at 90 deg)."""
    return 2.0 * math.pi * np.arange(int(n_fingers)) / int(n_fingers)


def finger_centerlines_m(
    theta_rad: float,
    length_m: float,
    n_fingers: int,
    mount_radius_m: float = MOUNT_RADIUS_M,
    n_points: int = CENTERLINE_POINTS,
) -> NDArray[np.float64]:
    """The fingers' neutral lines in the palm frame [m], shape (n_fingers * n_points, 3),
    finger-major, root first.

    Each finger is the constant-curvature arc of :func:`models.varstiff.centerline_m` (002
    Sec. 4: constant curvature theta / L0, the fibre stretch 1 + y theta / L0 of 002 Eq.
    (3)-(4)): axial a(s) = (L0/theta) sin(theta s), lateral b(s) = (L0/theta)(1 - cos(theta
    s)), s in [0, 1]. Finger i's root is at r (cos phi_i, sin phi_i, 0); it hangs along -z and
    bends towards the axis: p(s) = root - a(s) e_z - b(s) (cos phi_i, sin phi_i, 0).

    :param theta_rad: bending angle of every finger [rad] (the fingers are identical).
    :param length_m: L0 [m].
    :param n_fingers: fingers around the palm.
    :param mount_radius_m: root distance from the axis [m].
    :param n_points: points per finger (>= 2).
    """
    line = centerline_m(theta_rad, length_m, n_points)  # (n, 2): axial, lateral
    out = []
    for phi in finger_azimuths_rad(n_fingers):
        radial = np.array([math.cos(phi), math.sin(phi), 0.0])
        root = mount_radius_m * radial
        pts = root - line[:, 0:1] * np.array([0.0, 0.0, 1.0]) - line[:, 1:2] * radial
        out.append(pts)
    return np.vstack(out)


def container_centre_m(
    contact_angle_rad: float, length_m: float, n_points: int = CENTERLINE_POINTS
) -> tuple[float, float, float]:
    """Centre of the load-test container in the palm frame [m]: on the gripper axis at the
    depth of the fingertips at the contact angle theta_c (where :class:`VarStiffPlant` puts the
    container, 002 Sec. 7.3)."""
    axial = float(centerline_m(contact_angle_rad, length_m, n_points)[-1, 0])
    return (0.0, 0.0, -axial)


def container_diameter_m(
    contact_angle_rad: float, length_m: float, mount_radius_m: float = MOUNT_RADIUS_M
) -> float:
    """Diameter of the container the fingertips touch at theta_c [m] (the view's size)."""
    lateral = float(centerline_m(contact_angle_rad, length_m, 2)[-1, 1])
    return 2.0 * max(mount_radius_m - lateral, 0.0)


def varstiff_shape_view_section(
    params: VarStiffParams,
    period_s: float = CENTERLINE_PERIOD_S,
    mount_radius_m: float = MOUNT_RADIUS_M,
) -> dict[str, Any]:
    """The ``shape_view:`` section of the variable-stiffness bench (palm frame): the fingers of
    ``/varstiff/centerline``, the container of ``/varstiff/container_pose`` as an upright
    cylinder of :func:`container_diameter_m` (general gripper, 002 Fig. 12a), a palm disc
    reaching past the roots."""
    general = VarStiffPlant(params.with_mode("general"))
    d = container_diameter_m(general.contact_angle_rad, params.geometry.length_m, mount_radius_m)
    return {
        "frame_id": "palm",
        "period_s": float(period_s),
        "centerlines": [
            {
                "topic": CENTERLINE_TOPIC,
                "timing": "next_tick",
                "fingers": [f"f{i}" for i in range(params.load.n_fingers)],
            }
        ],
        "object": {
            "topic": CONTAINER_POSE_TOPIC,
            "timing": "next_tick",
            "shape": "cylinder",
            "size_m": [d, d, CONTAINER_HEIGHT_M],
        },
        "palm": {"radius_m": mount_radius_m + params.geometry.chamber_radius_m},
    }


@dataclass(frozen=True)
class VarStiffTruth:
    """What the transducers see, one value per tick (the ``/_bench/varstiff_truth`` payload).

    :param pressure_pa: absolute pressure per channel [Pa] (actuator chamber, cavity).
    """

    pressure_pa: dict[str, float]

    def wire(self) -> VarStiffTruth:
        return self

    def to_array(self) -> LabelledArray:
        return LabelledArray(
            tuple(f"pressure_pa.{ch}" for ch in self.pressure_pa),
            tuple(float(v) for v in self.pressure_pa.values()),
        )

    @staticmethod
    def from_array(array: LabelledArray) -> VarStiffTruth:
        return VarStiffTruth({n.split(".", 1)[1]: v for n, v in array.as_dict().items()})


class VarStiffRig:
    """The finger, its two lines and the load rig, integrated together (module doc).

    State y (7,): the :class:`VarStiffPlant` state (actuator and cavity absolute pressure [Pa],
    theta [rad], omega [rad/s], lock moment [N m]), then the actuator regulator's outlet hose
    and the vacuum regulator's outlet line, absolute [Pa].

    :param params: the finger (its ``mode`` is the initial module state).
    :param substep_s: RK4 substep [s] (default ``params.dynamics.substep_s``).
    """

    def __init__(self, params: VarStiffParams, substep_s: float | None = None) -> None:
        self.plants = {mode: VarStiffPlant(params.with_mode(mode)) for mode in _MODES.values()}
        self.module_attached = params.mode == "variable_stiffness"
        self.substep_s = float(substep_s or params.dynamics.substep_s)
        if not 0.0 < self.substep_s <= 0.01:
            raise ModelError(f"substep_s={self.substep_s} must be in (0, 0.01] s")
        d, g, m = params.dynamics, params.geometry, params.module
        self._inlet_a = float(d.actuator_inlet_area_m2)
        self._inlet_v = float(d.vacuum_inlet_area_m2)
        # the chamber volumes of VarStiffPlant: actuator A L0 + S_a theta + dead volume, cavity
        # air porosity 2 r0 b2 L0 + dead volume (the particles fill the rest)
        self._v0_a = g.chamber_area_m2 * g.length_m + d.actuator_dead_volume_m3
        self._v_cav = (
            m.porosity * 2.0 * g.chamber_radius_m * m.cavity_height_m * g.length_m
            + d.vacuum_dead_volume_m3
        )
        self.y = np.array([*VarStiffPlant.initial_state(), P_ATM_PA, P_ATM_PA])
        self.t_s = 0.0
        self.valve: ValveDrive = ValveDrive.closed()
        self.vacuum: VacuumDrive | None = None
        self.container = False
        self.mass_kg = 0.0
        self.gripped = False
        """The finger has squeezed the container since it was put in (only a gripped container
        can be lost: before, the open finger is simply not holding it yet)."""
        self.dropped = False
        """The container was lost: its mass no longer loads the finger."""
        self.probe_nm = 0.0
        self._k_modes = {mode: self._kernel_mode(p) for mode, p in self.plants.items()}
        self._k_rig = self._kernel_constants()
        # load (or compile) the kernel now, not inside the first tick (a zero step)
        VK.integrate(self.y.copy(), 0.0, self.substep_s, *self._k_modes["general"],
                     self._k_rig, np.zeros(4, dtype=np.int64), np.zeros(1))  # fmt: skip

    @property
    def plant(self) -> VarStiffPlant:
        """The model of the current configuration."""
        return self.plants[_MODES[self.module_attached]]

    # -- rig ------------------------------------------------------------------------------
    def set_module(self, attached: bool) -> None:
        """Attach / detach the jamming module (the state carries over; the lock is released)."""
        attached = bool(attached)
        if attached != self.module_attached:
            self.module_attached = attached
            self.y[4] = 0.0
            self.plant.set_container(self.container and not self.dropped)

    def set_container(self, present: bool) -> None:
        """Container in (a fresh load test: nothing dropped) or out."""
        self.container = bool(present)
        if self.container:
            self.dropped = False
            self.gripped = False
        self.plant.set_container(self.container)

    def load_moment_nm(self) -> float:
        """Opening moment on the finger now [N m]: held mass (until dropped) + probe."""
        held = self.container and self.gripped and not self.dropped and self.mass_kg > 0.0
        mass = self.plant.mass_to_moment_nm(self.mass_kg) if held else 0.0
        return mass + self.probe_nm

    # -- dynamics -------------------------------------------------------------------------
    def derivatives(self, t_s: float, y: NDArray[np.float64]) -> NDArray[np.float64]:
        """dy/dt (module doc; drives held).

        The finger's part is :meth:`VarStiffPlant.derivatives` with the line pressures of the
        valves (tested equal to it), in scalar arithmetic: the numpy version costs ~0.3 ms per
        call on this 5-state system, 40 calls per tick.
        """
        del t_s
        plant = self.plant
        st = plant.statics
        dyn = plant.params.dynamics
        p_a, p_v, theta, omega, lock_raw = (float(v) for v in y[:5])
        hose_a, hose_v = float(y[5]), float(y[6])
        d, v = self.valve, self.vacuum
        line_a = hose_a if d.charge else P_ATM_PA
        connected = v is not None and v.connected
        line_v = hose_v if connected else P_ATM_PA
        # mechanics: VarStiffPlant.derivatives
        x = y[:5]
        cap = plant.lock_capacity_nm(x)
        lock = min(max(lock_raw, -cap), cap)
        moment = st.pressure_moment_nm(p_a - P_ATM_PA) - float(st.elastic_moment_nm(theta))
        moment += lock + plant.contact_moment_nm(x) - self.load_moment_nm()
        alpha = (moment - dyn.damping_nm_s_rad * omega) / dyn.inertia_kg_m2
        dlock = -cap / dyn.lock_rotation_rad * omega if cap > 0.0 else -lock_raw / dyn.substep_s
        if cap > 0.0 and abs(lock) >= cap and dlock * lock > 0.0:
            dlock = 0.0
        flow_a = orifice_flow_kg_s(line_a, p_a, self._inlet_a)
        flow_v = orifice_flow_kg_s(line_v, p_v, self._inlet_v)
        volume_a = self._v0_a + st.air_moment_m3 * theta
        dp_a = KAPPA_AIR * (R_AIR_J_PER_KG_K * T_SOURCE_K * flow_a - p_a * st.air_moment_m3 * omega)
        dp_a /= volume_a
        dp_v = _KRT * flow_v / self._v_cav
        # actuator regulator: main stage + relief on the hose (models/regulator.py), the draw
        supply_open, relief_open = openings(
            d.set_pressure_pa, hose_a, d.proportional_band_pa, d.relief_offset_pa
        )
        main = supply_open * iso6358_flow_scalar_kg_s(
            d.supply_pressure_pa, hose_a, d.main_conductance_m3_s_pa, d.critical_ratio
        )
        relief = relief_open * iso6358_flow_scalar_kg_s(
            hose_a, P_ATM_PA, d.relief_conductance_m3_s_pa, d.critical_ratio
        )
        dhose_a = _KRT * (main - relief - (flow_a if d.charge else 0.0)) / d.hose_volume_m3
        if v is None:
            dhose_v = 0.0
        else:
            # vacuum regulator (devices/vacuum.py): bleed opens below set, pump path above
            bleed_open, pump_open = openings(
                v.set_pressure_pa, hose_v, v.proportional_band_pa, v.bleed_offset_pa
            )
            to_pump = pump_open * iso6358_flow_scalar_kg_s(
                hose_v, v.pump_pressure_pa, v.pump_conductance_m3_s_pa, v.critical_ratio
            )
            from_atm = bleed_open * iso6358_flow_scalar_kg_s(
                P_ATM_PA, hose_v, v.bleed_conductance_m3_s_pa, v.critical_ratio
            )
            dhose_v = _KRT * (from_atm - to_pump - (flow_v if connected else 0.0))
            dhose_v /= v.hose_volume_m3
        return np.array([dp_a, dp_v, omega, alpha, dlock, dhose_a, dhose_v])

    def _kernel_mode(self, plant: VarStiffPlant) -> tuple[NDArray, NDArray, NDArray]:
        """One mode's finger for :func:`~soft_gripper_ros.models.varstiff_kernel.integrate`:
        (mp, fibre height / L0, height x area per node)."""
        st = plant.statics
        p = st.params
        mp = np.zeros(VK.N_M)
        mp[VK.M_SA] = st.air_moment_m3
        mp[VK.M_L] = p.geometry.length_m
        mp[VK.M_MU] = p.shear_modulus_pa
        mp[VK.M_SERIES] = 1.0 if p.statics_form == "series" else 0.0
        mp[VK.M_FRICTION] = 0.0 if p.mode == "general" else 1.0
        mp[VK.M_ETA] = 1.0 if p.jamming_form == "paper" else p.module.friction_mobilisation
        mp[VK.M_B1] = p.module.bottom_wall_m
        mp[VK.M_B2] = p.module.cavity_height_m
        mp[VK.M_OFFSET] = st.module_offset_m
        mp[VK.M_R0] = p.geometry.chamber_radius_m
        mp[VK.M_FC] = p.module.friction_coefficient
        mp[VK.M_JAM] = plant.jam_onset_pa
        mp[VK.M_K_CONT] = plant.container_stiffness_nm_rad
        mp[VK.M_ANGLE] = plant.contact_angle_rad
        mp[VK.M_C_CONT] = plant._contact_damping  # noqa: SLF001 - the model's own constant
        mp[VK.M_DETACH] = p.load.detach_rotation_rad
        sec = st.section
        hl = np.ascontiguousarray(sec.height_m / p.geometry.length_m, dtype=np.float64)
        hw = np.ascontiguousarray(sec.height_m * sec.weight_m2, dtype=np.float64)
        return mp, hl, hw

    def _kernel_constants(self) -> NDArray[np.float64]:
        """The kernel's rig array (VK.R_* layout) with what never changes filled in: the lines'
        volumes and inlets, the gas and flow-law constants; :meth:`_kernel_rig` fills the rest
        before each step."""
        r = np.zeros(VK.N_R)
        r[VK.R_INLET_A] = self._inlet_a
        r[VK.R_INLET_V] = self._inlet_v
        r[VK.R_V0_A] = self._v0_a
        r[VK.R_V_CAV] = self._v_cav
        r[VK.R_RT] = R_AIR_J_PER_KG_K * T_SOURCE_K
        r[VK.R_KRT] = _KRT
        r[VK.R_LAM] = _LAMINAR
        r[VK.R_PHI_LAM] = _PHI_LAMINAR
        r[VK.R_EA] = _EXP_A
        r[VK.R_EB] = _EXP_B
        r[VK.R_COEFF] = _MASS_FLOW_COEFF
        r[VK.R_ISO] = ISO6358_SCALE
        r[VK.R_MIN_STRETCH] = MIN_STRETCH
        return r

    def _kernel_rig(self) -> NDArray[np.float64]:
        """The rig array with the drives, dynamics and load of the step about to run."""
        plant = self.plant
        dyn = plant.params.dynamics
        d, v = self.valve, self.vacuum
        r = self._k_rig
        r[VK.R_DAMP] = dyn.damping_nm_s_rad
        r[VK.R_INERTIA] = dyn.inertia_kg_m2
        r[VK.R_LOCK_ROT] = dyn.lock_rotation_rad
        r[VK.R_DYN_SUBSTEP] = dyn.substep_s
        r[VK.R_CHARGE] = 1.0 if d.charge else 0.0
        r[VK.R_SET] = d.set_pressure_pa
        r[VK.R_BAND] = d.proportional_band_pa
        r[VK.R_OFFSET] = d.relief_offset_pa
        r[VK.R_SUPPLY] = d.supply_pressure_pa
        r[VK.R_C_MAIN] = d.main_conductance_m3_s_pa
        r[VK.R_C_RELIEF] = d.relief_conductance_m3_s_pa
        r[VK.R_B] = d.critical_ratio
        r[VK.R_HOSE] = d.hose_volume_m3
        r[VK.R_VAC] = 0.0 if v is None else 1.0
        if v is not None:
            r[VK.R_CONNECTED] = 1.0 if v.connected else 0.0
            r[VK.R_V_SET] = v.set_pressure_pa
            r[VK.R_V_BAND] = v.proportional_band_pa
            r[VK.R_V_BLEED_OFFSET] = v.bleed_offset_pa
            r[VK.R_V_PUMP] = v.pump_pressure_pa
            r[VK.R_V_PUMP_C] = v.pump_conductance_m3_s_pa
            r[VK.R_V_BLEED_C] = v.bleed_conductance_m3_s_pa
            r[VK.R_V_B] = v.critical_ratio
            r[VK.R_V_HOSE] = v.hose_volume_m3
        r[VK.R_MASS_MOMENT] = plant.mass_to_moment_nm(self.mass_kg) if self.mass_kg > 0.0 else 0.0
        r[VK.R_PROBE] = self.probe_nm
        return r

    def step(self, dt_s: float) -> None:
        """Advance ``dt_s`` with the drives held (fixed RK4 substeps; lock clipped to its
        capacity after each, as :meth:`VarStiffPlant.step`); a container lost on the way drops
        its mass. One compiled call (:mod:`soft_gripper_ros.models.varstiff_kernel`, the
        arithmetic of :meth:`derivatives` and :meth:`step_python`, the reference)."""
        substeps(dt_s, self.substep_s)  # validates dt_s; the kernel splits it alike
        plant = self.plant
        mp, hl, hw = self._k_modes[_MODES[self.module_attached]]
        flags = np.array(
            [self.container, self.gripped, self.dropped, plant.container_present], dtype=np.int64
        )
        times = np.array([self.t_s])
        y = self.y.copy()
        VK.integrate(y, float(dt_s), self.substep_s, mp, hl, hw, self._kernel_rig(), flags, times)
        self.y = y
        self.t_s = float(times[0])
        self.gripped = bool(flags[VK.F_GRIPPED])
        if flags[VK.F_DROPPED] and not self.dropped:
            self.dropped = True
            plant.set_container(False)
        plant.set_state(self.y[:5])

    def step_python(self, dt_s: float) -> None:
        """:meth:`step` in Python (``rk4_step`` on :meth:`derivatives`): the reference the
        compiled step is tested against."""
        plant = self.plant
        for h in substeps(dt_s, self.substep_s):
            self.y = rk4_step(self.derivatives, self.t_s, self.y, h)
            cap = plant.lock_capacity_nm(self.y[:5])
            self.y[4] = min(max(self.y[4], -cap), cap)
            self.t_s += h
            if self.container and not self.dropped:
                plant.set_state(self.y[:5])
                if not self.gripped:
                    self.gripped = plant.contact_moment_nm(self.y[:5]) < 0.0
                elif plant.detached():
                    self.dropped = True
                    plant.set_container(False)
        plant.set_state(self.y[:5])

    def outputs(self) -> dict[str, float]:
        """Gauge pressures [Pa], angle, lock, contact and load values of the state now."""
        plant = self.plant
        plant.set_state(self.y[:5])
        out = plant.outputs()
        x = self.y[:5]
        out["actuator_line_pa"] = float(self.y[5] - P_ATM_PA)
        out["vacuum_line_pa"] = float(self.y[6] - P_ATM_PA)
        out["lock_capacity_nm"] = plant.lock_capacity_nm(x)
        out["jammed"] = float(out["lock_capacity_nm"] > 0.0)
        out["load_moment_nm"] = self.load_moment_nm()
        out["held"] = float(self.container and self.gripped and not self.dropped)
        out["detached"] = float(self.dropped)
        return out

    def stiffness_nm_rad(self) -> float:
        """Model rotational stiffness at the chamber pressures now [N m/rad], 002 Eq. (29)
        (module attached) or (31) (general); nan beyond the series limit point."""
        pa = max(float(self.y[0] - P_ATM_PA), 0.0)
        pv = min(float(self.y[1] - P_ATM_PA), 0.0)
        return self.plant.statics.stiffness_nm_rad(pa, pv)


class VarStiffPlantParticipant(Participant):
    """The variable-stiffness finger on the bench.

    :param params: the finger (model + calibration; ``mode`` = module attached at start).
    :param actuator_channel: valve-bank channel feeding the actuator.
    :param vacuum_channel: vacuum channel on the particle cavity.
    :param state_every_ticks: period of ``/varstiff/state`` [ticks].
    :param substep_s: RK4 substep [s] (default the model's).
    :param frame_id: frame of the joint state and the view topics.
    :param centerline_every_ticks: period of ``/varstiff/centerline`` and
        ``/varstiff/container_pose`` [ticks].
    :param mount_radius_m: finger root distance from the gripper axis [m] (module doc).
    :param centerline_points: points per finger (>= 2).
    """

    default_name = "varstiff_plant"

    def __init__(
        self,
        params: VarStiffParams,
        actuator_channel: str = "pa",
        vacuum_channel: str = "vac",
        state_every_ticks: int = 1,
        substep_s: float | None = None,
        frame_id: str = "palm",
        centerline_every_ticks: int = 4,
        mount_radius_m: float = MOUNT_RADIUS_M,
        centerline_points: int = CENTERLINE_POINTS,
    ) -> None:
        self.rig = VarStiffRig(params, substep_s)
        self.actuator_channel = actuator_channel
        self.vacuum_channel = vacuum_channel
        self._state_every = int(state_every_ticks)
        self.frame_id = frame_id
        if int(centerline_every_ticks) < 1:
            raise ModelError(f"centerline_every_ticks={centerline_every_ticks} must be >= 1")
        if not 0.0 <= float(mount_radius_m) <= 1.0:
            raise ModelError(f"mount_radius_m={mount_radius_m} must be in [0, 1] m")
        if not 2 <= int(centerline_points) <= 1000:
            raise ModelError(f"centerline_points={centerline_points} must be in [2, 1000]")
        self._centerline_every = int(centerline_every_ticks)
        self.mount_radius_m = float(mount_radius_m)
        self.centerline_points = int(centerline_points)
        self._length_m = float(params.geometry.length_m)
        self._n_fingers = int(params.load.n_fingers)
        self.last_outputs: dict[str, float] = {}

    def inputs(self) -> list[PortSpec]:
        return [
            drive_input(),
            PortSpec(
                VACUUM_DRIVE_TOPIC,
                PortKind.ARRAY,
                description="vacuum channel state",
                timing=Timing.SAME_TICK,
                required=True,
                value_type=VacuumSchedule,
            ),
            PortSpec(
                MODULE_TOPIC, PortKind.FLAG, description="jamming module attached", every_ticks=0
            ),
            PortSpec(
                CONTAINER_TOPIC, PortKind.FLAG, description="load-test container in", every_ticks=0
            ),
            PortSpec(MASS_TOPIC, PortKind.SCALAR, "kg", "mass in the container", every_ticks=0),
            PortSpec(PROBE_TOPIC, PortKind.SCALAR, "N m", "opening test moment", every_ticks=0),
        ]

    def outputs(self) -> list[PortSpec]:
        return [
            PortSpec(JOINT_STATES_TOPIC, PortKind.JOINTS, "rad, rad/s, N m", "bending angle"),
            PortSpec(
                STATE_TOPIC,
                PortKind.ARRAY,
                "Pa gauge, rad, N m/rad, N m",
                every_ticks=self._state_every,
            ),
            PortSpec(LOAD_TOPIC, PortKind.ARRAY, "kg, N m", "load test"),
            PortSpec(
                CENTERLINE_TOPIC,
                PortKind.POINTS,
                "m",
                "finger centerlines, palm frame, finger-major",
                every_ticks=self._centerline_every,
            ),
            PortSpec(
                CONTAINER_POSE_TOPIC,
                PortKind.POINT,
                "m",
                "load-test container centre (nan: none)",
                every_ticks=self._centerline_every,
            ),
            PortSpec(
                TRUTH_TOPIC,
                PortKind.ARRAY,
                description="instrument truth",
                timing=Timing.SAME_TICK,
                value_type=VarStiffTruth,
            ),
        ]

    def _segments(self, valve: Any, vacuum: Any) -> list[tuple[float, ValveDrive, VacuumDrive]]:
        """Merge the two schedules of a tick into segments with both drives held."""
        vs = [(d, drives[self.actuator_channel]) for d, drives in valve.segments]
        ws = [(d, drives[self.vacuum_channel]) for d, drives in vacuum.segments]
        if sum(d for d, _ in vs) <= 0.0:
            return [(0.0, vs[-1][1], ws[-1][1])]
        out = []
        i = j = 0
        left_v, left_w = vs[0][0], ws[0][0]
        while i < len(vs) and j < len(ws):
            h = min(left_v, left_w)
            if h > 0.0:
                out.append((h, vs[i][1], ws[j][1]))
            left_v -= h
            left_w -= h
            if left_v <= 1e-12:
                i += 1
                left_v = vs[i][0] if i < len(vs) else 0.0
            if left_w <= 1e-12:
                j += 1
                left_w = ws[j][0] if j < len(ws) else 0.0
        return out

    def step(self, tick: TickInfo, inputs: TickInputs) -> list[Published]:
        rig = self.rig
        valve = vacuum = None
        for topic, value in inputs.values:
            if topic == DRIVE_TOPIC:
                valve = value
            elif topic == VACUUM_DRIVE_TOPIC:
                vacuum = value
            elif topic == MODULE_TOPIC:
                rig.set_module(bool(value))
            elif topic == CONTAINER_TOPIC:
                rig.set_container(bool(value))
            elif topic == MASS_TOPIC:
                rig.mass_kg = max(0.0, float(value))
            elif topic == PROBE_TOPIC:
                rig.probe_nm = float(value)
        if valve is not None and vacuum is not None:
            for duration_s, drive, vdrive in self._segments(valve, vacuum):
                rig.valve, rig.vacuum = drive, vdrive
                if tick.index > 0 and duration_s > 0.0:
                    rig.step(duration_s)
        out = rig.outputs()
        self.last_outputs = out
        stamp, k = tick.stamp_ns, tick.index
        pubs = [
            Published(
                JOINT_STATES_TOPIC,
                Joints(
                    stamp,
                    self.frame_id,
                    JOINT_NAMES,
                    (out["theta_rad"],),
                    (out["omega_rad_s"],),
                    (-out["contact_moment_nm"],),
                ),
            ),
            Published(
                LOAD_TOPIC,
                LabelledArray(
                    LOAD_LABELS,
                    (
                        float(rig.container),
                        float(rig.mass_kg),
                        out["load_moment_nm"],
                        out["contact_moment_nm"],
                        out["held"],
                        out["detached"],
                    ),
                ),
            ),
            Published(
                TRUTH_TOPIC,
                VarStiffTruth(
                    {
                        self.actuator_channel: float(rig.y[0]),
                        self.vacuum_channel: float(rig.y[1]),
                    }
                ),
            ),
        ]
        if k % self._centerline_every == 0:
            pubs += self._view(stamp)
        if k % self._state_every == 0:
            pubs.append(
                Published(
                    STATE_TOPIC,
                    LabelledArray(
                        STATE_LABELS,
                        (
                            out["actuator_pressure_pa"],
                            out["cavity_pressure_pa"],
                            out["actuator_line_pa"],
                            out["vacuum_line_pa"],
                            out["theta_rad"],
                            rig.stiffness_nm_rad(),
                            out["lock_moment_nm"],
                            out["lock_capacity_nm"],
                            out["jammed"],
                            float(rig.module_attached),
                        ),
                    ),
                )
            )
        return pubs

    def _view(self, stamp_ns: int) -> list[Published]:
        """The centerlines and the container centre of the state now (module doc)."""
        rig = self.rig
        lines = finger_centerlines_m(
            float(rig.y[2]),
            self._length_m,
            self._n_fingers,
            self.mount_radius_m,
            self.centerline_points,
        )
        if rig.container and not rig.dropped:
            centre = container_centre_m(rig.plant.contact_angle_rad, self._length_m)
        else:
            centre = (math.nan, math.nan, math.nan)
        return [
            Published(CENTERLINE_TOPIC, Points.of(stamp_ns, self.frame_id, lines)),
            Published(CONTAINER_POSE_TOPIC, Points.of(stamp_ns, self.frame_id, [centre])),
        ]


class VarStiffSensors(Participant):
    """Pressure transducers on the actuator chamber and the particle cavity.

    :param config: the ``sensors:`` section (``seed``, ``pressure:`` transducer config).
    :param channels: the channels measured (the truth's keys).
    :param diagnostics_every_ticks: period of ``/diagnostics`` [ticks].
    """

    default_name = "varstiff_sensors"

    def __init__(
        self,
        config: Mapping[str, Any],
        channels: Sequence[str] = ("pa", "vac"),
        diagnostics_every_ticks: int = 100,
    ) -> None:
        seed = int(config.get("seed", 1))
        cfg = PressureTransducerConfig.from_dict(
            config.get("pressure", {}) or {}, path="sensors.pressure"
        )
        self.channels = tuple(channels)
        self.transducers = {
            ch: PressureTransducer(cfg, make_generator(seed, f"pressure/{ch}"))
            for ch in self.channels
        }
        self._truth = {ch: P_ATM_PA for ch in self.channels}
        self._diag_every = int(diagnostics_every_ticks)

    def inputs(self) -> list[PortSpec]:
        return [
            PortSpec(
                TRUTH_TOPIC,
                PortKind.ARRAY,
                description="what the instruments measure",
                timing=Timing.SAME_TICK,
                required=True,
                value_type=VarStiffTruth,
            )
        ]

    def outputs(self) -> list[PortSpec]:
        out = [
            PortSpec(pressure_topic(ch), PortKind.PRESSURE, "Pa abs", every_ticks=0)
            for ch in self.channels
        ]
        out.append(PortSpec(DIAGNOSTICS_TOPIC, PortKind.DIAGNOSTICS, every_ticks=0))
        return out

    def step(self, tick: TickInfo, inputs: TickInputs) -> list[Published]:
        truth = inputs.latest(TRUTH_TOPIC)
        if truth is not None:
            self._truth.update(truth.pressure_pa)
        out: list[Published] = []
        if tick.index > 0:
            for ch, dev in self.transducers.items():
                dev.step(tick.dt_s, self._truth[ch])
                s = dev.read()
                if s.new and math.isfinite(s.value):
                    out.append(
                        Published(
                            pressure_topic(ch),
                            PressureSample(
                                int(round(s.stamp_s * 1e9)),
                                f"{ch}_line",
                                float(s.value),
                                float(dev.variance_pa2),
                            ),
                        )
                    )
        if tick.index % self._diag_every == 0:
            statuses = {ch: d.status() for ch, d in self.transducers.items()}
            out.append(
                Published(
                    DIAGNOSTICS_TOPIC, diagnostics(tick.stamp_ns, self.default_name, statuses)
                )
            )
        return out
