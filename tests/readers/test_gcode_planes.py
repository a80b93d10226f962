"""Arcs in the XZ (G18) and YZ (G19) planes, read by the built-in reader as their XY
projection: straight lines along X (G18) or Y (G19), split where the arc turns back, each a
contour of its own at the Z where it ends; an arc that also moves Y (G18) or X (G19), a
helix, as its curved projection, one contour of its own. Checked against closed forms, a
dense sampling of the arc as LinuxCNC moves it (a slow reference), and rs274's own moves."""

from __future__ import annotations

import math
import shutil
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.special import ellipeinc

from postproc.errors import ReaderError
from postproc.readers.gcode import read_gcode

HERE = Path(__file__).resolve().parent


def read(tmp_path, text: str, name: str = "part.ngc"):
    path = tmp_path / name
    path.write_text(text)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        part = read_gcode(path)
    return part, [str(w.message).split(": ", 1)[1] for w in caught]


def ends(part):
    """(start, end, z) of every contour, each one line."""
    assert all(len(c.segments) == 1 and c.segments[0].kind == "line" for c in part.contours)
    return [(c.segments[0].start.tolist(), c.segments[0].end.tolist(), c.z_mm) for c in part.contours]


def sampled_projection(first_start, second_start, centre, end, clockwise, turns=1, samples=200_000):
    """The arc in its plane's (first, second) coordinates, radius linear in the angle from
    its start radius to its end radius (LinuxCNC's motion), sampled densely: its points."""
    start = np.array([first_start, second_start], dtype=float)
    centre, end = np.asarray(centre, dtype=float), np.asarray(end, dtype=float)
    r0, r1 = np.hypot(*(start - centre)), np.hypot(*(end - centre))
    a0, a1 = math.atan2(*(start - centre)[::-1]), math.atan2(*(end - centre)[::-1])
    span = 2 * math.pi if np.hypot(*(end - start)) < 1e-12 else ((a0 - a1) if clockwise else (a1 - a0)) % (2 * math.pi)
    sweep = (span + 2 * math.pi * (turns - 1)) * (-1 if clockwise else 1)
    t = np.linspace(0.0, 1.0, samples + 1)
    r, a = r0 + (r1 - r0) * t, a0 + sweep * t
    return np.stack([centre[0] + r * np.cos(a), centre[1] + r * np.sin(a)], axis=1)


@pytest.mark.parametrize("motion, first_extreme", [("G2", 1 + math.sqrt(2)), ("G3", 1 - math.sqrt(2))])
def test_g18_full_circles_turn_back_at_their_x_extremes(tmp_path, motion, first_extreme):
    # from X0 Z0 about X1 Z1 (radius √2), two full turns: X runs between 1 ± √2
    part, messages = read(tmp_path, f"G21 G18 G0 X0 Y5 Z0\n{motion} X0 Z0 I1 K1 P2 F100\nM2\n")
    assert messages == ["1 arc in the XZ or YZ plane (G18/G19) cut as its XY projection (first at line 2): straight "
                        "lines along X or Y, split where the arc turns back, each a contour of its own"]
    other = 2 - first_extreme
    xs = [0.0, first_extreme, other, first_extreme, other, 0.0]
    expected = [([a, 5.0], [b, 5.0]) for a, b in zip(xs, xs[1:])]
    got = ends(part)
    np.testing.assert_allclose([g[0] + g[1] for g in got], [e[0] + e[1] for e in expected], rtol=0, atol=1e-12)
    # each piece at the Z where it ends: the centre's Z at the extremes, 0 at the end
    np.testing.assert_allclose([g[2] for g in got], [1, 1, 1, 1, 0], rtol=0, atol=1e-12)
    assert part.length == pytest.approx(8 * math.sqrt(2), abs=1e-12)


def test_g19_r_arcs_the_long_way_and_inches(tmp_path):
    # G19: (Y, Z); R -1 takes the longer way from Y0 Z0 to Y1 Z1 (three quarters of a turn)
    text = "G20 G19 G0 X2 Y0 Z0\nG3 Y1 Z1 R-1 F10\nG2 Y0 Z0 R1\nM2\n"
    part, _ = read(tmp_path, text)
    # the same arcs sampled independently (inches → mm): the XY polyline's length
    mm = 25.4
    # G3 R-1 from (Y0, Z0) to (Y1, Z1): the centre (Y1, Z0) or (Y0, Z1); counter-clockwise
    # in (Y, Z) the long way (270°) is about (Y1, Z0), from 180° through 270° and 0° to 90°;
    # G2 R1 back to (Y0, Z0) the short way (90°) is about (Y0, Z1), clockwise from 0° to −90°
    long_way = sampled_projection(0, 0, (1, 0), (1, 1), clockwise=False) * mm
    short_way = sampled_projection(1, 1, (0, 1), (0, 0), clockwise=True) * mm
    reference = sum(float(np.sum(np.abs(np.diff(p[:, 0])))) for p in (long_way, short_way))
    assert part.length == pytest.approx(reference, abs=1e-6)
    # the long way turns back at Y 2 (its centre's Y plus the radius): 2 + 1 inches, then 1
    assert part.length == pytest.approx(4 * mm, abs=1e-9)
    assert [c.segments[0].end[1] for c in part.contours] == pytest.approx([2 * mm, mm, 0.0], abs=1e-9)
    assert all(c.segments[0].start[0] == c.segments[0].end[0] == 2 * mm for c in part.contours)


def test_g18_spiral_arc_turns_back_where_its_radius_says(tmp_path):
    # the end radius 1.5 µm longer than the start radius (within LinuxCNC's tolerance): the
    # radius runs linearly with the angle, so the X extremes move off the circle's
    text = "G21 G18 G0 X0 Y0 Z0\nG2 X10.0015 Z0 I5 K0 F100\nG3 X0 Z0 I-5.00075 K0\nM2\n"
    part, _ = read(tmp_path, text)
    reference = 0.0
    for points in (sampled_projection(0, 0, (0, 5), (0, 10.0015), clockwise=True),
                   sampled_projection(0, 10.0015, (0, 10.0015 - 5.00075), (0, 0), clockwise=False)):
        reference += float(np.sum(np.abs(np.diff(points[:, 1]))))  # X is the second coordinate
    assert part.length == pytest.approx(reference, abs=1e-8)
    # the growing radius first moves X back (dX/dt = r' sin θ at the start, θ = −90°), by
    # (r1 − r0)² / (2 π r0)-ish: a 23 nm turn-back, then X up to 10.0015; the circle back
    (back, up, down) = part.contours
    assert back.segments[0].end[0] == pytest.approx(-2.28e-8, rel=0.01)
    assert up.segments[0].end[0] == down.segments[0].start[0] == 10.0015
    assert part.length == pytest.approx(2 * 10.0015 + 2 * 2.28e-8, abs=1e-9)


@pytest.mark.parametrize("text, line, message", [
    ("G19 G1 X1 F10\nG3 Y1 Z1 I0.5 K0.5\n", 2, "I word on a G3 arc in the YZ plane (G19) (it takes J and K)"),
    ("G18 G1 X1 F10\nG2 X2 Z1 R1 I1\n", 2, "G2 mixes R and I/K arc formats"),
    ("G18 G1 X1 F10\nG2 X2 Z1\n", 2, "G2 arc in the XZ plane (G18) needs I/K (centre) or R (radius) words"),
    ("G18 G90.1 G1 X1 F10\nG2 X2 Z0 I1.5\n", 2, "K word missing in G2 arc with absolute centre (G90.1)"),
    ("G21 G18 G1 X1 F10\nG2 X3.1 Z0 I1 K0\n", 2, "G2 arc radius differs at end by 0.1 mm (start 1, end 1.1; allowed "
                                                  "0.002 mm or 0.1%)"),
    ("G18 G0 X0 Z0\nG2 X2 Z0 I1 K0\n", 2, "G2 with zero feed rate (no F word yet, or F0)"),
])
def test_refused_plane_arcs_name_the_line(tmp_path, text, line, message):
    path = tmp_path / "part.ngc"
    path.write_text(text + "M2\n")
    with pytest.raises(ReaderError) as error:
        read_gcode(path)
    assert str(error.value) == f"{path}:{line}: {message}"


def _rs274_length(tmp_path) -> tuple[float, float]:
    """(the XY projection's length of what rs274 moves for tmp_path/part.ngc, its rounding
    bound): test_realworld's dense sampling of rs274's printed moves."""
    if shutil.which("rs274") is None:
        pytest.skip("rs274 not installed")
    sys.path.insert(0, str(HERE))
    try:
        from test_realworld import _rs274_xy_projection
    finally:
        sys.path.remove(str(HERE))
    return _rs274_xy_projection(tmp_path / "part.ngc", tmp_path, samples=65536)


def test_plane_arcs_against_rs274(tmp_path):
    text = ("G21 G0 X1 Y2 Z3\nG18 G2 X4 Z1 R2.5 F100\nG3 X1 Z3 R-2.5\nG2 I1.5 K0.5 P3\nG19 G0 Y0 Z0\n"
            "G3 Y2 Z2 J1 K1\nG2 Y0 Z0 R-1.5\nG17 G1 X3 Y3\nG18 G90.1 G3 X5 Z4 I4 K2\nM2\n")
    part, _ = read(tmp_path, text)
    expected, bound = _rs274_length(tmp_path)
    assert abs(part.length - expected) <= bound, (part.length, expected, bound)
    assert bound < 0.01 and part.length > 40  # the bound is small against the path


HELIX_WARNING = ("{n} helices along Y or X (G18/G19 arcs that also move Y or X) cut as their XY projection (first at "
                 "line {line}): a curve, each a contour of its own at the Z where it ends")


def test_g18_helix_is_its_exact_projection_an_elliptic_integral(tmp_path):
    # G18 G3 from X3 Z0 about (X1, Z0), r = 2, in the plane's (Z, X): a quarter turn, θ from
    # π/2 to π, Y 1 -> 4; then G2 about (X1, Z0) three quarters back, θ from π to −π/2, Y 4 -> 2
    part, messages = read(tmp_path, "G21 G0 X3 Y1 Z0\nG18 G3 X1 Y4 Z-2 I-2 K0 F100\nG2 X-1 Y2 Z0 I0 K2\nM2\n")
    assert messages == [HELIX_WARNING.format(n=2, line=2)]
    assert [[s.kind for s in c.segments] for c in part.contours] == [["helix"], ["helix"]]
    first, second = (c.segments[0] for c in part.contours)
    assert [c.z_mm for c in part.contours] == [-2.0, 0.0]
    np.testing.assert_allclose([first.start, first.end, second.start, second.end],
                               [[3, 1], [1, 4], [1, 4], [-1, 2]], rtol=0, atol=1e-15)
    # X = 1 + r sin θ, Y linear in θ: |C'(t)|² = ΔY² + r²w² cos²θ, so L = √(ΔY² + r²w²)
    # (E(θ1 | m) − E(θ0 | m)) / w with m = r²w² / (ΔY² + r²w²)
    for segment, dy, theta0, sweep in ((first, 3.0, math.pi / 2, math.pi / 2), (second, -2.0, math.pi, -1.5 * math.pi)):
        b = 2.0 * sweep
        m = b * b / (dy * dy + b * b)
        closed = math.hypot(dy, b) * (ellipeinc(theta0 + sweep, m) - ellipeinc(theta0, m)) / sweep
        assert segment.length == pytest.approx(closed, rel=1e-13)
    # the curve itself: X(s) and Y(s) at the curve's own points, on the helix's formulas
    s = np.linspace(0.0, first.length, 9)
    points = first.point(s)
    theta = math.pi / 2 + (points[:, 1] - 1.0) / 3.0 * (math.pi / 2)  # Y linear in θ
    np.testing.assert_allclose(points[:, 0], 1.0 + 2.0 * np.sin(theta), rtol=0, atol=1e-13)
    # the second turns back in X at θ = π/2 (X = 3): smooth there, its curvature the
    # closed form r w² cos θ… at cos θ = 0: |κ| = r w² / ΔY² (the speed is |ΔY| there)
    turn = second.arc_length_at(1.0 / 3.0)
    np.testing.assert_allclose(second.point(turn), [3.0, 4.0 - 2.0 / 3.0], rtol=0, atol=1e-13)
    assert abs(second.curvature(turn)) == pytest.approx(2.0 * (1.5 * math.pi) ** 2 / 4.0, rel=1e-12)


def test_g19_spiral_helix_with_turns_against_a_dense_sampling(tmp_path):
    # G19 (Y, Z): from Y2 Z0 about (Y0, Z0) clockwise to Y0 Z2.001, the end radius 2.001
    # (within LinuxCNC's tolerance), two turns more, X 0 -> -3
    part, messages = read(tmp_path, "G21 G0 X0 Y2 Z0\nG19 G2 X-3 Y0 Z2.001 J-2 K0 P3 F100\nM2\n")
    assert messages == [HELIX_WARNING.format(n=1, line=2).replace("helices", "helix").replace("their", "its")]
    (helix,) = part.contours[0].segments
    points = sampled_projection(2.0, 0.0, (0.0, 0.0), (0.0, 2.001), clockwise=True, turns=3)  # (Y, Z)
    t = np.linspace(0.0, 1.0, len(points))
    xy = np.column_stack([-3.0 * t, points[:, 0]])
    reference = float(np.sum(np.hypot(*np.diff(xy, axis=0).T)))
    assert helix.length == pytest.approx(reference, rel=1e-9)
    np.testing.assert_allclose(helix.end, [-3.0, 0.0], rtol=0, atol=1e-14)
    assert part.contours[0].z_mm == 2.001
    np.testing.assert_allclose(helix.reversed().length, helix.length, rtol=1e-14)


def test_plane_helices_against_rs274(tmp_path):
    text = ("G21 G0 X1 Y2 Z3\nG18 G2 X4 Y3 Z1 R2.5 F100\nG3 X1 Y5 Z3 R-2.5\nG2 Y1 I1.5 K0.5 P3\nG19 G0 Y0 Z0\n"
            "G3 X3 Y2 Z2 J1 K1\nG2 X0 Y0 Z0 R-1.5\nG17 G1 X3 Y3\nG18 G90.1 G3 X5 Y4 Z4 I4 K2\nM2\n")
    part, messages = read(tmp_path, text)
    assert messages == [HELIX_WARNING.format(n=6, line=2)]
    expected, bound = _rs274_length(tmp_path)
    assert abs(part.length - expected) <= bound, (part.length, expected, bound)
    assert bound < 0.01 and part.length > 40
