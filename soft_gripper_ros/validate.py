"""``soft-gripper validate``: every quantitative claim of the four seed papers, our model beside it.

One table (paper, quantity, paper value, ours, error, tolerance, role, verdict) built from the
code paths that compute each number elsewhere in the project, nothing re-implemented:

* **001 E-Gripper** (001_48d883bd2c40a80c.txt): the in-process bench
  (:class:`soft_gripper_ros.sim.bench.Bench`, the demo's and the calibration's code path) runs
  ``response_time_test`` and ``sphere_grasp_load_test``; :func:`soft_gripper_ros.report.summary_rows`
  turns its results into Table 2 response times, the 35 N force, the grip onset (43 kPa), the
  force linearity and the per-segment response ordering.
* **000 DEA finger** (000_8ebb97c6a9db4847.txt): the four 5.4 kV points of Fig. 11 on the static
  model (:func:`soft_gripper_ros.calibration.dea.paper_rows`).
* **002 variable stiffness** (002_355e6b7c7f7f9547.txt): the GA against Table 1, 710.9 g
  (calibration), 1313 g (reported), stiffness vs Pa / Pv
  (:func:`soft_gripper_ros.calibration.varstiff.validation_rows`, seeded quick GA).
* **003 inclined cavity** (003_d32e3da1edaa47ab.txt): 4 / 16 kPa calibration points, the 0 deg
  8 kPa prediction (58.8 deg FEM; 56 deg experiment reported), the saturation
  (:func:`soft_gripper_ros.calibration.cavity.validation_rows`, plus :func:`saturation_row`).

Verdicts: ``PASS`` / ``FAIL`` for calibration and prediction rows (``FAIL`` = outside the row's
tolerance or no value), ``-`` for reported rows. A failing row listed in :data:`KNOWN_MISSES` (the
misses documented in the tests as strict xfails and in the calibration files) prints as
``FAIL (known)``. Exit code: 1 when a calibration / prediction row fails that is not a known miss
(the rows are named on stderr); known misses make the exit code 1 only with ``--strict``. A known
miss that passes again prints ``PASS (known miss: remove it from KNOWN_MISSES)``.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

PAPERS: dict[str, str] = {
    "000": "000_8ebb97c6a9db4847.txt",
    "001": "001_48d883bd2c40a80c.txt",
    "002": "002_355e6b7c7f7f9547.txt",
    "003": "003_d32e3da1edaa47ab.txt",
}
"""Seed number -> seed file name (the ``paper`` field of every row)."""

PAPER_ALIASES: dict[str, str] = {
    "dea": "000",
    "egripper": "001",
    "varstiff": "002",
    "cavity": "003",
}
"""Gripper name -> seed number (``--only egripper`` = ``--only 001``)."""

PAPER_TITLES: dict[str, str] = {
    "000": "DEA finger (Ouyang et al. 2022)",
    "001": "E-Gripper (Wu, Li, Guo 2019)",
    "002": "Variable-stiffness gripper (Zhao et al. 2024)",
    "003": "Inclined-cavity actuator (Yu & Fu 2023)",
}

KNOWN_MISSES: dict[str, str] = {
    "grip onset": "no seat height in its physical range (-2.9 to ~85 mm, friction refitted at "
    "each) gives 43 kPa +-10 % with R^2 >= 0.98: below ~70 kPa the grip cannot hold the sphere "
    "(docs/ARCHITECTURE.md, 'Why the grip onset misses'); the nominal seat is kept; "
    "test/test_paper_validation.py strict xfail",
    "DEA 1-layer 350 % tip displacement at 5.4 kV": "the electroded half of the 1-layer 350 % "
    "finger goes slack (wrinkles) well below 5.4 kV and its bending saturates below the paper's; "
    "test/test_dea_calibration.py strict xfail",
}
"""Claimed rows that are documented misses (quantity -> where it is documented and why). They
print as ``FAIL (known)`` and change the exit code only with ``--strict``."""

SATURATION_SLOPE_FRACTION: float = 0.25
"""The 0 deg actuator 'reaches its limit' (003 Sec. 4) where d theta / dp has fallen below this
fraction of its 4-6 kPa value (a knee criterion chosen here, not fitted; the row is reported)."""

PAPER_SATURATION_KPA: float = 14.0
"""003 Sec. 4: 'the bending angle ... will reach its limit when the pressure load reaches 14 kPa
for the zero-degree-angle soft actuator'."""


# ----------------------------------------------------------------------------- rows


def verdict(row: Mapping[str, Any]) -> str:
    """``PASS`` / ``FAIL`` for a calibration or prediction row, ``-`` for a reported one.

    The R^2 row of 001 (``gripping force linearity``) is checked against its minimum (the
    value in config/paper_reference.yaml, in the quantity text); every other claimed row by
    ``|error| <= tolerance``.
    """
    if row["role"] == "reported":
        return "-"
    if row["value"] is None or (
        isinstance(row["value"], float) and not math.isfinite(row["value"])
    ):
        return "FAIL"
    if str(row["quantity"]).startswith("gripping force linearity"):
        from soft_gripper_ros.report import load_reference

        need = float(load_reference()[PAPERS["001"]]["gripping_force_linearity"]["min_r2"])
        return "PASS" if row["value"] >= need else "FAIL"
    if row["tolerance"] is None or row["error"] is None:
        return "FAIL"
    return "PASS" if abs(row["error"]) <= row["tolerance"] + 1e-12 else "FAIL"


def shown_verdict(row: Mapping[str, Any]) -> str:
    """:func:`verdict` with the known misses marked."""
    v = verdict(row)
    if row["quantity"] in KNOWN_MISSES:
        return "FAIL (known)" if v == "FAIL" else f"{v} (known miss: remove it from KNOWN_MISSES)"
    return v


def egripper_rows(curves: dict[str, Any] | None = None) -> list[dict[str, Any]]:
    """001 rows from one in-process bench run of the two test sequences (seeded, deterministic).

    :param curves: when given, filled with the data of the plots (response times, forces).
    """
    from soft_gripper_ros.report import summary_rows
    from soft_gripper_ros.sim.bench import Bench, result_dicts

    bench = Bench(autostart=["response_time_test", "sphere_grasp_load_test"])
    res = bench.run(max_sim_time_s=120.0)
    results = result_dicts(res.results)
    rows = summary_rows(results)
    if not bench.controller.autostart_done:
        rows.append(
            {
                "paper": PAPERS["001"],
                "quantity": "bench sequences finished within 120 s of simulated time",
                "paper_value": None,
                "value": None,
                "unit": "-",
                "error": None,
                "tolerance": None,
                "role": "prediction",
            }
        )
    if curves is not None:
        curves["egripper_results"] = results
    return rows


def dea_rows(curves: dict[str, Any] | None = None) -> list[dict[str, Any]]:
    """000 rows: the four 5.4 kV points on the static model (calibrated finger).

    :param curves: when given, filled with angle / displacement vs voltage per variant.
    """
    from soft_gripper_ros.calibration.dea import PAPER_POINTS, load_params, paper_rows
    from soft_gripper_ros.models.dea import DEAStatics

    finger = load_params().finger
    rows = paper_rows(finger)
    if curves is not None:
        volts = [v * 300.0 for v in range(19)]  # 0 .. 5.4 kV
        out = {}
        for point in PAPER_POINTS:
            states = DEAStatics(
                finger.variant(layers=point.layers, prestretch=point.prestretch)
            ).sweep(volts)
            out[point.label] = {
                "voltage_v": [s.voltage_v for s in states],
                "angle_deg": [s.bending_angle_deg for s in states],
                "displacement_mm": [s.tip_displacement_m * 1e3 for s in states],
                "paper_mm": point.displacement_mm,
                "paper_deg": point.angle_deg,
            }
        curves["dea"] = out
    return rows


def varstiff_rows(
    curves: dict[str, Any] | None = None, ga_kwargs: Mapping[str, Any] | None = None
) -> list[dict[str, Any]]:
    """002 rows (:func:`soft_gripper_ros.calibration.varstiff.validation_rows`).

    :param ga_kwargs: GA budget (default the seeded quick GA of the calibration module).
    :param curves: when given, filled with stiffness / load / free bend vs Pa and Pv.
    """
    import numpy as np

    from soft_gripper_ros.calibration import varstiff as cal
    from soft_gripper_ros.models.varstiff import VarStiffStatics, series_angle_rad

    params = cal.load_params()
    rows = cal.validation_rows(params, ga_kwargs=ga_kwargs)
    if curves is not None:
        general = VarStiffStatics(params.with_mode("general"))
        vs = VarStiffStatics(params.with_mode("variable_stiffness"))
        pa = np.linspace(5e3, 90e3, 35)
        pv = [0.0, -15e3, -30e3, -45e3, -60e3]
        curves["varstiff"] = {
            "pa_pa": pa.tolist(),
            "pv_pa": pv,
            "stiffness_general": [general.stiffness_nm_rad(p) for p in pa],
            "stiffness_vs": {v: [vs.stiffness_nm_rad(p, v) for p in pa] for v in pv},
            "load_general_kg": [general.max_load_kg(p) for p in pa],
            "load_vs_kg": {v: [vs.max_load_kg(p, v) for p in pa] for v in pv},
            "angle_exact": [general.equilibrium_angle_rad(p) for p in pa],
            "angle_series": [
                series_angle_rad(p, params.geometry, params.shear_modulus_pa) for p in pa
            ],
            "paper_general_kg": cal.GENERAL_LOAD_KG,
            "paper_vs_kg": cal.VS_LOAD_KG,
        }
    return rows


def saturation_kpa(
    bend_angle_rad: Callable[[float], float], step_kpa: float = 0.25
) -> float | None:
    """Lowest pressure in [6, 16] kPa where d theta / dp < :data:`SATURATION_SLOPE_FRACTION` x
    its 4-6 kPa value [kPa] (central differences on a ``step_kpa`` grid; None: never)."""
    ref = (bend_angle_rad(6e3) - bend_angle_rad(4e3)) / 2.0
    p = 6.0
    while p <= 16.0 + 1e-9:
        slope = (bend_angle_rad((p + step_kpa) * 1e3) - bend_angle_rad((p - step_kpa) * 1e3)) / (
            2.0 * step_kpa
        )
        if slope < SATURATION_SLOPE_FRACTION * ref:
            return p
        p += step_kpa
    return None


def cavity_rows(curves: dict[str, Any] | None = None) -> list[dict[str, Any]]:
    """003 rows (:func:`soft_gripper_ros.calibration.cavity.validation_rows`) plus the 0 deg
    saturation pressure beside the paper's 14 kPa (reported).

    :param curves: when given, filled with angle vs pressure per design.
    """
    from soft_gripper_ros.calibration import cavity as cal
    from soft_gripper_ros.models.cavity import DESIGNS, CavityActuator

    rows = cal.validation_rows()
    act0 = CavityActuator(cal.load_design("deg0"))
    sat = saturation_kpa(act0.bend_angle_rad)
    index = next(i for i, r in enumerate(rows) if r["quantity"].startswith("deg0 slope ratio"))
    rows.insert(
        index + 1,
        {
            "paper": PAPERS["003"],
            "quantity": f"deg0 saturation pressure (slope < {SATURATION_SLOPE_FRACTION:g} x 4-6 kPa)",
            "paper_value": PAPER_SATURATION_KPA * 1e3,
            "value": None if sat is None else sat * 1e3,
            "unit": "Pa",
            "error": None if sat is None else (sat - PAPER_SATURATION_KPA) / PAPER_SATURATION_KPA,
            "tolerance": None,
            "role": "reported",
        },
    )
    if curves is not None:
        pressures = [0.5e3 * k for k in range(0, 37)]
        actuators = {d: CavityActuator(cal.load_design(d)) for d in DESIGNS}
        curves["cavity"] = {
            "pressure_pa": pressures,
            "angle_rad": {
                d: [a.bend_angle_rad(p) for p in pressures] for d, a in actuators.items()
            },
            "paper_deg": dict(cal.TARGETS_DEG),
            "paper_8kpa_fem_deg": cal.PREDICTION_8KPA_FEM_DEG,
            "paper_8kpa_exp_deg": cal.PREDICTION_8KPA_EXP_DEG,
            "saturation_kpa": sat,
        }
    return rows


SECTIONS: dict[str, Callable[..., list[dict[str, Any]]]] = {
    "001": egripper_rows,
    "000": dea_rows,
    "002": varstiff_rows,
    "003": cavity_rows,
}
"""Seed number -> row builder, in the order of the table."""


def collect(
    papers: Sequence[str] | None = None,
    curves: dict[str, Any] | None = None,
    log: Callable[[str], None] | None = None,
) -> list[dict[str, Any]]:
    """Rows of the selected papers (default all), each with its ``verdict``.

    :param papers: seed numbers (``000`` .. ``003``).
    :param curves: filled with plot data when given.
    :param log: progress printer (one line per paper with its wall time).
    """
    rows: list[dict[str, Any]] = []
    for key, build in SECTIONS.items():
        if papers is not None and key not in papers:
            continue
        start = time.monotonic()
        section = build(curves)
        for r in section:
            r["verdict"] = shown_verdict(r)
        rows.extend(section)
        if log is not None:
            log(
                f"  {PAPERS[key]} ({PAPER_TITLES[key]}): {len(section)} rows, "
                f"{time.monotonic() - start:.1f} s"
            )
    return rows


def failures(rows: Sequence[Mapping[str, Any]], strict: bool = False) -> list[Mapping[str, Any]]:
    """Claimed rows that fail; known misses only with ``strict``."""
    return [
        r for r in rows if verdict(r) == "FAIL" and (strict or r["quantity"] not in KNOWN_MISSES)
    ]


# ----------------------------------------------------------------------------- output


DISPLAY_UNITS: dict[str, tuple[str, float]] = {
    "s": ("ms", 1e3),
    "Pa": ("kPa", 1e-3),
    "rad": ("deg", 180.0 / math.pi),
    "m": ("mm", 1e3),
    "kg": ("g", 1e3),
}
"""Unit of a row -> (shown unit, factor) in the tables (the JSON keeps SI / the row's unit)."""


def _show(value: Any, unit: str) -> str:
    if value is None:
        return "-"
    shown, factor = DISPLAY_UNITS.get(unit, (unit, 1.0))
    v = float(value) * factor
    if not math.isfinite(v):
        return "-"
    text = f"{v:.4g}" if abs(v) < 1e5 else f"{v:.4e}"
    return f"{text} {shown}" if shown not in ("-", "") else text


def table_cells(row: Mapping[str, Any]) -> list[str]:
    """paper, quantity, paper value, ours, error, tolerance, role, verdict (as text)."""
    err = "-" if row["error"] is None else f"{row['error'] * 100:+.2f} %"
    tol = "-" if row["tolerance"] is None else f"±{row['tolerance'] * 100:.3g} %"
    return [
        row["paper"][:3],
        str(row["quantity"]),
        _show(row["paper_value"], row["unit"]),
        _show(row["value"], row["unit"]),
        err,
        tol,
        str(row["role"]),
        str(row.get("verdict", shown_verdict(row))),
    ]


HEADER: tuple[str, ...] = (
    "paper",
    "quantity",
    "paper value",
    "ours",
    "error",
    "tolerance",
    "role",
    "verdict",
)


def format_text(rows: Sequence[Mapping[str, Any]]) -> str:
    """The fixed-width table."""
    cells = [list(HEADER)] + [table_cells(r) for r in rows]
    widths = [max(len(c[i]) for c in cells) for i in range(len(HEADER))]
    right = {2, 3, 4, 5}
    lines = []
    for n, c in enumerate(cells):
        lines.append(
            "  ".join(
                (c[i].rjust(widths[i]) if i in right else c[i].ljust(widths[i]))
                for i in range(len(HEADER))
            ).rstrip()
        )
        if n == 0:
            lines.append("  ".join("-" * w for w in widths))
    return "\n".join(lines)


def format_markdown(rows: Sequence[Mapping[str, Any]], command: str) -> str:
    """docs/VALIDATION.md: one section per paper, the known misses, how to reproduce."""
    out = [
        "# Validation against the seed papers",
        "",
        f"Generated by `{command}` (soft_gripper_ros/validate.py); do not edit by hand, rerun "
        "the command. Every row is computed from the committed configuration (config/*.yaml, "
        "config/*_calibration.yaml) on the code path the rest of the project uses: the "
        "in-process E-Gripper bench (the demo's and the calibration's), the DEA static model, "
        "the variable-stiffness statics and GA (seeded quick budget), the cavity reduced-order "
        "model.",
        "",
        "Roles: **calibration** = a parameter was fitted to this number "
        "(docs/MODELS.md says which); **prediction** = nothing was fitted to it, the claim is "
        "the tolerance; **reported** = shown beside the paper with no claim. Verdict `FAIL "
        "(known)`: a documented miss (listed below); `soft-gripper validate` exits 1 on any "
        "other failing calibration / prediction row, and on the known misses too with "
        "`--strict`.",
        "",
        "Units in the table: ms, kPa, deg, mm, g where the row's SI unit is s, Pa, rad, m, kg "
        "(`--json` keeps the rows' units, in the format of `soft-gripper demo --json`).",
        "",
    ]
    claimed = [r for r in rows if r["role"] != "reported"]
    passed = sum(verdict(r) == "PASS" for r in claimed)
    out += [
        "## Summary",
        "",
        f"{passed} of {len(claimed)} calibration / prediction rows within their tolerance. "
        "Known misses (documented, `FAIL (known)`):",
        "",
    ]
    out += [f"- **{q}**: {why}" for q, why in KNOWN_MISSES.items()]
    out.append("")
    for key in SECTIONS:
        name = PAPERS[key]
        section = [r for r in rows if r["paper"] == name]
        if not section:
            continue
        out += [f"## {key}: {PAPER_TITLES[key]} (`{name}`)", ""]
        out.append("| " + " | ".join(HEADER[1:]) + " |")
        out.append("|" + "|".join(["---"] * (len(HEADER) - 1)) + "|")
        for r in section:
            cells = table_cells(r)[1:]
            cells = [c.replace("|", "\\|") for c in cells]
            if r["role"] != "reported":
                cells[-1] = f"**{cells[-1]}**"
            out.append("| " + " | ".join(cells) + " |")
        out.append("")
    out += [
        "Reproduce: `soft-gripper validate` (table), `--json FILE` (rows), `--markdown FILE` "
        "(this file), `--plots DIR` (PNGs of the papers' curves with the paper's numbers "
        "marked), `--only 000 001 002 003` (or dea / egripper / varstiff / cavity).",
        "",
    ]
    return "\n".join(out)


# ----------------------------------------------------------------------------- plots


def write_plots(curves: Mapping[str, Any], out_dir: Path) -> list[Path]:
    """PNGs of the papers' curves with the paper's numbers marked (matplotlib, Agg).

    :returns: the files written (only for the papers whose curves were computed).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    out_dir.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []

    def save(fig: Any, name: str) -> None:
        path = out_dir / name
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)

    if "cavity" in curves or "varstiff" in curves:
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
        ax = axes[0]
        if "cavity" in curves:
            c = curves["cavity"]
            kpa = np.array(c["pressure_pa"]) / 1e3
            for (design, angles), color in zip(
                c["angle_rad"].items(), "C0 C1 C2".split(), strict=False
            ):
                ax.plot(kpa, np.degrees(angles), color=color, label=f"{design} (model)")
                ax.plot(
                    [4, 16],
                    c["paper_deg"][design],
                    "o",
                    color=color,
                    mfc="none",
                    label=f"{design} 003 Fig. 8 (fitted)",
                )
            ax.plot(
                [8], [c["paper_8kpa_fem_deg"]], "k*", ms=10, label="0° 8 kPa FEM 58.8° (prediction)"
            )
            ax.plot([8], [c["paper_8kpa_exp_deg"]], "kx", ms=8, label="0° 8 kPa experiment 56°")
            ax.axvline(
                PAPER_SATURATION_KPA, color="0.6", ls=":", label="0° limit 14 kPa (003 Sec. 4)"
            )
            ax.set_title("003 inclined cavity: bending angle vs pressure")
            ax.set_xlabel("pressure [kPa]")
            ax.set_ylabel("bending angle [deg]")
            ax.legend(fontsize=7)
        ax = axes[1]
        if "varstiff" in curves:
            v = curves["varstiff"]
            kpa = np.array(v["pa_pa"]) / 1e3
            ax.plot(kpa, np.degrees(v["angle_exact"]), label="exact neo-Hookean")
            ax.plot(kpa, np.degrees(v["angle_series"]), "--", label="series k1θ + k2θ² (k2 < 0)")
            ax.set_title("002 actuator: free bend vs Pa (general)")
            ax.set_xlabel("Pa [kPa]")
            ax.set_ylabel("bending angle [deg]")
            ax.legend(fontsize=7)
        save(fig, "angle_vs_pressure.png")

    if "dea" in curves:
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
        for (label, d), color in zip(curves["dea"].items(), "C0 C1 C2 C3".split(), strict=False):
            kv = np.array(d["voltage_v"]) / 1e3
            axes[0].plot(kv, d["displacement_mm"], color=color, label=f"{label} (model)")
            axes[0].plot(
                [5.4], [d["paper_mm"]], "o", color=color, mfc="none", label=f"{label} 000 Fig. 11"
            )
            axes[1].plot(kv, d["angle_deg"], color=color, label=label)
            if d["paper_deg"] is not None:
                axes[1].plot(
                    [5.4], [d["paper_deg"]], "*", color=color, ms=10, label=f"{label} 19.66°"
                )
        axes[0].set_title("000 DEA finger: tip displacement vs voltage")
        axes[0].set_ylabel("tip displacement [mm]")
        axes[1].set_title("000 DEA finger: bending angle vs voltage")
        axes[1].set_ylabel("bending angle [deg]")
        for ax in axes:
            ax.set_xlabel("voltage [kV]")
            ax.legend(fontsize=7)
        save(fig, "angle_vs_voltage.png")

    if "egripper_results" in curves:
        from soft_gripper_ros.report import PAPER_001, load_reference

        ref = load_reference()[PAPER_001]
        res = curves["egripper_results"]
        rt = {
            float(r["condition"]["pressure_kpa"]): r["value"]
            for r in res
            if r["quantity"] == "response_time" and r["value"] is not None
        }
        seg: dict[int, dict[float, float]] = {}
        for r in res:
            if r["quantity"] == "segment_response_time" and r["value"] is not None:
                seg.setdefault(int(r["condition"]["segment"]), {})[
                    float(r["condition"]["pressure_kpa"])
                ] = r["value"]
        fig, ax = plt.subplots(figsize=(6.5, 4.2))
        ps = sorted(rt)
        ax.plot(ps, [rt[p] * 1e3 for p in ps], "o-", label="model (fingertip laser)")
        for s, name in ((1, "tip"), (2, "middle"), (3, "root")):
            if s in seg:
                q = sorted(seg[s])
                ax.plot(q, [seg[s][p] * 1e3 for p in q], ":", label=f"model segment {name}")
        pts = ref["response_time"]["points"]
        paper_p = [float(p["pressure_kpa"]) for p in pts]
        paper_t = [float(p["value"]) * 1e3 for p in pts]
        tol = float(ref["response_time"]["tolerance"])
        ax.errorbar(
            paper_p,
            paper_t,
            yerr=[t * tol for t in paper_t],
            fmt="ks",
            mfc="none",
            capsize=3,
            label="001 Table 2 (±10 %)",
        )
        ax.set_title("001 E-Gripper: response time vs pressure")
        ax.set_xlabel("pressure [kPa]")
        ax.set_ylabel("response time [ms]")
        ax.legend(fontsize=7)
        save(fig, "response_time_vs_pressure.png")

        force = {
            float(r["condition"]["pressure_kpa"]): r["value"]
            for r in res
            if r["quantity"] == "gripping_force" and r["value"] is not None
        }
        fig, ax = plt.subplots(figsize=(6.5, 4.2))
        ps = sorted(force)
        ax.plot(ps, [force[p] for p in ps], "o-", label="model (load test, pull-off)")
        ax.errorbar(
            [150.0],
            [35.0],
            yerr=[3.5],
            fmt="ks",
            mfc="none",
            capsize=3,
            label="001 Fig. 14: 35 N at 150 kPa (±10 %)",
        )
        ax.axvline(43.0, color="0.5", ls=":", label="001 Sec. 4.3.1: grip at ~43 kPa")
        ax.set_title("001 E-Gripper: gripping force vs pressure")
        ax.set_xlabel("pressure [kPa]")
        ax.set_ylabel("gripping force [N]")
        ax.legend(fontsize=7)
        save(fig, "force_vs_pressure.png")

    if "varstiff" in curves:
        v = curves["varstiff"]
        kpa = np.array(v["pa_pa"]) / 1e3
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
        axes[0].plot(kpa, v["stiffness_general"], "k-", label="general (module detached)")
        for pv, ks in v["stiffness_vs"].items():
            axes[0].plot(kpa, ks, label=f"VS, Pv = {pv / 1e3:g} kPa")
        axes[0].set_title("002: rotational stiffness vs Pa and Pv")
        axes[0].set_xlabel("Pa [kPa]")
        axes[0].set_ylabel("stiffness [N m/rad]")
        axes[0].legend(fontsize=7)
        axes[1].plot(kpa, np.array(v["load_general_kg"]) * 1e3, "k-", label="general")
        for pv, ms in v["load_vs_kg"].items():
            axes[1].plot(kpa, np.array(ms) * 1e3, label=f"VS, Pv = {pv / 1e3:g} kPa")
        axes[1].plot(
            [60],
            [v["paper_general_kg"] * 1e3],
            "ks",
            mfc="none",
            label="002 Fig. 20a: 710.9 g (fitted)",
        )
        axes[1].plot(
            [60],
            [v["paper_vs_kg"] * 1e3],
            "r*",
            ms=10,
            label="002 Fig. 20b: 1313 g at Pv -30 kPa (reported)",
        )
        axes[1].set_title("002: load capacity vs Pa and Pv")
        axes[1].set_xlabel("Pa [kPa]")
        axes[1].set_ylabel("max held mass [g]")
        axes[1].legend(fontsize=7)
        save(fig, "stiffness_vs_pa_pv.png")
    return written


# ----------------------------------------------------------------------------- command


def parse_papers(values: Sequence[str]) -> list[str]:
    """``--only`` values -> seed numbers; accepts 000..003, seed file names, gripper names.

    :raises argparse.ArgumentTypeError: an unknown paper (naming the valid ones).
    """
    out: list[str] = []
    for v in values:
        key = v.lower()
        key = PAPER_ALIASES.get(key, key)
        key = next((k for k, name in PAPERS.items() if key in (name, name[:-4])), key)
        if key not in PAPERS:
            raise argparse.ArgumentTypeError(
                f"--only {v!r}: unknown paper; one of {', '.join(PAPERS)} "
                f"({', '.join(f'{a}={k}' for a, k in PAPER_ALIASES.items())}) or a seed file name"
            )
        out.append(key)
    return out


def main(argv: list[str] | None = None) -> int:
    """``soft-gripper validate``."""
    from soft_gripper_ros.report import write_json

    ap = argparse.ArgumentParser(
        prog="soft-gripper validate",
        description=__doc__.split("\n\n")[0] if __doc__ else None,
        epilog="Exit code 0 unless a calibration / prediction row leaves its tolerance (not "
        "counting the documented misses, see --strict); 2 on a usage error.",
    )
    ap.add_argument("--json", type=Path, default=None, help="write the rows as JSON (demo format)")
    ap.add_argument("--markdown", type=Path, default=None, help="write the report as Markdown")
    ap.add_argument("--plots", type=Path, default=None, help="directory for the PNG plots")
    ap.add_argument(
        "--only",
        nargs="+",
        default=None,
        metavar="PAPER",
        help="papers to compute: 000 001 002 003 (or dea egripper varstiff cavity)",
    )
    ap.add_argument(
        "--strict",
        action="store_true",
        help="the documented misses (FAIL (known)) also make the exit code 1",
    )
    a = ap.parse_args(argv)
    try:
        papers = parse_papers(a.only) if a.only else None
    except argparse.ArgumentTypeError as exc:
        ap.error(str(exc))
    for opt, path in (("--json", a.json), ("--markdown", a.markdown)):
        if path is not None and path.is_dir():
            ap.error(f"{opt} {path}: is a directory")
    if a.plots is not None and a.plots.exists() and not a.plots.is_dir():
        ap.error(f"--plots {a.plots}: not a directory")
    start = time.monotonic()
    print("soft-gripper validate: computing", flush=True)
    curves: dict[str, Any] | None = {} if a.plots is not None else None
    rows = collect(papers, curves, log=lambda s: print(s, flush=True))
    print()
    print(format_text(rows))
    claimed = [r for r in rows if r["role"] != "reported"]
    passed = sum(verdict(r) == "PASS" for r in claimed)
    known = [r for r in claimed if verdict(r) == "FAIL" and r["quantity"] in KNOWN_MISSES]
    print(
        f"\n{passed}/{len(claimed)} calibration / prediction rows within tolerance, "
        f"{len(known)} known misses; {time.monotonic() - start:.1f} s wall"
    )
    if a.json is not None:
        write_json(
            [
                {k: v for k, v in r.items() if k != "verdict"} | {"verdict": r["verdict"]}
                for r in rows
            ],
            a.json,
        )
        print(f"rows: {a.json}")
    if a.markdown is not None:
        only = f" --only {' '.join(papers)}" if papers else ""
        a.markdown.parent.mkdir(parents=True, exist_ok=True)
        a.markdown.write_text(
            format_markdown(rows, f"soft-gripper validate{only} --markdown {a.markdown}"),
            encoding="utf-8",
        )
        print(f"markdown: {a.markdown}")
    if curves is not None:
        for path in write_plots(curves, a.plots):
            print(f"plot: {path}")
    bad = failures(rows, strict=a.strict)
    for r in bad:
        why = (
            f" (known miss: {KNOWN_MISSES[r['quantity']]})" if r["quantity"] in KNOWN_MISSES else ""
        )
        print(
            f"soft-gripper validate: {r['paper']} {r['quantity']!r} ({r['role']}) outside its "
            f"tolerance: {table_cells(r)[3]} vs {table_cells(r)[2]}{why}",
            file=sys.stderr,
        )
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
