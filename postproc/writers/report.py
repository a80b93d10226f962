"""Machine-readable report (JSON, schema ``postproc.report/1``), DESIGN §7."""

from __future__ import annotations

import math

import numpy as np

from .. import __version__
from .gcode import quantization_bound_mm

__all__ = ["SCHEMA", "VIOLATIONS_LISTED", "report_dict", "segment_table", "violation_summary"]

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
            if (cp.index, j) in by_segment:
                rows[-1]["max_feed_mm_s"], rows[-1]["limit"] = by_segment[(cp.index, j)]
    return rows


def _machining_times(plan) -> dict:
    """Cutting time at the programmed feed (intervals × T) and, per kinematics, at the
    allowable feed of every segment (Σ length / f_max)."""
    out = {"programmed": plan.cycle_time_s}
    if plan.segment_feeds_mm_s is not None:  # --feed auto: what the default feed would take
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
        "feed_mm_s": plan.feed_mm_s,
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
        # holes of skipped drilling cycles (postproc plans contours, not holes): X Y and bottom Z
        "drill_points_mm": np.asarray(getattr(plan.part, "drill_points_mm", np.empty((0, 3)))).tolist(),
        "violation_count": len(plan.violations),
        "violation_summary": violation_summary(plan.violations),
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
            for v in plan.violations[:VIOLATIONS_LISTED]
        ],
    }


#: The report lists the first this many violations one by one (``violation_summary`` has
#: them all, per axis and kind).
VIOLATIONS_LISTED = 100
#: Samples named per axis and kind in the summary.
_FIRST_SAMPLES = 5


def violation_summary(violations) -> list[dict]:
    """Per axis and kind (in order of first occurrence): count, the worst value (largest
    magnitude) with its limit and unit, and the first samples (contour, sample, value)."""
    groups: dict = {}
    for v in violations:
        row = groups.get((v.axis, v.kind))
        if row is None:
            row = groups[(v.axis, v.kind)] = {"axis": v.axis, "kind": v.kind, "count": 0, "worst": v.value,
                                              "limit": v.limit, "unit": v.unit, "first": []}
        row["count"] += 1
        if abs(v.value) > abs(row["worst"]):
            row["worst"], row["limit"] = v.value, v.limit
        if len(row["first"]) < _FIRST_SAMPLES:
            row["first"].append({"contour": v.contour, "sample": v.sample, "value": v.value})
    return list(groups.values())


def finite_or_none(value):
    return None if value is None or not math.isfinite(value) else value
