"""E-Gripper plant: 9 finger chambers + loading cylinder, pneumatics, segment dynamics, contact.

Sources: 001_48d883bd2c40a80c.txt Eq. (5)-(13) (statics, via :mod:`yeoh`, :mod:`chamber`),
Eq. (17)-(18) (segment dynamics), Eq. (19)-(22) (chamber pressure and orifice flow, via
:mod:`pneumatics`). Contact and kinematics come from the mechanics model
(``soft_gripper_ros.models.contact.GraspMechanics``) through the :class:`Mechanics` protocol.

Chambers (docs/CONTRACTS.md): ``f{finger}_s{segment}`` in the order f0_s1, f0_s2, f0_s3, f1_s1,
..., f2_s3 (index c = 3 finger + segment - 1), then ``load_cylinder`` (index 9). Segment 1 is the
tip, 3 the root. Arrays of shape (3, 3) are indexed [finger, segment - 1] = chamber order
reshaped row-major.

State vector x (SI): ``x[0:10]`` chamber absolute pressures [Pa] (chamber order),
``x[10:55]`` joint angles theta_i [rad], ``x[55:100]`` joint angular velocities [rad/s]
(finger-major, 15 joints per finger root first as in the D-H chain of 001 Eq. (15)-(16)),
``x[100:]`` the mechanics model's own states. The segment angle is the sum of its 5 joint
angles (001 Eq. (14)).

Joint-resolved dynamics. 001 Sec. 3.2 treats every joint as an independent robot joint ("the
deformation of each finger joint has little influence on the others") and Eq. (23) has a joint
stop at contact while further pressure becomes output torque; Eq. (17) lumps the 5 joints of a
segment into one equivalent chamber. Both hold with one ODE per joint: joint i of segment j has
the moments of the equivalent chamber evaluated at 5 theta_i (M_p and M_theta depend on the
curvature theta/L only, see :mod:`chamber`), and inertia and damping 5 J_j, 5 C_j (same kinetic
energy and dissipation as the lumped segment at equal joints: 5 * (5 J)/2 (theta'/5)^2 =
J theta'^2 / 2). Free fingers keep equal joints, so the segment ODE of Eq. (17) is reproduced
exactly; in contact the joints distal to a contact keep bending and the finger wraps.

Dynamics per joint i of segment j, finger chamber c, 001 Eq. (17)-(19):
5 J_j theta_i'' + 5 C_j theta_i' = M_p(p_c) - M_theta(5 theta_i) + tau_contact,i,
dp/dt = kappa R T_s Q_m / V - kappa p / V dV/dt, V = S_j theta_j + A_j L_j + V_dead,j,
Q_m = Q(source -> chamber) - Q(chamber -> sink), each through the valve port area in series with
the chamber's own inlet (c_d A_s). The loading cylinder is a fixed volume (stroke volume
neglected) with pull force (p - P_ATM) A_piston, clipped at 0 (a single-acting pull chamber; what
the rod then carries is the mechanics model's business, see ``contact.py``).

001 gives J_j = 0.025-0.048 kg m^2 and C = 0.1 N m s/rad; with the chamber stiffness of
Eq. (12) (~0.1-0.2 N m/rad) these give natural periods of seconds and time constants ~1 s,
inconsistent with the 66-321 ms responses of 001 Table 2. J_j and C_j are therefore parameters,
defaulted to physical estimates (config/egripper.yaml) and calibrated on Table 2 later.

Integration: fixed RK4 substeps, ports held over a ``step``: ``integration.substep_s``
(config/egripper.yaml: 10/7 ms; the dataclass default 1e-3 s) while no contact point is within
``contact_margin_m`` (5 mm) of the object, ``contact_substep_s`` (default: the same) near and in
contact, chosen per step from the state (:meth:`EGripperPlant.substep_now_s`). The four hoses'
pressures take ETDRK4 inside each substep (``integration.hose_exponential``, default true:
:func:`soft_gripper_ros.models.integrators.etdrk4_step`, the rates from
:func:`soft_gripper_ros.models.egripper_kernel.hose_stiffness`), so their stiff modes do not
bound the substep. The constructor rejects a substep too coarse for the fastest chamber pressure
mode (:meth:`EGripperPlant.pressure_stiffness_per_s`), and one above 1 ms with the hoses on
plain RK4. The first substep of every ``step`` (a drive segment: the valves' set points change
at its start) is split in ``integration.start_substeps`` equal parts (config: 2; the regulator
outlets' transient after a set-point change, config/egripper.yaml). Error bound at 10/7 ms
(config/egripper.yaml): 3.5e-4 rad on the joint angles over the benchmark's sphere grasp and
load test at the 50 Hz control period against step / 10; grip capacity and segment angles of a
150 kPa step grasp against a 4x finer step tested to 0.3 %.
The derivative uses the mechanics model's output-free hot path
(``torques_and_rates``) when it has one; ``outputs()`` evaluates the full result once per tick.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import yaml
from numpy.typing import ArrayLike, NDArray

from soft_gripper_ros.models.chamber import (
    ChamberGeometry,
    WallQuadrature,
    equilibrium_angle_rad,
)
from soft_gripper_ros.models.constants import (
    KAPPA_AIR,
    P_ATM_PA,
    R_AIR_J_PER_KG_K,
    T_SOURCE_K,
    ModelError,
)
from soft_gripper_ros.models.integrators import etdrk4_step, rk4_step, substeps
from soft_gripper_ros.models.kinematics import JOINT_SEGMENT_INDEX, SEGMENT_TO_JOINT
from soft_gripper_ros.models.pneumatics import (
    DEFAULT_DISCHARGE_COEFFICIENT,
    DEFAULT_LAMINAR_RATIO,
    _orifice_kernel,
    flow_function,
)
from soft_gripper_ros.models.regulator import (
    DRIVE_FIELDS,
    ValveDrive,
    iso6358_flow_kg_s,
    regulator_openings,
)
from soft_gripper_ros.models.yeoh import STRAIN_ENERGY_FORMS, YeohMaterial

N_FINGERS: int = 3
N_SEGMENTS: int = 3
N_FINGER_CHAMBERS: int = N_FINGERS * N_SEGMENTS
N_CHAMBERS: int = N_FINGER_CHAMBERS + 1
LOAD_CYLINDER_INDEX: int = 9
JOINTS_PER_SEGMENT: int = 5
JOINTS_PER_FINGER: int = N_SEGMENTS * JOINTS_PER_SEGMENT
N_FINGER_JOINTS: int = N_FINGERS * JOINTS_PER_FINGER
JOINT_SEGMENT: NDArray[np.intp] = JOINT_SEGMENT_INDEX
"""(15,) segment column (segment - 1) of each joint of a finger, root joint first."""
JOINT_CHAMBER: NDArray[np.intp] = N_SEGMENTS * np.repeat(
    np.arange(N_FINGERS), JOINTS_PER_FINGER
) + np.tile(JOINT_SEGMENT, N_FINGERS)
"""(45,) finger chamber driving each joint (finger-major joint order)."""
JOINT_TO_SEGMENT_SUM: NDArray[np.float64] = SEGMENT_TO_JOINT * JOINTS_PER_SEGMENT
"""(15, 3): ``theta_segment = theta_joint @ JOINT_TO_SEGMENT_SUM`` (001 Eq. (14))."""
CHAMBER_NAMES: tuple[str, ...] = tuple(
    f"f{f}_s{s}" for f in range(N_FINGERS) for s in range(1, N_SEGMENTS + 1)
) + ("load_cylinder",)
CHAMBER_CHANNELS: tuple[str, ...] = tuple(
    f"p{s}" for _ in range(N_FINGERS) for s in range(1, N_SEGMENTS + 1)
) + ("load",)
"""Valve channel feeding each chamber (docs/CONTRACTS.md): f*_s1 -> p1, ..., cylinder -> load."""
CHANNEL_NAMES: tuple[str, ...] = ("p1", "p2", "p3", "load")
"""Valve channels in the order of the hose states and of :meth:`EGripperPlant.set_drives`."""
N_CHANNELS: int = len(CHANNEL_NAMES)
CHAMBER_CHANNEL_INDEX: NDArray[np.intp] = np.array(
    [CHANNEL_NAMES.index(c) for c in CHAMBER_CHANNELS], dtype=np.intp
)
"""(10,) channel index (into :data:`CHANNEL_NAMES`) of each chamber."""
CHANNEL_MEMBERS: NDArray[np.float64] = np.bincount(CHAMBER_CHANNEL_INDEX).astype(np.float64)
"""(4,) number of chambers on each channel (3, 3, 3, 1)."""


def channel_pressures_pa(chamber_pressure_pa: Sequence[float] | NDArray) -> dict[str, float]:
    """Mean absolute pressure of the chambers on each valve channel [Pa].

    This is the ``line_pressure_pa`` a ``ValveChannel`` regulates on (docs/CONTRACTS.md).

    :param chamber_pressure_pa: (10,) chamber pressures in chamber order.
    :returns: ``{"p1": ..., "p2": ..., "p3": ..., "load": ...}``.
    """
    p = np.asarray(chamber_pressure_pa, dtype=np.float64)
    if p.shape != (N_CHAMBERS,):
        raise ModelError(f"chamber_pressure_pa shape={p.shape} must be ({N_CHAMBERS},)")
    return {
        "p1": float(p[0:9:3].mean()),
        "p2": float(p[1:9:3].mean()),
        "p3": float(p[2:9:3].mean()),
        "load": float(p[LOAD_CYLINDER_INDEX]),
    }


# ----------------------------------------------------------------------------- parameters


def _number(path: str, value: Any, low: float, high: float, low_open: bool = False) -> float:
    """Validate a real number in [low, high] (or (low, high]); message names the key path.

    Numeric strings are accepted because PyYAML (YAML 1.1) reads ``1e-5`` as a string.
    """
    bracket = "(" if low_open else "["
    if isinstance(value, bool):
        raise ModelError(f"{path}={value!r} must be a number in {bracket}{low:g}, {high:g}]")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ModelError(
            f"{path}={value!r} must be a number in {bracket}{low:g}, {high:g}]"
        ) from None
    ok = math.isfinite(number) and (number > low if low_open else number >= low) and number <= high
    if not ok:
        raise ModelError(f"{path}={value!r} must be in {bracket}{low:g}, {high:g}]")
    return number


def _mapping(path: str, value: Any) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise ModelError(f"{path}={value!r} must be a mapping")
    return value


def _check_keys(path: str, data: Mapping[str, Any], allowed: Sequence[str]) -> None:
    unknown = sorted(set(data) - set(allowed))
    if unknown:
        prefix = f"{path}." if path else ""
        raise ModelError(
            f"{prefix}{unknown[0]}: unknown key (allowed: {', '.join(sorted(allowed))})"
        )


# (field, low, high, low_open) for the numeric dataclass fields
_SEGMENT_RANGES: dict[str, tuple[float, float, bool]] = {
    "radius_m": (0.0, 0.1, True),
    "height_m": (0.0, 0.1, False),
    "length_m": (0.0, 1.0, True),
    "wall_thickness_m": (0.0, 0.05, True),
    "inlet_area_m2": (0.0, 1.0e-3, True),
    "dead_volume_m3": (0.0, 1.0e-3, False),
    "inertia_kg_m2": (0.0, 10.0, True),
    "damping_nm_s_rad": (0.0, 100.0, False),
}


@dataclass(frozen=True)
class SegmentParams:
    """Equivalent chamber and dynamics of one finger segment (001 Sec. 3.3).

    :param radius_m: r [m], (0, 0.1].
    :param height_m: h [m], [0, 0.1].
    :param length_m: L_j = 5 joint lengths [m], (0, 1].
    :param wall_thickness_m: t [m], (0, 0.05].
    :param inlet_area_m2: geometric inlet area A_s of the chamber [m^2], (0, 1e-3].
    :param dead_volume_m3: line/fitting volume added to Eq. (20) [m^3], [0, 1e-3].
    :param inertia_kg_m2: J_j [kg m^2], (0, 10].
    :param damping_nm_s_rad: C_j [N m s/rad], [0, 100].
    """

    radius_m: float
    height_m: float
    length_m: float
    wall_thickness_m: float
    inlet_area_m2: float
    dead_volume_m3: float
    inertia_kg_m2: float
    damping_nm_s_rad: float

    def __post_init__(self) -> None:
        for name, (low, high, low_open) in _SEGMENT_RANGES.items():
            _number(name, getattr(self, name), low, high, low_open)

    @property
    def geometry(self) -> ChamberGeometry:
        """The equivalent chamber (r, h, L, t)."""
        return ChamberGeometry(self.radius_m, self.height_m, self.length_m, self.wall_thickness_m)

    @property
    def joint_length_m(self) -> float:
        """Length of one of the 5 joints, L_j / 5 [m]."""
        return self.length_m / JOINTS_PER_SEGMENT


DEFAULT_SEGMENTS: tuple[SegmentParams, SegmentParams, SegmentParams] = (
    SegmentParams(12.0e-3, 10.0e-3, 55.0e-3, 6.0e-3, 2.0e-7, 0.5e-6, 4.8e-6, 4.1e-3),
    SegmentParams(14.0e-3, 11.0e-3, 60.0e-3, 6.5e-3, 2.0e-7, 0.5e-6, 1.2e-4, 2.4e-2),
    SegmentParams(16.0e-3, 12.0e-3, 65.0e-3, 7.0e-3, 2.0e-7, 0.5e-6, 6.5e-4, 6.7e-2),
)
"""Defaults = config/egripper.yaml (see there for provenance)."""


@dataclass(frozen=True)
class PneumaticParams:
    """Orifice-law options (:mod:`pneumatics`).

    :param discharge_coefficient: c_d applied to every geometric inlet area [-], (0, 1].
    :param laminar_ratio: pressure ratio of the laminar linearisation [-], (0.53, 1).
    """

    discharge_coefficient: float = DEFAULT_DISCHARGE_COEFFICIENT
    laminar_ratio: float = DEFAULT_LAMINAR_RATIO

    def __post_init__(self) -> None:
        _number("discharge_coefficient", self.discharge_coefficient, 0.0, 1.0, low_open=True)
        _number("laminar_ratio", self.laminar_ratio, 0.53, 0.99999)


@dataclass(frozen=True)
class LoadCylinderParams:
    """Loading cylinder of the gripping-force bench (001 Fig. 13, item 12).

    :param bore_m: piston diameter [m], (0, 0.5]; pull force = (p - P_ATM) pi bore^2 / 4.
    :param dead_volume_m3: fixed chamber volume incl. hose [m^3], (0, 0.1].
    :param inlet_area_m2: geometric inlet area [m^2], (0, 1e-3].
    """

    bore_m: float = 0.032
    dead_volume_m3: float = 2.0e-5
    inlet_area_m2: float = 2.0e-6

    def __post_init__(self) -> None:
        _number("bore_m", self.bore_m, 0.0, 0.5, low_open=True)
        _number("dead_volume_m3", self.dead_volume_m3, 0.0, 0.1, low_open=True)
        _number("inlet_area_m2", self.inlet_area_m2, 0.0, 1.0e-3, low_open=True)

    @property
    def piston_area_m2(self) -> float:
        """A_piston = pi bore^2 / 4 [m^2]."""
        return math.pi * self.bore_m**2 / 4.0


@dataclass(frozen=True)
class EGripperParams:
    """All physical parameters of the plant (frozen tree), usually from config/egripper.yaml.

    :param segments: segments 1 (tip) .. 3 (root).
    :param material: Yeoh material (001 Eq. (6)-(7)).
    :param pneumatics: orifice-law options.
    :param load_cylinder: loading cylinder.
    :param substep_s: fixed RK4 substep [s], (0, 0.01].
    :param contact_substep_s: substep near or in contact [s], (0, substep_s] (None = substep_s).
    :param contact_margin_m: "near contact" = a contact point closer than this to the object
        [m], [0, 0.1].
    :param hose_exponential: the four hoses' pressures (regulator outlet volumes, the plant's
        stiffest modes) take exponential time differencing within each RK4 substep
        (:func:`integrators.etdrk4_step`), so they do not bound the substep; False = plain RK4.
    :param start_substeps: the first substep of every :meth:`EGripperPlant.step` (a drive
        segment: the valves' set points and solenoids change at its start) is taken as this
        many equal substeps, [1, 8] (1: no split; :func:`integrators.substeps`).
    :param mechanics: ``contact.MechanicsParams`` (or the raw mapping if that module is absent).
    """

    segments: tuple[SegmentParams, SegmentParams, SegmentParams] = DEFAULT_SEGMENTS
    material: YeohMaterial = field(default_factory=YeohMaterial)
    pneumatics: PneumaticParams = field(default_factory=PneumaticParams)
    load_cylinder: LoadCylinderParams = field(default_factory=LoadCylinderParams)
    substep_s: float = 1.0e-3
    mechanics: Any = None
    contact_substep_s: float | None = None
    contact_margin_m: float = 0.005
    hose_exponential: bool = True
    start_substeps: int = 1

    def __post_init__(self) -> None:
        if len(self.segments) != N_SEGMENTS:
            raise ModelError(f"segments has {len(self.segments)} entries, must be {N_SEGMENTS}")
        _number("integration.substep_s", self.substep_s, 0.0, 0.01, low_open=True)
        if self.contact_substep_s is not None:
            _number(
                "integration.contact_substep_s",
                self.contact_substep_s,
                0.0,
                self.substep_s,
                low_open=True,
            )
        _number("integration.contact_margin_m", self.contact_margin_m, 0.0, 0.1)
        if not isinstance(self.hose_exponential, bool):
            raise ModelError(
                f"integration.hose_exponential={self.hose_exponential!r} must be true or false"
            )
        split = self.start_substeps
        if isinstance(split, bool) or not isinstance(split, int) or not 1 <= split <= 8:
            raise ModelError(f"integration.start_substeps={split!r} must be an integer in [1, 8]")

    @property
    def segment_length_m(self) -> tuple[float, float, float]:
        """(L_1, L_2, L_3) [m], segment 1 = tip."""
        return tuple(s.length_m for s in self.segments)  # type: ignore[return-value]

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> EGripperParams:
        """Build and validate from a nested mapping (the layout of config/egripper.yaml).

        Missing keys take the defaults; unknown keys and out-of-range values raise
        :class:`ModelError` naming the key path, the value and the range. The ``valves``
        section is ignored here (it is read by ``devices.valves``).
        """
        data = _mapping("egripper", data)
        _check_keys(
            "",
            data,
            (
                "segments",
                "material",
                "pneumatics",
                "load_cylinder",
                "integration",
                "mechanics",
                "valves",
            ),
        )
        seg_data = _mapping("segments", data.get("segments", {}))
        _check_keys("segments", seg_data, ("s1", "s2", "s3"))
        segments = []
        for index, default in enumerate(DEFAULT_SEGMENTS):
            key = f"s{index + 1}"
            raw = _mapping(f"segments.{key}", seg_data.get(key, {}))
            _check_keys(f"segments.{key}", raw, tuple(_SEGMENT_RANGES))
            values = {}
            for name, (low, high, low_open) in _SEGMENT_RANGES.items():
                values[name] = _number(
                    f"segments.{key}.{name}",
                    raw.get(name, getattr(default, name)),
                    low,
                    high,
                    low_open,
                )
            segments.append(SegmentParams(**values))

        mat = _mapping("material", data.get("material", {}))
        _check_keys("material", mat, ("c10_pa", "c20_pa", "c30_pa", "strain_energy_form"))
        default_mat = YeohMaterial()
        form = mat.get("strain_energy_form", default_mat.strain_energy_form)
        if form not in STRAIN_ENERGY_FORMS:
            raise ModelError(
                f"material.strain_energy_form={form!r} must be one of {STRAIN_ENERGY_FORMS}"
            )
        try:
            material = YeohMaterial(
                c10_pa=_number(
                    "material.c10_pa", mat.get("c10_pa", default_mat.c10_pa), 0.0, 1.0e9, True
                ),
                c20_pa=_number(
                    "material.c20_pa", mat.get("c20_pa", default_mat.c20_pa), -1.0e9, 1.0e9
                ),
                c30_pa=_number(
                    "material.c30_pa", mat.get("c30_pa", default_mat.c30_pa), 0.0, 1.0e9
                ),
                strain_energy_form=form,
            )
        except ModelError as error:
            raise ModelError(f"material.{error}") from None

        pn = _mapping("pneumatics", data.get("pneumatics", {}))
        _check_keys("pneumatics", pn, ("discharge_coefficient", "laminar_ratio"))
        pneumatics = PneumaticParams(
            discharge_coefficient=_number(
                "pneumatics.discharge_coefficient",
                pn.get("discharge_coefficient", DEFAULT_DISCHARGE_COEFFICIENT),
                0.0,
                1.0,
                True,
            ),
            laminar_ratio=_number(
                "pneumatics.laminar_ratio",
                pn.get("laminar_ratio", DEFAULT_LAMINAR_RATIO),
                0.53,
                0.99999,
            ),
        )

        lc = _mapping("load_cylinder", data.get("load_cylinder", {}))
        _check_keys("load_cylinder", lc, ("bore_m", "dead_volume_m3", "inlet_area_m2"))
        d_lc = LoadCylinderParams()
        load_cylinder = LoadCylinderParams(
            bore_m=_number("load_cylinder.bore_m", lc.get("bore_m", d_lc.bore_m), 0.0, 0.5, True),
            dead_volume_m3=_number(
                "load_cylinder.dead_volume_m3",
                lc.get("dead_volume_m3", d_lc.dead_volume_m3),
                0.0,
                0.1,
                True,
            ),
            inlet_area_m2=_number(
                "load_cylinder.inlet_area_m2",
                lc.get("inlet_area_m2", d_lc.inlet_area_m2),
                0.0,
                1.0e-3,
                True,
            ),
        )

        integ = _mapping("integration", data.get("integration", {}))
        _check_keys(
            "integration",
            integ,
            (
                "substep_s",
                "contact_substep_s",
                "contact_margin_m",
                "hose_exponential",
                "start_substeps",
            ),
        )
        substep = _number("integration.substep_s", integ.get("substep_s", 1.0e-3), 0.0, 0.01, True)
        contact_substep = integ.get("contact_substep_s")
        if contact_substep is not None:
            contact_substep = _number(
                "integration.contact_substep_s", contact_substep, 0.0, substep, True
            )
        margin = _number(
            "integration.contact_margin_m", integ.get("contact_margin_m", 0.005), 0, 0.1
        )

        mechanics = _parse_mechanics(data.get("mechanics", {}))
        return cls(
            segments=tuple(segments),  # type: ignore[arg-type]
            material=material,
            pneumatics=pneumatics,
            load_cylinder=load_cylinder,
            substep_s=substep,
            mechanics=mechanics,
            contact_substep_s=contact_substep,
            contact_margin_m=margin,
            hose_exponential=integ.get("hose_exponential", True),
            start_substeps=integ.get("start_substeps", 1),
        )

    @classmethod
    def from_yaml(
        cls, path: str | Path, overrides: Mapping[str, Any] | None = None
    ) -> EGripperParams:
        """Load config/egripper.yaml and merge ``overrides`` (same key paths) on top.

        A file wrapped as ``/<node>: ros__parameters: {...}`` is unwrapped. ``overrides`` is
        typically config/egripper_calibration.yaml (calibrated inlet areas, damping, mu_static);
        its top-level ``fit:`` record (what was fitted to what) is ignored.
        """
        with open(path, encoding="utf-8") as stream:
            data = yaml.safe_load(stream) or {}
        data = _unwrap_ros(data)
        if overrides:
            extra = {k: v for k, v in _unwrap_ros(dict(overrides)).items() if k != "fit"}
            data = deep_merge(data, extra)
        return cls.from_dict(data)


def _unwrap_ros(data: Any) -> Any:
    """Strip a ``/<node>: ros__parameters:`` wrapper if present."""
    if isinstance(data, Mapping) and len(data) == 1:
        (inner,) = data.values()
        if isinstance(inner, Mapping) and "ros__parameters" in inner:
            return inner["ros__parameters"]
    if isinstance(data, Mapping) and "ros__parameters" in data:
        return data["ros__parameters"]
    return data


def deep_merge(base: Mapping[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """Recursive dict merge: mappings merge key by key, other values replace (copies)."""
    merged = copy.deepcopy(dict(base))
    for key, value in overrides.items():
        if isinstance(value, Mapping) and isinstance(merged.get(key), Mapping):
            merged[key] = deep_merge(merged[key], value)
        else:
            merged[key] = copy.deepcopy(value)
    return merged


def _parse_mechanics(raw: Any) -> Any:
    """``contact.MechanicsParams.from_dict(raw)``; the raw mapping if contact.py is absent."""
    raw = _mapping("mechanics", raw if raw is not None else {})
    try:
        from soft_gripper_ros.models.contact import MechanicsParams
    except ImportError:
        return dict(raw)
    return MechanicsParams.from_dict(raw)


# ----------------------------------------------------------------------------- protocols


class PortLike(Protocol):
    """What a valve channel offers a chamber line (``devices.valves.PortState``)."""

    source_pressure_pa: float
    source_area_m2: float
    sink_pressure_pa: float
    sink_area_m2: float


class MechanicsResult(Protocol):
    """Result of :meth:`Mechanics.evaluate` (shapes in brackets)."""

    joint_torque_nm: NDArray[np.float64]  # (3, 15) generalised contact torque per joint
    normal_force_n: NDArray[np.float64]  # (3, 3)
    in_contact: NDArray[np.bool_]  # (3, 3)
    state_derivative: NDArray[np.float64]  # (n_states,)
    object_position_m: NDArray[np.float64]  # (3,)
    object_slip_m: float
    pull_force_n: float
    grip_capacity_n: float
    marker_position_m: NDArray[np.float64]  # (3, 15, 3)
    fingertip_position_m: NDArray[np.float64]  # (3, 3)


class Mechanics(Protocol):
    """Contact/kinematics model consumed by the plant (implemented by contact.GraspMechanics)."""

    n_states: int

    def initial_state(self) -> NDArray[np.float64]:
        """Initial mechanics state, shape (n_states,)."""
        ...

    def evaluate(
        self,
        theta_rad: NDArray[np.float64],
        omega_rad_s: NDArray[np.float64],
        state: NDArray[np.float64],
        pull_force_n: float,
    ) -> MechanicsResult:
        """Contact torques and derivatives at joint angles/rates (3, 15), root first."""
        ...


# ----------------------------------------------------------------------------- plant


@dataclass(frozen=True)
class PlantOutputs:
    """Plant outputs at ``time_s`` (arrays are copies). See docs/CONTRACTS.md."""

    time_s: float
    chamber_pressure_pa: NDArray[np.float64]  # (10,) absolute
    segment_angle_rad: NDArray[np.float64]  # (3, 3) [finger, segment-1]
    segment_velocity_rad_s: NDArray[np.float64]  # (3, 3)
    segment_moment_nm: NDArray[np.float64]  # (3, 3) torque exerted on the object
    marker_position_m: NDArray[np.float64]  # (3, 15, 3) palm frame
    fingertip_position_m: NDArray[np.float64]  # (3, 3)
    in_contact: NDArray[np.bool_]  # (3, 3)
    normal_force_n: NDArray[np.float64]  # (3, 3)
    object_position_m: NDArray[np.float64]  # (3,)
    object_slip_m: float
    pull_force_n: float
    grip_capacity_n: float
    joint_angle_rad: NDArray[np.float64] | None = None  # (3, 15) root joint first


def segment_angles(joint_angle_rad: ArrayLike) -> NDArray[np.float64]:
    """Segment angles (3, 3) [finger, segment-1] from joint angles (45,) or (3, 15), 001
    Eq. (14)."""
    theta = np.asarray(joint_angle_rad, dtype=np.float64).reshape(N_FINGERS, JOINTS_PER_FINGER)
    return theta @ JOINT_TO_SEGMENT_SUM


_I_P = slice(0, N_CHAMBERS)
_I_THETA = slice(N_CHAMBERS, N_CHAMBERS + N_FINGER_JOINTS)
_I_OMEGA = slice(N_CHAMBERS + N_FINGER_JOINTS, N_CHAMBERS + 2 * N_FINGER_JOINTS)
N_PLANT_STATES: int = N_CHAMBERS + 2 * N_FINGER_JOINTS
"""States owned by the plant itself (100); the mechanics states follow."""

MAX_PRESSURE_STIFFNESS_STEP: float = 1.6
"""Largest substep_s x chamber pressure eigenvalue accepted (RK4's real-axis limit is 2.79; at
~2 the pressure mode couples with the tip's mechanics into a numerical limit cycle, so keep
margin: 1.6 leaves 20 %; the tip chambers at the 10/7 ms substep are at 1.51)."""

MAX_RK4_HOSE_SUBSTEP_S: float = 1.0e-3
"""Largest substep_s when the hoses take plain RK4 (``hose_exponential: false``): their modes
reach -3.0e3 1/s (regulator band and hose volume), RK4's real-axis limit 2.79 / 3.0e3 = 0.93 ms,
and 1 ms is the step the sessions before ETDRK4 validated (a bounded limit cycle at worst)."""


def _drive_row(drive: ValveDrive) -> tuple[float, ...]:
    """:func:`regulator.drive_vector` as a tuple of floats (the same numbers, no array)."""
    return (
        drive.set_pressure_pa,
        1.0 if drive.charge else 0.0,
        drive.supply_pressure_pa,
        drive.main_conductance_m3_s_pa,
        drive.relief_conductance_m3_s_pa,
        drive.critical_ratio,
        drive.proportional_band_pa,
        drive.relief_offset_pa,
        drive.hose_volume_m3,
        drive.charge_area_m2,
        drive.exhaust_area_m2,
    )


class EGripperPlant:
    """The E-Gripper plant (state, derivatives, fixed-step RK4, outputs).

    :param params: physical parameters.
    :param mechanics: optional mechanics model implementing :class:`Mechanics`; by default
        ``contact.GraspMechanics(params.mechanics, segment_length_m=params.segment_length_m)``.
    :param compiled: step with the compiled kernel (:mod:`egripper_kernel`, one numba call per
        :meth:`step`) when the mechanics model is ``contact.GraspMechanics``; False = the numpy
        :meth:`derivatives` with :func:`integrators.rk4_step` (the reference). Both integrate the
        same model with the same substeps.
    """

    chamber_names: tuple[str, ...] = CHAMBER_NAMES

    def __init__(
        self, params: EGripperParams, mechanics: Mechanics | None = None, compiled: bool = True
    ) -> None:
        self.params = params
        self._kernel = None
        # compiled outputs: the contact record, the palm frame (re, im) and the finger bases
        self._contact_buffers: tuple[NDArray[np.float64], ...] | None = None
        self._kernel_dirty = True
        self._drive_matrix = np.zeros((N_CHANNELS, DRIVE_FIELDS))
        self._compiled = bool(compiled) and mechanics is None
        if mechanics is None:
            from soft_gripper_ros.models.contact import GraspMechanics

            mechanics = GraspMechanics(params.mechanics, segment_length_m=params.segment_length_m)
        self._mechanics = mechanics
        # optional hot path (contact.GraspMechanics.torques_and_rates): same numbers as
        # evaluate() without the output-only quantities (markers, fingertips, capacity)
        self._fast_mechanics = getattr(mechanics, "torques_and_rates", None)
        # and of outputs() (contact.GraspMechanics.output_quantities): evaluate() as a tuple
        self._fast_outputs = getattr(mechanics, "output_quantities", None)
        segs = [params.segments[c % N_SEGMENTS] for c in range(N_FINGER_CHAMBERS)]
        joint_segs = [segs[c] for c in JOINT_CHAMBER]
        # one chamber of length L_j / 5 per joint (the equivalent chamber at theta_j = 5 theta_i)
        self._quadrature = WallQuadrature(
            [
                ChamberGeometry(s.radius_m, s.height_m, s.joint_length_m, s.wall_thickness_m)
                for s in joint_segs
            ],
            params.material,
        )
        self._quadrature_segment = [
            WallQuadrature([s.geometry], params.material) for s in params.segments
        ]
        cd = params.pneumatics.discharge_coefficient
        lc = params.load_cylinder
        first_moment = np.array([s.geometry.first_moment_m3 for s in segs])
        self._first_moment_m3 = first_moment  # (9,) = dV/dtheta
        self._dvdtheta_m3 = np.append(first_moment, 0.0)  # (10,) cylinder: fixed volume
        self._volume_fixed_m3 = np.array(
            [s.geometry.end_face_area_m2 * s.length_m + s.dead_volume_m3 for s in segs]
            + [lc.dead_volume_m3]
        )
        self._inlet_area_m2 = cd * np.array([s.inlet_area_m2 for s in segs] + [lc.inlet_area_m2])
        self._joint_first_moment_m3 = first_moment[JOINT_CHAMBER]  # (45,)
        self._inertia = JOINTS_PER_SEGMENT * np.array([s.inertia_kg_m2 for s in joint_segs])
        self._damping = JOINTS_PER_SEGMENT * np.array([s.damping_nm_s_rad for s in joint_segs])
        self._piston_area_m2 = lc.piston_area_m2
        self._laminar_ratio = params.pneumatics.laminar_ratio
        self._phi_laminar = float(flow_function(self._laminar_ratio))
        self._krt = KAPPA_AIR * R_AIR_J_PER_KG_K * T_SOURCE_K
        self._n_mech = int(mechanics.n_states)
        self._i_mech = slice(N_PLANT_STATES, N_PLANT_STATES + self._n_mech)
        self._i_hose = slice(
            N_PLANT_STATES + self._n_mech, N_PLANT_STATES + self._n_mech + N_CHANNELS
        )
        self._inlet_area_raw_m2 = self._inlet_area_m2.copy()
        self._mode = "drive"
        self._drives: tuple[ValveDrive, ...] = ()
        if not params.hose_exponential and params.substep_s > MAX_RK4_HOSE_SUBSTEP_S:
            raise ModelError(
                f"integration.substep_s={params.substep_s} too large with "
                f"integration.hose_exponential=false: must be in (0, {MAX_RK4_HOSE_SUBSTEP_S:g}] "
                "(the hoses' RK4 stability)"
            )
        stiffness = self.pressure_stiffness_per_s()
        worst = int(np.argmax(stiffness))
        if params.substep_s * stiffness[worst] > MAX_PRESSURE_STIFFNESS_STEP:
            raise ModelError(
                f"integration.substep_s={params.substep_s} too large for chamber "
                f"{CHAMBER_NAMES[worst]} (pressure eigenvalue {stiffness[worst]:.4g} 1/s): must be "
                f"in (0, {MAX_PRESSURE_STIFFNESS_STEP / stiffness[worst]:.4g}] (or reduce its "
                "inlet area)"
            )
        # ports, stacked for one orifice call: [source->chamber (10), chamber->sink (10)]
        self._port_high = np.full(2 * N_CHAMBERS, P_ATM_PA)
        self._port_area = np.zeros(2 * N_CHAMBERS)
        self._p_pair = np.empty(2 * N_CHAMBERS)
        self._leak_area_m2 = np.zeros(N_CHAMBERS)
        self._leaking = False
        self.reset()

    def pressure_stiffness_per_s(self) -> NDArray[np.float64]:
        """Largest pressure eigenvalue |d(dp/dt)/dp| per chamber [1/s], shape (10,).

        The orifice law is steepest in its laminar zone, slope dQ/d(dp) = A c phi_lam / (1 - b),
        and the port area in series can only lower A below the chamber inlet area, so
        kappa R T_s A_inlet c phi_lam / ((1 - b) V_min) bounds the eigenvalue of 001 Eq. (19).
        The constructor requires substep_s times this <= MAX_PRESSURE_STIFFNESS_STEP.
        """
        from soft_gripper_ros.models.pneumatics import _MASS_FLOW_COEFF

        slope = (
            self._inlet_area_m2 * _MASS_FLOW_COEFF * self._phi_laminar / (1.0 - self._laminar_ratio)
        )
        return self._krt * slope / self._volume_fixed_m3

    # ---- state -------------------------------------------------------------------------

    @property
    def time_s(self) -> float:
        """Simulated time [s]."""
        return self._time_s

    @property
    def n_states(self) -> int:
        """Length of the state vector: N_PLANT_STATES = 100, the mechanics states, then the
        N_CHANNELS = 4 hose (regulator outlet) pressures."""
        return N_PLANT_STATES + self._n_mech + N_CHANNELS

    @property
    def hose_slice(self) -> slice:
        """Where the hose pressures [Pa abs] sit in the state vector (channel order p1, p2, p3,
        load)."""
        return self._i_hose

    def state(self) -> NDArray[np.float64]:
        """Copy of the state vector (layout in the module doc)."""
        return self._x.copy()

    def set_state(self, state: NDArray[np.float64]) -> None:
        """Overwrite the state vector (tests, calibration warm starts)."""
        x = np.asarray(state, dtype=np.float64)
        if x.shape != (self.n_states,) or not np.all(np.isfinite(x)):
            raise ModelError(
                f"state shape={x.shape} must be ({self.n_states},) with finite entries"
            )
        self._x = x.copy()
        self._outputs = None
        self._mech_cache = None

    def reset(self) -> None:
        """Back to t = 0: chambers at atmosphere, fingers straight at rest, ports closed."""
        self._time_s = 0.0
        x = np.zeros(self.n_states)
        x[_I_P] = P_ATM_PA
        x[self._i_mech] = np.asarray(self._mechanics.initial_state(), dtype=np.float64)
        x[self._i_hose] = P_ATM_PA
        self._x = x
        self._port_high[:] = P_ATM_PA
        self._port_area[:] = 0.0
        self.set_leak_area_m2(np.zeros(N_CHAMBERS))
        self.set_drives([ValveDrive.closed()] * N_CHANNELS)
        self._outputs: PlantOutputs | None = None
        # (state array, joint torque (45,), mechanics rate) of the last outputs() evaluation
        self._mech_cache: tuple[NDArray, NDArray, NDArray] | None = None

    def set_ports(self, ports: Sequence[PortLike]) -> None:
        """Valve ports, one per chamber (len 10, chamber order), held until the next call.

        :raises ModelError: wrong length or non-finite/negative pressures or areas.
        """
        if len(ports) != N_CHAMBERS:
            raise ModelError(f"len(ports)={len(ports)} must be {N_CHAMBERS}")
        src_p = np.empty(N_CHAMBERS)
        src_a = np.empty(N_CHAMBERS)
        snk_p = np.empty(N_CHAMBERS)
        snk_a = np.empty(N_CHAMBERS)
        for i, port in enumerate(ports):
            values = (
                port.source_pressure_pa,
                port.source_area_m2,
                port.sink_pressure_pa,
                port.sink_area_m2,
            )
            if not all(math.isfinite(v) and v >= 0.0 for v in values):
                raise ModelError(
                    f"ports[{i}] ({CHAMBER_NAMES[i]})={port} must have finite values >= 0"
                )
            src_p[i], src_a[i], snk_p[i], snk_a[i] = values
        self._mode = "ports"
        self._kernel_dirty = True
        self._port_high[:N_CHAMBERS] = src_p
        self._port_high[N_CHAMBERS:] = snk_p
        inv_inlet2 = 1.0 / self._inlet_area_m2**2
        with np.errstate(divide="ignore"):
            # series with the inlet, 1/A^2 = 1/A_port^2 + 1/A_inlet^2; A_port = 0 closes
            self._port_area[:N_CHAMBERS] = np.where(
                src_a > 0.0, 1.0 / np.sqrt(1.0 / np.maximum(src_a, 1e-300) ** 2 + inv_inlet2), 0.0
            )
            self._port_area[N_CHAMBERS:] = np.where(
                snk_a > 0.0, 1.0 / np.sqrt(1.0 / np.maximum(snk_a, 1e-300) ** 2 + inv_inlet2), 0.0
            )

    def set_leak_area_m2(self, areas_m2: Sequence[float] | NDArray[np.float64]) -> None:
        """Leak orifices from the chambers to atmosphere (an injected fault: a pierced wall, a
        loose fitting), effective areas [m^2] per chamber (10, chamber order; 0 = tight), held
        until the next call. Each chamber then also exchanges 001 Eq. (21)-(22) orifice flow
        with atmosphere through its leak, in parallel with its valve path, so its pressure
        decays towards atmosphere whenever the valve does not make up the loss.

        A leak is bounded by the chamber's own inlet (a larger hole is a burst chamber, not a
        leak): the inlet already bounds the pressure eigenvalue the constructor checks against
        the substep, and the leak's path adds at most as much again to it.

        :raises ModelError: wrong shape, non-finite, negative, or above the chamber's inlet.
        """
        a = np.asarray(areas_m2, dtype=np.float64)
        if a.shape != (N_CHAMBERS,) or not np.all(np.isfinite(a)) or np.any(a < 0.0):
            raise ModelError(
                f"leak areas={a.tolist()} must be {N_CHAMBERS} finite values >= 0 m^2 "
                f"(chambers {CHAMBER_NAMES})"
            )
        over = np.nonzero(a > self._inlet_area_m2)[0]
        if over.size:
            i = int(over[0])
            raise ModelError(
                f"leak area of {CHAMBER_NAMES[i]}={a[i]:.4g} m^2 must be in [0, "
                f"{self._inlet_area_m2[i]:.4g}] m^2 (the chamber's effective inlet area)"
            )
        self._leak_area_m2 = a.copy()
        self._leaking = bool(np.any(a > 0.0))
        self._kernel_dirty = True

    @property
    def leak_area_m2(self) -> NDArray[np.float64]:
        """Leak orifice area per chamber [m^2] (10,), a copy."""
        return self._leak_area_m2.copy()

    def set_drives(self, drives: Sequence[ValveDrive] | Mapping[str, ValveDrive]) -> None:
        """Valve drives, one per channel (:data:`CHANNEL_NAMES` order, or a mapping by name;
        missing names keep their drive), held until the next call. The regulator main stage,
        the hose and the directional valve are then integrated with the chambers
        (:mod:`soft_gripper_ros.models.regulator`); this replaces :meth:`set_ports`.

        :raises ModelError: wrong count, unknown channel or not a :class:`ValveDrive`.
        """
        if isinstance(drives, Mapping):
            unknown = sorted(set(drives) - set(CHANNEL_NAMES))
            if unknown:
                raise ModelError(
                    f"drives: unknown channel {unknown[0]!r} (allowed {CHANNEL_NAMES})"
                )
            base = self._drives or (ValveDrive.closed(),) * N_CHANNELS
            drives = [drives.get(ch, base[k]) for k, ch in enumerate(CHANNEL_NAMES)]
        drives = tuple(drives)
        if len(drives) != N_CHANNELS or not all(isinstance(d, ValveDrive) for d in drives):
            raise ModelError(f"drives={drives!r} must be {N_CHANNELS} ValveDrive (one per channel)")
        self._mode = "drive"
        self._drives = drives
        # (4, 11) regulator.drive_vector rows in one array: the kernel's input (its apply_drive
        # derives the chamber paths); the numpy model's per-field arrays are derived from the
        # same numbers when it first needs them (_drive_state)
        matrix = np.array([_drive_row(v) for v in drives], dtype=np.float64)
        self._drive_fields = matrix.T.copy()  # one contiguous (4,) row per field
        self._drive_numpy: tuple[dict[str, NDArray], NDArray, NDArray] | None = None
        self._drive_matrix[:] = matrix
        self._kernel_dirty = True

    def _drive_state(self) -> tuple[dict[str, NDArray], NDArray, NDArray]:
        """The held drives as the numpy model uses them: ``(per-field (4,) arrays, per-chamber
        path area (10,) [m^2], per-chamber from-hose flag (10,))``, computed once per
        :meth:`set_drives`."""
        state = self._drive_numpy
        if state is not None:
            return state
        fields = self._drive_fields
        d = {
            "set": fields[0],
            "charge": fields[1] > 0.5,
            "supply": fields[2],
            "c_main": fields[3],
            "c_relief": fields[4],
            "b": fields[5],
            "band": fields[6],
            "offset": fields[7],
            "volume": fields[8],
        }
        # per chamber: the valve path shared by the channel's n chambers (A / n) in series with
        # the chamber inlet (regulator module doc); charge -> from the hose, vent -> atmosphere
        ch = CHAMBER_CHANNEL_INDEX
        charge = d["charge"][ch]
        valve = np.where(charge, fields[9][ch], fields[10][ch]) / CHANNEL_MEMBERS[ch]
        inlet = self._inlet_area_m2
        with np.errstate(divide="ignore"):
            area = np.where(
                valve > 0.0,
                1.0 / np.sqrt(1.0 / np.maximum(valve, 1e-300) ** 2 + 1.0 / inlet**2),
                0.0,
            )
        state = self._drive_numpy = (d, area, charge)
        return state

    @property
    def _drive_arrays(self) -> dict[str, NDArray]:
        """Per-field (4,) arrays of the held drives (``set``, ``charge``, ``supply``, ...)."""
        return self._drive_state()[0]

    @property
    def _drive_path_area_m2(self) -> NDArray:
        """(10,) effective area of each chamber's valve path in series with its inlet [m^2]."""
        return self._drive_state()[1]

    @property
    def _drive_from_hose(self) -> NDArray:
        """(10,) bool: the chamber's path comes from the hose (charge) or vents."""
        return self._drive_state()[2]

    def drives(self) -> tuple[ValveDrive, ...]:
        """The drives held now (channel order)."""
        return self._drives

    def _pneumatic_rates(
        self, x: NDArray[np.float64], out: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """Net mass inflow of the 10 chambers [kg/s]; writes the hose pressure rates into
        ``out`` (drive mode: regulator module doc; ports mode: the held ports, hoses frozen)."""
        p = x[_I_P]
        if self._mode == "ports":
            p_pair = self._p_pair
            p_pair[:N_CHAMBERS] = p
            p_pair[N_CHAMBERS:] = p
            flow = _orifice_kernel(
                self._port_high,
                p_pair,
                self._port_area,
                laminar_ratio=self._laminar_ratio,
                phi_laminar=self._phi_laminar,
            )
            out[self._i_hose] = 0.0
            # flow[:10] = source -> chamber (+ in); flow[10:] = sink -> chamber (+ in)
            return self._with_leaks(p, flow[:N_CHAMBERS] + flow[N_CHAMBERS:])
        d = self._drive_arrays
        hose = x[self._i_hose]
        upstream = np.where(self._drive_from_hose, hose[CHAMBER_CHANNEL_INDEX], P_ATM_PA)
        flow = _orifice_kernel(
            upstream,
            p,
            self._drive_path_area_m2,
            laminar_ratio=self._laminar_ratio,
            phi_laminar=self._phi_laminar,
        )  # + into the chamber
        supply_open, relief_open = regulator_openings(d["set"], hose, d["band"], d["offset"])
        main = supply_open * iso6358_flow_kg_s(
            d["supply"], hose, d["c_main"], d["b"], self._laminar_ratio
        )
        relief = relief_open * iso6358_flow_kg_s(
            hose, P_ATM_PA, d["c_relief"], d["b"], self._laminar_ratio
        )
        to_chambers = np.bincount(
            CHAMBER_CHANNEL_INDEX,
            weights=np.where(self._drive_from_hose, flow, 0.0),
            minlength=N_CHANNELS,
        )
        out[self._i_hose] = self._krt * (main - relief - to_chambers) / d["volume"]
        return self._with_leaks(p, flow)

    def _with_leaks(self, p: NDArray[np.float64], flow: NDArray[np.float64]) -> NDArray:
        """``flow`` plus each leaking chamber's orifice flow from atmosphere (001 Eq. (21)-(22);
        negative while the chamber is above atmosphere). No leak: ``flow`` unchanged."""
        if not self._leaking:
            return flow
        leak = _orifice_kernel(
            np.full(N_CHAMBERS, P_ATM_PA),
            p,
            self._leak_area_m2,
            laminar_ratio=self._laminar_ratio,
            phi_laminar=self._phi_laminar,
        )
        return flow + np.where(self._leak_area_m2 > 0.0, leak, 0.0)

    # ---- dynamics ----------------------------------------------------------------------

    def chamber_volume_m3(self, theta_rad: NDArray[np.float64]) -> NDArray[np.float64]:
        """Volumes of the 10 chambers [m^3] for segment angles (9,) (chamber order) or joint
        angles (45,), 001 Eq. (20) + dead volume."""
        theta = np.asarray(theta_rad, dtype=np.float64)
        if theta.size == N_FINGER_JOINTS:
            theta = segment_angles(theta).reshape(-1)
        return self._volume_fixed_m3 + self._dvdtheta_m3 * np.append(theta, 0.0)

    def set_object_mounted(self, mounted: bool) -> None:
        """Mount (True) or remove (False) the test sphere (mechanics ``set_object_mounted``).

        The response-time test of 001 Sec. 4.2 (Fig. 11) runs with free fingers, the load test
        of Sec. 4.3.1 (Fig. 13) with the sphere in the rig.

        :raises ModelError: if the mechanics model has no object to mount.
        """
        setter = getattr(self._mechanics, "set_object_mounted", None)
        if setter is None:
            raise ModelError("mounted: this plant's mechanics model has no object to mount")
        setter(mounted)
        self._kernel_dirty = True
        self._outputs = None
        self._mech_cache = None

    def pull_force_command_n(self, cylinder_pressure_pa: float) -> float:
        """Cylinder pull force (p - P_ATM) A_piston, clipped at 0 [N]."""
        return max(cylinder_pressure_pa - P_ATM_PA, 0.0) * self._piston_area_m2

    def derivatives(self, t_s: float, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """dx/dt with the current ports held (001 Eq. (17)-(19)); layout in the module doc."""
        del t_s  # autonomous between port updates
        p = x[_I_P]
        theta = x[_I_THETA]
        omega = x[_I_OMEGA]
        n9 = N_FINGER_CHAMBERS
        theta_seg = (theta.reshape(N_FINGERS, JOINTS_PER_FINGER) @ JOINT_TO_SEGMENT_SUM).ravel()
        omega_seg = (omega.reshape(N_FINGERS, JOINTS_PER_FINGER) @ JOINT_TO_SEGMENT_SUM).ravel()
        volume = self._volume_fixed_m3.copy()
        volume[:n9] += self._first_moment_m3 * theta_seg
        out = np.empty_like(x)
        # net mass inflow per chamber (valves, hose), then 001 Eq. (19)
        dp = out[_I_P]
        dp[:] = self._pneumatic_rates(x, out)
        dp *= self._krt
        dp[:n9] -= KAPPA_AIR * p[:n9] * (self._first_moment_m3 * omega_seg)
        dp /= volume
        # per joint: M_p of its chamber (Eq. (9) corrected) - M_theta (Eq. (12)) at 5 theta_i
        m_net = (p[JOINT_CHAMBER] - P_ATM_PA) * self._joint_first_moment_m3
        m_net -= self._quadrature.resistance_moment_nm(theta)
        pull = max(float(p[LOAD_CYLINDER_INDEX]) - P_ATM_PA, 0.0) * self._piston_area_m2
        cached = self._mech_cache
        if cached is not None and cached[0] is x:
            # first RK4 stage at the state outputs() just evaluated: same numbers, reused
            torque, mech_rate = cached[1], cached[2]
        elif self._fast_mechanics is not None:
            torque, mech_rate = self._fast_mechanics(theta, omega, x[self._i_mech], pull)
        else:
            result = self._mechanics.evaluate(
                theta.reshape(N_FINGERS, JOINTS_PER_FINGER),
                omega.reshape(N_FINGERS, JOINTS_PER_FINGER),
                x[self._i_mech],
                pull,
            )
            torque = np.asarray(result.joint_torque_nm, dtype=np.float64).reshape(-1)
            mech_rate = result.state_derivative
        m_net += torque
        m_net -= self._damping * omega
        out[_I_THETA] = omega
        np.divide(m_net, self._inertia, out=out[_I_OMEGA])  # Eq. (17)-(18) per joint
        out[self._i_mech] = mech_rate
        return out

    def substep_now_s(self) -> float:
        """The RK4 substep the next :meth:`step` uses [s].

        ``contact_substep_s`` when the mechanics model reports a contact point within
        ``contact_margin_m`` of the object at the current state (``near_contact``; a model
        without that method always gets the contact substep), else ``substep_s``. A function
        of the state only, so runs stay deterministic.
        """
        p = self.params
        fine = p.contact_substep_s
        if fine is None or fine >= p.substep_s:
            return p.substep_s
        near = getattr(self._mechanics, "near_contact", None)
        if near is None:
            return fine
        x = self._x
        theta = x[_I_THETA].reshape(N_FINGERS, JOINTS_PER_FINGER)
        return fine if near(theta, x[self._i_mech], p.contact_margin_m) else p.substep_s

    @property
    def compiled(self) -> bool:
        """Whether :meth:`step` runs the compiled kernel."""
        return self._compiled

    def kernel_model(self):  # noqa: ANN201 (egripper_kernel.KernelModel, imported lazily)
        """The compiled kernel's packed constants, refreshed to the current drives/ports."""
        from soft_gripper_ros.models.egripper_kernel import KernelModel

        if self._kernel is None:
            self._kernel = KernelModel.from_plant(self)
            self._kernel_dirty = False
        elif self._kernel_dirty:
            self._kernel.refresh(self)
            self._kernel_dirty = False
        return self._kernel

    @property
    def drive_matrix(self) -> NDArray[np.float64]:
        """(4, 11) the held drives as ``regulator.drive_vector`` rows (the kernel's input)."""
        return self._drive_matrix

    def step(self, dt_s: float) -> None:
        """Advance by dt_s with fixed RK4 substeps (the last one shortened), drives held; the
        substep is chosen once per call from the state (:meth:`substep_now_s`). Compiled: one
        numba call (:func:`egripper_kernel.integrate`); else the numpy reference."""
        t = self._time_s
        if self._compiled:
            if not (math.isfinite(dt_s) and dt_s >= 0.0):
                raise ModelError(f"dt_s={dt_s} must be in [0, inf)")
            from soft_gripper_ros.models.egripper_kernel import all_finite, integrate

            km = self.kernel_model()
            x = self._x.copy()
            integrate(x, float(dt_s), km.fp, self._drive_matrix, *km.args())
            t += dt_s
            finite = all_finite(x)
        else:
            x = self._x
            for h in substeps(dt_s, self.substep_now_s(), self.params.start_substeps):
                x = self._rk4_substep(t, x, h)
                t += h
            finite = bool(np.all(np.isfinite(x)))
        if not finite:
            raise ModelError(
                f"state became non-finite at t={t:.6f} s (substep_s={self.params.substep_s} "
                "too large for the contact stiffness?)"
            )
        self._x = x
        self._time_s = t
        self._outputs = None
        self._mech_cache = None

    def _rk4_substep(self, t: float, x: NDArray[np.float64], h: float) -> NDArray[np.float64]:
        """One substep of the numpy reference: RK4, the hoses by ETDRK4 when
        ``hose_exponential`` (as the compiled kernel; their rates from the kernel's
        :func:`egripper_kernel.hose_stiffness`, a parameter of the method, so both paths take
        the same)."""
        if not self.params.hose_exponential or self._mode != "drive":
            return rk4_step(self.derivatives, t, x, h)
        from soft_gripper_ros.models.egripper_kernel import hose_rates_of

        hoses = range(self._i_hose.start, self._i_hose.stop)
        return etdrk4_step(self.derivatives, t, x, h, hoses, hose_rates_of(self, x))

    # ---- outputs -----------------------------------------------------------------------

    def outputs(self) -> PlantOutputs:
        """Outputs at the current time (mechanics evaluated at the current state)."""
        if self._outputs is None:
            x = self._x
            pull = float(self.pull_force_command_n(float(x[LOAD_CYLINDER_INDEX])))
            if self._compiled:
                # every array from the compiled kernel's own loop (plant_output_arrays); no
                # state derivative is formed (the kernel integrates): nothing to cache
                self._mech_cache = None
                self._outputs = self._compiled_outputs(x, pull)
                return self._outputs
            theta = x[_I_THETA].reshape(N_FINGERS, JOINTS_PER_FINGER)
            omega = x[_I_OMEGA].reshape(N_FINGERS, JOINTS_PER_FINGER)
            fast = self._fast_outputs
            if fast is not None:
                # contact.GraspMechanics.output_quantities: evaluate()'s numbers, fresh arrays
                (torque, deriv, normal, in_contact, obj, slip, line, capacity, markers, tips) = (
                    fast(theta, omega, x[self._i_mech], pull)
                )
                torque = torque.reshape(N_FINGERS, JOINTS_PER_FINGER)
            else:
                r = self._mechanics.evaluate(theta, omega, x[self._i_mech], pull)
                torque = np.asarray(r.joint_torque_nm, dtype=np.float64).reshape(
                    N_FINGERS, JOINTS_PER_FINGER
                )
                deriv = np.asarray(r.state_derivative, dtype=np.float64)
                normal = np.array(r.normal_force_n, dtype=np.float64).reshape(3, 3)
                in_contact = np.array(r.in_contact, dtype=bool).reshape(3, 3)
                obj = np.array(r.object_position_m, dtype=np.float64)
                slip, line, capacity = r.object_slip_m, r.pull_force_n, r.grip_capacity_n
                markers, tips = r.marker_position_m, r.fingertip_position_m
            self._mech_cache = None if deriv is None else (x, torque.reshape(-1), deriv)
            self._outputs = PlantOutputs(
                time_s=self._time_s,
                chamber_pressure_pa=x[_I_P].copy(),
                segment_angle_rad=theta @ JOINT_TO_SEGMENT_SUM,
                segment_velocity_rad_s=omega @ JOINT_TO_SEGMENT_SUM,
                joint_angle_rad=theta.copy(),
                # generalised torque on the segment angle at equal joints (mean over its joints)
                segment_moment_nm=-(torque @ SEGMENT_TO_JOINT),
                marker_position_m=np.array(markers, dtype=np.float64),
                fingertip_position_m=np.array(tips, dtype=np.float64),
                in_contact=in_contact,
                normal_force_n=normal,
                object_position_m=obj,
                object_slip_m=float(slip),
                pull_force_n=float(line),
                grip_capacity_n=float(capacity),
            )
        return self._outputs

    def _compiled_outputs(self, x: NDArray[np.float64], pull: float) -> PlantOutputs:
        """:meth:`outputs` with the arrays from one compiled call
        (:func:`egripper_kernel.plant_output_arrays`: the right-hand side's own contact loop,
        :func:`egripper_kernel.assemble_contact` and the segment sums): ~10 us instead of ~30
        us of small numpy calls per tick. Equal to the numpy path to round-off
        (``test_plant_kernel.py``)."""
        from soft_gripper_ros.models.contact import IDX_SLIP
        from soft_gripper_ros.models.egripper_kernel import plant_output_arrays, rec_size

        km = self.kernel_model()
        mech = self._mechanics
        if self._contact_buffers is None:
            frame = mech._frame[:, 0, :]  # noqa: SLF001 (3, 3) complex: axis - i inner
            self._contact_buffers = (
                np.empty(rec_size(mech.n_points)),
                np.ascontiguousarray(np.stack((frame.real, frame.imag), axis=1)),
                np.ascontiguousarray(mech._base[:, 0, :]),  # noqa: SLF001
                np.ascontiguousarray(JOINT_TO_SEGMENT_SUM),
                np.ascontiguousarray(SEGMENT_TO_JOINT),
            )
        rec, frame2, base, j2s, s2j = self._contact_buffers
        torque = np.empty(N_FINGERS * JOINTS_PER_FINGER)
        normal = np.empty((N_FINGERS, 3))
        markers = np.empty((N_FINGERS, JOINTS_PER_FINGER + 1, 3))
        seg_angle = np.empty((N_FINGERS, N_SEGMENTS))
        seg_velocity = np.empty((N_FINGERS, N_SEGMENTS))
        seg_moment = np.empty((N_FINGERS, N_SEGMENTS))
        capacity = plant_output_arrays(
            x, km.fp, km.link_len, km.pt_link, km.pt_local, km.work, rec, frame2, base, j2s,
            s2j, torque, normal, markers, seg_angle, seg_velocity, seg_moment,
        )  # fmt: skip
        x_mech = x[self._i_mech]
        slip = float(x_mech[IDX_SLIP])
        return PlantOutputs(
            time_s=self._time_s,
            chamber_pressure_pa=x[_I_P].copy(),
            segment_angle_rad=seg_angle,
            segment_velocity_rad_s=seg_velocity,
            joint_angle_rad=x[_I_THETA].reshape(N_FINGERS, JOINTS_PER_FINGER).copy(),
            segment_moment_nm=seg_moment,
            marker_position_m=markers[:, :JOINTS_PER_FINGER, :],
            fingertip_position_m=markers[:, JOINTS_PER_FINGER, :].copy(),
            in_contact=normal > 0.0,
            normal_force_n=normal,
            object_position_m=np.array([0.0, 0.0, mech.seat_height_m + slip]),
            object_slip_m=slip,
            pull_force_n=float(mech.line_force_n(x_mech, pull)),
            grip_capacity_n=float(capacity),
        )

    # ---- statics -----------------------------------------------------------------------

    def equilibrium(self, p_gauge_pa: Sequence[float] | NDArray[np.float64]) -> NDArray:
        """Static free-finger segment angles theta_j [rad], shape (3,), 001 Eq. (8), (13).

        :param p_gauge_pa: gauge pressure of segments 1..3 [Pa], shape (3,).
        """
        p = np.asarray(p_gauge_pa, dtype=np.float64)
        if p.shape != (N_SEGMENTS,):
            raise ModelError(f"p_gauge_pa shape={p.shape} must be ({N_SEGMENTS},)")
        return np.array(
            [
                equilibrium_angle_rad(
                    float(p[j]), seg.geometry, self.params.material, self._quadrature_segment[j]
                )
                for j, seg in enumerate(self.params.segments)
            ]
        )


__all__ = [
    "CHAMBER_CHANNELS",
    "CHAMBER_NAMES",
    "EGripperParams",
    "EGripperPlant",
    "LoadCylinderParams",
    "Mechanics",
    "MechanicsResult",
    "PlantOutputs",
    "PneumaticParams",
    "PortLike",
    "SegmentParams",
    "channel_pressures_pa",
    "deep_merge",
    "segment_angles",
]
