"""Compiled passes of the feed scheduler (``postproc.schedule``); none allocates.

The path is a grid of arc lengths s_i (contour order; a corner appears twice, once per side,
joined by a step of length 0). At every grid point the joints' path derivatives
a_j = dq_j/ds and b_j = d²q_j/ds² are known, so with x = v² (v = ds/dt) and u = dv/dt a joint's
acceleration is a_j·u + b_j·x (TOPP-RA's linear form, Pham & Pham 2018). ``backward`` computes
the largest controllable x_i (from which the rest of the path can still be followed, down to
rest at the end), ``forward`` the greedy largest x_i from rest inside those sets; both hold the
acceleration constraint at the start of every grid step (collocation), ``sample`` turns the
profile into positions at given times (constant u per step: exact along the profile).
"""

from __future__ import annotations

import numpy as np

from ._jit import bare

#: |dq/ds| below this is a joint the path does not move at first order (pure x bound).
SLOPE_FLOOR = 1e-12


@bare
def backward(ds, slope, curve, max_accel, xcap, cap_code, controllable, code):
    """Controllable sets [0, controllable_i], and the code of what bounds each.

    ds : (M-1,) step lengths, 0 at a corner (speed continuous there)
    slope, curve : (M, J) dq/ds, d²q/ds²; max_accel : (M, J) the acceleration limits at each point
    xcap : (M,) the bound on x = v² at each point (feed, chord, velocities); cap_code : (M,)
    controllable, code : (M,) out. Acceleration of joint j is code 3 + 3j (the caller's table).
    """
    m = len(xcap)
    joints = slope.shape[1]
    controllable[m - 1] = xcap[m - 1]
    code[m - 1] = cap_code[m - 1]
    for i in range(m - 2, -1, -1):
        best = xcap[i]
        which = cap_code[i]
        nxt = controllable[i + 1]
        if ds[i] <= 0.0:
            if nxt < best:
                best = nxt
                which = code[i + 1]
            controllable[i] = best
            code[i] = which
            continue
        h = 2.0 * ds[i]
        # lower bounds on u: joint j: -A_j/|a_j| - (b_j/a_j) x ; next point: -x/h
        # upper bounds on u: joint j:  A_j/|a_j| - (b_j/a_j) x ; next point: (K - x)/h
        for p in range(joints + 1):
            if p < joints:
                ap = slope[i, p]
                if abs(ap) < SLOPE_FLOOR:
                    bp = abs(curve[i, p])
                    if bp > 0.0 and max_accel[i, p] / bp < best:
                        best = max_accel[i, p] / bp
                        which = 3 + 3 * p
                    continue
                c0 = -max_accel[i, p] / abs(ap)
                c1 = -curve[i, p] / ap
            else:
                c0 = 0.0
                c1 = -1.0 / h
            for q in range(joints + 1):
                if q < joints:
                    aq = slope[i, q]
                    if abs(aq) < SLOPE_FLOOR:
                        continue
                    d0 = max_accel[i, q] / abs(aq)
                    d1 = -curve[i, q] / aq
                else:
                    d0 = nxt / h
                    d1 = -1.0 / h
                coef = c1 - d1
                if coef > 0.0:
                    bound = (d0 - c0) / coef
                    if bound < best:
                        best = bound
                        if q == joints and p == joints:
                            which = code[i + 1]
                        elif q < joints:
                            which = 3 + 3 * q
                        else:
                            which = 3 + 3 * p
        if best < 0.0:
            best = 0.0
        controllable[i] = best
        code[i] = which


@bare
def forward(ds, slope, curve, max_accel, xcap, cap_code, controllable, code, x, step_code):
    """Greedy profile from rest: x_0 = 0, each step the largest u the joints and the next
    controllable set allow. x : (M,) out; step_code : (M,) out, what binds at each point."""
    m = len(xcap)
    joints = slope.shape[1]
    x[0] = 0.0
    for i in range(m - 1):
        xi = x[i]
        if ds[i] <= 0.0:
            x[i + 1] = min(xi, controllable[i + 1])
            step_code[i] = cap_code[i] if xi >= xcap[i] * (1.0 - 1e-6) else code[i + 1]
            continue
        h = 2.0 * ds[i]
        umax = (controllable[i + 1] - xi) / h
        which = code[i + 1]
        for j in range(joints):
            aj = slope[i, j]
            if abs(aj) < SLOPE_FLOOR:
                continue
            g = max_accel[i, j] / abs(aj) - curve[i, j] / aj * xi
            if g < umax:
                umax = g
                which = 3 + 3 * j
        nxt = xi + h * umax
        if nxt < 0.0:
            nxt = 0.0
        if nxt > controllable[i + 1]:
            nxt = controllable[i + 1]
        x[i + 1] = nxt
        if xi >= xcap[i] * (1.0 - 1e-6) and xcap[i] > 0.0:
            which = cap_code[i]
        step_code[i] = which
    step_code[m - 1] = cap_code[m - 1]


@bare
def step_times(ds, x, times):
    """Time at every grid point from the start (constant u per step: Δt = 2Δs/(v_i + v_{i+1})).
    times : (M,) out; a step between two points at rest takes +inf."""
    times[0] = 0.0
    for i in range(len(ds)):
        if ds[i] <= 0.0:
            times[i + 1] = times[i]
            continue
        v = np.sqrt(x[i]) + np.sqrt(x[i + 1])
        times[i + 1] = times[i] + (2.0 * ds[i] / v if v > 0.0 else np.inf)


@bare
def sample(grid, ds, x, times, lo, hi, query, out):
    """Arc length at each of the increasing times ``query`` along the profile between grid
    points lo and hi (inclusive): constant u per step, s = s_i + v_i τ + u τ²/2."""
    i = lo
    for k in range(len(query)):
        t = query[k]
        while i < hi - 1 and times[i + 1] <= t:
            i += 1
        if ds[i] <= 0.0 or times[i + 1] <= times[i]:
            out[k] = grid[i] if t <= times[i] else grid[i + 1]
            continue
        tau = t - times[i]
        v0 = np.sqrt(x[i])
        u = (x[i + 1] - x[i]) / (2.0 * ds[i])
        s = grid[i] + v0 * tau + 0.5 * u * tau * tau
        if s < grid[i]:
            s = grid[i]
        if s > grid[i + 1]:
            s = grid[i + 1]
        out[k] = s


@bare
def reach_min(grid, values, spread, out):
    """out_i = min over j of max(values_j, |grid_i − grid_j| − spread_j): a bound H_j on the
    length of any interval that touches the grid steps next to point j (of length spread_j)
    also bounds every interval that reaches from i to there. Far points bind nothing; the
    neighbours bind fully (their steps touch i)."""
    m = len(grid)
    widest = 0.0
    for j in range(m):
        if spread[j] > widest:
            widest = spread[j]
    for i in range(m):
        best = values[i]
        j = i - 1
        while j >= 0 and grid[i] - grid[j] - widest < best:
            c = grid[i] - grid[j] - spread[j]
            c = values[j] if values[j] > c else c
            if c < best:
                best = c
            j -= 1
        j = i + 1
        while j < m and grid[j] - grid[i] - widest < best:
            c = grid[j] - grid[i] - spread[j]
            c = values[j] if values[j] > c else c
            if c < best:
                best = c
            j += 1
        out[i] = best


@bare
def couple_window(cands, costs, before, after, reach, total, new_total, back, out):
    """The C-acceleration coupling of one window of W consecutive intervals whose neighbours
    keep their increments: the least Σ cost sequence with |α_{k+1} − α_k| ≤ reach, from the
    increment ``before`` (the interval before the window; 0: rest) to ``after`` (the one after
    it), by dynamic programming over each interval's candidates (Viterbi, O(W·C²)).

    cands, costs : (C, W) candidate increments and their costs (inf: not allowed)
    total, new_total : (C,) work; back : (W, C) int64 work; out : (W,) the chosen increments.
    Returns False when no finite-cost sequence joins ``before`` to ``after``."""
    n_cand, w = cands.shape
    for j in range(n_cand):
        total[j] = costs[j, 0] if abs(cands[j, 0] - before) <= reach else np.inf
    for k in range(1, w):
        for j in range(n_cand):
            a = cands[j, k]
            best, arg = np.inf, 0
            for i in range(n_cand):
                if total[i] < best and abs(a - cands[i, k - 1]) <= reach:
                    best, arg = total[i], i
            new_total[j] = best + costs[j, k]
            back[k, j] = arg
        for j in range(n_cand):
            total[j] = new_total[j]
    best, arg = np.inf, 0
    for j in range(n_cand):
        if total[j] < best and abs(cands[j, w - 1] - after) <= reach:
            best, arg = total[j], j
    if not best < np.inf:
        return False
    for k in range(w - 1, -1, -1):
        out[k] = cands[arg, k]
        arg = back[k, arg]
    return True
