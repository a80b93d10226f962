"""Redundancy resolution against a brute-force global optimum, the fixed machines and limits."""

import math

import numpy as np
import pytest

from postproc.chord import ChordEvaluator
from postproc.geometry import Arc, Contour, Line, parametric
from postproc.kinematics import Cartesian, Polar, Redundant, polar_angles, resolve_redundancy

#: The bundled redundant machine: 3600 deg/s at T = 5 ms.
ALPHA_MAX = math.radians(3600) * 0.005

INVOLUTE = (lambda u: 2 * (np.cos(u) + u * np.sin(u)), lambda u: 2 * (np.sin(u) - u * np.cos(u)))
CURVES = {
    "involute": parametric(*INVOLUTE, 0.0, 1.0),
    "log spiral": parametric(lambda u: np.exp(u) * np.cos(u), lambda u: np.exp(u) * np.sin(u), 0.0, 0.5348),
    "power": parametric(lambda u: u**3 / 3, lambda u: u**2 / 2, 0.5, 1.309),
    "offset arc": type("P", (), {"contours": (Contour((Arc((0.7, 0.2), 0.4, 0.3, 2.0),)),)}),
}


def evaluator(contour, step=0.05, center=(0.0, 0.0)):
    n = max(1, math.ceil(contour.length / step - 1e-9))
    return ChordEvaluator(contour, np.linspace(0.0, contour.length, n + 1), center)


def brute_force_optimum(ev, intervals, limit=ALPHA_MAX):
    """Dense global scan of the exact error over the whole feasible range (4001 values,
    spacing 1.6e-4 rad), then two zooms of 401 values around the best: slow and simple."""
    sub = ev.take(intervals)
    grid = np.linspace(-limit, limit, 4001)
    errors = sub.errors_grid(np.broadcast_to(grid[:, None], (len(grid), len(intervals))))
    best = grid[errors.argmin(axis=0)]
    best_error = errors.min(axis=0)
    half = np.full(len(intervals), grid[1] - grid[0])
    for _ in range(2):
        local = best[None, :] + np.linspace(-2, 2, 401)[:, None] * half[None, :]
        local = np.clip(local, -limit, limit)
        e = sub.errors_grid(local)
        pick = e.argmin(axis=0)
        best = local[pick, np.arange(len(intervals))]
        best_error = np.minimum(best_error, e.min(axis=0))
        half = half * 4 / 400
    return best, best_error


@pytest.mark.parametrize("name", list(CURVES))
def test_within_one_percent_of_brute_force_and_never_worse_than_fixed_machines(name):
    ev = evaluator(CURVES[name].contours[0])
    result = resolve_redundancy(ev, max_alpha_rad=ALPHA_MAX)
    cartesian = ev.errors(0.0)
    polar = ev.errors(np.clip(-np.diff(polar_angles(ev.points)), -ALPHA_MAX, ALPHA_MAX))
    assert np.all(result.chord_error_mm <= np.minimum(cartesian, polar) + 1e-15)
    assert np.all(np.abs(result.alpha_rad) <= ALPHA_MAX)
    np.testing.assert_allclose(ev.errors(result.alpha_rad), result.chord_error_mm, rtol=0, atol=1e-15)
    pick = np.unique(np.linspace(0, len(ev) - 1, 7).astype(int))
    _, optimum = brute_force_optimum(ev, pick)
    got = result.chord_error_mm[pick]
    assert np.all(got <= np.maximum(optimum * 1.01, optimum + 1e-9)), (got, optimum)


def test_involute_about_the_table_centre_is_cut_exactly():
    ev = evaluator(CURVES["involute"].contours[0])
    result = resolve_redundancy(ev, max_alpha_rad=ALPHA_MAX)
    assert result.chord_error_mm.max() <= 1e-9
    # near the exact increments -(u_{k+1} - u_k) (s = u^2) the error grows only with the
    # square of the offset (3e-10 mm at 1e-3 rad), so alpha itself is known to ~1e-3 rad
    np.testing.assert_allclose(result.alpha_rad, -np.diff(np.sqrt(ev.s)), atol=1e-3)
    assert ev.errors(-np.diff(np.sqrt(ev.s))).max() < 1e-12


@pytest.mark.parametrize(
    "contour",
    [
        Contour((Line((0.0, 1.0), (1.0, 1.0)),)),
        Contour((Line((-0.3, 0.8), (0.9, 0.1)),)),
        Contour((Arc((0.0, 0.0), 1.0, 0.0, 1.0),)),
        Contour((Arc((0.0, 0.0), 0.3, 2.0, -3.0),)),
    ],
)
def test_lines_and_centred_arcs_are_exact(contour):
    ev = evaluator(contour, step=0.05)  # |Δθ| = 0.17 rad on the r = 0.3 arc: within the C limit
    assert resolve_redundancy(ev, max_alpha_rad=ALPHA_MAX).chord_error_mm.max() <= 1e-9


def test_c_velocity_limit_is_respected_and_error_degrades_gracefully():
    ev = evaluator(CURVES["log spiral"].contours[0])
    free = resolve_redundancy(ev, max_alpha_rad=ALPHA_MAX)
    needed = np.abs(free.alpha_rad).max()
    previous = free.chord_error_mm
    cartesian = ev.errors(0.0)
    for fraction in (0.5, 0.2, 0.05, 0.0):
        limit = fraction * needed
        limited = resolve_redundancy(ev, max_alpha_rad=limit)
        assert np.all(np.abs(limited.alpha_rad) <= limit + 1e-15)
        assert np.all(limited.chord_error_mm <= cartesian + 1e-15)
        # a tighter limit never helps (1 % slack for the optimiser)
        assert np.all(limited.chord_error_mm >= previous * 0.99 - 1e-12)
        previous = limited.chord_error_mm
    np.testing.assert_allclose(previous, cartesian, rtol=0, atol=1e-15)


def test_tolerance_objective_meets_tolerance_with_less_table_motion():
    ev = evaluator(CURVES["power"].contours[0])
    best = resolve_redundancy(ev, max_alpha_rad=ALPHA_MAX)
    tolerance = 2e-5
    lazy = resolve_redundancy(ev, max_alpha_rad=ALPHA_MAX, objective="tolerance", tolerance_mm=tolerance)
    reachable = best.chord_error_mm <= tolerance
    assert np.all(lazy.chord_error_mm[reachable] <= tolerance)
    np.testing.assert_allclose(lazy.chord_error_mm[~reachable], best.chord_error_mm[~reachable], rtol=0, atol=1e-15)
    assert np.all(np.abs(lazy.alpha_rad) <= np.abs(best.alpha_rad) + 1e-12)
    assert np.abs(lazy.alpha_rad).sum() < np.abs(best.alpha_rad).sum()


def test_objective_must_be_known():
    ev = evaluator(CURVES["power"].contours[0])
    with pytest.raises(ValueError, match="objective must be one of min-error, tolerance; got 'fast'"):
        resolve_redundancy(ev, objective="fast")


def test_inverse_kinematics_reproduce_the_part():
    """Forward kinematics of the joints give back the part points on all three machines."""
    contour = CURVES["log spiral"].contours[0]
    center = np.array([0.2, -0.1])
    ev = evaluator(contour, center=center)
    points = ev.points
    alpha = np.random.default_rng(5).uniform(-0.1, 0.1, len(ev))
    xy = Cartesian().inverse(points, np.zeros(len(ev)), center)
    np.testing.assert_allclose(xy, points + center, atol=1e-15)
    rc = Polar().inverse(points, Polar().increments(points), center)
    back = np.column_stack([rc[:, 0] * np.cos(-rc[:, 1]), rc[:, 0] * np.sin(-rc[:, 1])])
    np.testing.assert_allclose(back, points, atol=1e-14)
    assert np.all(rc[:, 0] >= 0)
    xyc = Redundant().inverse(points, alpha, center, start_angle_rad=0.3)
    phi = xyc[:, 2]
    np.testing.assert_allclose(np.diff(phi), alpha, atol=1e-15)
    rel = xyc[:, :2] - center
    back = np.column_stack([np.cos(-phi) * rel[:, 0] - np.sin(-phi) * rel[:, 1], np.sin(-phi) * rel[:, 0] + np.cos(-phi) * rel[:, 1]])
    np.testing.assert_allclose(back, points, atol=1e-14)


def test_acceleration_coupling_is_the_exhaustive_optimum_over_its_candidates():
    import itertools

    from postproc.kinematics.redundant import _sampled_grid, couple_increments

    ev = evaluator(CURVES["log spiral"].contours[0], step=0.2)  # 5 intervals
    limit, step = 0.02, 0.01
    preferred = resolve_redundancy(ev, max_alpha_rad=limit).alpha_rad
    got = couple_increments(ev, preferred, limit, step)
    # the same candidates, every combination (11^5), feasible from rest to rest
    grid = np.sort(np.concatenate([np.linspace(-limit, limit, 9), [0.0]]))
    cands = np.vstack([np.broadcast_to(grid[:, None], (len(grid), len(ev))), preferred[None, :]])
    cost = _sampled_grid(ev, cands)
    # every combination at once: (11^5, 5) candidate indices, the sequences feasible from rest
    # to rest, the least total cost among them
    combos = np.array(list(itertools.product(range(len(cands)), repeat=len(ev))))
    columns = np.arange(len(ev))
    alpha = cands[combos, columns]
    zero = np.zeros((len(combos), 1))
    feasible = np.all(np.abs(np.diff(np.hstack([zero, alpha, zero]), axis=1)) <= step * (1 + 1e-9), axis=1)
    best_total = cost[combos[feasible], columns].sum(axis=1).min()
    got_total = sum(cost[np.flatnonzero(np.isclose(cands[:, k], got[k], rtol=0, atol=0))[0], k] for k in range(len(ev)))
    assert got_total == pytest.approx(best_total, rel=1e-12, abs=1e-18)


def test_planned_redundant_program_respects_the_c_acceleration_limit():
    import postproc

    machine = postproc.load_machine("redundant")
    plan = postproc.plan(CURVES["involute"], machine, feedrates=False)
    assert not [v for v in plan.violations if v.axis == "C" and v.kind == "acceleration"]
    steps = np.abs(np.diff(np.concatenate([[0.0], plan.alpha_rad, [0.0]])))
    assert steps.max() <= machine.axes["C"].max_acceleration * 0.005**2 * (1 + 1e-9)
    cartesian = evaluator(CURVES["involute"].contours[0]).errors(0.0)
    # α = 0 throughout is feasible, so the coupled optimum (least total error) beats it
    assert plan.chord_error_mm.sum() <= cartesian.sum() * (1 + 1e-6)


def test_xy_velocity_limit_is_a_constraint_of_the_search():
    from postproc.kinematics.path import _rotate

    ev = evaluator(CURVES["involute"].contours[0])
    free = resolve_redundancy(ev, max_alpha_rad=ALPHA_MAX)
    p, q = ev.start_points, ev.end_points
    move = lambda a: np.hypot(*(_rotate(q, a) - p).T)  # noqa: E731
    chord = np.hypot(*(q - p).T)
    cap = 1.5 * chord.max()  # the cartesian move fits, the exact involute increments do not
    assert move(free.alpha_rad).max() > cap
    limited = resolve_redundancy(ev, max_alpha_rad=ALPHA_MAX, max_xy_step_mm=cap)
    assert move(limited.alpha_rad).max() <= cap * (1 + 1e-12)
    assert np.all(limited.chord_error_mm <= ev.errors(0.0) + 1e-15)
    assert np.all(limited.chord_error_mm >= free.chord_error_mm * 0.99 - 1e-12)


def test_coupled_steps_stay_within_the_limit_check():
    # the coupling's slack on |α_{k+1} − α_k| must sit inside the planner's limit check: the
    # watch plate once showed "C acceleration 36000 deg/s^2 exceeds 36000 deg/s^2"
    from pathlib import Path

    import postproc

    part = postproc.read(Path(__file__).resolve().parents[2] / "samples" / "watch_plate.dxf")
    plan = postproc.plan(part, postproc.load_machine("redundant"), feedrates=False)
    assert not [v.describe() for v in plan.violations if v.axis == "C"]


def test_lines_and_arcs_across_joints_within_one_percent_of_brute_force():
    """Intervals on one arc and across joints (a tangent one and corners) are searched on
    the closed forms; the reference scans the exact error on the Chebyshev pieces, both
    directed distances computed (an independent evaluation)."""
    from postproc import _kernels

    corner = Contour(
        (
            Line((2.0, -1.0), (2.0, 0.0)),
            Arc((1.0, 0.0), 1.0, 0.0, 1.2),
            Line((1.0 + math.cos(1.2), math.sin(1.2)), (0.2, 1.6)),
            Arc((0.2, 1.1), 0.5, math.pi / 2, 1.5),
        )
    )
    center = (0.4, -0.3)
    ev = evaluator(corner, step=0.07, center=center)
    kinds = ev.graphs[:, 0]
    pick = np.concatenate([np.flatnonzero(kinds == _kernels.LOCAL_PAIR), np.flatnonzero(kinds == _kernels.LOCAL_ARC)[::9]])
    assert np.sum(kinds == _kernels.LOCAL_PAIR) == 3
    result = resolve_redundancy(ev, max_alpha_rad=ALPHA_MAX)
    reference = ChordEvaluator(corner, ev.s, center, analytic=False, both_directions=True)
    np.testing.assert_allclose(reference.errors(result.alpha_rad), result.chord_error_mm, rtol=0, atol=1e-12)
    _, optimum = brute_force_optimum(reference, pick)
    got = result.chord_error_mm[pick]
    assert np.all(got <= np.maximum(optimum * 1.01, optimum + 1e-9)), (got, optimum)


def random_corner_contour(rng) -> Contour:
    """Six lines and arcs (r 0.3–1.5 mm) with corners of up to ±0.6 rad between them."""
    segments, point, heading = [], np.array([rng.uniform(1, 3), rng.uniform(-1, 1)]), rng.uniform(0, 2 * math.pi)
    for _ in range(6):
        if rng.random() < 0.5:
            end = point + rng.uniform(0.2, 0.8) * np.array([math.cos(heading), math.sin(heading)])
            segments.append(Line(point, end))
            point = end
        else:
            radius, sweep = rng.uniform(0.3, 1.5), rng.uniform(-1, 1)
            normal = heading + math.copysign(math.pi / 2, sweep)
            centre = point + radius * np.array([math.cos(normal), math.sin(normal)])
            arc = Arc(centre, radius, math.atan2(point[1] - centre[1], point[0] - centre[0]), sweep)
            segments.append(arc)
            point, heading = arc.end, heading + sweep
        heading += rng.uniform(-0.6, 0.6)
    return Contour(tuple(segments))


def test_corners_within_one_percent_of_brute_force():
    """Across a corner the exact error has a kink in α. The vertex's distance joins the
    sampled deviations, a point beyond a piece's end deviates by its distance, and the last
    polish samples densely; without the last two the worst here was 32 % and 1.3 % off."""
    from postproc import _kernels

    rng = np.random.default_rng(2)
    worst = 0.0
    for _ in range(6):
        contour = random_corner_contour(rng)
        center = (rng.uniform(-1, 1), rng.uniform(-1, 1))
        ev = evaluator(contour, step=0.07, center=center)
        pick = np.flatnonzero(ev.graphs[:, 0] == _kernels.LOCAL_PAIR)
        result = resolve_redundancy(ev, max_alpha_rad=ALPHA_MAX)
        polar = ev.errors(np.clip(-np.diff(polar_angles(ev.points)), -ALPHA_MAX, ALPHA_MAX))
        assert np.all(result.chord_error_mm <= np.minimum(ev.errors(0.0), polar) + 1e-15)
        reference = ChordEvaluator(contour, ev.s, center, analytic=False, both_directions=True)
        _, optimum = brute_force_optimum(reference, pick)
        worst = max(worst, np.max(result.chord_error_mm[pick] / optimum))
    assert worst <= 1.01
