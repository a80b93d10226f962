"""Bounded memory: planning and writing in blocks give the same bytes as one pass, and the
vectorized (printf-template) formatting of the program and the CSV equals formatting every
value on its own."""

import csv
import io
import math
import pickle
from pathlib import Path

import numpy as np
import pytest

import postproc
import postproc.fixed_increments as fixed_increments
import postproc.sampling as sampling
import postproc.writers.gcode as gcode
import postproc.writers.html as html_writer
from postproc import __version__
from postproc.geometry import Arc, Contour, Line, Part, Spline
from postproc.records import ContourPlan, Plan
from postproc.writers import write_outputs
from postproc.writers.blocks import block_chunks, block_header

SAMPLES = Path(__file__).resolve().parents[1] / "samples"
FORMATS = ("ngc", "csv", "json")


def _two_curves() -> Part:
    """Two short contours for the (slow) redundancy search: an arc off the table centre
    and an involute-like parametric curve."""
    curve = postproc.parametric(lambda u: 1.0 + u * np.cos(3 * u), lambda u: 0.5 + u * np.sin(3 * u), 0.2, 0.5)
    arc = Contour((Arc((0.8, -0.4), 0.3, 0.0, 1.5), Line((0.8 + 0.3 * math.cos(1.5), -0.4 + 0.3 * math.sin(1.5)), (0.5, 0.0))))
    return Part((arc, curve.contours[0]), source="two.ngc")


@pytest.fixture(scope="module")
def parts():
    return {"watch": postproc.read(SAMPLES / "watch_plate.dxf"), "two": _two_curves()}


def _outputs(part, machine, outdir: Path, formats=FORMATS, feed=None) -> dict:
    plan = postproc.plan(part, machine, feed_mm_s=feed, feedrates=False)
    return {p.suffix: p.read_bytes() for p in write_outputs(plan, outdir, formats=formats)}


@pytest.mark.parametrize(
    "machine, part_name, feed",
    # --feed auto puts a sample on every segment joint
    [("cartesian", "watch", None), ("polar", "watch", None), ("polar", "watch", "auto"), ("redundant", "two", None)],
)
def test_tiny_chunks_write_the_same_bytes(tmp_path, monkeypatch, parts, machine, part_name, feed):
    part = parts[part_name]
    whole = _outputs(part, machine, tmp_path / "whole", feed=feed)
    assert whole[".csv"].count(b"\n") > 20
    for plan_chunk, write_chunk in ((7, 5), (2, 1)):
        monkeypatch.setattr(sampling, "PLAN_CHUNK", plan_chunk)
        monkeypatch.setattr(gcode, "WRITE_CHUNK", write_chunk)
        chunked = _outputs(part, machine, tmp_path / f"chunked-{plan_chunk}", feed=feed)
        for suffix in whole:
            assert chunked[suffix] == whole[suffix], f"{machine} {suffix} differs with chunks {plan_chunk}/{write_chunk}"


def test_tiny_chunks_draw_the_same_page(tmp_path, monkeypatch, parts):
    monkeypatch.setattr(html_writer, "REDUNDANT_COMPARISON_MAX_INTERVALS", 0)
    monkeypatch.setattr(html_writer, "MAX_PLOT_POINTS", 40)  # thinned plots: envelopes, path groups
    whole = _outputs(parts["watch"], "cartesian", tmp_path / "whole", ("html",))
    monkeypatch.setattr(sampling, "PLAN_CHUNK", 3)
    monkeypatch.setattr(gcode, "WRITE_CHUNK", 5)
    assert _outputs(parts["watch"], "cartesian", tmp_path / "chunked", ("html",)) == whole


def test_thinned_plot_data_is_the_full_figure_data_thinned(monkeypatch, parts):
    monkeypatch.setattr(html_writer, "MAX_PLOT_POINTS", 40)
    monkeypatch.setattr(gcode, "WRITE_CHUNK", 7)
    plan = postproc.plan(parts["watch"], "polar", feedrates=False)
    streamed = html_writer.plot_data(plan, redundant_max_intervals=0)
    full = html_writer.thin_figure_data(html_writer.figure_data(plan, redundant_max_intervals=0), plan.tolerance_mm)
    np.testing.assert_array_equal(streamed.path_segments_mm, full.path_segments_mm)
    np.testing.assert_array_equal(streamed.path_ratio, full.path_ratio)
    assert len(streamed.path_ratio) == 40 and streamed.samples == full.samples == plan.intervals + len(plan.contours)
    for name in ("chord", "position", "velocity"):
        mine, theirs = getattr(streamed, name), getattr(full, name)
        assert list(mine) == list(theirs)
        for key in mine:
            for a, b in zip(mine[key], theirs[key]):
                np.testing.assert_array_equal(a, b)
            assert len(mine[key][0]) <= 40 + len(plan.contours)
    assert streamed.chord_max_mm == full.chord_max_mm and streamed.notes == full.notes


def test_plan_arrays_are_the_contour_arrays(parts):
    plan = postproc.plan(parts["watch"], "polar", feedrates=False)
    joints = plan.joints
    assert plan.joints is joints  # kept while held
    np.testing.assert_array_equal(joints, np.concatenate([cp.joints[:-1] for cp in plan.contours]))
    np.testing.assert_array_equal(
        plan.joint_velocities, np.concatenate([np.diff(cp.joints, axis=0) for cp in plan.contours]) / plan.period_s
    )
    np.testing.assert_array_equal(plan.chord_error_mm, np.concatenate([cp.chord_error_mm for cp in plan.contours]))
    copy = pickle.loads(pickle.dumps(plan))  # the weak cache does not travel
    np.testing.assert_array_equal(copy.joints, joints)
    first = plan.contours[0]
    np.testing.assert_array_equal(first.points_mm[3:9], first.points_at(slice(3, 9)))
    np.testing.assert_allclose(first.points_mm, first.contour.point(first.s_mm), rtol=0, atol=1e-15)


# ----------------------------------------------------------------------------- formatting


def _fmt_reference(value: float, decimals: int) -> str:
    text = f"{value:.{decimals}f}"
    if text.startswith("-") and float(text) == 0.0:
        text = text[1:]
    return text


def _program_reference(plan, title: str) -> str:
    """The program formatted one value at a time (the writer before vectorization)."""
    machine = plan.machine
    period, decimals = machine.sampling_period_s, machine.decimals
    safe_z = max([c.contour.z_mm for c in plan.contours] or [0.0]) + plan.clearance_mm
    lines = [
        f"(postproc {__version__}: {title} on {machine.name}, {machine.kinematics} kinematics)",
        f"(feed {plan.feed_mm_s:g} mm/s, sampling period {period * 1e3:g} ms, "
        f"{plan.intervals} intervals, cutting time {plan.cycle_time_s:.3f} s)",
        f"(joint words rounded to {decimals} decimals: path error <= {gcode.quantization_bound_mm(plan):.3g} mm)",
        "G21 G90 G17 G94 G40 G49 G61.1",
        f"G0 Z{_fmt_reference(safe_z, decimals)}",
        "G4 P0",
    ]
    for cp in plan.contours:
        words = []
        for row in cp.joints:
            values = [math.degrees(v) if machine.axes[n].rotary else float(v) for n, v in zip(plan.joint_names, row)]
            words.append(" ".join(f"{n}{_fmt_reference(v, decimals)}" for n, v in zip(plan.joint_names, values)))
        lines += [
            f"(contour {cp.index}: {cp.intervals} intervals, length {cp.contour.length:.6f} mm)",
            f"G0 {words[0]}",
            "G4 P0",
            f"G1 Z{_fmt_reference(cp.contour.z_mm, decimals)} F{_fmt_reference(plan.feed_mm_s * 60.0, 3)}",
            f"G93 G64 P{plan.tolerance_mm / 2:.{max(decimals, 9)}f} Q0",
        ]
        lines += [f"G1 {w} F{_fmt_reference(60.0 / period, 3)}" for w in words[1:]]
        lines += ["G4 P0", "G94 G61.1", f"G0 Z{_fmt_reference(safe_z, decimals)}", "G4 P0"]
    return "\n".join(lines + ["M2"]) + "\n"


def _csv_reference(plan, decimals: int = 9) -> str:
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(block_header(plan))
    t0 = 0.0
    for cp in plan.contours:
        t = t0 + np.arange(cp.intervals) * plan.period_s
        t0 += cp.intervals * plan.period_s
        for k in range(cp.intervals):
            row = [str(cp.index), str(k), f"{t[k]:.6f}", f"{cp.s_mm[k]:.{decimals}f}"]
            for part in (cp.joints[k], (cp.joints[k + 1] - cp.joints[k]) / plan.period_s):
                for name, v in zip(plan.joint_names, part):
                    row.append(_fmt_reference(math.degrees(v) if plan.machine.axes[name].rotary else float(v), decimals))
            row.append(f"{cp.chord_error_mm[k]:.6e}")
            row.append(f"{(cp.s_mm[k + 1] - cp.s_mm[k]) / plan.period_s:.6f}")
            row.append("programmed")
            writer.writerow(row)
    return out.getvalue()


#: Joint values that stress the formatting: minus zero, values that round to minus zero at
#: 6 and at 9 decimals, rounding boundaries, large and huge magnitudes.
AWKWARD = np.array(
    [
        0.0, -0.0, -1e-300, -1e-12, -4e-10, -4.9e-7, -5e-7, -5.000001e-7, 5e-7, -1e-6, 1.5e-6, 2.5e-6,
        0.1234565, -0.1234565, 1.0000005, -2.0000015, 0.125, -0.0000005, 1e6, -1e6, 123456789.12345679,
        2.0**53, -(2.0**53) - 2.0, 1e15 + 0.3, -1e17, 3.0e22, -1.7976931348623157e308, 1e-320,
    ]
)


def _awkward_plan(machine_name: str, seed: int) -> Plan:
    machine = postproc.load_machine(machine_name)
    rng = np.random.default_rng(seed)
    joints_count = len(machine.joint_names)
    contours = []
    for index, count in enumerate((len(AWKWARD) + 3, 11)):
        contour = Contour((Line((1.0, 0.5 * index), (2.0, 0.5 * index)),), z_mm=-0.05 * index)
        values = np.concatenate([AWKWARD, rng.normal(scale=10.0, size=3)])[:count]
        columns = [np.roll(values, shift) for shift in range(joints_count)]
        columns[0][1:3] = [0.0, -0.0]  # equal positions: +0 and -0 velocities
        if joints_count > 1:
            columns[1][4:6] = [-1e-12, -1e-12 - 1e-15]  # a tiny negative velocity
        joints = np.column_stack(columns)
        if machine.axes[machine.joint_names[-1]].rotary:  # C in rad: some degrees round to -0
            joints[:, -1] = np.where(np.abs(joints[:, -1]) < 1e3, joints[:, -1], np.radians(joints[:, -1] % 360.0))
        n = count - 1
        errors = np.abs(rng.normal(scale=1e-4, size=n))
        errors[:3] = [0.0, 1e-20, 12345.678]
        s = np.linspace(0.0, contour.length, count)
        contours.append(ContourPlan(index, contour, s, np.zeros(n), joints, errors, np.zeros(2)))
    return Plan(Part(tuple(cp.contour for cp in contours), source="awkward.ngc"), machine, 10.0, 1e-4, tuple(contours), ())


@pytest.mark.filterwarnings("ignore:overflow encountered")  # velocities of ±1.8e308 mm
@pytest.mark.parametrize("machine", ["cartesian", "polar", "redundant"])
@pytest.mark.parametrize("chunk", [100_000, 4])
def test_vectorized_formatting_equals_per_value_formatting(tmp_path, monkeypatch, machine, chunk):
    monkeypatch.setattr(gcode, "WRITE_CHUNK", chunk)
    plan = _awkward_plan(machine, seed=len(machine))
    program, blocks = write_outputs(plan, tmp_path, formats=("ngc", "csv"))
    expected_program = _program_reference(plan, "awkward")
    assert program.read_text(encoding="utf-8") == expected_program
    assert " X0.000000 " in expected_program and "-0.000000 " not in expected_program  # the cases occur
    expected_csv = _csv_reference(plan)
    assert blocks.read_text(encoding="utf-8") == expected_csv
    assert ",0.000000000," in expected_csv and ",-0.000000000" not in expected_csv
    assert "e+308" not in expected_csv and "1797693134862315708145274237317043567980" in expected_csv  # %f, not %g
    assert "".join(block_chunks(plan)) == expected_csv.split("\n", 1)[1]


def test_format_rows_strips_only_minus_zero_words():
    text = gcode.format_rows(
        "G1 X%.3f Y%.3f\n", [np.array([-0.0, -0.0004, -0.0005, -0.0006, 0.0]), np.array([-1e-9, -10.0, 1e-9, -0.0, -0.01])],
        strip=((" X", 3), (" Y", 3)),
    )
    # -0.0005 is a little above 0.0005 in binary: it rounds away from zero, to -0.001
    assert text == "G1 X0.000 Y0.000\nG1 X0.000 Y-10.000\nG1 X-0.001 Y0.000\nG1 X-0.001 Y0.000\nG1 X0.000 Y-0.010\n"
    assert gcode.format_rows("%d\n", [np.empty(0)]) == ""


@pytest.mark.parametrize("kinematics", ["cartesian", "polar"])
def test_streamed_comparison_errors_are_the_planners(monkeypatch, kinematics):
    import postproc.kinematics._base as base
    from postproc.kinematics import Cartesian, Polar

    # three turns around the table centre: the polar angle unwraps across the blocks
    arcs = tuple(Arc((0.0, 0.0), 1.0 + 0.1 * k, 2.0 * k, 2.0) for k in range(10))
    joined = []
    for a, b in zip(arcs, arcs[1:]):
        joined += [a, Line(a.end, b.start)]
    contour = Contour(tuple(joined + [arcs[-1]]))
    s = np.linspace(0.0, contour.length, 4001)
    fixed = Cartesian() if kinematics == "cartesian" else Polar()
    center = (0.05, -0.02)
    whole = fixed_increments.fixed_increments_errors(contour, s, fixed, center)[2]
    for plan_chunk, unwrap_block in ((7, 3), (100, 1), (1000, 1 << 20)):
        monkeypatch.setattr(sampling, "PLAN_CHUNK", plan_chunk)
        monkeypatch.setattr(base, "UNWRAP_BLOCK", unwrap_block)
        assert np.array_equal(fixed_increments.fixed_increments_errors_only(contour, s, fixed, center), whole)
        assert np.array_equal(fixed_increments.fixed_increments_errors(contour, s, fixed, center)[2], whole)


@pytest.mark.parametrize("kinematics", ["cartesian", "polar"])
def test_spline_contours_in_blocks_are_the_whole_bit_for_bit(monkeypatch, kinematics):
    """A contour with B-splines is planned in blocks too: a spline's arc-length inversion
    is compiled one arc length at a time, so its points, increments and chord errors are
    the same bits whatever the block (numpy's inversion, batched, differed when split)."""
    from postproc.kinematics import Cartesian, Polar

    def made():  # new segments: nothing inverted yet
        first = Spline([[1.0, 0.0], [1.4, 0.3], [1.2, 0.9], [0.6, 1.1], [0.2, 0.8]], [0, 0, 0, 0, 0.4, 1, 1, 1, 1], 3)
        second = Spline([first.end, [-0.2, 0.4], [-0.6, 0.7], [-0.9, 0.2]], [0, 0, 0, 0.5, 1, 1, 1], 2, [1.0, 0.7, 1.3, 1.0])
        return Contour((Line((1.0, -0.5), (1.0, 0.0)), first, second, Arc((-0.4, 0.2), 0.5, math.pi, 1.0)))

    contour = made()
    assert not sampling.closed_form(contour) and sampling.samplewise(contour)
    s = np.linspace(0.0, contour.length, 1201)
    fixed = Cartesian() if kinematics == "cartesian" else Polar()
    whole = fixed_increments.fixed_increments_errors(contour, s, fixed, (0.05, -0.02))
    for plan_chunk in (7, 100):
        monkeypatch.setattr(sampling, "PLAN_CHUNK", plan_chunk)
        for fresh in (made(), contour):  # nothing remembered, and remembered
            blocked = fixed_increments.fixed_increments_errors(fresh, s, fixed, (0.05, -0.02))
            for got, want in zip(blocked, whole):
                assert np.array_equal(got, want)
        assert np.array_equal(fixed_increments.fixed_increments_errors_only(contour, s, fixed, (0.05, -0.02)), whole[2])
