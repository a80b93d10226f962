"""The pipeline: part + machine → Plan (samples, joints, chord errors, limit violations).

Every contour is sampled at equal arc length (``postproc.sampling``); the machine's
kinematics maps the samples to joints (the redundant machine chooses its table increments
by optimisation); the chord error of every interval is the exact Hausdorff distance of
``postproc.chord``; every axis is checked against its velocity, acceleration and travel
limits (``postproc.limits``). The records returned are in ``postproc.records``.
"""

from __future__ import annotations

import math
import time
from typing import Callable

import numpy as np

from .chord import ChordEvaluator
from .errors import LimitError, PostprocError
from .fixed_increments import fixed_increments_errors, fixed_increments_errors_only
from .geometry import Part
from .kinematics import kinematics_for, resolve_redundancy
from .limits import check_limits as _check_limits
from .records import DEFAULT_CLEARANCE_MM, ContourPlan, Plan, Violation
from .sampling import (
    PLAN_CHUNK,
    SAMPLING_ROUNDING,
    blocks,
    closed_form,
    interval_count,
    sample_contour,
    sample_segments,
    samplewise,
)

__all__ = [
    "DEFAULT_CLEARANCE_MM",
    "DEFAULT_MAX_INTERVALS",
    "PLAN_CHUNK",
    "SAMPLING_ROUNDING",
    "ContourPlan",
    "Plan",
    "Violation",
    "blocks",
    "closed_form",
    "samplewise",
    "fixed_increments_errors",
    "fixed_increments_errors_only",
    "interval_count",
    "plan",
    "sample_contour",
    "sample_segments",
]

#: Default refusal threshold: a plan with more intervals than this is not attempted
#: (10⁷ intervals ≈ 14 h of cutting at 5 ms).
DEFAULT_MAX_INTERVALS = 10_000_000


def _plan_contour(contour, s: np.ndarray, machine, kinematics, center: np.ndarray, tolerance: float, phi_start: float):
    """Increments, chord errors and joints of one contour → (table points, alpha, errors,
    joints).

    Cartesian and polar machines: ``fixed_increments_errors`` (in blocks). The redundant
    machine's search couples the intervals of a contour (acceleration limit, from rest to
    rest) and runs on it whole.
    """
    period = machine.sampling_period_s
    if machine.kinematics == "redundant":
        evaluator = ChordEvaluator(contour, s, center)
        table_points = evaluator.points
        c_axis = machine.axes["C"]
        result = resolve_redundancy(
            evaluator,
            max_alpha_rad=c_axis.max_velocity * period,
            objective=machine.redundancy,
            tolerance_mm=tolerance,
            max_alpha_step_rad=c_axis.max_acceleration * period * period,
            max_xy_step_mm=min(machine.axes["X"].max_velocity, machine.axes["Y"].max_velocity) * period,
        )
        alpha, errors = result.alpha_rad, result.chord_error_mm
        del evaluator, result
    else:
        table_points, alpha, errors = fixed_increments_errors(contour, s, kinematics, center)
    joints = kinematics.inverse(table_points, alpha, center, start_angle_rad=phi_start)
    return table_points, alpha, errors, joints


def plan(
    part: Part,
    machine,
    *,
    feed_mm_s: float | None = None,
    tolerance_mm: float | None = None,
    progress: Callable[[int, int], None] | None = None,
    max_intervals: int = DEFAULT_MAX_INTERVALS,
    feedrates: bool = True,
    max_feed_mm_s: float | None = None,
    timings: dict | None = None,
) -> Plan:
    """Plan ``part`` on ``machine``.

    part : Part (from ``postproc.read`` or ``postproc.parametric``)
    machine : Machine (from ``postproc.load_machine``)
    feed_mm_s : programmed feed (mm/s); default the machine's ``default_feed_mm_s``;
        ``"auto"``: a feed per sampling interval (``postproc.schedule``): every interval
        within the tolerance, every joint within its velocity, acceleration (and jerk)
        limits from rest to rest, every feed within the cap, as fast as these allow
    max_feed_mm_s : the feed cap of ``"auto"`` (default the machine's ``max_feed_mm_s``)
    tolerance_mm : chord tolerance; default the machine's ``chord_tolerance_mm``
    progress : optional callback(contours_done, contours_total)
    max_intervals : refuse (LimitError) a part whose sampling needs more intervals
    feedrates : compute the allowable feed per segment for the report (postproc.feedrate)
    timings : a dict to add the feed schedule's seconds to (``schedule_s``, ``"auto"``)
    """
    auto = isinstance(feed_mm_s, str) and feed_mm_s == "auto"
    if isinstance(feed_mm_s, str) and not auto:
        raise PostprocError(f"feed must be a number (mm/s) or 'auto', got {feed_mm_s!r}")
    feed = machine.default_feed_mm_s if (feed_mm_s is None or auto) else float(feed_mm_s)
    tolerance = machine.chord_tolerance_mm if tolerance_mm is None else float(tolerance_mm)
    if not (math.isfinite(feed) and feed > 0.0):
        raise PostprocError(f"feed must be a finite number > 0 mm/s, got {feed}")
    if not (math.isfinite(tolerance) and tolerance > 0.0):
        raise PostprocError(f"chord tolerance must be a finite number > 0 mm, got {tolerance}")
    kinematics = kinematics_for(machine.kinematics)
    period = machine.sampling_period_s
    cap = machine.max_feed_mm_s if max_feed_mm_s is None else float(max_feed_mm_s)
    if not (math.isfinite(cap) and cap > 0.0):
        raise PostprocError(f"feed cap must be a finite number > 0 mm/s, got {cap}")
    step = (cap if auto else feed) * period
    needed = sum(interval_count(c.length, step) for c in part.contours)
    if needed > max_intervals:
        where = f"{part.source}: " if part.source else ""
        at = f"at the feed cap {cap:g} mm/s" if auto else f"at {feed:g} mm/s"
        raise LimitError(
            f"{where}sampling {at} and {period * 1e3:g} ms needs {needed} intervals, "
            f"more than the limit of {max_intervals}; raise the feed (--feed) or the limit (--max-intervals)"
        )
    center = np.asarray(machine.table_center_mm, dtype=np.float64)
    contour_plans, violations = [], []
    phi_start = 0.0
    total = 0
    for index, contour in enumerate(part.contours):
        limit_code = mode = None
        if auto:
            from .schedule import schedule_contour

            clock = time.perf_counter()
            sched = schedule_contour(contour, machine, center, tolerance, cap, phi_start)
            if timings is not None:
                timings["schedule_s"] = timings.get("schedule_s", 0.0) + time.perf_counter() - clock
            s, alpha, errors, joints, table_points = sched.s_mm, sched.alpha_rad, sched.chord_error_mm, sched.joints, sched.table_points
            limit_code, mode = sched.limit_code, sched.mode
            total += len(s) - 1
            if total > max_intervals:
                where = f"{part.source}: " if part.source else ""
                raise LimitError(
                    f"{where}the feed schedule needs more than the limit of {max_intervals} intervals "
                    f"(contour {index}: {len(s) - 1}); raise the interval limit"
                )
        else:
            s = sample_contour(contour, feed, period)
            table_points, alpha, errors, joints = _plan_contour(contour, s, machine, kinematics, center, tolerance, phi_start)
        if machine.kinematics == "redundant":
            phi_start = float(joints[-1, 2])  # the next contour starts where the table stopped
        # the points of a contour of lines and arcs are recomputed when needed (exactly);
        # others' are kept, as computed in one call
        stored = None if closed_form(contour) else table_points + center
        del table_points
        contour_plans.append(ContourPlan(index, contour, s, alpha, joints, errors, center, stored, limit_code, mode))
        violations.extend(_check_limits(machine, index, joints, period))
        if progress is not None:
            progress(index + 1, len(part.contours))
    return Plan(
        part,
        machine,
        feed,
        tolerance,
        tuple(contour_plans),
        tuple(violations),
        feedrates=feedrates,
        feed_cap_mm_s=cap if auto else None,
    )
