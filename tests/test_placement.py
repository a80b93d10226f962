"""Placement: the part rotated about its origin, the table centre put anywhere (--rotate, --table-center)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import postproc
from postproc.cli import main
from postproc.geometry import Arc, Contour, Line, Part, Spline
from postproc.placement import placed, rotated

SAMPLE = "samples/watch_plate.dxf"


def _part():
    outline = Contour((Line((0.0, 0.0), (2.0, 0.0)), Arc((2.0, 0.5), 0.5, -math.pi / 2, math.pi), Line((2.0, 1.0), (0.0, 1.0)), Line((0.0, 1.0), (0.0, 0.0))))
    spline = Contour((Spline([(0.2, 0.2), (0.6, 0.8), (1.0, 0.2), (1.4, 0.6)], [0, 0, 0, 0, 1, 1, 1, 1], 3, weights=[1.0, 2.0, 1.0, 1.0]),))
    return Part((outline, spline), "p.dxf")


def test_quarter_turn_is_exact():
    part = rotated(_part(), 90)
    line = part.contours[0].segments[0]
    assert line.start.tolist() == [0.0, 0.0] and line.end.tolist() == [0.0, 2.0]
    arc = part.contours[0].segments[1]
    assert arc.center.tolist() == [-0.5, 2.0] and arc.radius == 0.5 and arc.start_angle_rad == 0.0
    spline = part.contours[1].segments[0]
    assert spline.control_points[:, 0].tolist() == [-0.2, -0.8, -0.2, -0.6]
    assert spline.weights.tolist() == [1.0, 2.0, 1.0, 1.0]


@pytest.mark.parametrize("angle", [30.0, -123.4, 90.0, 400.0])
def test_rotation_moves_every_point_by_the_angle(angle):
    part = _part()
    turned = rotated(part, angle)
    a = math.radians(angle)
    rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    for old, new in zip(part.contours, turned.contours):
        assert new.length == pytest.approx(old.length, rel=1e-12)
        s = np.linspace(0.0, old.length, 41)
        np.testing.assert_allclose(new.point(s), old.point(s) @ rot.T, atol=1e-12)


def test_no_rotation_is_the_part_itself():
    part = _part()
    assert rotated(part, None) is part and rotated(part, 0.0) is part and rotated(part, 360.0) is part


def test_polar_plan_is_invariant_under_a_turn_of_part_and_centre():
    # the table turns the part anyway: the part rotated by 40° about its origin with the
    # table centre rotated with it cuts the same (to rounding)
    part = postproc.read(SAMPLE)
    machine = postproc.load_machine("polar")
    centre = np.array([1.0, -0.5])
    a = math.radians(40.0)
    turned_centre = np.array([math.cos(a) * centre[0] - math.sin(a) * centre[1], math.sin(a) * centre[0] + math.cos(a) * centre[1]])
    one = postproc.plan(part, placed(machine, centre), feed_mm_s=10)
    two = postproc.plan(rotated(part, 40.0), placed(machine, turned_centre), feed_mm_s=10)
    assert one.intervals == two.intervals
    np.testing.assert_allclose(two.joints[:, 0], one.joints[:, 0], atol=1e-12)  # radii
    np.testing.assert_allclose(two.chord_error_mm, one.chord_error_mm, rtol=1e-6, atol=1e-13)


def test_placed_machine_is_a_copy_with_the_centre():
    machine = postproc.load_machine("polar")
    moved = placed(machine, (1.5, -2.0))
    assert moved.table_center_mm.tolist() == [1.5, -2.0] and machine.table_center_mm.tolist() == [0.0, 0.0]
    assert moved.axes == machine.axes and moved.name == machine.name
    assert placed(machine, None) is machine
    with pytest.raises(postproc.PostprocError):
        placed(machine, (1.0, math.nan))


def test_cli_table_center_equals_a_machine_file_with_that_centre(tmp_path, capsys):
    text = (postproc.machine.bundled_machine_dir() / "polar.yaml").read_text().replace("table_center_mm: [0.0, 0.0]", "table_center_mm: [2.5, -1.25]")
    assert "[2.5, -1.25]" in text
    (tmp_path / "polar.yaml").write_text(text)
    for name, args in (("file", ["-m", str(tmp_path / "polar.yaml")]), ("option", ["-m", "polar", "--table-center=2.5,-1.25"])):
        with pytest.raises(SystemExit) as done:
            main([SAMPLE, *args, "-o", str(tmp_path / name), "--jobs", "1", "-q", "--no-feedrates"])
        assert done.value.code == 0
    one = (tmp_path / "file" / "watch_plate.blocks.csv").read_bytes()
    two = (tmp_path / "option" / "watch_plate.blocks.csv").read_bytes()
    assert one == two and len(one) > 1000
    summary = json.loads((tmp_path / "option" / "batch.json").read_text())["files"][0]["summary"]
    assert summary["table_center_mm"] == [2.5, -1.25] and summary["rotate_deg"] == 0.0


def test_cli_rotate_plans_the_rotated_part(tmp_path):
    with pytest.raises(SystemExit) as done:
        main([SAMPLE, "-m", "redundant", "--rotate", "90", "--keep-order", "-o", str(tmp_path), "--jobs", "1", "-q", "--no-feedrates"])
    assert done.value.code == 0
    plan = postproc.plan(rotated(postproc.read(SAMPLE), 90.0), "redundant", feedrates=False)
    summary = json.loads((tmp_path / "batch.json").read_text())["files"][0]["summary"]
    assert summary["intervals"] == plan.intervals and summary["rotate_deg"] == 90.0
    assert summary["chord_error_max_mm"] == pytest.approx(float(plan.chord_error_mm.max()), rel=1e-12)


@pytest.mark.parametrize("bad", ["1", "1,2,3", "a,b", "nan,0"])
def test_cli_bad_table_center_is_status_2(tmp_path, capsys, bad):
    with pytest.raises(SystemExit) as done:
        main([SAMPLE, "-m", "polar", f"--table-center={bad}", "-o", str(tmp_path)])
    assert done.value.code == 2
    assert capsys.readouterr().err.startswith("postproc: --table-center must be two finite numbers X,Y in mm")


def test_other_part_fields_survive_rotation_and_ordering():
    from postproc.ordering import order_contours

    part = Part(_part().contours, "p.ngc", drill_points_mm=[(2.0, 3.0, -1.0)])
    assert rotated(part, 90).drill_points_mm.tolist() == [[-3.0, 2.0, -1.0]]
    assert order_contours(part)[0].drill_points_mm.tolist() == [[2.0, 3.0, -1.0]]
    assert rotated(part, 90).source == "p.ngc"


def test_a_spiral_arc_rotates_with_the_part():
    from postproc.geometry import SpiralArc

    part = Part((Contour((SpiralArc((1.0, 0.0), 1.0, 1.2, 0.0, 2.0),)),))
    turned = rotated(part, 25.0)
    a = math.radians(25.0)
    rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    s = np.linspace(0.0, part.length, 21)
    np.testing.assert_allclose(turned.contours[0].point(s), part.contours[0].point(s) @ rot.T, atol=1e-12)


def test_a_helix_projection_rotates_with_the_part():
    from postproc.geometry import HelixProjection

    helix = HelixProjection.from_plane_arc(180, (1.0, 0.2, 0.0), (-1.0, 2.0, 0.3), (0.0, 0.0, 0.0), False, 1)
    part = Part((Contour((helix,)),))
    turned = rotated(part, 25.0)
    assert turned.contours[0].segments[0].kind == "helix"
    a = math.radians(25.0)
    rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    s = np.linspace(0.0, part.length, 21)
    np.testing.assert_allclose(turned.contours[0].point(s), part.contours[0].point(s) @ rot.T, atol=1e-12)
    np.testing.assert_allclose(turned.contours[0].curvature(s), part.contours[0].curvature(s), rtol=1e-10)
