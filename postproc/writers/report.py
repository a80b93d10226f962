"""Machine-readable report (JSON, schema ``postproc.report/1``), DESIGN §7."""

from __future__ import annotations

import math

import numpy as np

from .. import __version__
from .gcode import quantization_bound_mm

__all__ = ["SCHEMA", "report_dict", "segment_table"]

SCHEMA = "postproc.report/1"
#: Samples per spline segment for its minimum radius of curvature.
_RADIUS_SAMPLES = 257


def _stats(values: np.ndarray) -> dict:
    if values.size == 0:
        return {"max": 0.0, "mean": 0.0, "std": 0.0}
    return {"max": float(values.max()), "mean": float(values.mean()), "std": float(values.std())}


def _min_radius_mm(segment) -> float | None:
    """Smallest radius of curvature; None for a straight segment (infinite radius)."""
    if segment.kind == "line":
        return None
    if segment.kind == "arc":
        return float(segment.radius)
    kappa = np.abs(segment.curvature(np.linspace(0.0, segment.length, _RADIUS_SAMPLES)))
    peak = float(kappa.max())
    return None if peak == 0.0 else 1.0 / peak


def segment_feeds(plan):
    """Allowable feeds per segment and kinematics (postproc.feedrate), computed once per
    plan; None when the plan was made with ``feedrates=False``."""
    if "segment_feeds" not in plan._cache:
        from ..feedrate import allowable_feeds

        plan._cache["segment_feeds"] = allowable_feeds(plan) if getattr(plan, "feedrates", True) else None
    return plan._cache["segment_feeds"]


def segment_table(plan) -> list[dict]:
    """Per segment: contour, index, type, length, min radius, max chord error of the
    intervals that touch it, and (when computed) the allowable feed per kinematics with
    the binding limit."""
    feeds = segment_feeds(plan)
    by_segment = {}
    for f in feeds or ():
        entry = by_segment.setdefault((f.contour, f.index), ({}, {}))
        entry[0][f.kinematics] = f.feed_mm_s
        entry[1][f.kinematics] = f.limit
    rows = []
    for cp in plan.contours:
        offsets = np.append(cp.contour.segment_offsets, cp.contour.length)
        s = cp.s_mm
        for j, seg in enumerate(cp.contour.segments):
            first = max(0, int(np.searchsorted(s, offsets[j], side="right")) - 1)
            last = min(cp.intervals, max(first + 1, int(np.searchsorted(s, offsets[j + 1], side="left"))))
            rows.append(
                {
                    "contour": cp.index,
                    "index": j,
                    "type": seg.kind,
                    "length_mm": float(seg.length),
                    "min_radius_mm": _min_radius_mm(seg),
                    "max_chord_error_mm": float(cp.chord_error_mm[first:last].max()) if last > first else 0.0,
                }
            )
            if plan.auto:  # the schedule's feed range over the intervals touching the segment
                speeds = np.diff(s[first : last + 1]) / plan.period_s
                rows[-1]["feed_range_mm_s"] = [float(speeds.min()), float(speeds.max())] if len(speeds) else None
            if (cp.index, j) in by_segment:
                rows[-1]["max_feed_mm_s"], rows[-1]["limit"] = by_segment[(cp.index, j)]
    return rows


def _machining_times(plan) -> dict:
    """Cutting time at the programmed feed (intervals × T) and, per kinematics, at the
    allowable feed of every segment (Σ length / f_max)."""
    out = {"programmed": plan.cycle_time_s}
    if plan.auto:  # --feed auto: what the default feed would take
        out["feed_auto"] = True
        out["at_default_feed"] = sum(c.length for c in plan.part.contours) / plan.machine.default_feed_mm_s
    feeds = segment_feeds(plan)
    if feeds:
        totals = {}
        for f in feeds:
            totals[f.kinematics] = totals.get(f.kinematics, 0.0) + f.time_s
        out["at_max_feed"] = {k: (v if math.isfinite(v) else None) for k, v in totals.items()}
        own = [f for f in feeds if f.kinematics == plan.machine.kinematics]
        if own and min(f.feed_mm_s for f in own) > 0:  # one constant feed meeting it everywhere
            slowest = min(f.feed_mm_s for f in own)
            out["at_constant_safe_feed"] = sum(c.length for c in plan.part.contours) / slowest
            out["constant_safe_feed_mm_s"] = slowest
    return out


def schedule_summary(plan) -> dict | None:
    """A feed schedule in brief: cycle time, feed range, the share of cutting time each
    constraint binds (every interval takes one period), the redundant machine's table mode per
    contour; None at a constant feed."""
    if not plan.auto:
        return None
    feeds = plan.feeds_mm_s
    codes = plan.limit_code
    names = plan.limit_names
    share = {}
    if len(codes):
        counts = np.bincount(codes.astype(np.int64), minlength=len(names))
        share = {names[i]: float(counts[i] / len(codes)) for i in np.flatnonzero(counts)}
    return {
        "cycle_time_s": plan.cycle_time_s,
        "feed_cap_mm_s": plan.feed_cap_mm_s,
        "feed_mm_s": _stats(feeds) | {"min": float(feeds.min()) if len(feeds) else 0.0},
        "binding_share": share,
        "table_modes": [cp.mode for cp in plan.contours] if plan.kinematics == "redundant" else None,
    }


def _axis(axis) -> dict:
    unit = axis.unit
    travel = axis.travel_display
    return {
        "unit": unit,
        "travel": None if travel is None else [float(travel[0]), float(travel[1])],
        "max_velocity": float(axis.to_display(axis.max_velocity)),
        "max_acceleration": float(axis.to_display(axis.max_acceleration)),
    }


def report_dict(plan) -> dict:
    """The report as plain JSON types, keys in a fixed order."""
    machine = plan.machine
    errors = plan.chord_error_mm
    over = int(np.count_nonzero(errors > plan.tolerance_mm))
    return {
        "schema": SCHEMA,
        "postproc_version": __version__,
        "source": plan.part.source,
        "machine": {
            "name": machine.name,
            "kinematics": machine.kinematics,
            "source": machine.source,
            "sampling_period_ms": machine.sampling_period_s * 1e3,
            "table_center_mm": [float(v) for v in machine.table_center_mm],
            "redundancy": machine.redundancy if machine.kinematics == "redundant" else None,
            "decimals": machine.decimals,
            "axes": {name: _axis(machine.axes[name]) for name in machine.joint_names},
        },
        "feed_mm_s": "auto" if plan.auto else plan.feed_mm_s,
        "schedule": schedule_summary(plan),
        "tolerance_mm": plan.tolerance_mm,
        "intervals": plan.intervals,
        "cycle_time_s": plan.cycle_time_s,
        "quantization_bound_mm": quantization_bound_mm(plan),
        "chord_error_mm": _stats(errors),
        "intervals_over_tolerance": over,
        "machining_time_s": _machining_times(plan),
        "cycle_time_at_max_feed_s": _machining_times(plan).get("at_max_feed"),
        "contours": [
            {
                "index": cp.index,
                "z_mm": cp.contour.z_mm,
                "closed": bool(cp.contour.closed),
                "length_mm": float(cp.contour.length),
                "intervals": cp.intervals,
                "chord_error_mm": _stats(cp.chord_error_mm),
            }
            for cp in plan.contours
        ],
        "segments": segment_table(plan),
        "violation_count": len(plan.violations),
        "violations": [
            {
                "axis": v.axis,
                "kind": v.kind,
                "contour": v.contour,
                "sample": v.sample,
                "value": v.value,
                "limit": v.limit,
                "unit": v.unit,
            }
            for v in plan.violations
        ],
    }


def finite_or_none(value):
    return None if value is None or not math.isfinite(value) else value
