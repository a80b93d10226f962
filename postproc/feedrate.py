"""Maximum allowable feedrate per segment.

For a chord tolerance δ and every segment, the largest feed f such that the segment,
sampled on its own at arc-length step f·T (from its start; the last interval shorter), has
chord error ≤ δ on every interval and every joint stays within its velocity and acceleration
limits. Sampling each segment from its start makes f a continuous quantity (the largest
*actual* feed), matching Yeh & Hsu's closed form for arcs on a cartesian machine,
f = (2/T)·sqrt(ρ² − (ρ − δ)²) (Yeh & Hsu 2002, thesis eq. 2.2), to the difference between
chord and arc length (< 0.01 % at micromilling tolerances).

All segments of a contour are solved at once: one evaluation samples every segment at its
own trial feed. Each segment's feed is updated by f ← f·(δ/e)^(1/p) with the error's
observed power law e ∝ f^p (p = 2 for a chord, estimated from the iterates) and by the exact
linear / quadratic scaling of joint velocity / acceleration with f; the largest feasible
iterate is kept. The binding constraint is named: ``chord``, ``X velocity``,
``C acceleration``, …, or ``max feed`` (the machine's programmed-feed cap).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .chord import ChordEvaluator
from .geometry import Contour
from .kinematics import kinematics_for, resolve_redundancy
from .kinematics.redundant import polar_increments
from .vocabulary import JOINTS, KINEMATICS

__all__ = ["SegmentFeed", "allowable_feeds", "KINEMATICS_ORDER"]

KINEMATICS_ORDER = KINEMATICS
#: Iterations per kinematics (power-law steps, safeguarded by bisection).
FEED_ITERATIONS = 16
#: The search stops when the bracket is this narrow (relative), or at the feed cap.
FEED_RESOLUTION = 1e-3
#: The optimised redundant machine (a redundancy search per trial) stops at 1 %.
FEED_RESOLUTION_REDUNDANT = 1e-2
#: A model step this close to the bracket's ends is replaced by a bisection.
BRACKET_MARGIN = 1e-4
#: Interval pairs evaluated per segment and trial feed (spread evenly over the segment).
PAIRS_PER_SEGMENT = 6
#: Fewer pairs for the optimised redundant machine (a redundancy search per trial feed).
PAIRS_REDUNDANT = 3
#: Search floor (mm/s): a segment that needs less is reported at this feed as infeasible.
MIN_FEED_MM_S = 1e-4
#: Relative safety on the accepted feed so rounding never puts it just past a limit.
FEED_SAFETY = 1.0 - 1e-9


@dataclass(frozen=True)
class SegmentFeed:
    """Allowable feed of one segment on one kinematics.

    feed_mm_s : largest feed meeting the tolerance and the axis limits (≤ the feed cap);
        0 when none down to MIN_FEED_MM_S does (``limit`` then starts with ``infeasible``,
        e.g. a polar machine on a path through the table centre)
    limit : the binding constraint (``chord``, ``X velocity``, ``C acceleration``, ``max feed``)
    chord_error_mm : max chord error of the segment sampled at that feed
    """

    contour: int
    index: int
    kinematics: str
    feed_mm_s: float
    limit: str
    chord_error_mm: float
    time_s: float


def _limits_for(machine, kinematics: str):
    """Axis limits (velocity, acceleration) per joint of ``kinematics``: the machine's own
    axes where it has them, else those of the bundled machine of that kind."""
    from .machine import load_machine

    axes = {}
    fallback = None
    for name in JOINTS[kinematics]:
        axis = machine.axes.get(name)
        if axis is None and name == "Y":
            axis = machine.axes.get("X")
        if axis is None:
            fallback = fallback or load_machine(kinematics)
            axis = fallback.axes[name]
        axes[name] = axis
    return axes


def _segment_pairs(contour, feeds: np.ndarray, period_s: float, pairs_per_segment: int = None):
    """Pairs of consecutive intervals of every segment sampled from its start at its own
    step feeds[j]·T: up to PAIRS_PER_SEGMENT pairs spread evenly (first and last included).

    Returns the interval starts and ends (2P,) (pair members adjacent, sorted along the
    contour) and the segment of each pair (P,). Only full-length intervals are sampled (the
    segment's last, shorter one has no more error and would fake an acceleration); a segment
    shorter than two steps gives one pair of two half-length intervals.
    """
    offsets = np.append(contour.segment_offsets, contour.length)
    lengths = np.diff(offsets)
    steps = feeds * period_s
    # full intervals of step f·T (the last, partial interval is shorter and not sampled)
    full = np.floor(lengths / steps * (1.0 + 1e-12)).astype(np.int64)
    short = full < 2
    steps = np.where(short, lengths / 2.0, steps)
    full = np.where(short, 2, full)
    pairs = np.minimum(pairs_per_segment or PAIRS_PER_SEGMENT, full // 2)  # disjoint pairs: k spaced by ≥ 2
    seg = np.repeat(np.arange(len(lengths)), pairs)
    j = np.arange(pairs.sum()) - np.repeat(np.cumsum(pairs) - pairs, pairs)
    denominator = np.maximum(pairs[seg] - 1, 1)
    k = np.round(j * (full[seg] - 2) / denominator).astype(np.int64)  # first interval of the pair
    base = offsets[seg]
    s0 = base + k * steps[seg]
    s1 = np.minimum(s0 + steps[seg], offsets[seg + 1])
    s2 = np.minimum(s1 + steps[seg], offsets[seg + 1])
    starts = np.column_stack([s0, s1]).reshape(-1)
    ends = np.column_stack([s1, s2]).reshape(-1)
    return starts, ends, seg


def _evaluate(contour, machine, kinematics: str, feeds: np.ndarray, tolerance_mm: float, axes, policy: str = "optimize"):
    """Per segment: max chord error, the error the feed model follows (the least achievable
    one on the optimised redundant machine, else the same), and the feed scale factors
    allowed by each axis limit."""
    period = machine.sampling_period_s
    center = np.asarray(machine.table_center_mm, dtype=np.float64)
    optimise = kinematics == "redundant" and policy == "optimize"
    starts, ends, seg = _segment_pairs(contour, feeds, period, PAIRS_REDUNDANT if optimise else PAIRS_PER_SEGMENT)
    least = None
    keep = ends > starts
    evaluator = ChordEvaluator(contour, starts, center, ends=ends)
    kin = kinematics_for(kinematics)
    p, q = evaluator.start_points, evaluator.end_points
    if kinematics == "redundant" and policy == "polar":
        # the redundant machine following the polar increments (its XY axes move the radius)
        alpha = -polar_increments(p, q)
        alpha = np.clip(alpha, -axes["C"].max_velocity * period, axes["C"].max_velocity * period)
        errors = evaluator.errors(alpha)
    elif kinematics == "redundant":
        # least table motion that meets the tolerance: smaller C accelerations than min-error
        result = resolve_redundancy(
            evaluator, max_alpha_rad=axes["C"].max_velocity * period, objective="tolerance", tolerance_mm=tolerance_mm
        )
        alpha, errors, least = result.alpha_rad, result.chord_error_mm, result.min_error_mm
    elif kinematics == "polar":
        alpha = -polar_increments(p, q)
        errors = evaluator.errors(alpha)
    else:
        alpha = np.zeros(len(p))
        errors = evaluator.errors(alpha)
    errors = np.where(keep, errors, 0.0)
    nseg = len(contour.segments)
    worst = np.zeros(nseg)
    np.maximum.at(worst, np.repeat(seg, 2), errors)
    # the chord model of the feed search: the least error at this feed (the ``tolerance``
    # objective pins the achieved error at δ whatever the feed, which says nothing of the
    # next feed to try)
    model = worst
    if least is not None:
        model = np.zeros(nseg)
        np.maximum.at(model, np.repeat(seg, 2), np.where(keep, least, 0.0))
    # joints of each pair's three samples (table angle 0 at the first: velocities and
    # accelerations of X, Y are checked on the rotation-invariant XY vector when C turns)
    triple = np.stack([p[0::2], q[0::2], q[1::2]], axis=1)  # (P, 3, 2)
    pair_alpha = alpha.reshape(-1, 2)
    # all triples in one call, a zero increment between them: each triple's joints are then
    # its own up to a constant offset (and a common rotation of X, Y), which its
    # differences do not see
    seam = np.column_stack([pair_alpha, np.zeros(len(pair_alpha))]).reshape(-1)[:-1]
    joints = kin.inverse(triple.reshape(-1, 2), seam, center).reshape(len(triple), 3, len(kin.joint_names))
    velocity = np.diff(joints, axis=1) / period  # (P, 2, J)
    accel = (velocity[:, 1] - velocity[:, 0]) / period  # (P, J)
    scales = {}

    def bound(name, v_peak, a_peak, v_limit, a_limit):
        v = np.zeros(nseg)
        np.maximum.at(v, seg, v_peak)
        a = np.zeros(nseg)
        np.maximum.at(a, seg, a_peak)
        with np.errstate(divide="ignore"):
            scales[f"{name} velocity"] = np.where(v > 0, v_limit / np.where(v > 0, v, 1.0), np.inf)
            scales[f"{name} acceleration"] = np.where(a > 0, np.sqrt(a_limit / np.where(a > 0, a, 1.0)), np.inf)

    names = list(kin.joint_names)
    if kinematics == "redundant":
        xy_v = np.hypot(velocity[..., 0], velocity[..., 1]).max(axis=1)
        xy_a = np.hypot(accel[:, 0], accel[:, 1])
        bound(
            "XY",
            xy_v,
            xy_a,
            min(axes["X"].max_velocity, axes["Y"].max_velocity),
            min(axes["X"].max_acceleration, axes["Y"].max_acceleration),
        )
        names = ["C"]
    for name in names:
        j = kin.joint_names.index(name)
        axis = axes[name]
        bound(name, np.abs(velocity[..., j]).max(axis=1), np.abs(accel[:, j]), axis.max_velocity, axis.max_acceleration)
    return worst, model, scales


def _search(contour, machine, kin_name, axes, start_feed, tolerance, cap, policy="optimize"):
    """Largest feasible feed per segment of ``contour`` (power-law iteration, see module)."""
    lengths = np.array([seg.length for seg in contour.segments])
    feeds = np.full(len(lengths), start_feed)
    best = np.full(len(lengths), MIN_FEED_MM_S)
    best_limit = np.array(["chord"] * len(lengths), dtype=object)
    best_error = np.full(len(lengths), np.nan)
    previous = None
    last_binding = best_limit
    infeasible = np.full(len(lengths), np.inf)
    done = np.zeros(len(lengths), dtype=bool)
    errors = np.zeros(len(lengths))
    model = np.zeros(len(lengths))
    scales: dict = {}
    for _ in range(FEED_ITERATIONS):
        # only the segments still searching are sampled again (each is sampled on its own,
        # so any subset of them makes a contour); the others keep their last evaluation
        active = np.flatnonzero(~done)
        sub = contour if active.size == len(lengths) else Contour(tuple(contour.segments[i] for i in active))
        sub_errors, sub_model, sub_scales = _evaluate(sub, machine, kin_name, feeds[active], tolerance, axes, policy)
        errors, model = errors.copy(), model.copy()
        errors[active], model[active] = sub_errors, sub_model
        for name, value in sub_scales.items():
            scales.setdefault(name, np.full(len(lengths), np.inf))[active] = value
        limit_scale = np.full(len(lengths), np.inf)
        limit_name = np.array(["chord"] * len(lengths), dtype=object)
        for name, scale in scales.items():
            tighter = scale < limit_scale
            limit_scale = np.where(tighter, scale, limit_scale)
            limit_name = np.where(tighter, name, limit_name)
        feasible = (errors <= tolerance) & (limit_scale >= 1.0)
        improve = feasible & (feeds > best)
        best = np.where(improve, feeds, best)
        best_error = np.where(improve, errors, best_error)
        # next trial: power law on the chord error, exact scaling on the limits
        if previous is None:
            power = np.full(len(lengths), 2.0)
        else:
            f0, e0 = previous
            with np.errstate(divide="ignore", invalid="ignore"):
                power = np.log(model / e0) / np.log(feeds / f0)
            power = np.where(np.isfinite(power), np.clip(power, 1.0, 6.0), 2.0)
        previous = (feeds.copy(), np.maximum(model, 1e-300))
        with np.errstate(divide="ignore", over="ignore"):
            chord_feed = np.where(model > 0, feeds * (tolerance / np.maximum(model, 1e-300)) ** (1.0 / power), np.inf)
        limit_feed = feeds * limit_scale
        target = np.minimum(np.minimum(chord_feed, limit_feed) * FEED_SAFETY, cap)
        binding = np.where(chord_feed <= limit_feed, "chord", limit_name)
        binding = np.where(target >= cap, "max feed", binding)
        best_limit = np.where(improve, binding, best_limit)
        last_binding = binding
        # safeguard: keep the trial inside the bracket (largest feasible, smallest infeasible);
        # a model step that leaves it, or barely moves, becomes a geometric bisection
        infeasible = np.where(~feasible, np.minimum(infeasible, feeds), infeasible)
        lo = np.maximum(best, MIN_FEED_MM_S)
        hi = np.minimum(infeasible, cap)
        inside = (target > lo * (1.0 + BRACKET_MARGIN)) & (target < hi * (1.0 - BRACKET_MARGIN))
        at_cap = np.isclose(lo, cap, rtol=1e-12) | ((target >= cap) & ~np.isfinite(infeasible))
        bisect = np.where(np.isfinite(hi), np.sqrt(lo * hi), np.minimum(lo * 4.0, cap))
        target = np.where(inside | at_cap, target, bisect)
        target = np.clip(target, MIN_FEED_MM_S, cap)
        resolution = FEED_RESOLUTION_REDUNDANT if (kin_name == "redundant" and policy == "optimize") else FEED_RESOLUTION
        done = np.isclose(lo, cap, rtol=1e-12) | (hi <= lo * (1.0 + resolution))
        if np.all(done | np.isclose(target, feeds, rtol=1e-9, atol=0.0)):
            break
        feeds = np.where(done, feeds, target)
    never = ~np.isfinite(best_error)  # no feasible feed down to the search floor
    best = np.where(never, 0.0, best)
    best_limit = np.where(never, np.array([f"infeasible ({b})" for b in last_binding], dtype=object), best_limit)
    return best, best_limit, best_error


def allowable_feeds(plan_or_part, machine=None, *, tolerance_mm: float | None = None, kinematics=KINEMATICS_ORDER):
    """Allowable feed of every segment for each of ``kinematics``.

    plan_or_part : a Plan (its part, machine and tolerance are used) or a Part (then give
        ``machine``)
    Returns a list of SegmentFeed, ordered by contour, segment, kinematics.
    """
    if machine is None:
        part, machine = plan_or_part.part, plan_or_part.machine
        tolerance_mm = plan_or_part.tolerance_mm if tolerance_mm is None else tolerance_mm
    else:
        part = plan_or_part
    tolerance = machine.chord_tolerance_mm if tolerance_mm is None else float(tolerance_mm)
    cap = machine.max_feed_mm_s

    # every segment of the part at once: each is sampled on its own (no interval crosses a
    # joint), so one contour holding them all in a row serves, whatever their positions
    ids = [(ci, j) for ci, contour in enumerate(part.contours) for j in range(len(contour.segments))]
    if not ids:
        return []
    contour = Contour(tuple(seg for c in part.contours for seg in c.segments))
    lengths = np.array([seg.length for seg in contour.segments])
    by_kinematics = {}
    for kin_name in kinematics:
        axes = _limits_for(machine, kin_name)
        best, best_limit, best_error = _search(contour, machine, kin_name, axes, min(machine.default_feed_mm_s, cap), tolerance, cap)
        if kin_name == "redundant":
            # the redundant machine can also lock its table (cartesian on X, Y) or follow
            # the polar increments: its allowable feed is the best of the three policies
            start = min(machine.default_feed_mm_s, cap)
            alternatives = [
                (_search(contour, machine, "cartesian", {"X": axes["X"], "Y": axes["Y"]}, start, tolerance, cap), " (C locked)"),
                (_search(contour, machine, "redundant", axes, start, tolerance, cap, policy="polar"), " (polar increments)"),
            ]
            for (feed, limit, error), label in alternatives:
                take = feed > best * (1.0 + 1e-9)
                best = np.where(take, feed, best)
                best_limit = np.where(take, np.array([f"{x}{label}" for x in limit], dtype=object), best_limit)
                best_error = np.where(take, error, best_error)
        by_kinematics[kin_name] = (best, best_limit, best_error)
    out = []
    for i, (ci, j) in enumerate(ids):
        for kin_name in kinematics:
            best, best_limit, best_error = by_kinematics[kin_name]
            f = float(best[i])
            out.append(
                SegmentFeed(
                    ci,
                    j,
                    kin_name,
                    f,
                    str(best_limit[i]),
                    float(best_error[i]) if np.isfinite(best_error[i]) else float("nan"),
                    float(lengths[i] / f) if f > 0 else float("inf"),
                )
            )
    return out
