"""Read the XY feed path of an RS274NGC program (as CAM posts emit it) into a ``Part``.

Supported (LinuxCNC semantics): G0 G1 G2 G3 with X Y Z, arcs by I J (G91.1 incremental
centre, the default, or G90.1 absolute) or by signed R (negative: more than half a turn), P turns
on arcs, modal motion on axis-only lines, G17, G20/G21 (inches become mm), G90/G91, F, S, T, N,
``( )`` and ``;`` comments, any case, spaces inside words, a leading ``/`` (executed, as rs274
with block delete off), ``%`` delimiters, M2/M30 ending the program. Codes that do not change
the XY path are accepted and ignored (G4 G40 G43 G49 G54–G59.3 G61 G61.1 G64 G80 G92.1
G92.2 G93 G94 G95 G96 G97 G98 G99 G8, H words, M0–M9 M19 M48–M53 M60–M68 M100–M199).

Everything else stops with a ``ReaderError`` ``file:line: message``: O-words, parameters and
expressions, cutter compensation, splines (G5.x), canned cycles, probing, threading, other
planes (G18/G19), offsets (G10, G52, G53, G92, G28/G30), A/B/C/U/V/W axes, malformed words,
arc radius mismatches and impossible R arcs (LinuxCNC's rules), non-finite or huge numbers.

Contours: consecutive feed moves at one Z. A rapid or any Z change ends the contour. A feed
move that changes XY and Z together (ramp, helix) becomes a contour of its own: its XY
projection at ``z_mm`` = the Z where it ends; one warning per file counts them. Every contour's
``z_mm`` is therefore the Z at the end of each of its moves. Zero-length feed moves are dropped.
"""

from __future__ import annotations

import math
import os
import warnings
from pathlib import Path

import numpy as np

from ..errors import GeometryError, ReaderError
from ..geometry import Arc, Contour, Line, Part
from ..vocabulary import MAX_COORDINATE_MM
from ._gcode_fit import fit_line_runs
from ._gcode_lexer import Block, LexError, lex_line
from ._inputs import remember_input

__all__ = ["read_gcode"]

MM_PER_INCH = 25.4
#: XY moves shorter than this are dropped; Z changes smaller than this are no change (mm).
ZERO_LENGTH_MM = 1e-9

# Arc checks, LinuxCNC rs274ngc (interp_convert.cc arc_data_ijk / arc_data_r, interp_internal.hh):
# an I/J arc fails if |r_end - r_start| > 100 * abs_tol, or if it exceeds abs_tol and also
# 0.1 % of the larger radius. abs_tol as given in the issue (0.0002 in / 0.002 mm); LinuxCNC 2.9
# defaults to 2 * 0.001 * sqrt(2) in / 2 * 0.01 * sqrt(2) mm (INI-configurable), so what this
# reader accepts, rs274 accepts too.
ARC_RADIUS_ABS_TOLERANCE = {"in": 0.0002, "mm": 0.002}  # in program units
ARC_RADIUS_REL_TOLERANCE = 0.001
# R arcs: the radius may fall short of half the chord by this much (RADIUS_TOLERANCE_INCH/_MM);
# within it the arc is a half circle. Centres closer than this to the start are a zero radius.
ARC_RADIUS_SHORT_TOLERANCE = {"in": 0.00005, "mm": 0.00005 * MM_PER_INCH}  # in program units
#: R arcs whose half chord is within this fraction of |R| are half circles (rs274ngc TINY).
_HALF_CIRCLE_RELATIVE = 1e-12
#: P on G2/G3 must be an integer to within this.
_P_INTEGER_TOLERANCE = 1e-9

# G codes in tenths (G90.1 -> 901), by modal group, as LinuxCNC groups them.
_MOTION = {0, 10, 20, 30, 800}
_GROUPS = {
    "motion": _MOTION | {50, 51, 52, 53, 330, 331, 382, 383, 384, 385, 730, 760, 810, 820, 830, 840, 850, 860, 870, 880, 890},
    "plane": {170, 180, 190, 171, 181, 191},
    "distance": {900, 910},
    "arc distance": {901, 911},
    "units": {200, 210},
    "cutter compensation": {400, 410, 411, 420, 421},
    "tool length": {430, 431, 432, 490},
    "coordinate system": {540, 550, 560, 570, 580, 590, 591, 592, 593},
    "path control": {610, 611, 640},
    "feed mode": {930, 940, 950},
    "spindle mode": {960, 970},
    "cycle return": {980, 990},
    "lathe mode": {70, 80},
    "non-modal": {40, 100, 280, 281, 300, 301, 520, 530, 920, 921, 922, 923},
}
_GROUP_OF = {code: group for group, codes in _GROUPS.items() for code in codes}
_UNSUPPORTED_G = {
    50: "G5 cubic splines", 51: "G5.1 quadratic splines", 52: "G5.2 NURBS blocks", 53: "G5.3 NURBS blocks",
    70: "G7 lathe diameter mode", 100: "G10 offset setting", 171: "G17.1 plane", 180: "G18 (XZ plane)",
    181: "G18.1 plane", 190: "G19 (YZ plane)", 191: "G19.1 plane", 280: "G28 (go home)",
    281: "G28.1 (store home)", 300: "G30 (go home)", 301: "G30.1 (store home)", 330: "G33 threading",
    331: "G33.1 rigid tapping", 382: "G38.2 probing", 383: "G38.3 probing", 384: "G38.4 probing",
    385: "G38.5 probing", 410: "G41 cutter compensation", 411: "G41.1 cutter compensation",
    420: "G42 cutter compensation", 421: "G42.1 cutter compensation", 431: "G43.1 dynamic tool length offset",
    432: "G43.2 tool length offset",
    520: "G52 local offsets", 530: "G53 machine coordinates", 730: "G73 canned cycle",
    760: "G76 threading cycle", 810: "G81 canned cycle", 820: "G82 canned cycle", 830: "G83 canned cycle",
    840: "G84 canned cycle", 850: "G85 canned cycle", 860: "G86 canned cycle", 870: "G87 canned cycle",
    880: "G88 canned cycle", 890: "G89 canned cycle", 920: "G92 coordinate offsets",
    923: "G92.3 coordinate offsets",
}
_IGNORED_M = set(range(0, 10)) | {19, 30, 48, 49, 50, 51, 52, 53, 60, 61, 62, 63, 64, 65, 66, 67, 68} | set(range(100, 200))
_UNSUPPORTED_M = {70: "M70 (save modal state)", 71: "M71 (invalidate modal state)",
                  72: "M72 (restore modal state)", 73: "M73 (save and autorestore modal state)"}
_END_M = {2, 30}
_P_USERS_M = {62, 63, 64, 65, 66, 67, 68} | set(range(100, 200))
_UNSUPPORTED_WORDS = {
    "A": "A axis", "B": "B axis", "C": "C axis", "U": "U axis", "V": "V axis", "W": "W axis",
    "D": "D word (cutter compensation)", "E": "E word", "L": "L word (G10 / canned cycles)",
}


def _g_name(tenths: int) -> str:
    return f"G{tenths // 10}" + (f".{tenths % 10}" if tenths % 10 else "")


class _Program:
    """Interpreter state while reading one file (positions in mm)."""

    def __init__(self, path: str, fit_tolerance_mm: float | None, corner_angle_deg: float):
        self.path = path
        self.fit_tolerance_mm = fit_tolerance_mm
        self.corner_angle_deg = corner_angle_deg
        self.units = "mm"
        self.absolute = True
        self.arc_centre_absolute = False
        self.motion: int | None = None
        self.position = np.zeros(3)  # programmed X Y Z, mm (rs274 starts at the origin)
        self.contours: list[Contour] = []
        self.segments: list = []  # current contour
        self.contour_z = 0.0
        self.chain_end: np.ndarray | None = None  # where the last segment really ends
        self.ramps = 0
        self.line = 0

    # -- errors ------------------------------------------------------------------
    def error(self, message: str) -> ReaderError:
        return ReaderError(message, self.path, self.line)

    # -- contours ----------------------------------------------------------------
    def flush(self) -> None:
        if self.segments:
            segments = self.segments
            if self.fit_tolerance_mm is not None:
                segments = fit_line_runs(segments, self.fit_tolerance_mm, self.corner_angle_deg)
            self.contours.append(Contour(tuple(segments), self.contour_z))
        self.segments = []
        self.chain_end = None

    def add(self, make_segment, z_mm: float, ramp: bool) -> None:
        """Append the segment ``make_segment(start)`` (start: where the chain really is)."""
        if ramp or not math.isclose(z_mm, self.contour_z, rel_tol=0.0, abs_tol=ZERO_LENGTH_MM):
            self.flush()
        start = self.position[:2] if self.chain_end is None else self.chain_end
        try:
            segment = make_segment(start.copy())
        except GeometryError as exc:
            raise self.error(str(exc)) from None
        self.contour_z = z_mm
        self.segments.append(segment)
        self.chain_end = segment.end
        if ramp:
            self.ramps += 1
            self.flush()

    # -- blocks ------------------------------------------------------------------
    def execute(self, block: Block) -> bool:
        """Run one block; returns False at the end of the program (M2, M30)."""
        words = block.words
        for letter, what in _UNSUPPORTED_WORDS.items():
            if letter in words:
                raise self.error(f"{what} is not supported (only X Y Z axes)" if letter in "ABCUVW"
                                 else f"{what} is not supported")
        seen: dict[str, int] = {}
        for code in block.g_codes:
            group = _GROUP_OF.get(code)
            if group is None:
                raise self.error(f"unknown G code {_g_name(code)}")
            if code in _UNSUPPORTED_G:
                raise self.error(f"{_UNSUPPORTED_G[code]} is not supported")
            if group in seen and group != "non-modal":
                raise self.error(f"two G codes from the {group} group on one line: "
                                 f"{_g_name(seen[group])} and {_g_name(code)}")
            seen[group] = code
        ending = False
        for code in block.m_codes:
            if code % 10:
                raise self.error(f"malformed M code M{code / 10:g} (expected an integer)")
            number = code // 10
            if number in _UNSUPPORTED_M:
                raise self.error(f"{_UNSUPPORTED_M[number]} is not supported")
            if number not in _IGNORED_M:
                raise self.error(f"unknown M code M{number}")
            ending = ending or number in _END_M
        codes = set(block.g_codes)
        if 210 in codes:
            self.units = "mm"
        if 200 in codes:
            self.units = "in"
        if 900 in codes:
            self.absolute = True
        if 910 in codes:
            self.absolute = False
        if 901 in codes:
            self.arc_centre_absolute = True
        if 911 in codes:
            self.arc_centre_absolute = False
        if 40 in codes and "P" not in words:
            raise self.error("G4 dwell needs a P word (seconds)")
        motion_codes = codes & _MOTION
        if motion_codes:
            code = motion_codes.pop()
            self.motion = None if code == 800 else code
        has_axes = any(a in words for a in "XYZ")
        arc_words = [a for a in "IJKR" if a in words]
        arc = self.motion in (20, 30) and (has_axes or bool(codes & {20, 30}))
        if "P" in words and not (arc or 40 in codes or 640 in codes or set(block.m_codes) & {m * 10 for m in _P_USERS_M}):
            raise self.error("P word with no G2 G3 G4 G64 or M code to use it")
        if "Q" in words and not (640 in codes or set(block.m_codes) & {m * 10 for m in _P_USERS_M}):
            raise self.error("Q word with no G64 or M code to use it")
        if arc_words and not arc:
            raise self.error(f"{arc_words[0]} word with no G2 or G3 to use it")
        if has_axes:
            if 800 in codes:
                raise self.error("axis words with G80 (motion cancelled)")
            if self.motion is None:
                raise self.error("axis words without a motion mode (G0 G1 G2 G3) to use them")
            self.move(words)
        elif arc:
            self.move(words)  # G2/G3 with only I J: a full circle back to the start
        return not ending

    def _target(self, words: dict[str, float]) -> np.ndarray:
        scale = MM_PER_INCH if self.units == "in" else 1.0
        target = self.position.copy()
        for axis, letter in enumerate("XYZ"):
            if letter in words:
                value = words[letter] * scale
                target[axis] = value if self.absolute else target[axis] + value
                if not abs(target[axis]) <= MAX_COORDINATE_MM:
                    raise self.error(f"{letter} coordinate {target[axis]:.10g} mm is out of range "
                                     f"(|value| ≤ {MAX_COORDINATE_MM:g} mm)")
        return target

    def move(self, words: dict[str, float]) -> None:
        target = self._target(words)
        start = self.position
        dxy = float(np.hypot(*(target[:2] - start[:2])))
        ramp = abs(target[2] - start[2]) > ZERO_LENGTH_MM
        if self.motion == 0:
            self.flush()
        elif self.motion == 10:
            if dxy > ZERO_LENGTH_MM:
                end = target[:2].copy()
                self.add(lambda s: Line(s, end), target[2], ramp)
            elif ramp:
                self.flush()
        else:
            self.arc(words, target, ramp)
        self.position = target

    def arc(self, words: dict[str, float], target: np.ndarray, ramp: bool) -> None:
        clockwise = self.motion == 20
        name = "G2" if clockwise else "G3"
        unit = self.units
        scale = MM_PER_INCH if unit == "in" else 1.0
        start, end = self.position[:2], target[:2]
        if "K" in words:
            raise self.error(f"K word given for {name} arc in the XY plane (G17)")
        turns = 1
        if "P" in words:
            p = words["P"]
            if abs(p - round(p)) > _P_INTEGER_TOLERANCE:
                raise self.error(f"{name} P (turns) must be an integer, got {p:g}")
            if round(p) < 1:
                raise self.error(f"{name} P (turns) must be 1 or greater, got {p:g}")
            turns = int(round(p))
        short_tol_mm = ARC_RADIUS_SHORT_TOLERANCE[unit] * scale
        if "R" in words:
            if "I" in words or "J" in words:
                raise self.error(f"{name} mixes R and I/J arc formats")
            center = self._center_from_radius(name, start, end, words["R"] * scale, clockwise, short_tol_mm)
        elif "I" in words or "J" in words:
            if self.arc_centre_absolute:
                for letter in "IJ":
                    if letter not in words:
                        raise self.error(f"{letter} word missing in {name} arc with absolute centre (G90.1)")
                center = np.array([words["I"], words["J"]]) * scale
            else:
                center = start + np.array([words.get("I", 0.0), words.get("J", 0.0)]) * scale
            if not np.all(np.abs(center) <= MAX_COORDINATE_MM):
                raise self.error(f"{name} arc centre out of range")
            self._check_radii(name, start, end, center, unit, scale, short_tol_mm)
        else:
            raise self.error(f"{name} arc needs I/J (centre) or R (radius) words")
        self.add(lambda s: Arc.from_points(s, end, center, clockwise, turns - 1), target[2], ramp)

    def _check_radii(self, name, start, end, center, unit, scale, short_tol_mm) -> None:
        r_start = float(np.hypot(*(start - center)))
        r_end = float(np.hypot(*(end - center)))
        if r_start < short_tol_mm or r_end < short_tol_mm:
            raise self.error(f"{name} arc has zero radius (start {r_start / scale:.6g}, "
                             f"end {r_end / scale:.6g} {unit})")
        abs_err = abs(r_end - r_start) / scale
        rel_err = abs_err * scale / max(r_start, r_end)
        abs_tol = ARC_RADIUS_ABS_TOLERANCE[unit]
        if abs_err > 100.0 * abs_tol or (rel_err > ARC_RADIUS_REL_TOLERANCE and abs_err > abs_tol):
            raise self.error(
                f"{name} arc radius differs at end by {abs_err:.6g} {unit} "
                f"(start {r_start / scale:.6g}, end {r_end / scale:.6g}; allowed {abs_tol:g} {unit} "
                f"or {ARC_RADIUS_REL_TOLERANCE:.1%})"
            )

    def _center_from_radius(self, name, start, end, radius_mm, clockwise, short_tol_mm) -> np.ndarray:
        """Centre of an R arc (rs274ngc arc_data_r): negative R takes the longer way round."""
        chord = end - start
        half = 0.5 * float(np.hypot(*chord))
        scale = MM_PER_INCH if self.units == "in" else 1.0
        if half <= ZERO_LENGTH_MM:
            raise self.error(f"{name} R arc ends where it starts (a full circle needs I/J)")
        radius = abs(radius_mm)
        if half - radius > short_tol_mm:
            raise self.error(f"{name} arc radius R{radius_mm / scale:g} is too small to reach the end point "
                             f"(half the chord is {half / scale:.6g} {self.units})")
        if half / radius > 1.0 - _HALF_CIRCLE_RELATIVE:
            half = radius
        # Centre on the chord's perpendicular bisector, to the right of the chord for G2 with
        # R > 0 (and G3 with R < 0), to the left otherwise.
        right = clockwise == (radius_mm > 0)
        theta = math.atan2(chord[1], chord[0]) + (-0.5 * math.pi if right else 0.5 * math.pi)
        offset = math.sqrt(max(radius * radius - half * half, 0.0))
        mid = 0.5 * (start + end)
        return mid + offset * np.array([math.cos(theta), math.sin(theta)])


def _read_text(path: Path) -> str:
    remember_input(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise ReaderError(f"G-code file not found: {path}", str(path)) from None
    except IsADirectoryError:
        raise ReaderError(f"is a directory, not a G-code file: {path}", str(path)) from None
    except OSError as exc:
        raise ReaderError(f"cannot read G-code file {path}: {exc.strerror or exc}", str(path)) from None
    return data.decode("utf-8", errors="replace")


def read_gcode(path: str | os.PathLike, *, fit_tolerance_mm: float | None = None,
               corner_angle_deg: float = 30.0) -> Part:
    """Read the XY feed path of an RS274NGC program.

    Parameters
    ----------
    path : the program (``.ngc``); a missing or unreadable file is a ``ReaderError``
    fit_tolerance_mm : None (default) keeps every G1 as a ``Line``; a positive value fits runs of
        at least four G1 moves that turn by at most ``corner_angle_deg`` at each joint with cubic
        ``Spline`` s whose Hausdorff distance to the original polyline is verified ≤ this value
    corner_angle_deg : joints of G1 moves turning by more than this stay sharp corners

    Returns
    -------
    Part with one ``Contour`` per run of feed moves at one Z, in program order, in mm;
    ``source`` is ``str(path)``.

    Raises
    ------
    ReaderError
        ``file:line: message`` for anything not supported or malformed (see the module doc).

    >>> import tempfile, pathlib
    >>> program = pathlib.Path(tempfile.mkdtemp()) / "square.ngc"
    >>> _ = program.write_text("G21 G90 G0 X0 Y0 Z1\\nG1 Z-0.1 F60\\nX1\\nY1\\nX0\\nY0\\nG0 Z1\\nM2\\n")
    >>> part = read_gcode(program)
    >>> len(part.contours), round(part.length, 12), part.contours[0].z_mm, part.contours[0].closed
    (1, 4.0, -0.1, True)
    """
    text_path = str(path)
    if fit_tolerance_mm is not None:
        fit_tolerance_mm = float(fit_tolerance_mm)
        if not (math.isfinite(fit_tolerance_mm) and fit_tolerance_mm > 0.0):
            raise ReaderError(f"fit_tolerance_mm must be None or finite and > 0, got {fit_tolerance_mm}", text_path)
    corner_angle_deg = float(corner_angle_deg)
    if not (0.0 < corner_angle_deg <= 180.0):
        raise ReaderError(f"corner_angle_deg must be in (0, 180], got {corner_angle_deg}", text_path)
    text = _read_text(Path(path))
    program = _Program(text_path, fit_tolerance_mm, corner_angle_deg)
    percent_seen = False
    for number, raw in enumerate(text.splitlines(), start=1):
        program.line = number
        if raw.strip() == "%":
            if percent_seen:
                break  # the closing % ends the program
            percent_seen = True
            continue
        try:
            block = lex_line(raw)
        except LexError as exc:
            raise program.error(str(exc)) from None
        if block.empty:
            continue
        if not program.execute(block):
            break
    program.flush()
    if not program.contours:
        warnings.warn(f"{text_path}: no feed moves in the XY plane (no contours)", stacklevel=2)
    if program.ramps:
        warnings.warn(
            f"{text_path}: {program.ramps} feed moves change Z together with XY (ramps/helices); "
            "each became a contour of its own (its XY projection at its end Z)",
            stacklevel=2,
        )
    return Part(tuple(program.contours), text_path)
