"""``soft-gripper calibrate``: fit the E-Gripper's calibrated parameters on the in-process bench.

Every evaluation runs the real bench (:class:`soft_gripper_ros.sim.bench.Bench`: valves -> plant
-> sensors -> controller, one tick per hop), so what is calibrated is what the demo shows. Two
independent fits, in this order, each on one published result of 001_48d883bd2c40a80c.txt:

1. **Response time** (001 Sec. 4.2, Table 2, E-Gripper row: 66, 138, 192, 277, 321 ms at 30 ..
   150 kPa). Sequence ``response_time_test`` with no object on the bench (the free-finger rig of
   001 Fig. 11: ``mechanics.object_mounted: false``). Two scale factors on the nominal values of
   config/egripper.yaml: the ISO 6358 conductance of the finger channels' regulator main stage
   (``valves.p1/p2/p3.proportional.sonic_conductance_m3_s_pa``; the flow restriction that
   carries the response time, choked from the supply while the regulator is open,
   ``models/regulator.py``) and the segment damping C_j (001 Eq. 17; the nominal C_j is critical
   damping, so the factor is the damping ratio). Least squares on the relative errors ``t_model / t_paper - 1``
   (``scipy.optimize.least_squares``, trust-region reflective, log-scaled factors, bounds).
   The response time is the finger's: the slowest segment's 90 % rise (the three are charged in
   parallel and 001 follows each with the laser; ``control/runners.py``), not the fingertip
   laser's, which saturates as the finger curls (it made the fitted curve flatter than Table 2:
   +12 % at 30 kPa, -15 % at 150 kPa).
2. **Gripping force** (001 Sec. 4.3.1, Fig. 14: 35 N at 150 kPa). Sequence ``load_test_150``
   (reseat, close to 150 kPa, pull until slip), the sphere mounted. One parameter, the static
   friction coefficient ``mu_static`` (``mu_kinetic`` kept at 0.75 ``mu_static``, the 20-30 %
   drop of silicone sliding), root of ``F(mu) - 35 N`` with ``scipy.optimize.brentq`` inside the
   physical range [0.2, 1.0] of silicone rubber on aluminium; since F(mu) can jump (slip is
   detected on a threshold), the better of the two points 2.5e-3 either side of the root is kept.

Nothing else is fitted: the first-contact pressure, the force at the other pressures (linearity)
and the response-time shape are predictions of the geometry in config/egripper.yaml.

The result is written to config/egripper_calibration.yaml under the key paths of
config/egripper.yaml (merged on top of it by the bench and by ``EGripperParams.from_yaml``), plus
a ``fit:`` section (ignored by the model) recording the targets, residuals, optimizer, command and
date. ``--check`` compares the current file with the targets and writes nothing (exit 1 when a
value is outside the tolerance of config/paper_reference.yaml); ``--quick`` warm-starts from the
current file with a small evaluation budget.
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import datetime
import math
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from scipy.optimize import brentq, least_squares

from soft_gripper_ros.paths import config_path
from soft_gripper_ros.report import PAPER_001, load_reference
from soft_gripper_ros.sim.config import load_bench_config, read_yaml

SEGMENT_KEYS: tuple[str, ...] = ("s1", "s2", "s3")
"""Segments of config/egripper.yaml (s1 = tip)."""

RESPONSE_SEQUENCE: str = "response_time_test"
"""Sequence run for the response-time fit (001 Sec. 4.2)."""

FORCE_SEQUENCE: str = "load_test_150"
"""Sequence run for the friction fit (the 150 kPa point of 001 Sec. 4.3.1)."""

FORCE_PRESSURE_KPA: float = 150.0
"""Grip pressure of the force target [kPa gauge] (001 Sec. 4.3.1, Fig. 14)."""

MU_BOUNDS: tuple[float, float] = (0.2, 1.0)
"""Physical range of the static friction coefficient of silicone rubber on aluminium [-]."""

SEAT_SEQUENCE: str = "sphere_grasp_load_test"
"""Sequence run for the workspace-height fit (its load test gives the grip onset, 001 Fig. 14)."""

GRIP_ONSET_KPA: float = 43.0
"""001 Sec. 4.3: "the enveloping grip of the sphere is accomplished at approximately 43 kPa,
where there is a minimum gripping force": the onset of the held-force line (issue 6 decision)."""

SEAT_BOUNDS: tuple[float, float] = (0.0, 0.045)
"""Workspace (seat) height of the sphere above the finger-base plane [m] (001 gives no value; "the
marked workspace", Sec. 4.3.1). Lower 0: the palm face flush with the finger bases (below -2.9 mm
the straight open fingers already touch the seated sphere). Upper 45 mm: from ~30 mm up only the
fingertip's last link holds the sphere under load (a pinch, not 001's enveloping grip), and from
~42 mm the 35 N at 150 kPa needs mu_static > 1 (MU_BOUNDS); the wrapped 180 mm finger ends at the
sphere's equator at ~85 mm. Session-6 study (docs/ARCHITECTURE.md, "Why the grip onset
misses"): no seat in [-2.9, 85] mm gives an onset of 43 kPa +-10 % with R^2 >= 0.98."""

MU_KINETIC_RATIO: float = 0.75
"""mu_kinetic / mu_static (silicone sliding friction 20-30 % below static; kept fixed)."""

SCALE_BOUNDS: tuple[float, float] = (0.05, 20.0)
"""Bounds of the main-stage conductance scale factor [-]."""

FINGER_CHANNELS: tuple[str, ...] = ("p1", "p2", "p3")
"""Valve channels of the finger segments (the load channel is not fitted)."""

DAMPING_RATIO: float = 0.3
"""Damping ratio zeta of the segments (factor on the nominal C_j, which is critical damping),
held, not fitted. Fitted together with the flow restriction on Table 2 it runs to ~0.09 (the
lower the damping, the faster the low-pressure rise), where the fingers ring through the holds
(hold ripple > 1 deg, against <= 0.3 deg); the response time is the flow restriction's to carry
(001 Sec. 4.2). 0.3: the loss factor of silicone rubber (tan delta ~ 0.1-0.2 at 5-20 Hz, zeta ~
tan delta / 2) plus the air and hinge friction of a jointed finger; the fingers then settle
within ~2 periods, without visible ringing."""

DAMPING_SCALE_BOUNDS: tuple[float, float] = (0.05, 2.0)
"""Bounds of the damping scale factor [-]. The nominal C_j is critical damping, so the factor
is the damping ratio zeta: at least 0.05 (silicone rubber's own loss factor tan(delta) ~ 0.1 at
the 5-20 Hz of a bending finger gives zeta ~ tan(delta) / 2; a real finger has more, from the air
and the hinges), at most 2 (strongly overdamped)."""

JACOBIAN_STEP: float = 0.05
"""Finite-difference step of the response-time Jacobian in log(scale factor) (5 %) [-]."""

DEFAULT_OUTPUT: str = "egripper_calibration.yaml"
"""Calibration file name in config/ (config/bench.yaml ``calibration``)."""


NDArrayLike = Any
"""numpy array (kept loose for the annotations of the bench helpers)."""


class CalibrationError(ValueError):
    """A calibration input is unusable (missing target, bad file, bench run without result)."""


# ----------------------------------------------------------------------------- parameters


@dataclass(frozen=True)
class CalibratedValues:
    """The fitted quantities, as scale factors on config/egripper.yaml plus the friction.

    :param conductance_scale: factor on the nominal main-stage conductance
        ``valves.default.proportional.sonic_conductance_m3_s_pa`` of p1, p2, p3 [-].
    :param damping_scale: factor on the three nominal ``segments.s*.damping_nm_s_rad`` [-].
    :param mu_static: static friction coefficient sphere/finger skin [-], in :data:`MU_BOUNDS`.
    :param seat_offset_m: the rig's workspace (seat) height: palm face / seated sphere above the
        finger-base plane (``mechanics.palm_pad_offset_m``) [m], in :data:`SEAT_BOUNDS`.
    """

    conductance_scale: float = 1.0
    damping_scale: float = DAMPING_RATIO
    mu_static: float = 0.8
    seat_offset_m: float = 0.005

    def __post_init__(self) -> None:
        for name, (low, high) in (
            ("conductance_scale", SCALE_BOUNDS),
            ("damping_scale", DAMPING_SCALE_BOUNDS),
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and low <= value <= high):
                raise CalibrationError(f"{name}={value!r} must be in [{low:g}, {high:g}]")
        low, high = MU_BOUNDS
        if not (math.isfinite(self.mu_static) and low <= self.mu_static <= high):
            raise CalibrationError(f"mu_static={self.mu_static!r} must be in [{low:g}, {high:g}]")
        low, high = SEAT_BOUNDS
        if not (math.isfinite(self.seat_offset_m) and low <= self.seat_offset_m <= high):
            raise CalibrationError(
                f"seat_offset_m={self.seat_offset_m!r} must be in [{low:g}, {high:g}]"
            )


def nominal_model(bench_config: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """config/egripper.yaml as written (no calibration merged): the base of every scale factor.

    :param bench_config: the bench configuration (default config/bench.yaml).
    """
    cfg = bench_config if bench_config is not None else load_bench_config()
    return read_yaml(cfg["model"])


def model_overrides(
    values: CalibratedValues, nominal: Mapping[str, Any], object_mounted: bool = True
) -> dict[str, Any]:
    """Absolute key-path overrides for :class:`Bench` (they replace any calibration file value).

    :param values: the calibrated quantities.
    :param nominal: config/egripper.yaml as loaded by :func:`nominal_model`.
    :param object_mounted: False for the free-finger response-time rig (001 Fig. 11).
    :returns: ``{"segments": {...}, "mechanics": {...}}`` in the layout of config/egripper.yaml.
    """
    segments = {}
    for key in SEGMENT_KEYS:
        seg = nominal["segments"][key]
        segments[key] = {
            "damping_nm_s_rad": float(seg["damping_nm_s_rad"]) * values.damping_scale,
        }
    conductance = nominal_conductance(nominal) * values.conductance_scale
    return {
        "segments": segments,
        "valves": {
            ch: {"proportional": {"sonic_conductance_m3_s_pa": conductance}}
            for ch in FINGER_CHANNELS
        },
        "mechanics": {
            "mu_static": values.mu_static,
            "mu_kinetic": MU_KINETIC_RATIO * values.mu_static,
            "palm_pad_offset_m": values.seat_offset_m,
            "object_mounted": object_mounted,
        },
    }


def nominal_conductance(nominal: Mapping[str, Any]) -> float:
    """The nominal main-stage conductance of the finger channels [m^3/(s Pa)].

    :raises CalibrationError: when config/egripper.yaml does not give one (> 0).
    """
    try:
        value = float(nominal["valves"]["default"]["proportional"]["sonic_conductance_m3_s_pa"])
    except (KeyError, TypeError, ValueError):
        value = 0.0
    if not value > 0.0:
        raise CalibrationError(
            "config/egripper.yaml valves.default.proportional.sonic_conductance_m3_s_pa must be "
            "> 0 (the nominal main-stage conductance the calibration scales)"
        )
    return value


def values_from_file(data: Mapping[str, Any], nominal: Mapping[str, Any]) -> CalibratedValues:
    """Recover the scale factors and mu from a calibration mapping (the written file).

    :raises CalibrationError: when a key is missing or the segments disagree on a factor.
    """
    try:
        segs = data["segments"]
        inlet = [
            float(data["valves"][ch]["proportional"]["sonic_conductance_m3_s_pa"])
            / nominal_conductance(nominal)
            for ch in FINGER_CHANNELS
        ]
        damping = [
            float(segs[k]["damping_nm_s_rad"]) / float(nominal["segments"][k]["damping_nm_s_rad"])
            for k in SEGMENT_KEYS
        ]
        mu = float(data["mechanics"]["mu_static"])
        seat = float(
            data["mechanics"].get(
                "palm_pad_offset_m",
                (nominal.get("mechanics") or {}).get("palm_pad_offset_m", 0.005),
            )
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise CalibrationError(f"calibration file lacks a fitted key: {exc!r}") from None
    for name, factors in (
        ("valves.p*.proportional.sonic_conductance_m3_s_pa", inlet),
        ("segments.*.damping_nm_s_rad", damping),
    ):
        if max(factors) - min(factors) > 1e-6 * max(factors):
            raise CalibrationError(
                f"{name} scale factors {factors} must be equal (one factor is fitted)"
            )
    return CalibratedValues(float(np.mean(inlet)), float(np.mean(damping)), mu, seat)


# ----------------------------------------------------------------------------- bench runs


@dataclass(frozen=True)
class Targets:
    """The published values fitted to (config/paper_reference.yaml, 001 rows).

    :param pressures_kpa: Table 2 pressures [kPa].
    :param response_time_s: Table 2 E-Gripper response times [s].
    :param response_tolerance: relative tolerance claimed for them [-].
    :param force_n: gripping force at :data:`FORCE_PRESSURE_KPA` [N].
    :param force_tolerance: relative tolerance claimed for it [-].
    """

    pressures_kpa: tuple[float, ...]
    response_time_s: tuple[float, ...]
    response_tolerance: float
    force_n: float
    force_tolerance: float

    @classmethod
    def from_reference(cls, reference: Mapping[str, Any] | None = None) -> Targets:
        """Read the targets from config/paper_reference.yaml.

        :raises CalibrationError: when a target is missing.
        """
        ref = (reference or load_reference())[PAPER_001]
        rt = ref["response_time"]
        force = {
            float(p["pressure_kpa"]): float(p["value"]) for p in ref["gripping_force"]["points"]
        }
        if FORCE_PRESSURE_KPA not in force:
            raise CalibrationError(
                f"paper_reference.yaml has no gripping force at {FORCE_PRESSURE_KPA:g} kPa"
            )
        return cls(
            pressures_kpa=tuple(float(p["pressure_kpa"]) for p in rt["points"]),
            response_time_s=tuple(float(p["value"]) for p in rt["points"]),
            response_tolerance=float(rt["tolerance"]),
            force_n=force[FORCE_PRESSURE_KPA],
            force_tolerance=float(ref["gripping_force"]["tolerance"]),
        )


@dataclass
class BenchRunner:
    """Runs the bench sequences for a set of calibrated values (counts the runs).

    :param nominal: config/egripper.yaml (see :func:`nominal_model`).
    :param targets: the published values.
    :param log: progress printer (``print`` by default; a no-op in tests).
    """

    nominal: Mapping[str, Any]
    targets: Targets
    log: Callable[[str], None] = print
    runs: int = 0
    bench_wall_s: float = 0.0
    history: list[tuple[str, CalibratedValues, Any]] = field(default_factory=list)

    def _run(self, sequence: str, overrides: dict[str, Any]) -> list[Any]:
        from soft_gripper_ros.sim.bench import Bench

        start = time.monotonic()
        bench = Bench(model_overrides=overrides, autostart=[sequence])
        result = bench.run(max_sim_time_s=120.0)
        self.runs += 1
        self.bench_wall_s += time.monotonic() - start
        return result.results

    def segment_response_times(self, values: CalibratedValues) -> dict[float, list[float]]:
        """Per-segment response times [s] of ``response_time_test`` (001 Sec. 4.2, Fig. 12):
        the controller's ``segment_response_time`` rows (the 90 % rise of each segment angle of
        finger 0 from the directional-valve command, the rows whose slowest is Table 2's
        ``response_time``), per pressure, ``[tip, middle, root]``."""
        rows = self._run(RESPONSE_SEQUENCE, model_overrides(values, self.nominal, False))
        out: dict[float, list[float]] = {}
        for r in rows:
            if r.quantity == "segment_response_time":
                per = out.setdefault(float(r.condition["pressure_kpa"]), [math.nan] * 3)
                per[int(r.condition["segment"]) - 1] = float(r.value)
        self.log(
            "  segment response times (tip, middle, root) ms: "
            + "; ".join(
                f"{p:g} kPa " + "/".join(f"{v * 1e3:.0f}" for v in ts) for p, ts in out.items()
            )
        )
        return out

    def response_times_s(
        self, values: CalibratedValues, pressures_kpa: Sequence[float] | None = None
    ) -> NDArrayLike:
        """Response times [s] of ``response_time_test`` (no object), ordered as the targets.

        :param pressures_kpa: the pressures to return (default: all Table 2 points); the whole
            sequence always runs.
        :returns: (n,) times; nan where the bench gave no value.
        """
        rows = self._run(RESPONSE_SEQUENCE, model_overrides(values, self.nominal, False))
        measured = {
            float(r.condition["pressure_kpa"]): float(r.value)
            for r in rows
            if r.quantity == "response_time"
        }
        wanted = self.targets.pressures_kpa if pressures_kpa is None else tuple(pressures_kpa)
        times = np.array([measured.get(float(p), math.nan) for p in wanted])
        self.history.append(("response_time", values, times))
        self.log(
            f"  run {self.runs:3d}: conductance x{values.conductance_scale:.4f} damping "
            f"x{values.damping_scale:.4f} -> " + ", ".join(f"{t * 1e3:.1f}" for t in times) + " ms"
        )
        return times

    def grip_onset(self, values: CalibratedValues) -> tuple[float, list[dict[str, Any]]]:
        """Grip onset [kPa] of ``sphere_grasp_load_test`` (nan if none) and its result rows.

        The onset is :func:`soft_gripper_ros.report.grip_onset_kpa` of the load test: the zero
        of the straight line through the held points (001 Fig. 14).
        """
        from soft_gripper_ros.report import grip_onset_kpa
        from soft_gripper_ros.sim.bench import result_dicts

        rows = result_dicts(self._run(SEAT_SEQUENCE, model_overrides(values, self.nominal, True)))
        force = {
            float(r["condition"]["pressure_kpa"]): float(r["value"])
            for r in rows
            if r["quantity"] == "gripping_force" and r["value"] is not None
        }
        touch = [r["value"] for r in rows if r["quantity"] == "first_contact_pressure"]
        first = float(touch[-1]) / 1e3 if touch and touch[-1] is not None else None
        onset, _ = grip_onset_kpa(force, first)
        value = math.nan if onset is None else float(onset)
        self.history.append(("grip_onset", values, value))
        self.log(
            f"  run {self.runs:3d}: seat {values.seat_offset_m * 1e3:.2f} mm, mu "
            f"{values.mu_static:.4f} -> grip onset {value:.1f} kPa"
        )
        return value, rows

    def gripping_force_n(self, values: CalibratedValues) -> float:
        """Pull-off force [N] of ``load_test_150`` (nan when the bench gave no value)."""
        rows = self._run(FORCE_SEQUENCE, model_overrides(values, self.nominal, True))
        force = math.nan
        for r in rows:
            if r.quantity == "gripping_force":
                force = float(r.value)
            elif r.quantity == "gripping_force_lower_bound":
                force = float(r.value)  # no slip: the grip held at least this
        self.history.append(("gripping_force", values, force))
        self.log(f"  run {self.runs:3d}: mu_static {values.mu_static:.4f} -> {force:.2f} N")
        return force


# ----------------------------------------------------------------------------- fits


@dataclass(frozen=True)
class ResponseFit:
    """Result of the response-time fit."""

    conductance_scale: float
    damping_scale: float
    model_s: tuple[float, ...]
    relative_residuals: tuple[float, ...]
    nfev: int
    status: str


@dataclass(frozen=True)
class ForceFit:
    """Result of the friction fit."""

    mu_static: float
    model_n: float
    residual_n: float
    evaluations: int
    status: str


def fit_response(
    runner: BenchRunner,
    start: CalibratedValues,
    max_nfev: int = 40,
    tolerance: float = 1e-3,
) -> ResponseFit:
    """Least squares on the Table 2 relative errors over log(conductance scale); the damping
    ratio is held at ``start.damping_scale`` (:data:`DAMPING_RATIO`, not fitted: see there).

    :param runner: the bench runner.
    :param start: starting values (``damping_scale`` and ``mu_static`` are carried through).
    :param max_nfev: evaluation budget of ``least_squares``.
    :param tolerance: ``xtol``/``ftol`` of ``least_squares``.
    """
    targets = np.array(runner.targets.response_time_s)
    cache: dict[float, np.ndarray] = {}

    def residuals(z: np.ndarray) -> np.ndarray:
        key = round(float(z[0]), 12)
        if key not in cache:
            values = dataclasses.replace(start, conductance_scale=float(np.exp(z[0])))
            times = runner.response_times_s(values)
            # a missing point counts as a 100 % error (keeps the optimizer away from it)
            cache[key] = np.where(np.isfinite(times), times / targets - 1.0, 1.0)
        return cache[key]

    lower = np.log([SCALE_BOUNDS[0]])
    upper = np.log([SCALE_BOUNDS[1]])

    def jacobian(z: np.ndarray) -> np.ndarray:
        # forward difference with an absolute step of JACOBIAN_STEP in log scale: the bench
        # metric is interpolated between ticks, so a tiny relative step only sees noise
        base = residuals(z)
        step = JACOBIAN_STEP if z[0] + JACOBIAN_STEP <= upper[0] else -JACOBIAN_STEP
        return ((residuals(z + step) - base) / step)[:, None]

    z0 = np.clip(np.log([start.conductance_scale]), lower + 1e-9, upper - 1e-9)
    sol = least_squares(
        residuals,
        z0,
        jac=jacobian,
        bounds=(lower, upper),
        method="trf",
        x_scale=1.0,
        xtol=tolerance,
        ftol=tolerance,
        max_nfev=max_nfev,
    )
    best = residuals(sol.x)
    return ResponseFit(
        conductance_scale=float(np.exp(sol.x[0])),
        damping_scale=start.damping_scale,
        model_s=tuple(float(t) for t in (best + 1.0) * targets),
        relative_residuals=tuple(float(r) for r in best),
        nfev=int(sol.nfev),
        status=str(sol.message),
    )


def fit_friction(
    runner: BenchRunner,
    start: CalibratedValues,
    bracket: tuple[float, float] = MU_BOUNDS,
    xtol: float = 2.5e-3,
) -> ForceFit:
    """Root of ``F(mu_static) - F_paper`` on ``load_test_150`` (Brent), within ``bracket``.

    When the target is outside what the bracket can give, the bound nearer to it is returned
    (mu stays physical) and the residual says by how much the target is missed.

    :param runner: the bench runner.
    :param start: carries the response-fit values.
    :param bracket: search interval of mu_static, inside :data:`MU_BOUNDS`.
    :param xtol: absolute tolerance on mu_static.
    """
    target = runner.targets.force_n
    cache: dict[float, float] = {}

    def force(mu: float) -> float:
        key = round(mu, 9)
        if key not in cache:
            values = dataclasses.replace(start, mu_static=mu)
            cache[key] = runner.gripping_force_n(values)
        return cache[key]

    low, high = bracket
    f_low, f_high = force(low) - target, force(high) - target
    if not (math.isfinite(f_low) and math.isfinite(f_high)):
        raise CalibrationError(
            f"load_test_150 gave no force at mu_static={low:g} or {high:g} "
            f"({f_low + target}, {f_high + target})"
        )
    if f_low * f_high > 0.0:
        mu = low if abs(f_low) < abs(f_high) else high
        status = f"target {target:g} N not bracketed by mu_static in [{low:g}, {high:g}]"
    else:
        root = float(brentq(lambda m: force(m) - target, low, high, xtol=xtol))
        # F(mu) is piecewise smooth with jumps (the slip is detected on a threshold, stick-slip
        # can add a re-grip): the root may sit on a jump, where the last digit of mu decides the
        # outcome. Take the better of the two points xtol either side of it instead.
        sides = [min(max(root + d, low), high) for d in (-xtol, xtol)]
        mu = min(sides, key=lambda m: abs(force(m) - target))
        jump = abs(force(sides[1]) - force(sides[0]))
        status = (
            f"brentq root {root:.4f}; F = {force(sides[0]):.2f} / {force(sides[1]):.2f} N at "
            f"mu -/+ {xtol:g}; the closer one is kept"
            + (f" (F jumps by {jump:.2f} N there)" if jump > 0.05 * target else "")
        )
    value = force(mu)
    return ForceFit(mu, value, value - target, len(cache), status)


@dataclass(frozen=True)
class SeatFit:
    """Result of the workspace-height fit."""

    seat_offset_m: float
    onset_kpa: float
    evaluations: int
    status: str
    rows: tuple[dict[str, Any], ...] = ()


def fit_seat(
    runner: BenchRunner,
    start: CalibratedValues,
    target_kpa: float = GRIP_ONSET_KPA,
    bracket: tuple[float, float] = SEAT_BOUNDS,
    xtol: float = 5.0e-4,
) -> SeatFit:
    """Root of ``onset(seat) - 43 kPa`` (Brent) over the workspace height, the other values held.

    A higher seat holds the sphere further out of the fingers, which reach it later and wrap it
    less: the onset falls with the height (ARCHITECTURE.md sensitivity table). Where the bracket
    does not contain the target, the nominal height is kept and the status says so.

    :param runner: the bench runner.
    :param start: the other calibrated values.
    :param target_kpa: the onset to reach [kPa].
    :param bracket: search interval [m].
    :param xtol: absolute tolerance on the height [m].
    """
    cache: dict[float, tuple[float, list[dict[str, Any]]]] = {}

    def onset(seat: float) -> float:
        key = round(seat, 9)
        if key not in cache:
            cache[key] = runner.grip_onset(dataclasses.replace(start, seat_offset_m=seat))
        value = cache[key][0]
        return value if math.isfinite(value) else 1.0e3  # no onset: far away (no held line)

    low, high = bracket
    f_low, f_high = onset(low) - target_kpa, onset(high) - target_kpa
    if f_low * f_high > 0.0:
        # not reachable: keep the nominal height rather than move the geometry to a bound that
        # does not reach the target either
        seat = start.seat_offset_m
        status = (
            f"target {target_kpa:g} kPa not reached by the seat in [{low * 1e3:g}, "
            f"{high * 1e3:g}] mm (onset {f_low + target_kpa:.1f} / {f_high + target_kpa:.1f} kPa "
            f"there); the nominal {seat * 1e3:g} mm is kept"
        )
    else:
        seat = float(brentq(lambda h: onset(h) - target_kpa, low, high, xtol=xtol))
        status = f"brentq root {seat * 1e3:.2f} mm (xtol {xtol * 1e3:g} mm)"
    onset(seat)
    return SeatFit(
        seat, cache[round(seat, 9)][0], len(cache), status, tuple(cache[round(seat, 9)][1])
    )


# ----------------------------------------------------------------------------- the file


def calibration_document(
    response: ResponseFit,
    friction: ForceFit,
    nominal: Mapping[str, Any],
    targets: Targets,
    command: str,
    wall_s: float,
    runs: int,
    date: str | None = None,
    seat: SeatFit | None = None,
) -> dict[str, Any]:
    """The calibration mapping: fitted values at their key paths + the ``fit:`` record."""
    values = CalibratedValues(
        response.conductance_scale,
        response.damping_scale,
        friction.mu_static,
        seat.seat_offset_m if seat is not None else CalibratedValues().seat_offset_m,
    )
    doc = model_overrides(values, nominal, True)
    del doc["mechanics"]["object_mounted"]  # a bench set-up choice, not a fitted value
    for seg in doc["segments"].values():
        for key, value in seg.items():
            seg[key] = float(f"{value:.9g}")
    for ch in doc["valves"].values():
        prop = ch["proportional"]
        for key, value in prop.items():
            prop[key] = float(f"{value:.9g}")
    for key, value in doc["mechanics"].items():
        doc["mechanics"][key] = float(f"{value:.9g}")
    today = date or datetime.date.today().isoformat()
    doc["fit"] = {
        "paper": PAPER_001,
        "command": command,
        "date": today,
        "bench": "soft_gripper_ros.sim.bench.Bench (valves -> plant -> sensors -> controller)",
        "runs": runs,
        "wall_s": round(wall_s, 1),
        "response_time": {
            "fitted": [
                "valves.p1/p2/p3.proportional.sonic_conductance_m3_s_pa = conductance_scale x "
                "config/egripper.yaml valves.default",
            ],
            "held": [
                "segments.s1/s2/s3.damping_nm_s_rad = damping_scale x config/egripper.yaml "
                f"(damping ratio {DAMPING_RATIO}, not fitted: calibration.egripper.DAMPING_RATIO)",
            ],
            "target": "001 Sec. 4.2, Table 2, E-Gripper row",
            "sequence": f"{RESPONSE_SEQUENCE} (mechanics.object_mounted: false, 001 Fig. 11)",
            "conductance_scale": round(response.conductance_scale, 6),
            "damping_scale": round(response.damping_scale, 6),
            "pressures_kpa": list(targets.pressures_kpa),
            "paper_s": list(targets.response_time_s),
            "model_s": [round(t, 5) for t in response.model_s],
            "relative_residuals": [round(r, 4) for r in response.relative_residuals],
            "tolerance": targets.response_tolerance,
            "optimizer": (
                "scipy.optimize.least_squares (trf, log-scaled conductance factor, bounds "
                f"{list(SCALE_BOUNDS)}, forward-difference Jacobian, step {JACOBIAN_STEP} in log; "
                "residual t_model/t_paper - 1)"
            ),
            "at_bound": [
                name
                for name, value, (low, high) in (
                    ("conductance_scale", response.conductance_scale, SCALE_BOUNDS),
                )
                if value <= low * (1 + 1e-3) or value >= high * (1 - 1e-3)
            ],
            "nfev": response.nfev,
            "status": response.status,
        },
        "gripping_force": {
            "fitted": [
                "mechanics.mu_static",
                f"mechanics.mu_kinetic = {MU_KINETIC_RATIO} x mu_static (fixed ratio)",
            ],
            "target": "001 Sec. 4.3.1, Fig. 14: 35 N at 150 kPa",
            "sequence": FORCE_SEQUENCE,
            "pressure_kpa": FORCE_PRESSURE_KPA,
            "paper_n": targets.force_n,
            "model_n": round(friction.model_n, 3),
            "residual_n": round(friction.residual_n, 3),
            "tolerance": targets.force_tolerance,
            "mu_static": round(friction.mu_static, 5),
            "mu_bounds": list(MU_BOUNDS),
            "optimizer": (
                "scipy.optimize.brentq on F(mu_static) - 35 N, then the better of root -/+ xtol"
            ),
            "evaluations": friction.evaluations,
            "status": friction.status,
        },
        "not_fitted": (
            "first-contact pressure, all-segments contact, the force at the other pressures "
            "(linearity from the grip onset) and the response-time shape are predictions of "
            "config/egripper.yaml"
        ),
    }
    if seat is not None:
        doc["fit"]["workspace_height"] = {
            "fitted": [
                "mechanics.palm_pad_offset_m (the rig's seat: sphere against the palm face, this "
                "far above the finger-base plane)"
            ],
            "target": (
                "001 Sec. 4.3: enveloping grip at approximately 43 kPa, read as the grip onset "
                "(zero of the straight line through the held load-test points, 001 Fig. 14)"
            ),
            "sequence": SEAT_SEQUENCE,
            "paper_kpa": GRIP_ONSET_KPA,
            "model_kpa": round(seat.onset_kpa, 2),
            "tolerance": 0.10,
            "seat_offset_m": round(seat.seat_offset_m, 6),
            "bounds_m": list(SEAT_BOUNDS),
            "optimizer": "scipy.optimize.brentq on onset(seat) - 43 kPa",
            "evaluations": seat.evaluations,
            "status": seat.status,
        }
    else:
        del doc["mechanics"]["palm_pad_offset_m"]
    return doc


HEADER = """\
# Calibrated parameters of the E-Gripper plant, written by `soft-gripper calibrate`
# (soft_gripper_ros/calibration/egripper.py). Same key paths as config/egripper.yaml, merged on
# top of it by the bench and EGripperParams.from_yaml; the `fit:` section records what each value
# was fitted to (001_48d883bd2c40a80c.txt Table 2 and Sec. 4.3.1) and is ignored by the model.
# Do not edit by hand: rerun the command.
"""


def dump_calibration(doc: Mapping[str, Any]) -> str:
    """The calibration mapping as YAML text (header comment + block style, key order kept).

    Floats are written with a decimal point and a signed exponent (``2.0e-07``), which PyYAML's
    YAML 1.1 resolver reads back as floats.
    """
    return HEADER + yaml.safe_dump(dict(doc), sort_keys=False, default_flow_style=False, width=99)


def write_calibration(doc: Mapping[str, Any], path: Path) -> None:
    """Write :func:`dump_calibration` to ``path`` (parent directories created)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(dump_calibration(doc), encoding="utf-8")


def load_calibration(path: Path) -> dict[str, Any]:
    """Read a calibration file back.

    :raises CalibrationError: when the file is missing or not a mapping.
    """
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise CalibrationError(
            f"calibration file {str(path)!r} not found (run: soft-gripper calibrate)"
        ) from None
    if not isinstance(data, Mapping):
        raise CalibrationError(f"calibration file {str(path)!r} must hold a mapping")
    return copy.deepcopy(dict(data))


# ----------------------------------------------------------------------------- command


def check(runner: BenchRunner, values: CalibratedValues) -> bool:
    """Run both targets with ``values`` and print the comparison; True when all within tolerance.

    :param runner: the bench runner.
    :param values: the calibrated values to check.
    """
    t = runner.targets
    times = runner.response_times_s(values)
    ok = True
    for p, paper, model in zip(t.pressures_kpa, t.response_time_s, times, strict=True):
        err = model / paper - 1.0 if math.isfinite(model) else math.inf
        good = abs(err) <= t.response_tolerance
        ok &= good
        runner.log(
            f"response time {p:5.0f} kPa: paper {paper * 1e3:6.1f} ms, model "
            f"{model * 1e3:6.1f} ms, {err * 100:+6.1f} % ({'ok' if good else 'OUTSIDE'} "
            f"+-{t.response_tolerance * 100:.0f} %)"
        )
    force = runner.gripping_force_n(values)
    err = force / t.force_n - 1.0 if math.isfinite(force) else math.inf
    good = abs(err) <= t.force_tolerance
    ok &= good
    runner.log(
        f"gripping force {FORCE_PRESSURE_KPA:g} kPa: paper {t.force_n:.1f} N, model {force:.2f} N, "
        f"{err * 100:+6.1f} % ({'ok' if good else 'OUTSIDE'} +-{t.force_tolerance * 100:.0f} %)"
    )
    return bool(ok)


def main(argv: list[str] | None = None) -> int:
    """``soft-gripper calibrate [--check] [--output FILE] [--quick]``.

    :param argv: command-line arguments (default ``sys.argv[1:]``).
    :returns: 0 on success; 1 when ``--check`` finds a value outside its tolerance.
    """
    parser = argparse.ArgumentParser(
        prog="soft-gripper calibrate", description=__doc__.splitlines()[0]
    )
    parser.add_argument(
        "--check",
        action="store_true",
        help="compare the current calibration with the targets, write nothing (exit 1 if outside)",
    )
    parser.add_argument(
        "--output",
        type=Path,
        default=None,
        help=f"calibration file to write (default config/{DEFAULT_OUTPUT})",
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help="warm start from the current file with a small evaluation budget",
    )
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    bench_config = load_bench_config()
    nominal = nominal_model(bench_config)
    targets = Targets.from_reference()
    runner = BenchRunner(nominal, targets)
    current_path = config_path(str(bench_config.get("calibration", DEFAULT_OUTPUT)))
    output = args.output if args.output is not None else current_path
    started = time.monotonic()

    if args.check:
        values = values_from_file(load_calibration(current_path), nominal)
        print(
            f"checking {current_path}: conductance x{values.conductance_scale:.4f}, damping "
            f"x{values.damping_scale:.4f}, mu_static {values.mu_static:.4f}"
        )
        ok = check(runner, values)
        print(
            f"{'within' if ok else 'OUTSIDE'} tolerance ({runner.runs} bench runs, "
            f"{time.monotonic() - started:.1f} s)"
        )
        return 0 if ok else 1

    if args.quick:
        try:
            start = values_from_file(load_calibration(current_path), nominal)
        except CalibrationError:
            start = CalibratedValues()
        start = dataclasses.replace(start, damping_scale=DAMPING_RATIO)
        budget, tol, mu_bracket = (
            6,
            1e-2,
            (
                max(MU_BOUNDS[0], start.mu_static - 0.1),
                min(MU_BOUNDS[1], start.mu_static + 0.1),
            ),
        )
    else:
        start, budget, tol, mu_bracket = CalibratedValues(), 40, 1e-3, MU_BOUNDS

    print(f"response-time fit ({RESPONSE_SEQUENCE}, no object, Table 2 of {PAPER_001})")
    response = fit_response(runner, start, max_nfev=budget, tolerance=tol)
    print(
        f"  -> conductance x{response.conductance_scale:.4f}, damping x{response.damping_scale:.4f}, "
        "residuals " + ", ".join(f"{r * 100:+.1f} %" for r in response.relative_residuals)
    )
    fitted = dataclasses.replace(
        start, conductance_scale=response.conductance_scale, damping_scale=response.damping_scale
    )
    print(f"workspace-height fit ({SEAT_SEQUENCE}, grip onset {GRIP_ONSET_KPA:g} kPa)")
    seat_bracket = SEAT_BOUNDS
    if args.quick:
        seat_bracket = (
            max(SEAT_BOUNDS[0], start.seat_offset_m - 0.005),
            min(SEAT_BOUNDS[1], start.seat_offset_m + 0.005),
        )
    seat = fit_seat(runner, fitted, bracket=seat_bracket)
    print(f"  -> seat {seat.seat_offset_m * 1e3:.2f} mm: onset {seat.onset_kpa:.1f} kPa")
    fitted = dataclasses.replace(fitted, seat_offset_m=seat.seat_offset_m)
    print(f"friction fit ({FORCE_SEQUENCE}, {targets.force_n:g} N at {FORCE_PRESSURE_KPA:g} kPa)")
    friction = fit_friction(runner, fitted, bracket=mu_bracket)
    segments = runner.segment_response_times(
        dataclasses.replace(fitted, mu_static=friction.mu_static)
    )
    # the friction moves the held-force line: record the onset with the final values
    final_onset, _ = runner.grip_onset(dataclasses.replace(fitted, mu_static=friction.mu_static))
    seat = dataclasses.replace(
        seat,
        onset_kpa=final_onset,
        status=f"{seat.status}; with the fitted mu_static the onset is {final_onset:.1f} kPa",
    )
    print(
        f"  -> mu_static {friction.mu_static:.4f}: {friction.model_n:.2f} N "
        f"({friction.residual_n:+.2f} N, {friction.status})"
    )
    command = "soft-gripper calibrate" + (" --quick" if args.quick else "")
    doc = calibration_document(
        response,
        friction,
        nominal,
        targets,
        command,
        time.monotonic() - started,
        runner.runs,
        seat=seat,
    )
    doc["fit"]["response_time"]["segment_response_s"] = {
        f"{p:g} kPa": [round(v, 4) for v in ts] for p, ts in segments.items()
    }
    doc["fit"]["response_time"]["segment_order_tip_middle_root"] = {
        f"{p:g} kPa": bool(ts[0] < ts[1] < ts[2]) for p, ts in segments.items()
    }
    write_calibration(doc, output)
    print(f"wrote {output} ({runner.runs} bench runs, {time.monotonic() - started:.1f} s wall)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
