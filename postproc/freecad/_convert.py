"""FreeCAD CAM (Path) commands → a postproc ``Part``, in pure Python (no FreeCAD import).

A FreeCAD post processor receives ``Path.Command`` s: a ``Name`` (``G0``, ``G01``, ``M6``,
``(a comment)``) and ``Parameters`` holding only the axes that change, in millimetres, with
feeds ``F`` in **mm/s** and arc centres ``I J`` relative to the arc's start (``K`` is always
there, 0, for arcs in XY). This module turns a sequence of them (name + parameters dict,
one sequence per FreeCAD object) into a ``Part`` by running them through the G-code
reader's interpreter (``postproc.readers.gcode``), so a FreeCAD toolpath and the same
toolpath posted as G-code give the same contours:

- axes are modal: a command's missing axes keep their value; ``G0``/``G00``, ``G1``/``G01``,
  ``G2``/``G02``, ``G3``/``G03`` are the same codes;
- ``I J`` are relative to the true start; ``K`` is ignored (arcs in XY); the centre is moved
  onto the perpendicular bisector of the arc's start and end (by ~1e-7 mm: FreeCAD's two
  radii differ by that much), so an arc ends exactly where the next segment starts;
- **contours** are runs of feed moves at one Z, as the reader makes them: a rapid or a Z
  change ends one, so each depth pass (a ``G1`` plunge at the same XY, no retract) is a
  contour of its own at its own ``z_mm``, and the program cuts each pass at its depth;
  a feed move that changes XY and Z together (ramp, and each arc of a helix) is a contour
  of its own at the Z where it ends;
- **snap**: a coordinate within ``snap_mm`` of a value that axis had before is that value,
  and an XY end point within ``snap_mm`` of the running contour's start is that start, so
  FreeCAD's ~1e-7 mm wobble (X 6.09999995 here, 6.1 there) makes neither kinks nor tiny
  segments nor Z steps, and an outline closes exactly; no coordinate moves by more than
  ``snap_mm``;
- **feeds**: each contour's feed is the lowest ``F`` (mm/s) of its moves; ``F = 0`` (a
  tool controller whose feeds are unset) is ``default_feed_mm_s``;
- **comments**: comment commands, tool changes (``M6 T1``) and other M codes are kept as
  comments (text only), attached to the contour that follows them;
- **drilling cycles** (``G73 G81``–``G89``) are not XY contours: a ``ReaderError`` names the
  operation, the command and what to do, or, with ``skip_drilling``, they are skipped and
  named in ``skipped`` and in a comment;
- G91 (incremental), G20 (inches) and G90.1 do not occur in FreeCAD paths (absolute mm,
  relative centres) and are refused; everything else the G-code reader refuses
  (cutter compensation, other planes, A B C axes, ...) is refused with its message.

Errors are ``ReaderError`` s located as ``SOURCE/LABEL:N``: the object's label and the
command's 1-based index in its path.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Iterable, Mapping

import numpy as np

from ..errors import ReaderError
from ..geometry import Part
from ..readers._gcode_lexer import Block
from ..readers.gcode import _PLANES, ARC_RADIUS_SHORT_TOLERANCE, _Program

__all__ = ["Conversion", "DRILLING_CYCLES", "SNAP_MM", "convert_commands"]

#: Coordinates this close to a value their axis had before, or XY end points this close
#: to the running contour's start, are taken equal to it (mm): 1 nm, ten times FreeCAD's
#: wobble and far below any micromilling tolerance.
SNAP_MM = 1e-6

#: Canned drilling cycles (G code in tenths → name).
DRILLING_CYCLES = {
    730: "G73 peck drilling cycle", 810: "G81 drilling cycle", 820: "G82 drilling cycle with dwell",
    830: "G83 peck drilling cycle", 840: "G84 tapping cycle", 850: "G85 boring cycle",
    860: "G86 boring cycle", 870: "G87 back boring cycle", 880: "G88 boring cycle", 890: "G89 boring cycle",
}
_MOTION = {0, 10, 20, 30}
_REFUSED = {
    910: "G91 incremental distance mode (FreeCAD paths are absolute)",
    200: "G20 inch units (FreeCAD paths are in millimetres)",
    901: "G90.1 absolute arc centres (FreeCAD's I J are relative to the start)",
}
_NAME = re.compile(r"^([GM])(\d+(?:\.\d*)?)$")


@dataclass(frozen=True)
class Conversion:
    """What ``convert_commands`` returns.

    part : Part, one Contour per run of feed moves at one Z
    feeds_mm_s : per contour, the lowest programmed feed of its moves (F = 0 → the default)
    comments : per contour, the comments met before it (and after the previous contour)
    trailing_comments : comments after the last contour
    skipped : one message per skipped drilling cycle
    ramps : feed moves that changed XY and Z together (each became a contour)
    """

    part: Part
    feeds_mm_s: tuple
    comments: tuple
    trailing_comments: tuple
    skipped: tuple
    ramps: int

    @property
    def feed_mm_s(self) -> float | None:
        """The lowest contour feed (mm/s), None without contours."""
        return min(self.feeds_mm_s) if self.feeds_mm_s else None


def _comment_text(text: str) -> str:
    """A comment's text as LinuxCNC accepts it inside ``( )``: no nested parentheses."""
    return " ".join(text.replace("(", "[").replace(")", "]").split())


def _word(letter: str, value: float) -> str:
    number = f"{value:.6f}".rstrip("0").rstrip(".") if letter not in "TSHDP" else f"{value:g}"
    return f"{letter}{number}"


class _PathProgram(_Program):
    """The G-code reader's interpreter, recording each contour's feed and comments."""

    def __init__(self, source: str, default_feed_mm_s: float):
        super().__init__(source, None, 30.0)
        self.default_feed_mm_s = default_feed_mm_s
        self.feed_mm_s = default_feed_mm_s
        self.pending: list[str] = []
        self.contour_feeds: list[float] = []
        self.contour_comments: list[tuple] = []
        self._feed = math.inf
        self._comments: tuple = ()

    def _check_feed(self, words, what: str) -> None:
        """No refusal: FreeCAD's F = 0, or no F at all (a tool controller whose feeds are
        unset), is the machine's default feed (``feed_mm_s``)."""

    def add(self, make_segment, z_mm: float, ramp: bool) -> None:
        def make(start):
            segment = make_segment(start)
            # called after the reader closed the previous contour, before appending
            if not self.segments:
                self._comments, self.pending = tuple(self.pending), []
                self._feed = math.inf
            self._feed = min(self._feed, self.feed_mm_s)
            return segment

        super().add(make, z_mm, ramp)

    def flush(self) -> None:
        had = len(self.contours)
        super().flush()
        if len(self.contours) > had:
            self.contour_feeds.append(self._feed)
            self.contour_comments.append(self._comments)


class _Snap:
    """One axis's snap: a value within the tolerance of a value met before on this axis is
    that value (the first met of a cluster), so no value moves by more than the tolerance;
    O(1) per value (buckets of the tolerance's width)."""

    def __init__(self, tolerance_mm: float):
        self.tolerance = tolerance_mm
        self.buckets: dict[int, float] = {}

    def __call__(self, value: float) -> float:
        if self.tolerance == 0.0:
            return value
        key = math.floor(value / self.tolerance)
        for k in (key, key - 1, key + 1):
            known = self.buckets.get(k)
            if known is not None and abs(known - value) <= self.tolerance:
                return known
        self.buckets.setdefault(key, value)
        return value


def _centre(program: _Program, centre, end, snap_mm: float) -> tuple[float, float]:
    """An arc's absolute centre: FreeCAD's (from the true start), moved onto the perpendicular
    bisector of the arc's start (where the chain is) and its snapped end, so that the arc
    ends where the next segment starts (FreeCAD's radii differ by ~1e-7 mm at the two ends);
    a full circle keeps it."""
    start = program.position[:2] if program.chain_end is None else program.chain_end
    sx, sy = float(start[0]), float(start[1])
    dx, dy = end[0] - sx, end[1] - sy
    chord = math.hypot(dx, dy)
    if chord <= max(snap_mm, 1e-9):
        return float(centre[0]), float(centre[1])
    ux, uy = -dy / chord, dx / chord
    mx, my = 0.5 * (sx + end[0]), 0.5 * (sy + end[1])
    along = (centre[0] - mx) * ux + (centre[1] - my) * uy
    return mx + along * ux, my + along * uy


def convert_commands(
    operations: Iterable[tuple[str, Iterable[tuple[str, Mapping[str, float]]]]],
    *,
    default_feed_mm_s: float,
    snap_mm: float = SNAP_MM,
    skip_drilling: bool = False,
    source: str = "FreeCAD",
) -> Conversion:
    """Turn FreeCAD Path commands into a Part (see the module doc).

    operations : ``(label, commands)`` per FreeCAD object in posting order (fixture, tool
        controller, operation, ...); ``commands`` are ``(name, parameters)`` pairs, e.g.
        ``("G2", {"X": 1.0, "Y": 2.0, "I": -0.5, "J": 0.0, "K": 0.0, "F": 2.0})``; the tool
        position carries over from one object to the next
    default_feed_mm_s : the feed of moves programmed with F = 0 (or before any F)
    snap_mm : the snap tolerance (mm), ≥ 0
    skip_drilling : skip canned drilling cycles (named in ``skipped``) instead of refusing
    source : names the job in error messages and is the Part's ``source``

    >>> conversion = convert_commands([("Profile", [
    ...     ("G0", {"X": 0.0, "Y": 0.0, "Z": 1.0}), ("G1", {"Z": -0.1, "F": 1.0}),
    ...     ("G1", {"X": 1.0, "F": 2.0}), ("G3", {"X": 1.0, "Y": 1.0, "I": 0.0, "J": 0.5, "K": 0.0}),
    ...     ("G01", {"X": 0.0}), ("G1", {"X": 1e-7, "Y": 1e-7})])], default_feed_mm_s=10.0)
    >>> contour, = conversion.part.contours
    >>> round(contour.length, 12) == round(3 + math.pi / 2, 12), contour.z_mm, conversion.feeds_mm_s
    (True, -0.1, (2.0,))
    >>> contour.end.tolist() == contour.start.tolist() == [0.0, 0.0]  # snapped shut
    True
    """
    if not (math.isfinite(default_feed_mm_s) and default_feed_mm_s > 0.0):
        raise ReaderError(f"default feed must be a finite number > 0 mm/s, got {default_feed_mm_s}", source)
    if not (math.isfinite(snap_mm) and snap_mm >= 0.0):
        raise ReaderError(f"snap tolerance must be a finite number >= 0 mm, got {snap_mm}", source)
    program = _PathProgram(source, float(default_feed_mm_s))
    program.execute(Block((900, 901, 210, 170), (), {}))  # absolute axes and centres, mm, XY
    true = [0.0, 0.0, 0.0]  # where FreeCAD says the tool is (rs274 starts at the origin)
    snapped = [0.0, 0.0, 0.0]  # what the interpreter was told
    skipped: list[str] = []
    snaps = [_Snap(snap_mm) for _ in range(3)]

    for label, commands in operations:
        where = f"{source}/{label}"
        program.path = where
        for number, (name, parameters) in enumerate(commands, start=1):
            program.line = number
            name = str(name).strip()
            params = {str(k).upper(): float(v) for k, v in dict(parameters).items()}
            if name.startswith("("):
                text = _comment_text(name[1:-1] if name.endswith(")") else name[1:])
                if text:
                    program.pending.append(text)
                continue
            if not name or name.lower() == "message":
                continue
            match = _NAME.match(name.upper())
            if match is None:
                raise ReaderError(f"unknown FreeCAD command {name!r}", where, number)
            letter, value = match.group(1), float(match.group(2))
            tenths = round(value * 10.0)
            described = " ".join([f"{letter}{value:g}"] + [_word(k, v) for k, v in sorted(params.items())])
            if letter == "M":
                program.pending.append(_comment_text(described))  # tool changes, spindle, coolant
                continue
            if tenths in _REFUSED:
                raise ReaderError(f"{_REFUSED[tenths]} is not supported", where, number)
            if tenths in DRILLING_CYCLES:
                what = f"{DRILLING_CYCLES[tenths]} ({described})"
                if not skip_drilling:
                    raise ReaderError(
                        f"{what}: postproc plans XY contours, not canned cycles; remove the drilling "
                        "operation from the job (post it with another post processor) or post with --skip-drilling",
                        where, number,
                    )
                skipped.append(f"{where}:{number}: skipped {what}")
                program.pending.append(_comment_text(f"skipped: {what}"))
                # the tool ends above the hole, at the retract plane (G99) or higher (G98)
                for axis, key in enumerate("XY"):
                    if key in params:
                        true[axis] = snapped[axis] = params[key]
                if "R" in params:
                    true[2] = snapped[2] = max(true[2], params["R"])
                program.position[:] = snapped
                program.flush()
                continue
            if "F" in params and tenths != 0:
                program.feed_mm_s = params["F"] if params["F"] > 0.0 else program.default_feed_mm_s
            if tenths not in _MOTION:
                words = {k: v for k, v in params.items() if k != "F"}
                program.execute(Block((tenths,), (), words))
                continue
            words: dict[str, float] = {}
            target = list(true)
            for axis, key in enumerate("XYZ"):
                if key in params:
                    target[axis] = params[key]
                    words[key] = snaps[axis](params[key])
            anchor = program.segments[0].start if program.segments else None
            if anchor is not None and ("X" in words or "Y" in words):
                x, y = words.get("X", snapped[0]), words.get("Y", snapped[1])
                if math.hypot(x - anchor[0], y - anchor[1]) <= snap_mm:
                    words["X"], words["Y"] = float(anchor[0]), float(anchor[1])
            if tenths in (20, 30) and program.plane != 170:  # FreeCAD's I J K are converted in XY only
                raise ReaderError(f"G{value:g} arc in the {_PLANES[program.plane]} is not supported", where, number)
            if tenths in (20, 30):
                if "I" in params or "J" in params:
                    centre = np.array([true[0] + params.get("I", 0.0), true[1] + params.get("J", 0.0)])
                    # LinuxCNC's radius check on FreeCAD's own numbers, before any snapping
                    program._check_radii(f"G{value:g}", np.array(true[:2]), np.array(target[:2]), centre,
                                         "mm", 1.0, ARC_RADIUS_SHORT_TOLERANCE["mm"])
                    words["I"], words["J"] = _centre(
                        program, (true[0] + params.get("I", 0.0), true[1] + params.get("J", 0.0)),
                        (words.get("X", snapped[0]), words.get("Y", snapped[1])), snap_mm,
                    )
                for key in ("R", "P"):
                    if key in params:
                        words[key] = params[key]
            extra = sorted(set(params) - set("XYZIJKRPF"))
            if extra:
                raise ReaderError(f"{letter}{value:g} with {', '.join(extra)} words is not supported "
                                  "(only X Y Z I J K R P F)", where, number)
            program.execute(Block((tenths,), (), words))
            true = target
            snapped = [float(v) for v in program.position]
    program.flush()
    return Conversion(
        part=Part(tuple(program.contours), source),
        feeds_mm_s=tuple(program.contour_feeds),
        comments=tuple(program.contour_comments),
        trailing_comments=tuple(program.pending),
        skipped=tuple(skipped),
        ramps=program.ramps,
    )
