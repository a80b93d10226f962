"""G-code reader: closed-form lengths, every rejection with its file:line, spline fitting, properties."""

from __future__ import annotations

import math
import re
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from postproc.errors import PostprocError, ReaderError
from postproc.readers.gcode import read_gcode

ATOL_MM = 1e-12


def write(tmp_path, text: str, name: str = "part.ngc"):
    path = tmp_path / name
    path.write_text(text)
    return path


def read(tmp_path, text: str, **options):
    return read_gcode(write(tmp_path, text), **options)


def segments(part):
    return [seg for contour in part.contours for seg in contour.segments]


# -- closed-form lengths -------------------------------------------------------------------------

def test_square_of_g1_moves(tmp_path):
    part = read(tmp_path, "G21 G90\nG0 X0 Y0 Z1\nG1 Z-0.05 F100\nG1 X2\nG1 Y2\nG1 X0\nG1 Y0\nG0 Z1\nM2\n")
    assert len(part.contours) == 1
    contour = part.contours[0]
    assert [s.kind for s in contour.segments] == ["line"] * 4
    assert contour.length == pytest.approx(8.0, abs=ATOL_MM)
    assert contour.z_mm == -0.05
    assert contour.closed
    assert part.source == str(tmp_path / "part.ngc")


def test_full_circle_g2_with_i_j(tmp_path):
    part = read(tmp_path, "G0 X1 Y0\nG1 F10 X1\nG2 X1 Y0 I-1 J0\n")
    (arc,) = segments(part)
    assert arc.kind == "arc" and arc.sweep_rad < 0
    np.testing.assert_allclose(arc.center, [0.0, 0.0], atol=ATOL_MM)
    assert part.length == pytest.approx(2 * math.pi * 1.0, abs=1e-12)


def test_full_circle_with_only_i_j_words(tmp_path):
    """LinuxCNC accepts G2 with I/J and no axis words: a full circle back to the start."""
    part = read(tmp_path, "G0 X0.5 Y0\nG3 I0.25 F10\n")
    assert part.length == pytest.approx(2 * math.pi * 0.25, abs=1e-12)


def test_g3_with_r_is_the_short_way(tmp_path):
    # chord 2 on a radius-2 circle: sweep 2 asin(1/2) = pi/3
    part = read(tmp_path, "G0 X0 Y0\nG3 X2 Y0 R2 F10\n")
    (arc,) = segments(part)
    assert arc.sweep_rad > 0
    assert part.length == pytest.approx(2.0 * math.pi / 3.0, abs=1e-12)
    # centre to the left of the chord for G3 with R > 0
    np.testing.assert_allclose(arc.center, [1.0, math.sqrt(3.0)], atol=1e-12)


def test_negative_r_is_more_than_half_a_turn(tmp_path):
    part = read(tmp_path, "G0 X0 Y0\nG2 X2 Y0 R-2 F10\n")
    (arc,) = segments(part)
    assert abs(arc.sweep_rad) == pytest.approx(2 * math.pi - math.pi / 3, abs=1e-12)
    assert part.length == pytest.approx(2.0 * (2 * math.pi - math.pi / 3), abs=1e-12)
    np.testing.assert_allclose(arc.center, [1.0, math.sqrt(3.0)], atol=1e-12)


def test_half_circle_by_r_within_linuxcnc_tolerance(tmp_path):
    # R a hair shorter than half the chord: a half circle (rs274 arc_data_r)
    part = read(tmp_path, "G0 X0 Y0\nG2 X2 Y0 R0.99999 F10\n")
    assert part.length == pytest.approx(math.pi, abs=1e-12)


def test_p2_makes_two_turns(tmp_path):
    part = read(tmp_path, "G0 X1 Y0\nG3 X0 Y1 I-1 J0 P2 F10\n")
    assert part.length == pytest.approx(1.0 * (math.pi / 2 + 2 * math.pi), abs=1e-12)
    part = read(tmp_path, "G0 X1 Y0\nG3 X1 Y0 I-1 P2 F10\n")
    assert part.length == pytest.approx(4 * math.pi, abs=1e-12)


def test_g91_incremental(tmp_path):
    part = read(tmp_path, "G91\nG0 X1 Y1\nG1 X1 F10\nY1\nX-1\nY-1\n")
    pts = [seg.end for seg in segments(part)]
    np.testing.assert_allclose(pts, [[2, 1], [2, 2], [1, 2], [1, 1]], atol=ATOL_MM)
    assert part.length == pytest.approx(4.0, abs=ATOL_MM)
    assert part.contours[0].closed


def test_g91_incremental_arc_end_and_incremental_centre(tmp_path):
    part = read(tmp_path, "G0 X1 Y0\nG91 G3 X-1 Y1 I-1 J0 F10\n")
    (arc,) = segments(part)
    np.testing.assert_allclose(arc.end, [0.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(arc.center, [0.0, 0.0], atol=1e-12)


def test_g90_1_absolute_centres(tmp_path):
    part = read(tmp_path, "G90.1\nG0 X3 Y2\nG3 X2 Y3 I2 J2 F10\nG91.1\nG3 X1 Y2 I0 J-1\n")
    first, second = segments(part)
    np.testing.assert_allclose(first.center, [2.0, 2.0], atol=1e-12)
    np.testing.assert_allclose(second.center, [2.0, 2.0], atol=1e-12)
    assert part.length == pytest.approx(math.pi, abs=1e-12)


def test_g20_inches_become_mm(tmp_path):
    part = read(tmp_path, "G20\nG0 X0 Y0 Z0.1\nG1 Z-0.01 F5\nG1 X1\nG3 X1 Y1 R0.5\nG2 X1 Y2 I0 J0.5\n")
    assert part.length == pytest.approx(25.4 * (1.0 + 2 * math.pi * 0.5 / 2 * 2), abs=1e-12)
    assert part.contours[0].z_mm == pytest.approx(-0.254, abs=1e-15)
    np.testing.assert_allclose(segments(part)[-1].end, [25.4, 50.8], atol=1e-12)


def test_g20_then_g21_in_one_program(tmp_path):
    part = read(tmp_path, "G20 G0 X0 Y0\nG1 X1 F5\nG21\nG1 X30\n")
    lengths = [seg.length for seg in segments(part)]
    assert lengths == pytest.approx([25.4, 30.0 - 25.4], abs=1e-12)


def test_modal_motion_on_axis_only_lines(tmp_path):
    part = read(tmp_path, "G1 X1 F10\nY1\nG2 X2 Y0 I0 J-1\nX1 Y-1 I-1 J0\nG0 X5\nX6\n")
    assert [s.kind for s in segments(part)] == ["line", "line", "arc", "arc"]
    assert part.length == pytest.approx(1 + 1 + 2 * (math.pi / 2), abs=1e-12)


def test_comments_n_numbers_case_and_spaces(tmp_path):
    text = (
        "%\n"
        "(header comment; with a semicolon)\n"
        "n10 g21 g90 (metric) ; trailing\n"
        "N20 G0 x 0 y 0\n"
        "N30 g1 X 1 . 5 F 100 (spaces inside words as LinuxCNC allows)\n"
        "n40 G01 Y+.5\n"
        "/N50 G1 X0   ; block delete is off in rs274: executed\n"
        "   \n"
        "\tN60 M5\n"
        "%\n"
        "G1 X100 (after the closing percent: ignored)\n"
    )
    part = read(tmp_path, text)
    assert part.length == pytest.approx(1.5 + 0.5 + 1.5, abs=1e-12)


def test_codes_without_geometric_effect_are_accepted(tmp_path):
    text = (
        "G17 G21 G40 G49 G54 G64 P0.01 Q0.001 G80 G94 G90 G91.1\n"
        "G61\nG61.1\nG55\nG59.3\nG93\nG95\nG96 S1000\nG97\nG98\nG99\nG8\nG92.1 G92.2\nG94 G64\n"
        "T1 M6\nG43 H1\nM3 S20000\nM8\nG4 P0.5\nM19\nM62 P1\nM100 P1 Q2\n"
        "G0 X0 Y0\nG1 X1 F10\nM9\nM5\nM30\nG1 X5\n"
    )
    part = read(tmp_path, text)
    assert part.length == pytest.approx(1.0, abs=ATOL_MM)


def test_rapids_and_z_changes_separate_contours(tmp_path):
    text = "G0 X0 Y0 Z1\nG1 Z0 F10\nG1 X1\nG1 Y1\nG0 Z1\nG0 X2\nG1 Z-1\nG1 X3\nG1 Z-2\nG1 X4\nG1 Y2\n"
    part = read(tmp_path, text)
    assert [len(c.segments) for c in part.contours] == [2, 1, 2]
    assert [c.z_mm for c in part.contours] == [0.0, -1.0, -2.0]
    assert part.length == pytest.approx(2 + 1 + 2, abs=ATOL_MM)


def test_ramp_and_helix_are_contours_of_their_own_with_a_warning(tmp_path):
    text = "G0 X0 Y0 Z0\nG1 X1 F10\nG1 X2 Z-0.5\nG1 X3\nG2 X3 Y0 I0.5 Z-1\nG1 X4\n"
    with pytest.warns(UserWarning, match=r"2 feed moves change Z together with XY"):
        part = read(tmp_path, text)
    assert [len(c.segments) for c in part.contours] == [1, 1, 1, 1, 1]
    assert [c.z_mm for c in part.contours] == [0.0, -0.5, -0.5, -1.0, -1.0]
    assert part.length == pytest.approx(4 + math.pi, abs=1e-12)


def test_zero_length_feed_moves_are_dropped(tmp_path):
    part = read(tmp_path, "G1 X1 F10\nG1 X1\nX1 Y0\nG1 X2\n")
    assert len(segments(part)) == 2
    assert part.length == pytest.approx(2.0, abs=ATOL_MM)


def test_a_program_without_feed_moves_is_an_error(tmp_path):
    with pytest.raises(ReaderError, match=r"part\.ngc: no contours to cut \(no feed moves in the XY plane\)$"):
        read(tmp_path, "(nothing)\nG0 X1 Y1\nM2\n")


def test_radius_mismatch_within_tolerance_keeps_the_chain_connected(tmp_path):
    # end radius 1.0015 vs start 1: 0.0015 mm < 0.002 mm, accepted (as rs274 does)
    # LinuxCNC moves it as a spiral: the radius runs linearly from 1 to 1.0015 and the arc
    # ends on the programmed end point, where the next move starts
    part = read(tmp_path, "G0 X0 Y0\nG2 X2.0015 Y0 I1 F10\nG1 X3\n")
    arc, line = segments(part)
    assert arc.kind == "spiral"
    assert (arc.start_radius, arc.end_radius) == (1.0, pytest.approx(1.0015, abs=1e-15))
    np.testing.assert_allclose(arc.center, [1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(arc.start, [0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(arc.end, [2.0015, 0.0], atol=1e-15)
    np.testing.assert_allclose(line.start, [2.0015, 0.0], atol=1e-15)
    np.testing.assert_allclose(line.end, [3.0, 0.0], atol=1e-15)
    assert arc.length == pytest.approx(arc.closed_form_length(), abs=1e-12)


# -- rejections: exact file:line prefix ------------------------------------------------------------

REJECTED = [
    # (program, line, message regex)
    ("G0 X0\nO100 sub\n", 2, r"O-words .* not supported"),
    ("G0 X0\nO100 X3\n", 2, r"O-words .* not supported"),  # rs274: "Unknown control command in o word"
    ("G0 X0\nG1 X#1 F10\n", 2, r"parameters and expressions"),
    ("#1 = 5\n", 1, r"parameters and expressions"),
    ("G1 X[1+2] F10\n", 1, r"parameters and expressions"),
    ("G0 X0\nG0 X1\nG41 D1\n", 3, r"D word \(cutter compensation\) is not supported"),
    ("G42\n", 1, r"G42 cutter compensation is not supported"),
    ("G41.1 G1 X1\n", 1, r"G41.1 cutter compensation is not supported"),
    ("G1 X1 F1\nG5 X1 Y1 I1 J0\n", 2, r"G5 needs both P and Q"),
    ("G5.2 X1 Y1\n", 1, r"G5.2 NURBS blocks is not supported"),
    # an arc in the XZ or YZ plane is cut as its XY projection (a helix's too), its words checked
    ("G1 X1 F1\nG18 G2 X2 Z1 J1\n", 2, r"J word on a G2 arc in the XZ plane \(G18\) \(it takes I and K\)"),
    ("G19\nG81 X1 Y1 Z-1 R1 F10\n", 2, r"G81 canned cycle in the YZ plane \(G19\) is not supported"),
    ("G92 X0 Y0\n", 1, r"G92 coordinate offsets is not supported"),
    ("G10 L2 P1 X1\n", 1, r"G10 offset setting is not supported"),
    ("G1 X1 F1 L2\n", 1, r"L word with no canned cycle to use it"),
    ("G0 G28 X1\n", 1, r"G28 and a motion code on one line both use the axis words"),
    ("G1 X1 F1\nG53 G2 X1 I1\n", 2, r"G53 \(machine coordinates\) with G2: only G0 and G1 move in G53"),
    ("G91 G81 X1 Y1 Z-1 R1 F10\n", 1, r"G81 canned cycle in incremental distance mode \(G91\) is not supported"),
    ("G81 X1 Y1 Z-1 F10\n", 1, r"G81 canned cycle needs an R word \(retract plane\)"),
    ("G83 X1 Y1 R1 Q0.5 F10\n", 1, r"G83 canned cycle needs an Z word \(hole bottom\)"),
    ("G81 X1 Y1 Z-1 R1\n", 1, r"G81 canned cycle with zero feed rate"),
    ("G81 X1 Y1 Z-1 R1 F10\n", None, r"no contours to cut \(only drilling cycles \(1 drill point\)\)"),
    ("G1 X1 F-10\n", 1, r"negative F word F-10"),
    ("G1 X1\n", 1, r"G1 with zero feed rate \(no F word yet, or F0\)"),
    ("G1 X1 F10\nF0\nG2 X1 I1\n", 3, r"G2 with zero feed rate"),
    ("G93 G1 X1 F10\nX2\n", 2, r"G1 in inverse time mode \(G93\) needs a positive F word on its line"),
    ("G38.2 Z-1 F10\n", 1, r"G38.2 probing is not supported"),
    ("G43.1 Z1\n", 1, r"G43.1 dynamic tool length offset is not supported"),
    ("G1 X1 A10 F10\n", 1, r"A axis is not supported"),
    ("M72\n", 1, r"M72 \(restore modal state\) is not supported"),
    ("M98 P100\n", 1, r"unknown M code M98"),
    ("G1.5 X1\n", 1, r"unknown G code G1.5"),
    ("G7\n", 1, r"G7 lathe diameter mode is not supported"),
    ("G12 X1\n", 1, r"unknown G code G12"),
    ("G1.55 X1\n", 1, r"malformed G code"),
    ("G0 G1 X1\n", 1, r"two G codes from the motion group on one line: G0 and G1"),
    ("G20 G21\n", 1, r"two G codes from the units group"),
    ("G1 X1 X2 F1\n", 1, r"multiple X words on one line"),
    ("G1 X1 N5\n", 1, r"N word \(line number\) must come first"),
    ("G1 X F10\n", 1, r"malformed word 'XF10'"),
    ("G1 X1..2\n", 1, r"malformed word"),
    ("G1 X1e5\n", 1, r"E word is not supported"),
    ("G1 Xnan\n", 1, r"malformed word"),
    ("G1 X-inf\n", 1, r"malformed word"),
    ("G1 X1 $\n", 1, r"malformed word: expected a letter at '\$'"),
    ("G1 X" + "9" * 400 + "\n", 1, r"number out of range"),
    ("G1 X1e308\n", 1, r"E word"),
    ("G1 X99999999 F10\n", 1, r"X coordinate 99999999 mm is out of range"),
    ("G20\nG1 Y50000 F10\n", 2, r"Y coordinate 1270000 mm is out of range"),
    ("G1 X1 (unclosed\n", 1, r"unclosed, unopened or nested comment"),
    ("G1 X1 (a (nested) comment)\n", 1, r"unclosed, unopened or nested comment"),
    ("G1 X1 )\n", 1, r"unclosed, unopened"),
    ("X1\n", 1, r"axis words without a motion mode"),
    ("G80 X1\n", 1, r"axis words with G80"),
    ("G1 X1 F1\nG80\nY1\n", 3, r"axis words without a motion mode"),
    ("G1 X1 F1 P2\n", 1, r"P word with no G2 G3 G4 G5 G64"),
    ("G1 X1 F1 Q2\n", 1, r"Q word with no G5 G64"),
    ("G1 X1 F1 R2\n", 1, r"R word with no G2 or G3"),
    ("G1 X1 F1 I2\n", 1, r"I word with no G2 or G3"),
    ("G4\n", 1, r"G4 dwell needs a P word"),
    ("G1 X1 F10\nG2 X3 Y0\n", 2, r"G2 arc needs I/J \(centre\) or R \(radius\)"),
    ("G1 X1 F10\nG2 X3 R1 I1\n", 2, r"G2 mixes R and I/J"),
    ("G1 X1 F10\nG3 X1 R1\n", 2, r"G3 R arc ends where it starts"),
    ("G1 X1 F10\nG2 X1.5 R0.2\n", 2, r"G2 arc radius R0.2 is too small to reach the end point \(half the chord is 0.25 mm\)"),
    ("G20 G1 X1 F10\nG2 X3 R0.9999\n", 2, r"G2 arc radius R0.9999 is too small .*1 in\)"),
    ("G1 X1 F10\nG2 X1 Y0.0005 I0.00001\n", 2, r"G2 arc has zero radius"),
    ("G1 X1 F10\nG2 X1 I1 P2.5\n", 2, r"G2 P \(turns\) must be an integer, got 2.5"),
    ("G1 X1 F10\nG3 X1 I1 P0\n", 2, r"G3 P \(turns\) must be 1 or greater, got 0"),
    ("G90.1 G1 X1 F10\nG2 X1 J0\n", 2, r"I word missing in G2 arc with absolute centre"),
    # end radius 0.9 vs start 1.0: the example message
    ("G0 X0 Y0\nG1 F10 X0\n(x)\n\nG2 X1.9 Y0 I1 J0\n", 5,
     r"G2 arc radius differs at end by 0\.1 mm \(start 1, end 0\.9; allowed 0\.002 mm or 0\.1%\)"),
    # 0.003 mm and 0.3 %: over both limits
    ("G0 X0 Y0\nG3 X2.003 Y0 I1 F1\n", 2, r"G3 arc radius differs at end by 0\.003 mm"),
    # 0.0003 in on a 1 in radius: over 0.0002 in and 0.03 % < 0.1 %: accepted; on 0.1 in rejected
    ("G20 G0 X0 Y0\nG3 X0.2003 Y0 I0.1 F1\n", 2, r"G3 arc radius differs at end by 0\.0003 in"),
]


@pytest.mark.parametrize("program, line, message", REJECTED, ids=[r[0].splitlines()[-1][:30] for r in REJECTED])
def test_rejections_name_file_and_line(tmp_path, program, line, message):
    path = write(tmp_path, program)
    where = f"{path}:{line}: " if line is not None else f"{path}: "
    with pytest.raises(ReaderError, match=re.escape(where) + message) as info:
        read_gcode(path)
    assert info.value.line == line and info.value.path == str(path)


def test_radius_mismatch_rules_like_linuxcnc(tmp_path):
    # 0.0003 in on a 1 in radius: above abs tolerance but only 0.03 % -> accepted
    # (a spiral from 1 to 1.0003 in: π times the mean radius, to ~(dr / r)² relative)
    part = read(tmp_path, "G20 G0 X0 Y0\nG3 X2.0003 Y0 I1 F1\n")
    assert part.length == pytest.approx(25.4 * math.pi * 1.00015, rel=1e-7)
    # 0.15 mm on a 200 mm radius: 0.075 % but < 100 x 0.002 mm -> accepted; 0.25 mm -> rejected
    read(tmp_path, "G0 X0 Y0\nG3 X400.15 Y0 I200 F1\n")
    with pytest.raises(ReaderError, match=r"differs at end by 0\.25 mm"):
        read(tmp_path, "G0 X0 Y0\nG3 X400.25 Y0 I200 F1\n")


def test_missing_file_names_the_path(tmp_path):
    path = tmp_path / "nope.ngc"
    with pytest.raises(ReaderError, match=re.escape(f"G-code file not found: {path}")):
        read_gcode(path)
    with pytest.raises(ReaderError, match=r"is a directory"):
        read_gcode(tmp_path)


def test_unreadable_file_names_the_path(tmp_path):
    path = write(tmp_path, "G1 X1\n")
    path.chmod(0)
    try:
        try:
            open(path).close()
        except PermissionError:
            with pytest.raises(ReaderError, match=re.escape(f"cannot read G-code file {path}")):
                read_gcode(path)
        else:
            pytest.skip("running as a user who can read anything")
    finally:
        path.chmod(0o644)


@pytest.mark.parametrize("options, message", [
    ({"fit_tolerance_mm": 0.0}, r"fit_tolerance_mm must be None or finite and > 0, got 0.0"),
    ({"fit_tolerance_mm": float("nan")}, r"fit_tolerance_mm"),
    ({"corner_angle_deg": 0.0}, r"corner_angle_deg must be in \(0, 180\], got 0.0"),
])
def test_bad_options(tmp_path, options, message):
    with pytest.raises(ReaderError, match=message):
        read(tmp_path, "G1 X1\n", **options)


# -- spline fitting ----------------------------------------------------------------------------------

def circle_program(n_facets: int, radius: float = 1.0) -> tuple[str, np.ndarray]:
    angles = np.linspace(0.0, 2 * np.pi, n_facets + 1)
    vertices = radius * np.column_stack([np.cos(angles), np.sin(angles)])
    vertices[-1] = vertices[0]
    lines = [f"G0 X{vertices[0, 0]:.10f} Y{vertices[0, 1]:.10f}", "G1 F100"]
    lines += [f"X{x:.10f} Y{y:.10f}" for x, y in vertices[1:]]
    return "\n".join(lines) + "\n", np.round(vertices, 10)


def naive_polyline_distance(points: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    """Distance of each point to the polyline, every point against every edge (slow reference)."""
    a, b = vertices[:-1], vertices[1:]
    ab = b - a
    t = np.clip(((points[:, None, :] - a) * ab).sum(-1) / (ab * ab).sum(-1), 0.0, 1.0)
    foot = a + t[..., None] * ab
    return np.linalg.norm(points[:, None, :] - foot, axis=-1).min(axis=1)


def naive_spline_distance(points: np.ndarray, spline, n: int = 200_000) -> np.ndarray:
    """Distance of each point to the spline, by brute force over n spline samples at even s."""
    samples = spline.point(np.linspace(0.0, spline.length, n))
    out = np.empty(len(points))
    for i, p in enumerate(points):
        out[i] = np.hypot(*(samples - p).T).min()
    return out


def test_fitted_circle_facets_stay_within_tolerance(tmp_path):
    tolerance = 1e-4
    program, vertices = circle_program(200)
    polyline_length = float(np.hypot(*np.diff(vertices, axis=0).T).sum())
    part = read(tmp_path, program, fit_tolerance_mm=tolerance)
    segs = segments(part)
    assert all(s.kind == "spline" for s in segs)
    pieces = sum(len(np.unique(s.knots)) - 1 for s in segs)
    assert pieces < 200
    # vertices and edge midpoints -> spline, by brute force
    mids = 0.5 * (vertices[:-1] + vertices[1:])
    queries = np.vstack([vertices, mids])
    dist = np.min([naive_spline_distance(queries, s) for s in segs], axis=0)
    assert dist.max() <= tolerance + 1e-9
    # spline -> polyline
    for spline in segs:
        samples = spline.point(np.linspace(0.0, spline.length, 5000))
        assert naive_polyline_distance(samples, vertices).max() <= tolerance + 1e-9
    # ends exact, contour still closed
    np.testing.assert_allclose(segs[0].start, vertices[0], atol=1e-12)
    np.testing.assert_allclose(segs[-1].end, vertices[-1], atol=1e-12)
    assert part.contours[0].closed
    # length: between the polyline's and the circle's, within the tolerance band
    assert abs(part.length - polyline_length) <= 2 * math.pi * tolerance
    assert part.length < 2 * math.pi


def arc_facets(start, heading_rad: float, radius: float, turn_rad: float, n: int) -> np.ndarray:
    """n + 1 vertices of n facets along a left-turning arc leaving ``start`` at ``heading_rad``."""
    phi = np.linspace(0.0, turn_rad, n + 1)
    local = np.column_stack([radius * np.sin(phi), radius * (1.0 - np.cos(phi))])
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    return np.asarray(start) + local @ np.array([[c, s], [-s, c]])


def test_sharp_corner_between_two_runs_is_kept(tmp_path):
    # two smooth runs (80 facets each, sagitta 4e-5 mm) meeting at a corner turning by 90 degrees
    first = arc_facets((0.0, 0.0), 0.0, 2.0, math.pi / 3, 80)
    corner = first[-1]
    second = arc_facets(corner, math.pi / 3 + math.pi / 2, 2.0, math.pi / 3, 80)
    vertices = np.round(np.vstack([first, second[1:]]), 10)
    program = "G0 X0 Y0\nG1 F10\n" + "\n".join(f"X{x:.10f} Y{y:.10f}" for x, y in vertices[1:]) + "\n"
    part = read(tmp_path, program, fit_tolerance_mm=1e-4)
    segs = segments(part)
    assert [s.kind for s in segs] == ["spline", "spline"]
    np.testing.assert_allclose(segs[0].end, vertices[80], atol=1e-12)
    np.testing.assert_allclose(segs[1].start, segs[0].end, atol=1e-15)
    t_in, t_out = segs[0].tangent(segs[0].length), segs[1].tangent(0.0)
    turn = math.degrees(math.atan2(t_in[0] * t_out[1] - t_in[1] * t_out[0], float(t_in @ t_out)))
    assert turn == pytest.approx(90.0, abs=1.0)  # the intended corner (facets turn 90.75 there)


def test_short_runs_and_arcs_stay_as_they_are(tmp_path):
    program = "G0 X0 Y0\nG1 F10 X1 Y0.01\nX2 Y0.03\nX3 Y0.06\nG2 X5 Y0.06 R1\nG1 X6\n"
    part = read(tmp_path, program, fit_tolerance_mm=1e-3)
    assert [s.kind for s in segments(part)] == ["line", "line", "line", "arc", "line"]


def test_fit_refuses_where_the_tolerance_cannot_be_met(tmp_path):
    # a coarse 12-gon cannot be a smooth curve within 1e-5 of every facet and corner
    program, _ = circle_program(12)
    part = read(tmp_path, program, fit_tolerance_mm=1e-5, corner_angle_deg=45.0)
    assert all(s.kind == "line" for s in segments(part))
    assert len(segments(part)) == 12


def test_no_fitting_without_a_tolerance(tmp_path):
    program, _ = circle_program(200)
    part = read(tmp_path, program)
    assert len(segments(part)) == 200 and all(s.kind == "line" for s in segments(part))


# -- properties --------------------------------------------------------------------------------------

# Points of integer circles (Pythagorean triples) keep start and end radius exactly equal.
_PYTHAGOREAN = [(5, 0), (4, 3), (3, 4), (0, 5), (-3, 4), (-4, 3), (-5, 0), (-4, -3), (-3, -4),
                (0, -5), (3, -4), (4, -3)]


@st.composite
def valid_programs(draw):
    """(program text, expected XY feed length in mm) with an independent length computation."""
    unit = draw(st.sampled_from(["G21", "G20"]))
    scale = 25.4 if unit == "G20" else 1.0
    grid = draw(st.sampled_from([0.25, 0.5, 1.0, 2.0]))
    x, y = 0, 0
    lines, length = [f"{unit} G90 G17 F100"], 0.0
    for _ in range(draw(st.integers(1, 12))):
        kind = draw(st.sampled_from(["G0", "G1", "G2", "G3", "G2R", "G3R", "Z"]))
        if kind == "Z":
            lines.append(f"G1 Z{draw(st.integers(-3, 3)) * grid}")
        elif kind in ("G0", "G1"):
            nx, ny = draw(st.integers(-6, 6)), draw(st.integers(-6, 6))
            lines.append(f"{kind} X{nx * grid} Y{ny * grid}")
            if kind == "G1":
                length += math.hypot(nx - x, ny - y) * grid * scale
            x, y = nx, ny
        else:
            k0 = draw(st.integers(0, 11))
            k1 = draw(st.integers(0, 11))
            sx, sy = _PYTHAGOREAN[k0]
            ex, ey = _PYTHAGOREAN[k1]
            cx, cy = x - sx, y - sy  # centre so that the current point is at angle k0
            nx, ny = cx + ex, cy + ey
            a0, a1 = math.atan2(sy, sx), math.atan2(ey, ex)
            cw = kind.startswith("G2")
            span = ((a0 - a1) if cw else (a1 - a0)) % (2 * math.pi)
            if kind.endswith("R"):
                if k0 == k1:
                    continue  # R arcs cannot be full circles
                radius = 5 if span <= math.pi + 1e-12 else -5
                if abs(span - math.pi) < 1e-12:
                    radius = 5
                lines.append(f"{kind[:2]} X{nx * grid} Y{ny * grid} R{radius * grid}")
            else:
                turns = draw(st.integers(1, 2))
                if k0 == k1:
                    span = 2 * math.pi
                span += 2 * math.pi * (turns - 1)
                lines.append(f"{kind} X{nx * grid} Y{ny * grid} I{-sx * grid} J{-sy * grid} P{turns}")
            length += 5 * grid * scale * span
            x, y = nx, ny
    lines.append("M2")
    return "\n".join(lines) + "\n", length


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(valid_programs())
def test_valid_random_programs_read_with_the_independent_length(tmp_path, case):
    program, expected_mm = case
    if expected_mm == 0.0:
        with pytest.raises(ReaderError, match=r"no contours to cut"):
            read(tmp_path, program)
        return
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        part = read(tmp_path, program)
    assert part.length == pytest.approx(expected_mm, rel=1e-12, abs=1e-9)
    for contour in part.contours:
        for a, b in zip(contour.segments[:-1], contour.segments[1:]):
            np.testing.assert_allclose(a.end, b.start, atol=1e-9)


_WORDS = st.sampled_from(list("GXYZIJKRPFNMSTHOQ")) .flatmap(
    lambda letter: st.one_of(
        st.integers(-50, 100).map(str),
        st.floats(-1e3, 1e3, allow_nan=False).map(lambda v: f"{v:.4f}"),
        st.sampled_from(["", ".", "-.", "1e3", "0.0", "#1", "[1]", "nan", "90.1", "2.5"]),
    ).map(lambda number: letter + number)
)
_NOISE = st.sampled_from([" ", "(c)", ";x", "(", ")", "%", "/", "\t", "é"])
_LINES = st.lists(st.one_of(_WORDS, _NOISE), max_size=8).map("".join)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(_LINES, max_size=12))
def test_random_programs_raise_nothing_but_reader_error(tmp_path, lines):
    path = write(tmp_path, "\n".join(lines) + "\n")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            part = read_gcode(path)
        except ReaderError as exc:
            assert str(exc).startswith(f"{path}:")
            assert isinstance(exc, PostprocError)
            return
    assert part.length >= 0.0


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.integers(5, 60), st.floats(0.05, 5.0), st.floats(1e-5, 1e-2), st.floats(0.0, 2 * math.pi))
def test_fitted_arcs_of_facets_stay_within_tolerance(tmp_path, n, radius, tolerance, phase):
    angles = phase + np.linspace(0.0, np.pi, n + 1)
    vertices = np.round(radius * np.column_stack([np.cos(angles), np.sin(angles)]), 10)
    program = f"G0 X{vertices[0, 0]:.10f} Y{vertices[0, 1]:.10f}\nG1 F10\n"
    program += "\n".join(f"X{x:.10f} Y{y:.10f}" for x, y in vertices[1:]) + "\n"
    part = read(tmp_path, program, fit_tolerance_mm=tolerance, corner_angle_deg=60.0)
    segs = segments(part)
    np.testing.assert_allclose(segs[0].start, vertices[0], atol=1e-12)
    np.testing.assert_allclose(segs[-1].end, vertices[-1], atol=1e-12)
    for spline in (s for s in segs if s.kind == "spline"):
        samples = spline.point(np.linspace(0.0, spline.length, 4000))
        assert naive_polyline_distance(samples, vertices).max() <= tolerance * (1 + 1e-6)
    for spline in (s for s in segs if s.kind == "spline"):
        first = int(np.argmin(np.hypot(*(vertices - spline.start).T)))
        last = int(np.argmin(np.hypot(*(vertices - spline.end).T)))
        inside = vertices[first : last + 1]
        assert len(inside) >= 5
        assert naive_spline_distance(inside, spline, 20_000).max() <= tolerance * (1 + 1e-3)
