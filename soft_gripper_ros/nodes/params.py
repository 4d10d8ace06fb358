"""One validated parameter schema per node: declaration with descriptors, validation at start-up.

Each node lists its parameters as :class:`ParamSpec` entries; :func:`declare_and_read` declares
them with a ``ParameterDescriptor`` (description with the unit, range, read-only flag) and
returns the validated values, raising :class:`ParameterError` with the parameter name, the value
and the allowed range. Nodes catch it in ``main`` and exit non-zero with that message.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.node import Node


class ParameterError(ValueError):
    """A node parameter is missing, of the wrong type or out of range."""


@dataclass(frozen=True)
class ParamSpec:
    """A parameter of a node.

    :param name: parameter name.
    :param default: default value (its Python type sets the ROS type; use [] with ``kind``).
    :param description: what it is, with the unit.
    :param low: inclusive lower bound for numbers (None = unbounded).
    :param high: inclusive upper bound for numbers (None = unbounded).
    :param choices: allowed values for strings.
    :param read_only: structural parameters cannot change after start-up.
    :param kind: for empty-list defaults: 'string_array', 'double_array', 'integer_array'.
    """

    name: str
    default: Any
    description: str
    low: float | None = None
    high: float | None = None
    choices: Sequence[str] | None = None
    read_only: bool = True
    kind: str | None = None

    def descriptor(self) -> ParameterDescriptor:
        """The ROS descriptor carrying description, range and read-only flag."""
        text = self.description
        if self.choices:
            text += f" One of: {', '.join(self.choices)}."
        d = ParameterDescriptor(description=text, read_only=self.read_only)
        if isinstance(self.default, bool):
            return d
        if isinstance(self.default, int) and (self.low is not None or self.high is not None):
            d.integer_range = [
                IntegerRange(
                    from_value=int(self.low if self.low is not None else -(2**62)),
                    to_value=int(self.high if self.high is not None else 2**62),
                    step=0,
                )
            ]
        elif isinstance(self.default, float) and (self.low is not None or self.high is not None):
            d.floating_point_range = [
                FloatingPointRange(
                    from_value=float(self.low if self.low is not None else -math.inf),
                    to_value=float(self.high if self.high is not None else math.inf),
                    step=0.0,
                )
            ]
        return d

    def range_text(self) -> str:
        """The allowed range as text, for error messages."""
        if self.choices:
            return "{" + ", ".join(self.choices) + "}"
        lo = "-inf" if self.low is None else f"{self.low:g}"
        hi = "inf" if self.high is None else f"{self.high:g}"
        return f"[{lo}, {hi}]"

    def validate(self, value: Any) -> Any:
        """Check a value against the spec.

        :returns: the value (ints promoted to float for float parameters).
        :raises ParameterError: naming the parameter, the value and the allowed range.
        """
        if (
            isinstance(self.default, float)
            and isinstance(value, int)
            and not isinstance(value, bool)
        ):
            value = float(value)
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            if isinstance(value, float) and not math.isfinite(value):
                raise ParameterError(f"{self.name}={value} must be finite in {self.range_text()}")
            if (self.low is not None and value < self.low) or (
                self.high is not None and value > self.high
            ):
                raise ParameterError(f"{self.name}={value} must be in {self.range_text()}")
        if self.choices is not None and value not in self.choices:
            raise ParameterError(f"{self.name}={value!r} must be one of {self.range_text()}")
        return value


def participant_param(default_name: str) -> ParamSpec:
    """The ``participant_name`` parameter every lockstep participant declares."""
    return ParamSpec("participant_name", default_name, "Name in the sim_clock participants list.")


BENCH_CONFIG_PARAM = ParamSpec(
    "bench_config", "bench.yaml", "Bench configuration (file in config/ or a path)."
)
"""The bench file parameter of the nodes that build a bench participant."""

DIAGNOSTICS_PERIOD_PARAM = ParamSpec(
    "diagnostics_period_s",
    1.0,
    "Diagnostics period in simulated time [s].",
    low=0.001,
    high=3600.0,
)
"""Period of the /diagnostics statuses of the device nodes."""


def declare_and_read(node: Node, specs: Sequence[ParamSpec]) -> dict[str, Any]:
    """Declare every parameter of ``specs`` on ``node`` and return validated values.

    :raises ParameterError: for the first invalid value.
    """
    from rclpy.parameter import Parameter

    values: dict[str, Any] = {}
    for spec in specs:
        if spec.kind is not None and spec.default == []:
            ptype = {
                "string_array": Parameter.Type.STRING_ARRAY,
                "double_array": Parameter.Type.DOUBLE_ARRAY,
                "integer_array": Parameter.Type.INTEGER_ARRAY,
            }[spec.kind]
            node.declare_parameter(spec.name, ptype, spec.descriptor())
            try:
                value = node.get_parameter(spec.name).value
            except Exception:  # rclpy: ParameterUninitializedException (declared, not set)
                value = None
            value = [] if value is None else list(value)
        else:
            try:
                node.declare_parameter(spec.name, spec.default, spec.descriptor())
            except Exception as exc:  # rclpy raises InvalidParameterTypeException / ValueError
                raise ParameterError(
                    f"{spec.name}: {exc} (allowed {spec.range_text()}, type "
                    f"{type(spec.default).__name__})"
                ) from exc
            value = node.get_parameter(spec.name).value
            if isinstance(value, (list, tuple)) or hasattr(value, "tolist"):
                value = list(value)
        values[spec.name] = spec.validate(value)
    return values
