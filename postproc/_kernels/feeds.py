"""The allowable-feed trials of a cartesian machine over lines and arcs, one compiled pass.

``postproc.feedrate._evaluate`` for the cartesian kinematics (and the redundant machine
with its table locked, which is that kinematics on its X, Y) on a part whose segments are
all lines and arcs, written for one segment at a time: its intervals sampled from its start
at its own trial feed (``postproc.feedrate._segment_intervals``: every full interval of a
line or an arc is congruent, so its first two and the one across its end), their end points
(``Contour.points_on``), their chord errors (the sagitta on one line or arc,
``postproc.chord._sagitta``; the closed form over several, ``chords.line_arc_errors``) and
the peak X, Y velocity and acceleration of their samples. The same operations in the same
order as the numpy code, so the same numbers bit for bit (``tests/kernels/test_feeds.py``
compares them), without its (intervals × …) arrays and their Python calls per trial.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import bare, kernel
from .chords import chain_sup

#: ``postproc.chord._JOINT_TOLERANCE_MM``: an interval ending this close past its segment's
#: end still ends on it.
_JOINT_TOLERANCE_MM = 1e-12
#: ``postproc.geometry``'s segment kinds in ``Contour._kinds``.
_LINE, _ARC = 0, 1


@bare
def _locate(offsets, s, hint):
    """``Contour.locate`` of one arc length: its segment (the one starting there at a
    joint) and local arc length, searched onwards from segment ``hint`` (at or before it:
    the intervals of a segment start on it and run over the next few)."""
    last = len(offsets) - 2
    s = min(max(s, 0.0), offsets[last + 1])
    index = hint
    if not offsets[index] <= s:  # not after the hint: searchsorted(offsets, s, side="right")
        lo, hi = 0, len(offsets)
        while lo < hi:
            mid = (lo + hi) // 2
            if offsets[mid] <= s:
                lo = mid + 1
            else:
                hi = mid
        index = lo - 1
    while index <= last and offsets[index + 1] <= s:  # the last offset ≤ s, as searchsorted
        index += 1
    index = min(max(index, 0), last)
    return index, max(s - offsets[index], 0.0)


@bare
def _point(kinds, table, k, local):
    """``Contour.points_on`` of one local arc length on line or arc segment k."""
    if kinds[k] == _LINE:
        return table[k, 0] + local * table[k, 2], table[k, 1] + local * table[k, 3]
    angle = table[k, 5] + table[k, 6] * local / table[k, 4]
    return table[k, 0] + table[k, 4] * math.cos(angle), table[k, 1] + table[k, 4] * math.sin(angle)


@bare
def _chord_error(geometry, s0, s1, index, points):
    """The cartesian chord error of the interval [s0, s1] starting on segment ``index``,
    with samples ``points`` (px, py, qx, qy: table coordinates), as
    ``ChordEvaluator(exact_chords=True).errors(0)`` gives it: the sagitta on one line or
    arc turning ≤ π, else the closed form over its lines and arcs."""
    kinds, table, offsets, ends, center = geometry
    px, py, qx, qy = points
    if s1 <= offsets[index + 1] + _JOINT_TOLERANCE_MM:
        if kinds[index] == _LINE:
            return 0.0
        radius = table[index, 4]
        if (s1 - s0) <= math.pi * radius:
            dx, dy = qx - px, qy - py
            quarter = 0.25 * (dx * dx + dy * dy)
            return quarter / (radius + math.sqrt(max(radius * radius - quarter, 0.0)))
    cx, cy = center[0], center[1]
    ax, ay, bx, by = px + cx, py + cy, qx + cx, qy + cy
    dx, dy = bx - ax, by - ay
    c = math.sqrt(dx * dx + dy * dy)
    ux, uy = (dx / c, dy / c) if c > 0.0 else (1.0, 0.0)
    chord = (ax, ay, bx, by, ux, uy, c)
    return chain_sup(table, kinds, offsets, index, len(kinds) - 1, (s0, s1), chord)


@bare
def _end_point(geometry, s0, s1, hint):
    """The segment of the interval [s0, s1]'s start and its samples in table coordinates
    (``feedrate._end_points``): its end on the segment of its start where it lies there,
    else on the one it lies on, at most the last of the start's contour; ``hint``: a
    segment at or before its start."""
    kinds, table, offsets, ends, center = geometry
    segment, local = _locate(offsets, s0, hint)
    if s1 <= offsets[segment + 1] + _JOINT_TOLERANCE_MM:
        end_segment = segment
    else:
        end_segment, _ = _locate(offsets, s1, segment)
    end_segment = min(end_segment, ends[segment])
    length = offsets[end_segment + 1] - offsets[end_segment]
    end_local = min(max(s1 - offsets[end_segment], 0.0), length)
    px, py = _point(kinds, table, segment, local)
    qx, qy = _point(kinds, table, end_segment, end_local)
    return segment, (px - center[0], py - center[1], qx - center[0], qy - center[1])


@bare
def _trial(geometry, follows, feeds, period_s, j, work):
    """Segment j sampled at its feed: the largest chord error of its intervals and the peaks
    |X velocity|, |X acceleration|, |Y velocity|, |Y acceleration| of their samples
    (``postproc.feedrate._evaluate``); ``work``: (ks (3,) int64, points (3, 4)), the
    intervals' numbers and samples."""
    kinds, table, offsets, ends, center = geometry
    ks, pts = work
    length = offsets[j + 1] - offsets[j]
    step = feeds[j] * period_s
    full = int(math.floor(length / step * (1.0 + 1e-12)))
    if full < 2 and not follows[j]:  # two half-length intervals
        step = length / 2.0
        full = 2
    # every full interval of a line or an arc is congruent: its first two, and the one
    # across its end (from its last sample) where the contour goes on
    count = min(full, 2)
    n = count + (1 if follows[j] else 0)
    for i in range(count):
        ks[i] = i
    if follows[j]:
        ks[count] = full
    contour_end = offsets[ends[j] + 1]
    e_max, vx, ax, vy, ay = 0.0, 0.0, 0.0, 0.0, 0.0
    for i in range(n):
        k = ks[i]
        s0 = offsets[j] + k * step
        s1 = min(s0 + step, contour_end)
        if k < full:
            s1 = min(s1, offsets[j + 1])
        segment, points = _end_point(geometry, s0, s1, j)
        pts[i, 0], pts[i, 1], pts[i, 2], pts[i, 3] = points
        if s1 > s0:
            e_max = max(e_max, _chord_error(geometry, s0, s1, segment, points))
    # the joints (X, Y = the point + the centre) of each interval's samples and of the
    # next one's end where the two intervals are consecutive
    cx, cy = center[0], center[1]
    for i in range(n):
        px, py, qx, qy = pts[i, 0], pts[i, 1], pts[i, 2], pts[i, 3]
        v0x = ((qx + cx) - (px + cx)) / period_s
        v0y = ((qy + cy) - (py + cy)) / period_s
        v1x, v1y = 0.0, 0.0
        if i + 1 < n and ks[i + 1] == ks[i] + 1:
            tx, ty = pts[i + 1, 2], pts[i + 1, 3]
            v1x = ((tx + cx) - (qx + cx)) / period_s
            v1y = ((ty + cy) - (qy + cy)) / period_s
            ax = max(ax, abs((v1x - v0x) / period_s))
            ay = max(ay, abs((v1y - v0y) / period_s))
        vx = max(vx, max(abs(v0x), abs(v1x)))
        vy = max(vy, max(abs(v0y), abs(v1y)))
    return e_max, vx, ax, vy, ay


@bare
def _scale(peak, limit, quadratic):
    """The feed scale an axis limit allows at a peak (a velocity scales with the feed, an
    acceleration with its square); inf where the peak is 0."""
    if not peak > 0.0:
        return math.inf
    return math.sqrt(limit / peak) if quadratic else limit / peak


#: ``postproc.feedrate``'s search constants (passed in ``settings``, kept there).
_LIMIT_CHORD, _LIMIT_CAP, _LIMIT_FIRST_AXIS = 0, 1, 2


@bare
def _isclose(a, b, rtol, atol):
    """numpy.isclose of two finite numbers."""
    return abs(a - b) <= atol + rtol * abs(b)


@kernel
def cartesian_search_step(geometry, follows, feeds, period_s, active, limits, settings, state):
    """One iteration of ``postproc.feedrate._iterate`` on a cartesian machine over lines and
    arcs (or only its trials, ``trial_only``): the segments ``active`` (those not done) sampled at their feeds (``_trial``), then
    every segment's bracket, best feed and next trial updated as ``_iterate`` does it, in
    place. Returns whether every segment is done or its next trial is its feed (the search
    then stops; else the caller sets feeds = target where not done).

    settings: (tolerance, cap, resolution, min_feed, safety, margin, first, trial_only): the
    tolerance (mm), the feed cap, the bracket's resolution (relative), MIN_FEED_MM_S,
    FEED_SAFETY, BRACKET_MARGIN, whether this is the first iteration (no power estimate
    yet), and whether to evaluate the trials only (``postproc.feedrate._evaluate``: the
    active segments' errors and scales, nothing else read or written; the other arrays of
    ``state`` may then be empty).
    state: (best, best_limit (int64: 0 chord, 1 max feed, 2 + i the scale i of ``limits``),
    best_error, previous_feed, previous_model, infeasible, done (bool), fixed (bool), errors,
    scales (n, 4), last_binding (int64), target), (n,) each but ``scales``."""
    tolerance, cap, resolution, min_feed, safety, margin, first, trial_only = settings
    best, best_limit, best_error, f0, e0, infeasible, done, fixed, errors, scales, last_binding, target = state
    work = (np.zeros(3, dtype=np.int64), np.empty((3, 4)))
    for a in range(len(active)):
        j = active[a]
        e, vx, ax, vy, ay = _trial(geometry, follows, feeds, period_s, j, work)
        errors[j] = e
        scales[j, 0], scales[j, 1] = _scale(vx, limits[0], False), _scale(ax, limits[1], True)
        scales[j, 2], scales[j, 3] = _scale(vy, limits[2], False), _scale(ay, limits[3], True)
    if trial_only:
        return True
    stalled = True
    for j in range(len(feeds)):
        feed, model = feeds[j], errors[j]  # the model error of a chord is its error
        limit_scale, limit_name = math.inf, _LIMIT_CHORD
        for i in range(4):
            if scales[j, i] < limit_scale:
                limit_scale, limit_name = scales[j, i], _LIMIT_FIRST_AXIS + i
        feasible = errors[j] <= tolerance and limit_scale >= 1.0
        improve = feasible and feed > best[j]
        if improve:
            best[j], best_error[j] = feed, errors[j]
        # next trial: power law on the chord error, exact scaling on the limits
        power = 2.0
        if not first and model > 0.0:
            ratio = math.log(feed / f0[j])
            if ratio != 0.0:
                power = math.log(model / e0[j]) / ratio
                power = min(max(power, 1.0), 6.0) if math.isfinite(power) else 2.0
        f0[j], e0[j] = feed, max(model, 1e-300)
        chord_feed = feed * (tolerance / max(model, 1e-300)) ** (1.0 / power) if model > 0.0 else math.inf
        limit_feed = feed * limit_scale
        trial = min(min(chord_feed, limit_feed) * safety, cap)
        binding = _LIMIT_CHORD if chord_feed <= limit_feed else limit_name
        if trial >= cap:
            binding = _LIMIT_CAP
        if improve:
            best_limit[j] = binding
        last_binding[j] = binding
        # safeguard: keep the trial inside the bracket (largest feasible, smallest
        # infeasible); a model step that leaves it, or barely moves, becomes a bisection
        if not feasible:
            infeasible[j] = min(infeasible[j], feed)
        lo = max(best[j], min_feed)
        hi = min(infeasible[j], cap)
        inside = trial > lo * (1.0 + margin) and trial < hi * (1.0 - margin)
        at_cap = _isclose(lo, cap, 1e-12, 1e-8) or (trial >= cap and not math.isfinite(infeasible[j]))
        if not (inside or at_cap):
            trial = math.sqrt(lo * hi) if math.isfinite(hi) else min(lo * 4.0, cap)
        trial = min(max(trial, min_feed), cap)
        done[j] = _isclose(lo, cap, 1e-12, 1e-8) or hi <= lo * (1.0 + resolution) or fixed[j]
        target[j] = trial
        if not (done[j] or abs(trial - feed) <= 1e-9 * abs(feed)):
            stalled = False
    return stalled
