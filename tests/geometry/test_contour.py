"""Contour evaluation: the point-only path against the full frame."""

import numpy as np

import postproc


def test_points_on_are_frame_ons_points_bit_for_bit():
    """``Contour.points_on`` (the allowable-feed analysis's interval ends) gives the points of
    ``frame_on`` exactly, on lines, arcs of both senses and a spline, in any order."""
    part = postproc.read("samples/watch_plate.dxf")  # lines, arcs, a spline groove
    kinds = {seg.kind for c in part.contours for seg in c.segments}
    assert {"line", "arc"} <= kinds and len(kinds) == 3
    rng = np.random.default_rng(5)
    for contour in part.contours:
        lengths = np.diff(np.append(contour.segment_offsets, contour.length))
        index = rng.integers(0, len(contour.segments), (40, 7))
        local = rng.uniform(0.0, 1.0, index.shape) * lengths[index]
        local[0] = 0.0
        local[1] = lengths[index[1]]
        assert np.array_equal(contour.points_on(index, local), contour.frame_on(index, local)[0])


def test_spline_parameters_of_a_contour_are_each_segments_own_bit_for_bit():
    """The B-spline segments of a contour invert their arc lengths in one compiled call
    (``Contour.spline_parameters``): the same u, bit for bit, as each segment's own
    ``parameter_at``, clipped to the segment alike; NaN on the other segments. The
    contour's points and frames on them are the segments' own."""
    from postproc.geometry import Contour, Line, Spline

    rng = np.random.default_rng(5)
    segments, start = [], np.zeros(2)
    for i in range(6):
        if i % 3 == 2:
            end = start + rng.uniform(0.5, 1.5, 2)
            segments.append(Line(start, end))
        else:
            inner = start + rng.uniform(-1.0, 2.0, (2 + i % 2, 2))
            end = start + rng.uniform(0.5, 2.0, 2)
            degree = len(inner) + 1
            segments.append(Spline(np.vstack([start, inner, end]), [0.0] * (degree + 1) + [1.0] * (degree + 1), degree))
        start = segments[-1].end
    contour = Contour(tuple(segments))
    index = rng.integers(0, len(segments), 500)
    local = rng.uniform(-0.1, 1.1, 500) * contour.segment_lengths[index]
    u = contour.spline_parameters(index, local)
    for i, seg in enumerate(segments):
        at = index == i
        if seg.kind == "spline":
            assert np.array_equal(u[at], seg.parameter_at(local[at]))
        else:
            assert np.isnan(u[at]).all()
    inside = np.clip(local, 0.0, contour.segment_lengths[index])
    points = contour.points_on(index, inside)
    point, tangent, kappa = contour.frame_on(index, inside)
    for i, seg in enumerate(segments):
        at = index == i
        p, t, k = seg.frame(inside[at])
        assert np.array_equal(points[at], p) and np.array_equal(point[at], p)
        assert np.array_equal(tangent[at], t) and np.array_equal(kappa[at], k)
