"""One validated parameter schema per node: declaration with descriptors, validation at start-up.

Each node lists its parameters as :class:`ParamSpec` entries: a :class:`ParamSpec` *is* a
:class:`soft_gripper_ros.fields.Field` (the spec every config section uses: default, unit,
range with open/closed ends, choices, description, read-only), so a config field becomes a
node parameter with :meth:`ParamSpec.from_field`. :func:`declare_and_read` declares them with a
``ParameterDescriptor`` built from the spec (:func:`parameter_descriptor`: description with the
unit and range, the integer/floating-point range, the read-only flag) and returns the validated
values, raising :class:`ParameterError` in the one error format of every config error,
``/<node>: <name>=<value> must be in [low, high] (<unit>): <description>``. Nodes catch it in
``main`` and exit non-zero with that message.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.node import Node

from soft_gripper_ros.fields import ConfigError, Field, section_fields

ROS_PARAMETER = "ros parameter"
"""Source named in a parameter error when no node is known."""


class ParameterError(ConfigError):
    """A node parameter is missing, of the wrong type or out of range."""


_ARRAY_KINDS: dict[str, type] = {"string_array": str, "double_array": float, "integer_array": int}


@dataclass(frozen=True)
class ParamSpec(Field):
    """A parameter of a node: a :class:`~soft_gripper_ros.fields.Field` plus its ROS array kind.

    :param name: parameter name.
    :param default: default value (its Python type sets the ROS type; use [] with ``kind``).
    :param description: what it is (the unit goes in ``unit`` or in the text).
    :param low: lower bound for numbers (None = unbounded; inclusive unless ``low_open``).
    :param high: upper bound for numbers (None = unbounded; inclusive unless ``high_open``).
    :param choices: allowed values for strings.
    :param read_only: structural parameters cannot change after start-up.
    :param kind: for empty-list defaults: 'string_array', 'double_array', 'integer_array'.

    Every other :class:`Field` option (``unit``, ``low_open``, ...) is accepted by keyword;
    :meth:`from_field` turns a config field into a node parameter.
    """

    kind: str | None = None

    def __post_init__(self) -> None:
        if self.kind is not None and self.kind not in _ARRAY_KINDS:
            raise ValueError(f"kind={self.kind!r} must be one of {sorted(_ARRAY_KINDS)}")

    @classmethod
    def from_field(cls, field: Field, **changes: Any) -> ParamSpec:
        """The node parameter of a config field (same default, unit, range, description).

        :param field: the field spec.
        :param changes: overrides (``name``, ``read_only``, ``kind``, ...).
        """
        values = {f.name: getattr(field, f.name) for f in dataclasses.fields(Field)}
        values.update(changes)
        return cls(**values)

    def item_type(self) -> type:
        if self.kind is not None and self.item is None:
            return _ARRAY_KINDS[self.kind]
        return super().item_type()

    def descriptor(self) -> ParameterDescriptor:
        """The ROS descriptor carrying description (with unit and range), range, read-only."""
        return parameter_descriptor(self)

    def validate(self, value: Any, *, file: str = ROS_PARAMETER) -> Any:
        """Check a value against the spec.

        :param value: the value as ROS delivered it.
        :param file: source named in the error (the node's name, or ``ros parameter``).
        :returns: the value (ints promoted to float for float parameters, lists as lists).
        :raises ParameterError: in the one format: ``<file>: <name>=<value> must be ...``.
        """
        if isinstance(value, tuple) or hasattr(value, "tolist"):
            value = list(value)
        checked = self.check(value, file=file, error=ParameterError)
        if self.value_type() is list and isinstance(checked, tuple):
            return list(checked)
        return checked


def section_params(section: type, prefix: str = "", *, read_only: bool = True) -> list[ParamSpec]:
    """Node parameters for every field of a config dataclass (a ``fields.Section``).

    ROS parameters cannot be None: an optional field whose None means "ideal" (``inf_is_none``)
    gets ``inf`` as its default, other fields defaulting to None are left out; tuple defaults
    become lists. Read the values back with ``section.from_dict`` after stripping ``prefix``.

    :param section: the config class (e.g. ``PressureTransducerConfig``).
    :param prefix: parameter name prefix (``"pressure."`` -> ``pressure.rate_hz``).
    :param read_only: the parameters' read-only flag.
    """
    out: list[ParamSpec] = []
    for field in section_fields(section):
        default = field.default
        if default is None:
            if not field.inf_is_none:
                continue
            default = math.inf
        elif isinstance(default, tuple):
            default = list(default)
        out.append(
            ParamSpec.from_field(
                field, name=prefix + field.name, default=default, read_only=read_only
            )
        )
    return out


def parameter_descriptor(field: Field) -> ParameterDescriptor:
    """A ROS ``ParameterDescriptor`` from a field spec: description with unit and range, the
    integer or floating-point range (ROS ranges are closed: an open end is enforced by the
    validation), read-only flag.
    """
    d = ParameterDescriptor(description=field.describe(), read_only=field.read_only)
    kind = field.value_type()
    low, high = field.bounds()
    if kind is bool or (low is None and high is None):
        return d
    if kind is int:
        d.integer_range = [
            IntegerRange(
                from_value=int(low if low is not None else -(2**62)),
                to_value=int(high if high is not None else 2**62),
                step=0,
            )
        ]
    elif kind is float:
        d.floating_point_range = [
            FloatingPointRange(
                from_value=float(low if low is not None else -math.inf),
                to_value=float(high if high is not None else math.inf),
                step=0.0,
            )
        ]
    return d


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


def _override(node: Node, name: str) -> Any:
    """The value given for ``name`` on the command line / params file, or ``_NOT_GIVEN``."""
    overrides = getattr(node, "_parameter_overrides", None)  # rclpy keeps them on the node
    if not isinstance(overrides, dict) or name not in overrides:
        return _NOT_GIVEN
    return getattr(overrides[name], "value", _NOT_GIVEN)


_NOT_GIVEN: Any = object()


def declare_and_read(node: Node, specs: Sequence[ParamSpec]) -> dict[str, Any]:
    """Declare every parameter of ``specs`` on ``node`` and return validated values.

    A value given with ``--ros-args`` is checked against its spec before it is declared, so an
    invalid one fails with the same message as every config error:
    ``/<node>: <name>=<value> must be in [low, high] (<unit>): <description>``.

    :raises ParameterError: for the first invalid value.
    """
    from rclpy.parameter import Parameter

    source = node.get_fully_qualified_name()
    values: dict[str, Any] = {}
    for spec in specs:
        given = _override(node, spec.name)
        if given is not _NOT_GIVEN and given is not None:
            spec.validate(given, file=source)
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
                shown = spec.default if given is _NOT_GIVEN else given
                allowed = spec.range_text()
                raise spec.error(
                    source,
                    spec.name,
                    shown,
                    f"must be a {type(spec.default).__name__}"
                    + (f" in {allowed}" if allowed else "")
                    + f" ({exc})",
                    ParameterError,
                ) from exc
            value = node.get_parameter(spec.name).value
            if isinstance(value, (list, tuple)) or hasattr(value, "tolist"):
                value = list(value)
        values[spec.name] = spec.validate(value, file=source)
    return values
