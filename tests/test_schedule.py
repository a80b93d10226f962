"""``--feed auto``: every schedule checked from the written program (not the planner's arrays):
the tolerance by a slow brute-force reference, every joint limit from the written joint words,
rest at the contour ends, samples on the part and on its corners; closed forms for a circle."""

import dataclasses
import math
import re

import numpy as np
import pytest
from test_chord import INVOLUTE, reference_errors

import postproc
from postproc.geometry import Arc, Contour, Line, Part, Spline, parametric
from postproc.schedule import limit_names

MACHINES = ("cartesian", "polar", "redundant")
#: Intervals checked against the brute-force reference per part: the planner's worst ones and
#: a seeded random sample of the rest.
WORST, RANDOM = 8, 8
#: Points per polyline of the reference: its sag is ~4e-7 of the interval's, < 1e-10 mm here.
REFERENCE_POINTS = 1601


def star(points=5, outer=2.0, inner=0.8, center=(3.0, 1.0)) -> Contour:
    """A closed star of sharp corners (lines), away from the table centre."""
    angles = np.arange(2 * points + 1) * math.pi / points
    radius = np.where(np.arange(2 * points + 1) % 2 == 0, outer, inner)
    p = np.column_stack([center[0] + radius * np.cos(angles), center[1] + radius * np.sin(angles)])
    return Contour(tuple(Line(a, b) for a, b in zip(p[:-1], p[1:])))


def slot_with_tiny_arcs() -> Contour:
    """A 2 mm slot whose ends are arcs of radius 0.02 mm, joined tangentially."""
    r, y0 = 0.02, 1.5
    return Contour(
        (
            Line((1.0, y0 - r), (3.0, y0 - r)),
            Arc((3.0, y0), r, -math.pi / 2, math.pi),
            Line((3.0, y0 + r), (1.0, y0 + r)),
            Arc((1.0, y0), r, math.pi / 2, math.pi),
        )
    )


def fit_point_spline() -> Contour:
    """A cubic B-spline of strongly varying curvature."""
    control = np.array([[1.0, 0.5], [1.6, 2.0], [2.2, 0.2], [2.6, 1.8], [3.4, 0.4], [4.0, 1.2]])
    degree = 3
    knots = np.concatenate([[0.0] * 4, [1 / 3, 2 / 3], [1.0] * 4])
    return Contour((Spline(control, knots, degree),))


def past_the_centre() -> Contour:
    """A line passing 0.05 mm from the table centre, then back by an arc."""
    return Contour((Line((-2.0, 0.05), (2.0, 0.05)), Arc((2.0, 0.55), 0.5, -math.pi / 2, math.pi), Line((2.0, 1.05), (-2.0, 1.05))))


def thesis_curves():
    """The involute (a = 2) and the log spiral, their first 1 mm, as in the thesis."""
    involute = parametric(*INVOLUTE, 0.0, 1.0)
    spiral = parametric(lambda u: np.exp(u) * np.cos(u), lambda u: np.exp(u) * np.sin(u), 0.0, math.log(1.0 + 1.0 / math.sqrt(2.0)))
    return [involute.contours[0], spiral.contours[0]]


PARTS = {
    "star": lambda: Part((star(),)),
    "tiny arcs": lambda: Part((slot_with_tiny_arcs(),)),
    "spline": lambda: Part((fit_point_spline(),)),
    "past the centre": lambda: Part((past_the_centre(),)),
    "thesis curves": lambda: Part(tuple(thesis_curves())),
    "watch plate": lambda: postproc.read("samples/watch_plate.dxf"),
}


def written_joints(program: str, joint_names) -> list[np.ndarray]:
    """Per contour, the joint positions the program commands: the rapid to the contour's start,
    then every G93 block's end point, (N+1, J) in display units (mm, deg)."""
    contours, current, inverse_time = [], None, False
    word = {name: re.compile(rf"\b{name}(-?\d+(?:\.\d+)?)") for name in joint_names}
    for line in program.splitlines():
        if line.startswith("("):
            continue
        values = [word[n].search(line) for n in joint_names]
        if line.startswith("G0") and all(values):
            current = [[float(v.group(1)) for v in values]]
        elif line.startswith("G93"):
            inverse_time = True
        elif line.startswith("G94"):
            if inverse_time and current:
                contours.append(np.array(current))
            inverse_time, current = False, None
        elif inverse_time and line.startswith("G1") and all(values):
            current.append([float(v.group(1)) for v in values])
    return contours


def check_written(plan, outdir) -> None:
    """The written program meets the tolerance and every limit, from rest to rest."""
    machine = plan.machine
    period = machine.sampling_period_s
    plan.write(outdir, stem="part")
    program = (outdir / "part.ngc").read_text()
    assert "feed schedule" in program.splitlines()[1]
    joints = written_joints(program, plan.joint_names)
    assert len(joints) == len(plan.contours)
    step = 10.0 ** -machine.decimals
    axes = [machine.axes[name] for name in plan.joint_names]
    for cp, q in zip(plan.contours, joints):
        assert len(q) == cp.intervals + 1
        v = np.diff(q, axis=0) / period
        zero = np.zeros((1, q.shape[1]))
        a = np.diff(np.vstack([zero, v, zero]), axis=0) / period  # at rest before and after
        for j, axis in enumerate(axes):
            vmax, amax = axis.to_display(axis.max_velocity), axis.to_display(axis.max_acceleration)
            assert np.abs(v[:, j]).max() <= vmax * (1 + 1e-9) + 2 * step / period, (axis.name, "velocity")
            assert np.abs(a[:, j]).max() <= amax * (1 + 1e-9) + 4 * step / period**2, (axis.name, "acceleration")
        # feeds within the cap; a sample on every corner of the contour
        feeds = np.diff(cp.s_mm) / period
        assert feeds.max() <= plan.feed_cap_mm_s * (1 + 1e-9)
        tangents = cp.contour.end_tangents
        for j in range(1, len(cp.contour.segments)):
            t1, t2 = tangents[j - 1, 1], tangents[j, 0]
            if abs(math.atan2(t1[0] * t2[1] - t1[1] * t2[0], t1 @ t2)) > 1e-6:
                corner = cp.contour.segment_offsets[j]
                assert np.min(np.abs(cp.s_mm - corner)) <= 1e-12 * max(1.0, corner)
        # the written points are the part's points (to the joint words' rounding)
        points = cp.points_mm
        if plan.kinematics == "cartesian":
            cut = q
        elif plan.kinematics == "polar":
            cut = np.column_stack([q[:, 0] * np.cos(-np.radians(q[:, 1])), q[:, 0] * np.sin(-np.radians(q[:, 1]))]) + machine.table_center_mm
        else:
            phi = np.radians(q[:, 2])
            rel = q[:, :2] - machine.table_center_mm
            cut = np.column_stack([np.cos(-phi) * rel[:, 0] - np.sin(-phi) * rel[:, 1], np.sin(-phi) * rel[:, 0] + np.cos(-phi) * rel[:, 1]])
            cut = cut + machine.table_center_mm
        radius = np.hypot(*(points - machine.table_center_mm).T).max()
        slack = 2 * step * (1 + (math.radians(1) * radius if plan.kinematics != "cartesian" else 0))
        assert np.abs(cut - points).max() <= slack
        exact = cp.contour.point(cp.s_mm)
        assert np.abs(points - exact).max() <= 1e-9


def check_chord(plan) -> None:
    """Every interval within the tolerance; the worst and a random sample of the intervals
    equal a brute-force Hausdorff reference to 1e-9 mm."""
    rng = np.random.default_rng(7)
    for cp in plan.contours:
        assert cp.chord_error_mm.max() <= plan.tolerance_mm
        worst = np.argsort(cp.chord_error_mm)[-WORST:]
        pick = np.unique(np.concatenate([worst, rng.choice(cp.intervals, min(RANDOM, cp.intervals), replace=False)]))
        ref = reference_errors(cp.contour, cp.s_mm, cp.alpha_rad, plan.machine.table_center_mm, intervals=pick, points=REFERENCE_POINTS)
        np.testing.assert_allclose(cp.chord_error_mm[pick], ref, atol=1e-9, rtol=0)


@pytest.mark.parametrize("name", list(PARTS))
@pytest.mark.parametrize("kinematics", MACHINES)
def test_schedule_meets_every_limit_from_the_written_program(name, kinematics, tmp_path):
    machine = postproc.load_machine(kinematics)
    plan = postproc.plan(PARTS[name](), machine, feed_mm_s="auto", feedrates=False)
    assert plan.violations == ()
    check_written(plan, tmp_path)
    check_chord(plan)
    assert set(np.unique(plan.limit_code)) <= set(range(len(limit_names(plan.joint_names))))


def test_redundant_never_slower_than_cartesian_with_the_same_axes():
    for name in ("star", "past the centre", "watch plate", "thesis curves"):
        part = PARTS[name]()
        cartesian = postproc.plan(part, postproc.load_machine("cartesian"), feed_mm_s="auto", feedrates=False)
        redundant = postproc.plan(part, postproc.load_machine("redundant"), feed_mm_s="auto", feedrates=False)
        assert redundant.cycle_time_s <= cartesian.cycle_time_s + 1e-12, name


def test_cartesian_circle_takes_the_chord_closed_form():
    """Yeh & Hsu: the longest chord meeting δ on radius ρ is c = 2√(2ρδ − δ²); the circle takes
    2πρ·T/c plus its ramps (from rest to ~5.7 mm/s takes under a millisecond at 1 g)."""
    machine = postproc.load_machine("cartesian")
    rho, delta, period = 1.0, machine.chord_tolerance_mm, machine.sampling_period_s
    plan = postproc.plan(Part((Contour((Arc((2.0, 1.0), rho, 0.0, 2 * math.pi),)),)), machine, feed_mm_s="auto", feedrates=False)
    closed = 2 * math.pi * rho * period / (2 * math.sqrt(2 * rho * delta - delta * delta))
    assert closed <= plan.cycle_time_s <= closed * 1.01 + 2 * period
    assert plan.chord_error_mm.max() <= delta


def bang_bang_s(angle_rad, max_velocity, max_acceleration) -> float:
    """Least time to turn an axis by ``angle_rad`` from rest to rest."""
    ramp = max_velocity**2 / max_acceleration
    if angle_rad <= ramp:
        return 2 * math.sqrt(angle_rad / max_acceleration)
    return 2 * max_velocity / max_acceleration + (angle_rad - ramp) / max_velocity


def test_polar_circle_about_the_centre_takes_the_bang_bang_time_of_its_table():
    """A circle about the table centre is cut exactly (the error is 0), so only C moves: its time
    is the bang-bang time of the table, capped by the feed (ω ≤ f_cap / ρ)."""
    machine = postproc.load_machine("polar")
    c = machine.axes["C"]
    period = machine.sampling_period_s
    for rho in (1.0, 4.0):
        plan = postproc.plan(Part((Contour((Arc((0.0, 0.0), rho, 0.0, 2 * math.pi),)),)), machine, feed_mm_s="auto", feedrates=False)
        omega = min(c.max_velocity, machine.max_feed_mm_s / rho)
        closed = bang_bang_s(2 * math.pi, omega, c.max_acceleration)
        # the discrete problem allows a little more than the continuous one at each end (the
        # first block's acceleration is its mean over one period), never less
        assert closed - 2 * period <= plan.cycle_time_s <= closed * 1.01 + 2 * period, rho
        assert plan.chord_error_mm.max() <= 1e-12
        assert np.unique(plan.limit_code).size >= 1


def test_polar_slows_down_near_the_table_centre_and_says_why():
    machine = postproc.load_machine("polar")
    plan = postproc.plan(PARTS["past the centre"](), machine, feed_mm_s="auto", feedrates=False)
    names = plan.limit_names
    cp = plan.contours[0]
    feeds = np.diff(cp.s_mm) / plan.period_s
    mid = 0.5 * (cp.s_mm[:-1] + cp.s_mm[1:])
    near = np.hypot(*(cp.contour.point(mid) - machine.table_center_mm).T) < 0.2
    assert feeds[near].max() < 0.5 * feeds[~near].max()
    bound = {names[k] for k in cp.limit_code[near]}
    assert bound & {"C velocity", "C acceleration", "chord"}, bound
    assert plan.violations == ()


def test_constant_feed_is_unchanged_by_the_scheduler():
    machine = postproc.load_machine("cartesian")
    part = PARTS["star"]()
    plan = postproc.plan(part, machine, feed_mm_s=10.0, feedrates=False)
    assert not plan.auto and plan.limit_code is None
    np.testing.assert_allclose(plan.feeds_mm_s, part.contours[0].length / plan.intervals / plan.period_s, rtol=1e-12)


def test_feed_cap_from_the_caller():
    machine = postproc.load_machine("cartesian")
    plan = postproc.plan(PARTS["star"](), machine, feed_mm_s="auto", max_feed_mm_s=7.0, feedrates=False)
    assert plan.feeds_mm_s.max() <= 7.0 * (1 + 1e-9)
    assert plan.feeds_mm_s.max() >= 6.9


@pytest.mark.parametrize(
    "machine_name, part_name, jerk",
    [("cartesian", "star", 2.0e5), ("cartesian", "watch plate", 1.0e5), ("polar", "star", 5.0e4), ("polar", "spline", 5.0e4)],
)
def test_jerk_limit_when_the_machine_file_gives_one(machine_name, part_name, jerk, tmp_path):
    """With a jerk limit on every axis (C a tenth of the number, in rad/s³) every third
    difference of the written joint positions is within it (to the joint words' rounding),
    from rest to rest. The watch plate at 10⁵ mm/s³ on the cartesian machine and the star at
    5·10⁴ on the polar machine are where the repairs alone leave samples over (by 23 % and
    52 %): the jerk-safe planning takes over there."""
    machine = postproc.load_machine(machine_name)
    axes = {n: dataclasses.replace(a, max_jerk=jerk / 10.0 if a.rotary else jerk) for n, a in machine.axes.items()}
    machine = dataclasses.replace(machine, axes=axes)
    plan = postproc.plan(PARTS[part_name](), machine, feed_mm_s="auto", feedrates=False)
    period = machine.sampling_period_s
    assert not plan.violations
    check_written(plan, tmp_path)  # the tolerance, velocities and accelerations, corners
    joints = written_joints((tmp_path / "part.ngc").read_text(), plan.joint_names)
    step = 10.0 ** -machine.decimals
    limit = np.array([machine.axes[name].to_display(machine.axes[name].max_jerk) for name in plan.joint_names])
    for q in joints:
        v = np.diff(q, axis=0) / period
        zero = np.zeros((1, q.shape[1]))
        a = np.diff(np.vstack([zero, v, zero]), axis=0) / period
        j = np.diff(np.vstack([zero, a, zero]), axis=0) / period
        assert np.all(np.abs(j).max(axis=0) <= limit * (1 + 1e-9) + 8 * step / period**3)


def test_searched_table_errors_are_the_whole_contour_evaluators():
    """The redundant machine's search remembers single intervals and couples in windows: the
    chord errors it reports are, on every interval, those of an evaluator of the whole
    written contour at the written increments; the increments meet the C acceleration from
    rest to rest."""
    from postproc.chord import ChordEvaluator

    machine = postproc.load_machine("redundant")
    plan = postproc.plan(PARTS["watch plate"](), machine, feed_mm_s="auto", feedrates=False)
    searched = [cp for cp in plan.contours if cp.mode == "searched"]
    assert searched
    step = machine.axes["C"].max_acceleration * machine.sampling_period_s**2
    for cp in searched:
        whole = ChordEvaluator(cp.contour, cp.s_mm, cp.table_center_mm).errors(cp.alpha_rad)
        np.testing.assert_allclose(cp.chord_error_mm, whole, rtol=0, atol=1e-12)
        assert np.abs(np.diff(np.concatenate([[0.0], cp.alpha_rad, [0.0]]))).max() <= step * (1 + 1e-9)


def test_window_coupling_is_the_least_cost_sequence():
    """``couple_window`` against every sequence of a small window: the least total cost that
    joins its neighbours with steps ≤ reach, and False when none does."""
    import itertools

    from postproc._kernels.schedule import couple_window

    rng = np.random.default_rng(7)
    for trial in range(40):
        c, w = 4, 5
        cands = np.sort(rng.uniform(-1.0, 1.0, (c, w)), axis=0)
        costs = rng.uniform(0.0, 1.0, (c, w))
        costs[rng.uniform(size=(c, w)) < 0.1] = np.inf
        before, after, reach = rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0.3, 1.0)
        best = np.inf
        for seq in itertools.product(range(c), repeat=w):
            a = cands[list(seq), np.arange(w)]
            path = np.concatenate([[before], a, [after]])
            if np.all(np.abs(np.diff(path)) <= reach):
                total = costs[list(seq), np.arange(w)].sum()
                best = min(best, total)
        out = np.empty(w)
        ok = couple_window(cands, costs, before, after, reach, np.empty(c), np.empty(c), np.empty((w, c), dtype=np.int64), out)
        assert ok == np.isfinite(best), trial
        if ok:
            chosen = [int(np.flatnonzero(cands[:, k] == out[k])[0]) for k in range(w)]
            assert costs[chosen, np.arange(w)].sum() == pytest.approx(best, rel=1e-12), trial
            assert np.all(np.abs(np.diff(np.concatenate([[before], out, [after]]))) <= reach)


def test_chord_bound_at_a_cusp_from_the_deflection_integral():
    """At a cusp of the curvature mismatch m(s) = 1/√(2as) (an involute's start, a = 2) the
    bound at s = 0 is the closed-form h* with (h/4)·∫₀ʰ m = δ, i.e. h*^{3/2} = 4δ·√(a/2), to
    the ladder's √2 (at the grid's first point past the cusp, 1e-12 mm from it; m is 0 on
    the cusp itself, as the involute's frame gives); where m is constant the point estimate
    stays."""
    from postproc.schedule import _integral_bound

    a, delta = 2.0, 1e-4
    s = np.concatenate([[0.0], np.geomspace(1e-12, 1.0, 6000)])
    m = np.concatenate([[0.0], 1.0 / np.sqrt(2 * a * s[1:])])
    point = np.where(m > 0, np.sqrt(8 * delta / np.where(m > 0, m, 1.0)), np.inf)
    h = _integral_bound(s, m, point, delta, 0.25)
    exact = (4 * delta * math.sqrt(a / 2)) ** (2 / 3)
    assert exact / math.sqrt(2) * 0.999 <= h[1] <= exact * 1.001
    assert h[1] > 10 * point[1]
    flat = np.full(len(s), 3.0)
    level = np.full(len(s), math.sqrt(8 * delta / 3.0))
    np.testing.assert_array_equal(_integral_bound(s, flat, level, delta, 0.25), level)
