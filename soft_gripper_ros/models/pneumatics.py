"""Compressible orifice flow and the isentropic chamber pressure equation.

Sources: 001_48d883bd2c40a80c.txt Eq. (19) (chamber pressure), Eq. (21)-(22) (orifice mass
flow); ISO 6358 sonic-conductance law as an alternative (standard industrial valve rating).

Corrections and choices, stated once here:

* 001 Eq. (22)'s choked constant 0.2588 is the unchoked branch evaluated at the critical ratio:
  sqrt(s^(2/k) - s^((k+1)/k)) at s = 0.528 gives 0.2588. The exact critical ratio for k = 1.4 is
  (2/(k+1))^(k/(k-1)) = 0.52828 (printed rounded as 0.528). The choked value is computed here
  from the exact ratio (0.258804, which the paper's 0.2588 matches to its 4 digits), so the flow
  is continuous at the switch (tested). It is also the maximum of the unchoked branch.
* 001 Eq. (21)'s c_c = 1.5 ("air shrinkage coefficient") cannot be a discharge coefficient, which
  is <= 1 for a sharp-edged orifice. The product c_c A_s is treated as one *effective* area
  ``area_m2``; callers form it as discharge coefficient (0.8, a usual value for short pneumatic
  passages; ISO 6358 tests of small valves give 0.6-0.9) times the geometric area.
* Flow works in both directions: the side at the higher pressure is upstream (filling from the
  source, exhausting to the sink). The upstream temperature is the air source temperature T_s in
  both directions (001 Eq. (19)-(21) use T_s). For exhaust this assumes the chamber air has
  returned to room temperature between fill and exhaust (the paper gives no outflow law); an
  isentropically compressed chamber would be hotter (T_s (p/p_atm)^((k-1)/k), about 385 K at
  150 kPa gauge) and would empty ~13 % faster. The chamber temperature is not tracked.
* Near equal pressures the ideal law has an infinite slope (flow ~ sqrt(dp)), which makes an
  explicit integrator chatter. Above ``laminar_ratio`` (default 0.999, the value Simscape's
  pneumatic orifices use) phi is continued linearly to 0 at ratio 1: a laminar regime. The flow
  differs from the ideal law only for |dp| < 0.1 % of the upstream pressure.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from soft_gripper_ros.models.constants import (
    KAPPA_AIR,
    KAPPA_CRITICAL_PRESSURE_RATIO,
    R_AIR_J_PER_KG_K,
    T_SOURCE_K,
    ModelError,
)

DEFAULT_DISCHARGE_COEFFICIENT: float = 0.8
"""Discharge coefficient used to form effective areas where a geometric area is given [-]."""

DEFAULT_LAMINAR_RATIO: float = 0.999
"""Pressure ratio above which the orifice flow is linearised (see module doc) [-]."""

ISO6358_REFERENCE_DENSITY_KG_M3: float = 1.185
"""ISO 6358 / ISO 8778 reference air density rho_0 [kg/m^3] (20 degC, 100 kPa, 65 % RH)."""

ISO6358_REFERENCE_TEMPERATURE_K: float = 293.15
"""ISO 6358 reference temperature T_0 [K]."""


def flow_function(pressure_ratio: ArrayLike, kappa: float = KAPPA_AIR) -> NDArray[np.float64]:
    """phi(sigma) of 001 Eq. (22), sigma = p_down / p_up in [0, 1] (ideal, no laminar zone).

    :param pressure_ratio: sigma, any shape, clipped to [0, 1].
    :param kappa: isentropic exponent.
    :returns: phi [-], same shape; constant (choked) below the critical ratio.
    """
    sigma = np.clip(np.asarray(pressure_ratio, dtype=np.float64), 0.0, 1.0)
    critical = (2.0 / (kappa + 1.0)) ** (kappa / (kappa - 1.0))
    s = np.maximum(sigma, critical)
    return np.sqrt(np.maximum(s ** (2.0 / kappa) - s ** ((kappa + 1.0) / kappa), 0.0))


PHI_CHOKED: float = float(flow_function(KAPPA_CRITICAL_PRESSURE_RATIO))
"""Choked value of phi for kappa = 1.4: 0.258804 (001 Eq. (22) prints 0.2588, see module doc)."""

_MASS_FLOW_COEFF: float = float(
    np.sqrt(2.0 * KAPPA_AIR / (R_AIR_J_PER_KG_K * T_SOURCE_K * (KAPPA_AIR - 1.0)))
)
_EXP_A: float = 2.0 / KAPPA_AIR
_EXP_B: float = (KAPPA_AIR + 1.0) / KAPPA_AIR
_PHI_LAMINAR: float = float(flow_function(DEFAULT_LAMINAR_RATIO))


def orifice_mass_flow_kg_s(
    pressure_a_pa: ArrayLike,
    pressure_b_pa: ArrayLike,
    area_m2: ArrayLike,
    temperature_k: float = T_SOURCE_K,
    laminar_ratio: float = DEFAULT_LAMINAR_RATIO,
) -> NDArray[np.float64]:
    """Signed mass flow through an orifice, positive from side a to side b [kg/s].

    001 Eq. (21)-(22): Q = A p_up sqrt(2 k / (R T (k - 1))) phi(p_down / p_up), with the
    corrections of the module doc (effective area, exact critical ratio, laminar zone, both
    directions). Vectorised: the arguments broadcast. Pressures absolute.

    :param pressure_a_pa: absolute pressure of side a [Pa], >= 0.
    :param pressure_b_pa: absolute pressure of side b [Pa], >= 0.
    :param area_m2: effective area c_c A_s [m^2], >= 0 (0 = closed).
    :param temperature_k: temperature of the upstream air [K] (T_s in the paper).
    :param laminar_ratio: pressure ratio above which phi is linear to 0, in (0.528, 1).
    :returns: Q [kg/s], the broadcast shape.
    """
    p_a = np.asarray(pressure_a_pa, dtype=np.float64)
    p_b = np.asarray(pressure_b_pa, dtype=np.float64)
    if not 0.0 < temperature_k <= 2000.0:
        raise ModelError(f"temperature_k={temperature_k} must be in (0, 2000]")
    if not KAPPA_CRITICAL_PRESSURE_RATIO < laminar_ratio < 1.0:
        raise ModelError(
            f"laminar_ratio={laminar_ratio} must be in ({KAPPA_CRITICAL_PRESSURE_RATIO:.5f}, 1)"
        )
    coeff = _MASS_FLOW_COEFF * np.sqrt(T_SOURCE_K / temperature_k)
    phi_lam = _PHI_LAMINAR if laminar_ratio == DEFAULT_LAMINAR_RATIO else None
    return _orifice_kernel(
        p_a, p_b, np.asarray(area_m2, dtype=np.float64), coeff, laminar_ratio, phi_lam
    )


def _orifice_kernel(
    p_a: NDArray[np.float64],
    p_b: NDArray[np.float64],
    area: NDArray[np.float64],
    coeff: float = _MASS_FLOW_COEFF,
    laminar_ratio: float = DEFAULT_LAMINAR_RATIO,
    phi_laminar: float | None = _PHI_LAMINAR,
) -> NDArray[np.float64]:
    """Unchecked orifice law (hot loop of the plant). See :func:`orifice_mass_flow_kg_s`."""
    p_up = np.maximum(np.maximum(p_a, p_b), 1.0e-9)
    sigma = np.minimum(p_a, p_b) / p_up
    if phi_laminar is None:
        phi_laminar = float(flow_function(laminar_ratio))
    log_s = np.log(np.clip(sigma, KAPPA_CRITICAL_PRESSURE_RATIO, laminar_ratio))
    phi = np.sqrt(np.maximum(np.exp(_EXP_A * log_s) - np.exp(_EXP_B * log_s), 0.0))
    phi = np.where(
        sigma > laminar_ratio, (phi_laminar / (1.0 - laminar_ratio)) * (1.0 - sigma), phi
    )
    return np.sign(p_a - p_b) * (area * coeff) * p_up * phi


def choked_mass_flow_kg_s(
    upstream_pressure_pa: float, area_m2: float, temperature_k: float = T_SOURCE_K
) -> float:
    """Choked (sonic) mass flow A p_up sqrt(2k/(RT(k-1))) phi* [kg/s], 001 Eq. (21)-(22)."""
    return float(
        area_m2
        * upstream_pressure_pa
        * np.sqrt(2.0 * KAPPA_AIR / (R_AIR_J_PER_KG_K * temperature_k * (KAPPA_AIR - 1.0)))
        * PHI_CHOKED
    )


def series_area_m2(*areas_m2: ArrayLike) -> NDArray[np.float64]:
    """Effective area of orifices in series, 1/A^2 = sum 1/A_i^2 [m^2].

    Exact for incompressible flow through restrictions in series, the usual approximation in
    pneumatics (e.g. ISO 6358-3 combination of components). Any zero area closes the path.

    :param areas_m2: areas [m^2], >= 0, broadcastable.
    :returns: combined area [m^2].
    """
    if not areas_m2:
        raise ModelError("areas_m2=() must hold at least 1 area")
    if all(isinstance(a, float | int) and not isinstance(a, bool) for a in areas_m2):
        return np.float64(series_area_scalar_m2(*areas_m2))  # fast path (valves, per tick)
    arrays = np.broadcast_arrays(*[np.asarray(a, dtype=np.float64) for a in areas_m2])
    stacked = np.stack(arrays)
    if np.any(stacked < 0.0) or not np.all(np.isfinite(stacked)):
        raise ModelError(f"areas_m2={areas_m2} must be finite and >= 0")
    closed = np.any(stacked == 0.0, axis=0)
    safe = np.where(stacked == 0.0, 1.0, stacked)
    combined = 1.0 / np.sqrt(np.sum(1.0 / safe**2, axis=0))
    return np.where(closed, 0.0, combined)


def series_area_scalar_m2(*areas_m2: float) -> float:
    """Scalar :func:`series_area_m2` (1/A^2 = sum 1/A_i^2) without array overhead [m^2]."""
    total = 0.0
    for area in areas_m2:
        if not (math.isfinite(area) and area >= 0.0):
            raise ModelError(f"areas_m2={areas_m2} must be finite and >= 0")
        squared = area * area
        if squared == 0.0:  # closed, or so nearly closed that A^2 underflows
            return 0.0
        total += 1.0 / squared
    if total == 0.0:
        raise ModelError("areas_m2=() must hold at least 1 area")
    return 1.0 / math.sqrt(total)


def chamber_pressure_rate_pa_s(
    pressure_pa: ArrayLike,
    volume_m3: ArrayLike,
    volume_rate_m3_s: ArrayLike,
    net_mass_flow_kg_s: ArrayLike,
    temperature_k: float = T_SOURCE_K,
    kappa: float = KAPPA_AIR,
) -> NDArray[np.float64]:
    """Isentropic chamber pressure equation, 001 Eq. (19) [Pa/s].

    dp/dt = kappa R T_s Q_m / V - kappa p / V dV/dt, p absolute, Q_m net inflow (signed, see
    the module doc for the outflow temperature). With Q_m = 0 it integrates to p V^kappa = const.

    :param pressure_pa: absolute chamber pressure [Pa].
    :param volume_m3: chamber volume [m^3], > 0.
    :param volume_rate_m3_s: dV/dt [m^3/s].
    :param net_mass_flow_kg_s: mass inflow minus outflow [kg/s].
    :returns: dp/dt [Pa/s], broadcast shape.
    """
    p = np.asarray(pressure_pa, dtype=np.float64)
    v = np.asarray(volume_m3, dtype=np.float64)
    return (
        kappa
        * (R_AIR_J_PER_KG_K * temperature_k * np.asarray(net_mass_flow_kg_s) - p * volume_rate_m3_s)
        / v
    )


def iso6358_mass_flow_kg_s(
    upstream_pressure_pa: ArrayLike,
    downstream_pressure_pa: ArrayLike,
    sonic_conductance_m3_s_pa: float,
    critical_ratio: float,
    temperature_k: float = T_SOURCE_K,
) -> NDArray[np.float64]:
    """ISO 6358 mass flow (ellipse law), positive from upstream to downstream argument [kg/s].

    Q = C p_up rho_0 sqrt(T_0/T) for sigma <= b, times sqrt(1 - ((sigma - b)/(1 - b))^2) above.
    Signed like :func:`orifice_mass_flow_kg_s` (the higher pressure is upstream).

    :param sonic_conductance_m3_s_pa: C [m^3/(s Pa)], > 0 (1 dm^3/(s bar) = 1e-8).
    :param critical_ratio: b in [0, 1).
    """
    if not sonic_conductance_m3_s_pa > 0.0:
        raise ModelError(f"sonic_conductance_m3_s_pa={sonic_conductance_m3_s_pa} must be > 0")
    if not 0.0 <= critical_ratio < 1.0:
        raise ModelError(f"critical_ratio={critical_ratio} must be in [0, 1)")
    p_a = np.asarray(upstream_pressure_pa, dtype=np.float64)
    p_b = np.asarray(downstream_pressure_pa, dtype=np.float64)
    p_up = np.maximum(np.maximum(p_a, p_b), 1.0e-9)
    sigma = np.minimum(p_a, p_b) / p_up
    x = np.clip((sigma - critical_ratio) / (1.0 - critical_ratio), 0.0, 1.0)
    factor = np.sqrt(1.0 - x * x)
    scale = ISO6358_REFERENCE_DENSITY_KG_M3 * np.sqrt(
        ISO6358_REFERENCE_TEMPERATURE_K / temperature_k
    )
    return np.sign(p_a - p_b) * sonic_conductance_m3_s_pa * p_up * scale * factor


def iso6358_effective_area_m2(sonic_conductance_m3_s_pa: float) -> float:
    """Effective orifice area with the same choked flow as an ISO 6358 sonic conductance [m^2].

    A = C rho_0 sqrt(T_0) sqrt(R (k-1)/(2k)) / phi* (temperature independent): 1 dm^3/(s bar)
    -> 5.0 mm^2, the usual rule of thumb S ~ 5 C. The subsonic shape then follows 001 Eq. (22)
    (b = 0.528) instead of the valve's own b.
    """
    if not sonic_conductance_m3_s_pa > 0.0:
        raise ModelError(f"sonic_conductance_m3_s_pa={sonic_conductance_m3_s_pa} must be > 0")
    return float(
        sonic_conductance_m3_s_pa
        * ISO6358_REFERENCE_DENSITY_KG_M3
        * np.sqrt(ISO6358_REFERENCE_TEMPERATURE_K)
        * np.sqrt(R_AIR_J_PER_KG_K * (KAPPA_AIR - 1.0) / (2.0 * KAPPA_AIR))
        / PHI_CHOKED
    )
