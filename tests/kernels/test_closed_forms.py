"""Closed forms of intervals on lines and arcs (``postproc._kernels.closed_forms``): the
errors and deviations of the pieces, an interval across a joint included.
"""

import numpy as np
import pytest
from kernel_shapes import LINES_ARCS, without_graphs

from postproc._kernels import LOCAL_ARC, LOCAL_LINE, LOCAL_PAIR
from postproc.chord import ChordEvaluator
from postproc.kinematics import polar_angles


@pytest.mark.parametrize("center", [(0.0, 0.0), (2.0, 1.0)], ids=["off-centre arcs", "an arc about the table centre"])
def test_closed_forms_agree_with_the_pieces(center):
    s = np.linspace(0.0, LINES_ARCS.length, 181)
    closed = ChordEvaluator(LINES_ARCS, s, center)
    pieces = ChordEvaluator(LINES_ARCS, s, center, analytic=False, both_directions=True)
    without_graphs(pieces)
    assert closed._line_arc.all() and set(closed.graphs[:, 0]) == {LOCAL_LINE, LOCAL_ARC, LOCAL_PAIR}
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


def test_intervals_across_a_joint_of_lines_and_arcs_are_closed_forms():
    ev = ChordEvaluator(LINES_ARCS, np.linspace(0.0, LINES_ARCS.length, 181))
    kinds = ev.graphs[:, 0]
    assert np.sum(kinds == LOCAL_PAIR) == len(LINES_ARCS.segments) - 1  # one per joint
    assert len(ev.pieces.a) == 0  # nothing left for the pieces
