"""Chord error against closed forms and a slow, independent brute-force evaluation."""

import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from postproc.chord import ChordEvaluator, chord_errors
from postproc.geometry import Arc, Contour, Line, Spline, parametric
from postproc.kinematics import polar_angles, relative_path

#: Points per curve in the brute-force reference: polyline sag (h²κ/8) and max sampling
#: error are both below 1e-11 mm for 0.05 mm pieces with κ up to 100 /mm.
REFERENCE_POINTS = 20001


def reference_errors(contour, s, alpha, center=(0.0, 0.0), intervals=None, points=REFERENCE_POINTS):
    """Slow reference: Hausdorff distance between dense polylines of the desired piece and
    of the actual path, each point measured to the other polyline exactly. A polyline of m
    points sags from its curve by about (1/m)² of the interval's own sag from its chord."""
    center = np.asarray(center, float)
    pts = contour.point(s) - center
    alpha = np.broadcast_to(alpha, (len(s) - 1,))
    out = []
    for k in range(len(s) - 1) if intervals is None else intervals:
        dense = np.linspace(s[k], s[k + 1], points)
        corners = contour.breakpoints[(contour.breakpoints > s[k]) & (contour.breakpoints < s[k + 1])]
        d = contour.point(np.sort(np.concatenate([dense, corners]))) - center
        tau = np.linspace(0.0, 1.0, points)
        a = relative_path(pts[k : k + 1], pts[k + 1 : k + 2], np.array([alpha[k]]), tau[None, :])[0]
        out.append(max(point_to_polyline(d, a).max(), point_to_polyline(a, d).max()))
    return np.array(out)


def point_to_polyline(x, line, neighbours=8):
    """Exact distance from points x (m, 2) to a dense polyline (k, 2): the foot lies on a
    segment next to one of the nearest vertices (the query is near the curve)."""
    _, idx = cKDTree(line).query(x, k=neighbours)
    a = np.concatenate([np.clip(idx - 1, 0, len(line) - 2), np.clip(idx, 0, len(line) - 2)], axis=1)
    p0, p1 = line[a], line[a + 1]
    d = p1 - p0
    t = np.clip(np.sum((x[:, None] - p0) * d, -1) / np.maximum(np.sum(d * d, -1), 1e-300), 0.0, 1.0)
    foot = p0 + t[..., None] * d
    return np.hypot(*np.moveaxis(foot - x[:, None], -1, 0)).min(axis=1)


def samples(contour, step=0.05):
    n = max(1, math.ceil(contour.length / step - 1e-9))
    return np.linspace(0.0, contour.length, n + 1)


def polar_alpha(contour, s, center=(0.0, 0.0)):
    return -np.diff(polar_angles(contour.point(s) - np.asarray(center)))


INVOLUTE = (lambda u: 2 * (np.cos(u) + u * np.sin(u)), lambda u: 2 * (np.sin(u) - u * np.cos(u)))


@pytest.mark.parametrize("radius, step", [(1.0, 0.05), (0.2, 0.05), (5.0, 0.3), (0.05, 0.02)])
def test_cartesian_arc_matches_sun_closed_form(radius, step):
    arc = Contour((Arc((0.3, -0.2), radius, 0.4, 1.2),))
    s = samples(arc, step)
    chord = 2 * radius * math.sin((s[1] - s[0]) / (2 * radius))
    expected = radius - math.sqrt(radius**2 - chord**2 / 4)  # Sun et al. 2006
    np.testing.assert_allclose(chord_errors(arc, s, 0.0), expected, rtol=0, atol=1e-12)


def test_thesis_arc_value():
    arc = parametric(np.cos, np.sin, 0.0, 1.0).contours[0]
    e = chord_errors(arc, samples(arc), 0.0)
    assert e.max() == pytest.approx(3.1248e-4, abs=5e-9)


def test_cartesian_line_is_exact(unit_square):
    s = samples(unit_square, 0.1)  # samples on the corners
    assert chord_errors(unit_square, s, 0.0).max() < 1e-12


def test_polar_arc_about_centre_is_exact():
    center = (0.4, -0.3)
    arc = Contour((Arc(center, 0.7, 2.0, -2.5),))
    s = samples(arc)
    assert chord_errors(arc, s, polar_alpha(arc, s, center), center).max() < 1e-12


def test_involute_is_cut_exactly_with_one_alpha_per_interval():
    # P(u) = R(u) (a, -a u): a point moving linearly in a frame turning with u, so the
    # redundant path with alpha_k = -(u_{k+1} - u_k) is the involute itself (s = u^2)
    inv = parametric(*INVOLUTE, 0.0, 1.0).contours[0]
    s = samples(inv)
    assert chord_errors(inv, s, -np.diff(np.sqrt(s))).max() < 1e-12


CURVES = {
    "involute": parametric(*INVOLUTE, 0.0, 1.0),
    "log spiral": parametric(lambda u: np.exp(u) * np.cos(u), lambda u: np.exp(u) * np.sin(u), 0.0, 0.55),
    "power": parametric(lambda u: u**3 / 3, lambda u: u**2 / 2, 0.5, 1.4),
    "spline": None,
}
_spline = Spline([[0, 0], [0.3, 0.5], [0.8, -0.2], [1.2, 0.4], [1.5, 0.1]], [0, 0, 0, 0, 0.5, 1, 1, 1, 1], 3)
CURVES["spline"] = type("P", (), {"contours": (Contour((_spline,)),)})


@pytest.mark.parametrize("name", list(CURVES))
@pytest.mark.parametrize("kind", ["cartesian", "polar", "random"])
def test_errors_match_brute_force(name, kind):
    contour = CURVES[name].contours[0]
    center = np.array([0.1, -0.35])
    s = samples(contour)
    alpha = {
        "cartesian": np.zeros(len(s) - 1),
        "polar": polar_alpha(contour, s, center),
        "random": np.random.default_rng(3).uniform(-0.05, 0.05, len(s) - 1),
    }[kind]
    pick = np.unique(np.linspace(0, len(s) - 2, 6).astype(int))
    got = ChordEvaluator(contour, s, center).errors(alpha)[pick]
    want = reference_errors(contour, s, alpha, center, pick)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)


def test_interval_straddling_a_corner_matches_brute_force():
    # an L with the corner inside an interval: the desired piece has a kink
    corner = Contour((Line((0, 0), (0.52, 0)), Line((0.52, 0), (0.52, 0.5)), Arc((0.32, 0.5), 0.2, 0.0, math.pi)))
    s = samples(corner, 0.08)
    k = np.searchsorted(s, 0.52) - 1  # the interval with the corner
    j = np.searchsorted(s, 1.02) - 1  # the interval with the line-arc joint
    pick = [0, k, j, len(s) - 2]
    for alpha in (np.zeros(len(s) - 1), polar_alpha(corner, s, (0.3, 0.2))):
        got = ChordEvaluator(corner, s, (0.3, 0.2)).errors(alpha)[pick]
        want = reference_errors(corner, s, alpha, (0.3, 0.2), pick)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)
    # the cartesian error of the interval cutting the corner is the corner's distance to the chord
    p, q = corner.point(s[k]), corner.point(s[k + 1])
    chord = (q - p) / np.linalg.norm(q - p)
    v = np.array([0.52, 0.0]) - p
    expected = abs(chord[0] * v[1] - chord[1] * v[0])
    assert ChordEvaluator(corner, s).errors(0.0)[k] == pytest.approx(expected, abs=1e-12)


def test_take_and_grid_agree_with_direct_evaluation():
    contour = CURVES["log spiral"].contours[0]
    s = samples(contour)
    ev = ChordEvaluator(contour, s)
    grid = np.random.default_rng(1).uniform(-0.1, 0.1, (3, len(s) - 1))
    np.testing.assert_allclose(ev.errors_grid(grid), np.vstack([ev.errors(a) for a in grid]), rtol=0, atol=1e-15)
