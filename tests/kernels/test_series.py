"""Chebyshev series (``postproc._kernels.series``): the fused sums are the separate ones,
bit for bit.
"""

import numpy as np
from kernel_shapes import CHAIN, evaluator

from postproc._kernels import LOCAL_GRAPH
from postproc._kernels.layout import _G0, GRAPH_DEGREE
from postproc._kernels.series import _clenshaw, _piece, _series, _series3


def test_fused_series_are_the_separate_ones_bit_for_bit():
    """The piece and the graph series are summed in one Clenshaw loop each (three series
    whose recurrences overlap): the same bits as one loop per series, at every degree."""
    ev = evaluator(CHAIN, step=0.3)
    pc = ev.pieces
    rng = np.random.default_rng(3)
    for j in range(len(pc.degree)):
        for deg in range(0, 17):
            degree = np.full(len(pc.degree), deg, dtype=np.int64)
            for sigma in (0.0, 1.0, *rng.uniform(0.0, 1.0, 3)):
                x = 2.0 * sigma - 1.0
                a, b, c = (_clenshaw(pc.coeffs, j, deg, x), _clenshaw(pc.d1, j, max(deg - 1, 0), x),
                           _clenshaw(pc.d2, j, max(deg - 2, 0), x))
                assert _piece(pc.coeffs, pc.d1, pc.d2, degree, j, sigma) == (a[0], a[1], 2 * b[0], 2 * b[1], 4 * c[0], 4 * c[1])
    rows = ev.graphs[ev.graphs[:, 0] == LOCAL_GRAPH]
    assert len(rows)
    for row in rows:
        for deg in range(0, GRAPH_DEGREE + 1):
            for t in (-1.0, 1.0, *rng.uniform(-1.0, 1.0, 3)):
                separate = tuple(_series(row, _G0 + i * (GRAPH_DEGREE + 1), deg, t) for i in range(3))
                assert _series3(row, _G0, GRAPH_DEGREE + 1, deg, t) == separate
