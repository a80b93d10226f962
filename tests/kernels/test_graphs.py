"""Series graphs over the chord (``postproc._kernels.graphs``): the same chord errors and
deviations as the projections on the Chebyshev pieces, one graph or two across a smooth
joint or spline knot, and none where an interval has several pieces or a cusp.
"""

import itertools

import numpy as np
import pytest
from kernel_shapes import CHAIN, SMOOTH_JOINTS, SPIRAL, evaluator, without_graphs

from postproc._kernels import LOCAL_GRAPHS, LOCAL_LINE, LOCAL_NONE, LOCAL_PAIR
from postproc._kernels.deviations import _deviation
from postproc._kernels.graphs import _graphs_deviation
from postproc._kernels.layout import _B2, _G_C, _G_UX, _G_UY, _J_X, _J_Y
from postproc.chord import ChordEvaluator
from postproc.geometry import Contour, Line, parametric
from postproc.kinematics import polar_angles


@pytest.mark.parametrize("contour", [SPIRAL, CHAIN], ids=["log spiral", "line-arc-spline"])
def test_graph_and_piece_projections_agree(contour):
    graph, pieces = evaluator(contour, analytic=False), without_graphs(evaluator(contour, analytic=False))
    assert graph.graphs[:, 0].mean() > 0.8  # most intervals are graphs over their chord
    n = len(graph)
    rng = np.random.default_rng(3)
    polar = -np.diff(polar_angles(graph.points))
    for alpha in (np.zeros(n), polar, rng.uniform(-0.02, 0.02, n)):
        np.testing.assert_allclose(graph.errors(alpha), pieces.errors(alpha), rtol=0, atol=1e-12)
        (e1, g1), (e0, g0) = graph.deviations(alpha, 1), pieces.deviations(alpha, 1)
        np.testing.assert_allclose(e1, e0, rtol=0, atol=1e-12)
        np.testing.assert_allclose(g1, g0, rtol=0, atol=1e-12)


def test_no_graph_where_an_interval_has_several_pieces_or_a_cusp():
    corner = Contour((Line((0.0, 0.0), (1.0, 0.0)), Line((1.0, 0.0), (1.0, 1.0))))
    ev = ChordEvaluator(corner, np.array([0.0, 0.97, 1.03, 2.0]), analytic=False)
    assert ev.graphs[:, 0].tolist() == [1.0, 0.0, 1.0]
    ev = ChordEvaluator(corner, np.array([0.0, 0.97, 1.03, 2.0]))  # closed forms, the corner too
    assert ev.graphs[:, 0].tolist() == [LOCAL_LINE, LOCAL_PAIR, LOCAL_LINE]
    assert ev._first.tolist() == [0, 0, 0, 0]
    involute = parametric(lambda u: np.cos(u) + u * np.sin(u), lambda u: np.sin(u) - u * np.cos(u), 0.0, 1.0).contours[0]
    assert evaluator(involute).graphs[0, 0] == 0.0  # s = u²/2: a cusp at u = 0


def test_two_graph_rows_agree_with_the_pieces():
    """Intervals across a spline knot or a smooth joint are two series graphs; across the
    corner they stay on the pieces; errors and deviations are those of the pieces."""
    n = 240
    s = np.linspace(0.0, SMOOTH_JOINTS.length, n + 1)
    fast, slow = ChordEvaluator(SMOOTH_JOINTS, s), ChordEvaluator(SMOOTH_JOINTS, s, analytic=False, both_directions=True)
    kinds = fast.graphs[:, 0]
    two = np.diff(fast._first) == 2
    corner = SMOOTH_JOINTS.segment_offsets[2]
    at_corner = (fast.starts < corner) & (fast.ends > corner)
    assert two.sum() == 5 and at_corner.sum() == 1  # three knots, one smooth joint, one corner
    assert np.all(kinds[two & ~at_corner] == LOCAL_GRAPHS)
    assert np.all(kinds[at_corner] == LOCAL_NONE)
    assert np.all(slow.graphs[two, 0] == LOCAL_NONE)
    rng = np.random.default_rng(5)
    polar = -np.diff(polar_angles(fast.points))
    for alpha in (np.zeros(n), polar, rng.uniform(-0.02, 0.02, n), rng.uniform(-0.3, 0.3, n)):
        np.testing.assert_allclose(fast.errors(alpha), slow.errors(alpha), rtol=0, atol=1e-12)
        (e1, g1), (e0, g0) = fast.deviations(alpha, 1), slow.deviations(alpha, 1)
        np.testing.assert_allclose(e1, e0, rtol=0, atol=1e-12)
        np.testing.assert_allclose(g1, g0, rtol=1e-9, atol=1e-12)


def test_two_graph_deviation_is_the_nearer_pieces():
    """A two-graph row measures the graph on the point's side first and the other only where
    it could be nearer: around every joint, at offsets up to 0.02 mm (where the nearer
    piece is often the other side's), its deviation is the projection on the pieces'."""
    n = 240
    fast = ChordEvaluator(SMOOTH_JOINTS, np.linspace(0.0, SMOOTH_JOINTS.length, n + 1))
    rows = np.flatnonzero(fast.graphs[:, 0] == LOCAL_GRAPHS)
    checked = 0
    for i in rows:
        row, (px, py) = fast.graphs[i], fast.start_points[i]
        jx, jy, ux, uy = row[_J_X], row[_J_Y], row[_G_UX], row[_G_UY]
        reach = min(row[_G_C], row[_B2 + _G_C])
        for t, d in itertools.product(np.linspace(-0.5, 0.5, 41) * reach, (-0.02, -0.005, -1e-4, 1e-4, 0.005, 0.02)):
            x, y = jx + t * ux - d * uy, jy + t * uy + d * ux
            found, e, _, _ = _graphs_deviation(row, px, py, x, y)
            if found:
                ref, _, _ = _deviation(x, y, fast._first[i], fast._first[i + 1], fast._kernel_pieces)
                assert abs(e - ref) <= 1e-12, (i, t, d, e, ref)
                checked += 1
    assert checked >= 0.9 * len(rows) * 41 * 6
