"""An interval's desired piece as a series graph over its chord (``layout``): building the
graph rows, and the foot point and signed deviation of a point on one graph or on the
nearer of two (an interval across a smooth joint or a spline knot).
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import _norm, bare, inline, kernel
from .closed_forms import _beyond_end
from .layout import (
    _B1,
    _B2,
    _G0,
    _G_C,
    _G_DEG,
    _G_GMAX,
    _G_KAPPA,
    _G_OK,
    _G_UX,
    _G_UY,
    _J_X,
    _J_Y,
    CORNER_TURN,
    GRAPH_DEGREE,
    GRAPHS_WIDTH,
    LOCAL_GRAPH,
    LOCAL_GRAPHS,
)
from .projections import PROJECTION_STEPS
from .series import _clenshaw, _piece_point, _series, _series3


@bare
def _graph_point(graph, px, py, u):
    """The graph's point at x = u·c, table coordinates."""
    c, ux, uy = graph[_G_C], graph[_G_UX], graph[_G_UY]
    g = _series(graph, _G0, int(graph[_G_DEG]), 2.0 * u - 1.0)
    x = u * c
    return px + x * ux - g * uy, py + x * uy + g * ux


#: Certificates that the path cut has one nearest point on the desired piece everywhere
#: (then the Hausdorff distance is the actual→desired directed one, see ``_interval_error``):
#: the fraction of 1 / sup|G''| a series graph's points may be away, and of the distance
#: from an arc's centre to its chord.
#: A point this close to the graph, in units of its radius of curvature, has one foot point.
GRAPH_REACH = 0.25
#: A graph node's Newton inversion x(σ) = x_k stops after a step below this (σ units): the
#: next step would be ~ (x''/x')·NODE_STEP² ≈ 1e-18, while rounding keeps the steps near
#: 1e-14 (|p|·2⁻⁵³ / c), so a tolerance at 1e-15 would run every one of the 12 iterations.
NODE_STEP = 1e-9
#: The graph's foot-point iteration stops after a step below this (× c; ``_graph_foot``).
FOOT_STEP = 1e-4


@bare
def _build_graph(chord, j, series, fit, values, row, o):
    """Piece j as a series graph over the chord (px, py, qx, qy) from (px, py) to (qx, qy),
    into the block of ``row`` from column o (the LOCAL_GRAPH layout, kind slot untouched)
    → whether it is one (the piece is a graph over that chord and its series converges).
    ``series``: the pieces' (coeffs, d1, degree); ``fit``: the graph nodes and the matrix
    from values at them to the series (nodes, from_values); values: a work array."""
    px, py, qx, qy = chord
    coeffs, d1, degree = series
    nodes, from_values = fit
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


@kernel
def build_graphs(p, q, first, coeffs, d1, d2, degree, nodes, from_values, out):
    """The graph row (see above) of every interval into out (n, GRAPH_WIDTH or
    GRAPHS_WIDTH): LOCAL_GRAPH where the interval has one piece and it is a graph over the
    chord; with the wide table, LOCAL_GRAPHS where it has two across a smooth joint and
    each is a graph over its own chord; LOCAL_NONE (0) otherwise."""
    values = np.empty(len(nodes))
    series, fit = (coeffs, d1, degree), (nodes, from_values)
    wide = out.shape[1] >= GRAPHS_WIDTH
    for i in range(len(first) - 1):
        row = out[i]
        row[:] = 0.0
        lo, count = first[i], first[i + 1] - first[i]
        px, py, qx, qy = p[i, 0], p[i, 1], q[i, 0], q[i, 1]
        if count == 1:
            if _build_graph((px, py, qx, qy), lo, series, fit, values, row, _B1):
                row[_G_OK] = LOCAL_GRAPH
        elif count == 2 and wide:
            t1x, t1y = _clenshaw(d1, lo, degree[lo], 1.0)  # the tangents at the joint
            t2x, t2y = _clenshaw(d1, lo + 1, degree[lo + 1], -1.0)
            turn = abs(math.atan2(t1x * t2y - t1y * t2x, t1x * t2x + t1y * t2y))
            if not turn <= CORNER_TURN:
                continue
            jx, jy = _piece_point(coeffs, degree, lo, 1.0)
            kx, ky = _piece_point(coeffs, degree, lo + 1, 0.0)
            if _build_graph((px, py, jx, jy), lo, series, fit, values, row, _B1) and \
                    _build_graph((kx, ky, qx, qy), lo + 1, series, fit, values, row, _B2):
                row[_G_OK], row[_J_X], row[_J_Y] = LOCAL_GRAPHS, kx, ky
            else:
                row[:] = 0.0


@bare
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


@inline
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


@bare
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
        found, e, nx, ny = _graph_deviation(row, _B1, px, py, x, y)
    else:
        found, e, nx, ny = _graph_deviation(row, _B1, px, py, x, y)
        if not found or abs(e) <= behind:
            return found, e, nx, ny
        found2, e2, nx2, ny2 = _graph_deviation(row, _B2, jx, jy, x, y)
    if not (found and found2):
        return False, e, nx, ny
    if abs(e2) < abs(e):
        return True, e2, nx2, ny2
    return True, e, nx, ny
