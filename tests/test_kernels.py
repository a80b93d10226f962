"""The compiled kernels' shortcuts against the slow ways they replace.

* the chord-frame graph of an interval (Newton on x) gives the same chord errors and
  deviations as the projection on the Chebyshev pieces from the nearest sample, and so
  do the two graphs of an interval across a smooth joint or a spline knot;
* the closed forms of intervals on one line or arc give those of the pieces;
* where the foot point is proved unique, the one directed distance computed is the
  Hausdorff distance of both;
* the exact minimax step equals the minimum over every crossing of the lines;
* the fused series sums are the separate ones, bit for bit;
* the compiled coupling is the optimum of a brute-force dynamic programme in numpy;
* the in-place unwrap of the polar angles is numpy's, bit for bit.
"""

import itertools
import math

import numpy as np
import pytest

from postproc import _kernels
from postproc.chord import ChordEvaluator
from postproc.geometry import Arc, Contour, Line, Spline, parametric
from postproc.kinematics import polar_angles

SPIRAL = parametric(lambda u: np.exp(u) * np.cos(u), lambda u: np.exp(u) * np.sin(u), 0.0, 1.2).contours[0]
CHAIN = Contour(
    (
        Line((3.0, 0.0), (3.0, 1.0)),
        Arc((2.0, 1.0), 1.0, 0.0, 1.3),
        Spline([[2.0 + math.cos(1.3), 1.0 + math.sin(1.3)], [1.9, 2.4], [1.2, 2.6], [0.6, 2.2]], [0, 0, 0, 0, 1, 1, 1, 1], 3),
    )
)


def evaluator(contour, step=0.05, **options):
    n = max(1, math.ceil(contour.length / step - 1e-9))
    return ChordEvaluator(contour, np.linspace(0.0, contour.length, n + 1), **options)


def without_graphs(ev):
    ev.graphs
    ev._graphs = np.zeros_like(ev._graphs)  # every row invalid: the general projection
    return ev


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


#: Lines and arcs both ways round, tangent and with corners, 1–6 mm from the table centre.
LINES_ARCS = Contour(
    (
        Line((3.0, 0.0), (3.0, 1.0)),
        Arc((2.0, 1.0), 1.0, 0.0, 1.3),
        Arc((2.0 + 1.5 * math.cos(1.3), 1.0 + 1.5 * math.sin(1.3)), 0.5, 1.3 + math.pi, -2.0),
        Line((2.0 + 1.5 * math.cos(1.3) + 0.5 * math.cos(1.3 + math.pi - 2.0), 1.0 + 1.5 * math.sin(1.3) + 0.5 * math.sin(1.3 + math.pi - 2.0)), (-1.0, 4.0)),
        Line((-1.0, 4.0), (-2.0, 1.0)),
        Arc((-2.0, 0.0), 1.0, math.pi / 2, 2.5),
    )
)


@pytest.mark.parametrize("center", [(0.0, 0.0), (2.0, 1.0)], ids=["off-centre arcs", "an arc about the table centre"])
def test_closed_forms_agree_with_the_pieces(center):
    s = np.linspace(0.0, LINES_ARCS.length, 181)
    closed = ChordEvaluator(LINES_ARCS, s, center)
    pieces = ChordEvaluator(LINES_ARCS, s, center, analytic=False, both_directions=True)
    without_graphs(pieces)
    assert closed._line_arc.all() and set(closed.graphs[:, 0]) == {_kernels.LOCAL_LINE, _kernels.LOCAL_ARC, _kernels.LOCAL_PAIR}
    n = len(closed)
    rng = np.random.default_rng(11)
    polar = -np.diff(polar_angles(closed.points))
    # small increments, the polar ones, and large ones (no certificate: redone on pieces)
    for alpha in (np.zeros(n), polar, rng.uniform(-0.02, 0.02, n), rng.uniform(-1.0, 1.0, n)):
        np.testing.assert_allclose(closed.errors(alpha), pieces.errors(alpha), rtol=0, atol=1e-12)
        # the pieces' foot points stop at DEVIATION_DONE: ~1e-11 of a deviation far away
        (e1, g1), (e0, g0) = closed.deviations(alpha, 1), pieces.deviations(alpha, 1)
        np.testing.assert_allclose(e1, e0, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(g1, g0, rtol=1e-10, atol=1e-12)


def test_certified_intervals_need_one_direction():
    """Where the foot point on the desired piece is unique (``_unique_foot``), desired→actual
    ≤ actual→desired: the error computed one way equals the one computed both ways."""
    rng = np.random.default_rng(12)
    for contour in (SPIRAL, CHAIN, LINES_ARCS):
        one = evaluator(contour, analytic=False)
        both = evaluator(contour, analytic=False, both_directions=True)
        n = len(one)
        polar = -np.diff(polar_angles(one.points))
        for alpha in (polar, rng.uniform(-0.05, 0.05, n), 3.0 * polar):
            certified = np.array([
                _kernels._unique_foot(one.graphs[i], *one.start_points[i], *one.end_points[i], alpha[i]) for i in range(n)
            ])
            assert certified.mean() > 0.5
            np.testing.assert_allclose(one.errors(alpha), both.errors(alpha), rtol=1e-12, atol=1e-15)


def test_chord_offset_bound_holds():
    """B of ``_unique_foot`` against the largest |A(τ) − L(τ)| on a dense τ grid."""
    from postproc.kinematics import relative_path

    rng = np.random.default_rng(13)
    tau = np.linspace(0.0, 1.0, 4001)
    tight = 0
    for _ in range(400):
        p = rng.normal(size=2) * 10.0 ** rng.uniform(-1, 1.3)
        q = p + rng.normal(size=2) * 10.0 ** rng.uniform(-3, 0)
        a = rng.normal() * 10.0 ** rng.uniform(-5, 0.5)
        offset = relative_path(p[None], q[None], np.array([a]), tau[None])[0] - (p + tau[:, None] * (q - p))
        largest = np.hypot(offset[:, 0], offset[:, 1]).max()
        bound = _kernels.chord_offset_bound(p[0], p[1], q[0], q[1], a)
        assert largest <= bound * (1 + 1e-12) + 1e-15
        tight += largest > 0.5 * bound
    assert tight > 100  # and not loose by more than 2× in most cases


def test_arc_certificate_fails_where_the_path_swings_past_the_centre():
    arc = Contour((Arc((0.0, 0.0), 0.5, 0.0, 1.0),))
    ev = ChordEvaluator(arc, np.linspace(0.0, 0.5, 3), (-4.0, 0.0))  # the arc 4 mm from the table centre
    row, p, q = ev.graphs[0], ev.start_points[0], ev.end_points[0]
    # B ≈ |α| c / 4 + (2/27) α² (|p| + |q|) against h / 2 = ρ cos(¼) / 2 = 0.242 mm
    assert _kernels._unique_foot(row, *p, *q, 0.5)  # B = 0.216
    assert not _kernels._unique_foot(row, *p, *q, 0.6)  # B = 0.310: both directions, on the closed forms
    reference = ChordEvaluator(arc, np.linspace(0.0, 0.5, 3), (-4.0, 0.0), analytic=False, both_directions=True)
    for a in (0.1, 0.5, 0.6, 1.5):
        np.testing.assert_allclose(ev.errors(np.full(2, a)), reference.errors(np.full(2, a)), rtol=1e-12)


def test_intervals_across_a_joint_of_lines_and_arcs_are_closed_forms():
    ev = ChordEvaluator(LINES_ARCS, np.linspace(0.0, LINES_ARCS.length, 181))
    kinds = ev.graphs[:, 0]
    assert np.sum(kinds == _kernels.LOCAL_PAIR) == len(LINES_ARCS.segments) - 1  # one per joint
    assert len(ev.pieces.a) == 0  # nothing left for the pieces


def test_no_graph_where_an_interval_has_several_pieces_or_a_cusp():
    corner = Contour((Line((0.0, 0.0), (1.0, 0.0)), Line((1.0, 0.0), (1.0, 1.0))))
    ev = ChordEvaluator(corner, np.array([0.0, 0.97, 1.03, 2.0]), analytic=False)
    assert ev.graphs[:, 0].tolist() == [1.0, 0.0, 1.0]
    ev = ChordEvaluator(corner, np.array([0.0, 0.97, 1.03, 2.0]))  # closed forms, the corner too
    assert ev.graphs[:, 0].tolist() == [_kernels.LOCAL_LINE, _kernels.LOCAL_PAIR, _kernels.LOCAL_LINE]
    assert ev._first.tolist() == [0, 0, 0, 0]
    involute = parametric(lambda u: np.cos(u) + u * np.sin(u), lambda u: np.sin(u) - u * np.cos(u), 0.0, 1.0).contours[0]
    assert evaluator(involute).graphs[0, 0] == 0.0  # s = u²/2: a cusp at u = 0


#: Two cubic splines with interior knots, joined tangent-continuously (the second's first
#: control leg continues the first's last), then a line at a corner.
_FIRST = np.array([[3.0, 0.0], [3.2, 0.5], [3.1, 1.1], [2.7, 1.6], [2.2, 1.9], [1.7, 2.0]])
_SECOND = np.array([_FIRST[-1], 2 * _FIRST[-1] - _FIRST[-2], [1.0, 2.4], [0.6, 2.0], [0.4, 1.5]])
SMOOTH_JOINTS = Contour(
    (
        Spline(_FIRST, [0, 0, 0, 0, 0.3, 0.6, 1, 1, 1, 1], 3),
        Spline(_SECOND, [0, 0, 0, 0, 0.5, 1, 1, 1, 1], 3),
        Line(_SECOND[-1], (1.5, 1.0)),
    )
)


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
    assert np.all(kinds[two & ~at_corner] == _kernels.LOCAL_GRAPHS)
    assert np.all(kinds[at_corner] == _kernels.LOCAL_NONE)
    assert np.all(slow.graphs[two, 0] == _kernels.LOCAL_NONE)
    rng = np.random.default_rng(5)
    polar = -np.diff(polar_angles(fast.points))
    for alpha in (np.zeros(n), polar, rng.uniform(-0.02, 0.02, n), rng.uniform(-0.3, 0.3, n)):
        np.testing.assert_allclose(fast.errors(alpha), slow.errors(alpha), rtol=0, atol=1e-12)
        (e1, g1), (e0, g0) = fast.deviations(alpha, 1), slow.deviations(alpha, 1)
        np.testing.assert_allclose(e1, e0, rtol=0, atol=1e-12)
        np.testing.assert_allclose(g1, g0, rtol=1e-9, atol=1e-12)


def test_fused_series_are_the_separate_ones_bit_for_bit():
    """The piece and the graph series are summed in one Clenshaw loop each (three series
    whose recurrences overlap): the same bits as one loop per series, at every degree."""
    ev = evaluator(CHAIN, step=0.3)
    pc, k = ev.pieces, _kernels
    rng = np.random.default_rng(3)
    for j in range(len(pc.degree)):
        for deg in range(0, 17):
            degree = np.full(len(pc.degree), deg, dtype=np.int64)
            for sigma in (0.0, 1.0, *rng.uniform(0.0, 1.0, 3)):
                x = 2.0 * sigma - 1.0
                a, b, c = (k._clenshaw(pc.coeffs, j, deg, x), k._clenshaw(pc.d1, j, max(deg - 1, 0), x),
                           k._clenshaw(pc.d2, j, max(deg - 2, 0), x))
                assert k._piece(pc.coeffs, pc.d1, pc.d2, degree, j, sigma) == (a[0], a[1], 2 * b[0], 2 * b[1], 4 * c[0], 4 * c[1])
    rows = ev.graphs[ev.graphs[:, 0] == k.LOCAL_GRAPH]
    assert len(rows)
    for row in rows:
        for deg in range(0, k.GRAPH_DEGREE + 1):
            for t in (-1.0, 1.0, *rng.uniform(-1.0, 1.0, 3)):
                separate = tuple(k._series(row, k._G0 + i * (k.GRAPH_DEGREE + 1), deg, t) for i in range(3))
                assert k._series3(row, k._G0, k.GRAPH_DEGREE + 1, deg, t) == separate


def test_two_graph_deviation_is_the_nearer_pieces():
    """A two-graph row measures the graph on the point's side first and the other only where
    it could be nearer: around every joint, at offsets up to 0.02 mm (where the nearer
    piece is often the other side's), its deviation is the projection on the pieces'."""
    n = 240
    fast = ChordEvaluator(SMOOTH_JOINTS, np.linspace(0.0, SMOOTH_JOINTS.length, n + 1))
    rows = np.flatnonzero(fast.graphs[:, 0] == _kernels.LOCAL_GRAPHS)
    pc, k = fast.pieces, _kernels
    checked = 0
    for i in rows:
        row, (px, py) = fast.graphs[i], fast.start_points[i]
        jx, jy, ux, uy = row[k._J_X], row[k._J_Y], row[k._G_UX], row[k._G_UY]
        reach = min(row[k._G_C], row[k._B2 + k._G_C])
        for t, d in itertools.product(np.linspace(-0.5, 0.5, 41) * reach, (-0.02, -0.005, -1e-4, 1e-4, 0.005, 0.02)):
            x, y = jx + t * ux - d * uy, jy + t * uy + d * ux
            found, e, _, _ = k._graphs_deviation(row, px, py, x, y)
            if found:
                ref, _, _ = k._deviation(x, y, fast._first[i], fast._first[i + 1], pc.coeffs, pc.d1, pc.d2, pc.degree, fast._desired, fast.grid)
                assert abs(e - ref) <= 1e-12, (i, t, d, e, ref)
                checked += 1
    assert checked >= 0.9 * len(rows) * 41 * 6


def _noisy_lines_arcs(seed):
    """Tangent chains of lines and arcs with a few corners, 2–8 mm from the centre."""
    rng = np.random.default_rng(seed)
    segments, point, heading = [], np.array([4.0, 0.0]), math.pi / 2
    for _ in range(14):
        if rng.random() < 0.5:
            end = point + rng.uniform(0.05, 0.4) * np.array([math.cos(heading), math.sin(heading)])
            segments.append(Line(point, end))
        else:
            radius, sweep = rng.uniform(0.3, 2.0), rng.uniform(-1.0, 1.0)
            normal = heading + math.copysign(math.pi / 2, sweep)
            center = point + radius * np.array([math.cos(normal), math.sin(normal)])
            start = math.atan2(point[1] - center[1], point[0] - center[0])
            segments.append(Arc(center, radius, start, sweep))
            end, heading = segments[-1].end, heading + sweep
        if rng.random() < 0.2:
            heading += rng.uniform(-0.5, 0.5)  # a corner
        point = np.asarray(end, dtype=float)
    return Contour(tuple(segments))


@pytest.mark.parametrize("contour", [SMOOTH_JOINTS, LINES_ARCS, _noisy_lines_arcs(1), _noisy_lines_arcs(2)],
                         ids=["spline knots", "lines and arcs", "chain 1", "chain 2"])
def test_certified_joints_need_one_direction(contour):
    """Across a tangent-continuous joint (two closed forms, or two graphs at a C¹ spline
    knot) the one-direction error (``_joint_certified``, sampled on each side of the
    joint's foot time) is the Hausdorff distance of both directions; corners are not
    certified; the search's own errors are the same."""
    from postproc.kinematics import resolve_redundancy

    n = 160
    s = np.linspace(0.0, contour.length, n + 1)
    one, both = ChordEvaluator(contour, s), ChordEvaluator(contour, s, both_directions=True)
    kinds, turn = one.graphs[:, 0], one.graphs[:, _kernels._G_TURN]
    joint = (kinds == _kernels.LOCAL_PAIR) | (kinds == _kernels.LOCAL_GRAPHS)
    rng = np.random.default_rng(4)
    searched = resolve_redundancy(one).alpha_rad
    certified_any = 0
    for alpha in (np.zeros(n), -np.diff(polar_angles(one.points)), rng.uniform(-0.03, 0.03, n), searched):
        certified = np.array([_kernels._unique_foot(one.graphs[i], *one.start_points[i], *one.end_points[i], alpha[i]) for i in range(n)])
        assert not np.any(certified & joint & (turn > 1e-6))  # corners: both directions
        certified_any += np.sum(certified & joint)
        np.testing.assert_allclose(one.errors(alpha), both.errors(alpha), rtol=1e-12, atol=1e-13)
    assert certified_any > 0
    np.testing.assert_allclose(resolve_redundancy(one).chord_error_mm, both.errors(searched), rtol=1e-12, atol=1e-13)


def test_compiled_de_boor_is_scipys_bspline():
    """Spline pieces' nodes come from a compiled de Boor evaluation of all B-spline
    segments at once: the same points as each segment's scipy BSpline, rational or not,
    degrees 1–5, repeated knots, at the ends of the range too."""
    rng = np.random.default_rng(11)
    segments = []
    for degree in (1, 2, 3, 4, 5, 3, 2):
        n = degree + 1 + int(rng.integers(0, 5))
        inner = np.sort(rng.uniform(0.0, 1.0, n - degree - 1))
        if inner.size >= 2:
            inner[1] = inner[0]  # a double knot
        knots = np.concatenate([np.zeros(degree + 1), inner, np.ones(degree + 1)]) * rng.uniform(0.5, 3.0)
        weights = rng.uniform(0.3, 3.0, n) if rng.random() < 0.5 else None
        segments.append(Spline(rng.uniform(-5.0, 5.0, (n, 2)), knots, degree, weights))
    contour = Contour(tuple(segments))  # not connected: only the table is used
    table = contour.spline_table
    piece = np.repeat(np.arange(len(segments)), 40)
    u = np.empty((len(piece), 9))
    for i, seg in enumerate(piece):
        lo, hi = segments[seg].u_range
        u[i] = np.concatenate([[lo, hi], rng.uniform(lo, hi, 7)])
    out = np.empty(u.shape + (2,))
    _kernels.spline_points(table["knots"], table["coefs"], table["knot_start"], table["coef_start"], table["count"],
                           table["degree"], piece.astype(np.int64), u, out)
    expected = np.stack([segments[seg].point_at_parameter(u[i]) for i, seg in enumerate(piece)])
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-13)


def test_minimax_step_is_the_exact_minimum():
    rng = np.random.default_rng(0)
    for _ in range(500):
        m = int(rng.integers(1, 16))
        e = rng.normal(size=m) * 10.0 ** rng.uniform(-12, -3)
        g = rng.normal(size=m) * 10.0 ** rng.uniform(-6, 0)
        width = 10.0 ** rng.uniform(-6, 0)

        def f(x):
            return np.max(np.abs(e[None, :] + g[None, :] * np.atleast_1d(x)[:, None]), axis=1)

        # the minimum of a convex piecewise-linear function is at a crossing or an end
        crossings = [-width, width] + [
            (s * e[b] - e[a]) / (g[a] - s * g[b]) for a, b in itertools.product(range(m), repeat=2) for s in (1, -1) if g[a] != s * g[b]
        ]
        exact = f(np.clip(np.array(crossings), -width, width)).min()
        got = _kernels._minimax(e, g, width)
        assert abs(got) <= width
        assert f(got)[0] <= exact * (1 + 1e-12) + 1e-300


def test_model_slope_is_the_models_derivative():
    """The search refines the bracketing model's roots by Newton: its value is the model's,
    and its slope the central difference of the model (error ~1e-9 at step 1e-6)."""
    rng = np.random.default_rng(1)
    for _ in range(200):
        px, py, qx, qy, mx, my = rng.uniform(-5.0, 5.0, 6)
        tx, ty = rng.normal(size=2)
        norm = math.hypot(tx, ty)
        tx, ty, kappa, a = tx / norm, ty / norm, rng.uniform(-3.0, 3.0), rng.uniform(-1.0, 1.0)

        def model(x):
            return _kernels._model_at(px, py, qx, qy, mx, my, tx, ty, kappa, math.cos(0.5 * x), math.sin(0.5 * x))

        value, slope = _kernels._model_slope(px, py, qx, qy, mx, my, tx, ty, kappa, a)
        assert value == pytest.approx(model(a), rel=1e-12, abs=1e-12)
        assert slope == pytest.approx((model(a + 1e-6) - model(a - 1e-6)) / 2e-6, rel=1e-7, abs=1e-7)


def test_compiled_coupling_is_the_numpy_dynamic_programme():
    """The compiled coupling's sliding-minimum Viterbi against the O(G²) programme in numpy,
    on a grid whose windows hold several levels (and the preferred increments between)."""
    from postproc.kinematics.redundant import _coupling_levels, _sampled_grid, couple_increments

    ev = evaluator(SPIRAL, step=0.1)
    limit, step = 0.03, 0.012
    preferred = np.linspace(-0.02, 0.025, len(ev))
    got = couple_increments(ev, preferred, limit, step)
    levels = _coupling_levels(limit, step)
    cands = np.vstack([np.broadcast_to(levels[:, None], (len(levels), len(ev))), preferred[None, :]])
    cost = _sampled_grid(ev, cands)
    reach = step * (1 + 1e-9)
    total = np.where(np.abs(cands[:, 0]) <= reach, cost[:, 0], np.inf)
    for k in range(1, len(ev)):
        jump = np.abs(cands[:, k][:, None] - cands[:, k - 1][None, :])
        total = np.where(jump <= reach, total[None, :], np.inf).min(axis=1) + cost[:, k]
    best = np.where(np.abs(cands[:, -1]) <= reach, total, np.inf).min()
    steps = np.abs(np.diff(np.concatenate([[0.0], got, [0.0]])))
    assert steps.max() <= reach
    picked = [cost[np.flatnonzero(cands[:, k] == got[k])[0], k] for k in range(len(ev))]
    assert sum(picked) == pytest.approx(best, rel=1e-12)


@pytest.mark.parametrize("block", [1, 3, 1000, 1 << 20])
def test_lean_unwrap_is_numpys_bit_for_bit(monkeypatch, block):
    import postproc.kinematics._base as base

    monkeypatch.setattr(base, "UNWRAP_BLOCK", block)
    rng = np.random.default_rng(5)
    for scale in (0.01, 1.0, 3.0, 10.0):
        theta = np.angle(np.exp(1j * np.cumsum(rng.normal(scale=scale, size=4000))))
        theta[rng.integers(0, 4000, 8)] = np.pi  # the ambiguous boundary, both signs
        theta[rng.integers(0, 4000, 8)] = -np.pi
        assert np.array_equal(base._unwrap(theta.copy()), np.unwrap(theta))
