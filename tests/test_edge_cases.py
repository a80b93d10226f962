"""Geometry edge cases, axis limits and resource bounds, against closed forms."""

from __future__ import annotations

import math
import re
import subprocess
import sys
import tracemalloc
import warnings
from pathlib import Path

import numpy as np
import pytest

import postproc
from postproc.errors import LimitError
from postproc.geometry import Arc, Contour, Line, Part

ROOT = Path(__file__).resolve().parent.parent
CARTESIAN = postproc.load_machine("cartesian")
POLAR = postproc.load_machine("polar")
REDUNDANT = postproc.load_machine("redundant")
STEP_MM = 10.0 * 0.005  # default feed × period


def _part(*segments) -> Part:
    return Part((Contour(tuple(segments)),))


# -- geometry edge cases ----------------------------------------------------------------------
def test_polar_line_through_the_table_centre_reports_the_c_jump_at_its_sample():
    """(-1, 0) → (1, 0): sample 20 sits on r = 0, θ jumps by π there (C velocity π/T)."""
    plan = postproc.plan(_part(Line((-1.0, 0.0), (1.0, 0.0))), POLAR)
    assert plan.intervals == 40
    c_velocity = [v for v in plan.violations if v.axis == "C" and v.kind == "velocity"]
    assert [v.sample for v in c_velocity] == [19]  # the interval that ends on the centre takes the jump
    assert c_velocity[0].value == pytest.approx(180.0 / 0.005, rel=1e-9)  # π rad in one period, deg/s
    assert c_velocity[0].limit == pytest.approx(3600.0)


def test_polar_line_passing_near_the_centre_reports_the_fast_c_samples():
    offset_mm = 1e-3
    plan = postproc.plan(_part(Line((-1.0, offset_mm), (1.0, offset_mm))), POLAR)
    theta = np.unwrap(np.arctan2(plan.contours[0].points_mm[:, 1], plan.contours[0].points_mm[:, 0]))
    expected = np.flatnonzero(np.abs(np.degrees(np.diff(theta))) / 0.005 > 3600.0 * (1 + 1e-12))
    got = [v.sample for v in plan.violations if v.axis == "C" and v.kind == "velocity"]
    assert got == expected.tolist() and len(got) >= 2


def test_redundant_line_through_the_table_centre_is_planned():
    plan = postproc.plan(_part(Line((-0.1, 0.0), (0.1, 0.0))), REDUNDANT)
    assert plan.intervals == 4
    assert np.all(np.isfinite(plan.chord_error_mm)) and plan.chord_error_mm.max() <= 1e-9
    assert np.all(np.isfinite(plan.joints))


def test_cusp_error_is_the_overshoot_past_the_last_sample():
    """Out 1.025 mm and back: the interval over the cusp has a zero chord at (1, 0), error 0.025."""
    part = _part(Line((0.0, 0.0), (1.025, 0.0)), Line((1.025, 0.0), (0.0, 0.0)))
    plan = postproc.plan(part, CARTESIAN)
    assert plan.intervals == 41
    errors = plan.chord_error_mm
    assert errors[20] == pytest.approx(0.025, abs=1e-9)
    assert np.delete(errors, 20).max() <= 1e-9


def test_segments_shorter_than_one_step_corner_inside_an_interval():
    """0.02 mm then 0.04 mm up: N = 2, the corner (0.02, 0) lies off the chord to (0.02, 0.01)."""
    part = _part(Line((0.0, 0.0), (0.02, 0.0)), Line((0.02, 0.0), (0.02, 0.04)))
    plan = postproc.plan(part, CARTESIAN)
    assert plan.intervals == 2
    chord = np.array([0.02, 0.01])
    expected = abs(chord[0] * 0.0 - chord[1] * 0.02) / np.hypot(*chord)  # corner to chord distance
    assert plan.chord_error_mm[0] == pytest.approx(expected, abs=1e-12)
    assert plan.chord_error_mm[1] == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("machine", [CARTESIAN, POLAR, REDUNDANT], ids=lambda m: m.kinematics)
def test_contour_shorter_than_one_step_is_one_interval(machine):
    plan = postproc.plan(_part(Line((1.0, 1.0), (1.01, 1.0))), machine)
    assert plan.intervals == 1
    np.testing.assert_allclose(plan.contours[0].points_mm, [[1.0, 1.0], [1.01, 1.0]], atol=1e-15)
    if machine.kinematics != "polar":
        assert plan.chord_error_mm[0] <= 1e-9
        return
    # polar: r and θ linear in τ, an Archimedean piece; naive reference: its largest offset from y = 1
    tau = np.linspace(0.0, 1.0, 200_001)
    r0, r1 = math.hypot(1.0, 1.0), math.hypot(1.01, 1.0)
    t0, t1 = math.atan2(1.0, 1.0), math.atan2(1.0, 1.01)
    r, theta = r0 + tau * (r1 - r0), t0 + tau * (t1 - t0)
    expected = np.max(np.abs(r * np.sin(theta) - 1.0))
    assert plan.chord_error_mm[0] == pytest.approx(expected, rel=1e-6)


def test_closed_contour_whose_end_meets_the_start_within_tolerance(tmp_path):
    import ezdxf

    doc = ezdxf.new()
    doc.header["$INSUNITS"] = 4
    msp = doc.modelspace()
    corners = [(0, 0), (1, 0), (1, 1), (0, 1), (0, 5e-5)]  # 50 nm short of closing
    for a, b in zip(corners[:-1], corners[1:]):
        msp.add_line(a, b)
    path = tmp_path / "square.dxf"
    doc.saveas(path)
    part = postproc.read(path)
    assert len(part.contours) == 1
    contour = part.contours[0]
    assert contour.closed and contour.length == pytest.approx(4.0, abs=1e-4)
    plan = postproc.plan(part, CARTESIAN)
    assert plan.intervals == 80
    np.testing.assert_allclose(plan.contours[0].points_mm[0], plan.contours[0].points_mm[-1], rtol=0, atol=1e-12)
    # the snapped start moved 50 nm, so samples miss the corners by at most that: errors below it
    assert plan.chord_error_mm.max() <= 5e-5


@pytest.mark.parametrize("center", [(0.0, 0.0), (1e4, 1e4), (-1e4, 3e3)])
def test_arc_far_from_the_origin_keeps_the_sun_closed_form(center):
    """Cartesian arc error ρ − sqrt(ρ² − c²/4) (Sun et al.) with c = 2ρ sin(Δ/2), 1e4 mm away."""
    rho = 1.0
    machine = postproc.load_machine("cartesian")
    plan = postproc.plan(_part(Arc(center, rho, 0.3, math.pi / 2)), machine)
    n = math.ceil((math.pi / 2) / STEP_MM)
    assert plan.intervals == n
    chord = 2.0 * rho * math.sin((math.pi / 2) / n / (2.0 * rho))
    expected = rho - math.sqrt(rho * rho - chord * chord / 4.0)
    np.testing.assert_allclose(plan.chord_error_mm, expected, rtol=0, atol=1e-11)


# -- limits ----------------------------------------------------------------------------------
TINY = """\
name: tiny-xy
kinematics: cartesian
sampling_period_ms: 5
default_feed_mm_s: 10
max_feed_mm_s: 50
chord_tolerance_mm: 0.001
axes:
  X: {travel_mm: [-0.5, 0.5], max_velocity_mm_s: 5, max_acceleration_mm_s2: 100}
  Y: {travel_mm: [-0.25, 0.25], max_velocity_mm_s: 300, max_acceleration_mm_s2: 9810}
"""


def _expected_violations(points: np.ndarray, limits: dict, period_s: float) -> set:
    """Independent: velocities per interval, accelerations from rest to rest, positions."""
    out = set()
    for j, axis in enumerate("XY"):
        x = points[:, j]
        v = np.diff(x) / period_s
        a = np.diff(np.concatenate([[0.0], v, [0.0]])) / period_s
        vmax, amax, (lo, hi) = limits[axis]
        out |= {(axis, "velocity", k, round(abs(v[k]), 6), vmax) for k in range(len(v)) if abs(v[k]) > vmax}
        out |= {(axis, "acceleration", k, round(abs(a[k]), 6), amax) for k in range(len(a)) if abs(a[k]) > amax}
        out |= {(axis, "travel", k, round(x[k], 6), lo if x[k] < lo else hi) for k in range(len(x))
                if x[k] < lo or x[k] > hi}
    return out


def test_every_axis_violation_is_reported_with_axis_sample_value_and_limit(tmp_path):
    path = tmp_path / "tiny.yaml"
    path.write_text(TINY)
    machine = postproc.load_machine(path)
    part = _part(Line((0.0, 0.0), (1.0, 0.0)), Line((1.0, 0.0), (1.0, 0.3)))
    plan = postproc.plan(part, machine)
    got = {(v.axis, v.kind, v.sample, round(v.value, 6), v.limit) for v in plan.violations}
    limits = {"X": (5.0, 100.0, (-0.5, 0.5)), "Y": (300.0, 9810.0, (-0.25, 0.25))}
    expected = _expected_violations(plan.contours[0].points_mm, limits, 0.005)
    assert got == expected
    kinds = {(a, k) for a, k, *_ in got}
    assert {("X", "velocity"), ("X", "acceleration"), ("X", "travel"), ("Y", "travel")} <= kinds
    x_velocity = sorted(s for a, k, s, *_ in got if (a, k) == ("X", "velocity"))
    assert x_velocity == list(range(20))  # 10 mm/s > 5 mm/s in every X interval
    assert all(v.contour == 0 for v in plan.violations)
    assert "contour 0 sample 0: X velocity 10 mm/s exceeds 5 mm/s" in [v.describe() for v in plan.violations]


def _outputs(outdir: Path) -> list[str]:
    """Programs, velocity blocks and reports in ``outdir`` (a batch summary is not a program)."""
    if not outdir.exists():
        return []
    return sorted(p.name for p in outdir.iterdir() if p.name.endswith((".ngc", ".blocks.csv", ".report.json")))


def _cli(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "postproc.cli", *map(str, args)], capture_output=True, text=True,
                          timeout=300, cwd=str(cwd))


def test_strict_turns_violations_into_an_error_and_writes_nothing(tmp_path):
    machine = tmp_path / "tiny.yaml"
    machine.write_text(TINY)
    part = tmp_path / "line.ngc"
    part.write_text("G21 G90\nG0 X0 Y0 Z1\nG1 Z-0.1 F60\nG1 X1\nM2\n")
    outdir = tmp_path / "out"
    result = _cli(part, "--machine", machine, "-o", outdir, "--strict")
    assert result.returncode == 1
    assert result.stderr.splitlines() == [result.stderr.strip()]
    assert result.stderr.startswith(f"{part}: ")
    assert re.search(r": \d+ axis-limit violations.*, first: contour 0 sample 0: X velocity 10 mm/s exceeds 5 mm/s$",
                     result.stderr.strip())
    assert "Traceback" not in result.stderr
    assert _outputs(outdir) == []


# -- resource bounds ---------------------------------------------------------------------------
def test_plan_refuses_a_part_needing_more_than_max_intervals_without_allocating():
    part = Part((Contour((Line((0.0, 0.0), (1e6, 0.0)),)),), "long.ngc")
    tracemalloc.start()
    try:
        with pytest.raises(LimitError) as info:
            postproc.plan(part, CARTESIAN)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert type(info.value) is LimitError
    assert str(info.value) == ("long.ngc: sampling at 10 mm/s and 5 ms needs 20000000 intervals, more than the "
                               "limit of 10000000; raise the feed (--feed) or the limit (--max-intervals)")
    assert peak < 10_000_000  # the samples alone would be 160 MB


def test_max_intervals_is_configurable():
    part = _part(Line((0.0, 0.0), (1.0, 0.0)))
    with pytest.raises(LimitError, match=r"needs 20 intervals, more than the limit of 19;"):
        postproc.plan(part, CARTESIAN, max_intervals=19)
    assert postproc.plan(part, CARTESIAN, max_intervals=20).intervals == 20


def test_cli_refuses_a_part_needing_too_many_intervals(tmp_path):
    part = tmp_path / "long.ngc"
    part.write_text("G21 G90\nG0 X0 Y0 Z1\nG1 Z-0.1 F60\nG1 X999999\nM2\n")
    outdir = tmp_path / "out"
    result = _cli(part, "--machine", "cartesian", "-o", outdir)
    assert result.returncode == 1
    assert result.stderr == (f"{part}: sampling at 10 mm/s and 5 ms needs 19999980 intervals, more than the limit "
                             "of 10000000; raise the feed (--feed) or the limit (--max-intervals)\n")
    assert _outputs(outdir) == []


def test_huge_entity_count_is_read_or_refused_quickly(tmp_path):
    """50 000 LWPOLYLINE vertices (generated here, not committed): one contour, read in seconds."""
    import time

    head = "0\nSECTION\n2\nHEADER\n9\n$ACADVER\n1\nAC1015\n9\n$INSUNITS\n70\n4\n0\nENDSEC\n"
    vertices = "".join(f"10\n{i * 0.01:.2f}\n20\n{(i % 2) * 0.01:.2f}\n" for i in range(50_001))
    path = tmp_path / "zigzag.dxf"
    path.write_text(head + "0\nSECTION\n2\nENTITIES\n0\nLWPOLYLINE\n100\nAcDbEntity\n8\n0\n100\nAcDbPolyline\n"
                    "90\n50001\n70\n0\n" + vertices + "0\nENDSEC\n0\nEOF\n")
    start = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        part = postproc.read(path)
    assert time.perf_counter() - start < 30.0
    assert len(part.contours) == 1 and len(part.contours[0].segments) == 50_000
    assert part.length == pytest.approx(50_000 * math.sqrt(2) * 0.01, rel=1e-12)
