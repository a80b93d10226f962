"""The setup advisor: feasible placements, closed-form best placement, brute force, outputs."""

from __future__ import annotations

import json
import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from shapely import contains_xy

import postproc
from postproc.advisor import advise, feasible_region
from postproc.cli import main
from postproc.errors import LimitError
from postproc.geometry import Arc, Contour, Line, Part
from postproc.ordering import order_contours
from postproc.placement import placed

SAMPLE = "samples/watch_plate.dxf"
CHROMIUM = shutil.which("chromium") or ("/usr/bin/chromium" if Path("/usr/bin/chromium").exists() else None)


def circle(cx, cy, r):
    return Contour((Arc((cx, cy), r, 0.0, 2 * math.pi),))


def bolt_plate():
    """A round plate of radius 8 about (12, 12) with a bore and six holes on a bolt circle."""
    holes = [circle(12 + 5 * math.cos(k * math.pi / 3), 12 + 5 * math.sin(k * math.pi / 3), 0.8) for k in range(6)]
    return Part(tuple(holes) + (circle(12, 12, 2.0), circle(12, 12, 8.0)), "bolt_plate.dxf")


def planned_time(part, machine, centre):
    plan = postproc.plan(part, placed(machine, centre), feed_mm_s="auto", feedrates=False)
    return plan.cycle_time_s, plan


def test_a_part_that_fits_no_placement_is_a_clear_error():
    long_bar = Part((Contour((Line((0, 0), (60, 0)), Line((60, 0), (60, 2)), Line((60, 2), (0, 2)), Line((0, 2), (0, 0)))),), "bar.dxf")
    with pytest.raises(LimitError, match=r"^bar\.dxf: the part does not fit the X travel in any placement: it needs a radius of at least 30\.0"):
        advise(long_bar, postproc.load_machine("polar"))
    with pytest.raises(LimitError, match=r"^bar\.dxf: the part does not fit the X, Y travel in any placement"):
        advise(long_bar, postproc.load_machine("redundant"))
    with pytest.raises(LimitError, match=r"^bar\.dxf: the part does not fit the X travel in this placement"):
        advise(long_bar, postproc.load_machine("cartesian"))


def test_cli_exit_status_1_and_one_line_when_nothing_fits(tmp_path, capsys):
    part = tmp_path / "bar.ngc"
    part.write_text("G21 G90 G17\nG0 X0 Y0\nG1 X60 Y0 F600\nG1 X60 Y2\nG1 X0 Y2\nG1 X0 Y0\nM2\n")
    with pytest.raises(SystemExit) as done:
        main(["advise", str(part), "--machine", "polar"])
    assert done.value.code == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "does not fit the X travel in any placement" in err


def test_feasible_region_of_the_polar_machine_is_the_discs_intersection():
    # a 4 x 2 rectangle: the centres within 25 mm of all four corners (the hull's vertices)
    part = Part((Contour((Line((0, 0), (4, 0)), Line((4, 0), (4, 2)), Line((4, 2), (0, 2)), Line((0, 2), (0, 0)))),))
    region, margin, bounded = feasible_region(part, postproc.load_machine("polar"))
    assert bounded and margin == 1e-6
    corners = np.array([(0, 0), (4, 0), (4, 2), (0, 2)])
    rng = np.random.default_rng(1)
    c = rng.uniform(-30, 30, size=(4000, 2))
    far = np.max(np.hypot(c[:, None, 0] - corners[None, :, 0], c[:, None, 1] - corners[None, :, 1]), axis=1)
    inside = contains_xy(region, c[:, 0], c[:, 1])
    from shapely import distance
    from shapely.geometry import LinearRing, Point

    ring = LinearRing(corners)
    near_path = np.array([distance(ring, Point(x, y)) for x, y in c])
    assert not np.any(inside & (far > 25.0))  # never outside the travel
    assert not np.any(inside & (near_path < 0.01))  # nor on the path (the table centre would be on it)
    assert np.all(inside[(far < 25.0 - 0.01) & (near_path > 0.011)])  # and nearly all of it (64 segments a quarter circle)
    assert np.count_nonzero(inside) > 1500  # about π·23² of the 60 × 60 square


CIRCLE_NGC = "G21 G90 G17\nG0 X5 Y1\nG1 X5 Y1 F600\nG2 X5 Y1 I-2 J0\nM2\n"  # radius 2 about (3, 1)


@pytest.fixture(scope="module")
def circle_advice():
    return advise(Part((circle(3.0, 1.0, 2.0),), "circle.dxf"), postproc.load_machine("polar"))


def test_single_circle_on_the_polar_machine_is_centred_on_the_table(circle_advice):
    # an arc about the table centre is cut exactly (an Archimedean spiral of zero pitch):
    # the best placement is the circle's centre
    advice = circle_advice
    part = Part((circle(3.0, 1.0, 2.0),), "circle.dxf")
    machine = postproc.load_machine("polar")
    assert advice.best.table_center_mm == pytest.approx((3.0, 1.0), abs=1e-9)
    assert advice.best.chord_error_max_mm < 1e-12
    centred, _ = planned_time(part, machine, (3.0, 1.0))
    assert advice.best.cycle_time_s == centred
    for off in ((3.4, 1.0), (3.0, 0.3), (8.0, 6.0), (0.0, 0.0)):
        assert planned_time(part, machine, off)[0] >= centred
    assert advice.drawing.cycle_time_s == planned_time(part, machine, (0.0, 0.0))[0]
    assert advice.gain_over_drawing == pytest.approx(advice.drawing.cycle_time_s / centred)
    assert advice.cartesian.cycle_time_s == planned_time(part, postproc.load_machine("cartesian"), (0.0, 0.0))[0]


def _brute_force(part, machine, region, n):
    xmin, ymin, xmax, ymax = region.bounds
    best = math.inf
    ordered = order_contours(part)[0]
    for x in np.linspace(xmin, xmax, n):
        for y in np.linspace(ymin, ymax, n):
            if not contains_xy(region, x, y):
                continue
            time_s, plan = planned_time(ordered, machine, (x, y))
            if not any(v.kind == "travel" for v in plan.violations):
                best = min(best, time_s)
    return best


@pytest.mark.parametrize(
    "name, machine_name, n",
    [("sample", "polar", 5), ("sample", "redundant", 4), ("bolt", "polar", 5)],
)
def test_advisor_at_least_as_fast_as_a_brute_force_grid(name, machine_name, n):
    part = postproc.read(SAMPLE) if name == "sample" else bolt_plate()
    machine = postproc.load_machine(machine_name)
    advice = advise(part, machine)
    region, _, _ = feasible_region(order_contours(part)[0], machine)
    grid_best = _brute_force(part, machine, region, n)
    assert math.isfinite(grid_best)
    assert advice.best.cycle_time_s <= grid_best
    assert advice.best.cycle_time_s <= advice.drawing.cycle_time_s or advice.drawing.travel_violations
    # the reported best is what the planner gives there (independently re-planned)
    again, plan = planned_time(order_contours(part)[0], machine, advice.best.table_center_mm)
    assert again == advice.best.cycle_time_s and not any(v.kind == "travel" for v in plan.violations)
    assert advice.best.chord_error_max_mm == float(plan.chord_error_mm.max())


def test_advice_is_reproducible_and_its_command_applies_it(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("circle.ngc").write_text(CIRCLE_NGC)
    part = postproc.read("circle.ngc")
    machine = postproc.load_machine("polar")
    one = advise(part, machine, seed=3)
    two = advise(part, machine, seed=3)
    assert one.best == two.best and [e.table_center_mm for e in one.evaluations] == [e.table_center_mm for e in two.evaluations]
    assert one.best.table_center_mm == pytest.approx((3.0, 1.0), abs=1e-9)
    with pytest.raises(SystemExit) as done:
        main(["advise", "circle.ngc", "--machine", "polar", "--seed", "3", "--json", "-o", "advice"])
    assert done.value.code == 0
    record = json.loads(capsys.readouterr().out)
    assert record["schema"] == "postproc.advice/1" and record["best"]["cycle_time_s"] == one.best.cycle_time_s
    assert record["gain_over_drawing"] == pytest.approx(one.drawing.cycle_time_s / one.best.cycle_time_s)
    assert json.loads(Path("advice/circle.advice.json").read_text())["best"] == record["best"]
    assert Path("advice/circle.advice.html").read_text().count("<svg") == 1
    words = record["command"].split()
    assert words == ["postproc", "circle.ngc", "--machine", "polar", "--feed", "auto", "--table-center=3,1"]
    with pytest.raises(SystemExit) as done:
        main(words[1:] + ["-o", "run", "--jobs", "1", "-q", "--no-feedrates"])
    assert done.value.code == 0
    summary = json.loads(Path("run/batch.json").read_text())["files"][0]["summary"]
    assert summary["cycle_time_s"] == one.best.cycle_time_s and summary["table_center_mm"] == [3.0, 1.0]
    capsys.readouterr()
    with pytest.raises(SystemExit) as done:  # the table
        main(["advise", "circle.ngc", "--machine", "polar"])
    out = capsys.readouterr().out
    assert done.value.code == 0 and "gain" in out and "--table-center=3,1" in out


def test_rotation_search_on_the_redundant_machine_and_invariance_on_the_polar():
    part = Part((Contour((Line((0, 0), (3, 0)), Line((3, 0), (3, 1)), Line((3, 1), (0, 1)), Line((0, 1), (0, 0)))),), "bar.dxf")
    polar = advise(part, postproc.load_machine("polar"), rotate=True)
    assert polar.rotation_invariant and {e.rotate_deg for e in polar.evaluations} == {0.0}
    # the drawing's placement puts the table centre on the bar's corner: singular, not planned
    assert polar.drawing.error.startswith("not planned: the part's path passes 0 mm from the table centre")
    assert polar.to_dict()["gain_over_drawing"] is None
    turned = advise(part, postproc.load_machine("cartesian"), rotate=True, angles_deg=[0.0, 45.0, 90.0])
    assert {e.rotate_deg for e in turned.evaluations} == {0.0, 45.0, 90.0}
    best = min(turned.evaluations, key=lambda e: e.cycle_time_s)
    assert turned.best.cycle_time_s == best.cycle_time_s


@pytest.mark.skipif(CHROMIUM is None, reason="chromium not installed")
def test_advice_page_renders_in_headless_chromium(tmp_path, circle_advice):
    from matplotlib.image import imread

    from postproc.advisor_report import write_advice

    page = write_advice(circle_advice, tmp_path, "circle")[1]
    text = page.read_text()
    assert text.count("<svg") == 1 and "<script" not in text and "best placement" in text
    png = tmp_path / "shot.png"
    run = subprocess.run(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking",
         f"--user-data-dir={tmp_path / 'profile'}", f"--screenshot={png}", "--window-size=1000,1200", page.as_uri()],
        capture_output=True, text=True, timeout=120,
    )
    assert run.returncode == 0 and png.exists()
    image = imread(png)
    assert image.shape[:2] == (1200, 1000)
    assert np.unique(image.reshape(-1, image.shape[-1]), axis=0).shape[0] > 50
