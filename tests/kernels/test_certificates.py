"""Certificates of a unique foot point (``postproc._kernels.certificates``): where one
holds, the one directed distance computed is the Hausdorff distance of both; the bound
behind them holds; corners and swings past an arc's centre are not certified.
"""

import numpy as np
import pytest
from kernel_shapes import CHAIN, LINES_ARCS, SMOOTH_JOINTS, SPIRAL, _noisy_lines_arcs, evaluator, lines_arcs_chain

from postproc._kernels import LOCAL_GRAPHS, LOCAL_PAIR
from postproc._kernels.certificates import _unique_foot, chord_offset_bound
from postproc._kernels.layout import _G_TURN
from postproc.chord import ChordEvaluator
from postproc.geometry import Arc, Contour
from postproc.kinematics import polar_angles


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
                _unique_foot(one.graphs[i], *one.start_points[i], *one.end_points[i], alpha[i]) for i in range(n)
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
        bound = chord_offset_bound(p[0], p[1], q[0], q[1], a)
        assert largest <= bound * (1 + 1e-12) + 1e-15
        tight += largest > 0.5 * bound
    assert tight > 100  # and not loose by more than 2× in most cases


def test_arc_certificate_fails_where_the_path_swings_past_the_centre():
    arc = Contour((Arc((0.0, 0.0), 0.5, 0.0, 1.0),))
    ev = ChordEvaluator(arc, np.linspace(0.0, 0.5, 3), (-4.0, 0.0))  # the arc 4 mm from the table centre
    row, p, q = ev.graphs[0], ev.start_points[0], ev.end_points[0]
    # B ≈ |α| c / 4 + (2/27) α² (|p| + |q|) against h / 2 = ρ cos(¼) / 2 = 0.242 mm
    assert _unique_foot(row, *p, *q, 0.5)  # B = 0.216
    assert not _unique_foot(row, *p, *q, 0.6)  # B = 0.310: both directions, on the closed forms
    reference = ChordEvaluator(arc, np.linspace(0.0, 0.5, 3), (-4.0, 0.0), analytic=False, both_directions=True)
    for a in (0.1, 0.5, 0.6, 1.5):
        np.testing.assert_allclose(ev.errors(np.full(2, a)), reference.errors(np.full(2, a)), rtol=1e-12)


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
    kinds, turn = one.graphs[:, 0], one.graphs[:, _G_TURN]
    joint = (kinds == LOCAL_PAIR) | (kinds == LOCAL_GRAPHS)
    rng = np.random.default_rng(4)
    searched = resolve_redundancy(one).alpha_rad
    certified_any = 0
    for alpha in (np.zeros(n), -np.diff(polar_angles(one.points)), rng.uniform(-0.03, 0.03, n), searched):
        certified = np.array([_unique_foot(one.graphs[i], *one.start_points[i], *one.end_points[i], alpha[i]) for i in range(n)])
        assert not np.any(certified & joint & (turn > 1e-6))  # corners: both directions
        certified_any += np.sum(certified & joint)
        np.testing.assert_allclose(one.errors(alpha), both.errors(alpha), rtol=1e-12, atol=1e-13)
    assert certified_any > 0
    np.testing.assert_allclose(resolve_redundancy(one).chord_error_mm, both.errors(searched), rtol=1e-12, atol=1e-13)


def _polygon_chain(seed):
    """A chain of 60 short lines and arcs 2–8 mm from the centre, every joint a corner of
    0.002–0.3 rad to either side (a drawing's polylines)."""
    return lines_arcs_chain(np.random.default_rng(seed), 60, (0.02, 0.15), 0.2,
                            lambda rng: rng.choice([-1.0, 1.0]) * 10.0 ** rng.uniform(-2.7, -0.5))


def _to_polyline(points, polyline):
    """Exact distances from ``points`` to the polyline through ``polyline`` (point to segment)."""
    start, edge = polyline[:-1], np.diff(polyline, axis=0)
    length2 = np.einsum("ij,ij->i", edge, edge)
    out = np.empty(len(points))
    for k, x in enumerate(points):
        t = np.clip(np.einsum("ij,ij->i", x - start, edge) / length2, 0.0, 1.0)
        out[k] = np.hypot(*(start + t[:, None] * edge - x).T).min()
    return out


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_a_corner_piece_whose_tangents_miss_the_paths_headings_is_measured_at_its_vertex(seed):
    """Across a corner, a piece whose tangents lie on one side of every heading of the path
    (``_corner_pieces``) has its farthest point from the path at the vertex: the error
    with that one projection in place of the piece's samples equals the one of both
    directions sampled on the same closed forms (and, to the 1e-8 of the chord errors, on
    the pieces), and on a dense sampling of the piece (an independent brute force) no
    point is farther from the path than the vertex. Both kinds occur: a corner whose two
    pieces qualify (the path inside its turn), and one whose vertex is near an end of the
    interval, only the short piece qualifying."""
    from postproc._kernels.certificates import _corner_pieces
    from postproc._kernels.layout import _BX, _BY, _P1
    from postproc.kinematics import relative_path

    contour = _polygon_chain(seed)
    s = np.linspace(0.0, contour.length, 400)
    one = ChordEvaluator(contour, s)
    both = ChordEvaluator(contour, s, both_directions=True)
    reference = ChordEvaluator(contour, s, analytic=False, both_directions=True)
    kinds = one.graphs[:, 0]
    rng = np.random.default_rng(seed)
    tau = np.linspace(0.0, 1.0, 20001)
    certified = {1: 0, 2: 0, 3: 0}
    for alpha in (-np.diff(polar_angles(one.points)), rng.uniform(-0.01, 0.01, len(one))):
        errors = one.errors(alpha)
        # to rounding: the coordinates are up to 8 mm, whose ulp is 1.8e-15 mm
        np.testing.assert_allclose(errors, both.errors(alpha), rtol=1e-12, atol=2e-15)
        np.testing.assert_allclose(errors, reference.errors(alpha), rtol=1e-8, atol=1e-13)
        for i in np.flatnonzero(kinds == LOCAL_PAIR):
            (px, py), (qx, qy), a = one.start_points[i], one.end_points[i], alpha[i]
            c, sn = np.cos(a), np.sin(a)
            dx, dy = c * qx - sn * qy - px, sn * qx + c * qy - py
            pieces = _corner_pieces(one.graphs[i], px, py, qx, qy, dx, dy, a)
            if not pieces:
                continue
            certified[pieces] += 1
            path = relative_path(one.start_points[i:i + 1], one.end_points[i:i + 1], alpha[i:i + 1], tau)[0]
            vertex = one.graphs[i, [_P1 + _BX, _P1 + _BY]]
            at_vertex = _to_polyline(vertex[None], path)[0]
            # each qualifying piece, densely: the contour from the interval's start to the
            # vertex (the segment boundary inside the interval) or from it to the end
            joint = contour.segment_offsets[np.searchsorted(contour.segment_offsets, s[i], side="right")]
            for bit, (a_s, b_s) in ((1, (s[i], joint)), (2, (joint, s[i + 1]))):
                if pieces & bit:
                    desired = contour.point(np.linspace(a_s, b_s, 101)) - np.asarray(one.center)
                    assert _to_polyline(desired, path).max() <= at_vertex * (1 + 1e-6) + 1e-15
    assert certified[3] >= 20 and certified[1] + certified[2] >= 20, certified


def test_a_point_nearest_to_the_paths_end_sample_is_projected_inside_too():
    """A path cut bending back at a large table increment (−0.196 rad on a 0.061 mm chord
    4.4 mm from the centre): for desired points past its bulge, the path's end is the
    nearest sample while the foot point lies inside. Both directions computed equal a
    dense brute force (200 001 path points, exact point-to-segment distances both ways),
    as the one direction does; from the end sample alone the desired→actual distance came
    out 0.33 % high."""
    from postproc.geometry import Line
    from postproc.kinematics import relative_path

    p, q, a = np.array([3.94160402, 2.01708267]), np.array([3.91305686, 1.96311548]), -0.19571434151601305
    contour = Contour((Line(p, q),))
    s = np.array([0.0, contour.length])
    both = ChordEvaluator(contour, s, both_directions=True).errors(np.array([a]))[0]
    one = ChordEvaluator(contour, s).errors(np.array([a]))[0]
    path = relative_path(p[None], q[None], np.array([a]), np.linspace(0.0, 1.0, 200_001))[0]
    line = p + np.linspace(0.0, 1.0, 20_001)[:, None] * (q - p)

    t = np.clip((path - p) @ (q - p) / ((q - p) @ (q - p)), 0.0, 1.0)  # actual→desired: a segment
    backward = np.hypot(*(p + t[:, None] * (q - p) - path).T).max()
    forward = _to_polyline(line[::20], path).max()
    exact = max(backward, forward)
    assert forward < backward
    assert both == pytest.approx(exact, rel=1e-8)
    assert one == pytest.approx(exact, rel=1e-8)


@pytest.mark.parametrize("seed", [1, 2])
def test_an_interval_across_several_joints_measures_its_lines_and_arcs_in_closed_form(seed):
    """An interval over three or more lines and arcs (no closed-form row: LOCAL_NONE) takes
    the distance from a path point to each line or arc piece in closed form, not by Newton
    on the piece's series, and measures an end piece whose tangents miss every heading of
    the path at its vertex (``_end_pieces_at_vertices``): equal to the series reference
    (``analytic=False``, both directions) to the 1e-8 of the chord errors, no point of a
    qualifying piece farther from the path than its vertex (exact point-to-polyline
    distances), and the errors equal to an exact brute force (dense path and pieces, both
    ways) on a few intervals."""
    from postproc._kernels.certificates import _end_pieces_at_vertices
    from postproc.kinematics import relative_path

    contour = _polygon_chain(seed)
    s = np.linspace(0.0, contour.length, 60)  # ~0.1 mm intervals over 0.02–0.15 mm segments
    one = ChordEvaluator(contour, s)
    reference = ChordEvaluator(contour, s, analytic=False, both_directions=True)
    several = np.flatnonzero(one.graphs[:, 0] == 0.0)
    assert several.size >= 10 and np.all(np.diff(one._first)[several] >= 3)
    assert np.all(one._closed_pieces[:, 0] > 0.0)  # every piece a line or an arc
    rng = np.random.default_rng(seed)
    certified = {0: 0, 1: 0, 2: 0, 3: 0}
    for alpha in (-np.diff(polar_angles(one.points)), rng.uniform(-0.02, 0.02, len(one))):
        errors = one.errors(alpha)
        np.testing.assert_allclose(errors[several], reference.errors(alpha)[several], rtol=1e-8, atol=1e-13)
        tau = np.linspace(0.0, 1.0, 4001)
        for i in several:  # the end pieces measured at their vertex: none farther from the path
            (px, py), (qx, qy), a = one.start_points[i], one.end_points[i], alpha[i]
            c, sn = np.cos(a), np.sin(a)
            dx, dy = c * qx - sn * qy - px, sn * qx + c * qy - py
            lo, hi = one._first[i], one._first[i + 1]
            ends = _end_pieces_at_vertices(one._closed_pieces, lo, hi, px, py, qx, qy, dx, dy, a)
            certified[ends] += 1
            path = relative_path(one.start_points[i:i + 1], one.end_points[i:i + 1], alpha[i:i + 1],
                                 np.linspace(0.0, 1.0, 20001))[0]
            pc = one.pieces
            for bit, j, vertex in ((1, lo, pc.b[lo]), (2, hi - 1, pc.a[hi - 1])):
                if ends & bit:
                    at_vertex = _to_polyline(contour.point(np.array([vertex])) - np.asarray(one.center), path)[0]
                    piece = contour.point(np.linspace(pc.a[j], pc.b[j], 101)) - np.asarray(one.center)
                    assert _to_polyline(piece, path).max() <= at_vertex * (1 + 1e-6) + 1e-15
        for i in several[:: max(1, several.size // 4)]:
            path = relative_path(one.start_points[i:i + 1], one.end_points[i:i + 1], alpha[i:i + 1], tau)[0]
            # the pieces densely, with their vertices (where the distance peaks sharply)
            inside = contour.segment_offsets[(contour.segment_offsets > s[i]) & (contour.segment_offsets < s[i + 1])]
            desired = contour.point(np.sort(np.concatenate([np.linspace(s[i], s[i + 1], 4001), inside])))
            desired -= np.asarray(one.center)
            exact = max(_to_polyline(path[::4], desired).max(), _to_polyline(desired[::4], path).max(),
                        _to_polyline(contour.point(inside) - np.asarray(one.center), path).max())
            assert errors[i] == pytest.approx(exact, rel=1e-5)
    assert certified[1] + certified[2] + certified[3] >= 5, certified
