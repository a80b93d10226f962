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
desired one, e ≈ h²|κ − κ_cut|/8 (Sun 2006), then corrected by the exact chord errors. The
speed at a corner is bounded so the velocity jump of every joint is at most half its
acceleration limit times T. (3) A backward pass (the controllable sets) and a forward pass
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
takes the faster schedule that meets every limit: never slower than the cartesian machine.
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
CHORD_MARGIN = 0.9
#: Velocity, acceleration and jerk limits are planned at this fraction of the machine's.
LIMIT_MARGIN = 0.995
#: Share of a joint's acceleration limit (times T) that its velocity jump at a corner may take.
CORNER_SHARE = 0.5
#: Rounds that lengthen the chord bound where the verified errors leave room below δ ...
MAX_POLISH = 4
#: ... toward this fraction of δ, by at most this factor per round.
POLISH_TARGET = 0.99
POLISH_STEP = 1.5
#: Rounds of verification and repair.
MAX_REPAIRS = 12
#: A repaired bound is lowered by the measured ratio times this (chord: the square root of it).
REPAIR_FACTOR = 0.97
CHORD_REPAIR_FACTOR = 0.995
#: Slowest speed the grid is planned at (mm/s): a path through the centre of a polar table.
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


def _grid(contour, corners: np.ndarray, step_mm: float, center: np.ndarray, on_table: bool) -> _Grid:
    """A grid per segment (spacing ≤ step/GRID_PER_STEP, ≤ GRID_PER_RADIUS of the radius of
    curvature and, on a table, of the distance from its centre), points evaluated on their own
    segment (at a joint each side's end), pieces split at the corners."""
    offsets = np.append(contour.segment_offsets, contour.length)
    base = step_mm / GRID_PER_STEP
    grids, segs = [], []
    for j, seg in enumerate(contour.segments):
        length = offsets[j + 1] - offsets[j]
        probe = np.linspace(0.0, length, max(3, min(2000, int(math.ceil(length / base)) + 1)))
        p, _, k = seg.frame(probe)
        spacing = base
        kmax = float(np.max(np.abs(k))) if len(k) else 0.0
        if kmax > 0.0 and np.isfinite(kmax):
            spacing = min(spacing, GRID_PER_RADIUS / kmax)
        if on_table:
            rmin = float(np.min(np.hypot(p[:, 0] - center[0], p[:, 1] - center[1])))
            spacing = min(spacing, max(GRID_PER_RADIUS * rmin, GRID_FLOOR_MM))
        spacing = max(spacing, GRID_FLOOR_MM, length / 2e6)
        n = max(2, int(math.ceil(length / spacing)))
        local = np.linspace(0.0, length, n + 1)
        # at a piece's ends the profile starts from or comes to rest (or a corner's speed) in
        # a distance far below the spacing: a geometric refinement there keeps the constant
        # acceleration of each grid step from stretching the ramp over a whole step
        refine = (length / n) * 0.5 ** np.arange(1, GRID_END_REFINEMENTS + 1)
        extra = []
        if j == 0 or np.isin(offsets[j], corners):
            extra.append(refine)
        if j == len(contour.segments) - 1 or np.isin(offsets[j + 1], corners):
            extra.append(length - refine)
        if extra:
            local = np.unique(np.concatenate([local] + extra))
        grids.append(offsets[j] + local)
        segs.append(np.full(len(local), j))
    s = np.concatenate(grids)
    segment = np.concatenate(segs)
    # every joint is there twice (end of one segment, start of the next): a smooth joint keeps
    # one point (the next segment's), a corner both (its two tangents)
    joint_s = offsets[1:-1]
    is_corner = np.zeros(len(s), dtype=bool)
    if len(corners):
        is_corner = np.isin(s, corners) & np.append(segment[1:] != segment[:-1], False)
    duplicate = np.append(segment[1:] != segment[:-1], False) & ~is_corner
    keep = ~duplicate
    s, segment, is_corner = s[keep], segment[keep], is_corner[keep]
    del joint_s
    point, tangent, kappa = contour.frame(s, segment)
    ds = np.diff(s)
    ds[is_corner[:-1]] = 0.0
    ds = np.maximum(ds, 0.0)
    starts = np.concatenate([[0], np.flatnonzero(is_corner[:-1]) + 1, [len(s)]])
    return _Grid(s, segment, ds, starts, point - center, tangent, kappa)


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


# --------------------------------------------------------------------------- one profile


@dataclass
class _Bounds:
    """The planning bounds of one contour on the grid, lowered by the repairs."""

    chord_h: np.ndarray  # (M,) longest interval meeting the tolerance (estimate × repairs)
    scale: np.ndarray  # (M,) factor on x from velocity/acceleration/jerk repairs
    corner: np.ndarray  # (P-1,) factor on the corner x bounds


def _profile(grid, slope, curve, bounds, limits, period, cap, corner_x):
    """The TOPP-RA profile under the current bounds: x (M,), step codes (M,), times (M,)."""
    from . import _schedule_kernels as kern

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
    # corners: both grid points of each (the end of one piece, the start of the next)
    ends = grid.piece[1:-1]
    if len(ends):
        cx = corner_x * bounds.corner
        for side in (ends - 1, ends):
            lower = cx < xcap[side]
            xcap[side] = np.where(lower, cx, xcap[side])
    xcap = np.maximum(xcap, MIN_SPEED_MM_S**2)
    xcap[0] = 0.0
    xcap[-1] = 0.0
    controllable = np.empty(m)
    kcode = np.empty(m, dtype=np.int64)
    kern.backward(grid.ds, slope, curve, amax, xcap, code, controllable, kcode)
    x = np.empty(m)
    step_code = np.empty(m, dtype=np.int64)
    kern.forward(grid.ds, slope, curve, amax, xcap, code, controllable, kcode, x, step_code)
    times = np.empty(m)
    kern.step_times(grid.ds, x, times)
    return x, step_code, times, xcap


def _corner_bounds(grid, slope, limits, period) -> np.ndarray:
    """x bound at each corner: every joint's velocity jump v·|Δ(dq/ds)| ≤ CORNER_SHARE·A·T."""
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
    from . import _schedule_kernels as kern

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
    from .kinematics import kinematics_for
    from .pipeline import fixed_increments_errors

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
            bad = np.flatnonzero(ratio > 1.0)
            out.append((np.full(len(bad), kind), np.full(len(bad), j), bad, ratio[bad]))
        if jerks[j] is not None:
            jerk = np.diff(np.vstack([zero, a, zero]), axis=0) / period  # (N+2, J)
            ratio = np.abs(jerk[:, j]) / jerks[j]
            bad = np.flatnonzero(ratio > 1.0)
            out.append((np.full(len(bad), 3), np.full(len(bad), j), bad, ratio[bad]))
    kind, joint, index, ratio = (np.concatenate([o[i] for o in out]) for i in range(4))
    return kind, joint, index, ratio


def _repair(grid, bounds, s, kind, index, ratio):
    """Lower the bounds around every miss by its measured ratio (chord: the square root, the
    error growing with the square of the interval; velocity: squared on x; acceleration: on
    x; jerk: to the 2/3)."""
    n = len(s) - 1
    for kd, k, r in zip(kind, index, ratio):
        if kd == 0:  # interval k
            lo, hi = s[k], s[k + 1]
        elif kd == 1:
            lo, hi = s[k], s[min(k + 1, n)]
        elif kd == 2:  # sample k, between intervals k-1 and k
            lo, hi = s[max(k - 1, 0)], s[min(k + 1, n)]
        else:  # jerk index k: samples k-1, k around it
            lo, hi = s[max(k - 2, 0)], s[min(k + 1, n)]
        a = np.searchsorted(grid.s, lo, side="left")
        b = np.searchsorted(grid.s, hi, side="right")
        a, b = max(a - 1, 0), min(b + 1, len(grid.s))
        if kd == 0:
            bounds.chord_h[a:b] *= CHORD_REPAIR_FACTOR / math.sqrt(r)
        elif kd == 1:
            bounds.scale[a:b] *= REPAIR_FACTOR / (r * r)
        elif kd == 2:
            bounds.scale[a:b] *= REPAIR_FACTOR / r
        else:
            bounds.scale[a:b] *= REPAIR_FACTOR / r ** (2.0 / 3.0)
        # a corner inside the range: lower its speed too
        corners = grid.piece[1:-1]
        hit = np.flatnonzero((corners > a) & (corners < b))
        if hit.size:
            factor = REPAIR_FACTOR / (r if kd != 0 else 1.0)
            bounds.corner[hit] *= factor if kd != 1 else REPAIR_FACTOR / (r * r)


def _interval_codes(grid, step_code, s) -> np.ndarray:
    """What binds each interval: the code at the grid step holding its midpoint."""
    mid = 0.5 * (s[:-1] + s[1:])
    i = np.clip(np.searchsorted(grid.s, mid, side="right") - 1, 0, len(grid.s) - 1)
    return step_code[i].astype(np.int8)


def _schedule_mode(contour, machine, mode, center, tolerance, cap, phi_start):
    period = machine.sampling_period_s
    names = {"cartesian": ("X", "Y"), "polar": ("X", "C"), "locked": ("X", "Y", "C"), "polar-increments": ("X", "Y", "C")}[mode]
    axes = [machine.axes[name] for name in names]
    vmax = np.array([a.max_velocity for a in axes])
    amax = np.array([a.max_acceleration for a in axes])
    jerks = [getattr(a, "max_jerk", None) for a in axes]
    plan_limits = (vmax * LIMIT_MARGIN, amax * LIMIT_MARGIN)
    mode_name = "" if mode in ("cartesian", "polar") else mode
    on_table = mode in ("polar", "polar-increments")
    corners = _corners(contour)
    grid = _grid(contour, corners, cap * period, center, on_table)
    slope, curve, cut = _derivatives(grid, mode, phi_start)
    mismatch = np.abs(grid.kappa - cut)
    with np.errstate(divide="ignore"):
        h = np.where(mismatch > 0, np.sqrt(8.0 * CHORD_MARGIN * tolerance / np.where(mismatch > 0, mismatch, 1.0)), np.inf)
    h = np.minimum(h, cap * period)
    # the interval around a point reaches as far as its own length: the bound is the least of H
    # within that reach
    from . import _schedule_kernels as kern

    chord_h = np.empty_like(h)
    kern.window_min(grid.s, h, h, chord_h)
    bounds = _Bounds(chord_h, np.ones(len(grid.s)), np.ones(max(len(grid.piece) - 2, 0)))
    corner_x = _corner_bounds(grid, slope, plan_limits, period)
    repairs = polishes = 0
    best = None
    while True:
        x, step_code, times, xcap = _profile(grid, slope, curve, bounds, plan_limits, period, cap, corner_x)
        s = _samples(grid, x, times, period)
        table_points, alpha, joints, errors = _evaluate(contour, s, mode, center, phi_start)
        kind, joint, index, ratio = _misses(joints, errors, (vmax, amax), jerks, period, tolerance)
        codes = _interval_codes(grid, step_code, s)
        current = ContourSchedule(s, alpha, table_points, joints, errors, codes, mode_name, repairs, len(index), grid.s, np.sqrt(xcap))
        if len(index) == 0:
            if best is None or len(s) < len(best.s_mm):
                best = current
            # polish: where the chord binds with room to spare, lengthen its bound toward δ
            slack = np.flatnonzero((codes == CHORD) & (errors < POLISH_TARGET * tolerance))
            if polishes >= MAX_POLISH or slack.size == 0:
                break
            gain = np.minimum(np.sqrt(POLISH_TARGET * tolerance / np.maximum(errors[slack], 1e-300)), POLISH_STEP)
            _raise_chord(grid, bounds, s, slack, gain)
            polishes += 1
            continue
        if repairs >= MAX_REPAIRS:
            break
        _repair(grid, bounds, s, kind, index, ratio)
        repairs += 1
    return best if best is not None else current


def _raise_chord(grid, bounds, s, intervals, gain) -> None:
    """Raise the chord bound over the grid points of ``intervals`` by ``gain`` (each ≥ 1)."""
    a = np.searchsorted(grid.s, s[intervals], side="left")
    b = np.searchsorted(grid.s, s[intervals + 1], side="right")
    factor = np.ones(len(grid.s))
    for lo, hi, g in zip(a, b, gain):
        factor[lo:hi] = np.maximum(factor[lo:hi], g)
    bounds.chord_h *= factor


def schedule_contour(contour, machine, center, tolerance_mm: float, cap_mm_s: float, phi_start: float = 0.0) -> ContourSchedule:
    """The feed schedule of one contour on ``machine`` (see the module).

    center : (2,) table centre, part coordinates; tolerance_mm : chord tolerance δ;
    cap_mm_s : the feed cap; phi_start : the table angle at the contour's start (redundant).
    """
    center = np.asarray(center, dtype=np.float64)
    if machine.kinematics != "redundant":
        return _schedule_mode(contour, machine, machine.kinematics, center, tolerance_mm, cap_mm_s, phi_start)
    candidates = [_schedule_mode(contour, machine, m, center, tolerance_mm, cap_mm_s, phi_start) for m in ("locked", "polar-increments")]
    # the faster of the verified schedules (the locked table when neither is verified)
    verified = [c for c in candidates if c.misses == 0] or candidates[:1]
    best = min(verified, key=lambda c: len(c.s_mm))
    return best


def interval_estimate(contour, machine, cap_mm_s: float) -> int:
    """A lower bound on the intervals of any schedule: the contour at the feed cap."""
    return max(1, int(math.ceil(contour.length / (cap_mm_s * machine.sampling_period_s))))
