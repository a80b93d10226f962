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
iterate is kept. The trials see a few pairs of intervals per segment; the feed found is
verified on every interval of the segment and on the one across its end (``_verify``), so
no interval can be missed. On a cartesian machine the chord errors over lines and arcs
come from their compiled closed form (``ChordEvaluator(exact_chords=True)``). The binding
constraint is named: ``chord``, ``X velocity``, ``C acceleration``, …, or ``max feed``
(the machine's programmed-feed cap).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .chord import ChordEvaluator
from .geometry import Contour
from .kinematics import kinematics_for, resolve_redundancy
from .kinematics.redundant import polar_increments
from .vocabulary import JOINTS, KINEMATICS

__all__ = ["SegmentFeed", "SegmentFeeds", "allowable_feeds", "feed_table", "KINEMATICS_ORDER"]

KINEMATICS_ORDER = KINEMATICS
#: The redundant machine's ways of moving its table, searched in this order (``allowable_feeds``).
REDUNDANT_POLICIES = ("optimize", "locked", "polar")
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
#: every interval of the segment, again with the one across its end (no fixed count of
#: pairs, which could miss the worst interval of a long segment; on a cartesian machine the
#: full intervals of a line or an arc are congruent: its first two are all of them).
TRIAL_PAIRS = 6
#: Fewer for the optimised redundant machine (a redundancy search per interval).
TRIAL_PAIRS_REDUNDANT = 3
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


class SegmentFeeds(Sequence):
    """The allowable feeds of a part as columns, read as the list of ``SegmentFeed`` that
    ``allowable_feeds`` returns (ordered by contour, segment, kinematics; each made when
    read): a report of 10⁵ segments takes its numbers from the columns, without 10⁵ objects.

    counts : segments per contour
    kinematics : the kinematics computed, in order
    feed_mm_s, limit, chord_error_mm, time_s : per kinematics, a list over every segment of
        the part in a row (plain floats and strings)
    """

    def __init__(self, counts, kinematics, feed_mm_s, limit, chord_error_mm, time_s):
        self.counts, self.kinematics = tuple(counts), tuple(kinematics)
        self.feed_mm_s, self.limit, self.chord_error_mm, self.time_s = feed_mm_s, limit, chord_error_mm, time_s
        self._first = np.concatenate([[0], np.cumsum(self.counts, dtype=np.int64)]).tolist()

    def position(self, contour: int, index: int):
        """The row of segment ``index`` of contour ``contour`` in the columns; None when
        the part has no such segment."""
        if 0 <= contour < len(self.counts) and 0 <= index < self.counts[contour]:
            return self._first[contour] + index
        return None

    def __len__(self) -> int:
        return self._first[-1] * len(self.kinematics)

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[k] for k in range(*i.indices(len(self)))]
        if i < 0:
            i += len(self)
        if not 0 <= i < len(self):
            raise IndexError(i)
        row, k = divmod(i, len(self.kinematics))
        contour = int(np.searchsorted(self._first, row, side="right") - 1)
        return self._row(contour, row - self._first[contour], row, self.kinematics[k])

    def _row(self, contour, index, row, kin):
        return SegmentFeed(contour, index, kin, self.feed_mm_s[kin][row], self.limit[kin][row], self.chord_error_mm[kin][row],
                           self.time_s[kin][row])

    def __iter__(self):
        row = 0
        for contour, count in enumerate(self.counts):
            for index in range(count):
                for kin in self.kinematics:
                    yield self._row(contour, index, row, kin)
                row += 1


class _Segments:
    """Every segment of a part in a row as the compiled cartesian trials read them
    (``_compiled_geometry``): the contours' own segment tables (``Contour._kinds``,
    ``_table``) one after the other and the offsets a Contour of them all would have (the
    same cumulative sum of the same lengths), without making that Contour."""

    def __init__(self, contours, lengths):
        self._kinds = np.concatenate([c._kinds for c in contours]).astype(np.int64)
        self._table = np.ascontiguousarray(np.concatenate([c._table for c in contours]))
        self._offsets = np.concatenate([[0.0], np.cumsum(lengths)])
        self.closed_form = np.concatenate([c.closed_form for c in contours])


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


def _segment_intervals(contour, feeds: np.ndarray, period_s: float, follows: np.ndarray, every: np.ndarray, pairs=None, active=None):
    """The intervals of every segment (of ``active`` ones, by index: all by default) sampled
    from its start at its own step feeds[j]·T.

    Every full interval of the segment (only the first where ``every[j]`` is False: a
    cartesian chord on a line or an arc, all of whose full intervals are congruent), and,
    where ``follows[j]`` (the next segment continues the same contour), the interval that
    starts at the segment's last sample and runs on across its end, over as many segments as
    it takes (to the contour's end at most): the joint is inside an interval there, as when
    the contour is cut at that feed. Where nothing follows, the segment's last, shorter
    interval is left out (it has no more error, and would fake an acceleration). A segment
    shorter than two steps and followed by nothing gives two half-length intervals.

    pairs : None for every interval; a number for that many pairs of consecutive intervals
        per segment, spread evenly (the search's trials; the result is then verified on
        every interval)

    Returns starts, ends (m,), the segment of each interval (m,: its position in
    ``active``), and ``pair`` (m,) bool: the interval and the next one are consecutive
    samples of one segment (an acceleration).
    """
    offsets = np.append(contour.segment_offsets, contour.length)
    index = np.arange(len(follows)) if active is None else np.asarray(active)
    lengths = (offsets[1:] - offsets[:-1])[index]
    steps = feeds[index] * period_s
    own_follows, own_every = follows[index], every[index]
    full = np.floor(lengths / steps * (1.0 + 1e-12)).astype(np.int64)
    lone = (full < 2) & ~own_follows
    steps = np.where(lone, lengths / 2.0, steps)
    full = np.where(lone, 2, full)
    # a segment whose intervals are all congruent needs only its first two (and the crossing
    # one); with ``pairs``, at most that many pairs of consecutive intervals, spread evenly
    count = np.where(own_every, full, np.minimum(full, 2))
    if pairs is not None:
        count = np.minimum(count, 2 * pairs)
    across = own_follows.astype(np.int64)
    total = count + across
    seg = np.repeat(np.arange(len(index)), total)
    j = np.arange(total.sum()) - np.repeat(np.cumsum(total) - total, total)
    k = j
    if pairs is not None:  # pair i of a segment: intervals (k_i, k_i + 1), k_i spread over 0 … full − 2
        npairs = np.maximum(count // 2, 1)
        first = np.round((j // 2) * np.maximum(full[seg] - 2, 0) / np.maximum(npairs[seg] - 1, 1)).astype(np.int64)
        k = np.where(count[seg] >= 2, first + (j % 2), j)
    # the crossing interval is the segment's interval number ``full`` (from its last sample)
    k = np.where(j >= count[seg], full[seg], k)
    where = index[seg]
    starts = offsets[where] + k * steps[seg]
    # an interval ends within its contour: the crossing one at most where the contour ends
    contour_end = offsets[_contour_ends(follows)[where] + 1]
    ends = np.minimum(starts + steps[seg], contour_end)
    ends = np.where(k < full[seg], np.minimum(ends, offsets[where + 1]), ends)
    pair = np.append((seg[1:] == seg[:-1]) & (k[1:] == k[:-1] + 1), False)
    return starts, ends, seg, pair


def _end_points(contour, starts: np.ndarray, ends: np.ndarray, follows: np.ndarray, center: np.ndarray):
    """The intervals' end points p, q in table coordinates, as ``ChordEvaluator`` takes
    them, each end on the segment of its interval's start where it lies there, else on the
    segment it lies on, at most the last of the start's contour: the contours of a part
    lie in one chain here, and an interval ending where its contour ends (at the next
    contour's start arc length) ends at its own contour's end point."""
    segment, local = contour.locate(starts)
    offsets = np.append(contour.segment_offsets, contour.length)
    own = ends <= offsets[segment + 1] + 1e-12  # postproc.chord._JOINT_TOLERANCE_MM
    end_segment = np.minimum(np.where(own, segment, contour.locate(ends)[0]), _contour_ends(follows)[segment])
    # both ends in one call, the numbers of contour.point(starts) and contour.frame(ends, end_segment)
    end_local = np.clip(ends - offsets[end_segment], 0.0, (offsets[1:] - offsets[:-1])[end_segment])
    points = contour.points_on(np.concatenate([segment, end_segment]), np.concatenate([local, end_local])) - center
    return points[: len(starts)], points[len(starts) :]


def _contour_ends(follows: np.ndarray) -> np.ndarray:
    """For every segment, the index of the last segment of its contour."""
    last = np.flatnonzero(~follows)
    return last[np.searchsorted(last, np.arange(len(follows)))]


#: The limit scales of a cartesian machine, in the order ``_evaluate`` names them.
_SCALE_NAMES = ("X velocity", "X acceleration", "Y velocity", "Y acceleration")


def _axis_limits(axes) -> np.ndarray:
    """The limits of ``_SCALE_NAMES``, (4,)."""
    return np.array([axes["X"].max_velocity, axes["X"].max_acceleration, axes["Y"].max_velocity, axes["Y"].max_acceleration],
                    dtype=np.float64)


def _compiled_geometry(contour, kinematics: str, follows: np.ndarray, center: np.ndarray):
    """The segment table the compiled cartesian trials take (``postproc._kernels.feeds``):
    (kinds, table, offsets, the last segment of each one's contour, centre); None unless
    the kinematics is cartesian and every segment is a line or an arc (the others take the
    numpy path). Made once per contour and ``follows``."""
    if kinematics != "cartesian" or not contour.closed_form.all():
        return None
    cached = contour.__dict__.get("_feed_geometry")
    if cached is not None and np.array_equal(cached[0], follows) and np.array_equal(cached[1][4], center):
        return cached[1]
    geometry = (np.ascontiguousarray(contour._kinds, dtype=np.int64), np.ascontiguousarray(contour._table),
                np.ascontiguousarray(contour._offsets), _contour_ends(follows).astype(np.int64), np.array(center, dtype=np.float64))
    object.__setattr__(contour, "_feed_geometry", (np.array(follows, dtype=bool), geometry))
    return geometry


def _evaluate(contour, machine, kinematics: str, feeds: np.ndarray, tolerance_mm: float, axes, policy: str = "optimize", follows=None, pairs=None, active=None):
    """Per segment (of ``active``, by index; all by default): max chord error, the error the
    feed model follows (the least achievable one on the optimised redundant machine, else
    the same), and the feed scale factors allowed by each axis limit. Each segment is
    sampled on its own (``_segment_intervals``), so any subset gives each of them the
    numbers it has in the whole."""
    period = machine.sampling_period_s
    center = np.asarray(machine.table_center_mm, dtype=np.float64)
    if follows is None:
        follows = np.zeros(len(contour.segments), dtype=bool)
    geometry = _compiled_geometry(contour, kinematics, follows, center)
    if geometry is not None:  # a cartesian chord over lines and arcs: one compiled pass
        # (``pairs`` changes nothing there: a line's or an arc's full intervals are congruent,
        # its first two and the one across its end are all of them, as below)
        from ._kernels import feeds as compiled

        index = np.arange(len(follows)) if active is None else np.asarray(active)
        n = len(follows)
        errors, scales = np.zeros(n), np.full((n, len(_SCALE_NAMES)), np.inf)
        empty, flags = np.zeros(0), np.zeros(0, dtype=bool)
        state = (empty, np.zeros(0, dtype=np.int64), empty, empty, empty, empty, flags, flags, errors, scales,
                 np.zeros(0, dtype=np.int64), empty)
        settings = (float(tolerance_mm), 0.0, 0.0, 0.0, 0.0, 0.0, True, True)  # the trials only
        compiled.cartesian_search_step(geometry, follows, np.ascontiguousarray(feeds, dtype=np.float64), period,
                                       index.astype(np.int64), _axis_limits(axes), settings, state)
        worst = errors[index]
        return worst, worst, {name: scales[index, i] for i, name in enumerate(_SCALE_NAMES)}
    every = np.ones(len(contour.segments), dtype=bool)
    if kinematics == "cartesian":  # a chord of a line or an arc: all full intervals congruent
        every = ~contour.closed_form
    starts, ends, seg, pair = _segment_intervals(contour, feeds, period, follows, every, pairs, active)
    least = None
    keep = ends > starts
    # a cartesian chord over lines and arcs (across any joints) in closed form: exact
    evaluator = ChordEvaluator(
        contour, starts, center, ends=ends, end_points=_end_points(contour, starts, ends, follows, center),
        exact_chords=kinematics == "cartesian",
    )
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
    nseg = len(contour.segments) if active is None else len(active)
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
    """``_evaluate`` on the segments ``active`` only: their errors, model errors and scales,
    (len(active),) each."""
    return _evaluate(contour, machine, kin_name, feeds, tolerance, axes, policy, follows, pairs, active)


def _search(contour, machine, kin_name, axes, start_feed, tolerance, cap, policy="optimize", follows=None):
    """Largest feasible feed per segment of ``contour`` (power-law iteration, see module):
    searched on pairs of intervals, verified on every interval (``_verify``); a segment
    that still misses after the verification rounds (its worst interval far from the
    pairs, e.g. a sharp bend inside a long spline) is searched again on every interval,
    which leaves nothing to verify."""
    lengths = contour.__dict__.get("_feed_lengths")
    if lengths is None:
        lengths = np.array([seg.length for seg in contour.segments])
    follows = np.zeros(len(lengths), dtype=bool) if follows is None else follows
    optimise = kin_name == "redundant" and policy == "optimize"  # a redundancy search per interval
    trial_pairs = TRIAL_PAIRS_REDUNDANT if optimise else TRIAL_PAIRS
    args = (contour, machine, kin_name, axes, tolerance, cap, policy, follows)
    best, best_limit, best_error, last_binding = _iterate(*args, np.full(len(lengths), start_feed), trial_pairs)
    lost = ~np.isfinite(best_error)
    if lost.any():
        # no feasible trial: the power law can creep down from above on an error that is a
        # saw-tooth in the feed, each step just over the tolerance, and never bisect (the
        # bracket's lower end is the floor) — searched again upwards from the floor, which
        # leaves a segment infeasible only if it is at the floor too
        again = _iterate(*args, np.full(len(lengths), MIN_FEED_MM_S), trial_pairs, lost)
        found = lost & np.isfinite(again[2])
        for old, new in zip((best, best_limit, best_error, last_binding), again):
            old[found] = new[found]
    missed = _verify(*args, best, best_limit, best_error)
    if missed.size:
        # start at the lowered feed, every interval evaluated: what it finds holds everywhere
        searching = np.zeros(len(lengths), dtype=bool)
        searching[missed] = True
        again = _iterate(*args, np.maximum(best, MIN_FEED_MM_S), None, searching)
        for old, new in zip((best, best_limit, best_error, last_binding), again):
            old[missed] = new[missed]
    never = ~np.isfinite(best_error)  # no feasible feed down to the search floor
    best = np.where(never, 0.0, best)
    best_limit = best_limit.copy()
    best_limit[never] = [f"infeasible ({b})" for b in last_binding[never]]
    return best, best_limit, best_error


def _iterate(contour, machine, kin_name, axes, tolerance, cap, policy, follows, feeds, pairs, searching=None):
    """The power-law search from trial feeds ``feeds`` on ``pairs`` pairs of intervals per
    segment (None: every interval), of the segments ``searching`` (bool; all by default):
    the largest feasible feed found, its limit and chord error (NaN where none was), and
    the limit binding at the last trial."""
    n = len(feeds)
    feeds = np.array(feeds, dtype=np.float64)
    center = np.asarray(machine.table_center_mm, dtype=np.float64)
    geometry = _compiled_geometry(contour, kin_name, follows, center)
    if geometry is not None:
        return _iterate_compiled(geometry, machine, kin_name, axes, tolerance, cap, policy, follows, feeds, searching)
    best = np.full(n, MIN_FEED_MM_S)
    # the limits by number (names[code]) in the loop: object arrays of strings cost more
    # than the evaluation of a cartesian trial
    names = ["chord", "max feed"]
    best_limit = np.zeros(n, dtype=np.int64)
    best_error = np.full(n, np.nan)
    previous = None
    last_binding = best_limit
    infeasible = np.full(n, np.inf)
    fixed = np.zeros(n, dtype=bool) if searching is None else ~np.asarray(searching)
    done = fixed
    errors = np.zeros(n)
    model = np.zeros(n)
    scales: dict = {}
    for _ in range(FEED_ITERATIONS):
        # only the segments still searching are sampled again (each is sampled on its own,
        # so any subset of them makes a contour); the others keep their last evaluation
        active = np.flatnonzero(~done)
        if not active.size:
            break
        sub_errors, sub_model, sub_scales = _evaluate_some(contour, active, feeds, follows, machine, kin_name, tolerance, axes, policy, pairs)
        errors, model = errors.copy(), model.copy()
        errors[active], model[active] = sub_errors, sub_model
        for name, value in sub_scales.items():
            scales.setdefault(name, np.full(n, np.inf))[active] = value
        limit_scale = np.full(n, np.inf)
        limit_name = np.zeros(n, dtype=np.int64)
        for name, scale in scales.items():
            if name not in names:
                names.append(name)
            tighter = scale < limit_scale
            limit_scale = np.where(tighter, scale, limit_scale)
            limit_name = np.where(tighter, names.index(name), limit_name)
        feasible = (errors <= tolerance) & (limit_scale >= 1.0)
        improve = feasible & (feeds > best)
        best = np.where(improve, feeds, best)
        best_error = np.where(improve, errors, best_error)
        # next trial: power law on the chord error, exact scaling on the limits
        if previous is None:
            power = np.full(n, 2.0)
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
        binding = np.where(chord_feed <= limit_feed, 0, limit_name)
        binding = np.where(target >= cap, 1, binding)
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
        done = np.isclose(lo, cap, rtol=1e-12) | (hi <= lo * (1.0 + resolution)) | fixed
        if np.all(done | np.isclose(target, feeds, rtol=1e-9, atol=0.0)):
            break
        feeds = np.where(done, feeds, target)
    names = np.array(names, dtype=object)
    return best, names[best_limit], best_error, names[last_binding]


def _iterate_compiled(geometry, machine, kin_name, axes, tolerance, cap, policy, follows, feeds, searching=None):
    """``_iterate`` on a cartesian machine over lines and arcs, each iteration one compiled
    pass (``postproc._kernels.feeds.cartesian_search_step``: the same numbers)."""
    from ._kernels import feeds as compiled

    n = len(feeds)
    fixed = np.zeros(n, dtype=bool) if searching is None else ~np.asarray(searching, dtype=bool)
    state = (
        np.full(n, MIN_FEED_MM_S), np.zeros(n, dtype=np.int64), np.full(n, np.nan), np.zeros(n), np.zeros(n),
        np.full(n, np.inf), fixed.copy(), fixed, np.zeros(n), np.full((n, len(_SCALE_NAMES)), np.inf),
        np.zeros(n, dtype=np.int64), np.zeros(n),
    )
    best, best_limit, best_error, done, last_binding, target = state[0], state[1], state[2], state[6], state[10], state[11]
    resolution = FEED_RESOLUTION_REDUNDANT if (kin_name == "redundant" and policy == "optimize") else FEED_RESOLUTION
    limits = _axis_limits(axes)
    for iteration in range(FEED_ITERATIONS):
        active = np.flatnonzero(~done)
        if not active.size:
            break
        settings = (float(tolerance), float(cap), float(resolution), MIN_FEED_MM_S, FEED_SAFETY, BRACKET_MARGIN, iteration == 0, False)
        stalled = compiled.cartesian_search_step(geometry, follows, feeds, machine.sampling_period_s, active.astype(np.int64),
                                                 limits, settings, state)
        if stalled:
            break
        feeds = np.where(done, feeds, target)
    names = np.array(("chord", "max feed") + _SCALE_NAMES, dtype=object)
    return best, names[best_limit], best_error, names[last_binding]


def _verify(contour, machine, kin_name, axes, tolerance, cap, policy, follows, best, best_limit, best_error):
    """The verification of the feeds found (in place): every interval of each segment at
    its feed and the one across its end; a segment that misses is lowered by the measured
    ratio, up to VERIFY_ROUNDS times, and its limit is then the one it missed. Returns the
    segments that still miss (their ``best_error`` NaN: no verified feed)."""
    # the trials saw pairs of intervals; the feed found must hold on every interval of the
    # segment and on the one across its end: verified on all of them (pairs=None), and lowered
    # by the measured ratio where an interval between the pairs misses
    # (a segment's intervals do not depend on which others are evaluated with it: after the
    # first round only the segments lowered in the last one are verified again)
    found = np.flatnonzero(np.isfinite(best_error) & (best > MIN_FEED_MM_S))
    for _ in range(VERIFY_ROUNDS):
        if not found.size:
            break
        v_errors, v_model, v_scales = _evaluate_some(contour, found, best, follows, machine, kin_name, tolerance, axes, policy, None)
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
        best_limit[lowered] = np.where(chord_factor <= np.minimum(scale, 1.0), "chord", missed_limit)[misses]
        best_error[lowered] = np.where(best[lowered] > MIN_FEED_MM_S, v_errors[misses], np.nan)
        found, misses = lowered[best[lowered] > MIN_FEED_MM_S], misses[misses][best[lowered] > MIN_FEED_MM_S]
    else:
        # still missing after the last round: not a verified feed
        best_error[found[misses]] = np.nan
        return found[misses]
    return np.zeros(0, dtype=np.int64)


def allowable_feeds(plan_or_part, machine=None, *, tolerance_mm: float | None = None, kinematics=KINEMATICS_ORDER,
                    redundant_policies=REDUNDANT_POLICIES) -> list:
    """Allowable feed of every segment for each of ``kinematics``: the list of
    ``feed_table`` (see there)."""
    return list(feed_table(plan_or_part, machine, tolerance_mm=tolerance_mm, kinematics=kinematics,
                           redundant_policies=redundant_policies))


def feed_table(plan_or_part, machine=None, *, tolerance_mm: float | None = None, kinematics=KINEMATICS_ORDER,
               redundant_policies=REDUNDANT_POLICIES) -> SegmentFeeds:
    """Allowable feed of every segment for each of ``kinematics``, as columns.

    plan_or_part : a Plan (its part, machine and tolerance are used) or a Part (then give
        ``machine``)
    redundant_policies : the ways the redundant machine moves its table that are searched
        (``optimize``: the redundancy search per interval, ``locked``: the table locked,
        ``polar``: the polar increments); its feed is the best of them, so any subset gives a
        verified lower bound of the feed of all three
    Returns the SegmentFeeds (a sequence of SegmentFeed, ordered by contour, segment,
    kinematics).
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
    segments = [seg for c in part.contours for seg in c.segments]
    if not segments:
        return SegmentFeeds([len(c.segments) for c in part.contours], kinematics, {}, {}, {}, {})
    lengths = np.array([seg.length for seg in segments], dtype=np.float64)
    # a segment followed by the next of its own contour: its last interval runs across the joint
    follows = np.concatenate([np.arange(len(c.segments)) < len(c.segments) - 1 for c in part.contours])
    joined = None
    if all(c.closed_form.all() for c in part.contours):  # lines and arcs: their tables in a row
        joined = _Segments(part.contours, lengths)
        object.__setattr__(joined, "_feed_lengths", lengths)

    def contour_of(kin_name):
        # the cartesian trials over lines and arcs read the segment tables; the others a
        # Contour of every segment (made once)
        nonlocal joined
        center = np.asarray(machine.table_center_mm, dtype=np.float64)
        if isinstance(joined, _Segments) and _compiled_geometry(joined, kin_name, follows, center) is not None:
            return joined
        if not isinstance(joined, Contour):
            joined = Contour(tuple(segments))
            object.__setattr__(joined, "_feed_lengths", lengths)  # for _search
        return joined

    by_kinematics = {}
    start = min(machine.default_feed_mm_s, cap)
    searches: dict = {}

    def search(kin_name, axes, policy="optimize"):
        # the same search on the same axes is made once: the redundant machine's table
        # locked is the cartesian kinematics on its X, Y (the same axes, the same numbers)
        key = (kin_name, policy, tuple((name, id(axis)) for name, axis in sorted(axes.items())))
        if key not in searches:
            searches[key] = _search(contour_of(kin_name), machine, kin_name, axes, start, tolerance, cap, policy=policy, follows=follows)
        return searches[key]

    for kin_name in kinematics:
        axes = _limits_for(machine, kin_name)
        if kin_name != "redundant":
            best, best_limit, best_error = search(kin_name, axes)
        else:
            # the redundant machine can also lock its table (cartesian on X, Y) or follow
            # the polar increments: its allowable feed is the best of the policies searched
            policies = [p for p in REDUNDANT_POLICIES if p in redundant_policies]
            if not policies:
                raise ValueError(f"redundant_policies: none of {REDUNDANT_POLICIES} given")
            found = {
                "optimize": lambda: (search("redundant", axes), ""),
                "locked": lambda: (search("cartesian", {"X": axes["X"], "Y": axes["Y"]}), " (C locked)"),
                "polar": lambda: (search("redundant", axes, policy="polar"), " (polar increments)"),
            }
            (best, best_limit, best_error), label = found[policies[0]]()
            if label:
                best_limit = np.array([f"{x}{label}" for x in best_limit], dtype=object)
            alternatives = [found[p]() for p in policies[1:]]
            for (feed, limit, error), label in alternatives:
                take = feed > best * (1.0 + 1e-9)
                best = np.where(take, feed, best)
                best_limit = np.where(take, np.array([f"{x}{label}" for x in limit], dtype=object), best_limit)
                best_error = np.where(take, error, best_error)
        by_kinematics[kin_name] = (best, best_limit, best_error)
    return feed_table_from(part, kinematics, by_kinematics, lengths)


def feed_table_from(part, kinematics, by_kinematics, lengths) -> SegmentFeeds:
    """The columns of ``SegmentFeeds`` from the searches' arrays (best, limit, error) per
    kinematics."""
    columns = {name: {} for name in ("feed", "limit", "error", "time")}
    for kin_name in kinematics:  # plain Python numbers and strings per kinematics, made once
        best, best_limit, best_error = by_kinematics[kin_name]
        with np.errstate(divide="ignore"):
            times = np.where(best > 0, lengths / np.where(best > 0, best, 1.0), np.inf)
        columns["feed"][kin_name] = best.tolist()
        columns["limit"][kin_name] = [str(x) for x in best_limit]
        columns["error"][kin_name] = np.where(np.isfinite(best_error), best_error, np.nan).tolist()
        columns["time"][kin_name] = times.tolist()
    return SegmentFeeds([len(c.segments) for c in part.contours], kinematics, columns["feed"], columns["limit"],
                        columns["error"], columns["time"])
