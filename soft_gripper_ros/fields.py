"""One field spec for every configuration section and every node parameter.

A :class:`Field` declares one key: its default, unit, allowed range (open or closed ends, a
bound may name an earlier field of the same section), choices, type, description and, for
lists, the item type and length. :func:`validate_section` checks a whole mapping against a
tuple of fields (defaults filled, unknown keys rejected naming the allowed ones, types, ranges
and finiteness checked) and :class:`Section` makes a frozen dataclass whose fields are declared
with :func:`spec` validate itself the same way (``__post_init__``) and gain ``from_dict``.
``nodes/params.py`` builds the ROS ``ParameterDescriptor`` of a node parameter from the same
spec. Pure Python (no rclpy).

Every error is a :class:`ConfigError` (subsystems raise subclasses of it) whose message has one
format::

    <file>: <key.path>=<value> must be <requirement> (<unit>): <description>

e.g. ``config/bench.yaml: sensors.pressure.rate_hz=0.0 must be in (0, 1e+06] (Hz): sample
rate`` or ``config/bench.yaml: sensors.pressure.rate=5 is an unknown key; allowed:
bandwidth_hz, max_pa, ...``; the unit and the description are left out when the field has
none; a missing required key reads ``<file>: <key.path> must be given (<unit>): ...``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Mapping, Sequence
from contextvars import ContextVar
from typing import Any, ClassVar, Self, TypeVar

import numpy as np

__all__ = [
    "NO_VALUE",
    "REQUIRED",
    "ConfigError",
    "Field",
    "Section",
    "build",
    "format_error",
    "join_path",
    "section_fields",
    "spec",
    "validate_section",
]


class _Required:
    """Sentinel of a field without a default (the key must be given)."""

    _instance: _Required | None = None

    def __new__(cls) -> _Required:
        if cls._instance is None:
            cls._instance = super().__new__(cls)
        return cls._instance

    def __repr__(self) -> str:
        return "REQUIRED"


REQUIRED: Any = _Required()
"""Default of a field that has none: the key must be given."""

_MISSING: Any = object()
NO_VALUE: Any = _MISSING
"""Pass as ``value`` to :func:`format_error` / :meth:`ConfigError.at` to print no ``=value``
(a missing key, or a problem of a whole section)."""
_T = TypeVar("_T")
_META_KEY = "soft_gripper_ros.field"
_MAX_VALUE_CHARS = 120


# --------------------------------------------------------------------------- error format


def join_path(path: str, key: str | int) -> str:
    """``'sensors' + 'pressure'`` -> ``'sensors.pressure'``; an int key gives ``path[i]``."""
    if isinstance(key, int):
        return f"{path}[{key}]"
    return f"{path}.{key}" if path else str(key)


def _format_value(value: Any) -> str:
    if isinstance(value, np.ndarray):
        value = value.tolist()
    elif isinstance(value, np.generic):
        value = value.item()
    text = repr(value)
    if len(text) > _MAX_VALUE_CHARS:
        text = text[: _MAX_VALUE_CHARS - 3] + "..."
    return text


def format_error(
    file: str,
    path: str,
    value: Any,
    requirement: str,
    *,
    unit: str = "",
    description: str = "",
) -> str:
    """The one error message format of configuration and parameter errors.

    :param file: where the value came from (file name, ``ros parameter``, a node name, a
        class); ``''`` for a function argument (no prefix).
    :param path: dotted key path inside it (``sensors.pressure.rate_hz``, ``steps[2].to_kpa``).
    :param value: the offending value (``_MISSING``-like sentinels print no ``=value``).
    :param requirement: what it must be, starting with a verb (``must be in [0, 1]``).
    :param unit: unit of the field, shown in parentheses.
    :param description: what the field is.
    :returns: ``<file>: <path>=<value> <requirement> (<unit>): <description>``.
    """
    if file:
        where = f"{file}: {path}" if path else f"{file}:"
    else:
        where = path
    text = (
        f"{where} {requirement}"
        if value is _MISSING
        else f"{where}={_format_value(value)} {requirement}"
    )
    if unit:
        text += f" ({unit})"
    if description:
        text += f": {description}"
    return text


class ConfigError(ValueError):
    """Invalid configuration or parameter value (the root of every config error class).

    :ivar file: where the value came from (or None for a free-form message).
    :ivar path: key path of the value.
    :ivar value: the offending value.
    """

    def __init__(
        self, message: str, *, file: str | None = None, path: str = "", value: Any = None
    ) -> None:
        super().__init__(message)
        self.file = file
        self.path = path
        self.value = value

    @classmethod
    def at(
        cls,
        file: str,
        path: str,
        value: Any,
        requirement: str,
        *,
        unit: str = "",
        description: str = "",
    ) -> Self:
        """An error in the one format (see :func:`format_error`)."""
        message = format_error(file, path, value, requirement, unit=unit, description=description)
        return cls(message, file=file, path=path, value=value)


# --------------------------------------------------------------------------- field spec


def _num(x: float) -> str:
    return f"{x:g}"


def _is_real(value: Any) -> bool:
    return not isinstance(value, bool | np.bool_) and isinstance(
        value, int | float | np.integer | np.floating
    )


def _is_int(value: Any) -> bool:
    return not isinstance(value, bool | np.bool_) and isinstance(value, int | np.integer)


def _choices_text(choices: Iterable[Any]) -> str:
    return "{" + ", ".join(repr(c) for c in choices) + "}"


_ITEM_WORDS = {float: "numbers", int: "integers", str: "strings", bool: "booleans"}


@dataclasses.dataclass(frozen=True)
class Field:
    """One configuration key or node parameter.

    :param name: key name.
    :param default: value when the key is absent; :data:`REQUIRED` = must be given.
    :param description: what it is (shown in errors and ROS parameter descriptors).
    :param low: lower bound of a number (None = unbounded); a string names an earlier field of
        the same section whose validated value is the bound.
    :param high: upper bound, like ``low``.
    :param choices: allowed values (for a list: allowed items).
    :param read_only: structural node parameter (cannot change after start-up).
    :param unit: unit of the value (``Pa``, ``s``, ``Hz``, ...), shown in errors/descriptors.
    :param low_open: exclude ``low`` itself.
    :param high_open: exclude ``high`` itself.
    :param type: ``float`` (ints accepted), ``int``, ``bool``, ``str``, ``list``, ``dict`` (any
        mapping, its content checked elsewhere) or ``object`` (anything); None = the type of
        ``default``.
    :param item: item type of a list (``float``, ``int``, ``str``, ``bool``); None = from the
        default's first item, else ``float``.
    :param length: exact list length (None = any).
    :param min_length: shortest list (for a string: 1 = not empty or blank).
    :param unique: list items must be distinct.
    :param optional: None is accepted (and kept).
    :param inf_is_none: ``inf`` means None (ROS double parameters cannot be None).
    :param unit_vector: a list of numbers normalised to unit length (zero norm rejected).
    :param as_array: return a list of numbers as a read-only float64 ``numpy`` array.
    """

    name: str
    default: Any = REQUIRED
    description: str = ""
    low: float | str | None = None
    high: float | str | None = None
    choices: Sequence[Any] | None = None
    read_only: bool = True
    unit: str = ""
    low_open: bool = False
    high_open: bool = False
    type: type | None = None
    item: type | None = None
    length: int | None = None
    min_length: int = 0
    unique: bool = False
    optional: bool = False
    inf_is_none: bool = False
    unit_vector: bool = False
    as_array: bool = False

    # -- types and text ------------------------------------------------------------------

    def value_type(self) -> type:
        """The checked type (``float``, ``int``, ``bool``, ``str``, ``list``, ``dict``, ``object``)."""
        if self.type is not None:
            return self.type
        d = self.default
        if d is REQUIRED or d is None:
            return object
        if isinstance(d, bool | np.bool_):
            return bool
        if _is_int(d):
            return int
        if _is_real(d):
            return float
        if isinstance(d, str):
            return str
        if isinstance(d, Mapping):
            return dict
        if isinstance(d, list | tuple | np.ndarray):
            return list
        return object

    def item_type(self) -> type:
        """Item type of a list field."""
        if self.item is not None:
            return self.item
        d = self.default
        if isinstance(d, list | tuple | np.ndarray) and len(d) > 0:
            first = d[0]
            if isinstance(first, str):
                return str
            if isinstance(first, bool | np.bool_):
                return bool
            if _is_int(first) and not self.as_array and not self.unit_vector:
                return int
        return float

    def bounds(self, values: Mapping[str, Any] | None = None) -> tuple[float | None, float | None]:
        """``(low, high)`` with field-name bounds resolved from ``values`` (None = unbounded)."""

        def resolve(b: float | str | None) -> float | None:
            if isinstance(b, str):
                if values is None or values.get(b) is None:
                    return None
                return float(values[b])
            return None if b is None else float(b)

        return resolve(self.low), resolve(self.high)

    def range_text(self, values: Mapping[str, Any] | None = None) -> str:
        """``[lo, hi]`` / ``(lo, hi]`` / ``{a, b}``; empty when unconstrained."""
        if self.choices is not None and self.value_type() is not list:
            return _choices_text(self.choices)
        lo, hi = self.bounds(values)
        lo_name = self.low if isinstance(self.low, str) and lo is None else None
        hi_name = self.high if isinstance(self.high, str) and hi is None else None
        if lo is None and hi is None and lo_name is None and hi_name is None:
            return ""
        left = "(" if self.low_open or (lo is None and lo_name is None) else "["
        right = ")" if self.high_open or (hi is None and hi_name is None) else "]"
        lo_text = lo_name or ("-inf" if lo is None else _num(lo))
        hi_text = hi_name or ("inf" if hi is None else _num(hi))
        return f"{left}{lo_text}, {hi_text}{right}"

    def describe(self) -> str:
        """One line for a ROS parameter descriptor: description, unit, range, choices.

        ``"sample rate [Hz]. Range (0, 1e+06]."``
        """
        text = self.description.strip()
        if self.unit:
            text = f"{text} [{self.unit}]" if text else f"[{self.unit}]"
        if text and not text.endswith("."):
            text += "."
        if self.choices:
            text += f" One of: {', '.join(str(c) for c in self.choices)}."
        else:
            allowed = self.range_text()
            if allowed:
                text += f" Range {allowed}."
        if self.optional and self.inf_is_none:
            text += " inf = none."
        return text.strip()

    # -- validation -------------------------------------------------------------------------

    def error(
        self,
        file: str,
        path: str,
        value: Any,
        requirement: str,
        error: type[ConfigError] = ConfigError,
    ) -> ConfigError:
        """An error about this field in the one format."""
        return error.at(
            file, path, value, requirement, unit=self.unit, description=self.description
        )

    def check(
        self,
        value: Any,
        *,
        file: str,
        path: str | None = None,
        values: Mapping[str, Any] | None = None,
        error: type[ConfigError] = ConfigError,
    ) -> Any:
        """Validate and coerce one value.

        :param value: the candidate.
        :param file: source for the error message.
        :param path: key path (default: the field name).
        :param values: already validated fields of the section (for named bounds).
        :param error: the :class:`ConfigError` subclass to raise.
        :returns: the value: float for ``float``, tuple (or read-only array) for lists, ...
        :raises ConfigError: in the one format.
        """
        where = self.name if path is None else path
        if value is None and self.optional:
            return None
        kind = self.value_type()
        if self.inf_is_none and self.optional and _is_real(value) and float(value) == math.inf:
            return None  # ROS double parameters cannot be None: inf stands for it
        if kind is float:
            return self._check_real(value, where, file, values, error)
        if kind is int:
            if not _is_int(value):
                allowed = self.range_text(values)
                suffix = f" in {allowed}" if allowed else ""
                raise self.error(file, where, value, f"must be an integer{suffix}", error)
            self._check_range(int(value), value, where, file, values, error)
            return self._check_choices(int(value), where, file, error)
        if kind is bool:
            if not isinstance(value, bool | np.bool_):
                raise self.error(file, where, value, "must be true or false", error)
            return bool(value)
        if kind is str:
            if not isinstance(value, str):
                extra = f" one of {_choices_text(self.choices)}" if self.choices else ""
                raise self.error(file, where, value, f"must be a string{extra}", error)
            if len(value.strip()) < self.min_length:
                raise self.error(file, where, value, "must be a non-empty string", error)
            return self._check_choices(value, where, file, error)
        if kind is list:
            return self._check_list(value, where, file, error)
        if kind is dict:
            if not isinstance(value, Mapping):
                raise self.error(file, where, value, "must be a mapping of key -> value", error)
            return dict(value)
        return self._check_choices(value, where, file, error)

    def _check_real(
        self,
        value: Any,
        where: str,
        file: str,
        values: Mapping[str, Any] | None,
        error: type[ConfigError],
    ) -> float:
        allowed = self.range_text(values)
        suffix = f" in {allowed}" if allowed else ""
        if not _is_real(value):
            raise self.error(file, where, value, f"must be a number{suffix}", error)
        number = float(value)
        if not math.isfinite(number):
            raise self.error(file, where, value, f"must be a finite number{suffix}", error)
        self._check_range(number, value, where, file, values, error)
        return number

    def _check_range(
        self,
        number: float,
        value: Any,
        where: str,
        file: str,
        values: Mapping[str, Any] | None,
        error: type[ConfigError],
    ) -> None:
        lo, hi = self.bounds(values)
        too_low = lo is not None and (number <= lo if self.low_open else number < lo)
        too_high = hi is not None and (number >= hi if self.high_open else number > hi)
        if too_low or too_high:
            raise self.error(file, where, value, f"must be in {self.range_text(values)}", error)

    def _check_choices(self, value: Any, where: str, file: str, error: type[ConfigError]) -> Any:
        if self.choices is not None and value not in self.choices:
            raise self.error(
                file, where, value, f"must be one of {_choices_text(self.choices)}", error
            )
        return value

    def _list_requirement(self) -> str:
        item = self.item_type()
        words = _ITEM_WORDS.get(item, "values")
        if item is float:
            words = "finite numbers" if self.as_array or self.unit_vector else "numbers"
        count = f"{self.length} " if self.length is not None else ""
        if self.length is None and self.min_length > 0:
            count = "non-empty " if self.min_length == 1 else f"at least {self.min_length} "
            text = f"a {count}list of {'distinct ' if self.unique else ''}{words}"
        else:
            text = f"a list of {count}{'distinct ' if self.unique else ''}{words}"
        if self.choices is not None:
            text += f" from {_choices_text(self.choices)}"
        if self.unit_vector:
            text += " with a non-zero norm"
        return f"must be {text}"

    def _check_list(self, value: Any, where: str, file: str, error: type[ConfigError]) -> Any:
        requirement = self._list_requirement()
        if isinstance(value, str | bytes | Mapping) or not isinstance(
            value, list | tuple | np.ndarray
        ):
            raise self.error(file, where, value, requirement, error)
        items = (
            list(np.asarray(value).reshape(-1)) if isinstance(value, np.ndarray) else list(value)
        )
        if (self.length is not None and len(items) != self.length) or len(items) < self.min_length:
            raise self.error(file, where, value, requirement, error)
        item = self.item_type()
        out: list[Any] = []
        for x in items:
            if item is float:
                ok = _is_real(x) and math.isfinite(float(x))
                x = float(x) if ok else x
            elif item is int:
                ok = _is_int(x)
                x = int(x) if ok else x
            elif item is bool:
                ok = isinstance(x, bool | np.bool_)
            elif item is str:
                ok = isinstance(x, str)
            else:
                ok = True
            if not ok or (self.choices is not None and x not in self.choices):
                raise self.error(file, where, value, requirement, error)
            out.append(x)
        if self.unique and len(set(out)) != len(out):
            raise self.error(file, where, value, requirement, error)
        if item is float:
            lo, hi = self.bounds()
            for x in out:
                if (lo is not None and x < lo) or (hi is not None and x > hi):
                    raise self.error(
                        file, where, value, f"must have every item in {self.range_text()}", error
                    )
        if self.unit_vector:
            vector = np.array(out, dtype=np.float64)
            norm = float(np.linalg.norm(vector))
            if norm < 1e-12:
                raise self.error(file, where, value, requirement, error)
            vector = vector / norm
            vector.setflags(write=False)
            return vector if self.as_array else tuple(float(x) for x in vector)
        if self.as_array:
            vector = np.array(out, dtype=np.float64)
            vector.setflags(write=False)
            return vector
        return tuple(out)


def validate_section(
    fields: Sequence[Field],
    data: Any,
    *,
    file: str,
    path: str = "",
    error: type[ConfigError] = ConfigError,
    allow_unknown: bool = False,
) -> dict[str, Any]:
    """Validate a mapping against its fields.

    Fields are checked in order, so a bound naming another field must name an earlier one.

    :param fields: the section's fields.
    :param data: the section as read (a mapping; None = empty).
    :param file: source for error messages (file name, ``ros parameter``, ...).
    :param path: key path of the section (``sensors.pressure``; ``''`` at the top level).
    :param error: the :class:`ConfigError` subclass to raise.
    :param allow_unknown: keep keys no field declares (copied unchecked) instead of failing.
    :returns: every field's validated value (defaults filled), plus unknown keys if allowed.
    :raises ConfigError: on the first problem, in the one format.
    """
    if data is None:
        data = {}
    if not isinstance(data, Mapping):
        raise error.at(file, path, data, "must be a mapping of key -> value")
    by_name = {f.name: f for f in fields}
    unknown = [k for k in data if k not in by_name]
    if unknown and not allow_unknown:
        key = sorted(str(k) for k in unknown)[0]
        raw_key = next(k for k in unknown if str(k) == key)
        raise error.at(
            file,
            join_path(path, key),
            data[raw_key],
            f"is an unknown key; allowed: {', '.join(sorted(by_name))}",
        )
    values: dict[str, Any] = {}
    for f in fields:
        where = join_path(path, f.name)
        raw = data.get(f.name, _MISSING)
        if raw is _MISSING:
            if f.default is REQUIRED:
                raise f.error(file, where, _MISSING, "must be given", error)
            raw = f.default
        values[f.name] = f.check(raw, file=file, path=where, values=values, error=error)
    for k in unknown:
        values[k] = data[k]
    return values


# --------------------------------------------------------------------------- dataclass sections


def spec(default: Any = REQUIRED, unit: str = "", description: str = "", **options: Any) -> Any:
    """A dataclass field carrying its :class:`Field` (the name comes from the attribute).

    ``rate_hz: float = spec(1000.0, "Hz", "sample rate", low=0.0, high=1e6, low_open=True)``

    :param default: default value (a list or dict default becomes a factory).
    :param unit: unit of the value.
    :param description: what it is.
    :param options: any other :class:`Field` argument (``low``, ``high``, ``choices``, ...).
    """
    field_spec = Field("", default, description, unit=unit, **options)
    metadata = {_META_KEY: field_spec}
    if default is REQUIRED:
        return dataclasses.field(metadata=metadata)
    if isinstance(default, list | dict):
        return dataclasses.field(default_factory=lambda: type(default)(default), metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


_FIELDS_CACHE: dict[type, tuple[Field, ...]] = {}


def section_fields(cls: type) -> tuple[Field, ...]:
    """The :class:`Field` of every dataclass field of ``cls`` declared with :func:`spec`."""
    cached = _FIELDS_CACHE.get(cls)
    if cached is None:
        cached = tuple(
            dataclasses.replace(f.metadata[_META_KEY], name=f.name)
            for f in dataclasses.fields(cls)
            if _META_KEY in f.metadata
        )
        _FIELDS_CACHE[cls] = cached
    return cached


_LOCATION: ContextVar[tuple[str, str] | None] = ContextVar(
    "soft_gripper_ros_config_location", default=None
)


def build(
    cls: type[_T],
    data: Any,
    *,
    file: str | None = None,
    path: str = "",
    error: type[ConfigError] | None = None,
) -> _T:
    """Validate ``data`` against the fields of dataclass ``cls`` and construct it.

    :param cls: a dataclass whose fields are declared with :func:`spec`.
    :param data: the section mapping.
    :param file: source for error messages (default: the class name).
    :param path: key path of the section.
    :param error: error class (default: ``cls.ERROR`` or :class:`ConfigError`).
    :raises ConfigError: in the one format.
    """
    err = error or getattr(cls, "ERROR", ConfigError)
    source = file or cls.__name__
    values = validate_section(section_fields(cls), data, file=source, path=path, error=err)
    token = _LOCATION.set((source, path))
    try:
        return cls(**values)
    finally:
        _LOCATION.reset(token)


class Section:
    """Base of frozen config dataclasses declared with :func:`spec`.

    ``__post_init__`` validates and coerces every field (also on direct construction); the
    ``from_dict`` classmethod rejects unknown keys and names the file and key path in errors.
    Subclasses with cross-field checks override ``__post_init__``, call ``super()`` first, and
    raise :meth:`_error`.
    """

    ERROR: ClassVar[type[ConfigError]] = ConfigError
    """The error class this section raises (a :class:`ConfigError` subclass)."""

    def __post_init__(self) -> None:
        file, path = self._location()
        current = {f.name: getattr(self, f.name) for f in section_fields(type(self))}
        values = validate_section(
            section_fields(type(self)), current, file=file, path=path, error=self.ERROR
        )
        for name, value in values.items():
            object.__setattr__(self, name, value)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], *, file: str | None = None, path: str = "") -> Self:
        """Validated config from a mapping (YAML section / ROS parameters).

        :param data: key -> value; missing keys take the defaults.
        :param file: source for error messages (default: the class name).
        :param path: key path of the section in the file.
        :raises ConfigError: (``cls.ERROR``) on an unknown key or an invalid value.
        """
        return build(cls, data, file=file, path=path)

    @classmethod
    def field_specs(cls) -> tuple[Field, ...]:
        """The section's fields (defaults, units, ranges, descriptions)."""
        return section_fields(cls)

    def _location(self) -> tuple[str, str]:
        return _LOCATION.get() or (type(self).__name__, "")

    def _error(self, key: str, value: Any, requirement: str) -> ConfigError:
        """An error about field ``key`` (or a sub-key like ``principal_point_px[0]``)."""
        file, path = self._location()
        base = key.split("[", 1)[0]
        spec_ = next((f for f in section_fields(type(self)) if f.name == base), None)
        return self.ERROR.at(
            file,
            join_path(path, key),
            value,
            requirement,
            unit=spec_.unit if spec_ else "",
            description=spec_.description if spec_ else "",
        )
