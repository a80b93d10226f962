"""The command-line side of issue 18: nothing to cut exits 2 and writes nothing, the options
the messages name exist, a part too large for the machine says so before planning, and
violations are summarised per axis and kind."""

from __future__ import annotations

import json
import warnings

import ezdxf
import numpy as np
import pytest
from typer.testing import CliRunner

import postproc
from postproc._extent import cannot_fit, part_extent_mm
from postproc.batch import run_batch
from postproc.cli import app
from postproc.geometry import Arc, Contour, Line, Part
from postproc.pipeline import Violation
from postproc.writers.report import VIOLATIONS_LISTED, violation_summary


def _invoke(*args):
    return CliRunner(mix_stderr=False).invoke(app, list(args)) if "mix_stderr" in CliRunner.__init__.__code__.co_varnames \
        else CliRunner().invoke(app, list(args))


def test_nothing_to_cut_exits_2_and_writes_nothing(tmp_path):
    part = tmp_path / "empty.ngc"
    part.write_text("(only a comment)\nG0 X1 Y1\nM2\n")
    out = tmp_path / "out"
    result = _invoke(str(part), "-m", "cartesian", "-o", str(out), "-q")
    assert result.exit_code == 2
    assert f"{part}: no contours to cut (no feed moves in the XY plane)" in (result.stderr if hasattr(result, "stderr") else result.output)
    assert not (out / "empty.ngc").exists() and not (out / "empty.blocks.csv").exists()


def test_max_intervals_is_an_option_and_the_limit_message_names_it(tmp_path):
    part = tmp_path / "line.ngc"
    part.write_text("G21 G0 X0 Y0\nG1 X1 F60\nM2\n")  # 1 mm at 10 mm/s, 5 ms: 20 intervals
    result = _invoke(str(part), "-m", "cartesian", "-o", str(tmp_path / "o"), "-q", "--max-intervals", "10", "--no-feedrates")
    assert result.exit_code == 1
    text = result.stderr if hasattr(result, "stderr") else result.output
    assert "needs 20 intervals, more than the limit of 10; raise the feed (--feed) or the limit (--max-intervals)" in text
    result = _invoke(str(part), "-m", "cartesian", "-o", str(tmp_path / "o"), "-q", "--max-intervals", "20", "--no-feedrates")
    assert result.exit_code == 0


def test_gcode_interpreter_option_is_checked(tmp_path):
    part = tmp_path / "line.ngc"
    part.write_text("G21 G0 X0 Y0\nG1 X1 F60\nM2\n")
    result = _invoke(str(part), "-m", "cartesian", "-o", str(tmp_path / "o"), "--gcode-interpreter", "grbl")
    assert result.exit_code == 2


def test_a_part_in_metres_is_refused_before_planning(tmp_path):
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 6  # metres: a 14 x 0.2 drawing is 14 000 x 200 mm
    msp = doc.modelspace()
    msp.add_lwpolyline([(0, 0), (14, 0), (14, 0.2), (0, 0.2)], close=True)
    path = tmp_path / "metres.dxf"
    doc.saveas(path)
    machine = postproc.load_machine("cartesian")
    batch = run_batch([path], machine, tmp_path / "out", jobs=1, feedrates=False)
    (result,) = batch.files
    assert result.status == "failed" and result.error_kind == "planning"
    assert result.error == (f"{path}: the part is 14000 × 200 mm, the X travel is 50 mm: it cannot fit in any "
                            "placement (a drawing in other units? check $INSUNITS or G20/G21)")
    assert "plan_s" not in result.timings


def test_cannot_fit_on_each_kinematics():
    square = Part((Contour(tuple(Line(a, b) for a, b in [((0, 0), (40, 0)), ((40, 0), (40, 40)), ((40, 40), (0, 40)),
                                                           ((0, 40), (0, 0))])),))
    circle = Part((Contour((Arc([0.0, 0.0], 30.0, 0.0, 2 * np.pi),)),))
    low, high = part_extent_mm(circle)
    np.testing.assert_allclose(low, [-30, -30], atol=1e-12)  # the arc's extremes are sampled points
    np.testing.assert_allclose(high, [30, 30], atol=1e-12)
    cartesian = postproc.load_machine("cartesian")  # ±25 mm strokes
    assert cannot_fit(square, cartesian) is None  # 40 mm < 50 mm stroke: fits when placed
    assert "the X travel is 50 mm" in cannot_fit(circle, cartesian)
    for name in ("polar", "redundant"):
        machine = postproc.load_machine(name)
        reach = max(abs(v) for a in machine.axes.values() if a.unit == "mm" for v in a.travel_display)
        big = Part((Contour((Arc([0.0, 0.0], 1.01 * reach * (1.5 if name == "redundant" else 1.0), 0.0, 2 * np.pi),)),))
        assert cannot_fit(big, machine) is not None
        assert cannot_fit(Part((Contour((Arc([0.0, 0.0], 0.5 * reach, 0.0, 2 * np.pi),)),)), machine) is None


def test_violations_are_summarised_per_axis_and_kind():
    violations = [Violation("X", "travel", 0, i, 30.0 + i, 25.0, "mm") for i in range(1000)]
    violations += [Violation("Y", "velocity", 1, 7, -400.0, 300.0, "mm/s"), Violation("Y", "velocity", 1, 9, 350.0, 300.0, "mm/s")]
    summary = violation_summary(violations)
    assert [(r["axis"], r["kind"], r["count"], r["worst"]) for r in summary] == [
        ("X", "travel", 1000, 1029.0), ("Y", "velocity", 2, -400.0)]
    assert summary[0]["first"] == [{"contour": 0, "sample": i, "value": 30.0 + i} for i in range(5)]
    assert VIOLATIONS_LISTED == 100


def test_report_lists_at_most_100_violations_and_the_summary_all(tmp_path):
    path = tmp_path / "wide.ngc"
    path.write_text("G21 G0 X20 Y0\nG1 X40 F600\nM2\n")  # 15 mm beyond the +25 mm X travel
    machine = postproc.load_machine("cartesian")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        batch = run_batch([path], machine, tmp_path / "out", jobs=1, feedrates=False, formats=("ngc", "csv", "json"))
    (result,) = batch.files
    assert result.status == "ok"
    report = json.loads((tmp_path / "out" / "wide.report.json").read_text())
    count = report["violation_count"]
    assert count > VIOLATIONS_LISTED
    assert len(report["violations"]) == VIOLATIONS_LISTED
    (row,) = report["violation_summary"]
    assert (row["axis"], row["kind"], row["count"], row["unit"]) == ("X", "travel", count, "mm")
    assert row["worst"] == pytest.approx(40.0, abs=1e-9) and row["limit"] == 25.0
    assert result.summary["violation_summary"][0]["count"] == count


def test_drill_points_are_listed_in_the_report_and_the_summary(tmp_path):
    path = tmp_path / "holes.ngc"
    path.write_text("G21 G90 G0 X0 Y0 Z5\nG1 Z-0.1 F60\nG1 X1\nG0 Z5\nG81 X2 Y3 Z-1 R1 F30\nX4 Y5\nG80\nM2\n")
    machine = postproc.load_machine("cartesian")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        batch = run_batch([path], machine, tmp_path / "out", jobs=1, feedrates=False)
    (result,) = batch.files
    report = json.loads((tmp_path / "out" / "holes.report.json").read_text())
    assert report["drill_points_mm"] == [[2.0, 3.0, -1.0], [4.0, 5.0, -1.0]]
    assert result.summary["drill_points"] == 2


def test_a_part_that_cannot_fit_is_refused_before_the_ordering(tmp_path, monkeypatch):
    """A drawing in metres with 400 contours: the refusal comes before the contours are
    ordered (the ordering is made to fail: it is never called)."""
    import postproc.ordering

    def never(*args, **kwargs):
        raise AssertionError("ordered a part that cannot fit")

    monkeypatch.setattr(postproc.ordering, "order_contours", never)
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 6  # metres: 20 x 20 holes 0.5 m apart in a 10.5 m square
    msp = doc.modelspace()
    msp.add_lwpolyline([(-0.25, -0.25), (10.25, -0.25), (10.25, 10.25), (-0.25, 10.25)], close=True)
    for i in range(20):
        for j in range(20):
            msp.add_circle((0.5 * i, 0.5 * j), 0.1)
    path = tmp_path / "many_metres.dxf"
    doc.saveas(path)
    machine = postproc.load_machine("polar")
    batch = run_batch([path], machine, tmp_path / "out", jobs=1, feedrates=False)
    (result,) = batch.files
    assert result.status == "failed" and result.error_kind == "planning", result.error
    assert result.error.startswith(f"{path}: the part is 10500 × 10500 mm, the linear axes reach ")
    assert result.error.endswith("it cannot fit in any placement (a drawing in other units? check $INSUNITS or G20/G21)")
    assert "order_s" not in result.timings and "plan_s" not in result.timings
