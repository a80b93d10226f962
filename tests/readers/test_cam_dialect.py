"""The CAM dialect of the built-in G-code reader (issue 18): what CAM posts write is read,
what cannot be cut is refused by name; arcs end where they were programmed."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from postproc.errors import ReaderError
from postproc.geometry import SpiralArc
from postproc.readers.gcode import read_gcode


def read(tmp_path, text: str, name: str = "part.ngc"):
    path = tmp_path / name
    path.write_text(text)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        part = read_gcode(path)
    return part, [str(w.message) for w in caught]


def segments(part):
    return [seg for contour in part.contours for seg in contour.segments]


def test_fusion_style_header_and_g28_are_read(tmp_path):
    program = """%
(T1  D=3. CR=0. - ZMIN=-1. - flat end mill)
G90 G94 G17
G21
G28 G91 Z0.
G90
T1 M6
S10000 M3
G54
M8
G0 X0. Y0.
G43 Z15. H1
G0 Z5.
G1 Z-1. F300.
G1 X10.
G1 Y10.
G0 Z15.
M9
G28 G91 Z0.
G90
G28 G91 X0. Y0.
M30
%
"""
    part, messages = read(tmp_path, program)
    assert messages == []
    assert len(part.contours) == 1 and part.contours[0].z_mm == -1.0
    assert part.length == pytest.approx(20.0, abs=1e-12)


def test_g28_moves_through_the_intermediate_point_to_the_reference_and_ends_the_contour(tmp_path):
    # G28 X5 (absolute): intermediate X5, then X to the reference (0); Y and Z stay
    part, _ = read(tmp_path, "G0 X2 Y3\nG1 X4 F100\nG28 X5\nG1 Y1\nM2\n")
    first, second = part.contours
    np.testing.assert_allclose(first.end, [4.0, 3.0])
    np.testing.assert_allclose(second.start, [0.0, 3.0])
    np.testing.assert_allclose(second.end, [0.0, 1.0])
    # G28.1 stores the current position as the reference; G28 alone moves all axes there
    part, _ = read(tmp_path, "G0 X7 Y8\nG28.1\nG0 X0 Y0\nG1 X1 F100\nG28\nG1 X9\nM2\n")
    np.testing.assert_allclose(part.contours[1].start, [7.0, 8.0])
    # G30 uses its own reference (zero unless G30.1 stored one)
    part, _ = read(tmp_path, "G0 X7 Y8\nG28.1\nG1 X9 F10\nG30\nG1 X1\nM2\n")
    np.testing.assert_allclose(part.contours[1].start, [0.0, 0.0])


def test_k_on_g17_arcs_is_ignored_with_one_warning(tmp_path):
    program = "G0 X0 Y0\nG1 Z-1 F100\nG2 X2 Y0 I1 J0 K0\nG3 X4 Y0 I1 J0 K0\nG2 X6 Y0 I1 J0 K0.5\nM2\n"
    part, messages = read(tmp_path, program)
    assert len(messages) == 1
    assert messages[0] == (f"{tmp_path / 'part.ngc'}: K word ignored on 3 G17 arcs (first at line 3; "
                           "K is the Z offset of the centre, unused in the XY plane)")
    assert part.length == pytest.approx(3 * math.pi, abs=1e-12)


def test_plane_words_are_refused_only_where_an_arc_is_cut_in_that_plane(tmp_path):
    part, messages = read(tmp_path, "G18\nG0 X0 Y0\nG1 X1 Y1 F10\nG19 G1 X2\nG17 G2 X4 Y1 I1 J0\nM2\n")
    assert messages == [] and part.length == pytest.approx(math.sqrt(2) + 1 + math.pi, abs=1e-12)
    # where an arc is cut in that plane, it is cut as its XY projection (here a helix along Y)
    part, messages = read(tmp_path, "G18\nG1 X1 F10\nG3 X2 Y1 Z1 I1 K0\nM2\n")
    assert messages == [f"{tmp_path / 'part.ngc'}: 1 helix along Y or X (G18/G19 arcs that also move Y or X) cut as its XY projection (first at "
                        "line 3): a curve, each a contour of its own at the Z where it ends"]
    assert [[s.kind for s in c.segments] for c in part.contours] == [["line"], ["helix"]]


def test_canned_cycles_are_skipped_with_one_warning_and_kept_as_drill_points(tmp_path):
    program = """G21 G90 G17
G0 X0 Y0 Z5
G1 Z-1 F100
G1 X10
G0 Z5
G98 G81 X1 Y2 Z-3 R1 F50
X3 Y4
G99 G83 X5 Y6 Z-4 R0.5 Q1 F40
G73 X7 Y8 Z-2 R1 Q0.5 L2
G82 X9 Y9 Z-1 R1 P0.5
G80
G0 X0 Y5
G1 Z-1
G1 X10
M2
"""
    part, messages = read(tmp_path, program)
    assert messages == [f"{tmp_path / 'part.ngc'}: 5 canned drilling cycles skipped (first at line 6): "
                        "postproc plans contours, not holes; their 5 drill points are listed in the report"]
    np.testing.assert_array_equal(part.drill_points_mm, [[1, 2, -3], [3, 4, -3], [5, 6, -4], [7, 8, -2], [9, 9, -1]])
    assert len(part.contours) == 2 and part.length == pytest.approx(20.0, abs=1e-12)
    # the cycles leave Z at the retract level: G99 at R (0.5 / 1), so the next contour is at the
    # Z it feeds to; G98 returns to the initial level (5, above R)
    assert [c.z_mm for c in part.contours] == [-1.0, -1.0]


def test_cycle_positions_follow_retract_mode(tmp_path):
    # after G98 G81 from Z5 the tool is back at Z5; after G99 at R; a feed in X then is a
    # contour at that Z
    part, _ = read(tmp_path, "G0 X0 Y0 Z5\nG98 G81 X1 Y1 Z-1 R2 F10\nG80\nG1 X3\nG0 Z5\n"
                             "G99 G81 X1 Y1 Z-1 R2\nG80\nG1 X4\nM2\n")
    assert [c.z_mm for c in part.contours] == [5.0, 2.0]


def test_drill_only_program_is_nothing_to_cut(tmp_path):
    with pytest.raises(ReaderError, match=r"part\.ngc: no contours to cut \(only drilling cycles \(2 drill points\)\)$"):
        read(tmp_path, "G0 X0 Y0 Z5\nG81 X1 Y1 Z-1 R1 F10\nX2\nG80\nM2\n")


@pytest.mark.parametrize("text", ["", "(only a comment)\n", "%\n%\n", "G0 X1 Y1\nG1 Z-1 F10\nM2\n"])
def test_no_contours_is_an_error(tmp_path, text):
    with pytest.raises(ReaderError, match=r"no contours to cut \(no feed moves in the XY plane\)$"):
        read(tmp_path, text)


def test_feed_rates_are_checked_as_linuxcnc_does(tmp_path):
    with pytest.raises(ReaderError, match=r"part\.ngc:2: negative F word F-10"):
        read(tmp_path, "G0 X0\nG1 X1 F-10\n")
    with pytest.raises(ReaderError, match=r"part\.ngc:1: G1 with zero feed rate"):
        read(tmp_path, "G1 X1 F0\n")
    part, _ = read(tmp_path, "G93 G1 X1 F10\nX2 F20\nG94\nX3\nM2\n")  # G94: the last F holds
    assert part.length == pytest.approx(3.0)


def test_arc_with_a_longer_end_radius_ends_on_its_programmed_end_point(tmp_path):
    # the case: end radius 1.37 µm longer than the start radius (LinuxCNC accepts it)
    part, _ = read(tmp_path, "G0 X0 Y0\nG1 Z-1 F100\nG2 X10.00137 Y0 I5 J0\nG1 X12\nM2\n")
    spiral, line = segments(part)
    assert isinstance(spiral, SpiralArc)
    np.testing.assert_allclose(spiral.end, [10.00137, 0.0], rtol=0, atol=1e-14)
    np.testing.assert_array_equal(line.start, [10.00137, 0.0])
    # the radius runs linearly with the angle: at mid-sweep it is the mean radius
    mid = spiral.point_at_parameter(np.array(0.5))
    assert float(np.hypot(*(mid - [5.0, 0.0]))) == pytest.approx(5.000685, abs=1e-13)
    assert spiral.length == pytest.approx(spiral.closed_form_length(), abs=1e-12)


@pytest.mark.parametrize("r0, r1, start, sweep", [
    (1.0, 1.002, 0.3, 2.0), (5.0, 4.9, -1.0, -math.pi), (0.5, 0.7, 2.0, 4 * math.pi + 1), (2.0, 2.0 + 1e-9, 0.0, -0.01),
])
def test_spiral_arc_length_tangent_and_curvature(r0, r1, start, sweep):
    spiral = SpiralArc([1.0, -2.0], r0, r1, start, sweep)
    assert spiral.length == pytest.approx(spiral.closed_form_length(), rel=1e-13, abs=1e-13)
    np.testing.assert_allclose(spiral.start, [1 + r0 * math.cos(start), -2 + r0 * math.sin(start)], atol=1e-14)
    end = start + sweep
    np.testing.assert_allclose(spiral.end, [1 + r1 * math.cos(end), -2 + r1 * math.sin(end)], atol=1e-14)
    # tangent and curvature against central differences of the arc-length parametrisation
    s = np.linspace(0.05, 0.95, 7) * spiral.length
    h = 1e-5
    diff = (spiral.point(s + h) - spiral.point(s - h)) / (2 * h)
    np.testing.assert_allclose(spiral.tangent(s), diff, atol=1e-7)
    second = (spiral.point(s + h) - 2 * spiral.point(s) + spiral.point(s - h)) / h**2
    cross = diff[:, 0] * second[:, 1] - diff[:, 1] * second[:, 0]
    np.testing.assert_allclose(spiral.curvature(s), cross, rtol=1e-4, atol=1e-4)
    back = spiral.reversed()
    np.testing.assert_allclose(back.start, spiral.end, atol=1e-14)
    np.testing.assert_allclose(back.end, spiral.start, atol=1e-14)
    assert back.length == pytest.approx(spiral.length, rel=1e-13)


def test_g53_rapid_and_header_modal_words(tmp_path):
    program = "G21 G90 G40 G49 G80 G54 G64 P0.01 Q0.005\nG53 G0 Z0\nG0 X1 Y1\nM3 S1000\nM7\nM8\nT2 M6\nG1 Z-1 F50\nX2\nM9 M5\nM30\n"
    part, messages = read(tmp_path, program)
    assert messages == [] and part.length == pytest.approx(1.0)


def _freecad_style_program() -> str:
    """A program in the shape FreeCAD's linuxcnc post writes (made here, not FreeCAD output):
    preamble, tool change, a profile of G2 arcs with K0.000 and coordinates rounded to 3
    decimals (so end radii differ from start radii by a fraction of a µm), a drilling op."""
    import math as m

    lines = ["(Exported by FreeCAD)", "(Post Processor: linuxcnc_post)", "(begin preamble)",
             "G17 G54 G40 G49 G80 G90", "G21", "(begin operation: TC: Default Tool)", "(machine units: mm/min)",
             "M5", "M6 T1", "G43 H1", "M3 S10000", "(finish operation: TC: Default Tool)",
             "(begin operation: Profile)", "(machine units: mm/min)", "G0 Z15.000"]
    cx, cy, r = 3.217, -1.409, 7.3
    angles = [0, 37, 111, 200, 300, 360]
    points = [(round(cx + r * m.cos(m.radians(a)), 3), round(cy + r * m.sin(m.radians(a)), 3)) for a in angles]
    lines += [f"G0 X{points[0][0]:.3f} Y{points[0][1]:.3f}", "G0 Z5.000", "G1 Z-1.000 F60.000"]
    for (x0, y0), (x1, y1) in zip(points[:-1], points[1:]):
        lines.append(f"G3 X{x1:.3f} Y{y1:.3f} Z-1.000 I{cx - x0:.3f} J{cy - y0:.3f} K0.000 F300.000")
    lines += ["G0 Z15.000", "(finish operation: Profile)", "(begin operation: Drilling)", "G0 Z15.000", "G90", "G98",
              "G81 X10.000 Y10.000 Z-5.000 R3.000 F60.000", "G81 X20.000 Y10.000 Z-5.000 R3.000 F60.000", "G80",
              "(finish operation: Drilling)", "(begin postamble)", "M05", "G17 G54 G90 G80 G40", "M2"]
    return "\n".join(lines) + "\n"


def test_freecad_style_program_reads_and_matches_rs274_without_its_k_words(tmp_path):
    program = _freecad_style_program()
    part, messages = read(tmp_path, program, "freecad.ngc")
    assert len(messages) == 2
    assert messages[0].startswith(f"{tmp_path / 'freecad.ngc'}: K word ignored on 5 G17 arcs (first at line 19")
    assert "2 canned drilling cycles skipped" in messages[1]
    np.testing.assert_array_equal(part.drill_points_mm, [[10, 10, -5], [20, 10, -5]])
    (contour,) = part.contours
    # every arc ends exactly on its programmed (rounded) end point, and the next starts there
    ends = [line.split()[1:3] for line in program.splitlines() if line.startswith("G3 ")]
    for segment, (x, y) in zip(contour.segments, ends):
        np.testing.assert_allclose(segment.end, [float(x[1:]), float(y[1:])], rtol=0, atol=1e-12)
    assert contour.closed
    import shutil
    import sys

    if shutil.which("rs274") is None:
        pytest.skip("rs274 not installed")
    here = str(__import__("pathlib").Path(__file__).resolve().parent)
    sys.path.insert(0, here)
    try:
        from test_gcode_rs274 import run_rs274
    finally:
        sys.path.remove(here)
    # LinuxCNC refuses K on G17 arcs: the same program without them, through rs274
    stripped = tmp_path / "freecad_no_k.ngc"
    stripped.write_text(program.replace(" K0.000", ""))
    moves, scale = run_rs274(stripped, tmp_path)
    assert len(moves) == len(contour.segments)
    assert abs(part.length - scale * sum(mv.length() for mv in moves)) <= scale * sum(mv.length_bound() for mv in moves)


def test_g4_s_is_a_dwell_in_seconds_with_one_warning(tmp_path):
    # Marlin, RepRapFirmware and Smoothieware posts (FreeCAD's) write G4 S<seconds>
    path = tmp_path / "dwell.gcode"
    path.write_text("G21 G90\nG0 X0 Y0\nG4 S3\nG1 X2 F300\nG4 S1\nG4 P0.5\nG1 Y1\nM2\n")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        part = read_gcode(path)
    assert [str(w.message) for w in caught] == [
        f"{path}: G4 S… read as a dwell in seconds on 2 lines (first at line 3; Marlin's and RepRapFirmware's form, "
        "refused by LinuxCNC)"]
    assert part.length == pytest.approx(3.0, abs=1e-12)
    path.write_text("G21 G0 X0 Y0\nG4\nG1 X1 F60\nM2\n")
    with pytest.raises(ReaderError, match=r"dwell\.gcode:2: G4 dwell needs a P word \(seconds\)"):
        read_gcode(path)
