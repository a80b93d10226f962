"""Arcs in the XZ (G18) and YZ (G19) planes, read by the built-in reader as their XY
projection: straight lines along X (G18) or Y (G19), split where the arc turns back, each a
contour of its own at the Z where it ends. Checked against closed forms, a dense sampling
of the arc as LinuxCNC moves it (a slow reference), and rs274's own moves."""

from __future__ import annotations

import math
import shutil
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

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
    ("G18 G1 X1 F10\nG2 X2 Y1 Z1 I0.5 K0.5\n", 2, "G2 arc in the XZ plane (G18) that also moves Y (a helix along Y: its XY "
                                                   "projection is not a line) is not supported"),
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


def test_plane_arcs_against_rs274(tmp_path):
    if shutil.which("rs274") is None:
        pytest.skip("rs274 not installed")
    sys.path.insert(0, str(HERE))
    try:
        from test_realworld import _rs274_xy_projection
    finally:
        sys.path.remove(str(HERE))
    text = ("G21 G0 X1 Y2 Z3\nG18 G2 X4 Z1 R2.5 F100\nG3 X1 Z3 R-2.5\nG2 I1.5 K0.5 P3\nG19 G0 Y0 Z0\n"
            "G3 Y2 Z2 J1 K1\nG2 Y0 Z0 R-1.5\nG17 G1 X3 Y3\nG18 G90.1 G3 X5 Z4 I4 K2\nM2\n")
    part, _ = read(tmp_path, text)
    expected, bound = _rs274_xy_projection(tmp_path / "part.ngc", tmp_path, samples=65536)
    assert abs(part.length - expected) <= bound, (part.length, expected, bound)
    assert bound < 0.01 and part.length > 40  # the bound is small against the path
