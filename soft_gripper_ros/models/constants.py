"""Physical constants shared by the models (SI units).

Values from 001_48d883bd2c40a80c.txt, text after Eq. (20): kappa = 1.4, R = 287.1 J/(kg K),
source temperature T_s = 298.5 K. Standard atmosphere for gauge <-> absolute conversion.
"""

from __future__ import annotations

P_ATM_PA: float = 101325.0
"""Atmospheric pressure [Pa], absolute; gauge pressure = absolute - P_ATM_PA."""

KAPPA_AIR: float = 1.4
"""Isentropic (adiabatic) exponent of air [-], 001 text after Eq. (20)."""

R_AIR_J_PER_KG_K: float = 287.1
"""Specific gas constant of air [J/(kg K)], 001 text after Eq. (20)."""

T_SOURCE_K: float = 298.5
"""Air source (room) temperature [K], 001 text after Eq. (20)."""

GRAVITY_M_S2: float = 9.80665
"""Standard gravity [m/s^2]."""

KAPPA_CRITICAL_PRESSURE_RATIO: float = (2.0 / (KAPPA_AIR + 1.0)) ** (KAPPA_AIR / (KAPPA_AIR - 1.0))
"""Critical (choking) pressure ratio p_down/p_up of an ideal orifice for kappa = 1.4 [-]:
(2/(kappa+1))^(kappa/(kappa-1)) = 0.52828, printed rounded as 0.528 in 001 Eq. (22)."""

MPA_TO_PA: float = 1.0e6
"""Pascal per megapascal (Yeoh coefficients are printed in MPa, 001 text after Eq. (26))."""


class ModelError(ValueError):
    """Root error of the physics models (``soft_gripper_ros.models``): a parameter or argument
    outside its allowed range. The message names the field, the value and the range."""
