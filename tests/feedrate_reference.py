"""The allowable-feed analysis as it was before it was made fast (postproc 045ee7a,
``postproc/feedrate.py``), kept verbatim as a test oracle (only its imports made absolute):
each trial sampled on a contour made of the segments still searching, every verification
round on every segment. ``tests/test_feedrate.py`` compares the fast analysis with it.

Two switches (False: as it was): ``VERIFY_EVERY_INTERVAL`` gives it the verification
on every interval of each segment (no fixed count of pairs), a lowered
feed then naming the limit it missed; ``EXACT_CARTESIAN_CHORDS`` its cartesian chord
errors over lines and arcs from the compiled closed form (``ChordEvaluator(exact_chords=
True)``, as the analysis now measures them: the same to ~1e-14 mm, but the search's path,
and so a feed, can turn on the last bits of an error).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from postproc.chord import ChordEvaluator
from postproc.geometry import Contour
from postproc.kinematics import kinematics_for, resolve_redundancy
from postproc.kinematics.redundant import polar_increments
from postproc.vocabulary import JOINTS, KINEMATICS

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
#: Pairs of consecutive intervals per segment that a trial feed is evaluated on (spread
#: evenly, with the interval across the segment's end); the feed found is then verified on
#: up to VERIFY_PAIRS pairs (every interval of a segment of up to 2·VERIFY_PAIRS intervals:
#: all but the longest segments at their feed), again with the one across its end.
TRIAL_PAIRS = 6
VERIFY_PAIRS = 16
#: Fewer for the optimised redundant machine (a redundancy search per interval).
TRIAL_PAIRS_REDUNDANT = 3
VERIFY_PAIRS_REDUNDANT = 6
#: True: verify on every interval, and name the limit a lowered feed missed (see above).
VERIFY_EVERY_INTERVAL = False
#: True: cartesian chord errors from the closed form over lines and arcs (see above).
EXACT_CARTESIAN_CHORDS = False
#: Rounds of that verification, each lowering a segment that misses by its measured ratio.
VERIFY_ROUNDS = 3
VERIFY_FACTOR = 0.995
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
    from postproc.machine import load_machine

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


def _segment_intervals(contour, feeds: np.ndarray, period_s: float, follows: np.ndarray, every: np.ndarray, pairs=None):
    """The intervals of every segment sampled from its start at its own step feeds[j]·T.

    Every full interval of the segment (only the first where ``every[j]`` is False: a
    cartesian chord on a line or an arc, all of whose full intervals are congruent), and,
    where ``follows[j]`` (the next segment continues the same contour), the interval that
    starts at the segment's last sample and runs on across its end: the joint is inside an
    interval there, as when the contour is cut at that feed. Where nothing follows, the
    segment's last, shorter interval is left out (it has no more error, and would fake an
    acceleration). A segment shorter than two steps and followed by nothing gives two
    half-length intervals.

    pairs : None for every interval; a number for that many pairs of consecutive intervals
        per segment, spread evenly (the search's trials; the result is then verified on
        every interval)

    Returns starts, ends (m,), the segment of each interval (m,), and ``pair`` (m,) bool: the
    interval and the next one are consecutive samples of one segment (an acceleration).
    """
    offsets = np.append(contour.segment_offsets, contour.length)
    lengths = np.diff(offsets)
    steps = feeds * period_s
    full = np.floor(lengths / steps * (1.0 + 1e-12)).astype(np.int64)
    lone = (full < 2) & ~follows
    steps = np.where(lone, lengths / 2.0, steps)
    full = np.where(lone, 2, full)
    # a segment whose intervals are all congruent needs only its first two (and the crossing
    # one); with ``pairs``, at most that many pairs of consecutive intervals, spread evenly
    count = np.where(every, full, np.minimum(full, 2))
    if pairs is not None:
        count = np.minimum(count, 2 * pairs)
    across = follows.astype(np.int64)
    total = count + across
    seg = np.repeat(np.arange(len(lengths)), total)
    j = np.arange(total.sum()) - np.repeat(np.cumsum(total) - total, total)
    k = j
    if pairs is not None:  # pair i of a segment: intervals (k_i, k_i + 1), k_i spread over 0 … full − 2
        npairs = np.maximum(count // 2, 1)
        first = np.round((j // 2) * np.maximum(full[seg] - 2, 0) / np.maximum(npairs[seg] - 1, 1)).astype(np.int64)
        k = np.where(count[seg] >= 2, first + (j % 2), j)
    # the crossing interval is the segment's interval number ``full`` (from its last sample)
    k = np.where(j >= count[seg], full[seg], k)
    starts = offsets[seg] + k * steps[seg]
    # an interval ends within its contour: the crossing one at most where the contour ends
    contour_end = offsets[np.searchsorted(np.append(~follows, True), True, side="left") if False else _contour_ends(follows)[seg] + 1]
    ends = np.minimum(starts + steps[seg], contour_end)
    ends = np.where(k < full[seg], np.minimum(ends, offsets[seg + 1]), ends)
    pair = np.append((seg[1:] == seg[:-1]) & (k[1:] == k[:-1] + 1), False)
    return starts, ends, seg, pair


def _contour_ends(follows: np.ndarray) -> np.ndarray:
    """For every segment, the index of the last segment of its contour."""
    last = np.flatnonzero(~follows)
    return last[np.searchsorted(last, np.arange(len(follows)))]


def _evaluate(contour, machine, kinematics: str, feeds: np.ndarray, tolerance_mm: float, axes, policy: str = "optimize", follows=None, pairs=None):
    """Per segment: max chord error, the error the feed model follows (the least achievable
    one on the optimised redundant machine, else the same), and the feed scale factors
    allowed by each axis limit."""
    period = machine.sampling_period_s
    center = np.asarray(machine.table_center_mm, dtype=np.float64)
    if follows is None:
        follows = np.zeros(len(contour.segments), dtype=bool)
    every = np.ones(len(contour.segments), dtype=bool)
    if kinematics == "cartesian":  # a chord of a line or an arc: all full intervals congruent
        every = ~contour.closed_form
    starts, ends, seg, pair = _segment_intervals(contour, feeds, period, follows, every, pairs)
    least = None
    keep = ends > starts
    evaluator = ChordEvaluator(contour, starts, center, ends=ends, exact_chords=EXACT_CARTESIAN_CHORDS and kinematics == "cartesian")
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
    np.maximum.at(worst, seg, errors)
    # the chord model of the feed search: the least error at this feed (the ``tolerance``
    # objective pins the achieved error at δ whatever the feed, which says nothing of the
    # next feed to try)
    model = worst
    if least is not None:
        model = np.zeros(nseg)
        np.maximum.at(model, seg, np.where(keep, least, 0.0))
    # joints of every interval's samples and of the next interval's end where the two are
    # consecutive samples of one segment (table angle 0 at the first: velocities and
    # accelerations of X, Y are checked on the rotation-invariant XY vector when C turns)
    following = np.append(np.arange(1, len(q)), len(q) - 1)
    third = np.where(pair[:, None], q[following], q)
    triple = np.stack([p, q, third], axis=1)  # (m, 3, 2)
    pair_alpha = np.column_stack([alpha, np.where(pair, alpha[following], 0.0)])
    # all triples in one call, a zero increment between them: each triple's joints are then
    # its own up to a constant offset (and a common rotation of X, Y), which its
    # differences do not see
    seam = np.column_stack([pair_alpha, np.zeros(len(pair_alpha))]).reshape(-1)[:-1]
    joints = kin.inverse(triple.reshape(-1, 2), seam, center).reshape(len(triple), 3, len(kin.joint_names))
    velocity = np.diff(joints, axis=1) / period  # (m, 2, J)
    accel = np.where(pair[:, None], (velocity[:, 1] - velocity[:, 0]) / period, 0.0)  # (m, J)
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


def _evaluate_some(contour, active, feeds, follows, machine, kin_name, tolerance, axes, policy, pairs):
    """``_evaluate`` on the segments ``active`` only (and the segment after each, which the
    interval across its joint runs on into): a contour whose joints are the original ones.
    Returns their errors, model errors and scales, (len(active),) each."""
    n = len(contour.segments)
    take = np.union1d(active, active[follows[active]] + 1)
    sub = contour if take.size == n else Contour(tuple(contour.segments[i] for i in take))
    sub_follows = follows[take] & np.append(np.diff(take) == 1, False)
    errors, model, scales = _evaluate(sub, machine, kin_name, feeds[take], tolerance, axes, policy, sub_follows, pairs)
    mine = np.isin(take, active)
    return errors[mine], model[mine], {name: value[mine] for name, value in scales.items()}


def _search(contour, machine, kin_name, axes, start_feed, tolerance, cap, policy="optimize", follows=None):
    """Largest feasible feed per segment of ``contour`` (power-law iteration, see module)."""
    lengths = np.array([seg.length for seg in contour.segments])
    follows = np.zeros(len(lengths), dtype=bool) if follows is None else follows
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
        optimise = kin_name == "redundant" and policy == "optimize"  # a redundancy search per interval
        sub_errors, sub_model, sub_scales = _evaluate_some(
            contour, active, feeds, follows, machine, kin_name, tolerance, axes, policy, TRIAL_PAIRS_REDUNDANT if optimise else TRIAL_PAIRS
        )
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
    # the trials saw pairs of intervals; the feed found must hold on every interval of the
    # segment and on the one across its end: verified, and lowered by the measured ratio where
    # an interval between the pairs misses
    for _ in range(VERIFY_ROUNDS):
        found = np.flatnonzero(np.isfinite(best_error) & (best > MIN_FEED_MM_S))
        if not found.size:
            break
        optimise = kin_name == "redundant" and policy == "optimize"
        v_errors, v_model, v_scales = _evaluate_some(
            contour, found, best, follows, machine, kin_name, tolerance, axes, policy,
            None if VERIFY_EVERY_INTERVAL else VERIFY_PAIRS_REDUNDANT if optimise else VERIFY_PAIRS
        )
        scale = np.full(found.size, np.inf)
        missed_limit = np.array(["chord"] * found.size, dtype=object)
        for name, value in v_scales.items():
            missed_limit = np.where(value < np.minimum(scale, 1.0), name, missed_limit)
            scale = np.minimum(scale, value)
        chord_ok = v_errors <= tolerance
        misses = ~chord_ok | (scale < 1.0)
        best_error[found[~misses]] = v_errors[~misses]
        if not misses.any():
            break
        with np.errstate(divide="ignore"):
            chord_factor = np.where(chord_ok, 1.0, np.sqrt(tolerance / np.maximum(v_model, tolerance * (1 + 1e-12))))
        factor = np.minimum(chord_factor, np.minimum(scale, 1.0)) * VERIFY_FACTOR
        lowered = found[misses]
        best[lowered] = np.maximum(best[lowered] * factor[misses], MIN_FEED_MM_S)
        if VERIFY_EVERY_INTERVAL:
            best_limit = best_limit.copy()
            best_limit[lowered] = np.where(chord_factor <= np.minimum(scale, 1.0), "chord", missed_limit)[misses]
        best_error[lowered] = np.where(best[lowered] > MIN_FEED_MM_S, v_errors[misses], np.nan)
    else:
        # still missing after the last round: not a verified feed
        best_error[found[misses]] = np.nan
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
    # a segment followed by the next of its own contour: its last interval runs across the joint
    follows = np.concatenate([np.arange(len(c.segments)) < len(c.segments) - 1 for c in part.contours])
    by_kinematics = {}
    for kin_name in kinematics:
        axes = _limits_for(machine, kin_name)
        best, best_limit, best_error = _search(contour, machine, kin_name, axes, min(machine.default_feed_mm_s, cap), tolerance, cap, follows=follows)
        if kin_name == "redundant":
            # the redundant machine can also lock its table (cartesian on X, Y) or follow
            # the polar increments: its allowable feed is the best of the three policies
            start = min(machine.default_feed_mm_s, cap)
            alternatives = [
                (_search(contour, machine, "cartesian", {"X": axes["X"], "Y": axes["Y"]}, start, tolerance, cap, follows=follows), " (C locked)"),
                (_search(contour, machine, "redundant", axes, start, tolerance, cap, policy="polar", follows=follows), " (polar increments)"),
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
