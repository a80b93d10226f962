"""The C-acceleration coupling (``postproc._kernels.coupling``): the optimum of a brute-force
dynamic programme in numpy.
"""

import numpy as np
import pytest
from kernel_shapes import SPIRAL, evaluator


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
