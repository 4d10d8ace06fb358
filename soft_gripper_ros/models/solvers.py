"""scipy's scalar and vector root finders, imported on their first call.

``scipy.optimize`` takes ~0.7 s to import here, and every bench node process imports the models
(the plant, the valve bank, the sensors, the fault injector's targets) while only a few code
paths solve for a root (a chamber's volume at a pressure, a contact gap, a DEA equilibrium).
Eight node processes starting at once on two cores paid it eight times before tick 0.
"""

from __future__ import annotations

from typing import Any


def brentq(*args: Any, **kwargs: Any) -> Any:
    """:func:`scipy.optimize.brentq`."""
    from scipy.optimize import brentq as _brentq

    return _brentq(*args, **kwargs)


def root(*args: Any, **kwargs: Any) -> Any:
    """:func:`scipy.optimize.root`."""
    from scipy.optimize import root as _root

    return _root(*args, **kwargs)
