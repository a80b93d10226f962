"""Emitted programs load in LinuxCNC's rs274 and move the joints to the planned positions;
CSV and JSON outputs carry the plan's numbers."""

import csv
import json
import math
import re
import shutil
import subprocess

import numpy as np
import pytest

import postproc
from postproc.geometry import Arc, Contour, Line, Part

RS274 = shutil.which("rs274")
needs_rs274 = pytest.mark.skipif(RS274 is None, reason="LinuxCNC rs274 not installed")

_MOVE = re.compile(r"(STRAIGHT_FEED|STRAIGHT_TRAVERSE)\(([^)]*)\)")


def run_rs274(path):
    """Canonical moves printed by rs274 -g: list of (kind, (x, y, z, a, b, c))."""
    proc = subprocess.run([RS274, "-g", str(path)], capture_output=True, text=True, timeout=120, cwd=path.parent)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-2000:]
    assert "PROGRAM_END()" in out, out[-2000:]
    moves = []
    for kind, args in _MOVE.findall(out):
        values = [float(v) for v in args.split(",")]
        moves.append((kind, values[:6]))
    return moves


@pytest.fixture(scope="module")
def small_part():
    """Two contours: a filleted L at z = -0.05 and a circle about (1, 1) at z = -0.1."""
    outline = Contour(
        (Line((0.5, 0.2), (1.5, 0.2)), Arc((1.5, 0.5), 0.3, -math.pi / 2, math.pi / 2), Line((1.8, 0.5), (1.8, 1.0))),
        z_mm=-0.05,
    )
    circle = Contour((Arc((1.0, 1.0), 0.25, 0.0, 2 * math.pi),), z_mm=-0.1)
    return Part((outline, circle), source="small.ngc")


@needs_rs274
@pytest.mark.parametrize("feed", [None, "auto"])
@pytest.mark.parametrize("machine", ["cartesian", "polar", "redundant"])
def test_rs274_loads_program_and_reaches_planned_joints(tmp_path, small_part, machine, feed):
    plan = postproc.plan(small_part, machine, feed_mm_s=feed, feedrates=False)
    ngc = plan.write(tmp_path, formats=("ngc",))[0]
    moves = run_rs274(ngc)
    feeds = [values for kind, values in moves if kind == "STRAIGHT_FEED"]
    # per contour: one plunge, then one feed per interval
    expected = []
    for cp in plan.contours:
        expected.append(None)  # the plunge
        expected.extend(cp.joints[1:])
    assert len(feeds) == len(expected)
    column = {"X": 0, "Y": 1, "C": 5}
    for got, want in zip(feeds, expected):
        if want is None:
            continue
        for j, name in enumerate(plan.joint_names):
            value = math.degrees(want[j]) if name == "C" else want[j]
            # rs274 prints 4 decimals of the 6-decimal word: within half a unit of each
            assert abs(got[column[name]] - value) <= 0.5e-4 + 0.5e-6 + 1e-12
    # rapids go to the first sample of each contour
    traverses = [values for kind, values in moves if kind == "STRAIGHT_TRAVERSE"]
    starts = [t for t in traverses if t[2] > max(c.z_mm for c in small_part.contours)]
    assert len(starts) >= len(plan.contours)


def test_program_uses_inverse_time_at_one_over_period(tmp_path, small_part):
    plan = postproc.plan(small_part, "redundant")
    text = plan.write(tmp_path, formats=("ngc",))[0].read_text()
    blocks = [line for line in text.splitlines() if line.startswith("G1 X")]
    assert len(blocks) == plan.intervals
    assert all(line.endswith(" F12000.000") for line in blocks)
    assert text.count("G93") == len(plan.contours)
    assert text.splitlines()[-1] == "M2"


def test_csv_rows_match_plan(tmp_path, small_part):
    plan = postproc.plan(small_part, "polar")
    path = plan.write(tmp_path, formats=("csv",))[0]
    with path.open() as handle:
        rows = list(csv.DictReader(handle))
    assert list(rows[0]) == [
        "contour", "k", "t_s", "s_mm", "X_mm", "C_deg", "v_X_mm_s", "v_C_deg_s", "chord_error_mm", "feed_mm_s", "limit"
    ]
    assert len(rows) == plan.intervals
    assert {r["limit"] for r in rows} == {"programmed"}
    np.testing.assert_allclose([float(r["feed_mm_s"]) for r in rows], plan.feeds_mm_s, atol=1e-6)
    np.testing.assert_allclose([float(r["chord_error_mm"]) for r in rows], plan.chord_error_mm, rtol=1e-6, atol=1e-15)
    np.testing.assert_allclose([float(r["v_C_deg_s"]) for r in rows], np.degrees(plan.joint_velocities[:, 1]), atol=1e-8)
    np.testing.assert_allclose([float(r["s_mm"]) for r in rows], plan.s_mm, atol=1e-9)


def test_csv_of_a_feed_schedule_names_what_binds(tmp_path, small_part):
    plan = postproc.plan(small_part, "polar", feed_mm_s="auto", feedrates=False)
    path = plan.write(tmp_path, formats=("csv",))[0]
    with path.open() as handle:
        rows = list(csv.DictReader(handle))
    names = plan.limit_names
    assert [r["limit"] for r in rows] == [names[c] for c in plan.limit_code]
    feeds = np.array([float(r["feed_mm_s"]) for r in rows])
    np.testing.assert_allclose(feeds, np.concatenate([np.diff(c.s_mm) for c in plan.contours]) / plan.period_s, atol=1e-6)
    assert feeds.max() <= plan.machine.max_feed_mm_s * (1 + 1e-9)


def test_json_report_schema_and_numbers(tmp_path, small_part):
    plan = postproc.plan(small_part, "cartesian")
    report = json.loads(plan.write(tmp_path, formats=("json",))[0].read_text())
    assert report["schema"] == "postproc.report/1"
    assert report["intervals"] == plan.intervals
    # the circle contour: all intervals equal, the Sun closed form
    circle = report["contours"][1]
    step = 2 * math.pi * 0.25 / circle["intervals"]
    chord = 2 * 0.25 * math.sin(step / (2 * 0.25))
    assert circle["chord_error_mm"]["max"] == pytest.approx(0.25 - math.sqrt(0.25**2 - chord**2 / 4), abs=1e-12)
    arc = [s for s in report["segments"] if s["type"] == "arc" and s["contour"] == 0][0]
    assert arc["min_radius_mm"] == 0.3 and arc["length_mm"] == pytest.approx(0.15 * math.pi)
    assert [s["min_radius_mm"] for s in report["segments"] if s["type"] == "line"] == [None, None]


def test_outputs_are_deterministic(tmp_path, small_part):
    plan = postproc.plan(small_part, "redundant")
    first = [p.read_bytes() for p in plan.write(tmp_path / "a")]
    second = [p.read_bytes() for p in postproc.plan(small_part, "redundant").write(tmp_path / "b")]
    assert first == second
