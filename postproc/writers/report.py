"""Machine-readable report (JSON, schema ``postproc.report/1``): the plan's numbers and its
analysis (``plan.analysis``), formatted as plain JSON types."""

from __future__ import annotations

import numpy as np

from .._version import __version__
from ..analysis import quantization_bound_mm, violation_summary

__all__ = ["SCHEMA", "VIOLATIONS_LISTED", "report_dict", "segment_table"]

SCHEMA = "postproc.report/1"


def _stats(values: np.ndarray) -> dict:
    if values.size == 0:
        return {"max": 0.0, "mean": 0.0, "std": 0.0}
    return {"max": float(values.max()), "mean": float(values.mean()), "std": float(values.std())}


def segment_table(plan) -> list[dict]:
    """The report's segment rows (``plan.analysis.segment_table``), copies."""
    return [dict(row) for row in plan.analysis.segment_table]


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
        "schedule": plan.analysis.schedule,
        "tolerance_mm": plan.tolerance_mm,
        "intervals": plan.intervals,
        "cycle_time_s": plan.cycle_time_s,
        "quantization_bound_mm": quantization_bound_mm(plan),
        "chord_error_mm": _stats(errors),
        "intervals_over_tolerance": over,
        "machining_time_s": dict(plan.analysis.machining_times),
        "cycle_time_at_max_feed_s": plan.analysis.machining_times.get("at_max_feed"),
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
