"""Machine definition: schema, validation and loading from YAML.

A machine file names the kinematics (``cartesian`` X,Y; ``polar`` X,C; ``redundant``
X,Y,C), the controller sampling period, the feeds, the chord tolerance, the rotary
table centre and the limits of every joint axis.  Units live in the YAML field names
(``sampling_period_ms``, ``max_velocity_deg_s``); inside the library everything is
mm, s and rad.

Files are read with PyYAML's safe loader only: a tag that would build a Python object
(``!!python/object/apply:os.system``) is a :class:`~postproc.errors.MachineError`,
never executed.  Every validation error reads ``file:line: field: what; got ...``
with the line taken from the YAML node marks; a missing field names the line of the
key that holds the mapping it is missing from (the first line for a top-level field).

The schema is one declarative table, ``TOP_FIELDS`` (with ``OUTPUT_FIELDS`` and
``AXIS_FIELDS``): it drives the checker, the key lists of the error messages and the
documented schema (:func:`schema_markdown`, written to ``docs/machine-schema.md``).

Decisions worth knowing:

- Linear axes must state ``travel_mm`` (``null`` = explicitly unchecked); the rotary C
  axis may omit ``travel_deg`` (a direct-drive table usually turns without end).
- Polar X travel is the *physical* stage travel, which may cross the table centre
  (e.g. ``[-25, 25]``).  The polar inverse kinematics only commands r >= 0, so the
  reachable radius is ``[max(min, 0), max]`` (:attr:`Machine.radius_range_mm`); a polar
  X travel with ``max <= 0`` can reach no radius but 0 and is rejected.
- ``redundancy`` on a cartesian or polar machine is rejected (it would silently do
  nothing).  ``table_center_mm`` is accepted for every kinematics (part points are
  taken relative to it).
- Duplicate keys in a mapping are rejected (plain YAML would keep the last silently).
"""

from __future__ import annotations

import math
import os
import reprlib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from postproc.errors import MachineError
from postproc.readers._inputs import remember_input
from postproc.vocabulary import (
    DEFAULT_REDUNDANCY,
    JOINTS,
    KINEMATICS,
    REDUNDANCY_POLICIES,
    Kinematics,
    Redundancy,
)
from postproc.vocabulary import ROTARY_AXES as _ROTARY_AXES

__all__ = [
    "Axis",
    "Machine",
    "Kinematics",
    "Redundancy",
    "KINEMATICS",
    "REDUNDANCY_POLICIES",
    "JOINTS",
    "BUNDLED_MACHINES",
    "AXIS_FIELDS",
    "AxisField",
    "Field",
    "OUTPUT_FIELDS",
    "TOP_FIELDS",
    "schema_markdown",
    "load_machine",
    "parse_machine",
    "bundled_machine_dir",
]

_DECIMALS_RANGE = (0, 9)
_DEFAULT_REDUNDANCY: Redundancy = DEFAULT_REDUNDANCY
_DEFAULT_DECIMALS = 6


# --------------------------------------------------------------------------- the schema


@dataclass(frozen=True)
class Field:
    """One field of a machine file.

    key : the YAML key (with its unit: ``sampling_period_ms``)
    kind : how it is checked: ``name`` (a non-empty string), ``choice`` (one of
        ``choices``), ``positive`` (a finite number > 0), ``point`` ([x, y] in mm),
        ``integer`` (within ``bounds``), ``section`` (a mapping of ``fields``), ``axes``
        (a mapping of the kinematics' joints to ``AXIS_FIELDS``)
    doc : what it means, for the documented schema
    required : a file must state it; otherwise ``default`` applies
    at_most : the key of another field this one must not exceed
    only_for : the one kinematics the field applies to (elsewhere it is an error)
    """

    key: str
    kind: str
    doc: str
    required: bool = True
    default: Any = None
    choices: tuple = ()
    bounds: tuple | None = None
    at_most: str | None = None
    only_for: str | None = None
    fields: tuple = ()


@dataclass(frozen=True)
class AxisField:
    """One limit of a joint axis, with its key on a linear (mm) and a rotary (deg) axis.

    attribute : the ``Axis`` attribute it sets (internal units: mm or rad)
    kind : ``travel`` ([min, max] or null) or ``positive`` (a finite number > 0)
    required : (on a linear axis, on a rotary axis)
    listed : named in the "allowed keys" of an unknown-key message (the limits every
        file has; the optional ``max_jerk`` came later and the pinned messages stay)
    """

    attribute: str
    linear_key: str
    rotary_key: str
    kind: str
    doc: str
    required: tuple = (True, True)
    listed: bool = True

    def key(self, rotary: bool) -> str:
        return self.rotary_key if rotary else self.linear_key


OUTPUT_FIELDS: tuple[Field, ...] = (
    Field("decimals", "integer", "decimals of the joint words in the program", required=False,
          default=_DEFAULT_DECIMALS, bounds=_DECIMALS_RANGE),
)

#: The top level of a machine file, in the order the "allowed keys" of a message list them.
TOP_FIELDS: tuple[Field, ...] = (
    Field("name", "name", "machine name; `load_machine()` also finds bundled files by it"),
    Field("kinematics", "choice", "the machine kind and its joints: cartesian X, Y; polar X, C; "
          "redundant X, Y, C", choices=KINEMATICS),
    Field("sampling_period_ms", "positive", "controller sampling period T (one program block per period)"),
    Field("default_feed_mm_s", "positive", "feed used when the command line gives none",
          at_most="max_feed_mm_s"),
    Field("max_feed_mm_s", "positive", "programmed feed cap (`--feed auto` never exceeds it)"),
    Field("chord_tolerance_mm", "positive", "chord tolerance δ (`--tolerance` overrides it)"),
    Field("table_center_mm", "point", "rotary table centre in part coordinates", required=False,
          default=(0.0, 0.0)),
    Field("redundancy", "choice", "how the redundant machine chooses its free table increment: "
          "min-error minimises the chord error, tolerance takes the least table motion within "
          "the tolerance", required=False, default=_DEFAULT_REDUNDANCY, choices=REDUNDANCY_POLICIES,
          only_for="redundant"),
    Field("axes", "axes", "exactly the joints of the kinematics, each with the limits below"),
    Field("output", "section", "program output", required=False, fields=OUTPUT_FIELDS),
)

#: The limits of one joint axis (``axes.X``, ``axes.Y``, ``axes.C``).
AXIS_FIELDS: tuple[AxisField, ...] = (
    AxisField("travel", "travel_mm", "travel_deg", "travel",
              "travel [min, max], or null for unchecked; a rotary axis may omit it (turns without end)",
              required=(True, False)),
    AxisField("max_velocity", "max_velocity_mm_s", "max_velocity_deg_s", "positive", "largest speed"),
    AxisField("max_acceleration", "max_acceleration_mm_s2", "max_acceleration_deg_s2", "positive",
              "largest acceleration"),
    AxisField("max_jerk", "max_jerk_mm_s3", "max_jerk_deg_s3", "positive",
              "largest jerk (for feed scheduling); absent = not limited",
              required=(False, False), listed=False),
)

_TOP_KEYS = tuple(f.key for f in TOP_FIELDS)
_TOP_REQUIRED = tuple(f.key for f in TOP_FIELDS if f.required)
_OUTPUT_KEYS = tuple(f.key for f in OUTPUT_FIELDS)
_LINEAR_KEYS = tuple(f.linear_key for f in AXIS_FIELDS)
_ROTARY_KEYS = tuple(f.rotary_key for f in AXIS_FIELDS)


# --------------------------------------------------------------------------- records


@dataclass(frozen=True)
class Axis:
    """Limits of one joint axis, in internal units.

    Parameters
    ----------
    name : str
        ``"X"``, ``"Y"`` or ``"C"``.
    rotary : bool
        True for the rotary table C (internal unit rad), False for linear axes (mm).
    travel : tuple of float or None
        ``(min, max)`` in mm (linear) or rad (rotary); None means unlimited.
    max_velocity : float
        Maximum speed, mm/s or rad/s, > 0.
    max_acceleration : float
        Maximum acceleration, mm/s² or rad/s², > 0.
    max_jerk : float or None
        Maximum jerk, mm/s³ or rad/s³, > 0; None when the file states none.

    Examples
    --------
    >>> c = Axis("C", True, None, math.radians(3600.0), math.radians(36000.0))
    >>> c.unit, round(c.to_display(c.max_velocity), 9)
    ('deg', 3600.0)
    """

    name: str
    rotary: bool
    travel: tuple[float, float] | None
    max_velocity: float
    max_acceleration: float
    max_jerk: float | None = None

    @property
    def unit(self) -> str:
        """Display unit of positions: ``"deg"`` for rotary, ``"mm"`` for linear axes."""
        return "deg" if self.rotary else "mm"

    def to_display(self, value):
        """Convert a position/velocity/acceleration from internal to display units.

        Parameters
        ----------
        value : float or array_like
            Value(s) in mm (linear) or rad (rotary), or their time derivatives.

        Returns
        -------
        float or ndarray
            Same shape, in mm or deg (per s, per s² alike).  Linear values are returned
            unchanged (as float / float64 array).
        """
        if np.ndim(value) == 0:
            v = float(value)
            return math.degrees(v) if self.rotary else v
        arr = np.asarray(value, dtype=np.float64)
        return np.degrees(arr) if self.rotary else arr.copy()

    def from_display(self, value):
        """Inverse of :meth:`to_display`: mm or deg to mm or rad (same shape)."""
        if np.ndim(value) == 0:
            v = float(value)
            return math.radians(v) if self.rotary else v
        arr = np.asarray(value, dtype=np.float64)
        return np.radians(arr) if self.rotary else arr.copy()

    @property
    def travel_display(self) -> tuple[float, float] | None:
        """``travel`` in display units (mm or deg), or None when unlimited."""
        if self.travel is None:
            return None
        return (self.to_display(self.travel[0]), self.to_display(self.travel[1]))

    @property
    def bounds(self) -> tuple[float, float]:
        """``travel`` with ``(-inf, inf)`` for an unlimited axis, for vectorized checks."""
        return self.travel if self.travel is not None else (-math.inf, math.inf)


@dataclass(frozen=True, eq=False)
class Machine:
    """A validated machine definition, in internal units (mm, s, rad).

    Build it with :func:`load_machine` or :func:`parse_machine`, which validate;
    constructing it directly trusts the caller.

    Parameters
    ----------
    name : str
        Machine name (the ``name:`` field).
    kinematics : {"cartesian", "polar", "redundant"}
    sampling_period_s : float
        Controller sampling period T, s (``sampling_period_ms`` / 1000).
    default_feed_mm_s : float
        Feed used when the caller gives none, mm/s.
    max_feed_mm_s : float
        Programmed feed cap (e.g. for ``--feed auto``), mm/s.
    chord_tolerance_mm : float
        Chord tolerance δ, mm.
    table_center_mm : (2,) float, mm
        Rotary table centre in part coordinates (read-only array).
    axes : dict of str to Axis
        Joint axes in joint order: cartesian X,Y; polar X,C; redundant X,Y,C.
    redundancy : {"min-error", "tolerance"}
        Policy for the free table increment of a redundant machine.
    decimals : int
        Decimals of the joint words in the written program.
    source : str or None
        File the machine was loaded from.
    """

    name: str
    kinematics: Kinematics
    sampling_period_s: float
    default_feed_mm_s: float
    max_feed_mm_s: float
    chord_tolerance_mm: float
    table_center_mm: np.ndarray
    axes: dict[str, Axis]
    redundancy: Redundancy = _DEFAULT_REDUNDANCY
    decimals: int = _DEFAULT_DECIMALS
    source: str | None = field(default=None)

    def __post_init__(self) -> None:
        center = np.array(self.table_center_mm, dtype=np.float64).reshape(2)
        center.flags.writeable = False
        object.__setattr__(self, "table_center_mm", center)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Machine):
            return NotImplemented
        return (
            self.name == other.name
            and self.kinematics == other.kinematics
            and self.sampling_period_s == other.sampling_period_s
            and self.default_feed_mm_s == other.default_feed_mm_s
            and self.max_feed_mm_s == other.max_feed_mm_s
            and self.chord_tolerance_mm == other.chord_tolerance_mm
            and bool(np.array_equal(self.table_center_mm, other.table_center_mm))
            and self.axes == other.axes
            and self.redundancy == other.redundancy
            and self.decimals == other.decimals
            and self.source == other.source
        )

    __hash__ = None  # type: ignore[assignment]  # holds a dict and an array

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Joint axis names in order: ``("X","Y")``, ``("X","C")`` or ``("X","Y","C")``."""
        return tuple(self.axes)

    @property
    def max_velocities(self) -> np.ndarray:
        """(n_joints,) float: maximum velocity per joint, mm/s or rad/s, in joint order."""
        return np.array([a.max_velocity for a in self.axes.values()], dtype=np.float64)

    @property
    def max_accelerations(self) -> np.ndarray:
        """(n_joints,) float: maximum acceleration per joint, mm/s² or rad/s²."""
        return np.array([a.max_acceleration for a in self.axes.values()], dtype=np.float64)

    @property
    def travel_bounds(self) -> np.ndarray:
        """(n_joints, 2) float: ``[min, max]`` per joint, ``±inf`` where unlimited."""
        return np.array([a.bounds for a in self.axes.values()], dtype=np.float64).reshape(-1, 2)

    @property
    def radius_range_mm(self) -> tuple[float, float] | None:
        """Reachable radius ``(r_min, r_max)`` of a polar machine, mm; None otherwise.

        The polar X axis commands r >= 0 only, so this is the X travel clipped at 0
        (``(0, inf)`` when X travel is unlimited).
        """
        if self.kinematics != "polar":
            return None
        lo, hi = self.axes["X"].bounds
        return (max(lo, 0.0), hi)


# --------------------------------------------------------------------------- YAML + lines


class _Doc:
    """Parsed YAML data with a map from key paths to 1-based source lines."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.key_lines: dict[tuple[str, ...], int] = {}
        self.map_lines: dict[tuple[str, ...], int] = {}
        self.root_line: int | None = None

    def error(self, message: str, line: int | None) -> MachineError:
        return MachineError(message, path=self.source, line=line)

    def line_of(self, path: tuple[str, ...]) -> int | None:
        """Line of the key at ``path``, else of the closest enclosing mapping."""
        while path:
            if path in self.key_lines:
                return self.key_lines[path]
            if path in self.map_lines:
                return self.map_lines[path]
            path = path[:-1]
        return self.map_lines.get((), self.root_line)


def _index_lines(doc: _Doc, node: yaml.Node, path: tuple[str, ...], seen_nodes: set | None = None) -> None:
    """Record key and mapping lines of ``node`` (recursively); reject duplicate keys.

    An alias is the same node object as its anchor: each node is visited once, so a
    "billion laughs" document (aliases of aliases, 10⁹ leaves in 300 bytes) takes
    linear, not exponential, time.
    """
    seen_nodes = set() if seen_nodes is None else seen_nodes
    if id(node) in seen_nodes:
        return
    seen_nodes.add(id(node))
    if isinstance(node, yaml.MappingNode):
        doc.map_lines.setdefault(path, node.start_mark.line + 1)
        seen: dict[str, int] = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                continue  # reported later as an unknown key
            key = key_node.value
            line = key_node.start_mark.line + 1
            if key in seen:
                where = _dotted(path + (key,))
                raise doc.error(
                    f"{where}: duplicate key (first on line {seen[key]})", line
                )
            seen[key] = line
            doc.key_lines.setdefault(path + (key,), line)
            _index_lines(doc, value_node, path + (key,), seen_nodes)
    elif isinstance(node, yaml.SequenceNode):
        for item in node.value:
            _index_lines(doc, item, path, seen_nodes)


def _parse_yaml(text: str, source: str) -> tuple[Any, _Doc]:
    """Safe-load ``text``; return (data, line index).  YAML problems -> MachineError."""
    doc = _Doc(source)
    try:
        loader = yaml.SafeLoader(text)
        try:
            node = loader.get_single_node()
            if node is None:
                raise doc.error(
                    "empty machine file; expected a mapping with "
                    + ", ".join(_TOP_REQUIRED),
                    None,
                )
            doc.root_line = node.start_mark.line + 1
            _index_lines(doc, node, ())
            data = loader.construct_document(node)
        finally:
            loader.dispose()
    except MachineError:
        raise  # our own (empty file, duplicate key); it is a ValueError too
    except yaml.constructor.ConstructorError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = None if mark is None else mark.line + 1
        if exc.problem and "constructor for the tag" in exc.problem:
            message = (
                "YAML tag not allowed (only plain data is read, with the safe loader): "
                f"{exc.problem}"
            )
        else:
            message = f"not valid YAML: {exc.problem or exc}"
        raise doc.error(message, line) from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = None if mark is None else mark.line + 1
        what = exc.problem or "syntax error"
        if exc.context:
            what += f" ({exc.context})"
        raise doc.error(f"not valid YAML: {what}", line) from None
    except yaml.reader.ReaderError as exc:
        line = text.count("\n", 0, exc.position) + 1
        char = f"#x{exc.character:04x}" if isinstance(exc.character, int) else repr(exc.character)
        raise doc.error(
            f"not valid YAML: unacceptable character {char} "
            f"(special characters are not allowed)",
            line,
        ) from None
    except yaml.YAMLError as exc:
        raise doc.error("not valid YAML: " + " ".join(str(exc).split()), None) from None
    except RecursionError:
        raise doc.error("not valid YAML: nesting too deep (or a recursive alias)", None) from None
    except ValueError as exc:  # e.g. an integer longer than Python's int_max_str_digits
        raise doc.error(f"not valid YAML: {exc}", None) from None
    return data, doc


# --------------------------------------------------------------------------- validation


def _dotted(path: tuple[str, ...]) -> str:
    return ".".join(str(p) for p in path) if path else "machine file"


def _got(value: Any) -> str:
    """Describe a value for an error message, in YAML terms."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return f"{str(value).lower()} (a boolean)"
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        # bounded repr: an aliased list of lists (billion laughs) would take forever in repr()
        text = _SHORT_REPR.repr(value)
        return text if len(text) <= 60 and "..." not in text else f"a list of {len(value)} items"
    return f"a {type(value).__name__} ({value!r:.40})"


_SHORT_REPR = reprlib.Repr()
_SHORT_REPR.maxlist = _SHORT_REPR.maxlevel = 6
_SHORT_REPR.maxstring = 60


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _as_finite(value: Any) -> float | None:
    """``value`` as a finite float, or None if it is no number / not finite."""
    if not _is_number(value):
        return None
    try:
        v = float(value)
    except OverflowError:
        return None
    return v if math.isfinite(v) else None


class _Checker:
    """Validate a machine mapping against the schema; raise at the first problem."""

    def __init__(self, doc: _Doc) -> None:
        self.doc = doc

    def fail(self, path: tuple[str, ...], message: str) -> MachineError:
        return self.doc.error(f"{_dotted(path)}: {message}", self.doc.line_of(path))

    def mapping(
        self,
        value: Any,
        path: tuple[str, ...],
        allowed: tuple[str, ...],
        required: tuple[str, ...],
        listed: tuple[str, ...] | None = None,
    ) -> dict:
        """``value`` as a mapping of ``allowed`` keys with every ``required`` one; an unknown
        key's message lists ``listed`` (default: all ``allowed``)."""
        if not isinstance(value, dict):
            raise self.fail(path, f"must be a mapping; got {_got(value)}")
        for key in value:
            if key in allowed:
                continue
            listing = f"allowed keys: {', '.join(allowed if listed is None else listed)}"
            if isinstance(key, str):
                raise self.fail(path + (key,), f"unknown key; {listing}")
            raise self.fail(path, f"unknown key {_got(key)}; {listing}")
        for key in required:
            if key not in value:
                raise self.doc.error(
                    f"{_dotted(path + (key,))}: missing required field",
                    self.doc.line_of(path),
                )
        return value

    def positive(self, value: Any, path: tuple[str, ...]) -> float:
        v = _as_finite(value)
        if v is None or v <= 0.0:
            raise self.fail(path, f"must be a finite number > 0; got {_got(value)}")
        return v

    def choice(self, value: Any, path: tuple[str, ...], allowed: tuple[str, ...]) -> str:
        if not isinstance(value, str) or value not in allowed:
            raise self.fail(path, f"must be one of {', '.join(allowed)}; got {_got(value)}")
        return value

    def pair(self, value: Any, path: tuple[str, ...], unit: str) -> tuple[float, float]:
        """A list of 2 finite numbers."""
        expected = f"must be a list of 2 finite numbers [min, max] in {unit}"
        if not isinstance(value, list) or len(value) != 2:
            raise self.fail(path, f"{expected}; got {_got(value)}")
        a, b = (_as_finite(v) for v in value)
        if a is None or b is None:
            raise self.fail(path, f"{expected}; got {_got(value)}")
        return a, b

    def travel(self, value: Any, path: tuple[str, ...], unit: str) -> tuple[float, float] | None:
        if value is None:
            return None
        lo, hi = self.pair(value, path, unit)
        if not lo < hi:
            raise self.fail(path, f"min must be < max; got [{value[0]!r}, {value[1]!r}]")
        return lo, hi

    # ------------------------------------------------------------------ top level

    def machine(self, data: Any, source: str | None) -> Machine:
        top = self.mapping(data, (), _TOP_KEYS, _TOP_REQUIRED)
        values: dict[str, Any] = {}
        # in table order; the axes last: which axes a file must have depends on the kinematics
        for spec in sorted(TOP_FIELDS, key=lambda f: f.kind == "axes"):
            if spec.key not in top:
                values[spec.key] = spec.default
                continue
            if spec.only_for is not None and values["kinematics"] != spec.only_for:
                raise self.fail(
                    (spec.key,),
                    f"only applies to kinematics {spec.only_for}; got kinematics {values['kinematics']!r}",
                )
            values[spec.key] = self.field(spec, top[spec.key], (spec.key,), values)
            for other in TOP_FIELDS:  # "at most" checks once both numbers are known
                if other.at_most is not None and {other.key, other.at_most} <= values.keys() and spec.key in (
                    other.key, other.at_most
                ):
                    if values[other.key] > values[other.at_most]:
                        raise self.fail(
                            (other.key,),
                            f"must be <= {other.at_most} ({top[other.at_most]!r}); got {top[other.key]!r}",
                        )
        output = values["output"] or {}
        return Machine(
            name=values["name"],
            kinematics=values["kinematics"],
            sampling_period_s=values["sampling_period_ms"] / 1000.0,
            default_feed_mm_s=values["default_feed_mm_s"],
            max_feed_mm_s=values["max_feed_mm_s"],
            chord_tolerance_mm=values["chord_tolerance_mm"],
            table_center_mm=np.array(values["table_center_mm"], dtype=np.float64),
            axes=values["axes"],
            redundancy=values["redundancy"],
            decimals=output.get("decimals", _DEFAULT_DECIMALS),
            source=source,
        )

    def field(self, spec: Field, value: Any, path: tuple[str, ...], values: dict) -> Any:
        """Check one present field; its value (numbers as float)."""
        if spec.kind == "name":
            if not isinstance(value, str) or not value.strip():
                raise self.fail(path, f"must be a non-empty string; got {_got(value)}")
            return value
        if spec.kind == "choice":
            return self.choice(value, path, spec.choices)
        if spec.kind == "positive":
            return self.positive(value, path)
        if spec.kind == "point":
            if not isinstance(value, list) or len(value) != 2 or any(_as_finite(v) is None for v in value):
                raise self.fail(path, f"must be a list of 2 finite numbers [x, y] in mm; got {_got(value)}")
            return (float(value[0]), float(value[1]))
        if spec.kind == "integer":
            lo, hi = spec.bounds
            if not isinstance(value, int) or isinstance(value, bool) or not lo <= value <= hi:
                raise self.fail(path, f"must be an integer {lo}..{hi}; got {_got(value)}")
            return value
        if spec.kind == "section":
            keys = tuple(f.key for f in spec.fields)
            section = self.mapping(value, path, keys, tuple(f.key for f in spec.fields if f.required))
            return {
                f.key: self.field(f, section[f.key], path + (f.key,), values) for f in spec.fields if f.key in section
            }
        if spec.kind == "axes":
            return self.axes(value, values["kinematics"])
        raise AssertionError(f"unknown field kind {spec.kind!r}")

    # ------------------------------------------------------------------ axes

    def axes(self, value: Any, kinematics: str) -> dict[str, Axis]:
        path = ("axes",)
        joints = JOINTS[kinematics]
        if not isinstance(value, dict):
            raise self.fail(path, f"must be a mapping of axis names to limits; got {_got(value)}")
        for key in value:
            if key not in joints:
                message = (
                    f"unknown axis {_got(key)} for kinematics {kinematics}; "
                    f"expected {', '.join(joints)}"
                )
                if isinstance(key, str):
                    raise self.fail(path + (key,), message)
                raise self.fail(path, message)
        for axis in joints:
            if axis not in value:
                raise self.doc.error(
                    f"axes: missing axis {axis!r} required by kinematics {kinematics} "
                    f"({', '.join(joints)})",
                    self.doc.line_of(path),
                )
        return {axis: self.axis(value[axis], axis, kinematics) for axis in joints}

    def axis(self, value: Any, name: str, kinematics: str) -> Axis:
        path = ("axes", name)
        rotary = name in _ROTARY_AXES
        own, other = (_ROTARY_KEYS, _LINEAR_KEYS) if rotary else (_LINEAR_KEYS, _ROTARY_KEYS)
        kind, unit = ("rotary", "deg") if rotary else ("linear", "mm")
        if isinstance(value, dict):
            for key in value:
                if key in other:
                    wanted = own[other.index(key)]
                    raise self.fail(
                        path + (key,),
                        f"{name} is a {kind} axis: use {wanted} ({unit}), not {key}",
                    )
        required = tuple(f.key(rotary) for f in AXIS_FIELDS if f.required[rotary])
        listed = tuple(f.key(rotary) for f in AXIS_FIELDS if f.listed)
        spec = self.mapping(value, path, own, required, listed)

        limits: dict[str, Any] = {}
        for f in AXIS_FIELDS:
            key = f.key(rotary)
            if f.kind == "travel":
                limits[f.attribute] = self.travel(spec.get(key), path + (key,), unit)
            elif key in spec:
                limits[f.attribute] = self.positive(spec[key], path + (key,))
            else:
                limits[f.attribute] = None

        travel = limits["travel"]
        if kinematics == "polar" and name == "X" and travel is not None and travel[1] <= 0.0:
            key = AXIS_FIELDS[0].key(rotary)
            raise self.fail(
                path + (key,),
                "polar X is the radius r >= 0: max must be > 0 "
                f"(reachable radius is [max(min, 0), max]); got {_got(spec[key])}",
            )

        if rotary:  # deg → rad, per s, s², s³ alike
            limits = {
                k: (None if v is None else tuple(math.radians(x) for x in v) if isinstance(v, tuple) else math.radians(v))
                for k, v in limits.items()
            }
        return Axis(name, rotary, **limits)


# --------------------------------------------------------------------------- documented schema


def _field_type(spec: Field) -> str:
    if spec.kind == "name":
        return "non-empty string"
    if spec.kind == "choice":
        return " \\| ".join(f"`{c}`" for c in spec.choices)
    if spec.kind == "positive":
        return "number > 0"
    if spec.kind == "point":
        return "[x, y], finite numbers"
    if spec.kind == "integer":
        return f"integer {spec.bounds[0]}..{spec.bounds[1]}"
    if spec.kind == "section":
        return "mapping: " + ", ".join(f"`{f.key}`" for f in spec.fields)
    return "mapping of axis name to limits"


def _field_status(required: bool, default: Any) -> str:
    if required:
        return "required"
    if default is None:
        return "optional"
    shown = list(default) if isinstance(default, tuple) else default
    return f"optional, default `{shown}`"


def schema_markdown() -> str:
    """The machine-file schema as Markdown, rendered from ``TOP_FIELDS``, ``OUTPUT_FIELDS``
    and ``AXIS_FIELDS`` (``docs/machine-schema.md`` is this text)."""
    lines = [
        "# Machine files",
        "",
        "A machine file is a YAML mapping (read with the safe loader; duplicate keys are an error).",
        "Units are in the key names; inside postproc everything is mm, s and rad. Every error names",
        "the file, the line and the field: `m.yaml:12: axes.X.max_velocity_mm_s: must be a finite",
        "number > 0; got 0`.",
        "",
        "This page is rendered from the field table in `postproc/machine.py`",
        "(`postproc.machine.schema_markdown()`); a test checks that it matches.",
        "",
        "## Top level",
        "",
        "| key | value | | meaning |",
        "|---|---|---|---|",
    ]
    for spec in TOP_FIELDS:
        meaning = spec.doc
        if spec.at_most:
            meaning += f"; at most `{spec.at_most}`"
        if spec.only_for:
            meaning += f"; only on a {spec.only_for} machine"
        lines.append(f"| `{spec.key}` | {_field_type(spec)} | {_field_status(spec.required, spec.default)} | {meaning} |")
    lines += ["", "## `output`", "", "| key | value | | meaning |", "|---|---|---|---|"]
    for spec in OUTPUT_FIELDS:
        lines.append(f"| `{spec.key}` | {_field_type(spec)} | {_field_status(spec.required, spec.default)} | {spec.doc} |")
    lines += [
        "",
        "## `axes`",
        "",
        "The joints of the kinematics, no more and no fewer: "
        + "; ".join(f"{k} {', '.join(j)}" for k, j in JOINTS.items())
        + f". {', '.join(sorted(_ROTARY_AXES))} is rotary (degrees), the others linear (mm).",
        "",
        "| linear axis key | rotary axis key | value | linear | rotary | meaning |",
        "|---|---|---|---|---|---|",
    ]
    for f in AXIS_FIELDS:
        value = "[min, max] with min < max, or `null`" if f.kind == "travel" else "number > 0"
        status = [("required" if r else "optional") for r in f.required]
        lines.append(f"| `{f.linear_key}` | `{f.rotary_key}` | {value} | {status[0]} | {status[1]} | {f.doc} |")
    lines += [
        "",
        "A polar machine's X is the radius r >= 0: its travel may cross the table centre (the",
        "physical stroke), the reachable radius is [max(min, 0), max], and max must be > 0.",
        "",
    ]
    return "\n".join(lines)


# --------------------------------------------------------------------------- loading


def parse_machine(text: str, source: str = "<string>") -> Machine:
    """Validate a machine definition given as YAML text.

    Parameters
    ----------
    text : str
        YAML document (schema in the module docstring).
    source : str, default "<string>"
        Name used in error messages and stored as ``Machine.source``.

    Returns
    -------
    Machine

    Raises
    ------
    MachineError
        ``source:line: field: what; got ...`` for any YAML or schema problem.
    """
    data, doc = _parse_yaml(text, source)
    return _Checker(doc).machine(data, source)


def bundled_machine_dir():
    """Folder (a Traversable) holding the bundled machine files.

    The installed package ``postproc.machines`` if it has YAML files, else the
    source checkout's top-level ``machines/`` folder next to the package.
    """
    try:
        folder = resources.files("postproc.machines")
        if any(p.name.endswith(".yaml") for p in folder.iterdir()):
            return folder
    except (ModuleNotFoundError, TypeError, FileNotFoundError, NotADirectoryError):
        pass
    return Path(__file__).resolve().parent.parent / "machines"


def _bundled_files() -> dict[str, Any]:
    """Bundled machine files by stem, sorted."""
    try:
        entries = list(bundled_machine_dir().iterdir())
    except (FileNotFoundError, NotADirectoryError):
        return {}
    files = {p.name[: -len(".yaml")]: p for p in entries if p.name.endswith(".yaml")}
    return dict(sorted(files.items()))


#: Stems of the bundled machine files (``load_machine("redundant")``).
BUNDLED_MACHINES: tuple[str, ...] = tuple(_bundled_files())


def _read_text(path, source: str) -> str:
    if isinstance(path, Path):
        remember_input(path)  # a writer must never replace it
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise MachineError("no such machine file", path=source) from None
    except IsADirectoryError:
        raise MachineError("is a directory, expected a YAML machine file", path=source) from None
    except OSError as exc:
        raise MachineError(f"cannot read machine file: {exc.strerror}", path=source) from None
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise MachineError(
            f"not a text (UTF-8) file: undecodable byte at offset {exc.start}", path=source
        ) from None


def _unknown_machine(name: str) -> MachineError:
    bundled = _bundled_files()
    names = []
    for stem, path in bundled.items():
        try:
            data = yaml.safe_load(path.read_text(encoding="utf-8"))
            label = data.get("name") if isinstance(data, dict) else None
        except (yaml.YAMLError, OSError, UnicodeDecodeError):
            label = None
        names.append(f"{stem} ({label})" if isinstance(label, str) and label != stem else stem)
    listing = ", ".join(names) if names else "none found"
    return MachineError(
        f"unknown machine {name!r}: not a file and not a bundled machine; "
        f"bundled machines: {listing}"
    )


def load_machine(path_or_name: str | os.PathLike) -> Machine:
    """Load and validate a machine definition.

    Parameters
    ----------
    path_or_name : str or path-like
        A path to a YAML file; or a bundled machine by file name (``"redundant.yaml"``),
        stem (``"redundant"``) or ``name:`` field (``"redundant-xyc"``).  An existing
        file wins over a bundled machine of the same name; a ``Path`` object or a string
        with a directory separator is always taken as a path.

    Returns
    -------
    Machine
        With ``source`` set to the file read.

    Raises
    ------
    MachineError
        Missing/unreadable/empty/invalid file (``file:line: field: ...``), or an
        unknown name (the message lists the bundled machines).

    Examples
    --------
    >>> load_machine("redundant").joint_names
    ('X', 'Y', 'C')
    """
    is_path_like = isinstance(path_or_name, os.PathLike)
    text_arg = os.fspath(path_or_name)
    if isinstance(text_arg, bytes):
        text_arg = os.fsdecode(text_arg)
    path = Path(text_arg)
    has_sep = os.sep in text_arg or (os.altsep is not None and os.altsep in text_arg)

    if is_path_like or has_sep or path.is_file():
        return parse_machine(_read_text(path, text_arg), source=text_arg)

    bundled = _bundled_files()
    stem = text_arg[: -len(".yaml")] if text_arg.endswith(".yaml") else text_arg
    if stem in bundled:
        file = bundled[stem]
        source = str(file)
        return parse_machine(_read_text(file, source), source=source)
    for file in bundled.values():
        source = str(file)
        machine = parse_machine(_read_text(file, source), source=source)
        if machine.name == text_arg:
            return machine
    raise _unknown_machine(text_arg)
