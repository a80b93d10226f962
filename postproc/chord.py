"""Chord error: the Hausdorff distance between desired and actual path in each interval.

In interval k the controller holds every joint velocity constant, so the tool, seen from the
workpiece (table coordinates, centre at the origin), runs along

    A_k(τ) = R(−α_k τ) [(1 − τ) p_k + τ R(α_k) p_{k+1}],   τ ∈ [0, 1]

(``postproc.kinematics.relative_path``) where α_k is the table rotation over the interval: 0
for a cartesian machine (the straight chord), −Δθ_k for a polar one (r and θ linear in time: an Archimedean spiral piece), free for
the redundant one. The desired piece is D_k = {P(s) − c : s ∈ [s_k, s_{k+1}]}.

e_k = max( max_s dist(D_k(s), A_k), max_τ dist(A_k(τ), D_k) )

Each directed distance is sampled at ``samples + 1`` points, every sample is projected on the
other curve by safeguarded Newton from the nearest sample of that curve (exact to rounding, no
nearest-of-discrete-points), and the two largest sampled local maxima are refined by parabolic
interpolation. Intervals that straddle a segment joint are split there into pieces that each
lie on one segment, so corners are exact. Intervals on one line or arc need no pieces: the
distance to them is closed-form. Where every point of the path cut has one nearest point on
the desired piece, varying continuously (proved per interval from a bound on the path's
distance from its chord), the desired→actual distance cannot exceed the actual→desired one,
and only that one is computed (``postproc._kernels.hausdorff._interval_error`` has the argument).
The per-interval loops are compiled (``postproc._kernels``, numba); this module prepares
the pieces and the closed forms. With ``exact_chords`` a chord (α = 0) over any number of
lines and arcs is measured in closed form, no pieces (``postproc._kernels.chords``, which
proves that the sup of the desired piece's distance to the chord is the error).

This replaces the thesis's measure (nearest of discrete points, §4.1.3), which over-estimates
the error by up to the point spacing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ChordEvaluator", "chord_errors"]

#: Parabolic-interpolation steps refining a sampled maximum.
_REFINE_STEPS = 6
#: A joint this close to a sample (mm) does not split the interval.
_JOINT_TOLERANCE_MM = 1e-12


#: Intervals evaluated at once by ``ChordEvaluator.errors`` (their pieces: ≈ 1 kB each).
EVALUATION_CHUNK = 20_000


#: Chebyshev degree of the local representation of a desired piece. Pieces are analytic
#: (split at joints and spline knots, turning ≤ _MAX_PIECE_TURN_RAD), so degree 16 reproduces
#: them to rounding: the truncation error is below (turn/2)^17 / 17! of the piece size.
_CHEB_DEGREE = 16
#: Pieces turning more than this are split (rad).
_MAX_PIECE_TURN_RAD = 0.5
_CHEB_NODES = np.cos(np.pi * np.arange(_CHEB_DEGREE + 1) / _CHEB_DEGREE)[::-1]  # Lobatto, −1 … 1
_CHEB_FROM_VALUES = np.linalg.inv(np.polynomial.chebyshev.chebvander(_CHEB_NODES, _CHEB_DEGREE))
_CHEB_DERIVATIVE = np.array(
    [np.append(np.polynomial.chebyshev.chebder(np.eye(_CHEB_DEGREE + 1)[i]), 0.0) for i in range(_CHEB_DEGREE + 1)]
).T  # coefficients of d/dx as a matrix acting on coefficients
_CHEB_AT_ZERO = np.polynomial.chebyshev.chebvander(np.array([0.0]), _CHEB_DEGREE)[0]  # T_k(0)


@dataclass(frozen=True)
class _Pieces:
    """Analytic sub-intervals of the desired path, sorted by interval.

    Each piece lies on one segment between two breakpoints and is represented by a
    Chebyshev interpolant in the segment's own parameter (no arc-length inversion):
    coeffs (P, 17, 2) for σ ∈ [0, 1] ↦ point (table coordinates), d1 and d2 its σ-derivatives.
    """

    interval: np.ndarray  # (P,) int
    a: np.ndarray  # (P,) float, contour arc length at the piece start
    b: np.ndarray  # (P,) float
    starts: np.ndarray  # (n,) int, first piece of every interval
    coeffs: np.ndarray
    d1: np.ndarray
    d2: np.ndarray
    degree: np.ndarray  # (P,) int64, where each series may be truncated (tail below rounding)
    speed: np.ndarray  # (P,) float, |dD/dσ| at σ = ½
    segment: np.ndarray  # (P,) int, the contour segment each piece lies on

    def points_at(self, sigma: np.ndarray) -> np.ndarray:
        """Every piece's points at the fractions sigma (m,) → (P, m, 2)."""
        basis = np.polynomial.chebyshev.chebvander(2.0 * np.asarray(sigma) - 1.0, _CHEB_DEGREE)  # (m, 17)
        return np.matmul(basis, self.coeffs)


def _closed_form_radius(contour, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """Per interval: inf if it lies on one line, the radius if on one arc turning ≤ π,
    NaN otherwise (no closed form for its cartesian chord error)."""
    index, _ = contour.locate(starts)
    offsets = np.append(contour.segment_offsets, contour.length)
    inside = ends <= offsets[index + 1] + _JOINT_TOLERANCE_MM
    radius = contour.line_arc_radii[index]
    out = np.full(len(starts), np.nan)
    line = inside & np.isinf(radius)
    out[line] = np.inf
    arc = inside & np.isfinite(radius) & ((ends - starts) <= np.pi * radius)
    out[arc] = radius[arc]
    return out


def _sagitta(radius: np.ndarray, p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Chord error of a chord c of an arc of radius ρ turning ≤ π: ρ − √(ρ² − c²/4) (Sun et
    al. 2006), the Hausdorff distance in both directions; 0 for a line (ρ = ∞). Written as
    (c²/4) / (ρ + √(ρ² − c²/4)) to avoid cancellation."""
    quarter = 0.25 * np.sum((q - p) ** 2, axis=-1)
    with np.errstate(invalid="ignore"):
        out = quarter / (radius + np.sqrt(np.maximum(radius * radius - quarter, 0.0)))
    return np.where(np.isinf(radius), 0.0, out)


def _split_at_breakpoints(contour, starts: np.ndarray, ends: np.ndarray, center: np.ndarray, which: np.ndarray) -> _Pieces:
    """The pieces of intervals ``which`` (sorted indices into starts/ends); the others get
    none (intervals on one line or arc, evaluated in closed form)."""
    total = len(starts)
    if which.size == 0:
        empty = np.empty((0, _CHEB_DEGREE + 1, 2))
        return _Pieces(np.empty(0, np.intp), np.empty(0), np.empty(0), np.zeros(total, np.intp), empty, empty, empty,
                       np.empty(0, np.int64), np.empty(0), np.empty(0, np.intp))
    pieces = _split_all(contour, starts[which], ends[which], center)
    interval = which[pieces.interval]
    first = np.searchsorted(interval, np.arange(total), side="left")
    return _Pieces(interval, pieces.a, pieces.b, first, pieces.coeffs, pieces.d1, pieces.d2, pieces.degree, pieces.speed, pieces.segment)


def _split_all(contour, starts: np.ndarray, ends: np.ndarray, center: np.ndarray) -> _Pieces:
    n = len(starts)
    # every breakpoint strictly inside each interval: intervals may overlap (those of
    # ``postproc.feedrate`` run on across the joints after their segment, over the next
    # segments' own intervals), so a breakpoint can belong to several
    breaks = contour.breakpoints
    lo = np.searchsorted(breaks, starts + _JOINT_TOLERANCE_MM, side="right")
    count = np.maximum(np.searchsorted(breaks, ends - _JOINT_TOLERANCE_MM, side="left") - lo, 0)
    k = np.repeat(np.arange(n), count)
    breaks = breaks[np.arange(count.sum()) - np.repeat(np.cumsum(count) - count - lo, count)]
    cuts_interval = np.concatenate([np.arange(n), k])
    cuts_value = np.concatenate([starts, breaks])
    order = np.lexsort((cuts_value, cuts_interval))
    interval, a = cuts_interval[order], cuts_value[order]
    last = np.append(interval[1:] != interval[:-1], True)
    b = np.where(last, ends[interval], np.append(a[1:], 0.0))

    segment, _ = contour.locate(0.5 * (a + b))
    values = _node_values(contour, segment, a, b, center)
    # split pieces that turn a lot (small arcs at a high feed) into equal parts; the turn is
    # that of the polygon through the Chebyshev nodes (close to the piece's own turn)
    edges = np.diff(values, axis=1)
    e0, e1 = edges[:, :-1], edges[:, 1:]
    cross = e0[..., 0] * e1[..., 1] - e0[..., 1] * e1[..., 0]
    turn = np.abs(np.arctan2(cross, np.sum(e0 * e1, axis=-1))).sum(axis=1)
    parts = np.clip(np.ceil(turn / _MAX_PIECE_TURN_RAD), 1, 64).astype(int)
    if np.any(parts > 1):
        rep = np.repeat(np.arange(len(a)), parts)
        j = np.arange(len(rep)) - np.repeat(np.cumsum(parts) - parts, parts)
        width = (b - a)[rep] / parts[rep]
        split = np.flatnonzero(parts[rep] > 1)
        a, b = a[rep] + j * width, a[rep] + (j + 1) * width
        interval, segment, values = interval[rep], segment[rep], values[rep]
        values[split] = _node_values(contour, segment[split], a[split], b[split], center)
    starts = np.flatnonzero(np.append(True, interval[1:] != interval[:-1]))

    coeffs = np.matmul(_CHEB_FROM_VALUES, values)
    d1 = np.matmul(_CHEB_DERIVATIVE, coeffs)
    d2 = np.matmul(_CHEB_DERIVATIVE, d1)
    mid_speed = 2.0 * np.einsum("k,pkd->pd", _CHEB_AT_ZERO, d1)
    speed = np.hypot(mid_speed[:, 0], mid_speed[:, 1])
    return _Pieces(interval, a, b, starts, coeffs, d1, d2, _truncated_degree(coeffs), speed, segment)


def _node_values(contour, segment: np.ndarray, a: np.ndarray, b: np.ndarray, center: np.ndarray) -> np.ndarray:
    """Points (table coordinates) at the Chebyshev nodes of pieces [a, b] of ``segment``,
    in each segment's own parameter, (P, 17, 2). Lines and arcs are parameterised by arc
    length, so theirs come from the contour's closed forms in one vectorized call; other
    segments invert their arc-length map at the piece ends only (each end once)."""
    frac = 0.5 * (_CHEB_NODES + 1.0)
    values = np.empty((len(a), _CHEB_DEGREE + 1, 2))
    is_closed = contour.closed_form[segment]
    closed = np.flatnonzero(is_closed)
    offsets = contour.segment_offsets
    if closed.size:
        start = a[closed] - offsets[segment[closed]]
        nodes = start[:, None] + frac[None, :] * (b - a)[closed, None]
        values[closed] = contour.points_along(segment[closed], nodes)
    other = np.flatnonzero(~is_closed)
    if not other.size:
        return values - center
    # an end at a knot (a piece boundary) has its parameter: the knot; the others invert
    # (an end at a sample is remembered by its curve)
    knot_s, knot_segment, knot_u = contour.knots
    ends = np.concatenate([a[other], b[other]])
    on_segment = np.concatenate([segment[other], segment[other]])
    u_ends = np.full(len(ends), np.nan)
    if knot_s.size:
        at = np.minimum(np.searchsorted(knot_s, ends), knot_s.size - 1)
        hit = (knot_s[at] == ends) & (knot_segment[at] == on_segment)
        u_ends[hit] = knot_u[at[hit]]
    # an end at a joint (the segment's start or end) has the end of its parameter range
    bounds = np.append(offsets, contour.length)
    u_range = contour.parameter_ranges
    at_start, at_end = ends == bounds[on_segment], ends == bounds[on_segment + 1]
    u_ends[at_start], u_ends[at_end] = u_range[on_segment[at_start], 0], u_range[on_segment[at_end], 1]
    table = contour.spline_table
    rest = np.flatnonzero(np.isnan(u_ends) & table["is_spline"][on_segment])
    if rest.size:  # B-splines: every end in one compiled call (each as its segment inverts it)
        which = on_segment[rest]
        u_ends[rest] = contour.spline_parameters(which, ends[rest] - offsets[which])
    order = np.argsort(on_segment, kind="stable")
    groups = np.split(order, np.flatnonzero(np.diff(on_segment[order])) + 1)
    for group in groups:  # the rest, per segment (each distinct end once)
        seg_index = on_segment[group[0]]
        rest = group[np.isnan(u_ends[group])]
        if rest.size:
            local, where = np.unique(ends[rest], return_inverse=True)
            u_ends[rest] = contour.segments[seg_index].parameter_at(local - offsets[seg_index])[where]
    ua, ub = u_ends[: len(other)], u_ends[len(other) :]
    nodes = ua[:, None] + frac[None, :] * (ub - ua)[:, None]
    spline = table["is_spline"][segment[other]]
    if spline.any():  # B-splines: every piece in one compiled call
        from ._kernels import splines

        pick = np.flatnonzero(spline)
        out = np.empty((pick.size, _CHEB_DEGREE + 1, 2))
        splines.spline_points(
            table["knots"], table["coefs"], table["knot_start"], table["coef_start"], table["count"], table["degree"],
            segment[other[pick]].astype(np.int64), np.ascontiguousarray(nodes[pick]), out,
        )
        values[other[pick]] = out
    for group in groups:  # other curves: each segment's pieces in one call
        pick = group[group < len(other)]
        if pick.size and not spline[pick[0]]:
            seg = contour.segments[on_segment[group[0]]]
            values[other[pick]] = seg.point_at_parameter(nodes[pick])
    return values - center


def _pair_joint(contour, starts: np.ndarray, ends: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per interval, its start segment, and whether it runs across exactly one joint
    between two lines or arcs, each part of an arc turning ≤ π."""
    segment, _ = contour.locate(starts)
    offsets = np.append(contour.segment_offsets, contour.length)
    last = len(contour.segments) - 1
    nxt = np.minimum(segment + 1, last)
    joint = offsets[segment + 1]
    radius = contour.line_arc_radii
    with np.errstate(invalid="ignore"):
        pair = (
            (segment < last) & (starts < joint - _JOINT_TOLERANCE_MM) & (ends > joint + _JOINT_TOLERANCE_MM)
            & (ends <= offsets[np.minimum(segment + 2, last + 1)] + _JOINT_TOLERANCE_MM)
            & contour.closed_form[segment] & contour.closed_form[nxt]
            & ~(joint - starts > np.pi * radius[segment]) & ~(ends - joint > np.pi * radius[nxt])
        )
    return segment, pair


def _on_lines_and_arcs(contour, starts: np.ndarray, ends: np.ndarray, closed_radius: np.ndarray) -> np.ndarray:
    """Intervals measured on closed forms: on one line or arc (turning ≤ π: a finite
    ``_closed_form_radius``), or across one joint of two (``_pair_joint``)."""
    return ~np.isnan(closed_radius) | _pair_joint(contour, starts, ends)[1]


def _closed_form_rows(contour, starts, ends, p, q, center) -> np.ndarray:
    """Rows (``postproc._kernels``: LOCAL_LINE, LOCAL_ARC or LOCAL_PAIR) of intervals on
    lines and arcs (``_on_lines_and_arcs``), table coordinates."""
    from ._kernels import layout as k

    n = len(starts)
    segment, pair = _pair_joint(contour, starts, ends)
    rows = np.zeros((n, k.GRAPH_WIDTH))
    chord = q - p
    c = np.hypot(chord[:, 0], chord[:, 1])
    rows[:, k._G_C] = c
    rows[:, k._G_UX:k._G_UY + 1] = chord / np.where(c > 0.0, c, 1.0)[:, None]
    _fill_piece(rows, k._P1, contour, segment, p, q, center)
    rows[:, k._G_OK] = np.where(contour.line_arc_radii[segment] < np.inf, k.LOCAL_ARC, k.LOCAL_LINE)
    two = np.flatnonzero(pair)
    if two.size:  # the joint: the first piece ends there, the second starts there
        first, second = segment[two], segment[two] + 1
        lengths = np.diff(np.append(contour.segment_offsets, contour.length))
        joint, before, _ = contour.frame_on(first, lengths[first])
        start, after, _ = contour.frame_on(second, np.zeros(two.size))
        part = rows[two]
        _fill_piece(part, k._P1, contour, first, p[two], joint - center, center)
        _fill_piece(part, k._P2, contour, second, start - center, q[two], center)
        part[:, k._G_TURN] = _turn(before, after)
        part[:, k._G_OK] = k.LOCAL_PAIR
        rows[two] = part
    return rows


def _turn(t1: np.ndarray, t2: np.ndarray) -> np.ndarray:
    """Angle between unit tangents (n, 2), rad."""
    return np.abs(np.arctan2(t1[:, 0] * t2[:, 1] - t1[:, 1] * t2[:, 0], np.sum(t1 * t2, axis=1)))


def _joint_turns(contour, pieces, n: int) -> np.ndarray:
    """Per interval, the largest turn of the tangent where one of its pieces starts on a
    new segment (a joint; spline knots are taken as smooth), (n,) rad, from the segments'
    exact end tangents (``Contour.end_tangents``; the pieces' series give them only to
    ~1e-7 rad at worst)."""
    out = np.zeros(n)
    if len(pieces.a) < 2:
        return out
    segment = pieces.segment
    joint = np.flatnonzero((pieces.interval[1:] == pieces.interval[:-1]) & (segment[1:] != segment[:-1])) + 1
    if joint.size:
        np.maximum.at(out, pieces.interval[joint], _segment_turns(contour, segment[joint - 1], segment[joint]))
    return out


def _segment_turns(contour, first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """Turn of the tangent (rad) from the end of segments ``first`` to the start of
    ``second``; π where a tangent vanishes (a corner)."""
    tangents = contour.end_tangents
    with np.errstate(invalid="ignore"):
        return np.nan_to_num(_turn(tangents[first, 1], tangents[second, 0]), nan=np.pi)


def _joint_kinks(contour, pieces, second: np.ndarray) -> np.ndarray:
    """A bound on the true turn of the tangent (rad) where pieces ``second`` start, each
    after the piece before it (the two-graph certificate, ``postproc._kernels``): 0 inside
    a segment (a split of an analytic piece, or a B-spline knot of multiplicity below the
    degree: C¹), inf at another knot; at a joint of two segments the turn between their
    exact end tangents, plus rounding."""
    at = pieces.a[second]
    first_segment, second_segment = pieces.segment[second - 1], pieces.segment[second]
    out = np.zeros(len(second))
    knot_s, knot_segment, knot_u = contour.knots
    inside = np.flatnonzero(first_segment == second_segment)
    if knot_s.size and inside.size:
        k = np.minimum(np.searchsorted(knot_s, at[inside]), knot_s.size - 1)
        hit = (knot_s[k] == at[inside]) & (knot_segment[k] == first_segment[inside])
        for knot in np.unique(k[hit]):  # each knot's continuity once
            seg = contour.segments[knot_segment[knot]]
            smooth = seg.kind == "spline" and np.count_nonzero(seg.knots == knot_u[knot]) <= seg.degree - 1
            out[inside[hit & (k == knot)]] = 0.0 if smooth else np.inf
    joint = np.flatnonzero(first_segment != second_segment)  # exact tangents, plus rounding
    out[joint] = _segment_turns(contour, first_segment[joint], second_segment[joint]) + 1e-15
    return out


def _fill_piece(rows, o, contour, segment, a, b, center) -> None:
    """One closed-form piece descriptor per row at columns o … (``postproc._kernels``)."""
    from ._kernels import layout as k

    radius = contour.line_arc_radii[segment]
    arc = radius < np.inf
    centre = contour.arc_centers[segment]
    chord = b - a
    length = np.hypot(chord[:, 0], chord[:, 1])
    rows[:, o + k._K] = np.where(arc, k.LOCAL_ARC, k.LOCAL_LINE)
    rows[:, o + k._AX:o + k._AY + 1], rows[:, o + k._BX:o + k._BY + 1] = a, b
    rows[:, o + k._UX:o + k._UY + 1] = chord / np.where(length > 0.0, length, 1.0)[:, None]
    rows[:, o + k._LEN] = length
    rows[:, o + k._OX] = np.where(arc, centre[:, 0] - center[0], 0.0)
    rows[:, o + k._OY] = np.where(arc, centre[:, 1] - center[1], 0.0)
    rows[:, o + k._RHO] = np.where(arc, radius, 0.0)
    rows[:, o + k._SENSE] = np.where(arc, centre[:, 2], 0.0)


def _truncated_degree(coeffs: np.ndarray) -> np.ndarray:
    """Per piece, the degree beyond which the Chebyshev tail is below rounding of the
    piece's size (Σ_{k>deg} |c_k| ≤ 2⁻⁴⁶ (|c_0| + |c_1|), ≈ 1e-14 of it, where the
    interpolated values' own rounding already is), (P,) int64 (``postproc._kernels``)."""
    from ._kernels import series

    out = np.empty(len(coeffs), dtype=np.int64)
    series.truncated_degrees(np.ascontiguousarray(coeffs), out)
    return out


class ChordEvaluator:
    """Chord errors of one contour's sampling for any table increments α.

    contour : Contour
    s : (n + 1,) float, mm — sample arc lengths, increasing, s[0] = 0, s[-1] = length
    center : (2,) float, mm — rotary table centre in part coordinates
    samples : int — samples per directed distance before refinement
    refine_steps : int — parabolic steps refining each sampled maximum (0: samples only,
        a lower bound)
    ends : optional (n,) float, mm — separate intervals [s_i, ends_i] instead of consecutive
        samples (then ``s`` holds the starts)
    end_points : optional ((n, 2), (n, 2)) — with ``ends``: the intervals' end points in table
        coordinates, when the caller has them (``take``), instead of recomputing them
    analytic : intervals on one line or one arc are measured on the closed form (no
        Chebyshev pieces), and intervals across one smooth joint on two series graphs;
        False: on pieces like every other interval (the reference the tests compare the
        closed forms and the two-graph rows with)
    both_directions : compute both directed distances even where the actual→desired one
        is proved to be the Hausdorff distance (``postproc._kernels.hausdorff._interval_error``)
    exact_chords : (with ``analytic``) intervals at α = 0 whose desired piece lies on lines
        and arcs only, across any number of joints, are measured by the compiled closed form
        of their chord error (``postproc._kernels.chords``: exact, no pieces, no sampling);
        False: those across joints on the pieces, as the plan measures them

    The desired pieces are interpolated once, so evaluating many α (the redundancy search)
    costs only the projections.
    """

    def __init__(
        self, contour, s, center=(0.0, 0.0), samples: int = 16, refine_steps: int = _REFINE_STEPS, ends=None,
        end_points=None, analytic: bool = True, both_directions: bool = False, exact_chords: bool = False,
    ):
        self.contour = contour
        self.exact_chords = exact_chords
        self.center = np.asarray(center, dtype=np.float64)
        self.grid = np.linspace(0.0, 1.0, samples + 1)
        self.refine_steps = refine_steps
        s = np.asarray(s, dtype=np.float64)
        if ends is None:  # consecutive samples
            self.s = s
            self.points = contour.point(s) - self.center
            self.starts, self.ends = s[:-1], s[1:]
            self._p, self._q = self.points[:-1], self.points[1:]
        else:  # separate intervals [s_i, ends_i], sorted and disjoint
            self.s = self.points = None
            self.starts, self.ends = s, np.asarray(ends, dtype=np.float64)
            # each end on the segment of its interval's start when it lies there (an interval
            # ending on a joint must not take the next segment's start: contours given as
            # separate segments, e.g. by postproc.feedrate, need not be connected)
            if end_points is not None:  # (p, q) table coordinates, known to the caller
                self._p, self._q = end_points
            else:
                segment, _ = contour.locate(self.starts)
                offsets = np.append(contour.segment_offsets, contour.length)
                own = self.ends <= offsets[segment + 1] + _JOINT_TOLERANCE_MM
                end_segment = np.where(own, segment, contour.locate(self.ends)[0])
                self._p = contour.point(self.starts) - self.center
                self._q = contour.frame(self.ends, end_segment)[0] - self.center
        self._pieces = None  # built on first use: chords of lines and arcs never need them
        self._graphs = None
        self._closed_radius = _closed_form_radius(contour, self.starts, self.ends)
        self.analytic, self.both_directions = analytic, both_directions
        self._line_arc = (
            _on_lines_and_arcs(contour, self.starts, self.ends, self._closed_radius) if analytic else np.zeros(len(self._p), dtype=bool)
        )

    @property
    def pieces(self) -> _Pieces:
        """The analytic pieces of the desired path (built once, on first use); none for
        the intervals on one line or arc (``analytic``)."""
        if self._pieces is None:
            general = np.flatnonzero(~self._line_arc)
            self._pieces = _split_at_breakpoints(self.contour, self.starts, self.ends, self.center, general)
            self._desired_samples = np.ascontiguousarray(self._pieces.points_at(self.grid))
        return self._pieces

    @property
    def graphs(self) -> np.ndarray:
        """Per interval, its local form (rows of ``postproc._kernels``): the line or arc it
        lies on, else its desired piece as a graph y = G(x) over its chord, or its two
        pieces across a smooth joint or knot as two graphs (``build_graphs``; the wide
        table, with ``analytic``), else none (more pieces, or a corner), built on first
        use. Deviations and exact errors are measured on them."""
        if self._graphs is None:
            from . import _kernels
            from ._kernels import graphs, layout

            width = _kernels.GRAPH_WIDTH
            if not self._line_arc.all():
                pc = self.pieces
                if self.analytic and np.any(np.diff(self._first) == 2):  # two-graph rows
                    width = _kernels.GRAPHS_WIDTH
            out = np.zeros((len(self), width))
            if not self._line_arc.all():
                graphs.build_graphs(
                    self._p, self._q, self._first, pc.coeffs, pc.d1, pc.d2, pc.degree, _CHEB_NODES, _CHEB_FROM_VALUES, out
                )
                several = np.diff(self._first) > 1  # no graph: the row's turn at its joints
                out[several, layout._G_TURN] = _joint_turns(self.contour, pc, len(self))[several]
                two = np.flatnonzero(out[:, layout._G_OK] == _kernels.LOCAL_GRAPHS)
                if two.size:
                    out[two, layout._KINK] = _joint_kinks(self.contour, pc, self._first[two] + 1)
            self._line_arc_rows(out)
            self._graphs = out
        return self._graphs

    def _line_arc_rows(self, out: np.ndarray) -> None:
        """The closed-form rows of the intervals on lines and arcs into ``out``."""
        from . import _kernels

        idx = np.flatnonzero(self._line_arc)
        if idx.size:
            out[idx, : _kernels.GRAPH_WIDTH] = _closed_form_rows(self.contour, self.starts[idx], self.ends[idx], self._p[idx], self._q[idx], self.center)

    @property
    def _kernel_pieces(self):
        """The pieces as the kernels take them (``postproc._kernels.series.Pieces``)."""
        from ._kernels.series import Pieces

        pc = self.pieces
        return Pieces(pc.coeffs, pc.d1, pc.d2, pc.degree, self._desired, pc.speed, self.grid, self._closed_pieces)

    @property
    def _closed_pieces(self) -> np.ndarray:
        """Per piece, its line or arc in closed form (``_fill_piece``'s columns, between the
        piece's end points, table coordinates), (P, PIECE_WIDTH); kind 0 on a spline or
        another curve. Made once."""
        closed = self.__dict__.get("_closed_table")
        if closed is None:
            from ._kernels import layout as k

            pc = self.pieces
            closed = np.zeros((len(pc.a), k.PIECE_WIDTH))
            # none without ``analytic``: the pieces' series alone, the reference
            on = np.flatnonzero(self.contour.closed_form[pc.segment]) if len(pc.a) and self.analytic else np.zeros(0, np.intp)
            if on.size:
                segment = pc.segment[on]
                offsets = self.contour.segment_offsets[segment]
                lengths = np.diff(np.append(self.contour.segment_offsets, self.contour.length))[segment]
                ends = self.contour.points_on(np.concatenate([segment, segment]), np.concatenate(
                    [np.clip(pc.a[on] - offsets, 0.0, lengths), np.clip(pc.b[on] - offsets, 0.0, lengths)])) - self.center
                part = np.zeros((on.size, k.PIECE_WIDTH))
                _fill_piece(part, 0, self.contour, segment, ends[: on.size], ends[on.size :], self.center)
                closed[on] = part
            self.__dict__["_closed_table"] = closed
        return closed

    @property
    def _desired(self) -> np.ndarray:
        """Desired points at the sample grid of every piece, (P, m+1, 2)."""
        self.pieces
        return self._desired_samples

    def __len__(self) -> int:
        return len(self._p)

    def take(self, intervals) -> "ChordEvaluator":
        """An evaluator of the chosen intervals (repeats allowed), e.g. to score a grid of α
        for every interval in one vectorized call. Its ``s`` and ``points`` are not kept."""
        intervals = np.asarray(intervals, dtype=np.intp)
        if self._pieces is None and (intervals.size < 2 or np.all(np.diff(intervals) > 0)):
            # sorted, no repeats: a fresh evaluator of just these intervals
            # with this evaluator's own end points, bit for bit (recomputed, the end of an
            # interval on a segment joint can differ from the next start in the last bit)
            return ChordEvaluator(
                self.contour, self.starts[intervals], self.center, len(self.grid) - 1, self.refine_steps,
                ends=self.ends[intervals], end_points=(self._p[intervals], self._q[intervals]),
                analytic=self.analytic, both_directions=self.both_directions, exact_chords=self.exact_chords,
            )
        pc = self.pieces
        counts = np.diff(np.append(pc.starts, len(pc.a)))[intervals]
        first = pc.starts[intervals]
        piece = np.repeat(first - (np.cumsum(counts) - counts), counts) + np.arange(counts.sum())
        new = object.__new__(ChordEvaluator)
        new.contour, new.center, new.grid, new.refine_steps = self.contour, self.center, self.grid, self.refine_steps
        new.exact_chords = self.exact_chords
        new.s = new.points = None
        new._graphs = None if self._graphs is None else self._graphs[intervals]
        new.starts, new.ends = self.starts[intervals], self.ends[intervals]
        new._closed_radius = self._closed_radius[intervals]
        new.analytic, new.both_directions, new._line_arc = self.analytic, self.both_directions, self._line_arc[intervals]
        new._p, new._q = self._p[intervals], self._q[intervals]
        new._pieces = _Pieces(
            np.repeat(np.arange(len(intervals)), counts),
            pc.a[piece],
            pc.b[piece],
            np.cumsum(counts) - counts,
            pc.coeffs[piece],
            pc.d1[piece],
            pc.d2[piece],
            pc.degree[piece],
            pc.speed[piece],
            pc.segment[piece],
        )
        new._desired_samples = self._desired[piece]
        return new

    def errors_grid(self, alpha: np.ndarray, max_batch: int = EVALUATION_CHUNK) -> np.ndarray:
        """Errors for a grid of increments ``alpha`` (G, n) → (G, n), in batches of intervals."""
        alpha = np.asarray(alpha, dtype=np.float64)
        g, n = alpha.shape
        flat_interval = np.tile(np.arange(n), g)
        flat_alpha = alpha.reshape(-1)
        out = np.empty(g * n)
        for lo in range(0, g * n, max_batch):
            hi = min(lo + max_batch, g * n)
            out[lo:hi] = self.take(flat_interval[lo:hi]).errors(flat_alpha[lo:hi])
        return out.reshape(g, n)

    def middle_frame(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Point (table coordinates), unit tangent and signed curvature of the desired path
        at the middle of every interval, from its pieces, (n, 2), (n, 2), (n,). The middle is
        the arc-length middle on lines and arcs and the parameter middle of the piece there
        on other segments (a model's reference point, not an exact quantity)."""
        n = len(self)
        point, tangent, kappa = np.empty((n, 2)), np.empty((n, 2)), np.empty(n)
        mid = 0.5 * (self.starts + self.ends)
        closed = np.flatnonzero(self._line_arc)
        if closed.size:  # the closed forms, at the arc-length middle
            segment, _ = self.contour.locate(mid[closed])
            local = mid[closed] - self.contour.segment_offsets[segment]
            pt, tangent[closed], kappa[closed] = self.contour.frame_on(segment, local)
            point[closed] = pt - self.center
        rest = np.flatnonzero(~self._line_arc)
        if rest.size == 0:
            return point, tangent, kappa
        pc = self.pieces
        mid = mid[rest]
        first = pc.starts[rest]
        last = np.append(pc.starts[1:], len(pc.a))[rest] - 1
        piece = np.clip(np.searchsorted(pc.b, mid, side="left"), first, last)
        width = pc.b[piece] - pc.a[piece]
        sigma = np.clip(np.where(width > 0.0, (mid - pc.a[piece]) / np.where(width > 0.0, width, 1.0), 0.5), 0.0, 1.0)
        from ._kernels import series

        out = np.empty((rest.size, 5))
        series.piece_frames(pc.coeffs, pc.d1, pc.d2, piece.astype(np.int64), np.ascontiguousarray(sigma), out)
        point[rest], tangent[rest], kappa[rest] = out[:, 0:2], out[:, 2:4], out[:, 4]
        return point, tangent, kappa

    @property
    def start_points(self) -> np.ndarray:
        """p_k, (n, 2) table coordinates."""
        return self._p

    @property
    def end_points(self) -> np.ndarray:
        """p_{k+1}, (n, 2) table coordinates."""
        return self._q

    # -- a model of the deviation as a function of α --------------------------------
    def deviations(self, alpha, stride: int = 2) -> tuple[np.ndarray, np.ndarray]:
        """Signed normal deviation of the actual path from the desired one at the sample
        times τ_i = grid[::stride], and its derivative in α (first order, exact: the
        distance to a curve changes along its normal), (n, m) each.

        e_i = (A(τ_i) − D(σ_i)) · N_i with σ_i the foot point and N_i the desired normal there
        (where the foot is an end of the piece, N_i points to A(τ_i), signed as the normal's
        side: e_i stays a signed distance); ∂A/∂α = τ(1 − τ) R(−ατ) J (R(α) p_{k+1} − p_k).
        The search also measures each joint's distance from the path (not returned here).
        The redundancy search minimises max_i |e_i + g_i δα| to polish an α.
        """
        from ._kernels import deviations

        alpha = np.ascontiguousarray(np.broadcast_to(np.asarray(alpha, dtype=np.float64), (len(self),)))
        taus = np.ascontiguousarray(self.grid[::stride])
        signed = np.empty((len(self), len(taus)))
        gradient = np.empty_like(signed)
        deviations.deviations(self._p, self._q, alpha, self._first, self._kernel_pieces, self.graphs, taus, signed, gradient)
        return signed, gradient

    # -- errors ------------------------------------------------------------------
    def errors(self, alpha) -> np.ndarray:
        """Chord error of every interval for table increments ``alpha`` (n,) rad → (n,) mm.

        Evaluated in blocks of ``EVALUATION_CHUNK`` intervals, so memory stays bounded."""
        n = len(self)
        alpha = np.broadcast_to(np.asarray(alpha, dtype=np.float64), (n,))
        closed = (alpha == 0.0) & ~np.isnan(self._closed_radius)
        chains = np.zeros(n, dtype=bool)
        if self.exact_chords and self.analytic:  # chords across joints of lines and arcs
            chains = (alpha == 0.0) & ~closed
            if chains.any():
                candidates = np.flatnonzero(chains)
                lines_and_arcs, first = self._over_lines_and_arcs(candidates)
                chains[candidates] = lines_and_arcs
        if closed.any() or chains.any():  # chords of lines and arcs: the exact closed forms
            out = np.empty(n)
            out[closed] = _sagitta(self._closed_radius[closed], self._p[closed], self._q[closed])
            if chains.any():
                out[chains] = self._chain_errors(candidates[lines_and_arcs], first[lines_and_arcs])
            rest = np.flatnonzero(~closed & ~chains)
            if rest.size:
                out[rest] = self.take(rest).errors(alpha[rest])
            return out
        if n > EVALUATION_CHUNK:
            out = np.empty(n)
            for lo in range(0, n, EVALUATION_CHUNK):
                block = np.arange(lo, min(lo + EVALUATION_CHUNK, n))
                out[block] = self.take(block).errors(alpha[block])
            return out
        from ._kernels import hausdorff

        alpha = np.ascontiguousarray(alpha)
        out = np.empty(n)
        hausdorff.errors(
            self._p, self._q, alpha, self._first, self._kernel_pieces, self.graphs, self.refine_steps, self.both_directions, out
        )
        return out

    def _over_lines_and_arcs(self, intervals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Of ``intervals``: whether every segment from the one its start lies on to the one
        its end lies on (the earlier at a joint) is a line or an arc, and that first segment."""
        contour = self.contour
        first, _ = contour.locate(self.starts[intervals])
        offsets = np.append(contour.segment_offsets, contour.length)
        last = np.clip(np.searchsorted(offsets, self.ends[intervals], side="left") - 1, first, len(contour.segments) - 1)
        others = np.concatenate([[0], np.cumsum(~contour.closed_form)])
        return others[last + 1] == others[first], first

    def _chain_errors(self, intervals: np.ndarray, first: np.ndarray) -> np.ndarray:
        """The chord errors (α = 0) of ``intervals``, all over lines and arcs, ``first``
        the segments they start on (``_over_lines_and_arcs``), by the compiled closed form
        (``postproc._kernels.chords``)."""
        from ._kernels import chords

        contour = self.contour
        bounds = np.column_stack([self.starts[intervals], self.ends[intervals]])
        ends = np.column_stack([self._p[intervals] + self.center, self._q[intervals] + self.center])
        offsets = np.append(contour.segment_offsets, contour.length)
        # the contour's own segment table (lines: start, direction; arcs: centre, radius,
        # start angle, sense), the numbers its points are computed from
        kinds = np.ascontiguousarray(contour._kinds, dtype=np.int64)
        out = np.empty(len(intervals))
        chords.line_arc_errors(bounds, np.ascontiguousarray(ends), first.astype(np.int64), kinds, contour._table, offsets, out)
        return out

    @property
    def _first(self) -> np.ndarray:
        """(n + 1,) int64: the pieces of interval i are _first[i] … _first[i + 1] − 1."""
        pc = self.pieces
        return np.append(pc.starts, len(pc.a)).astype(np.int64)

def chord_errors(contour, s, alpha, center=(0.0, 0.0), samples: int = 16) -> np.ndarray:
    """Chord error (mm) of every sampling interval of ``contour``.

    contour : Contour
    s : (n + 1,) float, mm — sample arc lengths
    alpha : (n,) float or scalar, rad — table rotation per interval (0: cartesian chord,
        −Δθ: polar spiral piece)
    center : (2,) float, mm — rotary table centre in part coordinates

    Returns (n,) float, mm.
    """
    return ChordEvaluator(contour, s, center, samples).errors(alpha)
