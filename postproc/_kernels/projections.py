"""Projections of a point on the actual path of an interval or on a desired piece:
safeguarded Newton from the nearest sample, golden section where Newton cannot converge.

The actual path of an interval is A(τ) = R(−ατ)(p + τ d), d = R(α) q − p. Each sample of
one curve is projected on the other by safeguarded Newton from the nearest sample of that
curve, keeping the best distance over all iterates (each a real point of the curve: an
upper bound converging to the distance); where Newton cannot converge (a cusp, a vanishing
derivative) golden section on the distance finishes.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import _norm, bare
from .series import _piece, _piece_point

#: Newton iterations of one projection, and the step (curve fraction) that counts as converged.
PROJECTION_STEPS = 6
PROJECTION_CONVERGED = 1e-10
#: Stop iterating once a step is below this: Newton converging quadratically, the next
#: step would be below rounding, and the distance, stationary in t, is exact to rounding
#: (a tolerance at 1e-13, below the steps' own rounding, would never be met).
PROJECTION_DONE = 1e-11
#: Largest Newton step (curve fraction), and the speed ratio that marks a stationary point.
MAX_NEWTON_STEP = 0.125
STATIONARY_SPEED = 1e-3
#: Golden-section steps of the fallback when Newton does not converge.
GOLDEN_STEPS = 48
_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


@bare
def _path(path, t):
    """A(t) and its first two t-derivatives."""
    px, py, dx, dy, alpha = path
    wx, wy = px + t * dx, py + t * dy
    if alpha == 0.0:  # the straight chord
        return wx, wy, dx, dy, 0.0, 0.0
    c, s = math.cos(alpha * t), math.sin(alpha * t)
    ux, uy = dx + alpha * wy, dy - alpha * wx  # d − α J w
    vx, vy = 2.0 * alpha * dy - alpha * alpha * wx, -2.0 * alpha * dx - alpha * alpha * wy  # −2αJd − α²w
    return (c * wx + s * wy, -s * wx + c * wy, c * ux + s * uy, -s * ux + c * uy, c * vx + s * vy, -s * vx + c * vy)


@bare
def _path_point(path, t):
    px, py, dx, dy, alpha = path
    wx, wy = px + t * dx, py + t * dy
    if alpha == 0.0:
        return wx, wy
    c, s = math.cos(alpha * t), math.sin(alpha * t)
    return c * wx + s * wy, -s * wx + c * wy


@bare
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


#: What ``_distance`` projects on (``kind``): the path or a desired piece (int64, not Python
#: ints: see ``hausdorff._FORWARD``); ``_NO_PIECE`` is the piece index passed with ``_PATH``.
_PATH, _PIECE, _NO_PIECE = np.int64(0), np.int64(1), np.int64(0)
#: The actual path of an interval, as the kernels take it: (p_x, p_y, d_x, d_y, α) of
#: A(τ) = R(−ατ)(p + τ d); ``_NO_PATH`` is the one passed with ``_PIECE``.
_NO_PATH = (0.0, 0.0, 0.0, 0.0, 0.0)


@bare
def _curve(kind, t, path, pieces, j):
    """The path A(t) (``_PATH``) or desired piece j at σ = t (``_PIECE``), with its first two
    derivatives."""
    coeffs, d1, d2, degree = pieces.coeffs, pieces.d1, pieces.d2, pieces.degree
    if kind == _PATH:
        return _path(path, t)
    return _piece(coeffs, d1, d2, degree, j, t)


@bare
def _curve_gap(kind, t, x, y, path, pieces, j):
    """|curve(t) − (x, y)|."""
    coeffs, degree = pieces.coeffs, pieces.degree
    if kind == _PATH:
        cx, cy = _path_point(path, t)
    else:
        cx, cy = _piece_point(coeffs, degree, j, t)
    return _norm(cx - x, cy - y)


@bare
def _distance(x, y, t, typical, kind, path, pieces, j):
    """Distance from (x, y) to the path or piece ``kind`` by safeguarded Newton from t; where
    it does not converge (still moving, or parked where the derivative nearly vanishes:
    speed below STATIONARY_SPEED × ``typical``) golden section on the distance around the
    last iterate finishes. Every iterate is a point of the curve and the best is kept."""
    best, step, speed = math.inf, 0.0, typical
    for _ in range(PROJECTION_STEPS):
        cx, cy, c1x, c1y, c2x, c2y = _curve(kind, t, path, pieces, j)
        best = min(best, _norm(cx - x, cy - y))
        speed = _norm(c1x, c1y)
        t_new = _newton(t, cx - x, cy - y, c1x, c1y, c2x, c2y)
        step, t = t_new - t, t_new
        if abs(step) <= PROJECTION_DONE:
            break
    best = min(best, _curve_gap(kind, t, x, y, path, pieces, j))
    if abs(step) <= PROJECTION_CONVERGED and speed >= STATIONARY_SPEED * typical:
        return best
    lo, hi = max(t - MAX_NEWTON_STEP, 0.0), min(t + MAX_NEWTON_STEP, 1.0)
    best = min(best, _curve_gap(kind, lo, x, y, path, pieces, j))
    best = min(best, _curve_gap(kind, hi, x, y, path, pieces, j))
    x1, x2 = hi - _GOLDEN * (hi - lo), lo + _GOLDEN * (hi - lo)
    f1 = _curve_gap(kind, x1, x, y, path, pieces, j)
    f2 = _curve_gap(kind, x2, x, y, path, pieces, j)
    best = min(best, f1, f2)
    for _ in range(GOLDEN_STEPS):
        if f1 < f2:
            hi, x2, f2 = x2, x1, f1
            x1 = hi - _GOLDEN * (hi - lo)
            f1 = _curve_gap(kind, x1, x, y, path, pieces, j)
            best = min(best, f1)
        else:
            lo, x1, f1 = x1, x2, f2
            x2 = lo + _GOLDEN * (hi - lo)
            f2 = _curve_gap(kind, x2, x, y, path, pieces, j)
            best = min(best, f2)
    return best


@bare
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


@bare
def _path_distance(x, y, actual, grid, typical, path, pieces):
    """Distance from (x, y) to the path cut sampled as ``actual`` at ``grid``: ``_distance``
    from the nearest sample's start (``_nearest``); where that start is an end of the path,
    Newton stayed there and the sampled distances have an interior local minimum, also from
    that sample, the nearer of the two. A path cut that bends back (a large table increment)
    can have its end as the nearest sample and its foot point inside: from the end alone
    the distance would be overstated."""
    t = _nearest(x, y, actual, grid)
    best = _distance(x, y, t, typical, _PATH, path, pieces, _NO_PIECE)
    m = actual.shape[0] - 1
    end = 0 if t == 0.0 else m
    if (t == 0.0 or t == 1.0) and best >= _norm(x - actual[end, 0], y - actual[end, 1]):  # stayed there
        arg, low = -1, math.inf
        before = (actual[0, 0] - x) ** 2 + (actual[0, 1] - y) ** 2
        here = (actual[1, 0] - x) ** 2 + (actual[1, 1] - y) ** 2
        for l in range(1, m):
            after = (actual[l + 1, 0] - x) ** 2 + (actual[l + 1, 1] - y) ** 2
            if here <= before and here <= after and here < low:
                arg, low = l, here
            before, here = here, after
        if arg > 0:
            best = min(best, _distance(x, y, grid[arg], typical, _PATH, path, pieces, _NO_PIECE))
    return best


@bare
def _path_foot(x, y, px, py, qx, qy, dx, dy, alpha):
    """Nearest point of the path A on [0, 1] to (x, y) by safeguarded Newton from the foot
    on the chord p q → (distance, τ, A(τ)); the path stays near its chord, so that start
    is global."""
    path = (px, py, dx, dy, alpha)
    cx, cy = qx - px, qy - py
    length2 = cx * cx + cy * cy
    t = ((x - px) * cx + (y - py) * cy) / length2 if length2 > 0.0 else 0.0
    t = min(max(t, 0.0), 1.0)
    for _ in range(PROJECTION_STEPS):
        cx, cy, c1x, c1y, c2x, c2y = _path(path, t)
        t_new = _newton(t, cx - x, cy - y, c1x, c1y, c2x, c2y)
        moved, t = abs(t_new - t), t_new
        if moved <= PROJECTION_DONE:
            break
    fx, fy = _path_point(path, t)
    return _norm(x - fx, y - fy), t, fx, fy
