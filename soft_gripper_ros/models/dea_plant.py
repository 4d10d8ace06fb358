"""Dynamics of the 3-finger DEA gripper: inertia (000 Eq. (5)), relaxation (000 Eq. (7)),
charge and capacitance for the HV amplifier, breakdown. Statics in :mod:`dea`.

Source: 000_8ebb97c6a9db4847.txt ("000"), Sec. 2.1 (three fingers at 120 deg), Sec. 2.2
Eq. (5)-(9), Sec. 3.2.3 (0-5.4 kV, EMCO Q101-5, 50 uA).

State (per finger, finger-major: ``x.reshape(3, 6)``), SI units:

    0 s        spring-axis length of the active (electroded) section [m]
    1 theta    bending angle of the section [rad] (> 0: towards the non-electroded side)
    2 ds/dt    [m/s]
    3 dtheta/dt [rad/s]
    4 zeta_a   viscous (dashpot) stretch of the concave, passive half [-]   (000 Eq. (7))
    5 zeta_b   viscous stretch of the convex, electroded half [-]

Input u: the voltage across each membrane layer of each finger [V], shape (3,) (the three
fingers are in parallel on one amplifier in the paper: pass the same value three times).

Equations (generalised forces Q_s, Q_theta of :class:`dea.SectionModel`, with the viscous branch):

    m_ax d2s/dt2      = Q_s - c_s ds/dt        (000 Eq. (5): the distributed axial inertia of a
                                                 uniformly stretching rod is 1/3 of its mass,
                                                 the h1^3/3 of Eq. (5); plus the distal mass)
    J d2theta/dt2     = Q_theta - c_theta dtheta/dt   (constant-curvature section: m s^2/20, plus
                                                 the distal part as a rigid body)
    dzeta/dt / zeta   = mu_B / (3 eta) (2 l_e^2 - 1 - l_e^-2),  l_e = lambda_1 / zeta  (Eq. (7))

Eq. (7) is used as printed: it is the flow rule of an incompressible Newtonian dashpot in series
with a neo-Hookean spring mu_B under plane stress with the circumferential elastic stretch 1
(the circumference has relaxed since the winding), written for the axial stretch; mu_B
(the printed "mu_i") and eta are the viscous branch's modulus and viscosity (config/dea.yaml).
The nominal stress of the branch, mu_B (l_e^2 - l_e^-2) / lambda_1, is added to the Ogden stress
of each half. At rest zeta = lambda_1 (l_e = 1, no viscous stress). A voltage step therefore
gives a fast rise (the instantaneous modulus is that of both branches) and a creep with the time
constant ~ eta / (2 mu_B) (the small-strain rate of Eq. (7)) towards the static equilibrium of
:mod:`dea` (Ogden branch only).

c_s, c_theta: structural damping, ``damping_ratio`` of critical at the small-signal stiffness of the
released finger (the seed gives no damping; VHB's own loss is in the viscous branch).

Breakdown: after every RK4 substep the field U / t of each finger's electroded half is compared
with E_b(t) (:class:`dea.BreakdownParams`); a finger that breaks down is latched as broken: its
electrodes are shorted (its Maxwell stress vanishes, it springs back instead of bending further),
it reports ``broken_down`` and loads the amplifier with ``short_conductance_s``.

Integration: :meth:`DEAGripperPlant.step` runs the compiled kernel of :mod:`dea_kernel` (same
substeps, RK4, breakdown latch; bit-identical to :meth:`DEAGripperPlant.step_reference`, the
plain Python/numpy path over :meth:`DEAGripperPlant.derivatives`, tested).

Capacitance C_i(x) = n eps lambda_1b^2 lambda_2^2 L1s L2 / (2 t0) (electroded half, layers in
parallel) changes with the state; the charge is Q_i = C_i U_i. An amplifier model couples through
:meth:`DEAGripperPlant.total_capacitance_f` and :meth:`DEAGripperPlant.leakage_conductance_s`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from numpy.typing import ArrayLike, NDArray

from soft_gripper_ros.models.constants import ModelError
from soft_gripper_ros.models.dea import (
    DEAFingerParams,
    DEAStatics,
    FingerStatics,
    SectionModel,
    _check_keys,
    _mapping,
    _number,
    release_length_m,
    tip_displacement_m,
)
from soft_gripper_ros.models.dea_kernel import STATUS_OK, DEAKernelModel, advance
from soft_gripper_ros.models.integrators import rk4_step, substeps

N_FINGERS: int = 3
"""Fingers of the gripper (000 Sec. 2.1)."""

STATES_PER_FINGER: int = 6
"""[s, theta, ds/dt, dtheta/dt, zeta_a, zeta_b]."""

N_STATES: int = N_FINGERS * STATES_PER_FINGER
"""Length of the state vector (18)."""

MAX_VOLTAGE_V: float = 1.0e5
"""Largest voltage accepted as an input [V] (a range check; the amplifier clamps at 5.4 kV)."""


@dataclass(frozen=True)
class DEAGripperParams:
    """The gripper: three identical fingers at 120 deg (000 Sec. 2.1, Fig. 1b).

    :param finger: one finger's parameters.
    :param palm_radius_m: radius of the finger roots on the palm [m], (0, 0.5].
    :param finger_azimuth_deg: azimuths of the three fingers [deg] (0, 120, 240).
    :param substep_s: fixed RK4 substep [s], (0, 0.01].
    :param short_conductance_s: conductance of a broken-down finger [S], (0, 1].
    """

    finger: DEAFingerParams = field(default_factory=DEAFingerParams)
    palm_radius_m: float = 0.020
    finger_azimuth_deg: tuple[float, float, float] = (0.0, 120.0, 240.0)
    substep_s: float = 1.0e-3
    short_conductance_s: float = 1.0e-6

    def __post_init__(self) -> None:
        _number("gripper.palm_radius_m", self.palm_radius_m, 0.0, 0.5, True)
        _number("integration.substep_s", self.substep_s, 0.0, 0.01, True)
        _number("gripper.short_conductance_s", self.short_conductance_s, 0.0, 1.0, True)
        az = tuple(self.finger_azimuth_deg)
        if len(az) != N_FINGERS:
            raise ModelError(f"gripper.finger_azimuth_deg={list(az)} must have {N_FINGERS} entries")
        for i, a in enumerate(az):
            _number(f"gripper.finger_azimuth_deg[{i}]", a, -360.0, 360.0)
        object.__setattr__(self, "finger_azimuth_deg", tuple(float(a) for a in az))

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> DEAGripperParams:
        """Build from the layout of config/dea.yaml (``finger``, ``gripper``, ``integration``).

        A ``/<node>: ros__parameters:`` wrapper is unwrapped; ``fit:`` and ``source*``/``note*``
        keys are ignored; unknown keys raise :class:`ModelError` naming the key path.
        """
        data = _unwrap(_mapping("dea", data))
        _check_keys("dea", data, ("finger", "gripper", "integration", "fit"))
        finger = DEAFingerParams.from_dict(data.get("finger", {}))
        grip = dict(_mapping("gripper", data.get("gripper", {})))
        _check_keys("gripper", grip, ("palm_radius_m", "finger_azimuth_deg", "short_conductance_s"))
        integ = _mapping("integration", data.get("integration", {}))
        _check_keys("integration", integ, ("substep_s",))
        kwargs = {k: v for k, v in grip.items() if not str(k).startswith(("source", "note"))}
        if "finger_azimuth_deg" in kwargs:
            kwargs["finger_azimuth_deg"] = tuple(kwargs["finger_azimuth_deg"])
        if "substep_s" in integ:
            kwargs["substep_s"] = integ["substep_s"]
        return cls(finger=finger, **kwargs)

    @classmethod
    def from_yaml(
        cls, path: str | Path, overrides: str | Path | Mapping[str, Any] | None = None
    ) -> DEAGripperParams:
        """Load config/dea.yaml and merge a calibration file (or mapping) on top of it.

        :param path: the parameter file (config/dea.yaml).
        :param overrides: config/dea_calibration.yaml (same key paths) or a mapping; its ``fit:``
            section is ignored.
        """
        base = _read_yaml(path)
        if overrides is not None:
            extra = _read_yaml(overrides) if isinstance(overrides, (str, Path)) else dict(overrides)
            extra.pop("fit", None)
            base = _deep_merge(_unwrap(base), _unwrap(extra))
        return cls.from_dict(base)


def _read_yaml(path: str | Path) -> dict[str, Any]:
    try:
        with open(path, encoding="utf-8") as f:
            data = yaml.safe_load(f)
    except FileNotFoundError:
        raise ModelError(f"parameter file {str(path)!r} not found") from None
    if not isinstance(data, Mapping):
        raise ModelError(f"parameter file {str(path)!r} must hold a mapping")
    return dict(data)


def _unwrap(data: Mapping[str, Any]) -> dict[str, Any]:
    """Strip a ``/<node>: ros__parameters:`` wrapper if present."""
    if len(data) == 1:
        (only,) = data.values()
        if isinstance(only, Mapping) and "ros__parameters" in only:
            return dict(only["ros__parameters"])
    return dict(data)


def _deep_merge(base: Mapping[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for k, v in overrides.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = _deep_merge(out[k], v)
        else:
            out[k] = v
    return out


# ----------------------------------------------------------------------------- inertia


@dataclass(frozen=True)
class FingerInertia:
    """Lumped masses of one finger (SI).

    :param section_mass_kg: membrane + spring under the electrode.
    :param distal_mass_kg: membrane + spring beyond it + end cap.
    :param distal_length_m: length of the passive part beyond the section (at rest).
    :param axial_mass_kg: m_ax = section / 3 + distal (000 Eq. (5)).
    :param bending_inertia_kg_m2: J about the section root.
    """

    section_mass_kg: float
    distal_mass_kg: float
    distal_length_m: float
    axial_mass_kg: float
    bending_inertia_kg_m2: float


def finger_inertia(params: DEAFingerParams, rest_length_m: float) -> FingerInertia:
    """Masses and inertia of a finger from its geometry and densities (see module doc)."""
    mem, spr = params.membrane, params.spring
    h_w = spr.free_length_m - spr.compression_m
    lam = mem.prestretch
    membrane_kg = (
        mem.layers
        * mem.density_kg_m3
        * mem.thickness_0_m
        * (h_w / lam)
        * (math.pi * spr.outer_diameter_m / lam)
    )
    total_kg = membrane_kg + spr.mass_kg
    frac = params.electrode_length_m / h_w
    m_sec = frac * total_kg
    m_dist = (1.0 - frac) * total_kg + params.end_cap_mass_kg
    l_dist = (h_w - params.electrode_length_m) * rest_length_m / params.electrode_length_m
    s = rest_length_m
    inertia = (
        m_sec * s * s / 20.0 + m_dist * (0.5 * s + 0.5 * l_dist) ** 2 + m_dist * l_dist**2 / 12
    )
    return FingerInertia(m_sec, m_dist, l_dist, m_sec / 3.0 + m_dist, inertia)


# ----------------------------------------------------------------------------- plant


@dataclass(frozen=True)
class DEAPlantOutputs:
    """Outputs at ``time_s`` (arrays are copies, shape (3,) unless said; SI units).

    :param time_s: plant time [s].
    :param voltage_v: voltage applied to each finger [V] (0 on a broken finger).
    :param bending_angle_rad: theta [rad].
    :param tip_displacement_m: delta = L_lever tan(theta) [m].
    :param section_length_m: s [m].
    :param capacitance_f: electroded-half capacitance [F].
    :param charge_c: Q = C U [C].
    :param field_v_m: U / t of the electroded half [V/m].
    :param breakdown_strength_v_m: E_b(t) [V/m].
    :param wrinkled: the electroded half carries no tension.
    :param broken_down: latched breakdown.
    :param breakdown_time_s: time of the breakdown [s] (nan if none).
    :param fingertip_position_m: (3, 3) [finger, xyz] in the palm frame (z up, fingers hang
        along -z, bending towards the axis).
    """

    time_s: float
    voltage_v: NDArray[np.float64]
    bending_angle_rad: NDArray[np.float64]
    tip_displacement_m: NDArray[np.float64]
    section_length_m: NDArray[np.float64]
    capacitance_f: NDArray[np.float64]
    charge_c: NDArray[np.float64]
    field_v_m: NDArray[np.float64]
    breakdown_strength_v_m: NDArray[np.float64]
    wrinkled: NDArray[np.bool_]
    broken_down: NDArray[np.bool_]
    breakdown_time_s: NDArray[np.float64]
    fingertip_position_m: NDArray[np.float64]

    @property
    def bending_angle_deg(self) -> NDArray[np.float64]:
        """theta [deg] (edge unit)."""
        return np.degrees(self.bending_angle_rad)


class DEAGripperPlant:
    """Three DEA fingers: state, ``derivatives(t, x, u)``, fixed-step RK4 ``step(dt_s)``.

    Deterministic: a fixed substep (``params.substep_s``, the last one shortened), no randomness.

    :param params: gripper parameters.
    """

    def __init__(self, params: DEAGripperParams | None = None) -> None:
        self.params = params if params is not None else DEAGripperParams()
        fp = self.params.finger
        self.section = SectionModel(fp)
        self.rest_length_m = release_length_m(fp, self.section)
        self.inertia = finger_inertia(fp, self.rest_length_m)
        k_s = self.section.axial_stiffness_n_m(self.rest_length_m)
        k_t = self.section.bending_stiffness_nm_rad(self.rest_length_m)
        zeta = fp.damping_ratio
        self.axial_damping_n_s_m = (
            2.0 * zeta * math.sqrt(max(k_s, 0.0) * self.inertia.axial_mass_kg)
        )
        self.bending_damping_nm_s = (
            2.0 * zeta * math.sqrt(max(k_t, 0.0) * self.inertia.bending_inertia_kg_m2)
        )
        mem = fp.membrane
        self._visc_rate = mem.viscous_shear_modulus_pa / (3.0 * mem.viscosity_pa_s)
        self._l1s = self.section.winding.section_reference_length_m
        az = np.radians(self.params.finger_azimuth_deg)
        self._radial = np.stack([np.cos(az), np.sin(az), np.zeros(3)], axis=1)
        self._statics: DEAStatics | None = None
        self._kernel = DEAKernelModel.from_plant(self)
        self.use_kernel: bool = True
        """True: :meth:`step` runs the compiled kernel; False: :meth:`step_reference`."""
        self.reset()
        # compile (or load from numba's cache) now, not in the first tick: a node being built
        # may take its time, a running tick should not (a stop in it would look like a hang)
        km = self._kernel
        advance(
            self._x.copy(), 0.0, 1e-3, self._u.copy(), self._broken.copy(),
            self._breakdown_time.copy(), km.fp, km.ogden, km.work.copy(),
        )  # fmt: skip

    # ---- state -------------------------------------------------------------------------

    @property
    def n_states(self) -> int:
        """18 (see the module doc for the layout)."""
        return N_STATES

    @property
    def time_s(self) -> float:
        """Plant time [s]."""
        return self._time_s

    @property
    def state(self) -> NDArray[np.float64]:
        """Copy of the state, shape (18,)."""
        return self._x.copy()

    def set_state(self, state: ArrayLike) -> None:
        """Replace the state (shape (18,), finite, s > 0, zeta > 0)."""
        x = np.asarray(state, dtype=np.float64)
        if x.shape != (N_STATES,) or not np.all(np.isfinite(x)):
            raise ModelError(f"state shape={x.shape} must be ({N_STATES},) and finite")
        f = x.reshape(N_FINGERS, STATES_PER_FINGER)
        if np.any(f[:, 0] <= 0.0) or np.any(f[:, 4:] <= 0.0):
            raise ModelError("state: section lengths and viscous stretches must be in (0, inf)")
        self._x = x.copy()
        self._outputs = None

    def rest_state(self) -> NDArray[np.float64]:
        """The released finger at 0 V, relaxed (zeta = lambda_1), shape (18,)."""
        lam = self.rest_length_m / self._l1s
        one = np.array([self.rest_length_m, 0.0, 0.0, 0.0, lam, lam])
        return np.tile(one, N_FINGERS)

    def reset(self) -> None:
        """Back to the rest state at t = 0, 0 V, no breakdown."""
        self._x = self.rest_state()
        self._time_s = 0.0
        self._u = np.zeros(N_FINGERS)
        self._broken = np.zeros(N_FINGERS, dtype=bool)
        self._breakdown_time = np.full(N_FINGERS, math.nan)
        self._outputs: DEAPlantOutputs | None = None

    # ---- input -------------------------------------------------------------------------

    def set_voltage(self, voltage_v: float | Sequence[float] | NDArray) -> None:
        """Hold the voltage of each finger [V] (scalar = all three), each in [0, 1e5].

        :raises ModelError: naming the value and the range (NaN, negative, too large).
        """
        if isinstance(voltage_v, np.ndarray) and voltage_v.shape == (N_FINGERS,):
            u = voltage_v.astype(np.float64)  # a copy (the hot path: every 1 ms segment)
        else:
            u = np.broadcast_to(np.asarray(voltage_v, dtype=np.float64), (N_FINGERS,)).copy()
        if not bool(np.all((u >= 0.0) & (u <= MAX_VOLTAGE_V))):  # NaN fails too
            for i, v in enumerate(u):
                _number(f"voltage_v[{i}]", v, 0.0, MAX_VOLTAGE_V)
        self._u = u
        self._outputs = None

    @property
    def voltage_v(self) -> NDArray[np.float64]:
        """The voltage actually across each finger [V] (0 on a broken-down finger)."""
        return np.where(self._broken, 0.0, self._u)

    @property
    def broken_down(self) -> NDArray[np.bool_]:
        """Latched breakdown flags, shape (3,)."""
        return self._broken.copy()

    # ---- dynamics ----------------------------------------------------------------------

    def derivatives(
        self, t_s: float, x: NDArray[np.float64], u: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """dx/dt at state ``x`` (18,) under finger voltages ``u`` (3,) [V] (module doc).

        Pure: no plant attribute changes; broken-down fingers are not masked here (the plant
        passes 0 V for them).
        """
        del t_s  # autonomous
        xs = x.tolist()
        us = np.asarray(u, dtype=np.float64).tolist()
        out = [0.0] * N_STATES
        forces = self.section.generalized_forces_scalar
        m_ax = self.inertia.axial_mass_kg
        inertia = self.inertia.bending_inertia_kg_m2
        c_s, c_t, rate = self.axial_damping_n_s_m, self.bending_damping_nm_s, self._visc_rate
        for i in range(N_FINGERS):  # plain floats: 3 fingers, numpy overhead would dominate
            k = i * STATES_PER_FINGER
            s, th, vs, vt, za, zb = xs[k : k + STATES_PER_FINGER]
            q_s, q_t, la, lb = forces(s, th, us[i], za, zb)
            out[k] = vs
            out[k + 1] = vt
            out[k + 2] = (q_s - c_s * vs) / m_ax
            out[k + 3] = (q_t - c_t * vt) / inertia
            ea = (la / za) ** 2
            eb = (lb / zb) ** 2
            out[k + 4] = za * rate * (2.0 * ea - 1.0 - 1.0 / ea)  # Eq. (7)
            out[k + 5] = zb * rate * (2.0 * eb - 1.0 - 1.0 / eb)
        return np.array(out)

    def step(self, dt_s: float) -> None:
        """Advance by ``dt_s`` [s] with fixed RK4 substeps at the held voltages; breakdown is
        checked after every substep and latched (see module doc).

        Runs the compiled kernel (:func:`dea_kernel.advance`), bit-identical to
        :meth:`step_reference` (tested); ``use_kernel = False`` selects the reference.

        :raises ModelError: ``dt_s`` not in [0, inf), or the state became non-finite.
        """
        if not self.use_kernel:
            self.step_reference(dt_s)
            return
        dt = float(dt_s)
        if not (math.isfinite(dt) and dt >= 0.0):
            raise ModelError(f"dt_s={dt_s} must be in [0, inf)")
        km = self._kernel
        x = self._x.copy()
        status, t = advance(
            x, self._time_s, dt, self._u, self._broken, self._breakdown_time, km.fp, km.ogden,
            km.work,
        )  # fmt: skip
        if status != STATUS_OK:
            raise ModelError(
                f"state became non-finite at t={t:.6f} s "
                f"(integration.substep_s={self.params.substep_s} too large?)"
            )
        self._x = x
        self._time_s = t
        self._outputs = None

    def step_reference(self, dt_s: float) -> None:
        """:meth:`step` in plain Python and numpy (:meth:`derivatives`, :func:`rk4_step`): the
        reference the kernel is tested against."""
        x = self._x
        t = self._time_s
        for h in substeps(dt_s, self.params.substep_s):
            u = np.where(self._broken, 0.0, self._u)
            x = rk4_step(lambda tt, xx, u=u: self.derivatives(tt, xx, u), t, x, h)
            t += h
            if not np.all(np.isfinite(x)):
                raise ModelError(
                    f"state became non-finite at t={t:.6f} s "
                    f"(integration.substep_s={self.params.substep_s} too large?)"
                )
            f = x.reshape(N_FINGERS, STATES_PER_FINGER)
            field = self.section.field_v_m(f[:, 0], f[:, 1], u)
            strength = self.section.breakdown_strength_v_m(f[:, 0], f[:, 1])
            new = (field >= strength) & ~self._broken & (u > 0.0)
            if np.any(new):
                self._broken = self._broken | new
                self._breakdown_time = np.where(new, t, self._breakdown_time)
        self._x = x
        self._time_s = t
        self._outputs = None

    # ---- electrical coupling -----------------------------------------------------------

    def capacitance_f(self, x: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """Capacitance of each finger [F], shape (3,), as a function of the state (default:
        the current one)."""
        f = (self._x if x is None else np.asarray(x, dtype=np.float64)).reshape(
            N_FINGERS, STATES_PER_FINGER
        )
        return self.section.capacitance_f(f[:, 0], f[:, 1])

    def total_capacitance_f(self, x: NDArray[np.float64] | None = None) -> float:
        """Sum of the three capacitances [F] (the three fingers on one amplifier output)."""
        return float(np.sum(self.capacitance_f(x)))

    def charge_c(self) -> NDArray[np.float64]:
        """Charge Q = C U of each finger [C], shape (3,)."""
        return self.capacitance_f() * self.voltage_v

    def leakage_conductance_s(self) -> float:
        """Conductance loading the amplifier [S]: ``short_conductance_s`` per broken finger
        (an intact VHB membrane's leakage is neglected)."""
        return float(np.count_nonzero(self._broken)) * self.params.short_conductance_s

    # ---- outputs -----------------------------------------------------------------------

    def outputs(self) -> DEAPlantOutputs:
        """Outputs at the current time."""
        if self._outputs is None:
            f = self._x.reshape(N_FINGERS, STATES_PER_FINGER)
            s, th = f[:, 0].copy(), f[:, 1].copy()
            u = self.voltage_v
            sec = self.section
            _, _, wrinkled = sec.fibre_forces_n(s, th, u, f[:, 4], f[:, 5])
            cap = sec.capacitance_f(s, th)
            self._outputs = DEAPlantOutputs(
                time_s=self._time_s,
                voltage_v=u.copy(),
                bending_angle_rad=th,
                tip_displacement_m=np.asarray(
                    tip_displacement_m(th, self.params.finger.lever_length_m)
                ),
                section_length_m=s,
                capacitance_f=cap,
                charge_c=cap * u,
                field_v_m=sec.field_v_m(s, th, u),
                breakdown_strength_v_m=sec.breakdown_strength_v_m(s, th),
                wrinkled=wrinkled & (u > 0.0),
                broken_down=self._broken.copy(),
                breakdown_time_s=self._breakdown_time.copy(),
                fingertip_position_m=self._fingertips(s, th),
            )
        return self._outputs

    def _fingertips(self, s: NDArray, th: NDArray) -> NDArray[np.float64]:
        """Fingertip positions (3, 3): root on the palm circle, arc of the section, then the
        straight distal part; bending moves the tip towards the gripper axis."""
        small = np.abs(th) < 1e-9
        safe = np.where(small, 1.0, th)
        inward = np.where(small, 0.5 * s * th, s * (1.0 - np.cos(th)) / safe)
        down = np.where(small, s, s * np.sin(th) / safe)
        l_d = self.inertia.distal_length_m
        inward = inward + l_d * np.sin(th)
        down = down + l_d * np.cos(th)
        root = self.params.palm_radius_m * self._radial
        tip = root - inward[:, None] * self._radial
        tip[:, 2] -= down
        return tip

    # ---- statics -----------------------------------------------------------------------

    def equilibrium(self, voltage_v: float) -> FingerStatics:
        """Static state of a finger at ``voltage_v`` [V] (quasi-static ramp from 0 V, breakdown
        checked), :meth:`dea.DEAStatics.equilibrium`; the three fingers are identical."""
        if self._statics is None:
            self._statics = DEAStatics(self.params.finger)
        return self._statics.equilibrium(voltage_v)


__all__ = [
    "DEAGripperParams",
    "DEAGripperPlant",
    "DEAPlantOutputs",
    "FingerInertia",
    "MAX_VOLTAGE_V",
    "N_FINGERS",
    "N_STATES",
    "STATES_PER_FINGER",
    "finger_inertia",
]
