"""Compiled inner loops of ``postproc.chord`` and of the redundancy search (numba, compiled
once and cached on disk; one module, because numba's cache does not notice when a function
in another module that a cached one calls has changed).

The algorithm is the one ``postproc.chord`` describes, written for one interval at a time
in scalar code, so no (intervals × samples × samples) work arrays exist and every Newton
iteration stops as soon as it has converged:

* each sample of one curve is projected on the other by safeguarded Newton from the
  nearest sample of that curve, keeping the best distance over all iterates (each a real
  point of the curve: an upper bound converging to the distance); where Newton cannot
  converge (a cusp, a vanishing derivative) golden section on the distance finishes;
* the two largest sampled local maxima of each directed distance are refined by
  successive parabolic interpolation;
* an interval on one line or arc, or across one joint of two, is measured on the closed
  forms (no pieces, no projections onto them);
* an interval on one smooth piece is measured on its series graph over the chord, and one
  across a smooth joint or a spline knot on two graphs, each over its piece's own chord
  (``build_graphs``);
* where the foot point on the desired piece is proved unique (``_unique_foot``) only the
  actual→desired distance is computed: it is the Hausdorff distance (``_interval_error``).

Desired pieces are Chebyshev interpolants in the piece fraction σ ∈ [0, 1] (x = 2σ − 1),
coefficients (P, D + 1, 2) with their derivative series; ``degree`` (P,) is where each
series may be truncated. The actual path of an interval is
A(τ) = R(−ατ)(p + τ d), d = R(α) q − p.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: The kernels that allocate nothing are compiled without numba's runtime (NRT): with it,
#: every call that passes arrays pays atomic reference counts on them, measured at ~90 of
#: the ~150 ns a call of ``_interval_deviations`` on one sample time took. The entry
#: points, which allocate their work arrays, keep it (numba refuses to compile an
#: allocation, or a kernel that calls one, without it).
_bare = njit(cache=True, _nrt=False)

#: Newton iterations of one projection, and the step (curve fraction) that counts as converged.
PROJECTION_STEPS = 6
PROJECTION_CONVERGED = 1e-10
#: Stop iterating once a step is below this: Newton converging quadratically, the next
#: step would be below rounding, and the distance, stationary in t, is exact to rounding
#: (a tolerance at 1e-13 sat below the steps' own rounding and took every iteration).
PROJECTION_DONE = 1e-11
#: The deviations' foot-point iteration stops after a step below this (converging
#: quadratically, the next would be below rounding).
DEVIATION_DONE = 1e-8
#: Largest Newton step (curve fraction), and the speed ratio that marks a stationary point.
MAX_NEWTON_STEP = 0.125
STATIONARY_SPEED = 1e-3
#: A parabolic refinement stops once its step is below this (a fraction of the piece): the
#: maximum is stationary there, so its value is exact to ~(step)² × curvature.
REFINE_DONE = 1e-7
#: The second sampled local maximum is refined only if it is at least this fraction of the
#: first: refining raises a sampled peak by about (spacing/2)² × |f''| / 2, a few % of it.
SECOND_PEAK = 0.5
#: Golden-section steps of the fallback when Newton does not converge.
GOLDEN_STEPS = 48
_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0
_FORWARD, _BACKWARD, _GRAPH_FORWARD, _GRAPH_BACKWARD, _ANALYTIC_FORWARD, _ANALYTIC_BACKWARD, _GRAPHS_BACKWARD = 0, 1, 2, 3, 4, 5, 6


@_bare
def _norm(x, y):
    """|(x, y)| (coordinates are mm of a part: no overflow, so no need for hypot's care)."""
    return math.sqrt(x * x + y * y)


@_bare
def _path(px, py, dx, dy, alpha, t):
    """A(t) and its first two t-derivatives."""
    wx, wy = px + t * dx, py + t * dy
    if alpha == 0.0:  # the straight chord
        return wx, wy, dx, dy, 0.0, 0.0
    c, s = math.cos(alpha * t), math.sin(alpha * t)
    ux, uy = dx + alpha * wy, dy - alpha * wx  # d − α J w
    vx, vy = 2.0 * alpha * dy - alpha * alpha * wx, -2.0 * alpha * dx - alpha * alpha * wy  # −2αJd − α²w
    return (c * wx + s * wy, -s * wx + c * wy, c * ux + s * uy, -s * ux + c * uy, c * vx + s * vy, -s * vx + c * vy)


@_bare
def _path_point(px, py, dx, dy, alpha, t):
    wx, wy = px + t * dx, py + t * dy
    if alpha == 0.0:
        return wx, wy
    c, s = math.cos(alpha * t), math.sin(alpha * t)
    return c * wx + s * wy, -s * wx + c * wy


@njit(cache=True, _nrt=False, inline="always")
def _clenshaw(c, j, deg, x):
    bx1 = by1 = bx2 = by2 = 0.0
    for k in range(deg, 0, -1):
        bx0 = c[j, k, 0] + 2.0 * x * bx1 - bx2
        by0 = c[j, k, 1] + 2.0 * x * by1 - by2
        bx2, by2, bx1, by1 = bx1, by1, bx0, by0
    return c[j, 0, 0] + x * bx1 - bx2, c[j, 0, 1] + x * by1 - by2


@_bare
def _piece(coeffs, d1, d2, degree, j, sigma):
    """Desired piece j at σ and its first two σ-derivatives."""
    x = 2.0 * sigma - 1.0
    deg = degree[j]
    # ``_clenshaw`` of the three series (degrees deg, deg − 1, deg − 2: the same operations,
    # so the same bits) in one loop, where their recurrences overlap
    u = 2.0 * x
    ax1 = ay1 = ax2 = ay2 = bx1 = by1 = bx2 = by2 = cx1 = cy1 = cx2 = cy2 = 0.0
    for k in range(deg, 0, -1):
        ax0 = coeffs[j, k, 0] + u * ax1 - ax2
        ay0 = coeffs[j, k, 1] + u * ay1 - ay2
        ax2, ay2, ax1, ay1 = ax1, ay1, ax0, ay0
        if k < deg:
            bx0 = d1[j, k, 0] + u * bx1 - bx2
            by0 = d1[j, k, 1] + u * by1 - by2
            bx2, by2, bx1, by1 = bx1, by1, bx0, by0
            if k < deg - 1:
                cx0 = d2[j, k, 0] + u * cx1 - cx2
                cy0 = d2[j, k, 1] + u * cy1 - cy2
                cx2, cy2, cx1, cy1 = cx1, cy1, cx0, cy0
    ax, ay = coeffs[j, 0, 0] + x * ax1 - ax2, coeffs[j, 0, 1] + x * ay1 - ay2
    bx, by = d1[j, 0, 0] + x * bx1 - bx2, d1[j, 0, 1] + x * by1 - by2
    cx, cy = d2[j, 0, 0] + x * cx1 - cx2, d2[j, 0, 1] + x * cy1 - cy2
    return ax, ay, 2.0 * bx, 2.0 * by, 4.0 * cx, 4.0 * cy


@_bare
def _piece_point(coeffs, degree, j, sigma):
    return _clenshaw(coeffs, j, degree[j], 2.0 * sigma - 1.0)


@_bare
def _newton(t, ex, ey, t1x, t1y, t2x, t2y):
    """One safeguarded Newton step on g(t) = (C(t) − x)·C'(t), clipped to [0, 1]."""
    g = ex * t1x + ey * t1y
    speed2 = t1x * t1x + t1y * t1y
    dg = speed2 + ex * t2x + ey * t2y
    if not dg > 0.0:
        dg = speed2 + 1e-300
    step = g / dg
    if not math.isfinite(step):
        step = 0.0
    step = min(max(step, -MAX_NEWTON_STEP), MAX_NEWTON_STEP)
    return min(max(t - step, 0.0), 1.0)


_PATH, _PIECE = 0, 1


@_bare
def _curve(kind, t, px, py, dx, dy, alpha, coeffs, d1, d2, degree, j):
    """The path A(t) (``_PATH``) or desired piece j at σ = t (``_PIECE``), with its first two
    derivatives."""
    if kind == _PATH:
        return _path(px, py, dx, dy, alpha, t)
    return _piece(coeffs, d1, d2, degree, j, t)


@_bare
def _curve_gap(kind, t, x, y, px, py, dx, dy, alpha, coeffs, degree, j):
    """|curve(t) − (x, y)|."""
    if kind == _PATH:
        cx, cy = _path_point(px, py, dx, dy, alpha, t)
    else:
        cx, cy = _piece_point(coeffs, degree, j, t)
    return _norm(cx - x, cy - y)


@_bare
def _distance(x, y, t, typical, kind, px, py, dx, dy, alpha, coeffs, d1, d2, degree, j):
    """Distance from (x, y) to the path or piece ``kind`` by safeguarded Newton from t; where
    it does not converge (still moving, or parked where the derivative nearly vanishes:
    speed below STATIONARY_SPEED × ``typical``) golden section on the distance around the
    last iterate finishes. Every iterate is a point of the curve and the best is kept."""
    best, step, speed = math.inf, 0.0, typical
    for _ in range(PROJECTION_STEPS):
        cx, cy, c1x, c1y, c2x, c2y = _curve(kind, t, px, py, dx, dy, alpha, coeffs, d1, d2, degree, j)
        best = min(best, _norm(cx - x, cy - y))
        speed = _norm(c1x, c1y)
        t_new = _newton(t, cx - x, cy - y, c1x, c1y, c2x, c2y)
        step, t = t_new - t, t_new
        if abs(step) <= PROJECTION_DONE:
            break
    best = min(best, _curve_gap(kind, t, x, y, px, py, dx, dy, alpha, coeffs, degree, j))
    if abs(step) <= PROJECTION_CONVERGED and speed >= STATIONARY_SPEED * typical:
        return best
    lo, hi = max(t - MAX_NEWTON_STEP, 0.0), min(t + MAX_NEWTON_STEP, 1.0)
    best = min(best, _curve_gap(kind, lo, x, y, px, py, dx, dy, alpha, coeffs, degree, j))
    best = min(best, _curve_gap(kind, hi, x, y, px, py, dx, dy, alpha, coeffs, degree, j))
    x1, x2 = hi - _GOLDEN * (hi - lo), lo + _GOLDEN * (hi - lo)
    f1 = _curve_gap(kind, x1, x, y, px, py, dx, dy, alpha, coeffs, degree, j)
    f2 = _curve_gap(kind, x2, x, y, px, py, dx, dy, alpha, coeffs, degree, j)
    best = min(best, f1, f2)
    for _ in range(GOLDEN_STEPS):
        if f1 < f2:
            hi, x2, f2 = x2, x1, f1
            x1 = hi - _GOLDEN * (hi - lo)
            f1 = _curve_gap(kind, x1, x, y, px, py, dx, dy, alpha, coeffs, degree, j)
            best = min(best, f1)
        else:
            lo, x1, f1 = x1, x2, f2
            x2 = lo + _GOLDEN * (hi - lo)
            f2 = _curve_gap(kind, x2, x, y, px, py, dx, dy, alpha, coeffs, degree, j)
            best = min(best, f2)
    return best


@_bare
def _nearest(x, y, pts, grid):
    """Start of a projection of (x, y) on a curve sampled as pts (m + 1, 2) at ``grid``:
    the nearest sample, moved to the foot point on the nearer of the two polygon edges at
    it (a global start, within O(spacing² × curvature) of the foot point)."""
    best, arg = math.inf, 0
    m = pts.shape[0] - 1
    for l in range(m + 1):
        ex, ey = pts[l, 0] - x, pts[l, 1] - y
        d2 = ex * ex + ey * ey
        if d2 < best:
            best, arg = d2, l
    guess, best = grid[arg], math.inf
    for a in (arg - 1, arg):
        if a < 0 or a >= m:
            continue
        ux, uy = pts[a + 1, 0] - pts[a, 0], pts[a + 1, 1] - pts[a, 1]
        length2 = ux * ux + uy * uy
        t = ((x - pts[a, 0]) * ux + (y - pts[a, 1]) * uy) / length2 if length2 > 0.0 else 0.0
        t = min(max(t, 0.0), 1.0)
        ex, ey = pts[a, 0] + t * ux - x, pts[a, 1] + t * uy - y
        d2 = ex * ex + ey * ey
        if d2 < best:
            best, guess = d2, grid[a] + t * (grid[a + 1] - grid[a])
    return guess


@_bare
def _value(mode, u, j, lo, hi, px, py, dx, dy, alpha, actual, coeffs, d1, d2, degree, desired, grid, path_speed, piece_speed, graph):
    """Forward: distance from desired piece j at σ = u (on the graph: at x = u·c) to the
    path; backward: distance from A(τ = u) to the nearest of pieces lo … hi − 1 (to the
    graph, where its foot point is within reach)."""
    if mode == _FORWARD or mode == _GRAPH_FORWARD or mode == _ANALYTIC_FORWARD:
        if mode == _FORWARD:
            x, y = _piece_point(coeffs, degree, j, u)
        elif mode == _GRAPH_FORWARD:
            x, y = _graph_point(graph, px, py, u)
        else:  # j: the row's first (0) or second (1) closed-form piece
            x, y = _closed_point(graph, _P1 + j * PIECE_WIDTH, u)
        return _distance(x, y, _nearest(x, y, actual, grid), path_speed, _PATH, px, py, dx, dy, alpha, coeffs, d1, d2, degree, 0)
    on_row = _backward_distance(mode, graph, px, py, dx, dy, alpha, u)
    if on_row >= 0.0:
        return on_row
    x, y = _path_point(px, py, dx, dy, alpha, u)
    best = math.inf
    for jj in range(lo, hi):
        t0 = _nearest(x, y, desired[jj], grid)
        best = min(best, _distance(x, y, t0, piece_speed[jj], _PIECE, 0.0, 0.0, 0.0, 0.0, 0.0, coeffs, d1, d2, degree, jj))
    return best


@_bare
def _graph_point(graph, px, py, u):
    """The graph's point at x = u·c, table coordinates."""
    c, ux, uy = graph[_G_C], graph[_G_UX], graph[_G_UY]
    g = _series(graph, _G0, int(graph[_G_DEG]), 2.0 * u - 1.0)
    x = u * c
    return px + x * ux - g * uy, py + x * uy + g * ux


@_bare
def _backward_distance(mode, graph, px, py, dx, dy, alpha, u):
    """dist(A(u), desired piece) on the closed form or the graph (the hot cases of
    ``_value``, without its call); −1 for any other mode or a foot out of reach."""
    if mode == _ANALYTIC_BACKWARD:
        x, y = _path_point(px, py, dx, dy, alpha, u)
        return _analytic(graph, x, y)[0]
    if mode == _GRAPH_BACKWARD:
        x, y = _path_point(px, py, dx, dy, alpha, u)
        ux, uy = graph[_G_UX], graph[_G_UY]
        xi, eta = (x - px) * ux + (y - py) * uy, -(x - px) * uy + (y - py) * ux
        found, fx, fg, _ = _graph_foot(graph, 0, xi, eta)
        if found:
            return _norm(xi - fx, eta - fg)
    if mode == _GRAPHS_BACKWARD:
        x, y = _path_point(px, py, dx, dy, alpha, u)
        found, e, _, _ = _graphs_deviation(graph, px, py, x, y)
        if found:
            return abs(e)
    return -1.0


@_bare
def _refine(values, steps, mode, j, lo, hi, px, py, dx, dy, alpha, actual, coeffs, d1, d2, degree, desired, grid, path_speed, piece_speed, graph):
    """Max over [0, 1] from samples ``values`` at ``grid``: the two largest sampled local
    maxima refined by successive parabolic interpolation inside their bracket."""
    return _refine_at(values, grid, steps, mode, j, lo, hi, px, py, dx, dy, alpha, actual, coeffs, d1, d2, degree, desired, grid, path_speed, piece_speed, graph)


@_bare
def _refine_at(values, times, steps, mode, j, lo, hi, px, py, dx, dy, alpha, actual, coeffs, d1, d2, degree, desired, grid, path_speed, piece_speed, graph):
    """``_refine`` of samples at ``times`` (increasing, any spacing; ``grid`` stays the
    pieces' sample grid, which ``_value`` needs)."""
    m = len(times) - 1
    first = 0
    for l in range(1, m + 1):
        if values[l] > values[first]:
            first = l
    best = values[first]
    if steps == 0:
        return best
    second, second_value = -1, -math.inf
    for l in range(m + 1):
        if abs(l - first) > 1 and values[l] > second_value:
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
            fv = _backward_distance(mode, graph, px, py, dx, dy, alpha, xv)
            if fv < 0.0:  # not a backward mode, or the foot out of the graph's reach
                fv = _value(mode, xv, j, lo, hi, px, py, dx, dy, alpha, actual, coeffs, d1, d2, degree, desired, grid, path_speed, piece_speed, graph)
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


@_bare
def _interval_error(px, py, qx, qy, a, lo, hi, coeffs, d1, d2, degree, desired, piece_speed, grid, graph, steps, both, actual, values, times):
    """Chord error (Hausdorff distance) of one interval at increment a; pieces lo … hi − 1,
    ``graph`` the interval's row (a series graph or a closed form, used where valid);
    actual, values, times: work arrays (m + 1, 2), (m + 1,), (m + 1,).

    Where every point of the path cut has one nearest point on the desired piece, varying
    continuously (``_unique_foot``; unless ``both``), the error is the actual→desired
    directed distance alone: the foot map τ ↦ σ(τ) is continuous with σ(0) = 0 and
    σ(1) = 1 (both curves run from p to q), so it is onto, and every desired point D(σ(τ))
    is within |A(τ) − D(σ(τ))| = dist(A(τ), D) of the path; desired→actual ≤ actual→desired.
    Otherwise both directions are computed (on the closed forms where the row has them).
    """
    m = len(grid) - 1
    c, s = math.cos(a), math.sin(a)
    dx, dy = c * qx - s * qy - px, s * qx + c * qy - py
    kind = graph[_G_OK]
    unique = not both and _unique_foot(graph, px, py, qx, qy, a)
    if unique and (kind == LOCAL_PAIR or kind == LOCAL_GRAPHS):
        return _joint_backward(px, py, qx, qy, dx, dy, a, lo, hi, coeffs, d1, d2, degree, desired, piece_speed, grid, graph, steps, actual, values, times)
    if _closed_row(kind) and unique:
        for l in range(m + 1):
            values[l] = _backward_distance(_ANALYTIC_BACKWARD, graph, px, py, dx, dy, a, grid[l])
        return _refine(values, steps, _ANALYTIC_BACKWARD, lo, lo, hi, px, py, dx, dy, a, actual, coeffs, d1, d2, degree, desired, grid, 0.0, piece_speed, graph)
    path_speed = 0.0
    if not unique:  # the path's samples and speed start the forward projections
        for l in range(m + 1):
            actual[l, 0], actual[l, 1] = _path_point(px, py, dx, dy, a, grid[l])
        _, _, sx, sy, _, _ = _path(px, py, dx, dy, a, 0.5)
        path_speed = _norm(sx, sy)
    on_graph = kind == LOCAL_GRAPH
    fwd = 0.0
    if unique:
        pass  # desired→actual ≤ actual→desired
    elif _closed_row(kind):  # the closed-form pieces' points projected on the path
        for j in range(2 if kind == LOCAL_PAIR else 1):
            o = _P1 + j * PIECE_WIDTH
            for l in range(m + 1):
                x, y = _closed_point(graph, o, grid[l])
                values[l] = _distance(x, y, _nearest(x, y, actual, grid), path_speed, _PATH, px, py, dx, dy, a, coeffs, d1, d2, degree, 0)
            fwd = max(fwd, _refine(values, steps, _ANALYTIC_FORWARD, j, lo, hi, px, py, dx, dy, a, actual, coeffs, d1, d2, degree, desired, grid, path_speed, piece_speed, graph))
    elif on_graph:
        for l in range(m + 1):
            x, y = _graph_point(graph, px, py, grid[l])
            values[l] = _distance(x, y, _nearest(x, y, actual, grid), path_speed, _PATH, px, py, dx, dy, a, coeffs, d1, d2, degree, 0)
        fwd = _refine(values, steps, _GRAPH_FORWARD, lo, lo, hi, px, py, dx, dy, a, actual, coeffs, d1, d2, degree, desired, grid, path_speed, piece_speed, graph)
    else:
        for j in range(lo, hi):
            for l in range(m + 1):
                x, y = desired[j, l, 0], desired[j, l, 1]
                values[l] = _distance(x, y, _nearest(x, y, actual, grid), path_speed, _PATH, px, py, dx, dy, a, coeffs, d1, d2, degree, 0)
            fwd = max(fwd, _refine(values, steps, _FORWARD, j, lo, hi, px, py, dx, dy, a, actual, coeffs, d1, d2, degree, desired, grid, path_speed, piece_speed, graph))
    mode = _ANALYTIC_BACKWARD if _closed_row(kind) else _GRAPH_BACKWARD if on_graph else _GRAPHS_BACKWARD if kind == LOCAL_GRAPHS else _BACKWARD
    for l in range(m + 1):
        values[l] = _backward_distance(mode, graph, px, py, dx, dy, a, grid[l])
        if values[l] < 0.0:
            values[l] = _value(mode, grid[l], lo, lo, hi, px, py, dx, dy, a, actual, coeffs, d1, d2, degree, desired, grid, path_speed, piece_speed, graph)
    bwd = _refine(values, steps, mode, lo, lo, hi, px, py, dx, dy, a, actual, coeffs, d1, d2, degree, desired, grid, path_speed, piece_speed, graph)
    return max(fwd, bwd)


@_bare
def _joint_tangent(row):
    """The desired path's unit tangent at the joint of a LOCAL_PAIR or LOCAL_GRAPHS row
    (the first piece's, at its end)."""
    if row[_G_OK] == LOCAL_PAIR:
        if row[_P1 + _K] == LOCAL_LINE:
            return row[_P1 + _UX], row[_P1 + _UY]
        rx, ry = row[_P1 + _BX] - row[_P1 + _OX], row[_P1 + _BY] - row[_P1 + _OY]
        sense, r = row[_P1 + _SENSE], _norm(rx, ry)
        return -sense * ry / r, sense * rx / r
    c, deg = row[_G_C], int(row[_G_DEG])
    slope = 0.0  # G'(c): the derivative series at t = 1
    for kk in range(deg + 1):
        slope += row[_G0 + GRAPH_DEGREE + 1 + kk]
    slope *= 2.0 / c
    ux, uy, norm = row[_G_UX], row[_G_UY], math.sqrt(1.0 + slope * slope)
    return (ux - slope * uy) / norm, (uy + slope * ux) / norm


@_bare
def _joint_backward(px, py, qx, qy, dx, dy, a, lo, hi, coeffs, d1, d2, degree, desired, piece_speed, grid, graph, steps, actual, values, times):
    """The actual→desired distance of a certified interval across a joint (the Hausdorff
    distance, ``_joint_certified``), sampled and refined on each side of τ*, the path time
    whose foot point is the joint ((A(τ*) − J)·T_J = 0, Newton): on either side the foot
    stays on one piece and the distance is smooth, while across τ* its curvature jumps
    and a short piece near an end of the interval makes a peak too narrow for the
    interval's own sample times; a maximum at τ* itself is a sample. values, times: work
    arrays (m + 1,)."""
    m = len(grid) - 1
    jx, jy = _joint_point(graph)
    tx, ty = _joint_tangent(graph)
    t = _path_foot(jx, jy, px, py, qx, qy, dx, dy, a)[1]
    for _ in range(PROJECTION_STEPS):
        ax, ay, vx, vy, _, _ = _path(px, py, dx, dy, a, t)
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
            values[l] = _backward_distance(mode, graph, px, py, dx, dy, a, times[l])
            if values[l] < 0.0:
                values[l] = _value(mode, times[l], lo, lo, hi, px, py, dx, dy, a, actual, coeffs, d1, d2, degree, desired, grid, 0.0, piece_speed, graph)
        best = max(best, _refine_at(values, times, steps, mode, lo, lo, hi, px, py, dx, dy, a, actual, coeffs, d1, d2, degree, desired, grid, 0.0, piece_speed, graph))
    return best


@_bare
def _error_from_samples(px, py, qx, qy, a, lo, hi, coeffs, d1, d2, degree, desired, piece_speed, grid, graph, steps, actual, values, samples):
    """``_interval_error`` at increment a where the signed distances of A(τ) from the desired
    piece at the interior grid times are known (``samples``: ``_interval_deviations`` at
    ``grid[1:-1]``, the search's last polish): only the ends and the refinement of the
    maxima are computed. −1 where that is not the error: a row without a graph or closed
    form, a pair, or no one-direction certificate (``_unique_foot``)."""
    kind = graph[_G_OK]
    if not (kind == LOCAL_GRAPH or kind == LOCAL_LINE or kind == LOCAL_ARC) or not _unique_foot(graph, px, py, qx, qy, a):
        return -1.0
    m = len(grid) - 1
    c, s = math.cos(a), math.sin(a)
    dx, dy = c * qx - s * qy - px, s * qx + c * qy - py
    mode = _ANALYTIC_BACKWARD if _closed_row(kind) else _GRAPH_BACKWARD
    for l in (0, m):
        values[l] = _backward_distance(mode, graph, px, py, dx, dy, a, grid[l])
        if values[l] < 0.0:
            return -1.0
    for l in range(1, m):
        values[l] = abs(samples[l - 1])
    return _refine(values, steps, mode, lo, lo, hi, px, py, dx, dy, a, actual, coeffs, d1, d2, degree, desired, grid, 0.0, piece_speed, graph)


@njit(cache=True)
def errors(p, q, alpha, first, coeffs, d1, d2, degree, desired, piece_speed, grid, graphs, steps, both, out):
    """Chord error of every interval into ``out`` (n,). ``both``: compute both directed
    distances always (``_interval_error``).

    p, q (n, 2): start and end point; first (n + 1,): pieces of interval i are
    first[i] … first[i + 1] − 1; desired (P, m + 1, 2): piece points at ``grid``;
    piece_speed (P,): |dD/dσ| at σ = ½ (the scale of the stationary-point test).
    """
    m = len(grid) - 1
    actual = np.empty((m + 1, 2))
    values, times = np.empty(m + 1), np.empty(m + 1)
    for i in range(len(alpha)):
        out[i] = _interval_error(
            p[i, 0], p[i, 1], q[i, 0], q[i, 1], alpha[i], first[i], first[i + 1],
            coeffs, d1, d2, degree, desired, piece_speed, grid, graphs[i], steps, both, actual, values, times,
        )


@_bare
def _deviation(x, y, lo, hi, coeffs, d1, d2, degree, desired, grid):
    """Signed normal deviation of (x, y) from the nearest of pieces lo … hi − 1 (its foot
    point by Newton from the nearest sample) and that piece's unit normal there (at an end
    of a piece: the signed distance and its direction, ``_beyond_end``); points
    equidistant from several pieces (a joint) take the mean deviation and normal."""
    best, total, nx_sum, ny_sum, count = math.inf, 0.0, 0.0, 0.0, 0
    for j in range(lo, hi):
        t = _nearest(x, y, desired[j], grid)
        for _ in range(PROJECTION_STEPS):
            cx, cy, c1x, c1y, c2x, c2y = _piece(coeffs, d1, d2, degree, j, t)
            t_new = _newton(t, cx - x, cy - y, c1x, c1y, c2x, c2y)
            moved, t = abs(t_new - t), t_new
            if moved <= DEVIATION_DONE:  # quadratic convergence: the next step would be ~moved²
                break
        cx, cy, c1x, c1y, _, _ = _piece(coeffs, d1, d2, degree, j, t)
        ex, ey = x - cx, y - cy
        dist = _norm(ex, ey)
        speed = _norm(c1x, c1y)
        if speed > 0.0:
            nx, ny = -c1y / speed, c1x / speed
        elif dist > 0.0:
            nx, ny = ex / dist, ey / dist
        else:
            nx, ny = 0.0, 0.0
        if t == 0.0 or t == 1.0:  # the foot is an end of the piece
            dist, _, nx, ny = _beyond_end(ex, ey, nx, ny)
        if dist < best:
            best, total, nx_sum, ny_sum, count = dist, ex * nx + ey * ny, nx, ny, 1
        elif dist == best:
            total, nx_sum, ny_sum, count = total + ex * nx + ey * ny, nx_sum + nx, ny_sum + ny, count + 1
    return total / count, nx_sum / count, ny_sum / count


# -- the desired piece of an interval as a graph over its chord --------------------------
#
# An interval on one piece that turns little is, in its chord frame (origin p, x along
# q − p, y = J x), the graph y = G(x), x ∈ [0, c], c = |q − p|: a Chebyshev interpolant of
# degree GRAPH_DEGREE through X(σ_k) = x_k (Lobatto nodes, X inverted by Newton). A point
# within the curve's radius of curvature has one foot point on it, found by Newton on x
# from its own abscissa, so no nearest-sample search is needed. Row layout (one per
# interval): kind, c, u_x, u_y, degree, bound on |G''|, bound on |G|, then G, G', G'' as
# Chebyshev series in t = 2x/c − 1 (derivatives in t), and last the joints' turn.

GRAPH_DEGREE = 16
_G_OK, _G_C, _G_UX, _G_UY, _G_DEG, _G_KAPPA, _G_GMAX, _G0 = 0, 1, 2, 3, 4, 5, 6, 7
#: Last column, every kind: the largest turn of the tangent (rad) at a joint between the
#: interval's pieces (0 where tangent-continuous or a single piece).
_G_TURN = _G0 + 3 * (GRAPH_DEGREE + 1)
GRAPH_WIDTH = _G_TURN + 1
#: Kinds of a row (column _G_OK): none (project on the pieces), a series graph, and the
#: closed forms of an interval on one line or one arc (no pieces, no series: the row holds
#: the chord frame, the arc's centre, radius and sense, and the end point q).
LOCAL_NONE, LOCAL_GRAPH, LOCAL_LINE, LOCAL_ARC, LOCAL_PAIR = 0.0, 1.0, 2.0, 3.0, 4.0
#: Two series graphs (an interval across one smooth joint or spline knot: two pieces, each
#: a graph over its own chord): the first piece's block as a LOCAL_GRAPH row's, over the
#: chord from p to the joint; the second piece's the same layout from column _B2 on, over
#: the chord from the joint point (in the block's kind and turn slots, _J_X, _J_Y) to q.
#: Such rows need the wide table (GRAPHS_WIDTH columns); a joint turning the tangent by
#: more than CORNER_TURN keeps LOCAL_NONE (its vertex is measured on the pieces).
#: Its last column, _KINK, bounds the true turn of the tangent at the joint (rad; 0 at a
#: spline knot of multiplicity below the degree, inf where unknown), for the certificate.
LOCAL_GRAPHS = 5.0
_B2 = GRAPH_WIDTH
_J_X, _J_Y = _B2 + _G_OK, _B2 + _G_TURN
_KINK = 2 * GRAPH_WIDTH
GRAPHS_WIDTH = 2 * GRAPH_WIDTH + 1
#: A closed-form row holds one piece (LINE, ARC: from p to q) or two (PAIR: across one
#: joint of lines and arcs), each as PIECE_WIDTH values from _P1 and _P2: kind (LINE or
#: ARC), start a, end b, unit direction and length of b − a, centre, radius, sense (±1).
PIECE_WIDTH = 12
_P1, _P2 = _G0, _G0 + PIECE_WIDTH
_K, _AX, _AY, _BX, _BY, _UX, _UY, _LEN, _OX, _OY, _RHO, _SENSE = range(PIECE_WIDTH)
#: Certificates that the path cut has one nearest point on the desired piece everywhere
#: (then the Hausdorff distance is the actual→desired directed one, see ``_interval_error``):
#: the fraction of 1 / sup|G''| a series graph's points may be away, and of the distance
#: from an arc's centre to its chord.
#: A point this close to the graph, in units of its radius of curvature, has one foot point.
GRAPH_REACH = 0.25
#: A graph node's Newton inversion x(σ) = x_k stops after a step below this (σ units): the
#: next step would be ~ (x''/x')·NODE_STEP² ≈ 1e-18, while rounding keeps the steps near
#: 1e-14 (|p|·2⁻⁵³ / c): a tolerance at 1e-15 took every one of the 12 iterations.
NODE_STEP = 1e-9
#: The graph's foot-point iteration stops after a step below this (× c; ``_graph_foot``).
FOOT_STEP = 1e-4
UNIQUE_GRAPH = 0.5
UNIQUE_ARC = 0.5
#: A joint turning the tangent by more than this (rad) is a corner (see the search's corner
#: polish, and LOCAL_GRAPHS rows).
CORNER_TURN = 1e-7


@njit(cache=True, _nrt=False, inline="always")
def _closed_row(kind):
    """The row holds closed-form pieces (LINE, ARC or PAIR)."""
    return LOCAL_LINE <= kind <= LOCAL_PAIR


@njit(cache=True, _nrt=False, inline="always")
def _series(row, offset, deg, t):
    b1 = b2 = 0.0
    for k in range(deg, 0, -1):
        b0 = row[offset + k] + 2.0 * t * b1 - b2
        b2, b1 = b1, b0
    return row[offset] + t * b1 - b2


@njit(cache=True, _nrt=False, inline="always")
def _series3(row, offset, stride, deg, t):
    """``_series`` of the three series at offset, offset + stride, offset + 2·stride (the
    same operations, so the same bits), in one loop: their recurrences overlap."""
    u = 2.0 * t
    a1 = a2 = b1 = b2 = c1 = c2 = 0.0
    for k in range(deg, 0, -1):
        a0 = row[offset + k] + u * a1 - a2
        b0 = row[offset + stride + k] + u * b1 - b2
        c0 = row[offset + 2 * stride + k] + u * c1 - c2
        a2, a1, b2, b1, c2, c1 = a1, a0, b1, b0, c1, c0
    return (row[offset] + t * a1 - a2, row[offset + stride] + t * b1 - b2,
            row[offset + 2 * stride] + t * c1 - c2)


@_bare
def piece_frames(coeffs, d1, d2, piece, sigma, out):
    """Point, unit tangent and signed curvature of pieces ``piece`` (n,) at σ = ``sigma``
    (n,) into out (n, 5): x, y, tx, ty, κ (``postproc.chord.ChordEvaluator.middle_frame``);
    tangent (0, 0) and κ = 0 where the derivative vanishes. The full series (not truncated at
    ``degree``: the derivatives' tails are not negligible at the same degree)."""
    top = coeffs.shape[1] - 1
    for i in range(len(piece)):
        x = 2.0 * sigma[i] - 1.0
        ax, ay = _clenshaw(coeffs, piece[i], top, x)
        bx, by = _clenshaw(d1, piece[i], top, x)
        cx, cy = _clenshaw(d2, piece[i], top, x)  # curvature is the same in x = 2σ − 1
        speed = _norm(bx, by)
        out[i, 0], out[i, 1] = ax, ay
        if speed > 0.0:
            out[i, 2], out[i, 3] = bx / speed, by / speed
            out[i, 4] = (bx * cy - by * cx) / (speed * speed * speed)
        else:
            out[i, 2] = out[i, 3] = out[i, 4] = 0.0


@_bare
def _span(knots, t0, p, n, x):
    """The knot span j of x in [t[p], t[n]] (knots from knots[t0:]): t[j] ≤ x < t[j + 1],
    p ≤ j ≤ n − 1, the last one at x = t[n] (binary search)."""
    a, b = p, n - 1
    while a < b:
        mid = (a + b + 1) // 2
        if knots[t0 + mid] <= x:
            a = mid
        else:
            b = mid - 1
    return a


@njit(cache=True)
def spline_points(knots, coefs, knot_start, coef_start, count, degree, segment, u, out):
    """Points of B-spline segments by de Boor's algorithm: piece i of ``segment`` (P,) at
    the parameters u[i] (P, K) into out (P, K, 2). Segment s has count[s] homogeneous
    coefficients coefs[coef_start[s]:] (x·w, y·w, w; w = 1 for a polynomial spline) and its
    knots from knots[knot_start[s]:], degree[s]; it is evaluated on
    [t[degree], t[count]] (u clipped there), at the right end from its last span."""
    work = np.empty((int(degree.max()) + 1 if len(degree) else 1, 3))
    for i in range(len(segment)):
        sg = segment[i]
        t0, c0, n, p = knot_start[sg], coef_start[sg], count[sg], degree[sg]
        lo, hi = knots[t0 + p], knots[t0 + n]
        for k in range(u.shape[1]):
            x = min(max(u[i, k], lo), hi)
            j = _span(knots, t0, p, n, x)
            for r in range(p + 1):
                for d in range(3):
                    work[r, d] = coefs[c0 + j - p + r, d]
            for r in range(1, p + 1):
                for m in range(p, r - 1, -1):
                    left = knots[t0 + j - p + m]
                    alpha = (x - left) / (knots[t0 + j + 1 + m - r] - left)
                    for d in range(3):
                        work[m, d] = (1.0 - alpha) * work[m - 1, d] + alpha * work[m, d]
            out[i, k, 0] = work[p, 0] / work[p, 2]
            out[i, k, 1] = work[p, 1] / work[p, 2]


@_bare
def _spline_speed(knots, coefs, n, p, x, work):
    """|C'(x)| of a B-spline (n homogeneous coefficients x·w, y·w, w; degree p; clipped to
    [t[p], t[n]], the right end on its last span): de Boor to level p − 1, whose last two
    points Q give A' = p (Q₁ − Q₀) / (t[j+1] − t[j]), then C' = (A'_xy − C·A'_w) / A_w.
    work: (p + 1, 3)."""
    x = min(max(x, knots[p]), knots[n])
    j = _span(knots, 0, p, n, x)
    while j > p and knots[j + 1] == knots[j]:  # x at the range's end after repeated knots
        j -= 1
    for r in range(p + 1):
        for d in range(3):
            work[r, d] = coefs[j - p + r, d]
    for r in range(1, p):
        for m in range(p, r - 1, -1):
            left = knots[j - p + m]
            alpha = (x - left) / (knots[j + 1 + m - r] - left)
            for d in range(3):
                work[m, d] = (1.0 - alpha) * work[m - 1, d] + alpha * work[m, d]
    span = knots[j + 1] - knots[j]
    alpha = (x - knots[j]) / span
    w = (1.0 - alpha) * work[p - 1, 2] + alpha * work[p, 2]
    cx = ((1.0 - alpha) * work[p - 1, 0] + alpha * work[p, 0]) / w
    cy = ((1.0 - alpha) * work[p - 1, 1] + alpha * work[p, 1]) / w
    scale = p / span
    dx, dy = scale * (work[p, 0] - work[p - 1, 0]), scale * (work[p, 1] - work[p - 1, 1])
    dw = scale * (work[p, 2] - work[p - 1, 2])
    return _norm((dx - cx * dw) / w, (dy - cy * dw) / w)


@njit(cache=True)
def spline_parameters(knots, coefs, degree, u_breaks, s_breaks, du_ds, nodes, weights, tolerance, max_steps, s, out):
    """u(s) of one B-spline at arc lengths s (n,) into out (n,): ``ArcLengthCurve._invert``
    compiled (the same steps, one arc length at a time). A breakpoint of the arc-length
    table (u_breaks, s_breaks, du/ds there) within ``tolerance`` of s gives its u; else
    safeguarded Newton on S(u) − s from the cubic Hermite interpolant of u(s) in s's piece,
    S by Gauss–Legendre (``nodes``, ``weights``) from the piece's start, until |S(u) − s| ≤
    tolerance or the bracket is at rounding (at most ``max_steps``)."""
    n, p = len(coefs), degree
    work = np.empty((p + 1, 3))
    last = len(u_breaks) - 1
    for i in range(len(s)):
        si = s[i]
        at = min(max(np.searchsorted(s_breaks, si), 1), last)
        if si - s_breaks[at - 1] < s_breaks[at] - si:
            at -= 1
        if abs(s_breaks[at] - si) <= tolerance:
            out[i] = u_breaks[at]
            continue
        piece = min(max(np.searchsorted(s_breaks, si, side="right") - 1, 0), last - 1)
        lo_u, hi_u, lo_s, hi_s = u_breaks[piece], u_breaks[piece + 1], s_breaks[piece], s_breaks[piece + 1]
        start_u = lo_u
        width = hi_s - lo_s if hi_s > lo_s else 1.0
        t = (si - lo_s) / width  # the Hermite start (``_hermite_start``)
        slope_lo, slope_hi = du_ds[piece], du_ds[piece + 1]
        cubic = lo_u + t * t * (3.0 - 2.0 * t) * (hi_u - lo_u) + width * (t * (1.0 - t) ** 2 * slope_lo + t * t * (t - 1.0) * slope_hi)
        u = cubic if math.isfinite(slope_lo) and math.isfinite(slope_hi) and math.isfinite(cubic) else lo_u + (hi_u - lo_u) * t
        u = min(max(u, lo_u), hi_u)
        for _ in range(max_steps):
            half, mid = 0.5 * (u - start_u), 0.5 * (start_u + u)
            total = 0.0
            for k in range(len(nodes)):
                total += _spline_speed(knots, coefs, n, p, mid + half * nodes[k], work) * weights[k]
            residual = s_breaks[piece] + half * total - si
            if abs(residual) <= tolerance or hi_u - lo_u <= 4e-16 * max(1.0, abs(u)):
                break
            if residual < 0.0:
                lo_u = u
            elif residual > 0.0:
                hi_u = u
            newton = u - residual / _spline_speed(knots, coefs, n, p, u, work)
            u = newton if math.isfinite(newton) and lo_u < newton < hi_u else 0.5 * (lo_u + hi_u)
        out[i] = u


@_bare
def truncated_degrees(coeffs, out):
    """Per piece (coeffs (P, D + 1, 2)), the least degree ≥ 1 whose tail beyond it,
    Σ_{k>deg} |c_k|, is at most 2⁻⁴⁶ (|c_0| + |c_1|), into out (P,) (``postproc.chord``)."""
    top = coeffs.shape[1] - 1
    for j in range(coeffs.shape[0]):
        size = abs(coeffs[j, 0, 0]) + abs(coeffs[j, 0, 1]) + abs(coeffs[j, 1, 0]) + abs(coeffs[j, 1, 1])
        bound = size * 2.0**-46
        deg, tail = top, 0.0
        for k in range(top, -1, -1):
            tail += abs(coeffs[j, k, 0]) + abs(coeffs[j, k, 1])
            if tail > bound:
                deg = k
                break
        out[j] = max(deg, 1)


@_bare
def _build_graph(px, py, qx, qy, j, coeffs, d1, degree, nodes, from_values, values, row, o):
    """Piece j as a series graph over the chord from (px, py) to (qx, qy), into the block
    of ``row`` from column o (the LOCAL_GRAPH layout, kind slot untouched) → whether it is
    one (the piece is a graph over that chord and its series converges)."""
    k_nodes = len(nodes)
    cx, cy = qx - px, qy - py
    c = _norm(cx, cy)
    if not c > 0.0:
        return False
    ux, uy = cx / c, cy / c
    for k in range(k_nodes):
        xk = 0.5 * c * (1.0 + nodes[k])
        sigma = xk / c
        for _ in range(12):
            dx, dy = _piece_point(coeffs, degree, j, sigma)
            t1x, t1y = _clenshaw(d1, j, max(degree[j] - 1, 0), 2.0 * sigma - 1.0)
            slope = 2.0 * (t1x * ux + t1y * uy)  # dX/dσ (the series is in x = 2σ − 1)
            if not slope > 0.0:
                return False
            step = ((dx - px) * ux + (dy - py) * uy - xk) / slope
            sigma = min(max(sigma - step, 0.0), 1.0)
            if abs(step) <= NODE_STEP:
                break  # Newton is quadratic: the next step would be ~1e-18
        dx, dy = _piece_point(coeffs, degree, j, sigma)
        values[k] = -(dx - px) * uy + (dy - py) * ux
    size = abs(px) + abs(py) + c
    g0 = o + _G0
    for k in range(k_nodes):
        acc = 0.0
        for l in range(k_nodes):
            acc += from_values[k, l] * values[l]
        row[g0 + k] = acc
    deg = k_nodes - 1
    if abs(row[g0 + deg]) + abs(row[g0 + deg - 1]) > size * 2.0**-40:
        return False  # the series has not converged (a cusp, as where the involute starts)
    tail = 0.0
    while deg > 1:
        tail += abs(row[g0 + deg])
        if tail > size * 2.0**-44:
            break
        deg -= 1
    # derivative series: c'_{k-1} = c'_{k+1} + 2k c_k, c'_0 halved
    for order in range(2):
        src, dst = g0 + order * k_nodes, g0 + (order + 1) * k_nodes
        nxt = cur = 0.0
        for k in range(k_nodes - 1, 0, -1):
            val = nxt + 2.0 * k * row[src + k]
            row[dst + k - 1] = val
            nxt, cur = cur, val
        row[dst] *= 0.5
    bound = size_g = 0.0
    for k in range(deg + 1):
        bound += abs(row[g0 + 2 * k_nodes + k])
        size_g += abs(row[g0 + k])
    row[o + _G_C], row[o + _G_UX], row[o + _G_UY], row[o + _G_DEG] = c, ux, uy, deg
    row[o + _G_KAPPA] = bound * 4.0 / (c * c)  # ≥ sup |G''| (x-units)
    row[o + _G_GMAX] = size_g  # ≥ sup |G|
    return True


@njit(cache=True)
def build_graphs(p, q, first, coeffs, d1, d2, degree, nodes, from_values, out):
    """The graph row (see above) of every interval into out (n, GRAPH_WIDTH or
    GRAPHS_WIDTH): LOCAL_GRAPH where the interval has one piece and it is a graph over the
    chord; with the wide table, LOCAL_GRAPHS where it has two across a smooth joint and
    each is a graph over its own chord; LOCAL_NONE (0) otherwise."""
    values = np.empty(len(nodes))
    wide = out.shape[1] >= GRAPHS_WIDTH
    for i in range(len(first) - 1):
        row = out[i]
        row[:] = 0.0
        lo, count = first[i], first[i + 1] - first[i]
        px, py, qx, qy = p[i, 0], p[i, 1], q[i, 0], q[i, 1]
        if count == 1:
            if _build_graph(px, py, qx, qy, lo, coeffs, d1, degree, nodes, from_values, values, row, 0):
                row[_G_OK] = LOCAL_GRAPH
        elif count == 2 and wide:
            t1x, t1y = _clenshaw(d1, lo, degree[lo], 1.0)  # the tangents at the joint
            t2x, t2y = _clenshaw(d1, lo + 1, degree[lo + 1], -1.0)
            turn = abs(math.atan2(t1x * t2y - t1y * t2x, t1x * t2x + t1y * t2y))
            if not turn <= CORNER_TURN:
                continue
            jx, jy = _piece_point(coeffs, degree, lo, 1.0)
            kx, ky = _piece_point(coeffs, degree, lo + 1, 0.0)
            if _build_graph(px, py, jx, jy, lo, coeffs, d1, degree, nodes, from_values, values, row, 0) and \
                    _build_graph(kx, ky, qx, qy, lo + 1, coeffs, d1, degree, nodes, from_values, values, row, _B2):
                row[_G_OK], row[_J_X], row[_J_Y] = LOCAL_GRAPHS, kx, ky
            else:
                row[:] = 0.0


@_bare
def _graph_foot(row, o, xi, eta):
    """Foot point of chord-frame (xi, eta) on the graph → (ok, x, G, G').

    Newton on x stops after a step below FOOT_STEP × c, with G and G' there from their
    Taylor series (error ~ step³ G'''). The foot is then within δ ~ κ·step² of the true
    one, and the distance d, stationary in x, within ~δ²/(2d) of it; since the steps
    themselves are ~d·|G'|, that is below both 1e-20 mm²/d and κ²d³G'⁴: ~1e-15 mm at
    worst. The graph is the block of ``row`` from column o."""
    c, deg = row[o + _G_C], int(row[o + _G_DEG])
    k1 = GRAPH_DEGREE + 1
    g0, kappa = o + _G0, row[o + _G_KAPPA]
    x = min(max(xi, 0.0), c)
    g = g1 = 0.0
    for _ in range(PROJECTION_STEPS + 2):
        t = 2.0 * x / c - 1.0
        g, g1, g2 = _series3(row, g0, k1, deg, t)
        g1 *= 2.0 / c
        g2 *= 4.0 / (c * c)
        r = g - eta
        if abs(r) * kappa > GRAPH_REACH:
            return False, x, g, g1
        step = ((x - xi) + r * g1) / (1.0 + g1 * g1 + r * g2)
        x_new = min(max(x - step, 0.0), c)
        delta = x_new - x
        x = x_new
        if abs(delta) <= FOOT_STEP * c:
            return True, x, g + delta * (g1 + 0.5 * delta * g2), g1 + delta * g2
    return False, x, g, g1


@njit(cache=True, _nrt=False, inline="always")
def _graph_deviation(row, o, sx, sy, x, y):
    """Signed normal deviation of (x, y) from the graph block of ``row`` at column o, over
    the chord from (sx, sy), and the graph's normal there, table coordinates → (found, e,
    N_x, N_y); at an end of the graph the signed distance (``_beyond_end``); not found
    where the point is out of the graph's reach (``_graph_foot``)."""
    ux, uy = row[o + _G_UX], row[o + _G_UY]
    xi, eta = (x - sx) * ux + (y - sy) * uy, -(x - sx) * uy + (y - sy) * ux
    found, fx, fg, fg1 = _graph_foot(row, o, xi, eta)
    if not found:
        return False, 0.0, 0.0, 0.0
    norm = math.sqrt(1.0 + fg1 * fg1)
    ncx, ncy = -fg1 / norm, 1.0 / norm  # chord frame
    if 0.0 < fx < row[o + _G_C]:
        e = (xi - fx) * ncx + (eta - fg) * ncy
    else:  # the foot is an end of the piece
        _, e, ncx, ncy = _beyond_end(xi - fx, eta - fg, ncx, ncy)
    return True, e, ncx * ux - ncy * uy, ncx * uy + ncy * ux


@_bare
def _graphs_deviation(row, px, py, x, y):
    """``_graph_deviation`` on the nearer of a LOCAL_GRAPHS row's two graphs → (found, e,
    N_x, N_y); not found where a graph that could be the nearer is out of reach (left to
    the pieces).

    Each graph lies over its own chord, so (x, y) is at least ``past`` from the first
    (how far its projection on the first chord lies beyond that chord's end) and at least
    ``behind`` from the second (how far before the second chord's start): the graph on the
    point's side is measured first, and the other only where it could be strictly nearer
    (every sample but those near the joint skips it)."""
    jx, jy = row[_J_X], row[_J_Y]
    past = (x - px) * row[_G_UX] + (y - py) * row[_G_UY] - row[_G_C]
    behind = -((x - jx) * row[_B2 + _G_UX] + (y - jy) * row[_B2 + _G_UY])
    if past > behind:  # the second graph's side
        found2, e2, nx2, ny2 = _graph_deviation(row, _B2, jx, jy, x, y)
        if not found2 or abs(e2) <= past:
            return found2, e2, nx2, ny2
        found, e, nx, ny = _graph_deviation(row, 0, px, py, x, y)
    else:
        found, e, nx, ny = _graph_deviation(row, 0, px, py, x, y)
        if not found or abs(e) <= behind:
            return found, e, nx, ny
        found2, e2, nx2, ny2 = _graph_deviation(row, _B2, jx, jy, x, y)
    if not (found and found2):
        return False, e, nx, ny
    if abs(e2) < abs(e):
        return True, e2, nx2, ny2
    return True, e, nx, ny


@njit(cache=True, _nrt=False, inline="always")
def _closed_piece(row, o, x, y):
    """Distance from (x, y) to the line or arc piece at row[o:], the signed normal deviation
    (x − foot)·N and N, the piece's left normal at the foot point (the radial or
    perpendicular projection, or the nearer end where that falls outside the piece) →
    (distance, e, N_x, N_y)."""
    ax, ay, bx, by = row[o + _AX], row[o + _AY], row[o + _BX], row[o + _BY]
    if row[o + _K] == LOCAL_LINE:
        ux, uy = row[o + _UX], row[o + _UY]
        nx, ny = -uy, ux
        xi = (x - ax) * ux + (y - ay) * uy
        if 0.0 < xi < row[o + _LEN]:
            e = (x - ax) * nx + (y - ay) * ny
            return abs(e), e, nx, ny
        fx, fy = (ax, ay) if xi <= 0.0 else (bx, by)
        return _beyond_end(x - fx, y - fy, nx, ny)
    ox, oy, rho, sense = row[o + _OX], row[o + _OY], row[o + _RHO], row[o + _SENSE]
    vx, vy = x - ox, y - oy
    rax, ray, rbx, rby = ax - ox, ay - oy, bx - ox, by - oy
    r = _norm(vx, vy)
    if r > 0.0 and sense * (rax * vy - ray * vx) >= 0.0 and sense * (vx * rby - vy * rbx) >= 0.0:
        return abs(r - rho), sense * (rho - r), -sense * vx / r, -sense * vy / r
    if _norm(x - ax, y - ay) <= _norm(x - bx, y - by):
        fx, fy, rx, ry = ax, ay, rax, ray
    else:
        fx, fy, rx, ry = bx, by, rbx, rby
    return _beyond_end(x - fx, y - fy, -sense * rx / rho, -sense * ry / rho)


@_bare
def _beyond_end(ex, ey, nx, ny):
    """A point whose foot is a piece's end, offset (ex, ey) from it, N the normal there →
    (distance, e, n): e is the distance signed as the offset's side of N, and n its
    direction, so e = offset · n and the deviation stays a signed distance."""
    dist = _norm(ex, ey)
    if not dist > 0.0:
        return 0.0, 0.0, nx, ny
    side = 1.0 if ex * nx + ey * ny >= 0.0 else -1.0
    return dist, side * dist, side * ex / dist, side * ey / dist


@njit(cache=True, _nrt=False, inline="always")
def _analytic(row, x, y):
    """``_closed_piece`` of a closed-form row: of its piece, or of the nearer of its two
    (points equidistant from both take the mean deviation and normal, as ``_deviation``)."""
    dist, e, nx, ny = _closed_piece(row, _P1, x, y)
    if row[_G_OK] != LOCAL_PAIR:
        return dist, e, nx, ny
    dist2, e2, nx2, ny2 = _closed_piece(row, _P2, x, y)
    if dist2 < dist:
        return dist2, e2, nx2, ny2
    if dist2 == dist:
        return dist, 0.5 * (e + e2), 0.5 * (nx + nx2), 0.5 * (ny + ny2)
    return dist, e, nx, ny


@_bare
def _closed_point(row, o, u):
    """The point at fraction u of the arc length of the piece at row[o:]."""
    ax, ay, bx, by = row[o + _AX], row[o + _AY], row[o + _BX], row[o + _BY]
    if row[o + _K] == LOCAL_LINE:
        return ax + u * (bx - ax), ay + u * (by - ay)
    ox, oy, rho = row[o + _OX], row[o + _OY], row[o + _RHO]
    rax, ray, rbx, rby = ax - ox, ay - oy, bx - ox, by - oy
    sweep = math.atan2(rax * rby - ray * rbx, rax * rbx + ray * rby)  # the piece turns less than π
    angle = math.atan2(ray, rax) + u * sweep
    return ox + rho * math.cos(angle), oy + rho * math.sin(angle)


@_bare
def chord_offset_bound(px, py, qx, qy, a):
    """B ≥ max over τ of |A(τ) − L(τ)|, the path cut's distance from the chord's point at
    the same time (``_unique_foot`` derives it)."""
    a = abs(a)
    size = _norm(px, py) + _norm(qx, qy)
    return min(0.25 * a * size, a * _norm(qx - px, qy - py) / 4.0 + a * a * size * (2.0 / 27.0) + a * a * a * size * (9.0 / 512.0))


@_bare
def _unique_foot(row, px, py, qx, qy, a):
    """Whether every point of the path cut at increment a has one nearest point on the
    interval's desired piece, varying continuously (proved from a bound, not sampled).
    With the chord L(τ) = p + τ(q − p) and c = |q − p|,

        A(τ) − L(τ) = (1 − τ)(R(−aτ) − I) p + τ (R(a(1 − τ)) − I) q
                    = aτ(1 − τ) J (q − p) + (1 − τ) E(−aτ) p + τ E(a(1 − τ)) q,

    R(θ) − I = θJ + E(θ), |R(θ) − I| ≤ |θ| and |E(θ)| ≤ θ²/2 + |θ|³/6; the maxima over τ of
    τ(1 − τ), τ²(1 − τ) and τ³(1 − τ) are 1/4, 4/27 and 27/256, so |A(τ) − L(τ)| ≤ B =
    min(|a|(|p| + |q|)/4, |a|c/4 + (2/27)a²(|p| + |q|) + (9/512)|a|³(|p| + |q|)), and

    * a line piece: always (the nearest point on a segment is unique and continuous);
    * an arc piece turning ≤ π: B ≤ UNIQUE_ARC × the distance h from its centre to the
      chord keeps every A(τ) at least h/2 from the centre and within π/6 of the piece's
      angular span, where the nearest point is the radial projection or the nearer end;
    * a series graph y = G(x): (sup|G| + B) sup|G''| ≤ UNIQUE_GRAPH keeps the squared
      distance from A(τ) to (x, G(x)) strictly convex in x on [0, c];
    * two pieces across a joint (LOCAL_PAIR, LOCAL_GRAPHS): ``_joint_certified``.
    """
    kind = row[_G_OK]
    if kind == LOCAL_LINE:
        return True
    bound = chord_offset_bound(px, py, qx, qy, a)
    if kind == LOCAL_ARC:
        return bound <= UNIQUE_ARC * _norm(0.5 * (px + qx) - row[_P1 + _OX], 0.5 * (py + qy) - row[_P1 + _OY])
    if kind == LOCAL_GRAPH:
        return (row[_G_GMAX] + bound) * row[_G_KAPPA] <= UNIQUE_GRAPH
    if kind == LOCAL_PAIR or kind == LOCAL_GRAPHS:
        return _joint_certified(row, px, py, qx, qy, bound)
    return False


#: Largest angle (rad) of the desired path's tangent from the chord for the two-piece
#: certificate (cos ψ ≥ 0.54: the path is a graph over the chord with bounded slope).
JOINT_SLOPE_ANGLE = 1.0


@_bare
def _joint_point(row):
    """The joint of a LOCAL_PAIR or LOCAL_GRAPHS row (table coordinates)."""
    if row[_G_OK] == LOCAL_PAIR:
        return row[_P1 + _BX], row[_P1 + _BY]
    return row[_J_X], row[_J_Y]


@_bare
def _joint_certified(row, px, py, qx, qy, bound):
    """``_unique_foot`` of an interval across one joint (a LOCAL_PAIR or LOCAL_GRAPHS row),
    B = ``bound``. In the frame of the chord p → q (length c), the desired path is a graph
    y = G(x) on [0, c] when no tangent turns ψ_max < π/2 from the chord: each piece's
    tangent lies within φ_b of its own chord (half an arc's sweep; atan sup|G_b'| for a
    series graph), which lies within β_b of the main chord, so ψ_max = max_b (β_b + φ_b).
    Then |G| ≤ M = d_J + max_b M_b (d_J: the joint's distance from the chord line, M_b: the
    piece's from its own chord), |G''| = κ / cos³ψ ≤ K = max_b K_b / cos³ψ_max on each
    piece, and G' jumps at the joint by |Δ| ≤ θ / cos²ψ_max for a joint turning the
    tangent by θ. For a path point (ξ, η), |η| ≤ B, the squared distance
    f(x) = (x − ξ)² + (G − η)² has f'' ≥ 2μ, μ = 1 − (M + B)K > 0, on each piece:

    * θ = 0: f' is continuous and increasing, the foot unique: the Hausdorff distance is
      the actual→desired one, as for one graph;
    * θ > 0: f' may jump down by 2(M + B)|Δ| at the joint, and a point then has two feet
      straddling it; the desired points between them are within
      √(d² + 2(M + B)²Δ²/μ) ≤ d + (M + B)|Δ|√(2/μ) of it (f rises on the left foot's side
      at most until the jump, by at most that), so desired→actual exceeds actual→desired
      by at most that: certified where μ ≥ ½ and 2(M + B)|Δ| ≤ 2⁻⁴⁴ (|p| + |q|), the
      series graphs' own truncation level.

    The actual→desired distance is then sampled on each side of the joint's foot time
    (``_joint_backward``).
    """
    cx, cy = qx - px, qy - py
    c = _norm(cx, cy)
    if not c > 0.0:
        return False
    ux, uy = cx / c, cy / c
    pair = row[_G_OK] == LOCAL_PAIR
    jx, jy = _joint_point(row)
    kink = row[_G_TURN] + 1e-15 if pair else row[_KINK]  # a pair's tangents: closed forms
    if not kink <= 1e-3:
        return False
    psi = m = k = 0.0
    for b in range(2):
        if pair:
            o = _P1 + b * PIECE_WIDTH
            sx, sy, ex, ey = row[o + _AX], row[o + _AY], row[o + _BX], row[o + _BY]
            m_b = k_b = phi_b = 0.0
            if row[o + _K] == LOCAL_ARC:  # a minor arc (a pair's parts turn ≤ π)
                rho, half = row[o + _RHO], 0.5 * row[o + _LEN]
                if not half < rho:
                    return False
                phi_b = math.asin(half / rho)
                m_b = half * half / (rho + math.sqrt(rho * rho - half * half))
                k_b = 1.0 / rho
        else:
            o = 0 if b == 0 else _B2
            sx, sy = (px, py) if b == 0 else (row[_J_X], row[_J_Y])
            c_b = row[o + _G_C]
            ex, ey = sx + c_b * row[o + _G_UX], sy + c_b * row[o + _G_UY]
            slope = 0.0  # ≥ sup |G_b'| (the derivative series, x-units)
            for kk in range(int(row[o + _G_DEG]) + 1):
                slope += abs(row[o + _G0 + GRAPH_DEGREE + 1 + kk])
            phi_b = math.atan(slope * 2.0 / c_b)
            m_b, k_b = row[o + _G_GMAX], row[o + _G_KAPPA]
        vx, vy = ex - sx, ey - sy
        beta = abs(math.atan2(ux * vy - uy * vx, ux * vx + uy * vy))
        psi, m, k = max(psi, beta + phi_b), max(m, m_b), max(k, k_b)
    if not psi <= JOINT_SLOPE_ANGLE:
        return False
    cos_psi = math.cos(psi)
    reach = abs(-(jx - px) * uy + (jy - py) * ux) + m + bound  # M + B
    if not reach * k / (cos_psi * cos_psi * cos_psi) <= UNIQUE_GRAPH:
        return False
    return 2.0 * reach * kink / (cos_psi * cos_psi) <= 2.0**-44 * (_norm(px, py) + _norm(qx, qy))


#: Joint vertices measured per interval by the search's deviations (beyond the sample times).
JOINT_TERMS = 2


@_bare
def _path_foot(x, y, px, py, qx, qy, dx, dy, alpha):
    """Nearest point of the path A on [0, 1] to (x, y) by safeguarded Newton from the foot
    on the chord p q → (distance, τ, A(τ)); the path stays near its chord, so that start
    is global."""
    cx, cy = qx - px, qy - py
    length2 = cx * cx + cy * cy
    t = ((x - px) * cx + (y - py) * cy) / length2 if length2 > 0.0 else 0.0
    t = min(max(t, 0.0), 1.0)
    for _ in range(PROJECTION_STEPS):
        cx, cy, c1x, c1y, c2x, c2y = _path(px, py, dx, dy, alpha, t)
        t_new = _newton(t, cx - x, cy - y, c1x, c1y, c2x, c2y)
        moved, t = abs(t_new - t), t_new
        if moved <= PROJECTION_DONE:
            break
    fx, fy = _path_point(px, py, dx, dy, alpha, t)
    return _norm(x - fx, y - fy), t, fx, fy


@_bare
def _interval_deviations(px, py, qx, qy, a, lo, hi, coeffs, d1, d2, degree, desired, grid, graph, taus, signed, gradient):
    """Signed deviations of A(τ) at ``taus`` and their α-derivatives (one interval) into
    signed, gradient (len(taus) + JOINT_TERMS,): after the taus' come the distances of the
    interval's joints from the path (0 where it has none); returns max |signed|. On the
    interval's row ``graph`` where it is valid and the point within its reach, else by
    projection on the pieces from the nearest sample."""
    c_a, s_a, c_first, s_first, c_step, s_step, uniform = _rotations(a, taus)
    return _rotated_deviations(px, py, qx, qy, a, c_a, s_a, c_first, s_first, c_step, s_step, uniform,
                               lo, hi, coeffs, d1, d2, degree, desired, grid, graph, taus, signed, gradient)


@_bare
def _rotations(a, taus):
    """The rotations ``_rotated_deviations`` needs: cos and sin of a, of a·τ₀ and, where the
    taus are equally spaced (``uniform``, a ≠ 0: R(−ατ) by one rotation per step, rounding
    ~1e-16 per step), of a·(τ₁ − τ₀) → (c_a, s_a, c_first, s_first, c_step, s_step, uniform)."""
    n_tau = len(taus)
    step = taus[1] - taus[0] if n_tau > 1 else 0.0
    uniform = a != 0.0 and n_tau > 2 and abs(taus[n_tau - 1] - taus[0] - (n_tau - 1) * step) <= 1e-14
    c_first, s_first = (math.cos(a * taus[0]), math.sin(a * taus[0])) if a != 0.0 else (1.0, 0.0)
    c_step, s_step = (math.cos(a * step), math.sin(a * step)) if uniform else (1.0, 0.0)
    return math.cos(a), math.sin(a), c_first, s_first, c_step, s_step, uniform


@_bare
def _rotated_deviations(px, py, qx, qy, a, c_a, s_a, c_first, s_first, c_step, s_step, uniform,
                        lo, hi, coeffs, d1, d2, degree, desired, grid, graph, taus, signed, gradient):
    """``_interval_deviations`` given its rotations (``_rotations(a, taus)``: the coupling
    computes them once per grid level, for every interval)."""
    dx, dy = c_a * qx - s_a * qy - px, s_a * qx + c_a * qy - py
    jx, jy = -dy, dx  # J (R(α) q − p)
    kind = graph[_G_OK]
    worst = 0.0
    n_tau = len(taus)
    c, s = c_first, s_first
    for l in range(n_tau):
        tau = taus[l]
        if l > 0 and a != 0.0:
            if uniform:
                c, s = c * c_step - s * s_step, s * c_step + c * s_step
            else:
                c, s = math.cos(a * tau), math.sin(a * tau)
        wx, wy = px + tau * dx, py + tau * dy
        x, y = c * wx + s * wy, -s * wx + c * wy  # A(τ) = R(−ατ) w
        found = False
        if _closed_row(kind):
            _, e, nx, ny = _analytic(graph, x, y)
            found = True
        elif kind == LOCAL_GRAPH:
            found, e, nx, ny = _graph_deviation(graph, 0, px, py, x, y)
        elif kind == LOCAL_GRAPHS:
            found, e, nx, ny = _graphs_deviation(graph, px, py, x, y)
        if not found:
            e, nx, ny = _deviation(x, y, lo, hi, coeffs, d1, d2, degree, desired, grid)
        gx, gy = c * jx + s * jy, -s * jx + c * jy
        signed[l] = e
        gradient[l] = tau * (1.0 - tau) * (gx * nx + gy * ny)
        worst = max(worst, abs(e))
    signed[n_tau:] = 0.0
    gradient[n_tau:] = 0.0
    if kind == LOCAL_PAIR or ((kind == LOCAL_NONE or kind == LOCAL_GRAPHS) and hi - lo > 1):
        worst = max(worst, _joint_terms(px, py, qx, qy, dx, dy, a, lo, hi, desired, graph, signed, gradient, n_tau))
    return worst


@_bare
def _joint_terms(px, py, qx, qy, dx, dy, a, lo, hi, desired, graph, signed, gradient, n_tau):
    """Each joint vertex's distance to the path and its α-derivative (the foot is
    stationary) into signed, gradient from n_tau on: where the desired path has a corner,
    the samples of the other direction miss the vertex. Returns the largest."""
    jx, jy = -dy, dx
    worst = 0.0
    terms = 1 if graph[_G_OK] == LOCAL_PAIR else min(hi - lo - 1, len(signed) - n_tau)
    for t_i in range(terms):
        if graph[_G_OK] == LOCAL_PAIR:
            vx, vy = graph[_P1 + _BX], graph[_P1 + _BY]
        else:
            vx, vy = desired[lo + 1 + t_i, 0, 0], desired[lo + 1 + t_i, 0, 1]
        dist, tau, fx, fy = _path_foot(vx, vy, px, py, qx, qy, dx, dy, a)
        if dist > 0.0:
            cc, ss = math.cos(a * tau), math.sin(a * tau)
            gx, gy = cc * jx + ss * jy, -ss * jx + cc * jy
            signed[n_tau + t_i] = dist
            gradient[n_tau + t_i] = -tau * (1.0 - tau) * ((vx - fx) * gx + (vy - fy) * gy) / dist
            worst = max(worst, dist)
    return worst


#: The same, inlined into the polishing loop (numba's IR inlining costs compile time, so
#: only where it is called most).
_interval_deviations_inline = njit(cache=True, _nrt=False, inline="always")(_interval_deviations.py_func)
#: ``_rotated_deviations`` inlined into the coupling's loop over the grid levels (a call
#: per level cost ~30 of its ~60 ns).
_rotated_deviations_inline = njit(cache=True, _nrt=False, inline="always")(_rotated_deviations.py_func)


@njit(cache=True)
def deviations(p, q, alpha, first, coeffs, d1, d2, degree, desired, grid, graphs, taus, signed, gradient):
    """Signed normal deviation of A(τ) from the desired path at ``taus`` and its exact
    α-derivative, into ``signed`` and ``gradient`` (n, len(taus)); see
    ``ChordEvaluator.deviations``."""
    e, g = np.empty(len(taus) + JOINT_TERMS), np.empty(len(taus) + JOINT_TERMS)
    for i in range(len(alpha)):
        _interval_deviations(
            p[i, 0], p[i, 1], q[i, 0], q[i, 1], alpha[i], first[i], first[i + 1],
            coeffs, d1, d2, degree, desired, grid, graphs[i], taus, e, g,
        )
        signed[i, :], gradient[i, :] = e[: len(taus)], g[: len(taus)]


# -- redundancy search (postproc.kinematics.redundant) -------------------------------------

#: Scan of the bracketing model per interval: linear points over ± SCAN_SPAN × the natural
#: α scale, and log-spaced points per sign over LOG_DECADES below the C-velocity limit.
SCAN_LINEAR = 33
SCAN_SPAN = 8.0
SCAN_LOG = 24
LOG_DECADES = 6.0
#: Newton steps (safeguarded by the scan's sign-change bracket, from its secant point)
#: refining a root of the model, and the relative step that ends them: a root is only
#: where a polish starts, and the model's roots lie ~1 % from the optima anyway (a
#: tolerance at 1e-15 took every step on rounding; looser ones, 1e-3, picked the wrong
#: basin on some arcs). Newton takes ~1.5 steps per root where Illinois took ~8.
ROOT_STEPS = 40
ROOT_DONE = 1e-6
#: Candidates polished per interval, and the most polishing steps of each.
POLISHED = 2
POLISH_STEPS = 12
#: Polishing stops when the linear model promises to lower the sampled error by less than
#: this fraction.
POLISH_GAIN = 1e-4
#: After a step that failed, polishing stops if the model had promised less than this fraction.
POLISH_STALL = 1e-2
#: Polishing stops once the sampled error is below this (mm): ten femtometres, five orders
#: below atomic size and the 1e-9 mm the search is held to. Curves the machine cuts exactly,
#: such as the involute about the table centre, would otherwise take every step on
#: rounding (at 1e-12 the involute's search took 6.5 µs per interval, at 1e-11 5.4 µs; on
#: a log spiral 27 of 23 000 intervals end up to 1.1 % higher, all near 1e-11 mm).
POLISH_FLOOR_MM = 1e-11
#: Sample times of the last polish of an interval across a corner (equally spaced, inside);
#: a joint is a corner above CORNER_TURN: a smaller kink moves the vertex by
#: ≈ c·turn/4 < 1e-9 mm, and tangents from the pieces' series are exact to ~1e-10.
CORNER_TAUS = 63
#: Trust region of the final polish on the fine sample times (fraction of max(|α|, scale)).
FINE_WIDTH = 0.1
#: Most candidates per interval (0, polar, model roots).
MAX_CANDIDATES = 24


@_bare
def _model_at(px, py, qx, qy, mx, my, tx, ty, kappa, c2, s2):
    """Bracketing model at increment a, given cos(a/2), sin(a/2): the offset of A(½; a)
    from the desired curve's osculating parabola at the interval's middle, η − κξ²/2 in
    the (tangent, normal) frame there (mm)."""
    c, s = c2 * c2 - s2 * s2, 2.0 * s2 * c2
    wx, wy = 0.5 * (px + c * qx - s * qy), 0.5 * (py + s * qx + c * qy)
    ax, ay = c2 * wx + s2 * wy - mx, -s2 * wx + c2 * wy - my
    xi = ax * tx + ay * ty
    eta = ay * tx - ax * ty
    return eta - 0.5 * kappa * xi * xi


@_bare
def _model_slope(px, py, qx, qy, mx, my, tx, ty, kappa, a):
    """The bracketing model (``_model_at``) at a and its a-derivative: with d = R(a) q − p,
    the point moves by dA/da = ¼ R(−a/2) J d, so h' = η' − κ ξ ξ'."""
    c2, s2 = math.cos(0.5 * a), math.sin(0.5 * a)
    c, s = c2 * c2 - s2 * s2, 2.0 * s2 * c2
    wx, wy = 0.5 * (px + c * qx - s * qy), 0.5 * (py + s * qx + c * qy)
    ax, ay = c2 * wx + s2 * wy - mx, -s2 * wx + c2 * wy - my
    xi = ax * tx + ay * ty
    eta = ay * tx - ax * ty
    jx, jy = -(s * qx + c * qy - py), c * qx - s * qy - px  # J d
    vx, vy = 0.25 * (c2 * jx + s2 * jy), 0.25 * (-s2 * jx + c2 * jy)
    dxi, deta = vx * tx + vy * ty, vy * tx - vx * ty
    return eta - 0.5 * kappa * xi * xi, deta - kappa * xi * dxi


@_bare
def _xy_ok(px, py, qx, qy, a, max_xy):
    """Whether the gantry's move |R(a) q − p| stays within max_xy (inf: no limit)."""
    if not math.isfinite(max_xy):
        return True
    return _xy_ok_turned(px, py, qx, qy, math.cos(a), math.sin(a), max_xy)


@_bare
def _xy_ok_turned(px, py, qx, qy, c, s, max_xy):
    """``_xy_ok`` given cos a, sin a."""
    return _norm(c * qx - s * qy - px, s * qx + c * qy - py) <= max_xy * (1.0 + 1e-12)


@_bare
def _active(e, g, delta):
    """The signed line s·(e_l + g_l δ) that attains F(δ) = max_l |e_l + g_l δ| → (F, a, b):
    F(δ) = a + b δ near δ."""
    best, a, b = -1.0, 0.0, 0.0
    for l in range(len(e)):
        v = e[l] + g[l] * delta
        if v >= 0.0 and v > best:
            best, a, b = v, e[l], g[l]
        elif v < 0.0 and -v > best:
            best, a, b = -v, -e[l], -g[l]
    return best, a, b


@_bare
def _minimax(e, g, width):
    """argmin over |δ| ≤ width of F(δ) = max_l |e_l + g_l δ|, exactly: F is convex and
    piecewise linear, so the crossing of the lines active at the two ends of a bracket
    either is the minimum (F there equals both lines) or replaces one end (each step
    removes a line; bisection if a crossing leaves the bracket)."""
    lo, hi = -width, width
    f_lo, a_lo, b_lo = _active(e, g, lo)
    f_hi, a_hi, b_hi = _active(e, g, hi)
    if b_lo >= 0.0:  # F does not fall anywhere in the bracket
        return lo
    if b_hi <= 0.0:
        return hi
    best, best_f = (lo, f_lo) if f_lo <= f_hi else (hi, f_hi)
    for _ in range(4 * len(e) + 8):
        delta = (a_hi - a_lo) / (b_lo - b_hi)
        if not lo < delta < hi:
            delta = 0.5 * (lo + hi)
        f, a, b = _active(e, g, delta)
        if f < best_f:
            best, best_f = delta, f
        if f <= a_lo + b_lo * delta + 1e-15 * abs(f) or hi - lo <= 1e-15 * width:
            break  # the minimum: no line above the two crossing ones
        if b > 0.0:
            hi, a_hi, b_hi = delta, a, b
        elif b < 0.0:
            lo, a_lo, b_lo = delta, a, b
        else:
            break
    return best


@_bare
def _polish(alpha, s_alpha, width, limit, max_xy, px, py, qx, qy, lo, hi, coeffs, d1, d2, degree, desired, grid, graph, taus, e, g, e_trial, g_trial):
    """Minimax steps on the linearised deviations at ``taus`` from ``alpha``, in a trust
    region ``width`` that shrinks when a step does not lower the sampled error, until the
    linear model promises less than POLISH_GAIN of it → (α, sampled error); e, g, e_trial,
    g_trial: work arrays (len(taus) + JOINT_TERMS,); e and g end holding the deviations at
    the α returned. s_alpha ≥ 0: e and g already hold them at ``alpha`` (s_alpha their
    largest |e|), else they are computed."""
    if s_alpha < 0.0:
        s_alpha = _interval_deviations(px, py, qx, qy, alpha, lo, hi, coeffs, d1, d2, degree, desired, grid, graph, taus, e, g)
    swapped = False
    for _ in range(POLISH_STEPS):
        if s_alpha <= POLISH_FLOOR_MM:
            break
        step = _minimax(e, g, width)
        promised = 0.0
        for l in range(len(e)):
            promised = max(promised, abs(e[l] + g[l] * step))
        if s_alpha - promised <= POLISH_GAIN * s_alpha:
            break
        trial = min(max(alpha + step, -limit), limit)
        if trial == alpha or not _xy_ok(px, py, qx, qy, trial, max_xy):
            width *= 0.25
            continue
        s_trial = _interval_deviations_inline(px, py, qx, qy, trial, lo, hi, coeffs, d1, d2, degree, desired, grid, graph, taus, e_trial, g_trial)
        if s_trial < s_alpha:
            moved = abs(trial - alpha)
            alpha, s_alpha = trial, s_trial
            e, e_trial, g, g_trial = e_trial, e, g_trial, g
            swapped = not swapped
            width = max(2.0 * moved, 0.25 * width)
            if moved <= 1e-13 * max(abs(alpha), 1e-300):
                break
        else:  # the linear model overshot: trust it over half that step at most
            if s_alpha - promised <= POLISH_STALL * s_alpha:
                break  # and it promised little: the model's resolution is reached
            width = 0.5 * abs(trial - alpha)
        if width <= 1e-15 * max(abs(alpha), 1e-300):
            break
    if swapped:  # the caller's e and g are this e_trial and g_trial
        for l in range(len(e)):
            e_trial[l], g_trial[l] = e[l], g[l]
    return alpha, s_alpha


@_bare
def _interleaved(px, py, qx, qy, a, lo, hi, coeffs, d1, d2, degree, desired, grid, graph, taus_even, e_odd, g_odd, n_odd,
                 e_even, g_even, e, g):
    """``_interval_deviations`` at times t_0 < t_1 < … whose odd ones (t_1, t_3, …: n_odd of
    them) are known at the same increment (e_odd, g_odd): the even ones (``taus_even``) are
    computed into the work arrays e_even, g_even (at least n_even + JOINT_TERMS long), and
    both merged into e, g with the joint terms → max |e|."""
    n_even = len(taus_even)
    worst = _interval_deviations(px, py, qx, qy, a, lo, hi, coeffs, d1, d2, degree, desired, grid, graph, taus_even, e_even, g_even)
    for l in range(n_even):
        e[2 * l], g[2 * l] = e_even[l], g_even[l]
    for l in range(n_odd):
        e[2 * l + 1], g[2 * l + 1] = e_odd[l], g_odd[l]
        worst = max(worst, abs(e_odd[l]))
    n = n_even + n_odd
    for t in range(JOINT_TERMS):  # the joint terms
        e[n + t], g[n + t] = e_even[n_even + t], g_even[n_even + t]
    return worst


@njit(cache=True)
def search(p, q, mid, tangent, kappa, scale, first, coeffs, d1, d2, degree, desired, piece_speed, grid, graphs, taus,
           limit, max_xy, steps, out_alpha, out_error):
    """Min-error table increment of every interval, |α| ≤ limit, gantry move ≤ max_xy.

    1. bracket: the sign changes (and touching minima) of the bracketing model on a
       multi-scale scan mark the basins; each root is refined by Newton (``_model_slope``);
    2. score the roots and the cartesian (0) and polar (−Δθ) candidates by the normal
       deviations at every fourth of the sample times ``taus`` (τ₄, τ₈, …);
    3. polish the best POLISHED (``_polish``) on the deviations at every second (τ₂, τ₄,
       …), then the better of them on those at ``taus`` (and across a joint on
       CORNER_TAUS); each level starts from the deviations the one before left at its
       times, and computes only the others;
    4. the exact error of the winner; a fixed machine whose sampled error (≈ a lower bound
       of its exact error) does not exceed it is evaluated exactly and kept if better, so no
       interval is worse than the cartesian or polar machine.
    Infeasible everywhere (the XY limit): α = 0, the table still.
    """
    m = len(grid) - 1
    actual = np.empty((m + 1, 2))
    values, times = np.empty(m + 1), np.empty(m + 1)
    nj = JOINT_TERMS
    # the sample times of the three levels, and of what each adds to the one before
    coarse_taus, fine_rest = np.ascontiguousarray(taus[1::2]), np.ascontiguousarray(taus[0::2])
    score_taus, coarse_rest = np.ascontiguousarray(coarse_taus[1::2]), np.ascontiguousarray(coarse_taus[0::2])
    corner_taus = np.linspace(0.0, 1.0, CORNER_TAUS + 2)[1:-1]
    e_corner, g_corner = np.empty(CORNER_TAUS + nj), np.empty(CORNER_TAUS + nj)
    e_corner_trial, g_corner_trial = np.empty(CORNER_TAUS + nj), np.empty(CORNER_TAUS + nj)
    e, g = np.empty(len(taus) + nj), np.empty(len(taus) + nj)
    e_trial, g_trial = np.empty(len(taus) + nj), np.empty(len(taus) + nj)
    e_rest, g_rest = np.empty(len(fine_rest) + nj), np.empty(len(fine_rest) + nj)
    e_score, g_score = np.empty((MAX_CANDIDATES, len(score_taus) + nj)), np.empty((MAX_CANDIDATES, len(score_taus) + nj))
    e_coarse, g_coarse = np.empty(len(coarse_taus) + nj), np.empty(len(coarse_taus) + nj)
    e_coarse_trial, g_coarse_trial = np.empty(len(coarse_taus) + nj), np.empty(len(coarse_taus) + nj)
    e_best, g_best = np.empty(len(coarse_taus) + nj), np.empty(len(coarse_taus) + nj)  # at best_alpha
    g_scan = SCAN_LINEAR + 2 * SCAN_LOG + 2
    scan = np.empty(g_scan)
    h = np.empty(g_scan)
    cand = np.empty(MAX_CANDIDATES)
    score = np.empty(MAX_CANDIDATES)
    # the log-spaced scan points are the same for every interval: ±, sorted, 0 in the middle
    logs = np.empty(2 * SCAN_LOG + 1)
    for l in range(SCAN_LOG):
        w = limit * 10.0 ** (-LOG_DECADES * (1.0 - l / (SCAN_LOG - 1)))
        logs[SCAN_LOG + 1 + l] = w
        logs[SCAN_LOG - 1 - l] = -w
    logs[SCAN_LOG] = 0.0
    logs_c, logs_s = np.cos(0.5 * logs), np.sin(0.5 * logs)  # the model's half angles
    linear, linear_c, linear_s = np.empty(SCAN_LINEAR + 1), np.empty(SCAN_LINEAR + 1), np.empty(SCAN_LINEAR + 1)
    scan_c, scan_s = np.empty(g_scan), np.empty(g_scan)
    for i in range(len(scale)):
        if graphs[i, _G_OK] == LOCAL_LINE:  # the chord is the line: α = 0 cuts it exactly
            out_alpha[i], out_error[i] = 0.0, 0.0
            continue
        px, py, qx, qy = p[i, 0], p[i, 1], q[i, 0], q[i, 1]
        lo, hi = first[i], first[i + 1]
        mx, my, tx, ty, k = mid[i, 0], mid[i, 1], tangent[i, 0], tangent[i, 1], kappa[i]
        dtheta = math.atan2(qy, qx) - math.atan2(py, px)
        dtheta = math.atan2(math.sin(dtheta), math.cos(dtheta))
        polar = min(max(-dtheta, -limit), limit)
        # 1. the scan
        span = min(SCAN_SPAN * scale[i], limit)
        inserted = False  # the linear points with the polar increment, sorted
        l_out = 0
        # half angles of the linear points by one rotation per point (rounding ~1e-16 each)
        c_half, s_half = math.cos(-0.5 * span), math.sin(-0.5 * span)
        c_turn, s_turn = math.cos(span / (SCAN_LINEAR - 1)), math.sin(span / (SCAN_LINEAR - 1))
        for l in range(SCAN_LINEAR):
            a_l = span * (2.0 * l / (SCAN_LINEAR - 1) - 1.0)
            if not inserted and polar <= a_l:
                linear[l_out], linear_c[l_out], linear_s[l_out] = polar, math.cos(0.5 * polar), math.sin(0.5 * polar)
                l_out += 1
                inserted = True
            linear[l_out], linear_c[l_out], linear_s[l_out] = a_l, c_half, s_half
            c_half, s_half = c_half * c_turn - s_half * s_turn, s_half * c_turn + c_half * s_turn
            l_out += 1
        if not inserted:
            linear[l_out], linear_c[l_out], linear_s[l_out] = polar, math.cos(0.5 * polar), math.sin(0.5 * polar)
        # merged with the log points (what sorting the union gives)
        i_a = i_b = 0
        for l in range(g_scan):
            if i_b >= SCAN_LINEAR + 1 or (i_a < 2 * SCAN_LOG + 1 and logs[i_a] <= linear[i_b]):
                scan[l], scan_c[l], scan_s[l] = logs[i_a], logs_c[i_a], logs_s[i_a]
                i_a += 1
            else:
                scan[l], scan_c[l], scan_s[l] = linear[i_b], linear_c[i_b], linear_s[i_b]
                i_b += 1
        for l in range(g_scan):
            h[l] = _model_at(px, py, qx, qy, mx, my, tx, ty, k, scan_c[l], scan_s[l])
        count = 0
        cand[count], cand[count + 1] = 0.0, polar
        count = 2
        for l in range(g_scan - 1):
            if count >= MAX_CANDIDATES:
                break
            a_lo, a_hi, f_lo, f_hi = scan[l], scan[l + 1], h[l], h[l + 1]
            if (f_lo < 0.0) != (f_hi < 0.0):
                # Newton from the secant point, kept inside the sign-change bracket
                x = (a_lo * f_hi - a_hi * f_lo) / (f_hi - f_lo) if f_hi != f_lo else 0.5 * (a_lo + a_hi)
                if not (a_lo < x < a_hi):
                    x = 0.5 * (a_lo + a_hi)
                for _ in range(ROOT_STEPS):
                    fx, slope = _model_slope(px, py, qx, qy, mx, my, tx, ty, k, x)
                    if (fx < 0.0) == (f_lo < 0.0):
                        a_lo, f_lo = x, fx
                    else:
                        a_hi = x
                    x_new = x - fx / slope if slope != 0.0 else math.nan
                    if not (a_lo < x_new < a_hi):
                        x_new = 0.5 * (a_lo + a_hi)
                    moved, x = abs(x_new - x), x_new
                    if moved <= ROOT_DONE * max(abs(a_lo), abs(a_hi), 1e-300) or fx == 0.0:
                        break
                cand[count] = min(max(x, -limit), limit)
                count += 1
            elif 0 < l < g_scan - 2 and abs(h[l]) < abs(h[l - 1]) and abs(h[l]) <= abs(h[l + 1]) \
                    and (h[l - 1] < 0.0) == (h[l] < 0.0) and (h[l + 1] < 0.0) == (h[l] < 0.0):
                cand[count] = scan[l]  # touching without crossing: a local minimum of |model|
                count += 1
        # 2. scores
        for c_i in range(count):
            if _xy_ok(px, py, qx, qy, cand[c_i], max_xy):
                score[c_i] = _interval_deviations(
                    px, py, qx, qy, cand[c_i], lo, hi, coeffs, d1, d2, degree, desired, grid, graphs[i], score_taus,
                    e_score[c_i], g_score[c_i],
                )
            else:
                score[c_i] = math.inf
        score_zero, score_polar = score[0], score[1]
        # 3. polish the best POLISHED candidates
        best_alpha, best_score = 0.0, math.inf
        for _ in range(POLISHED):
            pick = -1
            for c_i in range(count):
                if math.isfinite(score[c_i]) and (pick < 0 or score[c_i] < score[pick]):
                    pick = c_i
            if pick < 0:
                break
            alpha = cand[pick]
            score[pick] = math.inf  # taken
            s_alpha = _interleaved(
                px, py, qx, qy, alpha, lo, hi, coeffs, d1, d2, degree, desired, grid, graphs[i], coarse_rest,
                e_score[pick], g_score[pick], len(score_taus), e_rest, g_rest, e_coarse, g_coarse,
            )
            alpha, s_alpha = _polish(
                alpha, s_alpha, 0.5 * max(abs(alpha), scale[i]), limit, max_xy, px, py, qx, qy, lo, hi,
                coeffs, d1, d2, degree, desired, grid, graphs[i], coarse_taus, e_coarse, g_coarse, e_coarse_trial, g_coarse_trial,
            )
            if s_alpha < best_score:
                best_alpha, best_score = alpha, s_alpha
                for l in range(len(e_best)):
                    e_best[l], g_best[l] = e_coarse[l], g_coarse[l]
            if best_score <= POLISH_FLOOR_MM:
                break  # no other basin can do better than the floor
        fine = False  # e holds the deviations at best_alpha on the fine sample times
        if math.isfinite(best_score):  # the winner once more on the fine sample times
            fine = True
            best_score = _interleaved(
                px, py, qx, qy, best_alpha, lo, hi, coeffs, d1, d2, degree, desired, grid, graphs[i], fine_rest,
                e_best, g_best, len(coarse_taus), e_rest, g_rest, e, g,
            )
            best_alpha, best_score = _polish(
                best_alpha, best_score, FINE_WIDTH * max(abs(best_alpha), scale[i]), limit, max_xy, px, py, qx, qy, lo, hi,
                coeffs, d1, d2, degree, desired, grid, graphs[i], taus, e, g, e_trial, g_trial,
            )
            if graphs[i, _G_TURN] > CORNER_TURN:
                fine = False
                # across a joint the exact error has a kink in α that falls between the
                # fine sample times: once more on CORNER_TAUS of them, in a tenth of the region
                best_alpha, best_score = _polish(
                    best_alpha, -1.0, 0.1 * FINE_WIDTH * max(abs(best_alpha), scale[i]), limit, max_xy, px, py, qx, qy, lo, hi,
                    coeffs, d1, d2, degree, desired, grid, graphs[i], corner_taus, e_corner, g_corner, e_corner_trial, g_corner_trial,
                )
        # 4. exact error of the winner against the fixed machines
        if not math.isfinite(best_score):  # nothing feasible: keep the table still
            out_alpha[i] = 0.0
            out_error[i] = _interval_error(px, py, qx, qy, 0.0, lo, hi, coeffs, d1, d2, degree, desired, piece_speed, grid, graphs[i], steps, False, actual, values, times)
            continue
        error = -1.0
        if fine and len(taus) == m - 1:
            error = _error_from_samples(px, py, qx, qy, best_alpha, lo, hi, coeffs, d1, d2, degree, desired, piece_speed, grid, graphs[i], steps, actual, values, e)
        if error < 0.0:
            error = _interval_error(px, py, qx, qy, best_alpha, lo, hi, coeffs, d1, d2, degree, desired, piece_speed, grid, graphs[i], steps, False, actual, values, times)
        for fixed, s_fixed in ((0.0, score_zero), (polar, score_polar)):
            if fixed != best_alpha and s_fixed <= error * (1.0 + 1e-9) + 1e-15:
                fixed_error = _interval_error(px, py, qx, qy, fixed, lo, hi, coeffs, d1, d2, degree, desired, piece_speed, grid, graphs[i], steps, False, actual, values, times)
                if fixed_error < error:
                    best_alpha, error = fixed, fixed_error
        out_alpha[i], out_error[i] = best_alpha, error


# -- C-acceleration coupling ------------------------------------------------------------

@_bare
def _score(px, py, qx, qy, a, lo, hi, coeffs, d1, d2, degree, desired, grid, graph, taus, max_xy, e, g):
    """The coupling's cost of increment a: max |normal deviation| at ``taus``; inf where the
    gantry's move breaks the XY limit (except a = 0, the table still, always allowed)."""
    if a != 0.0 and not _xy_ok(px, py, qx, qy, a, max_xy):
        return math.inf
    return _interval_deviations(px, py, qx, qy, a, lo, hi, coeffs, d1, d2, degree, desired, grid, graph, taus, e, g)


@njit(cache=True)
def scores(p, q, first, coeffs, d1, d2, degree, desired, grid, graphs, taus, cands, max_xy, out):
    """``_score`` of every candidate cands[j, k] of every interval k into out (G, n)."""
    e, g = np.empty(len(taus) + JOINT_TERMS), np.empty(len(taus) + JOINT_TERMS)
    for k in range(cands.shape[1]):
        for j in range(cands.shape[0]):
            out[j, k] = _score(p[k, 0], p[k, 1], q[k, 0], q[k, 1], cands[j, k], first[k], first[k + 1],
                               coeffs, d1, d2, degree, desired, grid, graphs[k], taus, max_xy, e, g)


@_bare
def _level_costs(px, py, qx, qy, lo, hi, coeffs, d1, d2, degree, desired, grid, graph, taus, levels, turns, uniform, max_xy, e, g, cost):
    """``_score`` of every grid level for one interval into cost[:len(levels)], from the
    levels' rotations computed once for all intervals (``turns``: ``_rotations`` of each)."""
    for j in range(len(levels)):
        a = levels[j]
        c_a, s_a = turns[j, 0], turns[j, 1]
        if a != 0.0 and math.isfinite(max_xy) and not _xy_ok_turned(px, py, qx, qy, c_a, s_a, max_xy):
            cost[j] = math.inf  # as ``_score``
        else:
            cost[j] = _rotated_deviations_inline(px, py, qx, qy, a, c_a, s_a, turns[j, 2], turns[j, 3], turns[j, 4], turns[j, 5], uniform[j],
                                          lo, hi, coeffs, d1, d2, degree, desired, grid, graph, taus, e, g)


@njit(cache=True)
def couple(p, q, first, coeffs, d1, d2, degree, desired, grid, graphs, taus, levels, preferred, max_xy, reach, out):
    """Increments with |α_{k+1} − α_k| ≤ reach from rest to rest minimising Σ ``_score``, by
    dynamic programming (Viterbi) into out (n,); returns False if no sequence is feasible.
    Each interval k's candidates are the increasing ``levels`` (L,), the same for every
    interval, then ``preferred[k]``. The levels reachable from a level form a window that
    slides as the level rises, so the best predecessor among them is a sliding minimum
    (a deque of increasing totals: O(L) per interval, not O(L²)), with the first of equal
    totals kept, as a scan in index order picks it. Memory: back pointers, n × (L + 1) int16."""
    n_level, n = len(levels), len(preferred)
    n_cand = n_level + 1
    total, new_total, cost = np.empty(n_cand), np.empty(n_cand), np.empty(n_cand)
    back = np.empty((n, n_cand), dtype=np.int16)
    window = np.empty(n_level, dtype=np.int64)  # the deque
    e, g = np.empty(len(taus) + JOINT_TERMS), np.empty(len(taus) + JOINT_TERMS)
    turns, uniform = np.empty((n_level, 6)), np.empty(n_level, dtype=np.bool_)  # every level's rotations, once
    for j in range(n_level):
        c_a, s_a, c_first, s_first, c_step, s_step, uniform[j] = _rotations(levels[j], taus)
        turns[j, 0], turns[j, 1], turns[j, 2], turns[j, 3], turns[j, 4], turns[j, 5] = c_a, s_a, c_first, s_first, c_step, s_step
    for k in range(n):
        _level_costs(p[k, 0], p[k, 1], q[k, 0], q[k, 1], first[k], first[k + 1], coeffs, d1, d2, degree, desired, grid, graphs[k],
                     taus, levels, turns, uniform, max_xy, e, g, cost)
        cost[n_level] = _score(p[k, 0], p[k, 1], q[k, 0], q[k, 1], preferred[k], first[k], first[k + 1],
                               coeffs, d1, d2, degree, desired, grid, graphs[k], taus, max_xy, e, g)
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
