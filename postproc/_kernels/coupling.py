"""The C-acceleration coupling of the table increments: costs of candidate increments, and
the least-cost feasible sequence by dynamic programming (``postproc.kinematics.redundant``).
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import bare, kernel
from .deviations import JOINT_TERMS, _interval_deviations, _rotated_deviations_inline, _rotations
from .search import _xy_ok, _xy_ok_turned


@bare
def _score(interval, a, pieces, graph, taus, max_xy, work):
    """The coupling's cost of increment a: max |normal deviation| at ``taus``; inf where the
    gantry's move breaks the XY limit (except a = 0, the table still, always allowed).
    ``interval``: (px, py, qx, qy, lo, hi); ``work``: the deviations' arrays (e, g)."""
    px, py, qx, qy = interval[0], interval[1], interval[2], interval[3]
    if a != 0.0 and not _xy_ok(px, py, qx, qy, a, max_xy):
        return math.inf
    return _interval_deviations(interval, a, pieces, graph, taus, work[0], work[1])


@kernel
def scores(intervals, pieces, graphs, taus, cands, max_xy, out):
    """``_score`` of every candidate cands[j, k] of every interval k into out (G, n);
    ``intervals`` (p, q, first) as for ``search.search``."""
    p, q, first = intervals
    work = (np.empty(len(taus) + JOINT_TERMS), np.empty(len(taus) + JOINT_TERMS))
    for k in range(cands.shape[1]):
        interval = (p[k, 0], p[k, 1], q[k, 0], q[k, 1], first[k], first[k + 1])
        for j in range(cands.shape[0]):
            out[j, k] = _score(interval, cands[j, k], pieces, graphs[k], taus, max_xy, work)


@bare
def _level_costs(interval, pieces, graph, taus, grid, max_xy, work, cost):
    """``_score`` of every grid level for one interval into cost[:len(levels)], from the
    levels' rotations computed once for all intervals: ``grid`` (levels, turns, uniform),
    ``turns`` and ``uniform`` holding ``_rotations`` of each level."""
    levels, turns, uniform = grid
    px, py, qx, qy = interval[0], interval[1], interval[2], interval[3]
    e, g = work
    for j in range(len(levels)):
        a = levels[j]
        c_a, s_a = turns[j, 0], turns[j, 1]
        if a != 0.0 and math.isfinite(max_xy) and not _xy_ok_turned(px, py, qx, qy, c_a, s_a, max_xy):
            cost[j] = math.inf  # as ``_score``
        else:
            rotations = (c_a, s_a, turns[j, 2], turns[j, 3], turns[j, 4], turns[j, 5], uniform[j])
            cost[j] = _rotated_deviations_inline(interval, a, rotations, pieces, graph, taus, e, g)


@kernel
def couple(intervals, pieces, graphs, taus, levels, preferred, max_xy, reach, out):
    """Increments with |α_{k+1} − α_k| ≤ reach from rest to rest minimising Σ ``_score``, by
    dynamic programming (Viterbi) into out (n,); returns False if no sequence is feasible.
    ``intervals`` (p, q, first): as for ``search.search``.
    Each interval k's candidates are the increasing ``levels`` (L,), the same for every
    interval, then ``preferred[k]``. The levels reachable from a level form a window that
    slides as the level rises, so the best predecessor among them is a sliding minimum
    (a deque of increasing totals: O(L) per interval, not O(L²)), with the first of equal
    totals kept, as a scan in index order picks it. Memory: back pointers, n × (L + 1) int16."""
    p, q, first = intervals
    n_level, n = len(levels), len(preferred)
    n_cand = n_level + 1
    total, new_total, cost = np.empty(n_cand), np.empty(n_cand), np.empty(n_cand)
    back = np.empty((n, n_cand), dtype=np.int16)
    window = np.empty(n_level, dtype=np.int64)  # the deque
    work = (np.empty(len(taus) + JOINT_TERMS), np.empty(len(taus) + JOINT_TERMS))
    turns, uniform = np.empty((n_level, 6)), np.empty(n_level, dtype=np.bool_)  # every level's rotations, once
    for j in range(n_level):
        c_a, s_a, c_first, s_first, c_step, s_step, uniform[j] = _rotations(levels[j], taus)
        turns[j, 0], turns[j, 1], turns[j, 2], turns[j, 3], turns[j, 4], turns[j, 5] = c_a, s_a, c_first, s_first, c_step, s_step
    grid = (levels, turns, uniform)
    for k in range(n):
        interval = (p[k, 0], p[k, 1], q[k, 0], q[k, 1], first[k], first[k + 1])
        _level_costs(interval, pieces, graphs[k], taus, grid, max_xy, work, cost)
        cost[n_level] = _score(interval, preferred[k], pieces, graphs[k], taus, max_xy, work)
        if k == 0:
            for j in range(n_cand):
                a = levels[j] if j < n_level else preferred[0]
                total[j] = cost[j] if abs(a) <= reach else math.inf
            continue
        before = preferred[k - 1]
        head, tail, nxt = 0, 0, 0
        for j in range(n_level):
            level = levels[j]
            while nxt < n_level and abs(level - levels[nxt]) <= reach:  # entering the window
                while tail > head and total[window[tail - 1]] > total[nxt]:
                    tail -= 1
                window[tail] = nxt
                tail += 1
                nxt += 1
            while abs(level - levels[window[head]]) > reach:  # left behind (j itself stays)
                head += 1
            best, arg = total[window[head]], window[head]
            if abs(level - before) <= reach and total[n_level] < best:
                best, arg = total[n_level], n_level
            new_total[j] = best + cost[j]
            back[k, j] = arg
        best, arg = math.inf, 0  # the preferred increment: every candidate before it
        for i in range(n_cand):
            a = levels[i] if i < n_level else before
            if abs(preferred[k] - a) <= reach and total[i] < best:
                best, arg = total[i], i
        new_total[n_level] = best + cost[n_level]
        back[k, n_level] = arg
        total, new_total = new_total, total
    j, best = 0, math.inf
    for i in range(n_cand):
        a = levels[i] if i < n_level else preferred[n - 1]
        if abs(a) <= reach and total[i] < best:
            best, j = total[i], i
    if not math.isfinite(best):
        return False
    for k in range(n - 1, -1, -1):
        out[k] = levels[j] if j < n_level else preferred[k]
        j = back[k, j]
    return True
