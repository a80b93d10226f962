"""Sampling (postproc.sampling): interval counts, equal arc-length samples, samples per
segment, the blocks planning works in — against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from postproc.geometry import Arc, Contour, Line
from postproc.sampling import blocks, closed_form, interval_count, sample_contour, sample_segments, samplewise


@pytest.mark.parametrize(
    "length, step, expected",
    [(1.0, 0.05, 20), (1.0 + 1e-12, 0.05, 20), (1.001, 0.05, 21), (0.01, 0.05, 1), (0.0, 0.05, 1), (3.0, 1.0, 3)],
)
def test_interval_count_is_the_ceiling(length, step, expected):
    assert interval_count(length, step) == expected


def test_samples_are_equal_arc_lengths_ending_on_the_length():
    contour = Contour((Line((0.0, 0.0), (1.0, 0.0)), Arc((1.0, 0.5), 0.5, -math.pi / 2, math.pi)))
    length = 1.0 + 0.5 * math.pi
    s = sample_contour(contour, 10.0, 0.005)
    n = math.ceil(length / 0.05)
    assert len(s) == n + 1 and s[0] == 0.0 and s[-1] == contour.length
    np.testing.assert_allclose(np.diff(s), length / n, rtol=1e-12)


def test_samples_per_segment_put_a_sample_on_every_joint():
    contour = Contour((Line((0.0, 0.0), (1.0, 0.0)), Line((1.0, 0.0), (1.0, 0.3))))
    s = sample_segments(contour, [10.0, 2.0], 0.005)  # steps 0.05 and 0.01 mm
    assert len(s) == 20 + 30 + 1
    assert s[20] == 1.0 and s[-1] == contour.length
    np.testing.assert_allclose(np.diff(s[:21]), 0.05, rtol=1e-12)
    np.testing.assert_allclose(np.diff(s[20:]), 0.01, rtol=1e-9)


@pytest.mark.parametrize("n, size", [(0, 5), (4, 5), (5, 5), (9, 5), (10, 5), (23, 5), (7, 1)])
def test_blocks_cover_in_order_with_no_tiny_piece(n, size):
    got = list(blocks(n, size))
    if n == 0:
        assert got == [(0, 0)]
        return
    assert got[0][0] == 0 and got[-1][1] == n
    assert all(a[1] == b[0] for a, b in zip(got, got[1:]))
    assert all(size <= hi - lo <= 2 * size - 1 for lo, hi in got) or len(got) == 1
    assert len(got) == max(1, n // size)


def test_contour_kinds():
    lines_arcs = Contour((Line((0.0, 0.0), (1.0, 0.0)), Arc((1.0, 0.5), 0.5, -math.pi / 2, math.pi)))
    assert closed_form(lines_arcs) and samplewise(lines_arcs)
