"""Property-based tests (issue 7): random and mutated G-code, random geometry into plan().

Invariant: nothing escapes but postproc's own errors (PostprocError and its subclasses);
what is accepted is finite.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import postproc
from postproc.errors import PostprocError
from postproc.geometry import Arc, Contour, Line, Part

SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
                derandomize=True)

LETTERS = "GMXYZIJKRFPQSNTHDABCLOE#[]()%;/ "
numbers = st.one_of(
    st.integers(-1000, 1000).map(str),
    st.floats(-1e4, 1e4, allow_nan=False).map(lambda v: f"{v:.4f}"),
    st.sampled_from(["", ".", "-", "+.5", "1..2", "1" + "0" * 310, "9" * 400, "0.0001", "-0"]),
)
words = st.tuples(st.sampled_from(LETTERS), numbers).map(lambda t: t[0] + t[1])
codes = st.sampled_from(["G0", "G1", "G2", "G3", "G17", "G18", "G20", "G21", "G90", "G91", "G90.1", "G91.1", "G4",
                         "G41", "G80", "G64", "M2", "M3", "M30", "M70", "G93", "G94", "G5", "G99"])
valid_moves = st.builds(
    lambda g, x, y, extra: f"{g} X{x:.3f} Y{y:.3f}{extra}",
    st.sampled_from(["G0", "G1", "G2", "G3"]),
    st.floats(-20, 20), st.floats(-20, 20),
    st.sampled_from(["", " I1", " J-1", " I0.5 J0.5", " R2", " R-2", " R0.1", " Z-0.1", " F60", " P2"]),
)
lines = st.one_of(valid_moves, st.lists(st.one_of(words, codes), max_size=6).map(" ".join),
                  st.text(alphabet=st.characters(codec="utf-8"), max_size=20))


def _mutate(text: str, data) -> str:
    if not text:
        return text
    i = data.draw(st.integers(0, len(text) - 1))
    op = data.draw(st.sampled_from(["delete", "insert", "replace", "truncate"]))
    ch = data.draw(st.sampled_from(list(LETTERS) + list("0123456789.-\n\x00\xff")))
    if op == "delete":
        return text[:i] + text[i + 1:]
    if op == "insert":
        return text[:i] + ch + text[i:]
    if op == "replace":
        return text[:i] + ch + text[i + 1:]
    return text[:i]


def _read(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            part = postproc.read(path)
        except PostprocError as error:
            assert "\n" not in str(error) and str(error).startswith(str(path))
            return None
    for contour in part.contours:
        assert math.isfinite(contour.length) and contour.length >= 0.0
    return part


@settings(max_examples=150, **SETTINGS)
@given(program=st.lists(lines, max_size=12), data=st.data())
def test_random_and_mutated_gcode_raises_only_postproc_errors(tmp_path_factory, program, data):
    path = tmp_path_factory.mktemp("g") / "p.ngc"
    text = "\n".join(program) + "\n"
    if data.draw(st.booleans()):
        for _ in range(data.draw(st.integers(1, 3))):
            text = _mutate(text, data)
    path.write_bytes(text.encode("utf-8", errors="surrogatepass") if "\ud800" not in text else b"G1 X1\n")
    _read(path)


VALID = ("G21 G90 G17\nG0 X0 Y0 Z1\nG1 Z-0.1 F60\nG1 X1 Y0\nG2 X2 Y1 I0 J1\nG3 X1 Y2 R1\nG1 X0 Y2\n"
         "G2 X0 Y0 I0 J-1\nG0 Z1\nM2\n")


@settings(max_examples=100, **SETTINGS)
@given(data=st.data())
def test_mutated_valid_program_raises_only_postproc_errors(tmp_path_factory, data):
    text = VALID
    for _ in range(data.draw(st.integers(1, 4))):
        text = _mutate(text, data)
    path = tmp_path_factory.mktemp("m") / "p.ngc"
    path.write_bytes(text.encode("utf-8", errors="replace"))
    _read(path)


# -- random geometry into plan ------------------------------------------------------------------
coordinate = st.floats(-3.0, 3.0, allow_nan=False)


@st.composite
def contours(draw, max_segments=5, scale=1.0):
    point = np.array([draw(coordinate), draw(coordinate)]) * scale
    segments = []
    for _ in range(draw(st.integers(1, max_segments))):
        if draw(st.booleans()):
            end = np.array([draw(coordinate), draw(coordinate)]) * scale
            if np.hypot(*(end - point)) < 1e-9:
                continue
            segments.append(Line(point, end))
        else:
            radius = draw(st.floats(1e-3, 2.0)) * scale
            angle = draw(st.floats(-math.pi, math.pi))
            sweep = draw(st.floats(-2 * math.pi, 2 * math.pi).filter(lambda v: abs(v) > 1e-6))
            center = point - radius * np.array([math.cos(angle), math.sin(angle)])
            segments.append(Arc(center, radius, angle, sweep))
        point = segments[-1].end
    if not segments:
        segments.append(Line(point, point + np.array([0.1, 0.0]) * scale))
    return Contour(tuple(segments))


def _plan(part, machine, **options):
    try:
        result = postproc.plan(part, machine, **options)
    except PostprocError:
        return None
    errors = result.chord_error_mm
    assert errors.shape == (result.intervals,)
    assert np.all(np.isfinite(errors)) and np.all(errors >= 0.0)
    assert np.all(np.isfinite(result.joints))
    for violation in result.violations:
        assert violation.axis in machine.joint_names and 0 <= violation.sample <= result.intervals
    return result


MACHINES = {name: postproc.load_machine(name) for name in ("cartesian", "polar", "redundant")}


@pytest.mark.parametrize("kind", ["cartesian", "polar"])
@settings(max_examples=25, **SETTINGS)
@given(shapes=st.lists(contours(), min_size=1, max_size=2), feed=st.floats(2.0, 50.0))
def test_random_geometry_plans_or_raises_postproc_errors(kind, shapes, feed):
    _plan(Part(tuple(shapes)), MACHINES[kind], feed_mm_s=feed)


@settings(max_examples=8, **SETTINGS)
@given(shape=contours(max_segments=2, scale=0.02))
def test_random_tiny_geometry_on_the_redundant_machine(shape):
    # tiny parts: the redundant optimiser plans ~20 intervals/s
    part = Part((shape,))
    if part.length > 0.5:
        return
    _plan(part, MACHINES["redundant"])
