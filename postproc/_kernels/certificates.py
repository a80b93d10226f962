"""Proofs that the Hausdorff distance of an interval is its actual→desired directed
distance: every point of the path cut has one nearest point on the desired piece, varying
continuously (from bounds, not sampled).
"""

from __future__ import annotations

import math

from ._jit import _norm, bare
from .layout import (
    _AX,
    _AY,
    _B2,
    _BX,
    _BY,
    _G0,
    _G_C,
    _G_DEG,
    _G_GMAX,
    _G_KAPPA,
    _G_OK,
    _G_TURN,
    _G_UX,
    _G_UY,
    _J_X,
    _J_Y,
    _K,
    _KINK,
    _LEN,
    _OX,
    _OY,
    _P1,
    _RHO,
    _SENSE,
    _UX,
    _UY,
    GRAPH_DEGREE,
    LOCAL_ARC,
    LOCAL_GRAPH,
    LOCAL_GRAPHS,
    LOCAL_LINE,
    LOCAL_PAIR,
    PIECE_WIDTH,
)


@bare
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


UNIQUE_GRAPH = 0.5
UNIQUE_ARC = 0.5


@bare
def chord_offset_bound(px, py, qx, qy, a):
    """B ≥ max over τ of |A(τ) − L(τ)|, the path cut's distance from the chord's point at
    the same time (``_unique_foot`` derives it)."""
    a = abs(a)
    size = _norm(px, py) + _norm(qx, qy)
    return min(0.25 * a * size, a * _norm(qx - px, qy - py) / 4.0 + a * a * size * (2.0 / 27.0) + a * a * a * size * (9.0 / 512.0))


@bare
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


@bare
def _joint_point(row):
    """The joint of a LOCAL_PAIR or LOCAL_GRAPHS row (table coordinates)."""
    if row[_G_OK] == LOCAL_PAIR:
        return row[_P1 + _BX], row[_P1 + _BY]
    return row[_J_X], row[_J_Y]


@bare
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


#: Margin (rad) kept from the bounds of ``_corner_pieces``: its angles are computed
#: in floating point.
CORNER_MARGIN = 1e-9
#: Sub-intervals of τ on which ``_corner_pieces`` bounds the path's heading.
CORNER_HEADING_STEPS = 4


@bare
def _tangent_span(row, o, rx, ry):
    """The angles (rad, from the direction (rx, ry)) between which the tangent of a pair's
    piece at column o lies: a line's own; an arc's within half its sweep of its chord's
    (a minor arc); NaN where the chord is more than π/2 off (rx, ry)."""
    ux, uy = row[o + _UX], row[o + _UY]
    chord = math.atan2(rx * uy - ry * ux, rx * ux + ry * uy)
    half = 0.0
    if row[o + _K] == LOCAL_ARC:
        half = math.asin(min(0.5 * row[o + _LEN] / row[o + _RHO], 1.0))
    if not abs(chord) + half < 0.5 * math.pi:
        return math.nan, math.nan
    return chord - half, chord + half


@bare
def _heading_range(px, py, qx, qy, dx, dy, a):
    """Bounds (lo, hi) on the heading of the path cut A(τ) = R(−aτ)(p + τd), as angles from
    the chord's direction (rx, ry) → (lo, hi, rx, ry); lo NaN where p = q or a heading may
    be π/2 or more off the chord. A'(τ) = R(−aτ) v(τ), v(τ) = d − aJ(p + τd), linear in τ;
    on each of CORNER_HEADING_STEPS steps of τ its angle lies between its ends' (both within
    π/2 of the chord: the segment between them misses the origin), and h(τ) = ∠v(τ) − aτ."""
    cx, cy = qx - px, qy - py
    c = _norm(cx, cy)
    if not c > 0.0:
        return math.nan, math.nan, 0.0, 0.0
    rx, ry = cx / c, cy / c
    lo, hi = math.inf, -math.inf
    previous = 0.0
    for step in range(CORNER_HEADING_STEPS + 1):
        t = step / CORNER_HEADING_STEPS
        wx, wy = px + t * dx, py + t * dy
        hx, hy = dx + a * wy, dy - a * wx  # v(t) = d − a J w(t)
        angle = math.atan2(rx * hy - ry * hx, rx * hx + ry * hy)
        if not abs(angle) < 0.5 * math.pi:
            return math.nan, math.nan, rx, ry
        if step > 0:
            t0 = (step - 1) / CORNER_HEADING_STEPS
            lo = min(lo, min(previous, angle) - max(a * t0, a * t))
            hi = max(hi, max(previous, angle) - min(a * t0, a * t))
        previous = angle
    return lo, hi, rx, ry


@bare
def _clear_of(lo_t, hi_t, lo, hi):
    """The tangents [lo_t, hi_t] lie strictly on one side of the headings [lo, hi]."""
    return hi_t < lo - CORNER_MARGIN or lo_t > hi + CORNER_MARGIN


@bare
def _corner_pieces(row, px, py, qx, qy, dx, dy, a):
    """Which pieces of a LOCAL_PAIR row p → J → q have their farthest point from the path
    cut A(τ) = R(−aτ)(p + τd) at the joint J: bit 1 the first piece, bit 2 the second; 0
    for neither (``_end_pieces_at_vertices`` of the row's two piece blocks)."""
    pieces = row[_P1:_P1 + 2 * PIECE_WIDTH].reshape(2, PIECE_WIDTH)
    return _end_pieces_at_vertices(pieces, 0, 2, px, py, qx, qy, dx, dy, a)


@bare
def _end_pieces_at_vertices(closed, first, last, px, py, qx, qy, dx, dy, a):
    """Of an interval over the pieces first … last − 1 (at least two, each a line or an arc,
    ``closed`` their closed forms): bit 1 where the first piece's farthest point from the
    path cut is its end (the first vertex), bit 2 where the last piece's is its start; 0
    where neither is proved (also where a piece is neither, kind 0). A piece qualifies where its tangents lie strictly on one side
    of every heading of the path (either side, each piece its own), and all the pieces'
    tangents and the headings lie within π/2 of one another.

    The first piece: take a direction μ strictly between its tangents and the headings,
    s = ±1 the sense from the tangents to μ. Along the piece the coordinate on μ's
    s-normal through p does not rise, along the path it rises strictly, so for a point D
    of the piece and a path point P ≠ p, P lies strictly on that side of D. Where P is D's
    nearest path point, D − P is then the path's normal n = −sJh (h the unit heading at
    P), and φ(D) = dist(D, A) grows as D moves towards the piece's end at the rate
    t·n = s·sin(h − t) > 0 (t the piece's tangent). At P = p the rate is the piece's chord
    from p along t, positive for a minor arc; q is never nearest: q − D is a sum of chords
    of the pieces, each within π/2 of the heading at q, which therefore points away from
    D. So φ rises along the first piece to its end. The last piece is the first of the
    reversed interval (headings and tangents turned by π, the same relations): φ falls
    along it from its start. Where a piece qualifies, its samples are replaced by its
    vertex's one projection.
    """
    lo, hi, rx, ry = _heading_range(px, py, qx, qy, dx, dy, a)
    if not math.isfinite(lo):
        return 0
    span_lo, span_hi = lo, hi
    lo_first = hi_first = lo_last = hi_last = 0.0
    for j in range(first, last):
        if closed[j, _K] == 0.0:  # not a line or an arc
            return 0
        lo_j, hi_j = _tangent_span(closed[j], 0, rx, ry)
        if not math.isfinite(lo_j):
            return 0
        span_lo, span_hi = min(span_lo, lo_j), max(span_hi, hi_j)
        if j == first:
            lo_first, hi_first = lo_j, hi_j
        if j == last - 1:
            lo_last, hi_last = lo_j, hi_j
    if not span_hi - span_lo < 0.5 * math.pi:
        return 0
    return (1 if _clear_of(lo_first, hi_first, lo, hi) else 0) + (2 if _clear_of(lo_last, hi_last, lo, hi) else 0)
