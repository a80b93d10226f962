"""The exact cartesian chord error of an interval over lines and arcs, in closed form.

On a cartesian machine the path cut in an interval is its chord AB (A, B the samples), and
the desired piece D runs from A to B over one or more lines and arcs. The chord error, the
Hausdorff distance between D and AB, is

    e = sup over D of dist(D(s), AB)      (the distance to the *segment* AB)

because the other directed distance is never larger: the projection of D(s) on AB's line,
t(s) = (D(s) − A)·u (u the unit direction of B − A, c = |B − A|), is continuous with
t = 0 at A and t = c at B, so every point X of AB is the projection of some D(s)
(intermediate values). That D(s) has X as its nearest point on the segment too (X lies on
it), so dist(X, D) ≤ |X − D(s)| = dist(D(s), AB) ≤ e. Hence sup_X dist(X, D) ≤ e.

The sup is taken piece by piece. The distance to a convex set (the segment) is a convex
function of the point, so along a line piece it is convex and its maximum is at an end.
On an arc piece (centre C, radius ρ, any sweep) write f = dist(P, AB)² = h² + g², h the
signed distance of P from AB's line and g = max(0, −t, t − c) the overshoot of its
projection: f is C¹ (g² is), so its maximum over the arc is at an end of the piece or at
a stationary point of one of its three smooth branches: where the projection falls inside
(f = h²), the points of the circle farthest from and nearest to the line (direction ±N,
N ⊥ u) or h = 0 (a minimum); before A (f = |P − A|²), the points of the circle on the line
through C and A (farthest: direction (C − A)/|C − A|, and nearest); after B, the same with
B. The candidates are therefore the piece's ends and the circle points in the directions
±N, ±(C − A), ±(C − B) that lie on the piece; f is evaluated at each as the true distance
to the segment (a candidate outside its branch is still a point of the piece, so it never
raises the maximum beyond the sup), and the largest is the sup: exact to rounding, no
sampling, no iteration.
"""

from __future__ import annotations

import math

from ._jit import _norm, bare, kernel

#: Segment kinds of the contour's table (``postproc.geometry.Contour``): its rows hold a
#: line's start and unit direction (columns 0–3), or an arc's centre (0, 1), radius (4),
#: start angle (5) and sense (6: +1 counter-clockwise, −1 clockwise).
KIND_LINE, KIND_ARC = 0, 1
_TWO_PI = 2.0 * math.pi


@bare
def _to_segment(x, y, chord):
    """Distance from (x, y) to the segment A B; ``chord``: (ax, ay, bx, by, ux, uy, c)."""
    ax, ay, bx, by, ux, uy, c = chord
    t = (x - ax) * ux + (y - ay) * uy
    if t <= 0.0:
        return _norm(x - ax, y - ay)
    if t >= c:
        return _norm(x - bx, y - by)
    return abs((y - ay) * ux - (x - ax) * uy)


@bare
def _on_arc(dx, dy, start, sweep, sense):
    """Is the circle point in the unit direction (dx, dy) on the arc from angle ``start``
    turning ``sweep`` ≥ 0 (rad) in ``sense``?"""
    if sweep >= _TWO_PI:
        return True
    turn = (sense * (math.atan2(dy, dx) - start)) % _TWO_PI
    return turn <= sweep


@bare
def _arc_candidate(dx, dy, arc, chord):
    """Distance to AB of the circle point in direction (dx, dy) (normalised here; 0 when
    it is not on the piece or has no direction); ``arc``: (cx, cy, ρ, start, sweep, sense)."""
    cx, cy, rho, start, sweep, sense = arc
    size = _norm(dx, dy)
    if not size > 0.0:
        return 0.0
    dx, dy = dx / size, dy / size
    if not _on_arc(dx, dy, start, sweep, sense):
        return 0.0
    return _to_segment(cx + rho * dx, cy + rho * dy, chord)


@bare
def _piece_sup(table, k, kind, l0, l1, chord):
    """sup over the part [l0, l1] (local arc lengths) of line or arc segment k (its row of
    ``table``) of its distance to the segment AB (see the module)."""
    if kind == KIND_LINE:
        sx, sy, ux, uy = table[k, 0], table[k, 1], table[k, 2], table[k, 3]
        return max(_to_segment(sx + l0 * ux, sy + l0 * uy, chord), _to_segment(sx + l1 * ux, sy + l1 * uy, chord))
    cx, cy, rho, a0, sense = table[k, 0], table[k, 1], table[k, 4], table[k, 5], table[k, 6]
    start, end = a0 + sense * l0 / rho, a0 + sense * l1 / rho
    best = max(
        _to_segment(cx + rho * math.cos(start), cy + rho * math.sin(start), chord),
        _to_segment(cx + rho * math.cos(end), cy + rho * math.sin(end), chord),
    )
    arc = (cx, cy, rho, start, (l1 - l0) / rho, sense)
    ax, ay, bx, by, ux, uy, c = chord
    for sign in (1.0, -1.0):
        best = max(best, _arc_candidate(-sign * uy, sign * ux, arc, chord))
        best = max(best, _arc_candidate(sign * (cx - ax), sign * (cy - ay), arc, chord))
        best = max(best, _arc_candidate(sign * (cx - bx), sign * (cy - by), arc, chord))
    return best


@bare
def chain_sup(table, kinds, offsets, k, last, span, chord):
    """The chord error of the path from arc length span[0] to span[1] (mm) over lines and
    arcs, its start on segment ``k``, its end on ``k`` or a later one (at most ``last``): the
    largest distance of its pieces from the chord (ax, ay, bx, by, ux, uy, c)."""
    s0, s1 = span
    worst = 0.0
    while True:
        length = offsets[k + 1] - offsets[k]
        l0 = min(max(s0 - offsets[k], 0.0), length)
        l1 = min(max(s1 - offsets[k], l0), length)
        worst = max(worst, _piece_sup(table, k, kinds[k], l0, l1, chord))
        if s1 <= offsets[k + 1] or k >= last:
            break
        k += 1
    return worst


@kernel
def line_arc_errors(bounds, chords, first, kinds, table, offsets, out):
    """Cartesian chord error of every interval whose desired piece lies on lines and arcs
    only, into ``out`` (n,).

    bounds (n, 2): each interval's start and end (contour arc length); chords (n, 4): its
    samples A, B (part coordinates); first (n,) int64: the segment its start lies on (the
    one starting there at a joint); kinds (S,) int64 and table (S, 8): the segments (see
    KIND_LINE); offsets (S + 1,): the arc length where each starts, and the contour's
    length. The pieces are the parts of segments first[i], first[i] + 1, … up to the one
    its end lies on (the earlier one at a joint).
    """
    last = len(kinds) - 1
    for i in range(len(out)):
        s0, s1 = bounds[i, 0], bounds[i, 1]
        ax, ay, bx, by = chords[i, 0], chords[i, 1], chords[i, 2], chords[i, 3]
        c = _norm(bx - ax, by - ay)
        ux, uy = ((bx - ax) / c, (by - ay) / c) if c > 0.0 else (1.0, 0.0)
        chord = (ax, ay, bx, by, ux, uy, c)
        out[i] = chain_sup(table, kinds, offsets, first[i], last, (s0, s1), chord)
