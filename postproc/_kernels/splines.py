"""B-spline points by de Boor's algorithm and the arc-length inversion of one B-spline or
helix projection (``postproc.geometry``'s splines and helices, compiled).
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import _norm, bare, kernel

#: ``_span``'s knot offset for a spline's own knot array (int64, not a Python int: see
#: ``hausdorff._FORWARD``).
_FROM_START = np.int64(0)


@bare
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


@bare
def _first_above(values, x, right):
    """np.searchsorted(values, x, side="right" if right else "left") for increasing values,
    by bisection (numba's own compiles a generic sort comparator, ~2 s on a cold cache)."""
    a, b = 0, len(values)
    while a < b:
        mid = (a + b) // 2
        if values[mid] < x or (right and values[mid] == x):
            a = mid + 1
        else:
            b = mid
    return a


@bare
def _top_degree(degree):
    """The highest of the degrees (a loop: ndarray.max compiles numba's generic reduction)."""
    top = 0
    for i in range(len(degree)):
        top = max(top, degree[i])
    return top


@kernel
def spline_points(knots, coefs, knot_start, coef_start, count, degree, segment, u, out):
    """Points of B-spline segments by de Boor's algorithm: piece i of ``segment`` (P,) at
    the parameters u[i] (P, K) into out (P, K, 2). Segment s has count[s] homogeneous
    coefficients coefs[coef_start[s]:] (x·w, y·w, w; w = 1 for a polynomial spline) and its
    knots from knots[knot_start[s]:], degree[s]; it is evaluated on
    [t[degree], t[count]] (u clipped there), at the right end from its last span."""
    work = np.empty((_top_degree(degree) + 1, 3))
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


@bare
def _spline_speed(knots, coefs, n, p, x, work):
    """|C'(x)| of a B-spline (n homogeneous coefficients x·w, y·w, w; degree p; clipped to
    [t[p], t[n]], the right end on its last span): de Boor to level p − 1, whose last two
    points Q give A' = p (Q₁ − Q₀) / (t[j+1] − t[j]), then C' = (A'_xy − C·A'_w) / A_w.
    work: (p + 1, 3)."""
    x = min(max(x, knots[p]), knots[n])
    j = _span(knots, _FROM_START, p, n, x)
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


@bare
def _helix_speed(helix, t):
    """|C'(t)| of a helix projection (``postproc.geometry.HelixProjection``): ``helix`` is
    (drift x, drift y, first x, first y, second x, second y, start radius, end radius,
    start angle, sweep)."""
    dx, dy, fx, fy, gx, gy, r0, r1, a0, w = helix
    dr = r1 - r0
    rw = (r0 + dr * t) * w
    c, s = math.cos(a0 + w * t), math.sin(a0 + w * t)
    return _norm(dx + c * (dr * fx + rw * gx) + s * (dr * gx - rw * fx),
                 dy + c * (dr * fy + rw * gy) + s * (dr * gy - rw * fy))


@bare
def _speed(spline, helix, x, work):
    """|C'(x)| of the B-spline ``spline`` (knots, coefs, degree), or of the helix projection
    ``helix`` where the spline has no coefficients."""
    knots, coefs, degree = spline
    if len(coefs):
        return _spline_speed(knots, coefs, len(coefs), degree, x, work)
    return _helix_speed(helix, x)


@bare
def _parameter(spline, helix, table, rule, tolerance, max_steps, si, work):
    """u(si) of one curve (``_speed``) at the arc length si: ``ArcLengthCurve._invert``
    compiled (the same steps). A breakpoint of the arc-length ``table`` (u_breaks,
    s_breaks, du/ds there) within ``tolerance`` of si gives its u; else safeguarded Newton
    on S(u) − si from the cubic Hermite interpolant of u(s) in si's piece, S by the
    Gauss–Legendre ``rule`` (nodes, weights) from the piece's start, until
    |S(u) − si| ≤ tolerance or the bracket is at rounding (at most ``max_steps``).
    ``work``: (degree + 1, 3) for the spline."""
    u_breaks, s_breaks, du_ds = table
    nodes, weights = rule
    last = len(u_breaks) - 1
    at = min(max(_first_above(s_breaks, si, False), 1), last)
    if si - s_breaks[at - 1] < s_breaks[at] - si:
        at -= 1
    if abs(s_breaks[at] - si) <= tolerance:
        return u_breaks[at]
    piece = min(max(_first_above(s_breaks, si, True) - 1, 0), last - 1)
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
            total += _speed(spline, helix, mid + half * nodes[k], work) * weights[k]
        residual = s_breaks[piece] + half * total - si
        if abs(residual) <= tolerance or hi_u - lo_u <= 4e-16 * max(1.0, abs(u)):
            break
        if residual < 0.0:
            lo_u = u
        elif residual > 0.0:
            hi_u = u
        newton = u - residual / _speed(spline, helix, u, work)
        u = newton if math.isfinite(newton) and lo_u < newton < hi_u else 0.5 * (lo_u + hi_u)
    return u


#: ``_parameter``'s helix where the curve is a spline.
_NO_HELIX = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0)


@kernel
def helix_parameters(helix, table, rule, tolerance, max_steps, s, out):
    """u(s) of one helix projection ``helix`` (``_helix_speed``'s ten numbers) at arc lengths
    s (n,) into out (n,): ``_parameter`` of each."""
    spline, work = (np.empty(0), np.empty((0, 3)), 0), np.empty((1, 3))
    for i in range(len(s)):
        out[i] = _parameter(spline, helix, table, rule, tolerance, max_steps, s[i], work)


@kernel
def segment_parameters(splines, tables, rule, tolerance, max_steps, segment, s, out):
    """u(s) of B-spline segments of a contour: arc length s[i] (local to its segment) of
    segment[i] into out[i], ``_parameter`` of each (``Spline._invert`` calls it on one
    spline alone: the same numbers). ``splines``: the contour's spline table
    (knots, coefs, knot_start, coef_start, count, degree: ``Contour.spline_table``);
    ``tables``: the segments' arc-length tables end to end (u_breaks, s_breaks, du/ds,
    start, size: ``Contour.spline_arc_tables``)."""
    knots, coefs, knot_start, coef_start, count, degree = splines
    u_all, s_all, slope_all, start, size = tables
    work = np.empty((_top_degree(degree) + 1, 3))
    for i in range(len(s)):
        sg = segment[i]
        t0, c0, n, p = knot_start[sg], coef_start[sg], count[sg], degree[sg]
        a, m = start[sg], size[sg]
        spline = (knots[t0:t0 + n + p + 1], coefs[c0:c0 + n], p)
        table = (u_all[a:a + m], s_all[a:a + m], slope_all[a:a + m])
        out[i] = _parameter(spline, _NO_HELIX, table, rule, tolerance, max_steps, s[i], work)
