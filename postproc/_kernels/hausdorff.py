"""The exact chord error of an interval: the Hausdorff distance between the actual path and
the desired piece, from sampled directed distances whose two largest sampled local maxima
are refined by successive parabolic interpolation.

An interval on one line or arc, or across one joint of two, is measured on the closed
forms; one on one smooth piece on its series graph over the chord, one across a smooth
joint or a spline knot on two graphs; where the foot point on the desired piece is proved
unique (``certificates``) only the actual→desired distance is computed.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import _norm, bare, kernel
from .certificates import _corner_pieces, _end_pieces_at_vertices, _joint_point, _joint_tangent, _unique_foot
from .closed_forms import _analytic, _closed_piece, _closed_point, _closed_row
from .graphs import _graph_foot, _graph_point, _graphs_deviation
from .layout import (
    _AX,
    _AY,
    _B1,
    _BX,
    _BY,
    _G_OK,
    _G_UX,
    _G_UY,
    _K,
    _P1,
    LOCAL_ARC,
    LOCAL_GRAPH,
    LOCAL_GRAPHS,
    LOCAL_LINE,
    LOCAL_PAIR,
    PIECE_WIDTH,
)
from .projections import (
    _NO_PATH,
    _PIECE,
    PROJECTION_DONE,
    PROJECTION_STEPS,
    _distance,
    _nearest,
    _path,
    _path_distance,
    _path_foot,
    _path_point,
)
from .series import _piece_point

#: A parabolic refinement stops once its step is below this (a fraction of the piece): the
#: maximum is stationary there, so its value is exact to ~(step)² × curvature.
REFINE_DONE = 1e-7
#: The second sampled local maximum is refined only if it is at least this fraction of the
#: first: refining raises a sampled peak by about (spacing/2)² × |f''| / 2, a few % of it.
SECOND_PEAK = 0.5
#: What ``_value`` measures (``mode``): forward, the distance from a desired point to the path
#: (on the pieces, a graph or a closed form); backward, from a path point to the desired
#: piece (on the pieces, a graph, a closed form or two graphs). int64 values, not Python
#: ints: numba compiles a function once per literal argument value, so with ints each mode
#: would compile its own ``_refine``, ``_value`` and everything below them.
_FORWARD, _BACKWARD, _GRAPH_FORWARD, _GRAPH_BACKWARD, _ANALYTIC_FORWARD, _ANALYTIC_BACKWARD, _GRAPHS_BACKWARD = (
    np.int64(mode) for mode in range(7)
)


@bare
def _value(mode, u, j, lo, hi, cut, pieces, graph):
    """Forward: distance from desired piece j at σ = u (on the graph: at x = u·c) to the
    path; backward: distance from A(τ = u) to the nearest of pieces lo … hi − 1 (to the
    graph, where its foot point is within reach). ``cut``: the path cut, (path, actual,
    path_speed): its tuple (px, py, dx, dy, α), its points at the grid, its speed at τ = ½
    (the forward projections' start and scale)."""
    path, actual, path_speed = cut
    px, py, dx, dy, alpha = path
    coeffs, d1, d2, degree, desired, piece_speed, grid, closed = pieces
    if mode == _FORWARD or mode == _GRAPH_FORWARD or mode == _ANALYTIC_FORWARD:
        if mode == _FORWARD:
            x, y = _piece_point(coeffs, degree, j, u)
        elif mode == _GRAPH_FORWARD:
            x, y = _graph_point(graph, px, py, u)
        else:  # j: the row's first (0) or second (1) closed-form piece
            x, y = _closed_point(graph, _P1 + j * PIECE_WIDTH, u)
        return _path_distance(x, y, actual, grid, path_speed, path, pieces)
    on_row = _backward_distance(mode, graph, path, u)
    if on_row >= 0.0:
        return on_row
    x, y = _path_point(path, u)
    best = math.inf
    for jj in range(lo, hi):
        if closed[jj, _K] != 0.0:  # a line or an arc: its closed form
            best = min(best, _closed_piece(closed[jj], 0, x, y)[0])
        else:
            t0 = _nearest(x, y, desired[jj], grid)
            best = min(best, _distance(x, y, t0, piece_speed[jj], _PIECE, _NO_PATH, pieces, jj))
    return best


@bare
def _backward_distance(mode, graph, path, u):
    """dist(A(u), desired piece) on the closed form or the graph (the hot cases of
    ``_value``, without its call); −1 for any other mode or a foot out of reach."""
    px, py, dx, dy, alpha = path
    if mode == _ANALYTIC_BACKWARD:
        x, y = _path_point(path, u)
        return _analytic(graph, x, y)[0]
    if mode == _GRAPH_BACKWARD:
        x, y = _path_point(path, u)
        ux, uy = graph[_G_UX], graph[_G_UY]
        xi, eta = (x - px) * ux + (y - py) * uy, -(x - px) * uy + (y - py) * ux
        found, fx, fg, _ = _graph_foot(graph, _B1, xi, eta)
        if found:
            return _norm(xi - fx, eta - fg)
    if mode == _GRAPHS_BACKWARD:
        x, y = _path_point(path, u)
        found, e, _, _ = _graphs_deviation(graph, px, py, x, y)
        if found:
            return abs(e)
    return -1.0


@bare
def _refine(values, steps, mode, j, lo, hi, cut, pieces, graph):
    """Max over [0, 1] from samples ``values`` at ``grid``: the two largest sampled local
    maxima refined by successive parabolic interpolation inside their bracket."""
    return _refine_at(values, pieces[6], steps, mode, j, lo, hi, cut, pieces, graph)


@bare
def _refine_at(values, times, steps, mode, j, lo, hi, cut, pieces, graph):
    """``_refine`` of samples at ``times`` (increasing, any spacing; ``grid`` stays the
    pieces' sample grid, which ``_value`` needs)."""
    path = cut[0]
    m = len(times) - 1
    first = 0
    for l in range(1, m + 1):
        if values[l] > values[first]:
            first = l
    best = values[first]
    if steps == 0:
        return best
    second, second_value = -1, -math.inf
    for l in range(m + 1):  # the largest other sampled local maximum (a shoulder of the first is not one)
        if (abs(l - first) > 1 and values[l] > second_value and (l == 0 or values[l] >= values[l - 1])
                and (l == m or values[l] >= values[l + 1])):
            second, second_value = l, values[l]
    if second_value < SECOND_PEAK * best:
        second = -1
    for which in range(2):
        jl = first if which == 0 else second
        if jl < 0:
            continue
        jl = min(max(jl, 1), m - 1)
        x0, x1, x2 = times[jl - 1], times[jl], times[jl + 1]
        f0, f1, f2 = values[jl - 1], values[jl], values[jl + 1]
        for _ in range(steps):
            a, b = (x1 - x0) * (f1 - f2), (x1 - x2) * (f1 - f0)
            num = (x1 - x0) * a - (x1 - x2) * b
            den = 2.0 * (a - b)
            xv = x1 - num / den if den != 0.0 else math.nan
            if not (math.isfinite(xv) and x0 < xv < x2 and abs(xv - x1) > 1e-12 * (x2 - x0)):
                xv = x1 + 0.381966 * (x2 - x1) if (x2 - x1) > (x1 - x0) else x1 - 0.381966 * (x1 - x0)
            fv = _backward_distance(mode, graph, path, xv)
            if fv < 0.0:  # not a backward mode, or the foot out of the graph's reach
                fv = _value(mode, xv, j, lo, hi, cut, pieces, graph)
            moved = abs(xv - x1)
            if xv > x1:
                if fv >= f1:
                    x0, f0, x1, f1 = x1, f1, xv, fv
                else:
                    x2, f2 = xv, fv
            else:
                if fv >= f1:
                    x2, f2, x1, f1 = x1, f1, xv, fv
                else:
                    x0, f0 = xv, fv
            if moved <= REFINE_DONE:
                break
        best = max(best, f1)
    return best


@bare
def _interval_error(interval, a, pieces, graph, steps, both, work):
    """Chord error (Hausdorff distance) of one interval at increment a; ``interval``:
    (px, py, qx, qy, lo, hi), its end points in the table's frame and its pieces
    lo … hi − 1; ``graph`` the interval's row (a series graph or a closed form, used where
    valid); ``work``: the arrays actual, values, times, (m + 1, 2), (m + 1,), (m + 1,).

    Where every point of the path cut has one nearest point on the desired piece, varying
    continuously (``_unique_foot``; unless ``both``), the error is the actual→desired
    directed distance alone: the foot map τ ↦ σ(τ) is continuous with σ(0) = 0 and
    σ(1) = 1 (both curves run from p to q), so it is onto, and every desired point D(σ(τ))
    is within |A(τ) − D(σ(τ))| = dist(A(τ), D) of the path; desired→actual ≤ actual→desired.
    Otherwise both directions are computed (on the closed forms where the row has them).
    """
    px, py, qx, qy, lo, hi = interval
    actual, values, times = work
    desired, grid = pieces[4], pieces[6]
    m = len(grid) - 1
    c, s = math.cos(a), math.sin(a)
    dx, dy = c * qx - s * qy - px, s * qx + c * qy - py
    path = (px, py, dx, dy, a)
    kind = graph[_G_OK]
    unique = not both and _unique_foot(graph, px, py, qx, qy, a)
    if unique and (kind == LOCAL_PAIR or kind == LOCAL_GRAPHS):
        return _joint_backward(interval, dx, dy, a, pieces, graph, steps, work)
    if _closed_row(kind) and unique:
        for l in range(m + 1):
            values[l] = _backward_distance(_ANALYTIC_BACKWARD, graph, path, grid[l])
        return _refine(values, steps, _ANALYTIC_BACKWARD, lo, lo, hi, (path, actual, 0.0), pieces, graph)
    path_speed = 0.0
    if not unique:  # the path's samples and speed start the forward projections
        for l in range(m + 1):
            actual[l, 0], actual[l, 1] = _path_point(path, grid[l])
        _, _, sx, sy, _, _ = _path(path, 0.5)
        path_speed = _norm(sx, sy)
    cut = (path, actual, path_speed)
    on_graph = kind == LOCAL_GRAPH
    fwd = 0.0
    at_joint = 0  # the pieces whose desired→actual distance is the joint's (bits 1, 2)
    if not unique and not both and kind == LOCAL_PAIR:
        at_joint = _corner_pieces(graph, px, py, qx, qy, dx, dy, a)
        if at_joint:  # the corner's own distance from the path
            jx, jy = _joint_point(graph)
            fwd = _path_distance(jx, jy, actual, grid, path_speed, path, pieces)
    if unique:
        pass  # desired→actual ≤ actual→desired
    elif _closed_row(kind):  # the closed-form pieces' points projected on the path
        for j in range(2 if kind == LOCAL_PAIR else 1):
            if at_joint & (1 << j):
                continue
            o = _P1 + j * PIECE_WIDTH
            for l in range(m + 1):
                x, y = _closed_point(graph, o, grid[l])
                values[l] = _path_distance(x, y, actual, grid, path_speed, path, pieces)
            fwd = max(fwd, _refine(values, steps, _ANALYTIC_FORWARD, j, lo, hi, cut, pieces, graph))
    elif on_graph:
        for l in range(m + 1):
            x, y = _graph_point(graph, px, py, grid[l])
            values[l] = _path_distance(x, y, actual, grid, path_speed, path, pieces)
        fwd = _refine(values, steps, _GRAPH_FORWARD, lo, lo, hi, cut, pieces, graph)
    else:
        closed = pieces[7]
        at_vertex = 0  # the end pieces measured at their vertex (bits 1, 2)
        if not both and hi - lo >= 2:
            at_vertex = _end_pieces_at_vertices(closed, lo, hi, px, py, qx, qy, dx, dy, a)
        if at_vertex & 1:
            fwd = max(fwd, _path_distance(closed[lo, _BX], closed[lo, _BY], actual, grid, path_speed, path, pieces))
        if at_vertex & 2:
            fwd = max(fwd, _path_distance(closed[hi - 1, _AX], closed[hi - 1, _AY], actual, grid, path_speed, path, pieces))
        for j in range(lo, hi):
            if (j == lo and at_vertex & 1) or (j == hi - 1 and at_vertex & 2):
                continue
            for l in range(m + 1):
                x, y = desired[j, l, 0], desired[j, l, 1]
                values[l] = _path_distance(x, y, actual, grid, path_speed, path, pieces)
            fwd = max(fwd, _refine(values, steps, _FORWARD, j, lo, hi, cut, pieces, graph))
    mode = _ANALYTIC_BACKWARD if _closed_row(kind) else _GRAPH_BACKWARD if on_graph else _GRAPHS_BACKWARD if kind == LOCAL_GRAPHS else _BACKWARD
    for l in range(m + 1):
        values[l] = _backward_distance(mode, graph, path, grid[l])
        if values[l] < 0.0:
            values[l] = _value(mode, grid[l], lo, lo, hi, cut, pieces, graph)
    bwd = _refine(values, steps, mode, lo, lo, hi, cut, pieces, graph)
    return max(fwd, bwd)


@bare
def _joint_backward(interval, dx, dy, a, pieces, graph, steps, work):
    """The actual→desired distance of a certified interval across a joint (the Hausdorff
    distance, ``_joint_certified``), sampled and refined on each side of τ*, the path time
    whose foot point is the joint ((A(τ*) − J)·T_J = 0, Newton): on either side the foot
    stays on one piece and the distance is smooth, while across τ* its curvature jumps
    and a short piece near an end of the interval makes a peak too narrow for the
    interval's own sample times; a maximum at τ* itself is a sample. ``work`` as for
    ``_interval_error``."""
    px, py, qx, qy, lo, hi = interval
    actual, values, times = work
    grid = pieces[6]
    path = (px, py, dx, dy, a)
    cut = (path, actual, 0.0)
    m = len(grid) - 1
    jx, jy = _joint_point(graph)
    tx, ty = _joint_tangent(graph)
    t = _path_foot(jx, jy, px, py, qx, qy, dx, dy, a)[1]
    for _ in range(PROJECTION_STEPS):
        ax, ay, vx, vy, _, _ = _path(path, t)
        slope = vx * tx + vy * ty
        if not slope > 0.0:
            break
        step = ((ax - jx) * tx + (ay - jy) * ty) / slope
        t = min(max(t - step, 0.0), 1.0)
        if abs(step) <= PROJECTION_DONE:
            break
    mode = _ANALYTIC_BACKWARD if graph[_G_OK] == LOCAL_PAIR else _GRAPHS_BACKWARD
    best = 0.0
    for side in range(2):
        for l in range(m + 1):
            times[l] = t * grid[l] if side == 0 else t + (1.0 - t) * grid[l]
            values[l] = _backward_distance(mode, graph, path, times[l])
            if values[l] < 0.0:
                values[l] = _value(mode, times[l], lo, lo, hi, cut, pieces, graph)
        best = max(best, _refine_at(values, times, steps, mode, lo, lo, hi, cut, pieces, graph))
    return best


@bare
def _error_from_samples(interval, a, pieces, graph, steps, work, samples):
    """``_interval_error`` at increment a where the signed distances of A(τ) from the desired
    piece at the interior grid times are known (``samples``: ``_interval_deviations`` at
    ``grid[1:-1]``, the search's last polish): only the ends and the refinement of the
    maxima are computed. −1 where that is not the error: a row without a graph or closed
    form, a pair, or no one-direction certificate (``_unique_foot``)."""
    px, py, qx, qy, lo, hi = interval
    actual, values, times = work
    grid = pieces[6]
    kind = graph[_G_OK]
    if not (kind == LOCAL_GRAPH or kind == LOCAL_LINE or kind == LOCAL_ARC) or not _unique_foot(graph, px, py, qx, qy, a):
        return -1.0
    m = len(grid) - 1
    c, s = math.cos(a), math.sin(a)
    dx, dy = c * qx - s * qy - px, s * qx + c * qy - py
    path = (px, py, dx, dy, a)
    mode = _ANALYTIC_BACKWARD if _closed_row(kind) else _GRAPH_BACKWARD
    for l in (0, m):
        values[l] = _backward_distance(mode, graph, path, grid[l])
        if values[l] < 0.0:
            return -1.0
    for l in range(1, m):
        values[l] = abs(samples[l - 1])
    return _refine(values, steps, mode, lo, lo, hi, (path, actual, 0.0), pieces, graph)


@kernel
def errors(p, q, alpha, first, pieces, graphs, steps, both, out):
    """Chord error of every interval into ``out`` (n,). ``both``: compute both directed
    distances always (``_interval_error``).

    p, q (n, 2): start and end point; first (n + 1,): pieces of interval i are
    first[i] … first[i + 1] − 1; desired (P, m + 1, 2): piece points at ``grid``;
    piece_speed (P,): |dD/dσ| at σ = ½ (the scale of the stationary-point test).
    """
    m = len(pieces[6]) - 1
    work = (np.empty((m + 1, 2)), np.empty(m + 1), np.empty(m + 1))
    for i in range(len(alpha)):
        interval = (p[i, 0], p[i, 1], q[i, 0], q[i, 1], first[i], first[i + 1])
        out[i] = _interval_error(interval, alpha[i], pieces, graphs[i], steps, both, work)
