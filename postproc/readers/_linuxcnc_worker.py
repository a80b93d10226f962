"""Run LinuxCNC's RS274NGC interpreter (the ``gcode`` module AXIS previews with) on one program
and print its motion as JSON lines on stdout; run by ``postproc.readers.linuxcnc`` in a child
process (the module can crash its process, and it writes a parameter file in its working
directory).

    python -m postproc.readers._linuxcnc_worker PROGRAM OUTPUT

It writes OUTPUT (the interpreter prints to stdout and stderr itself); each line is a JSON array, coordinates in mm in the machine frame (the program's G5x, G92 and
XY-rotation offsets applied, as AXIS draws it), full double precision:

    ["traverse", line, x, y, z]
    ["feed", line, x, y, z]
    ["arc", line, x, y, cx, cy, rotation, z]      (G17; rotation as LinuxCNC: sign = sense)
    ["plane_arc", line, plane, x, y, z, cx, cy, cz, rotation]
                                                   (G18: plane 180, G19: 190; rotation's sign the
                                                    sense in the plane's (Z, X) or (Y, Z))
    ["bezier", line, [[x, y], ...], z]             (a G5 / G5.1 block: its Bézier control points,
                                                    recovered from the preview's samples)
    ["tap", line, x, y, z]                         (rigid tapping: skipped, a drill point)
    ["drill", line, x, y, z]                       (a canned drilling cycle's hole: its XY, its
                                                    deepest Z; after the cycle's own moves)
    ["refuse", line, message]                      (a motion postproc cannot cut)
    ["error", line, message]                       (the interpreter refused the program)
    ["done", line]

The tool table has tools 1–999 with zero offsets (LinuxCNC's own table is not read: a part's
geometry must not depend on the machine it was previewed on).
"""

from __future__ import annotations

import ctypes
import json
import math
import os
import re
import sys

DIST_PACKAGES = "/usr/lib/python3/dist-packages"
MM_PER_INCH = 25.4
#: Tools put into the interpreter's table (1..TOOLS-1), all with zero offsets.
TOOLS = 1000
#: A rotary or extra axis moving by more than this (its units) is a motion postproc cannot cut.
_AXIS_TOLERANCE = 1e-9
_PLANES = {1: "XY plane (G17)", 2: "YZ plane (G19)", 3: "XZ plane (G18)"}
#: The motion modes (LinuxCNC's G code × 10) of the canned drilling cycles G73, G81–G89.
_DRILL_CYCLES = frozenset((730, 810, 820, 830, 840, 850, 860, 870, 880, 890))
_DRILL_WORD = re.compile(r"G0*(73|8[1-9])(?![\d.])")
#: A spline block's G code: G5 (cubic), G5.1 (quadratic), G5.2 / G5.3 (NURBS).
_SPLINE_WORD = re.compile(r"G0*5(\.\d)?(?![\d.])")
#: A Bézier piece recovered from the preview's samples must pass through every one of them
#: within this (mm): they are the curve's own points, computed in double precision.
BEZIER_SAMPLE_TOLERANCE_MM = 1e-9


def import_gcode():
    """LinuxCNC's ``gcode`` module, from Debian's dist-packages when not on the path."""
    try:
        import gcode  # type: ignore[import-not-found]
    except ImportError:
        if DIST_PACKAGES not in sys.path and os.path.isdir(DIST_PACKAGES):
            sys.path.append(DIST_PACKAGES)
        import gcode  # type: ignore[import-not-found]
    return gcode


def _tool_table(workdir: str) -> None:
    """Give the interpreter a tool table in this process: LinuxCNC keeps it in a memory map
    ($HOME/.tool.mmap, HOME being the private working directory), created here, filled from a
    table file of tools with zero offsets."""
    lib = ctypes.CDLL("libtooldata.so.0")
    lib._Z17tool_mmap_creatorPK13EMC_TOOL_STATi(None, 0)
    lib._Z14tool_mmap_userv()
    lib._Z13tooldata_initb(False)
    table = os.path.join(workdir, "tools.tbl")
    with open(table, "w", encoding="ascii") as handle:
        for tool in range(1, TOOLS):
            handle.write(f"T{tool} P{tool} Z0 D0\n")
    comments = [ctypes.create_string_buffer(1024) for _ in range(TOOLS + 24)]
    array = (ctypes.c_char_p * len(comments))(*[ctypes.cast(c, ctypes.c_char_p) for c in comments])
    lib._Z13tooldata_loadPKcPPc(table.encode(), array)
    _tool_table.keep = (comments, array)  # the library may keep pointers into them


class Canon:
    """The callbacks ``gcode.parse`` makes, recording XY-relevant motion."""

    def __init__(self, emit, parameter_file: str, source: list[str]):
        self.emit = emit
        self.source = source
        self.parameter_file = parameter_file
        self.line = 0
        self.plane = 1
        self.g5x = [0.0] * 9
        self.g92 = [0.0] * 9
        self.rotation_deg = 0.0
        self.cos, self.sin = 1.0, 0.0
        self.extra = [0.0] * 6  # A B C U V W where the last move ended
        self.feeds_on_line = []  # every straight feed's end point since the last next_line
        self.last_point = (0.0, 0.0, 0.0)  # where the last move ended (mm)
        self.spline_samples = []  # the preview's points of the current spline block
        self.spline_start = None

    # -- state ---------------------------------------------------------------------
    def next_line(self, state):
        # the state is the one the previous block left: its motion mode tells whether that
        # block's feeds were a canned drilling cycle (the callbacks do not say so)
        self.drill_points(state.gcodes[1] in _DRILL_CYCLES)
        self.spline_block()
        # a lathe cycle (G70–G72) runs its profile's moves as the interpreter's own lines,
        # numbered −1: they belong to the cycle's block, whose line stays the current one
        if state.sequence_number >= 1:
            self.line = state.sequence_number

    def drill_points(self, cycle: bool) -> None:
        """Emit the holes of the block just executed when it was a drilling cycle: one per XY
        its feeds went down at (a repeat count L drills several), at the deepest Z."""
        if cycle and self.feeds_on_line:
            holes: dict[tuple[float, float], float] = {}
            for x, y, z in self.feeds_on_line:
                holes[(x, y)] = min(z, holes.get((x, y), math.inf))
            for (x, y), z in holes.items():
                self.emit(["drill", self.line, x, y, z])
        self.feeds_on_line = []

    def cycle_on_line(self) -> bool:
        """Whether the program's current line names a drilling cycle (comments stripped)."""
        if 0 < self.line <= len(self.source):
            text = re.sub(r"\([^)]*\)|;.*", "", self.source[self.line - 1]).replace(" ", "").upper()
            return _DRILL_WORD.search(text) is not None
        return False

    def set_g5x_offset(self, index, x, y, z, a=0.0, b=0.0, c=0.0, u=0.0, v=0.0, w=0.0):
        self.g5x = [x, y, z, a, b, c, u or 0.0, v or 0.0, w or 0.0]

    def set_g92_offset(self, x, y, z, a=0.0, b=0.0, c=0.0, u=0.0, v=0.0, w=0.0):
        self.g92 = [x, y, z, a, b, c, u or 0.0, v or 0.0, w or 0.0]

    def set_xy_rotation(self, theta):
        self.rotation_deg = theta
        self.cos, self.sin = math.cos(math.radians(theta)), math.sin(math.radians(theta))

    def set_plane(self, plane):
        self.plane = plane

    def spline_code(self) -> str | None:
        """The G5 / G5.x code of the program's current line ("", ".1", ".2", ".3"; comments
        stripped), or None; remembered per line (every feed asks)."""
        if getattr(self, "_spline_line", None) != self.line:
            code = None
            if 0 < self.line <= len(self.source):
                text = re.sub(r"\([^)]*\)|;.*", "", self.source[self.line - 1]).replace(" ", "").upper()
                found = _SPLINE_WORD.search(text)
                code = None if found is None else (found.group(1) or "")
            self._spline_line, self._spline_code = self.line, code
        return self._spline_code

    def spline_block(self) -> None:
        """Emit the spline block just executed (its preview's samples buffered): a G5 or
        G5.1 block as the Bézier piece through them (``bezier_from_samples``); a NURBS block
        (G5.2 … G5.3) or samples that no Bézier piece of the block's degree passes through
        refused."""
        samples, start = self.spline_samples, self.spline_start
        if not samples:
            return
        self.spline_samples, self.spline_start = [], None
        code = self.spline_code()
        degree = {"": 3, ".1": 2}.get(code)
        if degree is None:
            self.emit(["refuse", self.line, "a NURBS block (G5.2 … G5.3) is not cut"])
            return
        # the block may have run several times in a row (a one-line loop body: the
        # interpreter reports its line once): the fewest equal runs that are each a piece
        for runs in (k for k in range(1, len(samples) // max(degree, 1) + 1) if len(samples) % k == 0):
            size = len(samples) // runs
            pieces, begin = [], start
            for i in range(runs):
                control = bezier_from_samples(begin, samples[i * size:(i + 1) * size], degree)
                if control is None:
                    break
                pieces.append(control)
                begin = samples[(i + 1) * size - 1]
            if len(pieces) == runs:
                for control in pieces:
                    self.emit(["bezier", self.line, control, samples[-1][2]])
                return
        self.emit(["refuse", self.line, f"a G5{code} block whose preview is not one Bézier piece of degree {degree} "
                                        "is not cut"])

    def _frame(self, x, y, z):
        """Program coordinates (inches) -> machine frame in mm, as rs274.interpret.Translated."""
        x, y, z = x + self.g92[0], y + self.g92[1], z + self.g92[2]
        if self.rotation_deg:
            x, y = x * self.cos - y * self.sin, x * self.sin + y * self.cos
        return ((x + self.g5x[0]) * MM_PER_INCH, (y + self.g5x[1]) * MM_PER_INCH, (z + self.g5x[2]) * MM_PER_INCH)

    def _extra_axes(self, values, what: str) -> None:
        for letter, old, new in zip("ABCUVW", self.extra, values):
            if abs(new - old) > _AXIS_TOLERANCE:
                self.emit(["refuse", self.line, f"{what} moves the {letter} axis (only X Y Z are cut)"])
        self.extra = list(values)

    # -- motion --------------------------------------------------------------------
    def straight_traverse(self, x, y, z, a=0.0, b=0.0, c=0.0, u=0.0, v=0.0, w=0.0):
        self.extra = [a, b, c, u, v, w]
        point = self._frame(x, y, z)
        self.last_point = point
        self.emit(["traverse", self.line, *point])

    def straight_feed(self, x, y, z, a=0.0, b=0.0, c=0.0, u=0.0, v=0.0, w=0.0):
        self._extra_axes([a, b, c, u, v, w], "a feed move")
        point = self._frame(x, y, z)
        if self.spline_code() is not None:
            # a spline block: the preview interpreter's points along the curve, kept to
            # recover the curve itself when the block ends
            if not self.spline_samples:
                self.spline_start = self.last_point
            self.spline_samples.append(point)
        else:
            self.feeds_on_line.append(point)
            self.emit(["feed", self.line, *point])
        self.last_point = point

    def arc_feed(self, first_end, second_end, first_axis, second_axis, rotation, axis_end, a=0.0, b=0.0, c=0.0,
                 u=0.0, v=0.0, w=0.0):
        self._extra_axes([a, b, c, u, v, w], "an arc")
        if self.plane in (2, 3):  # YZ, XZ: cut as the XY projection (postproc.readers.gcode)
            if self.rotation_deg:
                self.emit(["refuse", self.line, f"arc in the {_PLANES[self.plane]} in an XY-rotated coordinate "
                                                "system (G10 L2 R) is not cut"])
                return
            first, second, third = (2, 0, 1) if self.plane == 3 else (1, 2, 0)  # indices into X Y Z
            end, centre = [0.0] * 3, [0.0] * 3
            end[first], end[second], end[third] = first_end, second_end, axis_end
            centre[first], centre[second], centre[third] = first_axis, second_axis, axis_end
            end, centre = self._frame(*end), self._frame(*centre)
            self.last_point = end
            self.emit(["plane_arc", self.line, 180 if self.plane == 3 else 190, *end, *centre, int(rotation)])
            return
        if self.plane != 1:
            self.emit(["refuse", self.line, f"arc in the {_PLANES.get(self.plane, f'plane {self.plane}')} "
                                            "(only G17 arcs are cut)"])
            return
        x, y, z = self._frame(first_end, second_end, axis_end)
        cx, cy, _ = self._frame(first_axis, second_axis, axis_end)
        self.last_point = (x, y, z)
        self.emit(["arc", self.line, x, y, cx, cy, int(rotation), z])

    def straight_probe(self, *args):
        self.emit(["refuse", self.line, "probing move (G38.x) is not cut"])

    def rigid_tap(self, x, y, z, *rest):
        self.last_point = self._frame(x, y, z)
        self.emit(["tap", self.line, *self.last_point])

    # -- everything else the interpreter asks or tells -----------------------------
    def comment(self, text): pass
    def message(self, text): pass
    def check_abort(self): return False
    def tool_offset(self, *args): pass
    def set_spindle_rate(self, *args): pass
    def set_feed_rate(self, *args): pass
    def select_plane(self, *args): pass
    def change_tool(self, *args): pass
    def user_defined_function(self, *args): pass
    def dwell(self, *args): pass
    def set_traverse_rate(self, *args): pass
    def get_tool(self, tool): return (tool,) + (0.0,) * 12 + (0,)
    def get_external_angular_units(self): return 1.0
    def get_external_length_units(self): return 1.0
    def get_axis_mask(self): return 0x1FF
    def get_block_delete(self): return 0


def bezier_from_samples(start, samples, degree: int):
    """The control points [[x, y], ...] of the Bézier piece of ``degree`` from ``start``
    through ``samples`` (its points at u = i/n, i = 1..n, the last its end), as LinuxCNC's
    preview interpreter evaluates a G5 (n = 60) or G5.1 (n = 45) block; None unless every
    sample lies within BEZIER_SAMPLE_TOLERANCE_MM of the recovered curve, or with fewer
    samples than inner control points.

    The inner control points solve the linear least-squares problem of the Bernstein basis
    at the samples' parameters, the end points fixed: exact to rounding when the samples
    are the curve's own points (the check says whether they are)."""
    import numpy as np  # the worker's own imports stay light for the programs without splines

    n = len(samples)
    if n < degree:
        return None
    points = np.asarray(samples, dtype=np.float64)[:, :2]
    p0, end = np.asarray(start[:2], dtype=np.float64), points[-1]
    u = np.arange(1, n + 1) / n
    k = np.arange(degree + 1)
    basis = np.array([math.comb(degree, j) for j in k]) * u[:, None] ** k * (1.0 - u[:, None]) ** (degree - k)
    known = basis[:, :1] * p0 + basis[:, -1:] * end
    inner = np.linalg.lstsq(basis[:, 1:-1], points - known, rcond=None)[0]
    control = np.vstack([p0, inner, end])
    if not np.all(np.hypot(*(basis @ control - points).T) <= BEZIER_SAMPLE_TOLERANCE_MM):
        return None
    return control.tolist()


def main(argv: list[str]) -> int:
    program = os.path.abspath(argv[0])
    workdir = os.getcwd()
    out = open(argv[1], "w", encoding="utf-8")
    refused = []

    def emit(record):
        if record[0] == "refuse":
            refused.append(record)
        out.write(json.dumps(record) + "\n")

    gcode = import_gcode()
    _tool_table(workdir)
    with open(program, encoding="utf-8", errors="replace") as handle:
        source = handle.read().splitlines()
    canon = Canon(emit, os.path.join(workdir, "rs274ngc.var"), source)
    result, last = gcode.parse(program, canon, "G21", "")
    if result > gcode.MIN_ERROR:
        emit(["error", max(last - 1, 0), gcode.strerror(result)])  # it reports the line after the error
    else:
        canon.drill_points(canon.cycle_on_line())  # the last block has no next_line after it
        canon.spline_block()
        emit(["done", last])
    out.close()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
