"""The analysis side (postproc.analysis): what the reports show is computed once per plan,
handed to the writers, and matches closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

import postproc
from postproc.analysis import allowable_cycle_time_s, comparison, part_summary, quantization_bound_mm, row_feeds
from postproc.geometry import Arc, Contour, Line, Part
from postproc.writers import report_dict


@pytest.fixture(scope="module")
def square():
    """A 1 mm square with one quarter-circle corner of radius 0.25 about the origin."""
    segments = (
        Line((0.25, 0.0), (1.0, 0.0)), Line((1.0, 0.0), (1.0, 1.0)), Line((1.0, 1.0), (0.0, 1.0)),
        Line((0.0, 1.0), (0.0, 0.25)), Arc((0.0, 0.0), 0.25, math.pi / 2, -math.pi / 2),
    )
    return Part((Contour(segments),), source="square.dxf")


def test_the_analysis_is_made_once_and_kept(square):
    plan = postproc.plan(square, "cartesian", feedrates=False)
    assert plan.analysis is plan.analysis
    assert plan.analysis.segment_feeds is None
    rows = plan.analysis.segment_table
    assert [r["type"] for r in rows] == ["line", "line", "line", "line", "arc"]
    assert [r["length_mm"] for r in rows] == pytest.approx([0.75, 1.0, 1.0, 0.75, 0.125 * math.pi], rel=1e-12)
    assert rows[4]["min_radius_mm"] == 0.25 and rows[0]["min_radius_mm"] is None
    # the report takes the analysis' rows (copies) and times
    report = report_dict(plan)
    assert report["segments"] == rows and report["segments"][0] is not rows[0]
    assert report["machining_time_s"] == {"programmed": plan.cycle_time_s}


def test_max_radius_and_rounding_bound(square):
    plan = postproc.plan(square, "polar", feedrates=False)
    radius = plan.analysis.max_radius_mm
    points = plan.contours[0].points_mm
    assert radius == np.hypot(points[:, 0], points[:, 1]).max()
    step = plan.contours[0].s_mm[1]  # the farthest point, the corner (1, 1), is within a step of a sample
    assert math.sqrt(2.0) - step < radius <= math.sqrt(2.0)
    unit = 0.5e-6  # 6 decimals
    assert quantization_bound_mm(plan) == pytest.approx(unit + math.radians(unit) * radius, rel=1e-12)
    cartesian = postproc.plan(square, "cartesian", feedrates=False)
    assert quantization_bound_mm(cartesian) == pytest.approx(unit * math.sqrt(2.0), rel=1e-15)


def test_comparison_errors_are_the_other_machines_own(square):
    polar = postproc.plan(square, "polar", feedrates=False)
    cartesian = postproc.plan(square, "cartesian", feedrates=False)
    others = comparison(polar)
    assert others.kinematics == ("cartesian", "redundant") and others.notes == ()
    assert np.array_equal(others.errors(polar.contours[0], "cartesian"), cartesian.chord_error_mm)
    few = comparison(polar, redundant_max_intervals=10)
    assert few.kinematics == ("cartesian",) and "redundant (XYC) comparison omitted" in few.notes[0]
    assert comparison(polar, compare=False).kinematics == ()


def test_summary_and_allowable_times(square):
    plan = postproc.plan(square, "cartesian", feed_mm_s=5.0)
    summary = part_summary(plan)
    assert summary == part_summary(plan, report_dict(plan)) == plan.analysis.summary()
    assert summary["intervals"] == plan.intervals and summary["feed_mm_s"] == 5.0
    own = [f.feed_mm_s for f in plan.analysis.segment_feeds if f.kinematics == "cartesian"]
    assert summary["allowable_feed_mm_s"] == [min(own), max(own)]
    times = allowable_cycle_time_s({"segments": plan.analysis.segment_table})
    lengths = [r["length_mm"] for r in plan.analysis.segment_table]
    for kinematics in ("cartesian", "polar", "redundant"):
        feeds = [row_feeds(r)[kinematics] for r in plan.analysis.segment_table]
        if all(f > 0 for f in feeds):
            assert times[kinematics] == pytest.approx(sum(L / f for L, f in zip(lengths, feeds)), rel=1e-12)
    assert row_feeds({"max_feed_mm_s": 3.0}) == {"": 3.0} and row_feeds({}) == {}


@pytest.mark.parametrize("feed", [None, "auto"])
def test_segment_rows_are_those_of_the_per_segment_loop(feed):
    """The segment table (made for all segments of a contour at once) holds, segment by
    segment, the numbers of a plain loop over its intervals: the max chord error of the
    intervals touching it and, with --feed auto, their speed range — on segments far shorter
    than an interval (a faceted circle) and longer ones."""
    a = np.linspace(0.0, 2 * math.pi, 301)
    facets = Contour(tuple(Line((2 + np.cos(u), np.sin(u)), (2 + np.cos(v), np.sin(v))) for u, v in zip(a[:-1], a[1:])))
    long = Contour((Line((-3.0, -2.0), (-1.0, -2.0)), Arc((-1.0, -1.5), 0.5, -math.pi / 2, math.pi), Line((-1.0, -1.0), (-3.0, -1.0))))
    plan = postproc.plan(Part((facets, long), source="rows.dxf"), "cartesian", feed_mm_s=feed, feedrates=False)
    rows = iter(plan.analysis.segment_table)
    for cp in plan.contours:
        offsets = np.append(cp.contour.segment_offsets, cp.contour.length)
        s = cp.s_mm
        for j in range(len(cp.contour.segments)):
            first = max(0, int(np.searchsorted(s, offsets[j], side="right")) - 1)
            last = min(cp.intervals, max(first + 1, int(np.searchsorted(s, offsets[j + 1], side="left"))))
            row = next(rows)
            assert (row["contour"], row["index"]) == (cp.index, j)
            assert row["max_chord_error_mm"] == (float(cp.chord_error_mm[first:last].max()) if last > first else 0.0)
            if feed == "auto":
                speeds = np.diff(s[first : last + 1]) / plan.period_s
                assert row["feed_range_mm_s"] == ([float(speeds.min()), float(speeds.max())] if len(speeds) else None)
            else:
                assert "feed_range_mm_s" not in row
    assert next(rows, None) is None
