"""Segments against closed forms: lengths, points, tangents, curvature, reversal."""

import math

import numpy as np
import pytest
from scipy.special import ellipeinc

from postproc.errors import GeometryError
from postproc.geometry import Arc, Contour, Line, Parametric, Spline, parametric


def test_line_closed_form():
    line = Line((1.0, 2.0), (4.0, 6.0))
    assert line.length == pytest.approx(5.0, abs=1e-15)
    np.testing.assert_allclose(line.point([0.0, 2.5, 5.0]), [[1, 2], [2.5, 4], [4, 6]], atol=1e-15)
    np.testing.assert_allclose(line.tangent(1.0), [0.6, 0.8], atol=1e-15)
    assert line.curvature(np.zeros(3)).tolist() == [0.0, 0.0, 0.0]
    np.testing.assert_allclose(line.reversed().start, [4, 6])


def test_zero_length_line_has_zero_length(zero_length_line):
    assert zero_length_line.length == 0.0
    np.testing.assert_allclose(zero_length_line.point(0.0), [0.3, 0.3])


def test_line_rejects_nan():
    with pytest.raises(GeometryError, match="Line start must be finite"):
        Line((math.nan, 0.0), (1.0, 0.0))


def test_quarter_arc(quarter_arc):
    assert quarter_arc.length == pytest.approx(math.pi / 2, abs=1e-15)
    np.testing.assert_allclose(quarter_arc.end, [0.0, 1.0], atol=1e-15)
    s = np.array([math.pi / 4])
    np.testing.assert_allclose(quarter_arc.point(s), [[math.sqrt(0.5)] * 2], atol=1e-15)
    np.testing.assert_allclose(quarter_arc.tangent(s), [[-math.sqrt(0.5), math.sqrt(0.5)]], atol=1e-15)
    assert quarter_arc.curvature(s)[0] == pytest.approx(1.0)


def test_full_circle_clockwise(full_circle):
    assert full_circle.length == pytest.approx(math.pi, abs=1e-15)
    np.testing.assert_allclose(full_circle.end, full_circle.start, atol=1e-15)
    # a quarter of the way round clockwise from angle 0 is angle -pi/2
    np.testing.assert_allclose(full_circle.point(math.pi / 4), [1.0, 1.5], atol=1e-15)
    assert full_circle.curvature(0.1) == pytest.approx(-2.0)


@pytest.mark.parametrize(
    "clockwise, turns, expected_sweep",
    [(False, 0, math.pi / 2), (True, 0, -3 * math.pi / 2), (False, 1, math.pi / 2 + 2 * math.pi), (True, 2, -3 * math.pi / 2 - 4 * math.pi)],
)
def test_arc_from_points(clockwise, turns, expected_sweep):
    arc = Arc.from_points((1, 0), (0, 1), (0, 0), clockwise, turns)
    assert arc.sweep_rad == pytest.approx(expected_sweep, abs=1e-15)
    np.testing.assert_allclose(arc.end, [0, 1], atol=1e-14)


def test_arc_from_points_full_circle():
    arc = Arc.from_points((2, 1), (2, 1), (1, 1), clockwise=True)
    assert arc.sweep_rad == pytest.approx(-2 * math.pi)
    assert arc.length == pytest.approx(2 * math.pi)


def test_arc_reversed_is_same_set(quarter_arc):
    back = quarter_arc.reversed()
    s = np.linspace(0, quarter_arc.length, 7)
    np.testing.assert_allclose(back.point(s), quarter_arc.point(s[::-1]), atol=1e-15)


def test_arc_rejects_zero_radius():
    with pytest.raises(GeometryError, match="radius must be finite and > 0, got 0.0"):
        Arc((0, 0), 0.0, 0.0, 1.0)


def _nurbs_circle(radius: float) -> Spline:
    """Full circle as a rational quadratic NURBS of 9 control points (Piegl & Tiller)."""
    w = math.sqrt(0.5)
    pts = radius * np.array([[1, 0], [1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1], [1, 0]], float)
    knots = [0, 0, 0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75, 1, 1, 1]
    return Spline(pts, knots, 2, [1, w, 1, w, 1, w, 1, w, 1])


def test_nurbs_circle_length_and_points():
    circle = _nurbs_circle(1.5)
    assert circle.rational
    assert circle.length == pytest.approx(3 * math.pi, abs=1e-9)
    s = np.linspace(0.0, circle.length, 41)
    pts = circle.point(s)
    # arc-length parameterization of a circle: the angle grows linearly with s
    angle = np.unwrap(np.arctan2(pts[:, 1], pts[:, 0]))
    np.testing.assert_allclose(np.hypot(pts[:, 0], pts[:, 1]), 1.5, atol=1e-12)
    np.testing.assert_allclose(angle, s / 1.5, atol=1e-11)
    np.testing.assert_allclose(circle.curvature(s[1:-1]), 1 / 1.5, rtol=1e-6)


def test_nurbs_ellipse_quarter_against_elliptic_integral():
    a, b = 3.0, 1.2
    w = math.sqrt(0.5)
    quarter = Spline([[a, 0], [a, b], [0, b]], [0, 0, 0, 1, 1, 1], 2, [1, w, 1])
    # the quarter ellipse x = a cos t, y = b sin t has length b * E(pi/2 | 1 - a^2/b^2)
    expected = b * ellipeinc(math.pi / 2, 1 - (a / b) ** 2)
    assert quarter.length == pytest.approx(expected, abs=1e-9)


def test_polynomial_spline_line_has_uniform_speed():
    # a cubic B-spline whose control points are evenly spaced on a line is that line
    pts = np.column_stack([np.linspace(0, 3, 4), np.zeros(4)])
    spline = Spline(pts, [0, 0, 0, 0, 1, 1, 1, 1], 3)
    assert spline.length == pytest.approx(3.0, abs=1e-12)
    np.testing.assert_allclose(spline.point(np.array([1.0, 2.0]))[:, 0], [1.0, 2.0], atol=1e-12)


def test_spline_reversed_same_points():
    pts = np.array([[0, 0], [1, 2], [2, -1], [3, 1], [4, 0]], float)
    spline = Spline(pts, [0, 0, 0, 0, 0.4, 1, 1, 1, 1], 3)
    back = spline.reversed()
    s = np.linspace(0, spline.length, 9)
    assert back.length == pytest.approx(spline.length, abs=1e-12)
    np.testing.assert_allclose(back.point(s), spline.point(s[::-1]), atol=1e-11)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(control_points=[[0, 0], [1, 1]], knots=[0, 0, 0, 1, 1], degree=2), "needs ≥ 3 control points, got 2"),
        (dict(control_points=[[0, 0], [1, 1], [2, 0]], knots=[0, 0, 1, 1], degree=2), "needs 6 knots, got 4"),
        (dict(control_points=[[0, 0], [1, 1], [2, 0]], knots=[0, 0, 1, 0.5, 1, 1], degree=2), "non-decreasing"),
        (dict(control_points=[[0, 0], [1, 1], [2, 0]], knots=[0, 0, 0, 1, 1, 1], degree=2, weights=[1, -1, 1]), "weights must be finite and > 0"),
    ],
)
def test_spline_rejects_bad_input(kwargs, message):
    with pytest.raises(GeometryError, match=message):
        Spline(**kwargs)


def test_parametric_involute_arc_length_closed_form():
    # involute of a circle of radius a = 2: s(u) = a u^2 / 2 = u^2
    curve = Parametric(lambda u: 2 * (np.cos(u) + u * np.sin(u)), lambda u: 2 * (np.sin(u) - u * np.cos(u)), 0.0, 1.5)
    assert curve.length == pytest.approx(2.25, abs=1e-12)
    s = np.linspace(0, 2.25, 11)
    np.testing.assert_allclose(curve.parameter_at(s) ** 2, s, atol=1e-12)


def test_parametric_log_spiral_length_closed_form():
    # r = e^u, theta = u: s = sqrt(2) (e^u1 - e^u0)
    curve = Parametric(lambda u: np.exp(u) * np.cos(u), lambda u: np.exp(u) * np.sin(u), -0.5, 0.5)
    assert curve.length == pytest.approx(math.sqrt(2) * (math.exp(0.5) - math.exp(-0.5)), abs=1e-12)


def test_parametric_without_complex_support_uses_differences():
    curve = parametric(lambda u: np.asarray(u, dtype=float), lambda u: np.ones(np.shape(u), dtype=float), 0.0, 2.0)
    assert curve.length == pytest.approx(2.0, abs=1e-12)


def test_contour_routes_arc_length_to_segments(quarter_arc):
    contour = Contour((Line((2, 0), (1, 0)), Arc((0, 0), 1.0, 0.0, math.pi / 2), Line((0, 1), (0, 3))))
    assert contour.length == pytest.approx(3 + math.pi / 2)
    np.testing.assert_allclose(contour.segment_offsets, [0, 1, 1 + math.pi / 2])
    s = np.array([[0.5, 1 + math.pi / 4], [2 + math.pi / 2, contour.length]])
    expected = np.array([[[1.5, 0], [math.sqrt(0.5)] * 2], [[0, 2], [0, 3]]])
    np.testing.assert_allclose(contour.point(s), expected, atol=1e-15)
    np.testing.assert_allclose(contour.curvature(s), [[0, 1], [0, 0]], atol=1e-15)
    assert not contour.closed


def test_contour_mixed_with_spline_matches_segments():
    w = math.sqrt(0.5)
    quarter = Spline([[1, 0], [1, 1], [0, 1]], [0, 0, 0, 1, 1, 1], 2, [1, w, 1])
    contour = Contour((Line((1, -1), (1, 0)), quarter, Line((0, 1), (-1, 1))))
    s = np.linspace(0, contour.length, 50)
    pts = contour.point(s)
    on_arc = (s > 1) & (s < 1 + math.pi / 2)
    np.testing.assert_allclose(np.hypot(*pts[on_arc].T), 1.0, atol=1e-12)
    assert contour.length == pytest.approx(2 + math.pi / 2, abs=1e-9)


def test_unit_square_is_closed(unit_square):
    assert unit_square.closed
    assert unit_square.length == 4.0


def test_remembered_inversions_are_the_same_bits(monkeypatch):
    import postproc.geometry._curve as curve_module

    curve = Parametric(lambda u: 2 * (np.cos(u) + u * np.sin(u)), lambda u: 2 * (np.sin(u) - u * np.cos(u)), 0.0, 1.5)
    fresh = Parametric(lambda u: 2 * (np.cos(u) + u * np.sin(u)), lambda u: 2 * (np.sin(u) - u * np.cos(u)), 0.0, 1.5)
    s = np.random.default_rng(4).uniform(0.0, 2.25, 500)
    first = curve.parameter_at(s)
    mixed = np.concatenate([s[::3], np.linspace(0.0, 2.25, 7)])  # remembered and new ones
    assert np.array_equal(curve.parameter_at(mixed), fresh._invert(mixed))
    assert np.array_equal(curve.parameter_at(s[::-1]), first[::-1])
    np.testing.assert_allclose(first**2, s, atol=1e-12)
    monkeypatch.setattr(curve_module, "INVERSE_MEMORY", 10)  # a full memory starts over
    new = s[:50] * (1 - 1e-9)
    assert np.array_equal(curve.parameter_at(new), fresh._invert(new))
    assert curve._inverse_memory[0].size == 50


@pytest.mark.parametrize("degree, knots, rational", [
    (3, [0, 0, 0, 0, 0.2, 0.5, 0.5, 1, 1, 1, 1], False),
    (3, [0, 0, 0, 0, 0.2, 0.5, 0.5, 1, 1, 1, 1], True),
    (1, [0, 0, 0.1, 0.3, 0.3, 0.3, 0.9, 1], False),
    (5, [0] * 6 + [0.5, 0.7] + [1] * 6, True),
    (2, [0, 0.1, 0.2, 0.35, 0.5, 0.6, 0.8, 0.9, 1.0, 1.1], False),  # unclamped
], ids=["cubic", "cubic NURBS", "linear, triple knot", "quintic NURBS", "unclamped quadratic"])
def test_compiled_spline_inversion_is_the_numpy_one(degree, knots, rational):
    """A spline's arc-length inversion is compiled (de Boor's speed, one arc length at a
    time); the numpy algorithm on scipy's BSpline, which every other curve uses, is the
    reference: the same u to rounding, S(u) − s within the inversion tolerance, at the
    ends, at the knots and between."""
    from postproc.geometry._curve import INVERSION_TOLERANCE_MM, ArcLengthCurve

    rng = np.random.default_rng(degree)
    n = len(knots) - degree - 1
    spline = Spline(rng.uniform(0.0, 3.0, (n, 2)), knots, degree, rng.uniform(0.5, 2.0, n) if rational else None)
    s = np.concatenate([[0.0, spline.length], spline._s_breaks[1:-1], rng.uniform(0.0, spline.length, 400)])
    u = spline._invert(s)
    np.testing.assert_allclose(u, ArcLengthCurve._invert(spline, s), rtol=0, atol=1e-14)
    np.testing.assert_allclose(spline.arc_length_at(u), s, rtol=0, atol=1.5 * INVERSION_TOLERANCE_MM)
    assert np.array_equal(spline._invert(s[::-1]), u[::-1])  # each arc length on its own


def test_end_tangents_are_the_control_legs_and_the_arc_tangents():
    """A clamped B-spline, rational or not, leaves along P1 − P0 and arrives along
    Pn − Pn−1; an arc's end tangents are perpendicular to its radii (Contour.end_tangents)."""
    points = np.array([[0.0, 0.0], [0.3, 0.4], [1.0, 0.9], [1.6, 0.7], [2.0, 0.0]])
    knots = [0, 0, 0, 0, 0.4, 1, 1, 1, 1]
    for weights in (None, [1.0, 2.5, 0.7, 1.3, 0.9]):
        spline = Spline(points, knots, 3, weights)
        legs = np.array([points[1] - points[0], points[-1] - points[-2]])
        np.testing.assert_allclose(spline.end_tangents, legs / np.hypot(legs[:, 0], legs[:, 1])[:, None], rtol=0, atol=1e-14)
    arc = Arc((0.0, 0.0), 2.0, 0.3, -1.1)  # clockwise
    contour = Contour((Line((-1.0, 0.0), (0.0, 0.0)), Spline(points, knots, 3), arc))
    table = contour.end_tangents
    np.testing.assert_allclose(table[0], [[1.0, 0.0], [1.0, 0.0]], atol=1e-15)
    for k, angle in ((0, 0.3), (1, 0.3 - 1.1)):
        np.testing.assert_allclose(table[2, k], [math.sin(angle), -math.cos(angle)], atol=1e-14)


def test_helix_projection_refuses_what_is_not_one():
    from postproc.geometry import HelixProjection

    with pytest.raises(GeometryError, match="helix drift must cross the arc plane"):
        HelixProjection((0, 0), (1.0, 0.0), (0, 0), (1, 0), 1.0, 1.0, 0.0, 1.0)  # drift along the plane: a line
    with pytest.raises(GeometryError, match="exactly one of the arc plane's axes"):
        HelixProjection((0, 0), (0.0, 1.0), (1, 0), (0, 1), 1.0, 1.0, 0.0, 1.0)  # a horizontal plane
    with pytest.raises(GeometryError, match="helix radii must be > 0"):
        HelixProjection((0, 0), (0.0, 1.0), (0, 0), (1, 0), 0.0, 1.0, 0.0, 1.0)


def test_helix_projection_reversed_and_its_derivatives():
    from postproc.geometry import HelixProjection

    helix = HelixProjection.from_plane_arc(190, (0.5, 2.0, 0.0), (-3.0, 0.0, 2.001), (0.0, 0.0, 0.0), True, 1)
    back = helix.reversed()
    np.testing.assert_allclose([back.start, back.end], [helix.end, helix.start], rtol=0, atol=1e-15)
    s = np.linspace(0.0, helix.length, 17)
    np.testing.assert_allclose(back.point(helix.length - s), helix.point(s), rtol=0, atol=1e-12)
    np.testing.assert_allclose(back.curvature(helix.length - s), -helix.curvature(s), rtol=1e-9, atol=1e-12)
    # the first and second derivatives against central differences of the position
    u, h = np.linspace(0.05, 0.95, 7), 1e-5
    position = lambda t: helix._derivatives(t, 0)[0]  # noqa: E731
    _, d1, d2 = helix._derivatives(u, 2)
    np.testing.assert_allclose(d1, (position(u + h) - position(u - h)) / (2 * h), rtol=1e-8, atol=1e-8)
    np.testing.assert_allclose(d2, (position(u + h) - 2 * position(u) + position(u - h)) / h**2, rtol=1e-4, atol=1e-4)
    np.testing.assert_allclose(helix._velocity(u), d1, rtol=0, atol=1e-13)


@pytest.mark.parametrize("plane, clockwise, turns", [(180, False, 0), (190, True, 2)])
def test_compiled_helix_inversion_is_the_numpy_one(plane, clockwise, turns):
    """A helix projection's arc-length inversion is compiled (its closed-form speed, one arc
    length at a time); the numpy algorithm every other curve uses is the reference: the
    same u to rounding, S(u) − s within the inversion tolerance, at the ends, at the
    table's breakpoints and between, each arc length on its own."""
    from postproc.geometry import HelixProjection
    from postproc.geometry._curve import INVERSION_TOLERANCE_MM, ArcLengthCurve

    helix = HelixProjection.from_plane_arc(plane, (1.0, 2.0, 0.5), (-1.0, 0.3, 2.0), (0.0, 1.0, 0.5), clockwise, turns)
    rng = np.random.default_rng(turns)
    s = np.concatenate([[0.0, helix.length], helix._s_breaks[1:-1], rng.uniform(0.0, helix.length, 400)])
    u = helix._invert(s)
    np.testing.assert_allclose(u, ArcLengthCurve._invert(helix, s), rtol=0, atol=1e-13)
    np.testing.assert_allclose(helix.arc_length_at(u), s, rtol=0, atol=1.5 * INVERSION_TOLERANCE_MM)
    assert np.array_equal(helix._invert(s[::-1]), u[::-1])


def test_end_tangent_where_the_first_derivative_vanishes_is_its_one_sided_limit():
    """A Bézier whose first control point repeats its start (a G5.1 with I0 J0, a CAD
    spline with a doubled control point) has C'(0) = 0; its tangent's limit as u → 0⁺ is
    the direction of the first control point that differs (C''(0) for a quadratic, likewise
    at the end, reversed), not NaN; a joint with a line along it is then smooth, not a
    corner (``schedule._corners``)."""
    from postproc.schedule import _corners

    quadratic = Spline([(0.0, 0.0), (0.0, 0.0), (2.0, 1.0)], [0, 0, 0, 1, 1, 1], 2)
    np.testing.assert_allclose(quadratic.end_tangents, [[2, 1], [2, 1]] / np.sqrt(5.0), rtol=0, atol=1e-15)
    cubic = Spline([(0.0, 0.0), (1.0, 2.0), (3.0, 1.0), (3.0, 1.0)], [0] * 4 + [1] * 4, 3)
    # C'(1) = 0, C''(1) = 6 (P1 − 2 P2 + P3) = 6 (P1 − P3): the end tangent along P3 − P1
    np.testing.assert_allclose(cubic.end_tangents[1], np.array([2.0, -1.0]) / np.sqrt(5.0), rtol=0, atol=1e-15)
    np.testing.assert_allclose(cubic.end_tangents[0], np.array([1.0, 2.0]) / np.sqrt(5.0), rtol=0, atol=1e-15)
    smooth = Contour((Line((-2.0, -1.0), (0.0, 0.0)), quadratic))
    assert _corners(smooth).size == 0
    kinked = Contour((Line((-2.0, 0.0), (0.0, 0.0)), quadratic))
    np.testing.assert_allclose(_corners(kinked), [2.0], rtol=0, atol=1e-15)
