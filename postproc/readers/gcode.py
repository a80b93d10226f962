"""Read the XY feed path of an RS274NGC program (as CAM posts emit it) into a ``Part``.

Supported (LinuxCNC semantics): G0 G1 G2 G3 with X Y Z, arcs by I J (G91.1 incremental
centre, the default, or G90.1 absolute) or by signed R (negative: more than half a turn), P turns
on arcs, modal motion on axis-only lines, G17, G20/G21 (inches become mm), G90/G91, F, S, T, N,
``( )`` and ``;`` comments, any case, spaces inside words, a leading ``/`` (executed, as rs274
with block delete off), ``%`` delimiters, M2/M30 ending the program, an O word alone on its
line (a Fanuc program number ``O0001`` or a label: passed over, as LinuxCNC does). Codes that do not change
the XY path are accepted and ignored (G4 G40 G43 G49 G54–G59.3 G61 G61.1 G64 G80 G92.1
G92.2 G93 G94 G95 G96 G97 G98 G99 G8, H words, M0–M9 M19 M48–M53 M60–M68 M100–M199).

The CAM dialect: G28 / G30 (a rapid through the intermediate point of its axis words to the
stored reference point, zero unless G28.1 / G30.1 stored one: it ends the contour), G53 with
G0 / G1 (machine coordinates, equal to program coordinates with zero offsets), G18 / G19
arcs (Fusion's lead-ins, lathe-style profiles: cut as their XY projection, straight lines
along X or Y split where the arc turns back, each a contour of its own, one warning per file;
an arc that also moves Y or X, a helix, cut as its exact XY projection, a ``HelixProjection``
contour of its own, one warning per file; a canned cycle in those planes is refused), K on G17 arcs (ignored, one warning per file), canned drilling
cycles G73 G81–G89 in G90 (skipped, one warning per file; their holes are
``Part.drill_points_mm``). Fanuc's and Haas's posts: axis words right after the G80 that
ends a cycle move in the G0 … G3 mode set before it (their cycles are a modal group of their
own; LinuxCNC refuses such lines), and M29 (rigid tapping) is ignored, one warning each. F < 0 is refused, and so is a feed move with no
feed rate (F0 or none yet; in G93 an F on every feed line), as LinuxCNC refuses them.

Everything else stops with a ``ReaderError`` ``file:line: message`` naming the feature:
O-words, parameters and expressions, cutter compensation, splines (G5.x), G76 threading,
probing, offsets (G10, G52, G92), canned cycles
in G91, A/B/C/U/V/W axes, malformed words, arc radius mismatches and impossible R arcs (LinuxCNC's rules), non-finite or
huge numbers. A program without a feed move in XY is ``file: no contours to cut (…)``.

Arcs move as LinuxCNC moves them: an arc whose end radius differs from its start radius
(within LinuxCNC's tolerance) is a ``SpiralArc`` whose radius varies linearly with the angle,
so it ends exactly on its programmed end point.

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
from ..geometry import Arc, Contour, HelixProjection, Line, Part, SpiralArc, Spline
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
    52: "G5.2 NURBS blocks", 53: "G5.3 NURBS blocks",
    70: "G7 lathe diameter mode", 100: "G10 offset setting", 171: "G17.1 plane",
    181: "G18.1 plane", 191: "G19.1 plane", 330: "G33 threading",
    331: "G33.1 rigid tapping", 382: "G38.2 probing", 383: "G38.3 probing", 384: "G38.4 probing",
    385: "G38.5 probing", 410: "G41 cutter compensation", 411: "G41.1 cutter compensation",
    420: "G42 cutter compensation", 421: "G42.1 cutter compensation", 431: "G43.1 dynamic tool length offset",
    432: "G43.2 tool length offset",
    520: "G52 local offsets", 760: "G76 threading cycle", 920: "G92 coordinate offsets",
    923: "G92.3 coordinate offsets",
}
#: Canned drilling cycles: skipped (postproc plans contours, not holes), their holes kept as
#: ``Part.drill_points_mm``.
_CYCLES = {730, 810, 820, 830, 840, 850, 860, 870, 880, 890}
#: G5 (cubic) and G5.1 (quadratic) splines: one Bézier piece per block, its degree.
_SPLINES = {50: 3, 51: 2}
_PLANES = {170: "XY plane (G17)", 180: "XZ plane (G18)", 190: "YZ plane (G19)"}
#: The arc planes' axes as LinuxCNC orders them (interp_convert.cc convert_arc): (first,
#: second, third) indices into X Y Z; G18 is (Z, X) with Y the helix axis, G19 (Y, Z) with X.
_PLANE_AXES = {180: (2, 0, 1), 190: (1, 2, 0)}
#: The centre offset words of the first and second plane coordinates.
_PLANE_OFFSETS = {180: ("K", "I"), 190: ("J", "K")}
#: G28 / G30: a rapid through an optional intermediate point to the stored reference point
#: (parameters 5161–5163 / 5181–5183, zero with a fresh parameter file, as rs274 runs).
_HOME = {280: "G28", 300: "G30"}
_HOME_STORE = {281: 280, 301: 300}
#: M29: Fanuc's and Haas's rigid tapping mode, which their posts write before a G84 (no
#: motion; LinuxCNC has no M29 and refuses it): ignored, one warning per file.
_RIGID_TAP_M = 29
_IGNORED_M = set(range(0, 10)) | {19, _RIGID_TAP_M, 30, 48, 49, 50, 51, 52, 53, 60, 61, 62, 63, 64, 65, 66, 67, 68} | set(range(100, 200))
_UNSUPPORTED_M = {70: "M70 (save modal state)", 71: "M71 (invalidate modal state)",
                  72: "M72 (restore modal state)", 73: "M73 (save and autorestore modal state)"}
_END_M = {2, 30}
_P_USERS_M = {62, 63, 64, 65, 66, 67, 68} | set(range(100, 200))
_UNSUPPORTED_WORDS = {
    "A": "A axis", "B": "B axis", "C": "C axis", "U": "U axis", "V": "V axis", "W": "W axis",
    "D": "D word (cutter compensation)", "E": "E word",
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
        # the last G0 G1 G2 G3 G5 G5.1: the mode Fanuc and Haas controls move in after a G80
        # ends a canned cycle (their cycles are a modal group of their own)
        self.feed_motion: int | None = None
        self.resume_motion: int | None = None  # that mode, once G80 ended a cycle
        self.resumed_lines: list[int] = []  # axis-only lines moved in it
        self.rigid_tap_lines: list[int] = []  # lines of M29 (Fanuc's rigid tapping mode)
        self.position = np.zeros(3)  # programmed X Y Z, mm (rs274 starts at the origin)
        self.contours: list[Contour] = []
        self.segments: list = []  # current contour
        self.contour_z = 0.0
        self.chain_end: np.ndarray | None = None  # where the last segment really ends
        self.ramps = 0
        self.line = 0
        self.plane = 170
        self.feed = 0.0  # programmed F, program units per minute (0: none yet)
        self.inverse_time = False  # G93
        self.retract_to_r = False  # G99 (G98, the default: back to the initial level)
        self.cycle_initial_z: float | None = None  # Z when the current series of cycles began
        self.cycle_r = 0.0
        self.cycle_z = 0.0
        self.drill_points: list[tuple[float, float, float]] = []
        self.cycle_lines: list[int] = []  # lines of skipped canned cycles
        self.k_lines: list[int] = []  # lines of G17 arcs whose K word was ignored
        self.dwell_s_lines: list[int] = []  # lines of G4 S… (Marlin's dwell in seconds)
        self.plane_arc_lines: list[int] = []  # lines of G18 / G19 arcs (cut as their XY projection)
        self.plane_helix_lines: list[int] = []  # lines of G18 / G19 arcs that also move Y / X
        self.reference = {280: np.zeros(3), 300: np.zeros(3)}
        self.spline_ij = np.zeros(2)  # a G5's first control point offset when it gives no I J (mm)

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
            if number == _RIGID_TAP_M:
                self.rigid_tap_lines.append(self.line)
        codes = set(block.g_codes)
        if "F" in words:
            if words["F"] < 0.0:
                raise self.error(f"negative F word F{words['F']:g} (a feed rate must be ≥ 0, as LinuxCNC requires)")
            self.feed = words["F"]
        if 930 in codes:
            self.inverse_time = True
        if 940 in codes or 950 in codes:
            self.inverse_time = False
        if 980 in codes:
            self.retract_to_r = False
        if 990 in codes:
            self.retract_to_r = True
        for plane in (170, 180, 190):
            if plane in codes:
                self.plane = plane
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
            if "S" not in words:
                raise self.error("G4 dwell needs a P word (seconds)")
            # Marlin's, RepRapFirmware's and Smoothieware's dwell in seconds (their posts
            # write it): a pause, no motion; LinuxCNC would take S for the spindle speed
            self.dwell_s_lines.append(self.line)
        previous_motion = self.motion
        motion_codes = codes & (_MOTION | _CYCLES | set(_SPLINES))
        moving_codes = motion_codes - {800}
        if motion_codes:
            code = next(iter(motion_codes))
            if code != 800:
                self.resume_motion = None
            elif previous_motion in _CYCLES:
                self.resume_motion = self.feed_motion
            self.motion = None if code == 800 else code
            if code not in _CYCLES and code != 800:
                self.feed_motion = code
        if self.motion not in _CYCLES:
            self.cycle_initial_z = None
        has_axes = any(a in words for a in "XYZ")
        home = codes & set(_HOME)
        if home and moving_codes and has_axes:
            raise self.error(f"{_HOME[min(home)]} and a motion code on one line both use the axis words")
        cycle = self.motion in _CYCLES and not home and (has_axes or bool(codes & _CYCLES))
        arc_words = [a for a in "IJKR" if a in words]
        arc = self.motion in (20, 30) and not home and (has_axes or bool(codes & {20, 30}))
        spline = self.motion in _SPLINES and not home and (has_axes or bool(codes & set(_SPLINES)))
        m_uses_pq = set(block.m_codes) & {m * 10 for m in _P_USERS_M}
        cubic = spline and self.motion == 50
        if "P" in words and not (arc or cycle or cubic or 40 in codes or 640 in codes or m_uses_pq):
            raise self.error("P word with no G2 G3 G4 G5 G64, canned cycle or M code to use it")
        if "Q" in words and not (640 in codes or cycle or cubic or m_uses_pq):
            raise self.error("Q word with no G5 G64, canned cycle or M code to use it")
        if "L" in words and not cycle:
            raise self.error("L word with no canned cycle to use it (G10 is not supported)")
        if "R" in words and cycle:
            arc_words.remove("R")
        if spline:
            arc_words = [a for a in arc_words if a not in "IJ"]
        if arc_words and not arc:
            raise self.error(f"{arc_words[0]} word with no G2 or G3 to use it")
        for code in _HOME_STORE:
            if code in codes:
                self.reference[_HOME_STORE[code]] = self.position.copy()
        if home:
            self.go_home(min(home), words)
        elif cycle:
            self.canned_cycle(words, previous_motion)
        elif spline:
            self.spline(words)
        elif has_axes:
            if 800 in codes:
                raise self.error("axis words with G80 (motion cancelled)")
            if self.motion is None and self.resume_motion is not None:
                self.motion, self.resume_motion = self.resume_motion, None
                self.resumed_lines.append(self.line)
            if self.motion is None:
                raise self.error("axis words without a motion mode (G0 G1 G2 G3) to use them")
            if 530 in codes and self.motion not in (0, 10):
                raise self.error(f"G53 (machine coordinates) with {_g_name(self.motion)}: only G0 and G1 move in G53")
            self.move(words, machine=530 in codes)
        elif arc:
            self.move(words)  # G2/G3 with only I J: a full circle back to the start
        return not ending

    def _check_feed(self, words: dict[str, float], what: str) -> None:
        """LinuxCNC's feed checks: G93 needs F on every feed line, G94/G95 a non-zero F."""
        if self.inverse_time:
            if not words.get("F", 0.0) > 0.0:
                raise self.error(f"{what} in inverse time mode (G93) needs a positive F word on its line")
        elif not self.feed > 0.0:
            raise self.error(f"{what} with zero feed rate (no F word yet, or F0)")

    def spline(self, words: dict[str, float]) -> None:
        """A G5 (cubic) or G5.1 (quadratic) block, as LinuxCNC's interpreter reads it
        (interp_convert.cc convert_spline): one Bézier piece from the current point to the
        block's X Y, its control points start + (I, J) and, for G5, end + (P, Q); a G5
        without I J starts in the direction the previous G5 ended (its first control point
        the start minus that block's P Q, the start itself before any G5). The curve the
        block describes, exactly: a B-spline of one piece (``Spline``)."""
        name = _g_name(self.motion)
        if not any(a in words for a in "XY"):
            raise self.error(f"{name} spline needs an X or Y word (its end point)")
        if self.plane != 170:
            raise self.error(f"{name} spline in the {_PLANES[self.plane]}: splines must be in the XY plane (G17)")
        target = self._target(words)
        if abs(target[2] - self.position[2]) > ZERO_LENGTH_MM:
            raise self.error(f"{name} spline that moves Z (splines may not move Z, as LinuxCNC refuses)")
        scale = MM_PER_INCH if self.units == "in" else 1.0
        given = [a for a in "IJ" if a in words]
        if self.motion == 51 and len(given) < 2:
            raise self.error("G5.1 needs both I and J (the control point's offset from the start)")
        if len(given) == 1:
            raise self.error(f"{name} needs both I and J, or neither")
        if self.motion == 50 and not ("P" in words and "Q" in words):
            raise self.error("G5 needs both P and Q (the second control point's offset from the end)")
        self._check_feed(words, name)
        start, end = self.position[:2], target[:2]
        first = start + (np.array([words["I"], words["J"]]) * scale if given else self.spline_ij)
        inner = [first] if self.motion == 51 else [first, end + np.array([words["P"], words["Q"]]) * scale]
        if self.motion == 50:
            self.spline_ij = -np.array([words["P"], words["Q"]]) * scale
        if not np.all(np.abs(inner) <= MAX_COORDINATE_MM):
            raise self.error(f"{name} control point out of range")
        if float(np.max(np.abs(np.array([start, *inner]) - end))) > ZERO_LENGTH_MM:
            self.add(lambda s: _bezier([s, *inner, end]), target[2], False)
        self.position = target

    def go_home(self, code: int, words: dict[str, float]) -> None:
        """G28 / G30: a rapid to the intermediate point (the axis words), then to the stored
        reference point in the given axes, or in all axes without axis words."""
        self.flush()
        target = self._target(words)
        reference = self.reference[code]
        given = [axis for axis, letter in enumerate("XYZ") if letter in words] or [0, 1, 2]
        for axis in given:
            target[axis] = reference[axis]
        self.position = target

    def canned_cycle(self, words: dict[str, float], previous_motion: int | None) -> None:
        """A drilling cycle (G73, G81–G89) at the block's XY: skipped, its hole recorded."""
        name = _g_name(self.motion)
        if self.plane != 170:
            raise self.error(f"{name} canned cycle in the {_PLANES[self.plane]} is not supported (only G17)")
        if not self.absolute:
            raise self.error(f"{name} canned cycle in incremental distance mode (G91) is not supported "
                             "(--gcode-interpreter linuxcnc reads it)")
        self._check_feed(words, f"{name} canned cycle")
        scale = MM_PER_INCH if self.units == "in" else 1.0
        same = previous_motion == self.motion
        for letter in "RZ":
            if letter not in words and not same:
                raise self.error(f"{name} canned cycle needs an {letter} word "
                                 + ("(retract plane)" if letter == "R" else "(hole bottom)"))
        if "R" in words:
            self.cycle_r = words["R"] * scale
        if "Z" in words:
            self.cycle_z = words["Z"] * scale
        if "L" in words and not (words["L"] >= 1 and words["L"] == round(words["L"])):
            raise self.error(f"{name} L (repeats) must be a whole number ≥ 1, got {words['L']:g}")
        self.flush()
        if self.cycle_initial_z is None:
            self.cycle_initial_z = float(self.position[2])
        xy = self._target({k: v for k, v in words.items() if k in "XY"})
        self.drill_points.append((float(xy[0]), float(xy[1]), self.cycle_z))
        self.cycle_lines.append(self.line)
        clear = self.cycle_r if self.retract_to_r else max(self.cycle_r, self.cycle_initial_z)
        self.position = np.array([xy[0], xy[1], clear])

    def _target(self, words: dict[str, float], absolute: bool | None = None) -> np.ndarray:
        scale = MM_PER_INCH if self.units == "in" else 1.0
        absolute = self.absolute if absolute is None else absolute
        target = self.position.copy()
        for axis, letter in enumerate("XYZ"):
            if letter in words:
                value = words[letter] * scale
                target[axis] = value if absolute else target[axis] + value
                if not abs(target[axis]) <= MAX_COORDINATE_MM:
                    raise self.error(f"{letter} coordinate {target[axis]:.10g} mm is out of range "
                                     f"(|value| ≤ {MAX_COORDINATE_MM:g} mm)")
        return target

    def move(self, words: dict[str, float], machine: bool = False) -> None:
        """One G0 G1 G2 G3 block; ``machine``: G53, absolute coordinates for this block
        (machine coordinates, equal to program coordinates with zero offsets)."""
        target = self._target(words, absolute=True if machine else None)
        start = self.position
        if self.motion == 10:  # arcs check their words first, then the feed (as LinuxCNC)
            self._check_feed(words, _g_name(self.motion))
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
        start, end = self.position[:2], target[:2]
        if self.plane != 170:
            self.plane_arc(words, target, name, clockwise)
            return
        if "K" in words:
            self.k_lines.append(self.line)
        turns = self._turns(words, name)
        center = self._arc_center(words, name, start, end, clockwise, ("I", "J"), "")
        self._check_feed(words, name)
        self.add(lambda s: _arc_or_spiral(s, end, center, clockwise, turns - 1), target[2], ramp)

    def _arc_center(self, words, name: str, start, end, clockwise: bool, offsets: tuple, where: str) -> np.ndarray:
        """The centre of an arc from ``start`` to ``end`` (mm, the plane's two coordinates): by
        its radius R, or by its centre offsets ``offsets`` (I J in G17, K I in G18, J K in
        G19; absolute with G90.1), its radii checked as LinuxCNC checks them. ``where`` names
        the plane in the message of an arc with neither (empty for G17)."""
        unit = self.units
        scale = MM_PER_INCH if unit == "in" else 1.0
        pair = "/".join(sorted(offsets))
        short_tol_mm = ARC_RADIUS_SHORT_TOLERANCE[unit] * scale
        if "R" in words:
            if any(letter in words for letter in offsets):
                raise self.error(f"{name} mixes R and {pair} arc formats")
            return self._center_from_radius(name, start, end, words["R"] * scale, clockwise, short_tol_mm)
        if not any(letter in words for letter in offsets):
            raise self.error(f"{name} arc{where} needs {pair} (centre) or R (radius) words")
        if self.arc_centre_absolute:
            for letter in offsets:
                if letter not in words:
                    raise self.error(f"{letter} word missing in {name} arc with absolute centre (G90.1)")
            center = np.array([words[offsets[0]], words[offsets[1]]]) * scale
        else:
            center = start + np.array([words.get(offsets[0], 0.0), words.get(offsets[1], 0.0)]) * scale
        if not np.all(np.abs(center) <= MAX_COORDINATE_MM):
            raise self.error(f"{name} arc centre out of range")
        self._check_radii(name, start, end, center, unit, scale, short_tol_mm)
        return center

    def _turns(self, words: dict[str, float], name: str) -> int:
        """The arc's P word (turns, 1 without it)."""
        if "P" not in words:
            return 1
        p = words["P"]
        if abs(p - round(p)) > _P_INTEGER_TOLERANCE:
            raise self.error(f"{name} P (turns) must be an integer, got {p:g}")
        if round(p) < 1:
            raise self.error(f"{name} P (turns) must be 1 or greater, got {p:g}")
        return int(round(p))

    def plane_arc(self, words: dict[str, float], target: np.ndarray, name: str, clockwise: bool) -> None:
        """A G2/G3 arc in the XZ (G18) or YZ (G19) plane, as LinuxCNC moves it (its centre by
        I/K or J/K, or R; its radius checks; the plane's coordinates (Z, X) for G18 and (Y, Z)
        for G19, G2 clockwise in them), cut as its XY projection: straight lines along X (G18)
        or Y (G19), split where the arc turns back in that axis, each a contour of its own at
        the Z where it ends (``_plane_arc_pieces``). An arc that also moves the third axis (a
        helix along Y or X) is cut as its curved projection (``add_plane_helix``)."""
        first, second, third = _PLANE_AXES[self.plane]
        plane = _PLANES[self.plane]
        offsets = _PLANE_OFFSETS[self.plane]
        pair = "/".join(sorted(offsets))
        unused = "J" if self.plane == 180 else "I"
        if unused in words:
            raise self.error(f"{unused} word on a {name} arc in the {plane} (it takes {pair.replace('/', ' and ')})")
        start3, target3 = self.position, target
        turns = self._turns(words, name)
        start = np.array([start3[first], start3[second]])
        end = np.array([target3[first], target3[second]])
        center = self._arc_center(words, name, start, end, clockwise, offsets, f" in the {plane}")
        self._check_feed(words, name)
        if abs(target3[third] - start3[third]) > ZERO_LENGTH_MM:
            center3 = start3.copy()
            center3[first], center3[second] = center
            self.add_plane_helix(self.plane, target3, center3, clockwise, turns)
        else:
            self.add_plane_arc(self.plane, start, end, center, clockwise, turns)

    def add_plane_arc(self, plane: int, start, end, center, clockwise: bool, turns: int) -> None:
        """Cut an arc of the XZ (``plane`` 180) or YZ (190) plane from the current position as
        its XY projection: ``start``, ``end``, ``center`` in that plane's coordinates ((Z, X)
        or (Y, Z), mm), ``clockwise`` in them, ``turns`` ≥ 1; each straight piece between the
        points where the arc turns back a contour of its own at the Z where it ends. (Both
        G-code front ends call it; the caller has checked the radii.)"""
        try:
            pieces = _plane_arc_pieces(start, end, center, clockwise, turns, 1 if plane == 180 else 0)
        except GeometryError as exc:
            raise self.error(str(exc)) from None
        self.flush()
        xy = self.position[:2].copy()
        varying = 0 if plane == 180 else 1  # X moves in G18, Y in G19
        z_index = 0 if plane == 180 else 1  # Z: the first plane coordinate in G18, the second in G19
        for value, point in pieces:
            end_xy = xy.copy()
            end_xy[varying] = value
            if float(abs(end_xy[varying] - xy[varying])) > ZERO_LENGTH_MM:
                self.segments = [Line(xy.copy(), end_xy)]
                self.contour_z = float(point[z_index])
                self.flush()
            xy = end_xy
        self.plane_arc_lines.append(self.line)

    def add_plane_helix(self, plane: int, end, center, clockwise: bool, turns: int) -> None:
        """Cut an arc of the XZ (``plane`` 180) or YZ (190) plane that also moves the third
        axis (a helix along Y or X) from the current position to ``end`` about ``center``
        (X Y Z, mm), ``clockwise`` in the plane's coordinates, ``turns`` ≥ 1: its XY
        projection, one ``HelixProjection``, a contour of its own at the Z where it ends.
        (Both G-code front ends call it; the caller has checked the radii.)"""
        try:
            segment = HelixProjection.from_plane_arc(plane, self.position, end, center, clockwise, turns - 1)
        except GeometryError as exc:
            raise self.error(str(exc)) from None
        self.flush()
        self.segments = [segment]
        self.contour_z = float(end[2])
        self.flush()
        self.plane_helix_lines.append(self.line)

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


def _bezier(points) -> Spline:
    """The Bézier piece of control points ``points`` (mm), as one clamped B-spline."""
    control = np.array(points, dtype=np.float64)
    degree = len(control) - 1
    return Spline(control, [0.0] * (degree + 1) + [1.0] * (degree + 1), degree)


def _arc_or_spiral(start, end, center, clockwise: bool, turns: int):
    """The arc as LinuxCNC moves it: a circular ``Arc`` when its end radius equals its start
    radius (within ZERO_LENGTH_MM), else a ``SpiralArc`` whose radius runs linearly from the
    start radius to the end radius, so that it ends exactly at the programmed end point."""
    r_start = float(np.hypot(*(start - center)))
    r_end = float(np.hypot(*(end - center)))
    if abs(r_end - r_start) <= ZERO_LENGTH_MM or float(np.hypot(*(end - start))) <= ZERO_LENGTH_MM:
        return Arc.from_points(start, end, center, clockwise, turns)
    return SpiralArc.from_points(start, end, center, clockwise, turns)


def _plane_arc_pieces(start, end, center, clockwise: bool, turns: int, varying: int) -> list:
    """Where an arc in its own plane (coordinates (first, second), G2 clockwise) turns back in
    its ``varying`` coordinate (0 or 1), and where it ends: [(that coordinate, the arc's point)]
    in order, the last exactly ``end``. The arc moves as ``_arc_or_spiral`` makes it (the
    radius linear in the angle when its end radius differs): its ``varying`` coordinate
    ``c + r(t) cos θ(t)`` (or ``sin``) turns back where its derivative in t vanishes, at
    θ = kπ (cos) or π/2 + kπ (sin) on a circle, refined by Newton's method on a spiral."""
    shape = _arc_or_spiral(np.asarray(start, dtype=np.float64), np.asarray(end, dtype=np.float64),
                           np.asarray(center, dtype=np.float64), clockwise, turns - 1)
    if shape.kind == "arc":
        r0 = r1 = shape.radius
    else:
        r0, r1 = shape.start_radius, shape.end_radius
    a0, sweep, c = shape.start_angle_rad, shape.sweep_rad, shape.center
    trig, dtrig = (np.cos, lambda a: -np.sin(a)) if varying == 0 else (np.sin, np.cos)
    offset = 0.0 if varying == 0 else 0.5 * math.pi  # the circle's turning angles: offset + kπ
    lo, hi = sorted((a0, a0 + sweep))
    k_first = math.ceil((lo - offset) / math.pi)
    turning = []
    for k in range(k_first, math.floor((hi - offset) / math.pi) + 1):
        t = (offset + k * math.pi - a0) / sweep
        for _ in range(8):  # Newton on dv/dt = (r1 - r0) trig(θ) + r(t) sweep trig'(θ)
            theta, radius = a0 + sweep * t, r0 + (r1 - r0) * t
            f = (r1 - r0) * trig(theta) + radius * sweep * dtrig(theta)
            df = 2.0 * (r1 - r0) * sweep * dtrig(theta) - radius * sweep * sweep * trig(theta)
            if df == 0.0:
                break
            t -= f / df
        if 0.0 < t < 1.0:
            turning.append(t)
    pieces = []
    for t in sorted(turning):
        theta, radius = a0 + sweep * t, r0 + (r1 - r0) * t
        point = c + radius * np.array([math.cos(theta), math.sin(theta)])
        pieces.append((float(point[varying]), point))
    end = np.asarray(end, dtype=np.float64)
    pieces.append((float(end[varying]), end))
    return pieces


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


def _check_options(text_path: str, fit_tolerance_mm, corner_angle_deg) -> tuple:
    if fit_tolerance_mm is not None:
        fit_tolerance_mm = float(fit_tolerance_mm)
        if not (math.isfinite(fit_tolerance_mm) and fit_tolerance_mm > 0.0):
            raise ReaderError(f"fit_tolerance_mm must be None or finite and > 0, got {fit_tolerance_mm}", text_path)
    corner_angle_deg = float(corner_angle_deg)
    if not (0.0 < corner_angle_deg <= 180.0):
        raise ReaderError(f"corner_angle_deg must be in (0, 180], got {corner_angle_deg}", text_path)
    return fit_tolerance_mm, corner_angle_deg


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
    fit_tolerance_mm, corner_angle_deg = _check_options(text_path, fit_tolerance_mm, corner_angle_deg)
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
    if program.k_lines:
        lines = program.k_lines
        warnings.warn(f"{text_path}: K word ignored on {len(lines)} G17 arc{'s' if len(lines) > 1 else ''} "
                      f"(first at line {lines[0]}; K is the Z offset of the centre, unused in the XY plane)",
                      stacklevel=2)
    if program.dwell_s_lines:
        lines = program.dwell_s_lines
        warnings.warn(f"{text_path}: G4 S… read as a dwell in seconds on {len(lines)} line{'s' if len(lines) > 1 else ''} "
                      f"(first at line {lines[0]}; Marlin's and RepRapFirmware's form, refused by LinuxCNC)", stacklevel=2)
    if program.resumed_lines:
        lines = program.resumed_lines
        warnings.warn(f"{text_path}: {len(lines)} line{'s' if len(lines) > 1 else ''} of axis words after a G80 moved in the "
                      f"motion mode set before the canned cycle (G0 … G3), as Fanuc and Haas controls move "
                      f"(first at line {lines[0]}; LinuxCNC refuses axis words with no motion mode)", stacklevel=2)
    if program.rigid_tap_lines:
        lines = program.rigid_tap_lines
        warnings.warn(f"{text_path}: M29 (Fanuc's rigid tapping mode) ignored on {len(lines)} line{'s' if len(lines) > 1 else ''} "
                      f"(first at line {lines[0]}; no motion, refused by LinuxCNC)", stacklevel=2)
    return _finished_part(program, text_path, program.cycle_lines, len(program.drill_points))


def _finished_part(program: _Program, text_path: str, cycle_lines, drill_count: int) -> Part:
    """The Part of a program read to its end, by either front end: one warning for the arcs of
    the XZ / YZ planes cut as their projection, one for the
    canned cycles skipped (``cycle_lines``, their ``drill_count`` drill points) and one for
    the ramps; a program with no contour is refused (why: only drilling cycles, or no feed
    moves in XY). The warnings name the reader's caller (stacklevel 3)."""
    if program.plane_arc_lines:
        lines = program.plane_arc_lines
        warnings.warn(f"{text_path}: {len(lines)} arc{'s' if len(lines) > 1 else ''} in the XZ or YZ plane (G18/G19) "
                      f"cut as {'their' if len(lines) > 1 else 'its'} XY projection (first at line {lines[0]}): straight "
                      "lines along X or Y, split where the arc turns back, each a contour of its own", stacklevel=3)
    if program.plane_helix_lines:
        lines = program.plane_helix_lines
        warnings.warn(f"{text_path}: {len(lines)} {'helices' if len(lines) > 1 else 'helix'} along Y or X (G18/G19 "
                      f"arcs that also move Y or X) cut as {'their' if len(lines) > 1 else 'its'} XY projection "
                      f"(first at line {lines[0]}): a curve, each a contour of its own at the Z where it ends",
                      stacklevel=3)
    if cycle_lines:
        lines = cycle_lines
        warnings.warn(f"{text_path}: {len(lines)} canned drilling cycle{'s' if len(lines) > 1 else ''} skipped "
                      f"(first at line {lines[0]}): postproc plans contours, not holes; their "
                      f"{drill_count} drill points are listed in the report", stacklevel=3)
    if not program.contours:
        holes = len(program.drill_points)
        why = (f"only drilling cycles ({holes} drill point{'s' if holes > 1 else ''})" if holes
               else "no feed moves in the XY plane")
        raise ReaderError(f"no contours to cut ({why})", text_path)
    if program.ramps:
        warnings.warn(
            f"{text_path}: {program.ramps} feed moves change Z together with XY (ramps/helices); "
            "each became a contour of its own (its XY projection at its end Z)",
            stacklevel=3,
        )
    return Part(tuple(program.contours), text_path, drill_points_mm=np.array(program.drill_points).reshape(-1, 3))
