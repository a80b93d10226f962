"""G5 (cubic) and G5.1 (quadratic) spline blocks: one Bézier piece each, the curve the block
describes, read by the built-in reader from its words and by LinuxCNC's front end from its
interpreter's preview samples (recovered and verified). Checked against the quadratic
Bézier's closed-form length, an independent quadrature of the cubic, LinuxCNC's own
interpreter (both front ends give the same part) and LinuxCNC's `systems.ngc`."""

from __future__ import annotations

import math
import re
import shutil
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad

from postproc.errors import ReaderError
from postproc.readers.gcode import read_gcode
from postproc.readers.linuxcnc import available as linuxcnc_available

NCFILES = Path("/usr/share/linuxcnc/ncfiles")
HERE = Path(__file__).resolve().parent


def _assert_same_part(a, b) -> None:
    """test_linuxcnc's comparison of two parts (segment by segment, to 1e-9 mm)."""
    import importlib

    sys.path.insert(0, str(HERE))
    try:
        importlib.import_module("test_linuxcnc").assert_same_part(a, b)
    finally:
        sys.path.remove(str(HERE))


def read(tmp_path, text: str, interpreter: str = "builtin"):
    path = tmp_path / "part.ngc"
    path.write_text(text)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if interpreter == "builtin":
            part = read_gcode(path)
        else:
            from postproc.readers.linuxcnc import read_gcode_linuxcnc

            part = read_gcode_linuxcnc(path)
    return part, [str(w.message) for w in caught]


def quadratic_bezier_length(p0, p1, p2) -> float:
    """∫₀¹ |B'(t)| dt in closed form: B'(t) = 2 (A t + B), A = p0 − 2 p1 + p2, B = p1 − p0, so
    |B'| = 2 √(α t² + β t + γ) with α = A·A, β = 2 A·B, γ = B·B, and
    ∫ √Q = (2αt + β) √Q / (4α) + (4αγ − β²) / (8 α^{3/2}) · ln(2 √α √Q + 2αt + β)."""
    p0, p1, p2 = (np.asarray(p, dtype=float) for p in (p0, p1, p2))
    a_vec, b_vec = p0 - 2 * p1 + p2, p1 - p0
    alpha, beta, gamma = a_vec @ a_vec, 2 * a_vec @ b_vec, b_vec @ b_vec

    def primitive(t):
        q = math.sqrt(alpha * t * t + beta * t + gamma)
        return ((2 * alpha * t + beta) * q / (4 * alpha)
                + (4 * alpha * gamma - beta * beta) / (8 * alpha ** 1.5) * math.log(2 * math.sqrt(alpha) * q + 2 * alpha * t + beta))

    return 2 * (primitive(1.0) - primitive(0.0))


def cubic_bezier_length(p0, p1, p2, p3) -> float:
    """∫₀¹ |B'(t)| dt by adaptive quadrature of the Bernstein derivative (a slow reference)."""
    p = [np.asarray(q, dtype=float) for q in (p0, p1, p2, p3)]

    def speed(t):
        d = 3 * ((1 - t) ** 2 * (p[1] - p[0]) + 2 * t * (1 - t) * (p[2] - p[1]) + t * t * (p[3] - p[2]))
        return math.hypot(*d)

    return quad(speed, 0.0, 1.0, epsabs=1e-13, epsrel=1e-13, limit=200)[0]


def test_g5_1_is_its_quadratic_bezier_with_the_closed_form_length(tmp_path):
    part, messages = read(tmp_path, "G21 G0 X0 Y0\nG1 X1 F100\nG5.1 X5 Y0 I2 J3\nG1 X6\nM2\n")
    assert messages == []
    line, spline, after = part.contours[0].segments
    assert spline.kind == "spline" and spline.degree == 2
    np.testing.assert_array_equal(spline.control_points, [[1, 0], [3, 3], [5, 0]])
    np.testing.assert_array_equal([spline.start, spline.end, after.start], [[1, 0], [5, 0], [5, 0]])
    assert spline.length == pytest.approx(quadratic_bezier_length((1, 0), (3, 3), (5, 0)), rel=1e-13)
    assert part.length == pytest.approx(2 + quadratic_bezier_length((1, 0), (3, 3), (5, 0)), rel=1e-13)


def test_g5_cubics_chain_smoothly_without_i_and_j(tmp_path):
    # the second G5 gives no I J: its first control point mirrors the first's second one
    # (start − P Q), so the two pieces meet with one tangent; in inches, the second in G91
    part, messages = read(tmp_path, "G20 G0 X0 Y0\nG1 X0.1 F10\nG5 I0 J0.3 P0 Q-0.3 X1 Y0\nG91 G5 P0.2 Q0.1 X0.5 Y0.5\n"
                                    "M2\n")
    assert messages == []
    first, second = part.contours[0].segments[1:]
    mm = 25.4
    np.testing.assert_allclose(first.control_points, np.array([[0.1, 0], [0.1, 0.3], [1, -0.3], [1, 0]]) * mm,
                               rtol=0, atol=1e-13)
    np.testing.assert_allclose(second.control_points, np.array([[1, 0], [1, 0.3], [1.7, 0.6], [1.5, 0.5]]) * mm,
                               rtol=0, atol=1e-13)
    np.testing.assert_allclose(first.end_tangents[1], second.end_tangents[0], rtol=0, atol=1e-15)
    for spline in (first, second):
        assert spline.length == pytest.approx(cubic_bezier_length(*spline.control_points), rel=1e-12)


@pytest.mark.parametrize("text, line, message", [
    ("G5.1 X5 Y0 I2\n", 2, "G5.1 needs both I and J (the control point's offset from the start)"),
    ("G5 X5 Y0 I2 P1 Q1\n", 2, "G5 needs both I and J, or neither"),
    ("G5 X5 Y0 I2 J1 P1\n", 2, "G5 needs both P and Q (the second control point's offset from the end)"),
    ("G5.1 X5 Y0 I2 J1 P1\n", 2, "P word with no G2 G3 G4 G5 G64, canned cycle or M code to use it"),
    ("G5.1 X5 Y0 Z1 I2 J1\n", 2, "G5.1 spline that moves Z (splines may not move Z, as LinuxCNC refuses)"),
    ("G18 G5.1 X5 Y0 I2 J1\n", 2, "G5.1 spline in the XZ plane (G18): splines must be in the XY plane (G17)"),
    ("G5.1 I2 J1\n", 2, "G5.1 spline needs an X or Y word (its end point)"),
    ("G5.1 X5 I2 J1 K1\n", 2, "K word with no G2 or G3 to use it"),
    ("G5.2 X5 Y0 P1 L3\n", 2, "G5.2 NURBS blocks is not supported"),
])
def test_spline_refusals_name_the_line(tmp_path, text, line, message):
    path = tmp_path / "part.ngc"
    path.write_text("G21 G1 X1 F100\n" + text + "M2\n")
    with pytest.raises(ReaderError) as error:
        read_gcode(path)
    assert str(error.value) == f"{path}:{line}: {message}"


def test_a_spline_without_feed_rate_is_refused(tmp_path):
    path = tmp_path / "part.ngc"
    path.write_text("G21 G0 X1\nG5.1 X5 Y0 I2 J1\nM2\n")
    with pytest.raises(ReaderError, match=r"part\.ngc:2: G5\.1 with zero feed rate"):
        read_gcode(path)


SPLINE_PROGRAMS = {
    "quadratic": "G21 G0 X0 Y0\nG1 X1 F100\nG5.1 X5 Y0 I2 J3\nG1 X6\nM2\n",
    "cubics": "G20 G0 X0 Y0\nG1 X0.1 F10\nG5 I0 J0.3 P0 Q-0.3 X1 Y0\nG91 G5 P0.2 Q0.1 X0.5 Y0.5\nM2\n",
    "a loop of parabolas": "G21 G0 X0 Y0\nG1 F100 Z-1\no100 repeat [4]\nG91 G5.1 X1 I0.5 J0.5\no100 endrepeat\nG90 G0 Z1\nM2\n",
    "offsets and rotation": "G21 G10 L2 P1 X3 Y-2 R30\nG54 G0 X0 Y0\nG1 X1 F100\nG5.1 X5 Y0 I2 J3\n"
                            "G5 I0 J3 P0 Q-3 X10 Y0\nM2\n",
}


@pytest.mark.skipif(not linuxcnc_available(), reason="LinuxCNC's gcode module (linuxcnc-uspace) not installed")
@pytest.mark.parametrize("name", sorted(SPLINE_PROGRAMS))
def test_linuxcnc_front_end_recovers_the_same_beziers(tmp_path, name):
    text = SPLINE_PROGRAMS[name]
    theirs, messages = read(tmp_path, text, "linuxcnc")
    assert messages == []
    if "o100" in text:  # the built-in reader has no O-words: the loop unrolled
        text = text.replace("o100 repeat [4]\n", "").replace("o100 endrepeat\n", "")
        text = text.replace("G91 G5.1 X1 I0.5 J0.5\n", "G91 G5.1 X1 I0.5 J0.5\n" * 4)
    if "G10" in text:  # nor G10: the same curves placed by hand (rotated 30°, moved by (3, -2))
        from postproc.placement import rotated

        ours, _ = read(tmp_path, text.replace("G10 L2 P1 X3 Y-2 R30\n", ""))
        ours = rotated(ours, 30.0)
        shifted = [seg.control_points + [3.0, -2.0] for c in ours.contours for seg in c.segments if seg.kind == "spline"]
        got = [seg.control_points for c in theirs.contours for seg in c.segments if seg.kind == "spline"]
        assert len(got) == len(shifted) == 2
        for a, b in zip(got, shifted):
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-9)
        assert theirs.length == pytest.approx(ours.length, abs=1e-9)
        return
    ours, _ = read(tmp_path, text)
    _assert_same_part(ours, theirs)


def _systems_before_g92(tmp_path: Path) -> tuple[Path, Path]:
    """LinuxCNC's systems.ngc up to its G92 (line 348; G54–G56 before it, whose offsets are
    zero with a fresh parameter file), ended by M2: as published, and with its parameters
    #1–#6 put in and its bracketed arithmetic evaluated (a plain program the built-in
    reader reads)."""
    text = (NCFILES / "systems.ngc").read_text(encoding="ascii").splitlines()
    assert text[347] == "G92 X0"
    head = text[:347] + ["M2"]
    values, plain = {}, []
    for line in head:
        assigned = re.match(r"^#(\d+)\s*=\s*([-\d.]+)", line)
        if assigned:
            values[assigned.group(1)] = assigned.group(2)
            continue
        line = re.sub(r"#(\d+)", lambda m: values[m.group(1)], line)
        line = re.sub(r"\[([-+*/.\d ]+)\]", lambda m: repr(eval(m.group(1), {"__builtins__": {}})), line)
        plain.append(line)
    assert set(values) == {"1", "2", "3", "4", "5", "6"} and not any("#" in line.split("(")[0] for line in plain)
    published, evaluated = tmp_path / "systems_head.ngc", tmp_path / "systems_plain.ngc"
    published.write_text("\n".join(head) + "\n")
    evaluated.write_text("\n".join(plain) + "\n")
    return published, evaluated


@pytest.mark.skipif(not (linuxcnc_available() and (NCFILES / "systems.ngc").exists()),
                    reason="LinuxCNC's gcode module or its examples not installed")
def test_linuxcnc_systems_ngc_is_read_with_its_g5_1_splines(tmp_path):
    from postproc.readers import read as read_any
    from postproc.readers.linuxcnc import read_gcode_linuxcnc

    path = tmp_path / "systems.ngc"
    shutil.copyfile(NCFILES / "systems.ngc", path)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        whole = read_any(path)  # auto: the built-in reader refuses its parameters
    assert [str(w.message).split(": ", 1)[1][:60] for w in caught] == [
        "read through LinuxCNC's interpreter: the built-in reader ref"]
    kinds = [seg.kind for c in whole.contours for seg in c.segments]
    assert len(whole.contours) == 34 and kinds.count("spline") == 548 and kinds.count("line") == 169
    # its first part (G54–G56) through both front ends: the same Bézier pieces
    published, evaluated = _systems_before_g92(tmp_path)
    theirs, ours = read_gcode_linuxcnc(published), read_gcode(evaluated)
    _assert_same_part(ours, theirs)
    assert 0 < len(ours.contours) < 34
    for mine, full in zip(ours.contours, whole.contours):
        assert [seg.kind for seg in mine.segments] == [seg.kind for seg in full.segments]
    # each parabola against its closed form
    splines = [seg for c in ours.contours for seg in c.segments if seg.kind == "spline"]
    assert len(splines) == published.read_text().count("G5.1") == 181
    lengths = [quadratic_bezier_length(*seg.control_points) for seg in splines]
    np.testing.assert_allclose([seg.length for seg in splines], lengths, rtol=1e-12)
