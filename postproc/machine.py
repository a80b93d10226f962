"""Machine definition: schema, validation and loading from YAML.

A machine file names the kinematics (``cartesian`` X,Y; ``polar`` X,C; ``redundant``
X,Y,C), the controller sampling period, the feeds, the chord tolerance, the rotary
table centre and the limits of every joint axis.  Units live in the YAML field names
(``sampling_period_ms``, ``max_velocity_deg_s``); inside the library everything is
mm, s and rad (DESIGN.md §4, STYLE.md "Units and names").

Files are read with PyYAML's safe loader only: a tag that would build a Python object
(``!!python/object/apply:os.system``) is a :class:`~postproc.errors.MachineError`,
never executed.  Every validation error reads ``file:line: field: what; got ...``
with the line taken from the YAML node marks; a missing field names the line of the
key that holds the mapping it is missing from (the first line for a top-level field).

Schema (``?`` = optional, with its default)::

    name: str                         # non-empty; load_machine() also finds bundled files by it
    kinematics: cartesian | polar | redundant
    sampling_period_ms: number > 0
    default_feed_mm_s: number > 0     # <= max_feed_mm_s
    max_feed_mm_s: number > 0
    chord_tolerance_mm: number > 0
    table_center_mm?: [x, y]          # default [0, 0]
    redundancy?: min-error | tolerance   # redundant only; default min-error
    axes:                             # exactly the joints of the kinematics
      X: {travel_mm: [min, max] | null, max_velocity_mm_s: >0, max_acceleration_mm_s2: >0}
      Y: {...same as X...}
      C: {travel_deg?: [min, max] | null, max_velocity_deg_s: >0, max_acceleration_deg_s2: >0}
    output?:
      decimals?: int 0..9             # default 6

Decisions worth knowing:

- Linear axes must state ``travel_mm`` (``null`` = explicitly unchecked); the rotary C
  axis may omit ``travel_deg`` (a direct-drive table usually turns without end).
- Polar X travel is the *physical* stage travel, which may cross the table centre
  (e.g. ``[-25, 25]``).  The polar inverse kinematics only commands r >= 0, so the
  reachable radius is ``[max(min, 0), max]`` (:attr:`Machine.radius_range_mm`); a polar
  X travel with ``max <= 0`` can reach no radius but 0 and is rejected.
- ``redundancy`` on a cartesian or polar machine is rejected (it would silently do
  nothing).  ``table_center_mm`` is accepted for every kinematics (DESIGN.md §4: part
  points are taken relative to it).
- Duplicate keys in a mapping are rejected (plain YAML would keep the last silently).
"""

from __future__ import annotations

import math
import os
import reprlib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Literal, get_args

import numpy as np
import yaml

from postproc.errors import MachineError
from postproc.readers._inputs import remember_input

__all__ = [
    "Axis",
    "Machine",
    "Kinematics",
    "Redundancy",
    "KINEMATICS",
    "REDUNDANCY_POLICIES",
    "JOINTS",
    "BUNDLED_MACHINES",
    "load_machine",
    "parse_machine",
    "bundled_machine_dir",
]

Kinematics = Literal["cartesian", "polar", "redundant"]
Redundancy = Literal["min-error", "tolerance"]

KINEMATICS: tuple[str, ...] = get_args(Kinematics)
REDUNDANCY_POLICIES: tuple[str, ...] = get_args(Redundancy)

#: Joint axes of each kinematics, in the order they appear in ``Machine.axes``.
JOINTS: dict[str, tuple[str, ...]] = {
    "cartesian": ("X", "Y"),
    "polar": ("X", "C"),
    "redundant": ("X", "Y", "C"),
}

_ROTARY_AXES = frozenset({"C"})
_KNOWN_AXES = ("X", "Y", "C")

_TOP_KEYS = (
    "name",
    "kinematics",
    "sampling_period_ms",
    "default_feed_mm_s",
    "max_feed_mm_s",
    "chord_tolerance_mm",
    "table_center_mm",
    "redundancy",
    "axes",
    "output",
)
_TOP_REQUIRED = (
    "name",
    "kinematics",
    "sampling_period_ms",
    "default_feed_mm_s",
    "max_feed_mm_s",
    "chord_tolerance_mm",
    "axes",
)
_LINEAR_KEYS = ("travel_mm", "max_velocity_mm_s", "max_acceleration_mm_s2")
_ROTARY_KEYS = ("travel_deg", "max_velocity_deg_s", "max_acceleration_deg_s2")
_OUTPUT_KEYS = ("decimals",)
_DECIMALS_RANGE = (0, 9)

_DEFAULT_REDUNDANCY: Redundancy = "min-error"
_DEFAULT_DECIMALS = 6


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
    ) -> dict:
        if not isinstance(value, dict):
            raise self.fail(path, f"must be a mapping; got {_got(value)}")
        for key in value:
            if key in allowed:
                continue
            listing = f"allowed keys: {', '.join(allowed)}"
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

        name = top["name"]
        if not isinstance(name, str) or not name.strip():
            raise self.fail(("name",), f"must be a non-empty string; got {_got(name)}")
        kinematics = self.choice(top["kinematics"], ("kinematics",), KINEMATICS)
        period_ms = self.positive(top["sampling_period_ms"], ("sampling_period_ms",))
        default_feed = self.positive(top["default_feed_mm_s"], ("default_feed_mm_s",))
        max_feed = self.positive(top["max_feed_mm_s"], ("max_feed_mm_s",))
        if default_feed > max_feed:
            raise self.fail(
                ("default_feed_mm_s",),
                f"must be <= max_feed_mm_s ({top['max_feed_mm_s']!r}); "
                f"got {top['default_feed_mm_s']!r}",
            )
        tolerance = self.positive(top["chord_tolerance_mm"], ("chord_tolerance_mm",))

        center = (0.0, 0.0)
        if "table_center_mm" in top:
            value = top["table_center_mm"]
            if not isinstance(value, list) or len(value) != 2 or any(
                _as_finite(v) is None for v in value
            ):
                raise self.fail(
                    ("table_center_mm",),
                    f"must be a list of 2 finite numbers [x, y] in mm; got {_got(value)}",
                )
            center = (float(value[0]), float(value[1]))

        redundancy: str = _DEFAULT_REDUNDANCY
        if "redundancy" in top:
            if kinematics != "redundant":
                raise self.fail(
                    ("redundancy",),
                    f"only applies to kinematics redundant; got kinematics {kinematics!r}",
                )
            redundancy = self.choice(top["redundancy"], ("redundancy",), REDUNDANCY_POLICIES)

        decimals = _DEFAULT_DECIMALS
        if "output" in top:
            output = self.mapping(top["output"], ("output",), _OUTPUT_KEYS, ())
            if "decimals" in output:
                value = output["decimals"]
                lo, hi = _DECIMALS_RANGE
                if not isinstance(value, int) or isinstance(value, bool) or not lo <= value <= hi:
                    raise self.fail(
                        ("output", "decimals"),
                        f"must be an integer {lo}..{hi}; got {_got(value)}",
                    )
                decimals = value

        axes = self.axes(top["axes"], kinematics)

        return Machine(
            name=name,
            kinematics=kinematics,  # type: ignore[arg-type]
            sampling_period_s=period_ms / 1000.0,
            default_feed_mm_s=default_feed,
            max_feed_mm_s=max_feed,
            chord_tolerance_mm=tolerance,
            table_center_mm=np.array(center, dtype=np.float64),
            axes=axes,
            redundancy=redundancy,  # type: ignore[arg-type]
            decimals=decimals,
            source=source,
        )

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
        required = own[1:] if rotary else own
        spec = self.mapping(value, path, own, required)

        travel = self.travel(spec.get(own[0]), path + (own[0],), unit)
        velocity = self.positive(spec[own[1]], path + (own[1],))
        acceleration = self.positive(spec[own[2]], path + (own[2],))

        if kinematics == "polar" and name == "X" and travel is not None and travel[1] <= 0.0:
            raise self.fail(
                path + (own[0],),
                "polar X is the radius r >= 0: max must be > 0 "
                f"(reachable radius is [max(min, 0), max]); got {_got(spec[own[0]])}",
            )

        if rotary:
            travel = None if travel is None else (math.radians(travel[0]), math.radians(travel[1]))
            velocity = math.radians(velocity)
            acceleration = math.radians(acceleration)
        return Axis(name, rotary, travel, velocity, acceleration)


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
