"""Signed normal deviations of the actual path from the desired one at given path times,
and their exact derivatives in the table increment α (the redundancy search's model).
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import _norm, bare, inline, kernel
from .closed_forms import _analytic, _beyond_end, _closed_row
from .graphs import _graph_deviation, _graphs_deviation
from .layout import _B1, _BX, _BY, _G_OK, _P1, LOCAL_GRAPH, LOCAL_GRAPHS, LOCAL_NONE, LOCAL_PAIR
from .projections import PROJECTION_STEPS, _nearest, _newton, _path_foot
from .series import _piece

#: The deviations' foot-point iteration stops after a step below this (converging
#: quadratically, the next would be below rounding).
DEVIATION_DONE = 1e-8


@bare
def _deviation(x, y, lo, hi, pieces):
    """Signed normal deviation of (x, y) from the nearest of pieces lo … hi − 1 (its foot
    point by Newton from the nearest sample) and that piece's unit normal there (at an end
    of a piece: the signed distance and its direction, ``_beyond_end``); points
    equidistant from several pieces (a joint) take the mean deviation and normal."""
    coeffs, d1, d2, degree, desired, piece_speed, grid, closed = pieces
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


#: Joint vertices measured per interval by the search's deviations (beyond the sample times).
JOINT_TERMS = 2


@bare
def _interval_deviations(interval, a, pieces, graph, taus, signed, gradient):
    """Signed deviations of A(τ) at ``taus`` and their α-derivatives (one interval, the
    tuple (px, py, qx, qy, lo, hi): its end points in the table's frame and its pieces
    lo … hi − 1) into signed, gradient (len(taus) + JOINT_TERMS,): after the taus' come the
    distances of the interval's joints from the path (0 where it has none); returns
    max |signed|. On the interval's row ``graph`` where it is valid and the point within
    its reach, else by projection on the pieces from the nearest sample."""
    return _rotated_deviations(interval, a, _rotations(a, taus), pieces, graph, taus, signed, gradient)


@bare
def _rotations(a, taus):
    """The rotations ``_rotated_deviations`` needs (a tuple): cos and sin of a, of a·τ₀ and, where the
    taus are equally spaced (``uniform``, a ≠ 0: R(−ατ) by one rotation per step, rounding
    ~1e-16 per step), of a·(τ₁ − τ₀) → (c_a, s_a, c_first, s_first, c_step, s_step, uniform)."""
    n_tau = len(taus)
    step = taus[1] - taus[0] if n_tau > 1 else 0.0
    uniform = a != 0.0 and n_tau > 2 and abs(taus[n_tau - 1] - taus[0] - (n_tau - 1) * step) <= 1e-14
    c_first, s_first = (math.cos(a * taus[0]), math.sin(a * taus[0])) if a != 0.0 else (1.0, 0.0)
    c_step, s_step = (math.cos(a * step), math.sin(a * step)) if uniform else (1.0, 0.0)
    return math.cos(a), math.sin(a), c_first, s_first, c_step, s_step, uniform


@bare
def _rotated_deviations(interval, a, rotations, pieces, graph, taus, signed, gradient):
    """``_interval_deviations`` given its rotations (``_rotations(a, taus)``: the coupling
    computes them once per grid level, for every interval)."""
    px, py, qx, qy, lo, hi = interval
    c_a, s_a, c_first, s_first, c_step, s_step, uniform = rotations
    desired = pieces[4]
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
            found, e, nx, ny = _graph_deviation(graph, _B1, px, py, x, y)
        elif kind == LOCAL_GRAPHS:
            found, e, nx, ny = _graphs_deviation(graph, px, py, x, y)
        if not found:
            e, nx, ny = _deviation(x, y, lo, hi, pieces)
        gx, gy = c * jx + s * jy, -s * jx + c * jy
        signed[l] = e
        gradient[l] = tau * (1.0 - tau) * (gx * nx + gy * ny)
        worst = max(worst, abs(e))
    signed[n_tau:] = 0.0
    gradient[n_tau:] = 0.0
    if kind == LOCAL_PAIR or ((kind == LOCAL_NONE or kind == LOCAL_GRAPHS) and hi - lo > 1):
        worst = max(worst, _joint_terms(interval, dx, dy, a, desired, graph, signed, gradient, n_tau))
    return worst


@bare
def _joint_terms(interval, dx, dy, a, desired, graph, signed, gradient, n_tau):
    """Each joint vertex's distance to the path and its α-derivative (the foot is
    stationary) into signed, gradient from n_tau on: where the desired path has a corner,
    the samples of the other direction miss the vertex. Returns the largest."""
    px, py, qx, qy, lo, hi = interval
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
_interval_deviations_inline = inline(_interval_deviations.py_func)
#: ``_rotated_deviations`` inlined into the coupling's loop over the grid levels (a call
#: per level costs ~30 of its ~60 ns).
_rotated_deviations_inline = inline(_rotated_deviations.py_func)


@kernel
def deviations(p, q, alpha, first, pieces, graphs, taus, signed, gradient):
    """Signed normal deviation of A(τ) from the desired path at ``taus`` and its exact
    α-derivative, into ``signed`` and ``gradient`` (n, len(taus)); see
    ``ChordEvaluator.deviations``."""
    e, g = np.empty(len(taus) + JOINT_TERMS), np.empty(len(taus) + JOINT_TERMS)
    for i in range(len(alpha)):
        _interval_deviations(
            (p[i, 0], p[i, 1], q[i, 0], q[i, 1], first[i], first[i + 1]), alpha[i], pieces, graphs[i], taus, e, g,
        )
        signed[i, :], gradient[i, :] = e[: len(taus)], g[: len(taus)]
