"""The planner's HTML report: the figures show the plan's own numbers, the page is
self-contained and renders in headless Chromium without console errors."""

import math
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import postproc
from postproc.chord import ChordEvaluator
from postproc.geometry import Arc, Contour, Line, Part
from postproc.kinematics import Polar
from postproc.writers import FORMATS, write_outputs
from postproc.writers.html import (
    allowable_cycle_time_s,
    envelope_indices,
    figure_data,
    render_html,
    segment_feeds,
)

CHROMIUM = shutil.which("chromium") or ("/usr/bin/chromium" if Path("/usr/bin/chromium").exists() else None)
needs_chromium = pytest.mark.skipif(CHROMIUM is None, reason="chromium not installed")


@pytest.fixture(scope="module")
def part():
    """A filleted L about the table centre's side and a small circle off centre."""
    outline = Contour(
        (Line((0.5, 0.2), (1.5, 0.2)), Arc((1.5, 0.5), 0.3, -math.pi / 2, math.pi / 2), Line((1.8, 0.5), (1.8, 1.0))),
        z_mm=-0.05,
    )
    circle = Contour((Arc((1.0, 1.0), 0.25, 0.0, 2 * math.pi),), z_mm=-0.1)
    return Part((outline, circle), source="small.ngc")


@pytest.fixture(scope="module")
def plans(part):
    return {name: postproc.plan(part, name) for name in ("cartesian", "polar")}


def test_own_kinematics_curve_is_the_plan(plans):
    for name, plan in plans.items():
        data = figure_data(plan, redundant_max_intervals=0)
        assert data.chord_error_mm[name] is plan.chord_error_mm or np.array_equal(data.chord_error_mm[name], plan.chord_error_mm)
        np.testing.assert_array_equal(data.error_mm, plan.chord_error_mm)


def test_other_kinematics_curve_is_that_machine_plan_on_the_same_samples(plans):
    # the bundled cartesian and polar machines share feed and period: same samples
    data = figure_data(plans["polar"], redundant_max_intervals=0)
    np.testing.assert_allclose(data.chord_error_mm["cartesian"], plans["cartesian"].chord_error_mm, rtol=0, atol=1e-15)
    data = figure_data(plans["cartesian"], redundant_max_intervals=0)
    np.testing.assert_allclose(data.chord_error_mm["polar"], plans["polar"].chord_error_mm, rtol=0, atol=1e-15)


def test_polar_comparison_is_the_chord_evaluator_with_polar_increments(plans):
    plan = plans["cartesian"]
    data = figure_data(plan, redundant_max_intervals=0)
    expected = []
    for cp in plan.contours:
        evaluator = ChordEvaluator(cp.contour, cp.s_mm, plan.machine.table_center_mm)
        expected.append(evaluator.errors(Polar().increments(evaluator.points)))
    np.testing.assert_array_equal(data.chord_error_mm["polar"], np.concatenate(expected))


def test_redundant_comparison_is_no_worse_than_either(part):
    tiny = Part((part.contours[1],), source="circle.ngc")
    plan = postproc.plan(tiny, "polar")
    data = figure_data(plan)
    assert list(data.chord_error_mm) == ["cartesian", "polar", "redundant"] and data.notes == []
    redundant = data.chord_error_mm["redundant"]
    assert np.all(redundant <= np.minimum(data.chord_error_mm["cartesian"], data.chord_error_mm["polar"]) + 1e-12)


def test_redundant_comparison_omitted_above_the_limit_with_a_note(plans):
    plan = plans["polar"]
    data = figure_data(plan, redundant_max_intervals=plan.intervals - 1)
    assert "redundant" not in data.chord_error_mm
    assert data.notes == [
        f"redundant (XYC) comparison omitted: {plan.intervals} intervals, more than {plan.intervals - 1} "
        "for the redundancy search"
    ]


def test_path_and_abscissa_follow_the_samples(plans):
    plan = plans["polar"]
    data = figure_data(plan, compare=False)
    points = np.concatenate([cp.points_mm[:-1] for cp in plan.contours])
    ends = np.concatenate([cp.points_mm[1:] for cp in plan.contours])
    np.testing.assert_array_equal(data.segments_mm[:, 0], points)
    np.testing.assert_array_equal(data.segments_mm[:, 1], ends)
    first = plan.contours[0]
    np.testing.assert_array_equal(data.s_part_mm[: first.intervals], first.s_mm[:-1])
    np.testing.assert_allclose(data.s_part_mm[first.intervals], first.contour.length, atol=1e-12)
    assert np.all(np.diff(data.s_part_mm) > 0)


def test_joint_curves_are_the_plan_joints_in_display_units(plans):
    plan = plans["polar"]
    data = figure_data(plan, compare=False)
    finite = np.isfinite(data.time_s)
    assert (~finite).sum() == len(plan.contours) - 1  # one break between contours
    joints = np.concatenate([cp.joints for cp in plan.contours])
    np.testing.assert_array_equal(data.position["X"][finite], joints[:, 0])
    np.testing.assert_allclose(data.position["C"][finite], np.degrees(joints[:, 1]), rtol=0, atol=1e-12)
    velocity = data.velocity["C"][finite]
    np.testing.assert_allclose(velocity[np.isfinite(velocity)], np.degrees(plan.joint_velocities[:, 1]), rtol=1e-15, atol=1e-9)
    np.testing.assert_allclose(data.time_s[finite][: plan.contours[0].intervals], plan.t_s[: plan.contours[0].intervals])
    assert data.travel == {"X": (0.0, 25.0), "C": None}  # polar X reaches r >= 0 only
    assert data.max_velocity == {"X": 300.0, "C": pytest.approx(3600.0)}


def test_envelope_keeps_every_extreme_and_breaks():
    rng = np.random.default_rng(0)
    y = rng.standard_normal(100_003)
    y[[17, 50_000]] = np.nan
    keep = envelope_indices(y, max_points=4000)
    assert len(keep) <= 4000 + 2 and np.all(np.diff(keep) > 0)
    assert np.nanargmax(y) in keep and np.nanargmin(y) in keep and {17, 50_000} <= set(keep)
    assert keep[0] == 0 and keep[-1] == len(y) - 1
    np.testing.assert_array_equal(envelope_indices(y[:100], 4000), np.arange(100))
    assert len(envelope_indices(np.empty(0))) == 0


def test_page_is_self_contained_and_carries_the_data(plans):
    plan = plans["polar"]
    page = render_html(plan, redundant_max_intervals=0)
    assert page.startswith("<!DOCTYPE html>") and page.rstrip().endswith("</html>")
    assert "<script" not in page and "<link" not in page and not re.search(r'\b(src|href)="(https?:)?//', page)
    for gid in ("path", "chord-cartesian", "chord-polar", "tolerance", "position-X", "velocity-C"):
        assert f'id="{gid}"' in page
    assert f'data-max-polar-mm="{float(plan.chord_error_mm.max())!r}"' in page
    assert f'data-intervals="{plan.intervals}"' in page
    assert "redundant (XYC) comparison omitted" in page
    assert page.count("<svg") == 3
    assert render_html(plan, redundant_max_intervals=0) == page  # deterministic


def test_segment_table_shows_feeds_when_present_and_dashes_when_absent(plans):
    plan = plans["cartesian"]
    from postproc.writers import report_dict

    report = report_dict(plan)
    for row in report["segments"]:  # as a report made with feedrates=False
        row.pop("max_feed_mm_s", None), row.pop("limit", None)
    report.pop("cycle_time_at_max_feed_s", None)
    page = render_html(plan, report=report, compare=False)
    segments = page[page.index('id="segments"') :]
    assert "allowable feed (mm/s)" in segments and "<td>\u2014</td>" in segments
    for row in report["segments"]:
        row["max_feed_mm_s"] = {"cartesian": 2.5, "polar": 5.0, "redundant": 10.0}
        row["limit"] = "chord error"
    page = render_html(plan, report=report, compare=False)
    assert "allowable feed polar (mm/s)" in page and "<td class=\"l\">chord error</td>" in page
    total = sum(r["length_mm"] for r in report["segments"])
    assert allowable_cycle_time_s(report) == pytest.approx({"cartesian": total / 2.5, "polar": total / 5.0, "redundant": total / 10.0})
    assert segment_feeds({"max_feed_mm_s": 3.0}) == {"": 3.0} and segment_feeds({}) == {}


def test_tables_are_capped(plans, monkeypatch):
    import postproc.writers.html as html_writer

    plan = plans["polar"]
    from postproc.analysis import violation_summary

    monkeypatch.setattr(html_writer, "MAX_TABLE_ROWS", 2)
    monkeypatch.setattr(html_writer, "MAX_VIOLATION_ROWS", 2)
    page = render_html(plan, compare=False)
    segments = page[page.index('id="segments"') : page.index('id="violations"')]
    total = sum(len(cp.contour.segments) for cp in plan.contours)
    assert segments.count("<tr>") == 1 + 2 and f"Showing the first 2 of {total} segments" in segments
    violations = page[page.index('id="violations"') :]
    kinds = violation_summary(plan.violations)
    assert len(plan.violations) > 2 and kinds
    # a row per axis and kind (with its count), then the first two one by one
    assert violations.count("<tr>") == (1 + len(kinds)) + (1 + 2)
    assert f"{len(plan.violations)} axis-limit violations; the first 2 below, {len(plan.violations) - 2} more not listed" in violations
    for row in kinds:
        assert f"<td>{row['count']}</td>" in violations


def test_violations_are_listed(part):
    plan = postproc.plan(Part((Contour((Line((-0.5, 0.001), (0.5, 0.001)),)),), source="centre.ngc"), "polar")
    assert plan.violations  # crossing the table centre spins C
    page = render_html(plan, compare=False)
    section = page[page.index('id="violations"') :]
    assert f"{len(plan.violations)} axis-limit violations." in section
    kinds = {(v.axis, v.kind) for v in plan.violations}
    assert section.count("<tr>") == (len(kinds) + 1) + (len(plan.violations) + 1)


def test_write_outputs_html_and_formats(tmp_path, plans):
    assert FORMATS["html"] == ".report.html"
    written = write_outputs(plans["cartesian"], tmp_path, formats=("ngc", "html"))
    assert [p.name for p in written] == ["small.ngc", "small.report.html"]
    assert written[1].read_text(encoding="utf-8").startswith("<!DOCTYPE html>")
    assert [p.name for p in plans["cartesian"].write(tmp_path / "d")] == ["small.ngc", "small.blocks.csv", "small.report.json"]


def _chromium(tmp_path, html_path, *extra):
    return subprocess.run(
        [
            CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync",
            f"--user-data-dir={tmp_path / 'profile'}", "--enable-logging=stderr", "--v=0", *extra,
            html_path.as_uri(),
        ],
        capture_output=True, text=True, timeout=120,
    )


@needs_chromium
def test_page_renders_in_headless_chromium(tmp_path, plans):
    from matplotlib.image import imread

    page = tmp_path / "small.report.html"
    page.write_text(render_html(plans["polar"], redundant_max_intervals=0), encoding="utf-8")
    png = tmp_path / "shot.png"
    shot = _chromium(tmp_path, page, f"--screenshot={png}", "--window-size=1200,3000")
    console = [line for line in shot.stderr.splitlines() if "CONSOLE" in line or "Uncaught" in line]
    assert console == []
    image = imread(png)
    assert image.shape[:2] == (3000, 1200)
    assert np.unique(image.reshape(-1, image.shape[-1]), axis=0).shape[0] > 50  # not one colour
    dom = _chromium(tmp_path, page, "--dump-dom")
    assert dom.returncode == 0
    assert dom.stdout.count("<svg") == 3 and 'id="chord-polar"' in dom.stdout
