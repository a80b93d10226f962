"""Feed scheduling (``--feed auto``): a feed for every sampling interval.

Interval k of a contour runs from s_k to s_{k+1} = s_k + f_k·T along it, one G93 block per
period as at a constant feed. The schedule meets, on the written joint positions q_k:

- the exact chord error of every interval ≤ the tolerance δ;
- every joint velocity (q_{k+1} − q_k)/T and acceleration (v_k − v_{k−1})/T within the machine's
  limits, the machine at rest before the first and after the last block (v_{−1} = v_N = 0), and
  the jerk (a_k − a_{k−1})/T where the machine file gives one;
- f_k ≤ the feed cap; a sample on every corner (a tangent discontinuity).

How. (1) The contour is cut at its corners into smooth pieces and gridded finely. (2) At every
grid point the joint path derivatives dq/ds, d²q/ds² of the machine's kinematics give, with
x = (ds/dt)², velocity bounds on x and acceleration constraints linear in (du/dt, x); the chord
bound is x ≤ (H(s)/T)², H the longest interval meeting δ there — first from the curvature the
kinematics cuts (a cartesian chord: 0; a polar spiral piece: (1 + cos²ψ)·sinψ/r) against the
desired one, e ≈ h²|κ − κ_cut|/8 (Sun 2006; at a peak of the mismatch, as at a cusp, from
the chord's deflection (h/4)·∫|κ − κ_cut|: ``_integral_bound``), then corrected by the exact
chord errors. The speed at a corner is bounded so the velocity jump of every joint is at
most half its acceleration limit times T. (3) A backward pass (the controllable sets) and a forward pass
(the greedy profile from rest) of TOPP-RA (Pham & Pham 2018) give the time-optimal continuous
profile under these constraints on the grid. (4) Each piece's duration is rounded up to whole
periods (a uniform slow-down ≤ 1 of that piece, which scales velocities by λ ≤ 1 and
accelerations by λ²), and the samples are the profile's positions at those times. A discrete
velocity is then the mean of the continuous one over its period, and a discrete acceleration a
hat-weighted mean of the continuous one, so the continuous limits carry over to the written
blocks. (5) Everything is verified on the written samples (exact chord errors; velocities,
accelerations, jerks from the joint positions); where a sample misses, the bound around it is
lowered by the measured ratio and the profile is planned again (``MAX_REPAIRS`` rounds). What
still misses is reported by the plan's own checks, never written silently.

What it guarantees: the verified constraints above, or a report of what misses. The profile
is the optimum of the gridded continuous problem (TOPP-RA's), slowed by the rounding of each
piece to whole periods and by the safety factors below; ``benchmarks/feed.py`` measures the
distance to TOPP-RA's own solution.

The redundant machine is scheduled twice, with its table locked (the XY gantry cuts chords, as
a cartesian machine) and following the polar increments (its XY axes carry the radius), and
takes the faster schedule that meets every limit: never slower than the cartesian machine;
from the locked table it then searches its increments with the feeds (``_searched``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import LimitError

__all__ = ["ContourSchedule", "schedule_contour", "limit_names", "CORNER_TURN_RAD"]

#: A joint whose tangent turns by more than this is a corner: a sample lands on it.
CORNER_TURN_RAD = 1e-7
#: Grid spacing: at most this fraction of the longest interval (cap·T) ...
GRID_PER_STEP = 8
#: ... and of the radius of curvature (or, on a table, of the distance from its centre).
GRID_PER_RADIUS = 0.25
#: Grid points halving the distance to each end of a piece (rest or a corner's speed).
GRID_END_REFINEMENTS = 24
#: Smallest grid spacing (mm).
GRID_FLOOR_MM = 1e-6
#: The chord bound is planned at this fraction of the tolerance (the error estimate's margin).
CHORD_MARGIN = 0.99
#: A limit is met when the value is within this relative rounding of it (as the plan's checks).
LIMIT_ROUNDING = 1e-12
#: Velocity, acceleration and jerk limits are planned at this fraction of the machine's.
LIMIT_MARGIN = 0.995
#: Share of a joint's acceleration limit (times T) that the jump of its mean velocity at a
#: corner's sample may take (the rest for the curvature of the segments around it).
CORNER_SHARE = 0.9
#: The redundant machine's search with the feeds: rounds that lengthen the chord bound, the
#: room they take (intervals below this fraction of δ, lengthened toward the target by at most
#: SEARCH_STEP a round), and the share of the cycle time a round must promise to be tried.
SEARCH_ROUNDS = 6
#: ... it stops after this many rounds in a row that miss no less often than the best of them
#: (or after MAX_REPAIRS missing rounds), and lengthens no more once it has searched this many
#: times the contour's intervals and SEARCH_BUDGET_FLOOR more (a round searches only what moved);
SEARCH_MISSES = 3
SEARCH_BUDGET = 1.6
SEARCH_BUDGET_FLOOR = 20_000
#: ... it remembers the intervals of up to this many times the contour;
SEARCH_REMEMBER = 4
#: ... and a coupling window that cannot join its neighbours is widened this many times.
WINDOW_TRIES = 3
SEARCH_BELOW = 0.9
SEARCH_TARGET = 0.99
SEARCH_STEP = 1.3
SEARCH_MIN_GAIN = 0.01
#: The room is first estimated on at most this many intervals (evenly spread), and the search
#: runs on contours of at most SEARCH_MAX_INTERVALS intervals (it holds the whole contour:
#: ~1.7 kB per interval); longer contours keep the locked or polar schedule.
SEARCH_ESTIMATE_INTERVALS = 20_000
SEARCH_MAX_INTERVALS = 250_000
#: Rounds of verification and repair.
MAX_REPAIRS = 12
#: A repaired bound is lowered by the measured ratio times this (chord: the square root of it).
REPAIR_FACTOR = 0.97
CHORD_REPAIR_FACTOR = 0.995
#: A path this close to the table centre cannot be followed by the polar increments (the table
#: would turn through 180° at once): refused on the polar machine (mm).
CENTRE_FLOOR_MM = 2e-6
#: Slowest speed the grid is planned at (mm/s).
MIN_SPEED_MM_S = 1e-6

#: Codes of what binds an interval; joint j has velocity 2 + 3j, acceleration 3 + 3j, jerk 4 + 3j.
MAX_FEED, CHORD = 0, 1


def limit_names(joint_names) -> tuple[str, ...]:
    """The names of the binding-constraint codes: ``max feed``, ``chord``, ``X velocity`` …"""
    names = ["max feed", "chord"]
    for joint in joint_names:
        names += [f"{joint} velocity", f"{joint} acceleration", f"{joint} jerk"]
    return tuple(names)


@dataclass(frozen=True, eq=False)
class ContourSchedule:
    """A contour's schedule: samples, table increments, joints, chord errors.

    s_mm : (N+1,) sample arc lengths; alpha_rad : (N,); table_points : (N+1, 2) mm;
    joints : (N+1, J); chord_error_mm : (N,); limit_code : (N,) int8 (``limit_names``);
    mode : how the redundant machine moved its table (``C locked`` / ``polar increments``; ""
    elsewhere); repairs : verification rounds that lowered a bound; misses : samples still
    over a limit or the tolerance after the last round (0 when the schedule is verified).
    """

    s_mm: np.ndarray
    alpha_rad: np.ndarray
    table_points: np.ndarray
    joints: np.ndarray
    chord_error_mm: np.ndarray
    limit_code: np.ndarray
    mode: str
    repairs: int
    misses: int
    #: the planning grid and the path-speed bound on it (feed cap, chord, joint velocities, as
    #: finally repaired), mm and mm/s: what a comparison with another planner takes
    grid_s_mm: np.ndarray | None = None
    speed_bound_mm_s: np.ndarray | None = None


# --------------------------------------------------------------------------- geometry


def _corners(contour) -> np.ndarray:
    """Contour arc lengths of the joints where the tangent turns by more than CORNER_TURN_RAD."""
    if len(contour.segments) < 2:
        return np.empty(0)
    tangents = contour.end_tangents  # (n, 2, 2): start, end
    before, after = tangents[:-1, 1], tangents[1:, 0]
    cross = before[:, 0] * after[:, 1] - before[:, 1] * after[:, 0]
    dot = np.sum(before * after, axis=1)
    turn = np.abs(np.arctan2(cross, dot))
    turn = np.where(np.isfinite(turn), turn, np.pi)
    return contour.segment_offsets[1:][turn > CORNER_TURN_RAD]


@dataclass
class _Grid:
    s: np.ndarray  # (M,) arc lengths (a corner twice)
    segment: np.ndarray  # (M,) the segment each point is evaluated on
    ds: np.ndarray  # (M-1,), 0 across a corner
    piece: np.ndarray  # (P+1,) first grid index of each piece, then M
    point: np.ndarray  # (M, 2) table coordinates
    tangent: np.ndarray
    kappa: np.ndarray


def _segment_spacing(contour, step_mm: float, center: np.ndarray, on_table: bool) -> np.ndarray:
    """Grid spacing per segment: ≤ step/GRID_PER_STEP, ≤ GRID_PER_RADIUS of its smallest radius
    of curvature and, on a table, of its least distance from the centre. Lines and arcs in
    closed form, other segments probed."""
    offsets = np.append(contour.segment_offsets, contour.length)
    lengths = np.diff(offsets)
    base = step_mm / GRID_PER_STEP
    spacing = np.full(len(lengths), base)
    radii = contour.line_arc_radii  # inf line, radius arc, NaN other
    arcs = np.isfinite(radii)
    spacing[arcs] = np.minimum(spacing[arcs], GRID_PER_RADIUS * radii[arcs])
    near = np.full(len(lengths), np.inf)
    if on_table:
        p0 = contour.frame(offsets[:-1], np.arange(len(lengths)))[0] - center
        p1 = contour.frame(offsets[1:], np.arange(len(lengths)))[0] - center
        lines = np.isinf(radii)
        d = p1 - p0
        t = np.clip(-np.sum(p0 * d, axis=1) / np.maximum(np.sum(d * d, axis=1), 1e-300), 0.0, 1.0)
        foot = p0 + t[:, None] * d
        near[lines] = np.hypot(foot[lines, 0], foot[lines, 1])
        # an arc: its circle's point nearest the table centre when the arc covers it (or the
        # farthest, on the far side), else its nearer end
        table = contour._table[arcs]
        c = table[:, 0:2] - center
        radius, start, sense = table[:, 4], table[:, 5], table[:, 6]
        sweep = lengths[arcs] / radius
        d = np.hypot(c[:, 0], c[:, 1])
        toward = np.arctan2(-c[:, 1], -c[:, 0])
        along = np.mod(sense * (toward - start), 2 * np.pi)  # angle from the start, in the arc's sense
        ends = np.minimum(np.hypot(*p0[arcs].T), np.hypot(*p1[arcs].T))
        near[arcs] = np.where(along <= sweep, np.abs(d - radius), ends)
    for j in np.flatnonzero(np.isnan(radii)):
        seg = contour.segments[j]
        probe = np.linspace(0.0, lengths[j], max(3, min(2000, int(math.ceil(lengths[j] / base)) + 1)))
        p, _, k = seg.frame(probe)
        kmax = float(np.max(np.abs(k)))
        if kmax > 0.0 and np.isfinite(kmax):
            spacing[j] = min(spacing[j], GRID_PER_RADIUS / kmax)
        if on_table:
            near[j] = float(np.min(np.hypot(p[:, 0] - center[0], p[:, 1] - center[1])))
    if on_table:
        if float(near.min()) < CENTRE_FLOOR_MM:
            j = int(np.argmin(near))
            raise LimitError(
                f"segment {j} passes through the table centre (within {CENTRE_FLOOR_MM:g} mm): the table would have "
                "to turn through 180° at once; move the part off the centre (--table-center)"
            )
        spacing = np.minimum(spacing, np.maximum(GRID_PER_RADIUS * near, GRID_FLOOR_MM))
    return np.maximum(spacing, np.maximum(GRID_FLOOR_MM, lengths / 2e6))


def _grid(contour, corners: np.ndarray, step_mm: float, center: np.ndarray, on_table: bool) -> _Grid:
    """A grid per segment (``_segment_spacing``), points evaluated on their own segment (at a
    joint each side's end), pieces split at the corners, refined geometrically toward every
    piece end: there the profile starts from or comes to rest (or a corner's speed) in a
    distance far below the spacing, and a grid step's constant acceleration must not stretch
    that ramp over a whole step."""
    offsets = np.append(contour.segment_offsets, contour.length)
    lengths = np.diff(offsets)
    count = len(lengths)
    n = np.maximum(2, np.ceil(lengths / _segment_spacing(contour, step_mm, center, on_table)).astype(np.int64))
    seg = np.repeat(np.arange(count), n + 1)
    first = np.repeat(np.cumsum(n + 1) - (n + 1), n + 1)
    fraction = (np.arange(len(seg)) - first) / np.repeat(n, n + 1)
    local = fraction * lengths[seg]
    # pieces start at the contour's start and at corners, end at corners and the contour's end
    is_corner = np.isin(offsets[1:-1], corners)
    starts_piece = np.concatenate([[True], is_corner])
    ends_piece = np.concatenate([is_corner, [True]])
    halves = 0.5 ** np.arange(1, GRID_END_REFINEMENTS + 1)
    step = lengths / n
    extra_seg, extra_local = [seg], [local]
    for flag, at_end in ((starts_piece, False), (ends_piece, True)):
        which = np.flatnonzero(flag)
        d = (step[which, None] * halves[None, :]).reshape(-1)
        js = np.repeat(which, len(halves))
        extra_seg.append(js)
        extra_local.append(lengths[js] - d if at_end else d)
    seg = np.concatenate(extra_seg)
    local = np.concatenate(extra_local)
    order = np.lexsort((local, seg))
    seg, local = seg[order], local[order]
    keep = np.ones(len(seg), dtype=bool)
    keep[1:] = (seg[1:] != seg[:-1]) | (local[1:] > local[:-1])
    seg, local = seg[keep], local[keep]
    # every joint is there twice (end of one segment, start of the next): a smooth joint keeps
    # one point (the next segment's), a corner both (its two tangents)
    boundary = np.append(seg[1:] != seg[:-1], False)  # the last point of a segment before a joint
    corner_end = np.zeros(len(seg), dtype=bool)
    corner_end[boundary] = is_corner[seg[boundary]]
    keep = ~boundary | corner_end
    seg, local, corner_end = seg[keep], local[keep], corner_end[keep]
    s = offsets[seg] + local
    s[np.flatnonzero(corner_end)] = offsets[seg[corner_end] + 1]
    point, tangent, kappa = contour.frame_on(seg, local)
    ds = np.maximum(np.diff(s), 0.0)
    ds[corner_end[:-1]] = 0.0
    starts = np.concatenate([[0], np.flatnonzero(corner_end[:-1]) + 1, [len(s)]])
    return _Grid(s, seg, ds, starts, point - center, tangent, kappa)


def _derivatives(grid: _Grid, mode: str, phi_start: float):
    """dq/ds and d²q/ds² of the joints at the grid points, (M, J) each, and the curvature the
    kinematics cuts along the path there (for the chord estimate)."""
    p, t, k = grid.point, grid.tangent, grid.kappa
    n = np.column_stack([-t[:, 1], t[:, 0]])
    if mode in ("cartesian", "locked"):
        slope, curve = t, k[:, None] * n
        if mode == "locked":
            c, s = math.cos(phi_start), math.sin(phi_start)
            rot = np.array([[c, -s], [s, c]])
            slope, curve = slope @ rot.T, curve @ rot.T
            slope = np.column_stack([slope, np.zeros(len(p))])
            curve = np.column_stack([curve, np.zeros(len(p))])
        return slope, curve, np.zeros(len(p))
    r = np.hypot(p[:, 0], p[:, 1])
    r = np.maximum(r, 1e-300)
    dot = p[:, 0] * t[:, 0] + p[:, 1] * t[:, 1]
    cross = p[:, 0] * t[:, 1] - p[:, 1] * t[:, 0]
    dr = dot / r
    dtheta = cross / (r * r)
    pn = p[:, 0] * n[:, 0] + p[:, 1] * n[:, 1]
    d2r = (1.0 + k * pn) / r - dr * dr / r
    d2theta = k * dot / (r * r) - 2.0 * dtheta * dr / r
    sin_psi, cos_psi = cross / r, dot / r
    cut = (1.0 + cos_psi**2) * sin_psi / r
    if mode == "polar":
        return np.column_stack([dr, -dtheta]), np.column_stack([d2r, -d2theta]), cut
    # the redundant machine following the polar increments: X, Y carry the radius along a
    # fixed ray (the start point's direction turned by the start angle)
    beta = math.atan2(p[0, 1], p[0, 0]) + phi_start
    cb, sb = math.cos(beta), math.sin(beta)
    slope = np.column_stack([dr * cb, dr * sb, -dtheta])
    curve = np.column_stack([d2r * cb, d2r * sb, -d2theta])
    return slope, curve, cut


def _integral_bound(s, mismatch, h, tolerance, longest) -> np.ndarray:
    """The chord bound h (M,) raised where the curvature mismatch m = |κ − κ_cut| peaks far
    above its mean nearby (a cusp, as at the start of an involute, where the point estimate
    h²m/8 ≤ δ takes the peak for the whole interval): an interval of length h deviates
    from its chord by at most (h/4)·∫m over it (the chord's deflection under the load m; its
    Green's function is at most h/4), and every interval of length ≤ h through s_i lies in
    [s_i − h, s_i + h]; so the largest h of a geometric ladder (ratio √2, from the point
    estimate) whose (h/4)·∫m over that window is within δ bounds them too. Only where m at
    the point exceeds twice its mean over that window at the point estimate (elsewhere the
    window's bound is the weaker one). ∫m by the trapezoid rule on the grid."""
    m = np.where(np.isfinite(mismatch), mismatch, 0.0)
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (m[1:] + m[:-1]) * np.diff(s))])
    hp = np.minimum(h, longest)

    def integral(i, width):
        return np.interp(s[i] + width, s, cum) - np.interp(s[i] - width, s, cum)

    every = np.arange(len(s))
    span = np.minimum(s + hp, s[-1]) - np.maximum(s - hp, s[0])
    with np.errstate(divide="ignore", invalid="ignore"):
        peak = np.flatnonzero((hp < longest) & (span > 0) & (m * span > 2.0 * integral(every, hp)))
    out = h.copy()
    alive = np.ones(len(peak), dtype=bool)
    for k in range(1, 25):
        width = np.minimum(hp[peak] * 2.0 ** (0.5 * k), longest)
        alive &= 0.25 * width * integral(peak, width) <= tolerance
        out[peak] = np.where(alive, np.maximum(out[peak], width), out[peak])
    return out


# --------------------------------------------------------------------------- one profile


@dataclass
class _Bounds:
    """The planning bounds of one contour on the grid, lowered by the repairs."""

    chord_h: np.ndarray  # (M,) longest interval meeting the tolerance (estimate × repairs)
    scale: np.ndarray  # (M,) factor on x from velocity/acceleration repairs
    accel: np.ndarray  # (M,) factor on the acceleration limits from jerk repairs
    corner: np.ndarray  # (P-1,) factor on the corner x bounds


def _profile(grid, slope, curve, bounds, limits, period, cap, corner_x):
    """The TOPP-RA profile under the current bounds: x (M,), step codes (M,), times (M,)."""
    from ._kernels import schedule as kern

    vmax, amax = limits
    m = len(grid.s)
    chord_x = (np.maximum(bounds.chord_h, 0.0) / period) ** 2
    xcap = np.full(m, cap * cap)
    code = np.full(m, MAX_FEED, dtype=np.int64)
    tighter = chord_x < xcap
    xcap = np.where(tighter, chord_x, xcap)
    code[tighter] = CHORD
    with np.errstate(divide="ignore"):
        for j in range(slope.shape[1]):
            vx = (vmax[j] / np.abs(slope[:, j])) ** 2
            tighter = vx < xcap
            xcap = np.where(tighter, vx, xcap)
            code[tighter] = 2 + 3 * j
    xcap = xcap * bounds.scale
    # corners: the velocity jump at a corner's sample is the difference of its two intervals'
    # mean velocities, so the corner's speed bound holds one interval (its speed times T) to
    # either side
    ends = grid.piece[1:-1]
    if len(ends):
        cx = corner_x * bounds.corner
        reach = np.sqrt(cx) * period
        corner_s = grid.s[ends]
        lo = np.searchsorted(grid.s, corner_s - reach, side="left")
        hi = np.searchsorted(grid.s, corner_s + reach, side="right")
        points, owner = _ranges(lo, hi)
        cap_here = np.full(m, np.inf)
        np.minimum.at(cap_here, points, cx[owner])
        lower = cap_here < xcap
        xcap = np.where(lower, cap_here, xcap)
    xcap = np.maximum(xcap, MIN_SPEED_MM_S**2)
    xcap[0] = 0.0
    xcap[-1] = 0.0
    controllable = np.empty(m)
    kcode = np.empty(m, dtype=np.int64)
    accel = np.ascontiguousarray(bounds.accel[:, None] * amax[None, :])
    kern.backward(grid.ds, slope, curve, accel, xcap, code, controllable, kcode)
    x = np.empty(m)
    step_code = np.empty(m, dtype=np.int64)
    kern.forward(grid.ds, slope, curve, accel, xcap, code, controllable, kcode, x, step_code)
    times = np.empty(m)
    kern.step_times(grid.ds, x, times)
    return x, step_code, times, xcap


def _corner_bounds(grid, slope, limits, period) -> np.ndarray:
    """x bound at each corner: every joint's velocity jump v·|Δ(dq/ds)| ≤ CORNER_SHARE·A·T
    (with a sample on the corner, (q_{k+1} − 2q_k + q_{k−1})/T² is that jump over T)."""
    _, amax = limits
    ends = grid.piece[1:-1]
    if not len(ends):
        return np.empty(0)
    jump = np.abs(slope[ends] - slope[ends - 1])  # (P-1, J)
    with np.errstate(divide="ignore"):
        v = np.min(np.where(jump > 0, CORNER_SHARE * amax * period / np.where(jump > 0, jump, 1.0), np.inf), axis=1)
    return v * v


def _samples(grid, x, times, period) -> np.ndarray:
    """Sample arc lengths: each piece's duration rounded up to whole periods, its profile
    slowed uniformly to fit (a sample on every corner). (N+1,)"""
    from ._kernels import schedule as kern

    out = [grid.s[:1]]
    for lo, hi in zip(grid.piece[:-1], grid.piece[1:]):
        duration = times[hi - 1] - times[lo]
        if not np.isfinite(duration):
            raise LimitError("the feed schedule stops inside a contour (a limit of zero speed)")
        n = max(1, int(math.ceil(duration / period * (1.0 - 1e-9))))
        query = times[lo] + np.arange(1, n + 1) * (duration / n)
        s = np.empty(n)
        kern.sample(grid.s, grid.ds, x, times, lo, hi - 1, query, s)
        s[-1] = grid.s[hi - 1]
        out.append(s)
    s = np.concatenate(out)
    return np.maximum.accumulate(s)


# --------------------------------------------------------------------------- verification


def _evaluate(contour, s, mode, center, phi_start):
    """Table points, increments, joints and exact chord errors of samples ``s``."""
    from .fixed_increments import fixed_increments_errors
    from .kinematics import kinematics_for

    fixed = "cartesian" if mode in ("cartesian", "locked") else "polar"
    table_points, alpha, errors = fixed_increments_errors(contour, s, kinematics_for(fixed), center)
    if mode in ("cartesian", "polar"):
        joints = kinematics_for(mode).inverse(table_points, alpha, center)
    else:
        joints = kinematics_for("redundant").inverse(table_points, alpha, center, start_angle_rad=phi_start)
    return table_points, alpha, joints, errors


def _misses(joints, errors, limits, jerks, period, tolerance):
    """Per interval / sample ratios of value to limit over 1, as (kind, joint, index, ratio)
    arrays: kind 0 chord (interval), 1 velocity (interval), 2 acceleration (sample), 3 jerk."""
    vmax, amax = limits
    v = np.diff(joints, axis=0) / period  # (N, J)
    zero = np.zeros((1, joints.shape[1]))
    a = np.diff(np.vstack([zero, v, zero]), axis=0) / period  # (N+1, J), samples 0..N
    out = []
    over = errors > tolerance
    out.append((np.zeros(over.sum(), int), np.zeros(over.sum(), int), np.flatnonzero(over), errors[over] / tolerance))
    for j in range(joints.shape[1]):
        for kind, value, limit in ((1, v[:, j], vmax[j]), (2, a[:, j], amax[j])):
            ratio = np.abs(value) / limit
            bad = np.flatnonzero(ratio > 1.0 + LIMIT_ROUNDING)
            out.append((np.full(len(bad), kind), np.full(len(bad), j), bad, ratio[bad]))
        if jerks[j] is not None:
            jerk = np.diff(np.vstack([zero, a, zero]), axis=0) / period  # (N+2, J)
            ratio = np.abs(jerk[:, j]) / jerks[j]
            bad = np.flatnonzero(ratio > 1.0 + LIMIT_ROUNDING)
            out.append((np.full(len(bad), 3), np.full(len(bad), j), bad, ratio[bad]))
    kind, joint, index, ratio = (np.concatenate([o[i] for o in out]) for i in range(4))
    return kind, joint, index, ratio


def _repair(grid, bounds, s, kind, index, ratio):
    """Lower the bounds around every miss by its measured ratio: the chord bound by its square
    root (the error grows with the square of the interval), x by the velocity ratio squared,
    x and the planned acceleration by the acceleration ratio, the planned acceleration by the
    jerk ratio; a corner in the range by the square (its velocity jump goes with √x). Each
    range reaches one interval beyond the miss on each side: the samples move when the profile
    is planned again."""
    n = len(s) - 1
    k = index
    lo = np.select([kind == 0, kind == 1, kind == 2], [s[k.clip(0, n)], s[k.clip(0, n)], s[np.maximum(k - 1, 0)]], s[np.maximum(k - 2, 0)])
    hi = np.select([kind == 0, kind == 1], [s[np.minimum(k + 1, n)], s[np.minimum(k + 1, n)]], s[np.minimum(k + 1, n)])
    width = hi - lo
    a = np.maximum(np.searchsorted(grid.s, lo - width, side="left") - 1, 0)
    b = np.minimum(np.searchsorted(grid.s, hi + width, side="right") + 1, len(grid.s))
    points, owner = _ranges(a, b)
    r = ratio[owner]
    kd = kind[owner]
    m = len(grid.s)
    chord = np.ones(m)
    np.minimum.at(chord, points[kd == 0], CHORD_REPAIR_FACTOR / np.sqrt(r[kd == 0]))
    scale = np.ones(m)
    np.minimum.at(scale, points[kd == 1], REPAIR_FACTOR / r[kd == 1] ** 2)
    np.minimum.at(scale, points[kd == 2], REPAIR_FACTOR / r[kd == 2])
    accel = np.ones(m)
    np.minimum.at(accel, points[kd >= 2], REPAIR_FACTOR / r[kd >= 2])
    bounds.chord_h *= chord
    bounds.scale *= scale
    bounds.accel *= accel
    corners = grid.piece[1:-1]
    if len(corners):
        # a corner inside a limit's range (not the chord's): the square of its ratio
        limit = kind != 0
        c_lo = np.searchsorted(corners, a[limit], side="right")
        c_hi = np.searchsorted(corners, b[limit], side="left")
        hits, who = _ranges(c_lo, c_hi)
        factor = np.ones(len(corners))
        np.minimum.at(factor, hits, (REPAIR_FACTOR / ratio[limit][who]) ** 2)
        bounds.corner *= factor


def _interval_codes(grid, step_code, s) -> np.ndarray:
    """What binds each interval: the code at the grid step holding its midpoint."""
    mid = 0.5 * (s[:-1] + s[1:])
    i = np.clip(np.searchsorted(grid.s, mid, side="right") - 1, 0, len(grid.s) - 1)
    return step_code[i].astype(np.int8)


def _ranges(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The indices of the ranges [lo_i, hi_i) concatenated, and the range of each."""
    count = np.maximum(hi - lo, 0)
    owner = np.repeat(np.arange(len(lo)), count)
    index = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count) + lo[owner]
    return index, owner


#: The joints each way of moving plans (the redundant machine's table locked or following the
#: polar increments).
_MODE_JOINTS = {"cartesian": ("X", "Y"), "polar": ("X", "C"), "locked": ("X", "Y", "C"), "polar-increments": ("X", "Y", "C")}


class _Planner:
    """One contour on one way of moving: its grid and bounds, the profile, the verification."""

    def __init__(self, contour, machine, mode, center, tolerance, cap, phi_start, jerk_safe=False):
        from ._kernels import schedule as kern

        self.contour, self.mode, self.center, self.tolerance, self.cap, self.phi_start = contour, mode, center, tolerance, cap, phi_start
        self.machine = machine
        self.period = period = machine.sampling_period_s
        axes = [machine.axes[name] for name in _MODE_JOINTS[mode]]
        self.vmax = np.array([a.max_velocity for a in axes])
        self.amax = np.array([a.max_acceleration for a in axes])
        self.jerks = [getattr(a, "max_jerk", None) for a in axes]
        # jerk-safe: every joint with a jerk limit J has its acceleration planned and checked
        # at J·T/2, so that every |a_k| ≤ J·T/2 and, from rest to rest, every jerk
        # |a_k − a_{k−1}|/T ≤ J (what the repairs alone cannot promise; see ``run``)
        self.jerk_safe = jerk_safe
        self.jerk_bound = np.array([j is not None and j * period / 2.0 < a for j, a in zip(self.jerks, self.amax)])
        if jerk_safe:
            self.amax = np.array([min(a, j * period / 2.0) if j is not None else a for j, a in zip(self.jerks, self.amax)])
        self.fallback = None
        self.plan_limits = (self.vmax * LIMIT_MARGIN, self.amax * LIMIT_MARGIN)
        on_table = mode in ("polar", "polar-increments")
        self.grid = grid = _grid(contour, _corners(contour), cap * period, center, on_table)
        if on_table:
            r = np.hypot(grid.point[:, 0], grid.point[:, 1])
            if float(r.min()) < CENTRE_FLOOR_MM:
                where = float(grid.s[int(np.argmin(r))])
                raise LimitError(
                    f"the path passes through the table centre (within {CENTRE_FLOOR_MM:g} mm, at s = {where:.6g} mm): "
                    "the table would have to turn through 180° at once; move the part off the centre (--table-center)"
                )
        self.slope, self.curve, cut = _derivatives(grid, mode, phi_start)
        mismatch = np.abs(grid.kappa - cut)
        with np.errstate(divide="ignore"):
            h = np.where(mismatch > 0, np.sqrt(8.0 * CHORD_MARGIN * tolerance / np.where(mismatch > 0, mismatch, 1.0)), np.inf)
        h = _integral_bound(grid.s, mismatch, h, CHORD_MARGIN * tolerance, cap * period)
        h = np.minimum(h, cap * period)
        # an interval through a point may reach a tighter place nearby: the bound is the least
        # H an interval of that length could touch
        spread = np.zeros(len(h))
        step = np.diff(grid.s)
        spread[:-1] = step
        spread[1:] = np.maximum(spread[1:], step)
        chord_h = np.empty_like(h)
        kern.reach_min(grid.s, h, spread, chord_h)
        m = len(grid.s)
        self.bounds = _Bounds(chord_h, np.ones(m), np.ones(m), np.ones(max(len(grid.piece) - 2, 0)))
        self.corner_x = _corner_bounds(grid, self.slope, self.plan_limits, period)
        self.samples()

    def samples(self) -> np.ndarray:
        """Plan the profile under the current bounds and sample it (no chord error yet)."""
        self.x, self.step_code, times, self.xcap = _profile(
            self.grid, self.slope, self.curve, self.bounds, self.plan_limits, self.period, self.cap, self.corner_x
        )
        self.s = _samples(self.grid, self.x, times, self.period)
        return self.s

    def run(self) -> ContourSchedule:
        """Verify, repair and plan again until nothing misses (or MAX_REPAIRS rounds).

        A jerk limit is third order, beyond the profile's velocity and acceleration
        constraints: the repairs lower the planned acceleration around a jerk miss, which
        usually suffices. Where jerk misses remain after the last round, the contour is
        planned again jerk-safe (its accelerations at J·T/2, see ``__init__``), which
        bounds every jerk by construction; that schedule is kept when it misses less
        (``self.fallback`` is then its planner)."""
        repairs = 0
        while True:
            s = self.s
            table_points, alpha, joints, errors = _evaluate(self.contour, s, self.mode, self.center, self.phi_start)
            kind, _, index, ratio = _misses(joints, errors, (self.vmax, self.amax), self.jerks, self.period, self.tolerance)
            if len(index) == 0 or repairs >= MAX_REPAIRS:
                break
            _repair(self.grid, self.bounds, s, kind, index, ratio)
            repairs += 1
            self.samples()
        codes = _interval_codes(self.grid, self.step_code, s)
        if self.jerk_safe and self.jerk_bound.any():
            # what binds a jerk-limited joint's acceleration here is its jerk limit
            for j in np.flatnonzero(self.jerk_bound):
                codes[codes == 3 + 3 * j] = 4 + 3 * j
        mode_name = "" if self.mode in ("cartesian", "polar") else self.mode
        result = ContourSchedule(
            s, alpha, table_points, joints, errors, codes, mode_name, repairs, len(index), self.grid.s, np.sqrt(self.xcap)
        )
        if len(index) and not self.jerk_safe and np.any(kind == 3):
            safe = _Planner(self.contour, self.machine, self.mode, self.center, self.tolerance, self.cap, self.phi_start, jerk_safe=True)
            other = safe.run()
            if other.misses < result.misses:
                self.fallback = safe
                return other
        return result


class _FreeSearch:
    """The redundancy search of single intervals (C velocity and the gantry's move per period,
    no coupling), remembered: an interval searched before (the same start and end, bit for
    bit) is not searched again. A round that lowers or lengthens the bounds moves the samples
    of the pieces it touches only (pieces join at corners, where the speed is bounded), so
    after the first round most of a contour is found here."""

    def __init__(self, contour, center, limit_rad, tolerance, xy_step_mm):
        self.contour, self.center, self.limit, self.tolerance, self.xy_step = contour, center, limit_rad, tolerance, xy_step_mm
        self.starts = self.ends = self.alpha = self.error = np.empty(0)
        self.searched = 0

    def run(self, starts: np.ndarray, ends: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(α, exact chord error) of the intervals [starts_k, ends_k], (n,) each."""
        from .chord import ChordEvaluator
        from .kinematics import resolve_redundancy

        n = len(starts)
        alpha, error = np.empty(n), np.empty(n)
        hit = np.zeros(n, dtype=bool)
        where = np.zeros(n, dtype=np.int64)
        if len(self.starts):
            where = np.minimum(np.searchsorted(self.starts, starts), len(self.starts) - 1)
            hit = (self.starts[where] == starts) & (self.ends[where] == ends)
        alpha[hit], error[hit] = self.alpha[where[hit]], self.error[where[hit]]
        miss = np.flatnonzero(~hit)
        if len(miss):
            result = resolve_redundancy(
                ChordEvaluator(self.contour, starts[miss], self.center, ends=ends[miss]), max_alpha_rad=self.limit,
                objective="min-error", tolerance_mm=self.tolerance, max_xy_step_mm=self.xy_step,
            )
            alpha[miss], error[miss] = result.alpha_rad, result.chord_error_mm
            self.searched += len(miss)
            # remembered: this round's intervals and the previous rounds' (at most a few times
            # the contour), sorted by start
            keep = slice(None) if len(self.starts) + len(miss) <= SEARCH_REMEMBER * n else slice(0, 0)
            s0 = np.concatenate([self.starts[keep], starts[miss]])
            order = np.argsort(s0, kind="stable")
            self.starts = s0[order]
            self.ends = np.concatenate([self.ends[keep], ends[miss]])[order]
            self.alpha = np.concatenate([self.alpha[keep], alpha[miss]])[order]
            self.error = np.concatenate([self.error[keep], error[miss]])[order]
        return alpha, error


def _couple_windows(contour, s, center, free, free_error, limit_rad, step_rad, xy_step_mm, memo=None):
    """Increments meeting the C-acceleration coupling |α_{k+1} − α_k| ≤ step (from rest to
    rest) near ``free`` (the single intervals' optima, whose exact chord errors are
    ``free_error``), and their exact chord errors: (α, error), (n,) each. Only where a step
    of ``free`` breaks the coupling are the increments changed, by dynamic programming
    (``_kernels.schedule.couple_window``; the costs of ``couple_increments``, the sampled
    deviations) on a window around each such step, its neighbours kept, over the levels of
    ``couple_increments``'s grid within a step of the window's free increments and its
    neighbours', and the free ones. A window that cannot join its neighbours is widened
    (twice as wide, WINDOW_TRIES times in all); then the whole contour is coupled as one
    (``couple_increments``). ``memo`` (a dict) remembers the windows coupled, by their
    samples and neighbours."""
    from ._kernels import schedule as kern
    from .chord import ChordEvaluator
    from .kinematics.redundant import STEP_SLACK, _coupling_levels, _sampled_grid, couple_increments

    n = len(free)
    reach = step_rad * (1.0 + STEP_SLACK)
    alpha, errors = free.copy(), free_error.copy()
    steps = np.abs(np.diff(np.concatenate([[0.0], free, [0.0]])))  # step j: intervals j-1 → j
    bad = np.flatnonzero(steps > reach)
    if not len(bad):
        return alpha, errors
    levels = _coupling_levels(limit_rad, step_rad)
    # a step of d spreads over about d/step intervals: so many (and two more) each side
    margin = np.ceil(steps[bad] / step_rad).astype(np.int64) + 2
    for _ in range(WINDOW_TRIES):
        lo = np.clip(bad - margin, 0, n)
        hi = np.clip(bad + margin, 0, n)
        order = np.argsort(lo, kind="stable")
        lo, hi = lo[order], hi[order]
        # merge the windows that overlap or touch (a window's neighbours must be final)
        start = np.concatenate([[True], lo[1:] > np.maximum.accumulate(hi)[:-1]])
        hi = np.maximum.reduceat(hi, np.flatnonzero(start))
        lo = lo[start]
        before = np.where(lo > 0, alpha[np.maximum(lo - 1, 0)], 0.0)
        after = np.where(hi < n, alpha[np.minimum(hi, n - 1)], 0.0)
        todo = []
        for w, (a, b, x, y) in enumerate(zip(lo.tolist(), hi.tolist(), before.tolist(), after.tolist())):
            seen = memo.get((s[a], b - a, x, y)) if memo is not None else None
            if seen is not None and np.array_equal(seen[0], s[a:b + 1]):
                alpha[a:b], errors[a:b] = seen[1], seen[2]
            else:
                todo.append(w)
        failed = []
        todo = np.array(todo, dtype=np.int64)
        if len(todo):
            # each window's levels: those within a step of its free increments and neighbours'
            low = np.minimum(np.array([free[a:b].min() for a, b in zip(lo[todo], hi[todo])]), np.minimum(before[todo], after[todo]))
            high = np.maximum(np.array([free[a:b].max() for a, b in zip(lo[todo], hi[todo])]), np.maximum(before[todo], after[todo]))
            i0 = np.searchsorted(levels, low - step_rad, side="left")
            i1 = np.maximum(np.searchsorted(levels, high + step_rad, side="right"), i0 + 1)
            count = i1 - i0
            bucket = np.maximum(2, np.ceil(np.log2(count))).astype(np.int64)  # windows grouped by 2^bucket levels
            for size in np.unique(bucket):
                ws = todo[bucket == size]
                wi = np.flatnonzero(bucket == size)
                rows = 1 << int(size)
                index, owner = _ranges(lo[ws], hi[ws])
                pick = i0[wi][owner][None, :] + np.minimum(np.arange(rows)[:, None], count[wi][owner][None, :] - 1)
                pick = np.minimum(pick, len(levels) - 1)
                cands = np.vstack([levels[pick], free[index][None, :]])
                sub = ChordEvaluator(contour, s[index], center, ends=s[index + 1])
                costs = _sampled_grid(sub, cands, xy_step_mm)
                first = np.concatenate([[0], np.cumsum(hi[ws] - lo[ws])])
                total, new_total = np.empty(len(cands)), np.empty(len(cands))
                back = np.empty((int(np.max(hi[ws] - lo[ws])), len(cands)), dtype=np.int64)
                done = []
                for i, w in enumerate(ws.tolist()):
                    a, b = int(lo[w]), int(hi[w])
                    x = alpha[a - 1] if a > 0 else 0.0  # as ``before``, unless a widened window overlaps
                    y = alpha[b] if b < n else 0.0
                    out = np.empty(b - a)
                    part = slice(first[i], first[i + 1])
                    if kern.couple_window(np.ascontiguousarray(cands[:, part]), np.ascontiguousarray(costs[:, part]), x, y, reach,
                                          total, new_total, back, out):
                        alpha[a:b] = out
                        done.append((a, b, x, y))
                    else:
                        failed.append(w)
                errors[index] = sub.errors(alpha[index])  # the exact errors of the chosen increments
                for a, b, x, y in done:
                    if memo is not None and len(memo) < SEARCH_REMEMBER * n:
                        memo[(s[a], b - a, x, y)] = (s[a:b + 1].copy(), alpha[a:b].copy(), errors[a:b].copy())
        if not failed:
            return alpha, errors
        # the failed windows, twice as wide about their middles
        failed = np.array(failed)
        bad = (lo[failed] + hi[failed]) // 2
        margin = 2 * ((hi[failed] - lo[failed]) // 2 + 1)
    evaluator = ChordEvaluator(contour, s, center)
    alpha = couple_increments(evaluator, free, limit_rad, step_rad, xy_step_mm)
    return alpha, evaluator.errors(alpha)


def _lengthen(planner, s, pick, room, gain) -> None:
    """Lengthen the chord bound where the table leaves room below δ: over every grid step an
    interval of ``pick`` (indices into the samples s) in ``room`` spans, to its length times
    its ``gain``; between such intervals (when ``pick`` is a selection), to the shorter of
    the two targets around, none where either has no room."""
    grid = planner.grid.s
    steps = s[pick + 1] - s[pick]
    target = np.where(room, steps * gain, 0.0)
    a = np.searchsorted(grid, s[pick], side="left")
    b = np.searchsorted(grid, s[pick + 1], side="right")
    points, owner = _ranges(a, b)
    bound = np.zeros(len(grid))
    np.maximum.at(bound, points, target[owner])
    if len(pick) < len(s) - 1 and len(pick) > 1:
        mid = 0.5 * (s[pick] + s[pick + 1])
        j = np.clip(np.searchsorted(mid, grid), 1, len(mid) - 1)
        between = np.minimum(target[j - 1], target[j])
        bound = np.maximum(bound, between)
    planner.bounds.chord_h = np.maximum(planner.bounds.chord_h, bound)


def _searched(planner: "_Planner", base: ContourSchedule, machine) -> ContourSchedule:
    """The redundant machine choosing its table increments with the feeds: from ``base`` (a
    verified schedule of the locked table), the redundancy search of single intervals
    (``_FreeSearch``: C velocity, the gantry's move per period) estimates on an even
    selection of its intervals where the table lowers the chord error below δ; there the
    chord bound is lengthened (by the fourth root of the room: the optimised error grows
    faster than the chord's square law, at most SEARCH_STEP a round) and the profile planned
    again. Each round searches the intervals not searched before, couples the increments
    around the steps that break the C acceleration (``_couple_windows``), and is verified
    whole: the exact chord errors of the chosen increments on the whole contour, every joint
    (XY included) from rest to rest. A miss lowers the bounds as in ``_Planner.run`` (a chord
    miss to at most the last verified round's bound there); a verified round is lengthened
    again where room is left, while the rounds promise SEARCH_MIN_GAIN and have searched at
    most SEARCH_BUDGET times the contour. The fastest verified round is kept."""
    from .kinematics import kinematics_for

    period = planner.period
    c_axis = machine.axes["C"]
    limit = c_axis.max_velocity * LIMIT_MARGIN * period
    step = planner.amax[2] * LIMIT_MARGIN * period * period  # C's (at J·T/2 when jerk-safe)
    xy_step = min(machine.axes["X"].max_velocity, machine.axes["Y"].max_velocity) * period
    redundant = kinematics_for("redundant")
    contour, center, tolerance = planner.contour, planner.center, planner.tolerance
    best = base
    s = base.s_mm
    n = len(s) - 1
    if n > SEARCH_MAX_INTERVALS:
        return base  # the rounds hold the whole contour: their memory is bounded here
    search = _FreeSearch(contour, center, limit, tolerance, xy_step)
    memo = {}
    pick = np.unique(np.linspace(0, n - 1, min(n, SEARCH_ESTIMATE_INTERVALS)).astype(np.int64))
    free = search.run(s[pick], s[pick + 1])[1]
    codes = _interval_codes(planner.grid, planner.step_code, s)[pick]
    room = (codes == CHORD) & (free < SEARCH_BELOW * tolerance)
    gain = np.clip((SEARCH_TARGET * tolerance / np.maximum(free, 1e-300)) ** 0.25, 1.0, SEARCH_STEP)
    if np.sum(np.where(room, 1.0 - 1.0 / gain, 0.0)) < SEARCH_MIN_GAIN * len(free):
        return base  # where the single intervals leave no room below δ, the coupled ones cannot
    verified_h = planner.bounds.chord_h.copy()
    _lengthen(planner, s, pick, room, gain)
    budget = SEARCH_BUDGET * n + SEARCH_BUDGET_FLOOR
    lengthened, missed, missing, fewest = 1, 0, 0, math.inf
    s = planner.samples()
    while True:
        free_alpha, free_error = search.run(s[:-1], s[1:])
        # every round verified whole: the exact chord error of every interval's increment
        alpha, errors = _couple_windows(contour, s, center, free_alpha, free_error, limit, step, xy_step, memo)
        table_points = contour.point(s) - center
        joints = redundant.inverse(table_points, alpha, center, start_angle_rad=planner.phi_start)
        kind, _, index, ratio = _misses(joints, errors, (planner.vmax, planner.amax), planner.jerks, period, tolerance)
        codes = _interval_codes(planner.grid, planner.step_code, s)
        if len(index):
            # stop after SEARCH_MISSES missing rounds in a row that do not miss less often
            missed = missed + 1 if len(index) >= fewest else 0
            fewest = min(fewest, len(index))
            missing += 1
            if missed >= SEARCH_MISSES or missing > MAX_REPAIRS:
                break
            chord = kind == 0
            if chord.any():
                # a chord miss: the bound there goes back to (at most) the last verified round's
                k = index[chord]
                width = s[k + 1] - s[k]
                a = np.maximum(np.searchsorted(planner.grid.s, s[k] - width, side="left") - 1, 0)
                b = np.minimum(np.searchsorted(planner.grid.s, s[k + 1] + width, side="right") + 1, len(planner.grid.s))
                points, owner = _ranges(a, b)
                h = planner.bounds.chord_h
                h[points] = np.minimum(h[points], verified_h[points])
            _repair(planner.grid, planner.bounds, s, kind, index, ratio)
        else:
            missed, fewest = 0, math.inf
            if len(s) < len(best.s_mm):
                best = ContourSchedule(
                    s, alpha, table_points, joints, errors, codes, "searched", best.repairs, 0, planner.grid.s, np.sqrt(planner.xcap)
                )
            verified_h = planner.bounds.chord_h.copy()
            room = (codes == CHORD) & (errors < SEARCH_BELOW * tolerance)
            gain = np.clip((SEARCH_TARGET * tolerance / np.maximum(errors, 1e-300)) ** 0.25, 1.0, SEARCH_STEP)
            if np.sum(np.where(room, 1.0 - 1.0 / gain, 0.0)) < SEARCH_MIN_GAIN * len(errors):
                break
            if lengthened >= SEARCH_ROUNDS or search.searched + int(room.sum()) > budget:
                break  # (a lengthening round searches about the intervals with room again)
            _lengthen(planner, s, np.arange(len(s) - 1), room, gain)
            lengthened += 1
        s = planner.samples()
    return best


def schedule_contour(contour, machine, center, tolerance_mm: float, cap_mm_s: float, phi_start: float = 0.0) -> ContourSchedule:
    """The feed schedule of one contour on ``machine`` (see the module).

    center : (2,) table centre, part coordinates; tolerance_mm : chord tolerance δ;
    cap_mm_s : the feed cap; phi_start : the table angle at the contour's start (redundant).

    The redundant machine plans both ways of moving its table (the locked table and the polar
    increments), verifies the one whose first profile is shorter and keeps it when it verifies
    no longer than the other's first profile; otherwise it verifies the other too and keeps the
    faster verified one (the locked table when neither verifies); from a verified locked table it
    searches the increments with the feeds (``_searched``).
    """
    center = np.asarray(center, dtype=np.float64)
    if machine.kinematics != "redundant":
        return _Planner(contour, machine, machine.kinematics, center, tolerance_mm, cap_mm_s, phi_start).run()
    def planner(mode):
        return _Planner(contour, machine, mode, center, tolerance_mm, cap_mm_s, phi_start)

    # one way of moving at a time in memory: the other's first profile is kept as its count
    # (none through the table centre, which only the locked table can cross)
    try:
        polar_count = len(planner("polar-increments").s)
    except LimitError:
        polar_count = math.inf
    locked = planner("locked")
    if len(locked.s) > polar_count:  # the polar increments' first profile is the shorter
        del locked
        polar = planner("polar-increments")
        first = polar.run()
        if first.misses == 0:
            return first
        del polar
        locked = planner("locked")
    chosen = locked.run()
    if chosen.misses == 0 and len(chosen.s_mm) > polar_count:
        del locked
        other = planner("polar-increments").run()
        if other.misses == 0 and len(other.s_mm) < len(chosen.s_mm):
            return other
        locked = planner("locked")
        chosen = locked.run()
    if chosen.misses == 0:
        return _searched(locked.fallback or locked, chosen, machine)
    return chosen
