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
