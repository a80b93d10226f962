"""Differential test: the G-code reader against LinuxCNC's own interpreter ``rs274 -g``.

rs274 prints canonical machining calls with 4 decimals in program units. Every XY feed move it
prints (STRAIGHT_FEED, ARC_FEED with their XY projection) must be one segment of the Part, in
order, with the same end point and arc centre (to the printed rounding), the same direction and
turns, and the same Z; the total feed path length is compared too, with a bound derived from
the rounding of rs274's numbers.
"""

from __future__ import annotations

import math
import os
import re
import shutil
import subprocess
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from postproc.errors import ReaderError
from postproc.readers.gcode import read_gcode

RS274 = shutil.which("rs274")
pytestmark = pytest.mark.skipif(RS274 is None, reason="LinuxCNC rs274 not installed")

REPO = Path(__file__).resolve().parents[2]
NCFILES = Path("/usr/share/linuxcnc/ncfiles")
#: rs274 rounds to 4 decimals: half a unit of the last digit, plus a hair for float noise.
PRINT_ATOL = 0.5e-4 + 1e-9
#: XY moves shorter than this in rs274's printed numbers are zero-length (dropped by the reader).
ZERO_PRINTED = 1e-6

_CALL = re.compile(r"^\s*\d+\s+N\S*\s+(STRAIGHT_FEED|STRAIGHT_TRAVERSE|ARC_FEED|USE_LENGTH_UNITS)\((.*)\)\s*$")

OWN_PROGRAMS = {
    "square_arcs_mm": """G21 G90 G17
G0 X0 Y0 Z1
G1 Z-0.1 F100
G1 X2
G3 X3 Y1 I0 J1
G1 Y2
G2 X2 Y3 R1
G1 X0
G3 X0 Y0 I0 J-1.5
G0 Z1
M2
""",
    "inch_r_arcs": """G20 G90
G0 X0.1 Y0.2 Z0.1
G1 Z-0.01 F10
G2 X1.1 Y0.2 R0.5
G2 X0.6 Y0.7 R-0.5
G3 X0.1 Y0.2 R0.5
G1 X0.3 Y0.25
G0 Z0.1
M2
""",
    "incremental_and_modal": """G21 G91
G0 X1 Y1
G1 X2 F50
Y0.5
G3 X-1 Y1 I0 J1
X-1 Y-1 I-1 J0
G90
G1 X1 Y1
M2
""",
    "absolute_centres_turns": """G21 G90.1
G0 X3 Y2
G1 F30
G3 X2 Y3 I2 J2 P2
G2 X1 Y2 I2 J2
G3 X3 Y2 I2 J2 P3
G91.1
G2 X3 Y2 I-0.5 J0
M30
""",
    "ramps_helix_and_levels": """G21
G0 X0 Y0 Z0.5
G1 Z0 F60
G1 X1
G1 X2 Z-0.2
G1 X3
G2 X3 Y0 I0.5 J0 Z-0.4
G1 Y1
G1 Z-0.6
G1 X0
G0 Z1
M2
""",
    "comments_numbers_case": """%
(program header)
n10 g21 g90 g64 p0.01
N20 g0 x0 y0 ; rapid
n30 G01 X 1 . 25 Y+.5 F 120 (spaces inside words)
n40 g2 x2.5 y0.5 i0.625 j0
n50 g3 x3.75 y0.5 r0.625
n60 M5
N70 m2
%
""",
    # the CAM dialect: G28 through the reference point, modal header words, a plane word with
    # no arc in that plane, canned drilling cycles (skipped: no XY feed move), G53, and an arc
    # whose end radius is 1.3 µm longer than its start radius (a spiral ending on its end point)
    "cam_dialect": """%
(a CAM header and the dialect around it)
G90 G94 G17 G21
G28 G91 Z0.
G90
T1 M6
S10000 M3
G54 G40 G49 G80 G64 P0.01
M8
G0 X1 Y1
G43 Z15. H0
G0 Z5.
G1 Z-1. F300.
G1 X5 Y1
G2 X5 Y6.0013 I0 J2.5
G1 X1
G18
G1 Y3
G17
G0 Z5
G98 G81 X2 Y2 Z-3 R2 F100
X3 Y2
G80
G0 X10 Y10
G1 Z-0.5 F200
G1 X12
G28 G91 Z0.
G90
G53 G0 Z0
G28 G91 X0. Y0.
G90 G0 X0 Y0
G1 Z-0.2
G1 X1 Y1
M9 M5
M30
%
""",
    "dense_facets": "G21 G0 X1 Y0\nG1 F100\n" + "\n".join(
        f"X{math.cos(a):.6f} Y{math.sin(a):.6f}" for a in np.linspace(0.0, 2 * math.pi, 121)[1:]
    ) + "\nM2\n",
    # O words alone on their lines (a Fanuc program number, a label): LinuxCNC passes over them
    "program_numbers": """%
O0001
(T1 D=1. CR=0. - ZMIN=-1. - FLAT END MILL)
N10 G21 G90 G0 X0 Y0 Z5
G1 Z-1 F100
X5
N20 O100
o<label> (a comment)
Y5
O 0200
X0
M2
%
""",
}


@dataclass
class Move:
    kind: str  # "line" | "arc"
    start: np.ndarray  # (2,) program units
    end: np.ndarray
    z: float
    center: np.ndarray | None = None
    rotation: int = 0

    def length(self) -> float:
        if self.kind == "line":
            return float(np.hypot(*(self.end - self.start)))
        radius = float(np.hypot(*(self.start - self.center)))
        a0 = math.atan2(*(self.start - self.center)[::-1])
        a1 = math.atan2(*(self.end - self.center)[::-1])
        if float(np.hypot(*(self.end - self.start))) <= 2 * PRINT_ATOL:
            span = 2 * math.pi
        else:
            span = ((a1 - a0) if self.rotation > 0 else (a0 - a1)) % (2 * math.pi)
        sweep = span + 2 * math.pi * (abs(self.rotation) - 1)
        end_radius = float(np.hypot(*(self.end - self.center)))
        if abs(end_radius - radius) < 1e-12:
            return radius * sweep
        # LinuxCNC moves the radius linearly with the angle: that spiral's length is the sweep
        # times the mean radius, plus less than dr² / (2 r sweep) (< 1e-6 here)
        return sweep * 0.5 * (radius + end_radius)

    def length_bound(self) -> float:
        """How far the length can be off because every printed coordinate is rounded."""
        if self.kind == "line":
            return 4 * PRINT_ATOL
        radius = max(float(np.hypot(*(self.start - self.center))), 1e-3)
        sweep = self.length() / radius
        return 4 * PRINT_ATOL * (sweep + 2.0)


def rs274_canon(program: Path, workdir: Path, tool_table: Path | None = None, timeout: float = 60) -> str:
    """What ``rs274 -g`` prints for ``program`` (its canonical calls), run in ``workdir``
    (with the tool table ``tool_table`` when given); a rejection fails the test."""
    tools = ["-t", str(tool_table)] if tool_table is not None else []
    # HOME private: rs274 keeps a loaded tool table in $HOME/.tool.mmap, which another rs274
    # running at the same time (a parallel test) would overwrite
    done = subprocess.run([RS274, *tools, "-g", str(program)], cwd=workdir, capture_output=True, text=True,
                          timeout=timeout, stdin=subprocess.DEVNULL, env={**os.environ, "HOME": str(workdir)})
    assert done.returncode == 0, f"rs274 rejected {program}:\n{done.stdout[-2000:]}\n{done.stderr[-2000:]}"
    return done.stdout


def run_rs274(program: Path, workdir: Path, tool_table: Path | None = None) -> tuple[list[Move], float]:
    """(XY feed moves, mm per program unit) from ``rs274 -g`` in ``workdir`` (with the tool
    table ``tool_table`` when given)."""
    position = np.zeros(3)
    scale = 1.0
    moves: list[Move] = []
    for line in rs274_canon(program, workdir, tool_table).splitlines():
        match = _CALL.match(line)
        if match is None:
            continue
        name, args = match.groups()
        if name == "USE_LENGTH_UNITS":
            scale = 25.4 if "INCHES" in args else 1.0
            continue
        values = [float(v) for v in args.split(",")]
        if name == "ARC_FEED":
            end1, end2, c1, c2, rotation, end3 = values[:6]
            target = np.array([end1, end2, end3])
            moves.append(Move("arc", position[:2].copy(), target[:2], end3, np.array([c1, c2]), int(rotation)))
        else:
            target = np.array(values[:3])
            if name == "STRAIGHT_FEED" and np.hypot(*(target[:2] - position[:2])) > ZERO_PRINTED:
                moves.append(Move("line", position[:2].copy(), target[:2], target[2]))
        position = target
    return moves, scale


def programs() -> list:
    cases = [pytest.param(("own", name), id=name) for name in OWN_PROGRAMS]
    for path in sorted((REPO / "samples").glob("*.ngc")):
        cases.append(pytest.param(("file", path), id=f"samples/{path.name}"))
    for name in ("arcspiral.ngc", "cds.ngc"):
        cases.append(pytest.param(("file", NCFILES / name), id=f"linuxcnc/{name}"))
    return cases


@pytest.mark.parametrize("case", programs())
def test_reader_matches_rs274(tmp_path, case):
    kind, what = case
    if kind == "own":
        path = tmp_path / f"{what}.ngc"
        path.write_text(OWN_PROGRAMS[what])
    else:
        if not what.exists():
            pytest.skip(f"{what} not present")
        path = tmp_path / what.name
        shutil.copyfile(what, path)
    moves, scale = run_rs274(path, tmp_path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # ramps are reported by a warning; checked elsewhere
        part = read_gcode(path)
    segs = [(seg, contour.z_mm) for contour in part.contours for seg in contour.segments]
    assert len(segs) == len(moves), f"{len(segs)} segments, rs274 has {len(moves)} XY feed moves"
    assert moves, "the program has no XY feed moves"
    total_bound = 0.0
    for index, ((seg, z_mm), move) in enumerate(zip(segs, moves)):
        where = f"move {index} ({move.kind} to {move.end.tolist()})"
        assert seg.kind == move.kind or (seg.kind, move.kind) == ("spiral", "arc"), where
        np.testing.assert_allclose(seg.start / scale, move.start, atol=PRINT_ATOL, rtol=0, err_msg=where)
        np.testing.assert_allclose(seg.end / scale, move.end, atol=PRINT_ATOL, rtol=0, err_msg=where)
        assert abs(z_mm / scale - move.z) <= PRINT_ATOL, where
        if move.kind == "arc":
            np.testing.assert_allclose(seg.center / scale, move.center, atol=PRINT_ATOL, rtol=0, err_msg=where)
            assert math.copysign(1, seg.sweep_rad) == math.copysign(1, move.rotation), where
            turns = math.ceil(abs(seg.sweep_rad) / (2 * math.pi) - 1e-9)
            assert turns == abs(move.rotation), where
        bound = move.length_bound()
        total_bound += bound
        assert abs(seg.length / scale - move.length()) <= bound, where
    expected = sum(m.length() for m in moves)
    assert abs(part.length / scale - expected) <= total_bound


def test_reader_rejects_what_rs274_rejects(tmp_path):
    """Arc errors: both interpreters refuse the same programs (rs274 with exit status 1)."""
    bad = {
        "radius_mismatch": "G21 G0 X0 Y0\nG1 F10 X0\nG2 X2.05 Y0 I1 J0\nM2\n",
        "r_too_small": "G21 G0 X0 Y0\nG1 F10 X1\nG2 X1.5 R0.2\nM2\n",
        "r_same_point": "G21 G1 X1 F10\nG2 X1 R1\nM2\n",
        "p_not_integer": "G21 G1 X1 F10\nG2 X1 I1 P2.5\nM2\n",
        "mixed_r_ijk": "G21 G1 X1 F10\nG2 X3 R1 I1\nM2\n",
        "two_motion_codes": "G1 G0 X1 F10\nM2\n",
        "nested_comment": "G1 X2 F10 (a (b) c)\nM2\n",
        "n_not_first": "G1 X1 F10 N5\nM2\n",
        "axes_without_motion": "X1\nM2\n",
    }
    for name, text in bad.items():
        path = tmp_path / f"{name}.ngc"
        path.write_text(text)
        done = subprocess.run([RS274, "-g", str(path)], cwd=tmp_path, capture_output=True, text=True,
                              timeout=60, stdin=subprocess.DEVNULL)
        assert done.returncode != 0, f"rs274 accepted {name}"
        with pytest.raises(ReaderError, match=re.escape(str(path)) + r":\d+: "):
            read_gcode(path)


#: Axis words right after a G80 that ended a canned cycle, the mode before the cycle (G0 or
#: G1) in force (Fanuc's and Haas's group 01): the reader's program, and the same with that
#: mode written where rs274 (which refuses axis words with no motion mode) needs it.
AFTER_G80 = ("""G21 G90 G0 X0 Y0 Z5
G1 Z-1 F100
X4
G0 Z5
G98 G81 X10 Y0 Z-2 R1 F50
X12
G80
{g0}Z8
{g0}X20
G1 Z-1 F100
G81 X30 Y0 Z-2 R1
G80
{g1}X35 Y5
{g1}Y10
M2
""")


def test_axis_words_after_a_cycle_move_in_the_mode_before_it(tmp_path):
    fanuc = tmp_path / "fanuc.ngc"
    fanuc.write_text(AFTER_G80.format(g0="", g1=""))
    written = tmp_path / "written.ngc"
    written.write_text(AFTER_G80.format(g0="G0 ", g1="G1 "))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        part = read_gcode(fanuc)
    assert [str(w.message).split(": ", 1)[1] for w in caught] == [
        "2 lines of axis words after a G80 moved in the motion mode set before the canned cycle (G0 … G3), as Fanuc "
        "and Haas controls move (first at line 8; LinuxCNC refuses axis words with no motion mode)",
        "3 canned drilling cycles skipped (first at line 5): postproc plans contours, not holes; their 3 drill points "
        "are listed in the report"]
    np.testing.assert_array_equal(part.drill_points_mm, [[10, 0, -2], [12, 0, -2], [30, 0, -2]])
    # the G1 after the second cycle's G80 cuts from the hole at its initial level (G98: Z-1,
    # the cycle's start, below R1 → R) to (35, 5) and on to (35, 10)
    moves, _ = run_rs274(written, tmp_path)
    segments = [(s, c.z_mm) for c in part.contours for s in c.segments]
    assert len(segments) == len(moves) == 3
    for (segment, z_mm), move in zip(segments, moves):
        np.testing.assert_allclose(segment.start, move.start, atol=PRINT_ATOL, rtol=0)
        np.testing.assert_allclose(segment.end, move.end, atol=PRINT_ATOL, rtol=0)
        assert abs(z_mm - move.z) <= PRINT_ATOL
    assert [m.end.tolist() for m in moves] == [[4.0, 0.0], [35.0, 5.0], [35.0, 10.0]]
    done = subprocess.run([RS274, "-g", str(fanuc)], cwd=tmp_path, capture_output=True, text=True, timeout=60,
                          stdin=subprocess.DEVNULL)
    assert done.returncode != 0 and "Cannot use axis values without a g code that uses them" in done.stdout + done.stderr


def test_m29_rigid_tapping_ignored_with_one_warning(tmp_path):
    path = tmp_path / "tap.ngc"
    path.write_text("G21 G90 G0 X0 Y0 Z5\nG1 Z-1 F100\nX4\nG0 Z5\nM29 S400\nG98 G84 X10 Y0 Z-2 R1 F400\nG80\n"
                    "M29 S400\nG84 X10 Y5 Z-2 R1 F400\nG80\nM2\n")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        part = read_gcode(path)
    assert [str(w.message).split(": ", 1)[1] for w in caught][0] == (
        "M29 (Fanuc's rigid tapping mode) ignored on 2 lines (first at line 5; no motion, refused by LinuxCNC)")
    assert part.length == 4.0 and len(part.drill_points_mm) == 2
    done = subprocess.run([RS274, "-g", str(path)], cwd=tmp_path, capture_output=True, text=True, timeout=60,
                          stdin=subprocess.DEVNULL)
    assert done.returncode != 0 and "Unknown m code used: M29" in done.stdout + done.stderr
