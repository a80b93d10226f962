"""What a report shows besides the plan itself, computed on the planning side.

``Analysis(plan)`` (reached as ``plan.analysis``, made once per plan) holds the allowable
feed of every segment (``postproc.feedrate``), the per-segment table, the machining times,
the largest radius turned and the program's rounding bound, the comparison with the other
kinematics, and the part's summary. The writers only format and write these numbers.

The other kinematics' chord errors (``Comparison``) are computed contour by contour when
asked for, so a report of 10⁷ intervals holds one contour's comparison at a time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ._gc import collector_paused
from .sampling import blocks
from .vocabulary import KINEMATICS

__all__ = [
    "FEED_COMPARISON_MAX_SEGMENTS",
    "REDUNDANT_SEARCH_MAX_SEGMENTS",
    "REDUNDANT_COMPARISON_MAX_INTERVALS",
    "Analysis",
    "Comparison",
    "allowable_cycle_time_s",
    "comparison",
    "part_summary",
    "quantization_bound_mm",
    "row_feeds",
]

#: The redundant curve on a cartesian or polar machine's report needs the redundancy search
#: (``resolve_redundancy``, ~30 intervals/s): only up to this many intervals.
REDUNDANT_COMPARISON_MAX_INTERVALS = 2000
#: The allowable feed of every segment is computed for the plan's own kinematics always,
#: and for the other two only on parts of up to this many segments (the redundant machine's
#: three policies cost the most, a few seconds per 2000 segments): above it, a note says so.
FEED_COMPARISON_MAX_SEGMENTS = 2000
#: The redundant machine's allowable feed searches its table increments per interval (and
#: tries the polar increments) on parts of up to this many segments (~300 segments/s); on
#: larger ones its table locked only (the cartesian closed form, a verified lower bound).
REDUNDANT_SEARCH_MAX_SEGMENTS = 2000
#: Samples per spline segment for its minimum radius of curvature.
_RADIUS_SAMPLES = 257


def _min_radius_mm(segment) -> float | None:
    """Smallest radius of curvature; None for a straight segment (infinite radius)."""
    if segment.kind == "line":
        return None
    if segment.kind == "arc":
        return float(segment.radius)
    kappa = np.abs(segment.curvature(np.linspace(0.0, segment.length, _RADIUS_SAMPLES)))
    peak = float(kappa.max())
    return None if peak == 0.0 else 1.0 / peak


def row_feeds(row: dict) -> dict:
    """A segment row's allowable feed per kinematics: ``max_feed_mm_s`` may be one number
    (the machine's own kinematics) or a mapping kinematics -> feed; {} when absent."""
    value = row.get("max_feed_mm_s")
    if value is None:
        return {}
    if isinstance(value, dict):
        return {k: v for k, v in value.items() if v is not None}
    return {"": value}


def allowable_cycle_time_s(report: dict) -> dict:
    """Cutting time at the allowable feed of every segment, per kinematics
    (Σ length / f_max; "" for a single-valued feed); {} when the report has no feeds.
    Uses the report's own ``cycle_time_at_max_feed_s`` when it has one."""
    given = report.get("cycle_time_at_max_feed_s")
    if isinstance(given, dict):
        return dict(given)
    if isinstance(given, (int, float)):
        return {"": float(given)}
    totals: dict = {}
    rows = report.get("segments", [])
    for row in rows:
        for name, feed in row_feeds(row).items():
            if feed and feed > 0:
                totals[name] = totals.get(name, 0.0) + row["length_mm"] / feed
    complete = {name for name in totals if all(name in row_feeds(r) for r in rows)}
    return {name: totals[name] for name in totals if name in complete}


def quantization_bound_mm(plan) -> float:
    """Largest path displacement (mm) caused by rounding the joint words to the machine's
    decimals: half a unit of the last digit per linear axis (combined in quadrature for X, Y),
    plus the rounding of C (half a unit in degrees) times the largest radius turned."""
    unit = 0.5 * 10.0 ** (-plan.machine.decimals)
    linear = [n for n in plan.joint_names if not plan.machine.axes[n].rotary]
    bound = unit * math.sqrt(len(linear))
    if "C" in plan.joint_names:
        bound += math.radians(unit) * (plan.analysis.max_radius_mm if plan.contours else 0.0)
    return bound


@dataclass(frozen=True, eq=False)
class Comparison:
    """The chord errors of other kinematics on a plan's samples.

    kinematics : the other kinematics evaluated, in ``KINEMATICS`` order
    notes : why a kinematics is left out (the redundant search above its interval limit)
    max_alpha_rad : the redundant search's table increment bound (the machine's C velocity
        × T; unbounded without a C axis)
    """

    plan: object
    kinematics: tuple
    notes: tuple = field(default=())
    max_alpha_rad: float = math.inf

    def errors(self, contour_plan, kinematics: str) -> np.ndarray:
        """Chord errors of ``kinematics`` on the samples of one contour plan, (N,) mm:
        cartesian α = 0, polar α = −Δθ, redundant the min-error search."""
        from .chord import ChordEvaluator
        from .fixed_increments import fixed_increments_errors_only
        from .kinematics import Cartesian, Polar, resolve_redundancy

        cp = contour_plan
        center = np.asarray(self.plan.machine.table_center_mm, dtype=np.float64)
        if kinematics == "redundant":
            return resolve_redundancy(ChordEvaluator(cp.contour, cp.s_mm, center), max_alpha_rad=self.max_alpha_rad).chord_error_mm
        fixed = Cartesian() if kinematics == "cartesian" else Polar()
        return fixed_increments_errors_only(cp.contour, cp.s_mm, fixed, center)


def comparison(plan, compare: bool = True, redundant_max_intervals: int = REDUNDANT_COMPARISON_MAX_INTERVALS) -> Comparison:
    """The other kinematics to evaluate on ``plan``'s samples (none unless ``compare``),
    with a note on each left out."""
    names, notes = [], []
    for kinematics in KINEMATICS if compare else ():
        if kinematics == plan.kinematics:
            continue
        if kinematics == "redundant" and plan.intervals > redundant_max_intervals:
            notes.append(
                f"redundant (XYC) comparison omitted: {plan.intervals} intervals, more than "
                f"{redundant_max_intervals} for the redundancy search"
            )
            continue
        names.append(kinematics)
    c_axis = plan.machine.axes.get("C")
    max_alpha = c_axis.max_velocity * plan.period_s if c_axis is not None else math.inf
    return Comparison(plan, tuple(names), tuple(notes), max_alpha)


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


def part_summary(plan, report: dict | None = None) -> dict:
    """The numbers of one plan for a terminal table or a script (plain JSON types).

    report : a report dict (``postproc.writers.report_dict``) to take the segment rows and
        allowable cycle times from; by default the plan's own analysis."""
    analysis = plan.analysis
    rows = analysis.segment_table if report is None else report.get("segments", [])
    errors = plan.chord_error_mm
    feeds = [row_feeds(row).get(plan.kinematics) for row in rows]
    feeds = [f for f in feeds if f]
    if report is None:
        report = {"segments": rows, "cycle_time_at_max_feed_s": analysis.machining_times.get("at_max_feed")}
    out = {
        "source": plan.part.source,
        "machine": plan.machine.name,
        "kinematics": plan.kinematics,
        "contours": len(plan.contours),
        "intervals": plan.intervals,
        "feed_mm_s": "auto" if plan.auto else plan.feed_mm_s,
        "tolerance_mm": plan.tolerance_mm,
        "chord_error_max_mm": float(errors.max()) if errors.size else 0.0,
        "chord_error_mean_mm": float(errors.mean()) if errors.size else 0.0,
        "intervals_over_tolerance": int(np.count_nonzero(errors > plan.tolerance_mm)),
        "allowable_feed_mm_s": [float(min(feeds)), float(max(feeds))] if feeds else None,
        "drill_points": len(getattr(plan.part, "drill_points_mm", ())),
        "violations": len(plan.violations),
        "violation_summary": [
            {k: row[k] for k in ("axis", "kind", "count", "worst", "limit", "unit")} for row in violation_summary(plan.violations)
        ],
        "cycle_time_s": plan.cycle_time_s,
        "cycle_time_at_max_feed_s": allowable_cycle_time_s(report) or None,
        "schedule_feed_mm_s": (
            [float(plan.feeds_mm_s.min()), float(plan.feeds_mm_s.max())] if plan.auto and plan.intervals else None
        ),
    }
    if analysis.feed_notes:  # the other kinematics' feeds left out of a large part
        out["allowable_feed_notes"] = list(analysis.feed_notes)
    return out


def _range_reduce(ufunc, values: np.ndarray, first: np.ndarray, last: np.ndarray, empty: float) -> np.ndarray:
    """``ufunc.reduce(values[first[i]:last[i]])`` for every i (``empty`` where the range is
    empty): ranges that overlap or leave gaps, in one ``reduceat`` (its even results)."""
    if len(first) == 0:
        return np.zeros(0)
    padded = np.append(values, 0.0)  # an index may be len(values): the end
    index = np.column_stack([first, last]).reshape(-1)
    out = ufunc.reduceat(padded, index)[::2] if len(values) else np.full(len(first), empty)
    return np.where(last > first, out, empty)


class Analysis:
    """The analyses of one plan, each computed on first use and kept."""

    def __init__(self, plan):
        self.plan = plan

    @cached_property
    def segment_feeds(self):
        """Allowable feeds per segment and kinematics (``postproc.feedrate.SegmentFeed``
        list); None when the plan was made with ``feedrates=False``."""
        from .feedrate import REDUNDANT_POLICIES, feed_table

        if not getattr(self.plan, "feedrates", True):
            return None
        kinematics, _ = self.feed_kinematics
        policies = ("locked",) if self._segment_count > REDUNDANT_SEARCH_MAX_SEGMENTS else REDUNDANT_POLICIES
        # a sequence of SegmentFeed over columns (``postproc.feedrate.SegmentFeeds``): the
        # table and the times below read the columns
        return feed_table(self.plan, kinematics=kinematics, redundant_policies=policies)

    @cached_property
    def _segment_count(self) -> int:
        return sum(len(c.segments) for c in self.plan.part.contours)

    @cached_property
    def feed_kinematics(self) -> tuple[tuple, tuple]:
        """The kinematics the allowable feeds are computed for (``KINEMATICS`` order: all
        three, or the plan's own alone on a part of more than FEED_COMPARISON_MAX_SEGMENTS
        segments), and the notes saying which were left out and why."""
        plan = self.plan
        count = self._segment_count
        kinematics, notes = tuple(KINEMATICS), []
        if count > FEED_COMPARISON_MAX_SEGMENTS:
            kinematics = (plan.kinematics,)
            others = [k for k in KINEMATICS if k != plan.kinematics]
            notes.append(
                f"allowable feeds of the {' and '.join(others)} kinematics omitted: {count} segments, more than "
                f"{FEED_COMPARISON_MAX_SEGMENTS} for the comparison (every segment has its {plan.kinematics} feed)"
            )
        if "redundant" in kinematics and count > REDUNDANT_SEARCH_MAX_SEGMENTS:
            notes.append(
                f"redundant (XYC) allowable feeds with the table locked only (C locked): {count} segments, more than "
                f"{REDUNDANT_SEARCH_MAX_SEGMENTS} for the redundancy search and the polar increments (a lower bound "
                "of the machine's feed; the --feed auto schedule searches its increments)"
            )
        return kinematics, tuple(notes)

    @property
    def feed_notes(self) -> tuple:
        """Why allowable feeds of a kinematics are missing (``feed_kinematics``); () when
        none are, or when no feeds were computed."""
        return self.feed_kinematics[1] if getattr(self.plan, "feedrates", True) else ()

    @cached_property
    def segment_table(self) -> list[dict]:
        """Per segment: contour, index, type, length, min radius, max chord error of the
        intervals that touch it, and (when computed) the allowable feed per kinematics with
        the binding limit."""
        with collector_paused():  # 10⁵ row dicts of a large part
            return self._segment_rows()

    def _segment_rows(self) -> list[dict]:
        plan = self.plan
        feeds = self.segment_feeds
        rows = []
        for cp in plan.contours:
            offsets = np.append(cp.contour.segment_offsets, cp.contour.length)
            s = cp.s_mm
            # the intervals touching each segment, [first, last), all segments at once
            first = np.maximum(0, np.searchsorted(s, offsets[:-1], side="right") - 1)
            last = np.minimum(cp.intervals, np.maximum(first + 1, np.searchsorted(s, offsets[1:], side="left")))
            touching = last > first
            worst = _range_reduce(np.maximum, cp.chord_error_mm, first, last, 0.0).tolist()
            segments = cp.contour.segments
            kinds = [seg.kind for seg in segments]
            radii = [None if kind == "line" else float(seg.radius) if kind == "arc" else _min_radius_mm(seg)
                     for seg, kind in zip(segments, kinds)]
            lengths = [float(seg.length) for seg in segments]
            # the allowable feed and its limit per kinematics, from the columns
            start = feeds.position(cp.index, 0) if feeds else None
            count = 0 if start is None else min(len(segments), feeds.counts[cp.index])
            if count == len(segments) and len(feeds.kinematics) == 1 and not plan.auto:
                # the common case of a large part, each row in one go: its own kinematics' feed
                (kin,) = feeds.kinematics
                index = cp.index
                contour_rows = [
                    {"contour": index, "index": j, "type": kind, "length_mm": length, "min_radius_mm": radius,
                     "max_chord_error_mm": error, "max_feed_mm_s": {kin: feed}, "limit": {kin: limit}}
                    for j, kind, length, radius, error, feed, limit in zip(
                        range(count), kinds, lengths, radii, worst, feeds.feed_mm_s[kin][start:start + count],
                        feeds.limit[kin][start:start + count])
                ]
                rows.extend(contour_rows)
                continue
            contour_rows = [
                {"contour": cp.index, "index": j, "type": kind, "length_mm": length, "min_radius_mm": radius,
                 "max_chord_error_mm": error}
                for j, (kind, length, radius, error) in enumerate(zip(kinds, lengths, radii, worst))
            ]
            if plan.auto:  # the schedule's feed range over the intervals touching the segment
                speeds = np.diff(s) / plan.period_s
                slowest = _range_reduce(np.minimum, speeds, first, last, 0.0)
                fastest = _range_reduce(np.maximum, speeds, first, last, 0.0)
                for j, row in enumerate(contour_rows):
                    row["feed_range_mm_s"] = [float(slowest[j]), float(fastest[j])] if touching[j] else None
            if count:
                kin_names = feeds.kinematics
                feed_columns = [feeds.feed_mm_s[k][start:start + count] for k in kin_names]
                limit_columns = [feeds.limit[k][start:start + count] for k in kin_names]
                for j in range(count):
                    row = contour_rows[j]
                    row["max_feed_mm_s"] = {k: column[j] for k, column in zip(kin_names, feed_columns)}
                    row["limit"] = {k: column[j] for k, column in zip(kin_names, limit_columns)}
            rows.extend(contour_rows)
        return rows

    @cached_property
    def schedule(self) -> dict | None:
        """A feed schedule in brief: cycle time, feed range, the share of cutting time each
        constraint binds (every interval takes one period), the redundant machine's way of
        moving its table per contour; None at a constant feed."""
        plan = self.plan
        if not plan.auto:
            return None
        feeds = plan.feeds_mm_s
        codes = plan.limit_code
        names = plan.limit_names
        share = {}
        if len(codes):
            counts = np.bincount(codes.astype(np.int64), minlength=len(names))
            share = {names[i]: float(counts[i] / len(codes)) for i in np.flatnonzero(counts)}
        stats = {"min": 0.0, "max": 0.0, "mean": 0.0}
        if len(feeds):
            stats = {"min": float(feeds.min()), "max": float(feeds.max()), "mean": float(feeds.mean())}
        return {
            "cycle_time_s": plan.cycle_time_s,
            "feed_cap_mm_s": plan.feed_cap_mm_s,
            "feed_mm_s": stats,
            "binding_share": share,
            "table_modes": [cp.mode for cp in plan.contours] if plan.kinematics == "redundant" else None,
        }

    @cached_property
    def machining_times(self) -> dict:
        """Cutting time at the programmed feed (intervals × T) and, per kinematics, at the
        allowable feed of every segment (Σ length / f_max)."""
        plan = self.plan
        out = {"programmed": plan.cycle_time_s}
        if plan.auto:  # --feed auto: what the default feed would take
            out["feed_auto"] = True
            out["at_default_feed"] = sum(c.length for c in plan.part.contours) / plan.machine.default_feed_mm_s
        feeds = self.segment_feeds
        if feeds:
            # Σ time per kinematics, added in segment order (``sum``: as a loop over the rows)
            totals = {k: 0.0 + sum(feeds.time_s[k]) for k in feeds.kinematics}
            out["at_max_feed"] = {k: (v if math.isfinite(v) else None) for k, v in totals.items()}
            own = feeds.feed_mm_s.get(plan.machine.kinematics, [])
            if own and min(own) > 0:  # one constant feed meeting it everywhere
                slowest = min(own)
                out["at_constant_safe_feed"] = sum(c.length for c in plan.part.contours) / slowest
                out["constant_safe_feed_mm_s"] = slowest
        return out

    @cached_property
    def max_radius_mm(self) -> float:
        """Largest distance of a sample point from the table centre (mm)."""
        plan = self.plan
        radius = 0.0
        center = plan.machine.table_center_mm
        for cp in plan.contours:
            for lo, hi in blocks(len(cp.s_mm)):
                if hi > lo:
                    radius = max(radius, float(np.hypot(*(cp.points_at(slice(lo, hi)) - center).T).max()))
        return radius

    @property
    def quantization_bound_mm(self) -> float:
        """See :func:`quantization_bound_mm`."""
        return quantization_bound_mm(self.plan)

    def comparison(self, compare: bool = True, redundant_max_intervals: int = REDUNDANT_COMPARISON_MAX_INTERVALS) -> Comparison:
        """See :func:`comparison`."""
        return comparison(self.plan, compare, redundant_max_intervals)

    def summary(self) -> dict:
        """See :func:`part_summary`."""
        return part_summary(self.plan)
