"""Bench valve physics integrated inside the plant: regulator main stage, hose, directional valve.

Sources: 001_48d883bd2c40a80c.txt Fig. 9, 11, 13 (bench circuits: reducing valve ->
proportional pressure valve -> solenoid directional valve -> finger), Eq. (19) (isentropic
pressure equation, here for the fixed hose volume), Eq. (21)-(22) (orifice flow of the
directional valve and the chamber inlets); ISO 6358-1 (sonic conductance C, critical pressure
ratio b) for the regulator's main stage.

Why this lives in the plant. A proportional pressure regulator senses its *own* outlet: its
main stage (poppet/spool) opens with the difference between the pilot set pressure and the
outlet pressure. Closing that loop on the previous bench tick's line pressure (the old
``line_regulator`` port model) is a sampled-data artefact that limit-cycles with the small tip
chambers. Here the outlet (hose) pressure is a state integrated together with the chambers:

* main stage (supply -> hose), ISO 6358 conductance ``C_main`` times the opening
  ``u_s = clip((p_set - p_hose) / band, 0, 1)``;
* relief (hose -> atmosphere), ``C_relief`` times ``u_r = clip((p_hose - p_set - offset) / band,
  0, 1)``; both openings are continuous functions of set minus outlet pressure;
* hose + manifold volume ``V_hose``: ``dp_hose/dt = kappa R T_s (Q_main - Q_relief - sum Q_c) /
  V_hose`` (001 Eq. (19) at constant volume);
* solenoid directional valve: ``charge`` connects the hose to the chambers of the channel through
  the charge path ``A_charge``; otherwise the chambers vent to atmosphere through ``A_exhaust``
  and the hose is dead-ended (the regulator holds it at the set pressure). Each chamber's path is
  the valve area shared by the ``n`` chambers of the channel, ``A / n``, in series with the
  chamber's own inlet (1/A^2 = 1/(A/n)^2 + 1/A_inlet^2): exact for ``n`` identical chambers at
  equal pressure (the three fingers of a channel), the usual approximation otherwise.

The ISO 6358 law (ellipse, subsonic index 0.5) has an infinite slope at pressure ratio 1 like the
ideal orifice; above the same ``laminar_ratio`` as :mod:`pneumatics` it is continued linearly to
zero (a laminar regime), which keeps the explicit integration smooth.

Stiffness: the regulator loop has the eigenvalue ``kappa R T_s C_main rho_0 p_supply / (band
V_hose)`` (~700 1/s with the defaults of config/egripper.yaml: C = 0.1 dm^3/(s bar), band
20 kPa, V_hose = 20 cm^3), well inside RK4's stability region at the plant's 1 ms step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from soft_gripper_ros.models.constants import (
    KAPPA_AIR,
    P_ATM_PA,
    R_AIR_J_PER_KG_K,
    T_SOURCE_K,
    ModelError,
)
from soft_gripper_ros.models.pneumatics import (
    ISO6358_REFERENCE_DENSITY_KG_M3,
    ISO6358_REFERENCE_TEMPERATURE_K,
)

ISO6358_SCALE: float = ISO6358_REFERENCE_DENSITY_KG_M3 * math.sqrt(
    ISO6358_REFERENCE_TEMPERATURE_K / T_SOURCE_K
)
"""rho_0 sqrt(T_0 / T_s) [kg/m^3]: ISO 6358 mass flow = C p_up ISO6358_SCALE f(sigma)."""


@dataclass(frozen=True)
class ValveDrive:
    """What one valve channel hands the plant for the next step (held over it).

    Pressures absolute [Pa]. A channel whose chambers are vented and whose regulator is at
    rest is ``ValveDrive.closed()``.

    :param set_pressure_pa: pilot set pressure of the regulator (quantised, filtered
        setpoint) [Pa abs], >= 0.
    :param charge: directional valve state (True: hose -> chambers, False: chambers vented).
    :param supply_pressure_pa: supply behind the reducing valve [Pa abs], >= 0.
    :param main_conductance_m3_s_pa: ISO 6358 sonic conductance of the main stage, fully open
        [m^3/(s Pa)], >= 0.
    :param relief_conductance_m3_s_pa: ISO 6358 C of the relief path, fully open, >= 0.
    :param critical_ratio: ISO 6358 critical pressure ratio b of both paths [-], [0, 0.999).
    :param proportional_band_pa: set minus outlet pressure for full opening [Pa], > 0.
    :param relief_offset_pa: outlet above set at which the relief starts to open [Pa], >= 0.
    :param hose_volume_m3: regulator outlet + hose + manifold volume [m^3], > 0.
    :param charge_area_m2: effective area of the directional valve's charge path P -> A
        [m^2], >= 0 (shared by the channel's chambers).
    :param exhaust_area_m2: effective area of its vent path A -> R [m^2], >= 0.
    """

    set_pressure_pa: float
    charge: bool
    supply_pressure_pa: float
    main_conductance_m3_s_pa: float
    relief_conductance_m3_s_pa: float
    critical_ratio: float
    proportional_band_pa: float
    relief_offset_pa: float
    hose_volume_m3: float
    charge_area_m2: float
    exhaust_area_m2: float

    def __post_init__(self) -> None:
        for name in (
            "set_pressure_pa",
            "supply_pressure_pa",
            "main_conductance_m3_s_pa",
            "relief_conductance_m3_s_pa",
            "relief_offset_pa",
            "charge_area_m2",
            "exhaust_area_m2",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ModelError(f"ValveDrive.{name}={value!r} must be in [0, inf)")
        for name in ("proportional_band_pa", "hose_volume_m3"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ModelError(f"ValveDrive.{name}={value!r} must be in (0, inf)")
        if not (math.isfinite(self.critical_ratio) and 0.0 <= self.critical_ratio < 0.999):
            raise ModelError(
                f"ValveDrive.critical_ratio={self.critical_ratio!r} must be in [0, 0.999)"
            )
        object.__setattr__(self, "charge", bool(self.charge))

    @classmethod
    def closed(cls, hose_volume_m3: float = 2.0e-5) -> ValveDrive:
        """Regulator at rest (set = atmosphere, no flow), chambers vented."""
        return cls(P_ATM_PA, False, P_ATM_PA, 0.0, 0.0, 0.5, 1.0e4, 0.0, hose_volume_m3, 0.0, 0.0)


DRIVE_FIELDS: int = 11
"""Length of :func:`drive_vector` (the numeric layout handed to the compiled kernel)."""


def drive_vector(drive: ValveDrive) -> NDArray[np.float64]:
    """The drive as floats, in the field order of :class:`ValveDrive` (charge as 0/1)."""
    return np.array(
        [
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
        ]
    )


def iso6358_flow_kg_s(
    p_up_pa: NDArray[np.float64] | float,
    p_down_pa: NDArray[np.float64] | float,
    conductance_m3_s_pa: NDArray[np.float64] | float,
    critical_ratio: NDArray[np.float64] | float,
    laminar_ratio: float,
) -> NDArray[np.float64]:
    """Signed ISO 6358 mass flow from ``p_up_pa`` to ``p_down_pa`` [kg/s] (unchecked, vectorised).

    Q = C p_u rho_0 sqrt(T_0/T_s) f(sigma), sigma = p_d / p_u (the higher side upstream),
    f = 1 for sigma <= b, sqrt(1 - ((sigma - b)/(1 - b))^2) up to ``laminar_ratio``, then linear
    to 0 at sigma = 1 (module doc).
    """
    p_a = np.asarray(p_up_pa, dtype=np.float64)
    p_b = np.asarray(p_down_pa, dtype=np.float64)
    b = np.asarray(critical_ratio, dtype=np.float64)
    hi = np.maximum(np.maximum(p_a, p_b), 1.0e-9)
    sigma = np.minimum(p_a, p_b) / hi
    x = np.clip((np.minimum(sigma, laminar_ratio) - b) / (1.0 - b), 0.0, 1.0)
    f = np.sqrt(1.0 - x * x)
    x_l = np.clip((laminar_ratio - b) / (1.0 - b), 0.0, 1.0)
    f_l = np.sqrt(1.0 - x_l * x_l)
    f = np.where(sigma > laminar_ratio, f_l * (1.0 - sigma) / (1.0 - laminar_ratio), f)
    return np.sign(p_a - p_b) * conductance_m3_s_pa * ISO6358_SCALE * hi * f


def regulator_openings(
    set_pressure_pa: NDArray[np.float64] | float,
    outlet_pressure_pa: NDArray[np.float64] | float,
    band_pa: NDArray[np.float64] | float,
    relief_offset_pa: NDArray[np.float64] | float,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Main-stage (supply) and relief openings in [0, 1], continuous in set minus outlet."""
    err = np.asarray(set_pressure_pa, dtype=np.float64) - outlet_pressure_pa
    supply = np.clip(err / band_pa, 0.0, 1.0)
    relief = np.clip((-err - relief_offset_pa) / band_pa, 0.0, 1.0)
    return supply, relief


def regulator_eigenvalue_per_s(drive: ValveDrive) -> float:
    """Largest eigenvalue of the hose pressure with the regulator loop closed [1/s] (module doc)."""
    krt = KAPPA_AIR * R_AIR_J_PER_KG_K * T_SOURCE_K
    gain = (
        max(drive.main_conductance_m3_s_pa, drive.relief_conductance_m3_s_pa)
        * ISO6358_SCALE
        * max(drive.supply_pressure_pa, P_ATM_PA)
        / drive.proportional_band_pa
    )
    return krt * gain / drive.hose_volume_m3


__all__ = [
    "DRIVE_FIELDS",
    "ISO6358_SCALE",
    "ValveDrive",
    "drive_vector",
    "iso6358_flow_kg_s",
    "regulator_eigenvalue_per_s",
    "regulator_openings",
]
