"""The inclined-cavity actuator stand as a participant (003_d32e3da1edaa47ab.txt): valve drive
in, chamber filling and bending out.

The stand holds one actuator per design side by side (``actuators:`` of config/cavity_bench.yaml:
by default the 0 deg, 5 deg and hybrid 5/2.5 deg designs of 003 Fig. 2, on valve channels p1, p2,
p3), each fed through its own proportional + directional valve (the :class:`ValveBank`
participant, unchanged). Per tick the plant integrates, per segment of the valve bank's
:class:`DriveSchedule` (same tick):

* the regulator main stage, relief and hose of each channel exactly as the E-Gripper plant does
  (:mod:`soft_gripper_ros.models.regulator`: ISO 6358 main stage from the supply opening with
  set minus hose pressure, relief to atmosphere, hose volume at constant volume, 001 Eq. (19));
* the directional valve and the chamber inlet in series (charge: hose -> chamber, vent: chamber
  -> atmosphere; 001_48d883bd2c40a80c.txt Eq. (21)-(22) via :mod:`pneumatics`, the valve's area
  shared by the channel's chambers, 1/A^2 = 1/(A_valve/n)^2 + 1/A_inlet^2, as the regulator
  module doc states);
* the chamber pressure, 001 Eq. (19) with V = N w_c H_c d + V_dead + S_c theta,
  dV/dt = S_c theta' (all cavity units share the pressure; ``models/cavity.py`` CavityPlant);
* the bending response of :class:`~soft_gripper_ros.models.cavity.DynamicsParams`:
  theta'' = w_n^2 (theta_eq(p) - theta) - 2 zeta w_n theta', theta_eq the static reduced-order
  model of :class:`~soft_gripper_ros.models.cavity.CavityActuator` (003's geometry, the
  2nd-order Yeoh law of 003 Eq. (3)/(10), self-contact), tabulated per actuator on 0..30 kPa at
  0.25 kPa like CavityPlant (linear interpolation),

with fixed RK4 substeps (``dynamics.substep_s``): bit-reproducible, so a replay of the
controller's commands reproduces a run exactly.

Outputs, stamped with the tick's simulated time, frame ``stand``:

* ``/cavity/joint_states`` (JointState): one joint per actuator (its name), position = total
  bending angle theta [rad] (003 Fig. 3/8), velocity [rad/s], effort = the moment of the
  chamber pressure p_gauge S_c [N m]; every tick.
* ``/cavity/chamber_pressure`` (Float64MultiArray, Pa abs, labelled by actuator).
* ``/cavity/tip_displacement`` (Float64MultiArray, m): ``<name>.lateral_m`` and
  ``<name>.longitudinal_m`` of the tip reference point A (003 Fig. 3, Fig. 9): the units'
  static bend distribution at the current pressure scaled to the current angle, chained
  (:meth:`CavityActuator.tip_displacement_m`).
* ``/cavity/self_contact`` (Float64MultiArray): ``<name>`` = number of cavity units whose faces
  touch (the saturation of the 0 deg design, 003 Sec. 4).
* ``/cavity/tips`` (PoseArray, m): the tip points A in the stand frame. Each actuator hangs from
  its mount (``position_m``) along -z and bends towards +x.
* ``/cavity/centerline`` (PoseArray, m, stand frame; every ``centerline_every_ticks``, 0.04 s
  by default: the 3-D view's 25 Hz): per actuator, actuator-major, the neutral line of
  :meth:`CavityActuator.centerline_m` (the fixed end, the end of the base block, the end of each
  cavity unit's constant-curvature arc chained unit by unit, the tip point A after the end
  block: 003 Fig. 3 / Fig. 9, the model's module doc) at the unit bends now, placed like the
  tips (:meth:`CavityStand.centerline_points_m`); its last point of each actuator is that
  actuator's ``/cavity/tips`` point.
* ``/_bench/plant_truth`` (same tick, internal): the instruments' truth (chamber pressure per
  channel: the drive unit's transducer reads the chamber, 003 Sec. 2.4; the tip of the
  ``laser_actuator`` for the bench's fingertip laser; no object, no pull line), the E-Gripper's
  :class:`PlantTruth`, so the unchanged :class:`BenchSensors` participant samples it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from soft_gripper_ros.models.cavity import CavityActuator, CavityParams
from soft_gripper_ros.models.cavity_kernel import integrate
from soft_gripper_ros.models.constants import (
    KAPPA_AIR,
    P_ATM_PA,
    R_AIR_J_PER_KG_K,
    T_SOURCE_K,
    ModelError,
)
from soft_gripper_ros.models.egripper_kernel import _iso6358, _orifice
from soft_gripper_ros.models.integrators import rk4_step, substeps
from soft_gripper_ros.models.pneumatics import (
    DEFAULT_LAMINAR_RATIO,
    chamber_pressure_rate_pa_s,
    flow_function,
    orifice_mass_flow_kg_s,
    series_area_scalar_m2,
)
from soft_gripper_ros.models.regulator import ValveDrive, iso6358_flow_kg_s, regulator_openings
from soft_gripper_ros.sim.participants.base import Participant, TickInfo
from soft_gripper_ros.sim.participants.egripper_plant import TRUTH_TOPIC, PlantTruth
from soft_gripper_ros.sim.participants.ports import (
    Joints,
    LabelledArray,
    Points,
    PortKind,
    PortSpec,
    Published,
    TickInputs,
    Timing,
)
from soft_gripper_ros.sim.participants.valve_bank import DRIVE_TOPIC, drive_input

JOINT_STATES_TOPIC = "/cavity/joint_states"
CHAMBER_PRESSURE_TOPIC = "/cavity/chamber_pressure"
TIP_DISPLACEMENT_TOPIC = "/cavity/tip_displacement"
SELF_CONTACT_TOPIC = "/cavity/self_contact"
TIPS_TOPIC = "/cavity/tips"
CENTERLINE_TOPIC = "/cavity/centerline"
TABLE_MAX_PA: float = 30.0e3
"""Upper end of the static table [Pa gauge] (CavityPlant.TABLE_MAX_PA): setpoints above it are
refused by the valves (config/cavity_bench.yaml ``max_setpoint_gauge_pa``)."""
TABLE_POINTS: int = 121
"""0..30 kPa at 0.25 kPa (CavityPlant's grid)."""
_KRT = KAPPA_AIR * R_AIR_J_PER_KG_K * T_SOURCE_K
_RT = R_AIR_J_PER_KG_K * T_SOURCE_K
_LAM = DEFAULT_LAMINAR_RATIO
_PHI_LAM = float(flow_function(DEFAULT_LAMINAR_RATIO))
_KERNEL_CONSTS = np.array([_RT, _KRT, _LAM, _PHI_LAM])
"""cavity_kernel.rhs's constants: (R T, kappa R T, laminar ratio, phi there)."""


@lru_cache(maxsize=32)
def _unit_table(params: CavityParams) -> NDArray[np.float64]:
    """Static unit bends theta_i(p) [rad] of a design on the table grid, shape (TABLE_POINTS, N)
    (one root-find per unit tilt and grid point: computed once per design and process)."""
    model = CavityActuator(params)
    table = np.array(
        [model.unit_angles_rad(float(p)) for p in np.linspace(0.0, TABLE_MAX_PA, TABLE_POINTS)]
    )
    table.flags.writeable = False
    return table


@dataclass(frozen=True)
class Actuator:
    """One actuator on the stand.

    :param name: joint / label name (e.g. ``deg0``).
    :param params: its design's parameters (config/cavity.yaml + calibration).
    :param channel: the valve channel feeding it.
    :param mount_m: its fixed end in the stand frame [m], (3,).
    """

    name: str
    params: CavityParams
    channel: str
    mount_m: tuple[float, float, float] = (0.0, 0.0, 0.0)


class CavityStand:
    """The pure physics of the stand: hoses, chambers and bending of every actuator.

    State ``x`` (float64): the hose pressure of each channel [Pa abs] (``channels`` order), then
    per actuator the chamber pressure [Pa abs], the bend angle [rad] and its rate [rad/s]
    (blocks of ``n`` = actuator count).

    :param actuators: the actuators (at least one); all share one ``dynamics`` section.
    :raises ModelError: no actuator, duplicate names, or different substeps.
    """

    def __init__(self, actuators: Sequence[Actuator]) -> None:
        if not actuators:
            raise ModelError("actuators=[] must hold at least 1 actuator")
        names = [a.name for a in actuators]
        if len(set(names)) != len(names):
            raise ModelError(f"actuators names {names} must be unique")
        self.actuators = tuple(actuators)
        self.names = tuple(names)
        self.channels = tuple(dict.fromkeys(a.channel for a in actuators))
        self.models = [CavityActuator(a.params) for a in actuators]
        n, nc = len(actuators), len(self.channels)
        self._n, self._nc = n, nc
        self._channel_index = np.array([self.channels.index(a.channel) for a in actuators])
        self._members = np.bincount(self._channel_index, minlength=nc).astype(np.float64)
        dyn = [a.params.dynamics for a in actuators]
        substep = {d.substep_s for d in dyn}
        if len(substep) != 1:
            raise ModelError(f"dynamics.substep_s={sorted(substep)} must be one value")
        self.substep_s = substep.pop()
        geo = [a.params.geometry for a in actuators]
        self._s_c = np.array([g.air_moment_m3 for g in geo])
        self._v0 = np.array(
            [
                g.n_units * g.chamber_width_m * g.chamber_height_m * g.air_gap_m + d.dead_volume_m3
                for g, d in zip(geo, dyn, strict=True)
            ]
        )
        self._inlet = np.array([d.inlet_area_m2 for d in dyn])
        self._wn = np.array([2.0 * math.pi * d.natural_frequency_hz for d in dyn])
        self._zeta = np.array([d.damping_ratio for d in dyn])
        self.table_p_pa = np.linspace(0.0, TABLE_MAX_PA, TABLE_POINTS)
        self._dp = self.table_p_pa[1] - self.table_p_pa[0]
        self.unit_table_rad = [_unit_table(a.params) for a in actuators]
        """Per actuator: static unit bends theta_i(p) [rad], shape (TABLE_POINTS, N)."""
        self.theta_table_rad = np.array([t.sum(axis=1) for t in self.unit_table_rad])
        """theta_eq per actuator on the table grid [rad], shape (n, TABLE_POINTS)."""
        self._k_table = np.ascontiguousarray(self.theta_table_rad, dtype=np.float64)
        self._drives: dict[str, ValveDrive] = {ch: ValveDrive.closed() for ch in self.channels}
        self._set_drive_arrays()
        self.time_s = 0.0
        self.x = self.initial_state()
        self._units_cache: dict[tuple[int, bytes], NDArray[np.float64]] = {}
        self._integrate(self.x.copy(), 0.0)  # load (or compile) the kernel now, not in a tick

    # -- state ------------------------------------------------------------------------------
    def initial_state(self) -> NDArray[np.float64]:
        """Hoses and chambers at atmosphere, actuators straight and at rest."""
        n = self._n
        return np.concatenate(
            [np.full(self._nc, P_ATM_PA), np.full(n, P_ATM_PA), np.zeros(n), np.zeros(n)]
        )

    def split(self, x: NDArray[np.float64]) -> tuple[NDArray, NDArray, NDArray, NDArray]:
        """(hose [Pa abs] (channels), chamber [Pa abs], theta [rad], theta' [rad/s]) views."""
        nc, n = self._nc, self._n
        return x[:nc], x[nc : nc + n], x[nc + n : nc + 2 * n], x[nc + 2 * n :]

    # -- drives -----------------------------------------------------------------------------
    def set_drives(self, drives: Mapping[str, ValveDrive]) -> None:
        """New valve drives by channel (channels not given keep theirs; others are ignored:
        a valve channel that feeds no actuator of the stand)."""
        changed = False
        for ch, drive in drives.items():
            if ch in self._drives and self._drives[ch] is not drive:
                self._drives[ch] = drive
                changed = True
        if changed:
            self._set_drive_arrays()

    def _set_drive_arrays(self) -> None:
        d = [self._drives[ch] for ch in self.channels]
        self._set = np.array([v.set_pressure_pa for v in d])
        self._supply = np.array([v.supply_pressure_pa for v in d])
        self._c_main = np.array([v.main_conductance_m3_s_pa for v in d])
        self._c_relief = np.array([v.relief_conductance_m3_s_pa for v in d])
        self._b = np.array([v.critical_ratio for v in d])
        self._band = np.array([v.proportional_band_pa for v in d])
        self._offset = np.array([v.relief_offset_pa for v in d])
        self._v_hose = np.array([v.hose_volume_m3 for v in d])
        charge = np.array([v.charge for v in d])
        self._charge = charge[self._channel_index]
        path = []
        for k, ch in enumerate(self._channel_index):
            v = d[ch]
            valve = (v.charge_area_m2 if v.charge else v.exhaust_area_m2) / self._members[ch]
            path.append(series_area_scalar_m2(valve, float(self._inlet[k])))
        self._path_area = np.array(path)
        self._fast = {
            "channel": self._channel_index.tolist(),
            "charge": [bool(c) for c in self._charge],
            "path": path,
            "s_c": self._s_c.tolist(),
            "v0": self._v0.tolist(),
            "wn": self._wn.tolist(),
            "zeta": self._zeta.tolist(),
            "table": self.theta_table_rad.tolist(),
            **{
                key: getattr(self, f"_{key}").tolist()
                for key in ("set", "band", "offset", "b", "supply", "c_main", "c_relief")
            },
            "v_hose": self._v_hose.tolist(),
        }
        # the same numbers as arrays for the compiled step (models/cavity_kernel.py)
        f = self._fast
        self._k_act = np.ascontiguousarray(
            np.column_stack(
                [f["channel"], [1.0 if c else 0.0 for c in f["charge"]], f["path"], f["s_c"],
                 f["v0"], f["wn"], f["zeta"]]
            ).astype(np.float64)
        )  # fmt: skip
        self._k_chan = np.ascontiguousarray(
            np.column_stack(
                [f[k] for k in ("set", "band", "offset", "b", "supply", "c_main", "c_relief",
                                "v_hose")]
            ).astype(np.float64)
        )  # fmt: skip

    # -- physics ----------------------------------------------------------------------------
    def equilibrium_rad(self, gauge_pa: NDArray[np.float64]) -> NDArray[np.float64]:
        """theta_eq per actuator at its chamber gauge pressure [rad] (table, clipped to it)."""
        u = np.clip(np.asarray(gauge_pa, dtype=np.float64) / self._dp, 0.0, TABLE_POINTS - 1.0)
        i = np.minimum(u.astype(np.int64), TABLE_POINTS - 2)
        f = u - i
        rows = np.arange(self._n)
        t = self.theta_table_rad
        return t[rows, i] * (1.0 - f) + t[rows, i + 1] * f

    def derivatives(self, t_s: float, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """dx/dt (module doc) with the held drives."""
        del t_s
        hose, p, theta, omega = self.split(x)
        upstream = np.where(self._charge, hose[self._channel_index], P_ATM_PA)
        flow = orifice_mass_flow_kg_s(upstream, p, self._path_area)  # + into the chamber
        supply_open, relief_open = regulator_openings(self._set, hose, self._band, self._offset)
        main = supply_open * iso6358_flow_kg_s(
            self._supply, hose, self._c_main, self._b, DEFAULT_LAMINAR_RATIO
        )
        relief = relief_open * iso6358_flow_kg_s(
            hose, P_ATM_PA, self._c_relief, self._b, DEFAULT_LAMINAR_RATIO
        )
        to_chambers = np.bincount(
            self._channel_index, weights=np.where(self._charge, flow, 0.0), minlength=self._nc
        )
        d_hose = _KRT * (main - relief - to_chambers) / self._v_hose
        volume = self._v0 + self._s_c * np.maximum(theta, 0.0)
        d_p = chamber_pressure_rate_pa_s(p, volume, self._s_c * omega, flow)
        target = self.equilibrium_rad(p - P_ATM_PA)
        acc = self._wn**2 * (target - theta) - 2.0 * self._zeta * self._wn * omega
        return np.concatenate([d_hose, d_p, omega, acc])

    def fast_derivatives(self, t_s: float, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """:meth:`derivatives` in scalar form (the compiled scalar flow laws of
        ``models/egripper_kernel.py``, Python floats: a stand has a handful of actuators, where
        numpy's per-call overhead dominates); tested equal to :meth:`derivatives`."""
        del t_s
        nc, n = self._nc, self._n
        xs = x.tolist()
        hose, p = xs[:nc], xs[nc : nc + n]
        theta, omega = xs[nc + n : nc + 2 * n], xs[nc + 2 * n :]
        d = self._fast
        to_chambers = [0.0] * nc
        out = [0.0] * (nc + 3 * n)
        for k in range(n):
            c = d["channel"][k]
            charge = d["charge"][k]
            q = _orifice(hose[c] if charge else P_ATM_PA, p[k], d["path"][k], _LAM, _PHI_LAM)
            if charge:
                to_chambers[c] += q
            s_c = d["s_c"][k]
            volume = d["v0"][k] + s_c * max(theta[k], 0.0)
            out[nc + k] = KAPPA_AIR * (_RT * q - p[k] * s_c * omega[k]) / volume
            u = min(max((p[k] - P_ATM_PA) / self._dp, 0.0), TABLE_POINTS - 1.0)
            i = min(int(u), TABLE_POINTS - 2)
            f = u - i
            row = d["table"][k]
            target = row[i] * (1.0 - f) + row[i + 1] * f
            wn = d["wn"][k]
            out[nc + n + k] = omega[k]
            out[nc + 2 * n + k] = wn * wn * (target - theta[k]) - 2.0 * d["zeta"][k] * wn * omega[k]
        for c in range(nc):
            err = d["set"][c] - hose[c]
            band = d["band"][c]
            supply_open = min(max(err / band, 0.0), 1.0)
            relief_open = min(max((-err - d["offset"][c]) / band, 0.0), 1.0)
            b = d["b"][c]
            main = supply_open * _iso6358(d["supply"][c], hose[c], d["c_main"][c], b, _LAM)
            relief = relief_open * _iso6358(hose[c], P_ATM_PA, d["c_relief"][c], b, _LAM)
            out[c] = _KRT * (main - relief - to_chambers[c]) / d["v_hose"][c]
        return np.array(out)

    def step(self, dt_s: float) -> None:
        """Advance ``dt_s`` with fixed RK4 substeps, drives held: one compiled call
        (:func:`soft_gripper_ros.models.cavity_kernel.integrate`, the arithmetic of
        :meth:`fast_derivatives` and ``integrators.rk4_step``; :meth:`step_python` is that
        reference)."""
        steps = substeps(dt_s, self.substep_s)  # validates dt_s; the kernel splits it alike
        x = self.x.copy()
        self._integrate(x, float(dt_s))
        self.x = x
        for h in steps:
            self.time_s += h

    def _integrate(self, x: NDArray[np.float64], dt_s: float) -> None:
        integrate(x, dt_s, float(self.substep_s), self._nc, self._k_act, self._k_table,
                  float(self._dp), self._k_chan, _KERNEL_CONSTS)  # fmt: skip

    def step_python(self, dt_s: float) -> None:
        """:meth:`step` in Python (``rk4_step`` on :meth:`fast_derivatives`): the reference
        the compiled step is tested against."""
        for h in substeps(dt_s, self.substep_s):
            self.x = rk4_step(self.fast_derivatives, self.time_s, self.x, h)
            self.time_s += h

    # -- outputs ----------------------------------------------------------------------------
    def unit_angles_rad(self, k: int) -> NDArray[np.float64]:
        """Actuator ``k``'s unit bends now [rad], (N,), read-only: the static distribution at
        its chamber pressure (table) scaled to its current angle (CavityPlant.outputs). Kept
        for the state it was computed at (a tick asks for it up to three times per actuator)."""
        key = (k, self.x.tobytes())
        cached = self._units_cache.get(key)
        if cached is None:
            if len(self._units_cache) > 64:
                self._units_cache.clear()
            cached = self._units_cache[key] = self._unit_angles_now(k)
            cached.flags.writeable = False
        return cached

    def _unit_angles_now(self, k: int) -> NDArray[np.float64]:
        _, p, theta, _ = self.split(self.x)
        u = min(max((p[k] - P_ATM_PA) / self._dp, 0.0), TABLE_POINTS - 1.0)
        i = min(int(u), TABLE_POINTS - 2)
        f = u - i
        table = self.unit_table_rad[k]
        units = table[i] * (1.0 - f) + table[i + 1] * f
        total = float(units.sum())
        if total > 1e-12:
            return units * (float(theta[k]) / total)
        n_units = self.actuators[k].params.geometry.n_units
        return np.full(n_units, float(theta[k]) / n_units)

    def pressure_moment_nm(self) -> NDArray[np.float64]:
        """The moment the chamber pressure exerts on each actuator, p_gauge S_c [N m] (virtual
        work, models/cavity.py module doc), shape (n,)."""
        _, p, _, _ = self.split(self.x)
        return (p - P_ATM_PA) * self._s_c

    def tip_displacement_m(self, k: int) -> tuple[float, float]:
        """(lateral, longitudinal) displacement of actuator ``k``'s tip point A [m]."""
        return self.models[k].tip_displacement_m(self.unit_angles_rad(k))

    def units_in_contact(self, k: int) -> int:
        """Cavity units of actuator ``k`` whose faces touch now."""
        m = self.models[k]
        return int(np.sum(self.unit_angles_rad(k) > m.contact_angle_rad[m._unit_group]))  # noqa: SLF001

    def tip_point_m(self, k: int, lateral_m: float, longitudinal_m: float) -> tuple[float, ...]:
        """Tip point A in the stand frame [m]: the mount, minus z along the undeformed axis,
        plus x towards the bending side."""
        mx, my, mz = self.actuators[k].mount_m
        length = self.actuators[k].params.geometry.length_m
        return (mx + lateral_m, my, mz - (length - longitudinal_m))

    def centerline_points_m(self, k: int) -> NDArray[np.float64]:
        """Actuator ``k``'s neutral line in the stand frame [m], shape (N + 3, 3): the
        :meth:`CavityActuator.centerline_m` points (axial z, lateral x) at the unit bends now,
        placed as :meth:`tip_point_m` places the tip (mount, minus z along the undeformed axis,
        plus x towards the bending side)."""
        line = self.models[k].centerline_m(self.unit_angles_rad(k))
        mx, my, mz = self.actuators[k].mount_m
        return np.column_stack([mx + line[:, 1], np.full(len(line), my), mz - line[:, 0]])


class CavityPlantParticipant(Participant):
    """The actuator stand on the bench (module doc).

    :param stand: the physics.
    :param state_every_ticks: period of pressure, displacement, contact and tips [ticks].
    :param laser_actuator: the actuator whose tip the bench's fingertip laser sees.
    :param frame_id: frame of the positions.
    :param centerline_every_ticks: period of ``/cavity/centerline`` [ticks].
    :raises ModelError: an unknown laser actuator, a period < 1, or actuators whose
        centerlines have different point counts (the view splits the points equally).
    """

    default_name = "cavity_plant"

    def __init__(
        self,
        stand: CavityStand,
        state_every_ticks: int = 1,
        laser_actuator: str | None = None,
        frame_id: str = "stand",
        centerline_every_ticks: int = 4,
    ) -> None:
        self.stand = stand
        self._state_every = max(1, int(state_every_ticks))
        if int(centerline_every_ticks) < 1:
            raise ModelError(f"centerline_every_ticks={centerline_every_ticks} must be >= 1")
        self._centerline_every = int(centerline_every_ticks)
        units = {a.name: a.params.geometry.n_units for a in stand.actuators}
        if len(set(units.values())) != 1:
            raise ModelError(
                f"actuators n_units={units} must be equal: /cavity/centerline carries the same "
                "number of points per actuator"
            )
        name = laser_actuator or stand.names[0]
        if name not in stand.names:
            raise ModelError(f"laser_actuator={name!r} must be one of {list(stand.names)}")
        self._laser = stand.names.index(name)
        self.frame_id = frame_id

    def inputs(self) -> list[PortSpec]:
        return [drive_input()]

    def outputs(self) -> list[PortSpec]:
        s = self._state_every
        return [
            PortSpec(JOINT_STATES_TOPIC, PortKind.JOINTS, "rad, rad/s, N m", "bend per actuator"),
            PortSpec(CHAMBER_PRESSURE_TOPIC, PortKind.ARRAY, "Pa abs", every_ticks=s),
            PortSpec(TIP_DISPLACEMENT_TOPIC, PortKind.ARRAY, "m", "003 Fig. 9", every_ticks=s),
            PortSpec(SELF_CONTACT_TOPIC, PortKind.ARRAY, "units", every_ticks=s),
            PortSpec(TIPS_TOPIC, PortKind.POINTS, "m", "tip points A", every_ticks=s),
            PortSpec(
                CENTERLINE_TOPIC,
                PortKind.POINTS,
                "m",
                "neutral lines, actuator-major",
                every_ticks=self._centerline_every,
            ),
            PortSpec(
                TRUTH_TOPIC,
                PortKind.ARRAY,
                description="instrument truth",
                timing=Timing.SAME_TICK,
                value_type=PlantTruth,
            ),
        ]

    def step(self, tick: TickInfo, inputs: TickInputs) -> list[Published]:
        stand = self.stand
        schedule = inputs.latest(DRIVE_TOPIC)
        for duration_s, drives in schedule.segments if schedule is not None else ():
            stand.set_drives(drives)
            if tick.index > 0 and duration_s > 0.0:
                stand.step(duration_s)
        _, p, theta, omega = stand.split(stand.x)
        stamp, frame = tick.stamp_ns, self.frame_id
        line = {ch: P_ATM_PA for ch in stand.channels}
        for k, a in enumerate(stand.actuators):
            line[a.channel] = float(p[k])  # one chamber per channel (several: the last one)
        disp = [stand.tip_displacement_m(k) for k in range(len(stand.names))]
        tips = [stand.tip_point_m(k, *d) for k, d in enumerate(disp)]
        nan3 = (math.nan, math.nan, math.nan)
        pubs = [
            Published(
                JOINT_STATES_TOPIC,
                Joints(
                    stamp,
                    frame,
                    stand.names,
                    tuple(theta.tolist()),
                    tuple(omega.tolist()),
                    tuple(stand.pressure_moment_nm().tolist()),
                ),
            ),
            Published(TRUTH_TOPIC, PlantTruth(line, tips[self._laser], nan3, 0.0)),
        ]
        if tick.index % self._state_every == 0:
            names = stand.names
            pubs.append(Published(CHAMBER_PRESSURE_TOPIC, LabelledArray(names, tuple(p.tolist()))))
            labels = tuple(f"{n}.{q}" for n in names for q in ("lateral_m", "longitudinal_m"))
            values = tuple(float(v) for d in disp for v in d)
            pubs.append(Published(TIP_DISPLACEMENT_TOPIC, LabelledArray(labels, values)))
            contact = tuple(float(stand.units_in_contact(k)) for k in range(len(names)))
            pubs.append(Published(SELF_CONTACT_TOPIC, LabelledArray(names, contact)))
            pubs.append(Published(TIPS_TOPIC, Points.of(stamp, frame, tips)))
        if tick.index % self._centerline_every == 0:
            lines = [stand.centerline_points_m(k) for k in range(len(stand.names))]
            pubs.append(Published(CENTERLINE_TOPIC, Points.of(stamp, frame, np.vstack(lines))))
        return pubs
