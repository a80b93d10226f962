"""Maximum allowable feed per segment against closed forms."""

import math

import numpy as np
import pytest

import postproc
from postproc.feedrate import allowable_feeds
from postproc.geometry import Arc, Contour, Line, Part, Spline

T = 0.005


def yeh_hsu(rho, delta, period=T):
    """f_max = (2/T) sqrt(rho^2 - (rho - delta)^2): the chord whose sagitta is delta."""
    return 2.0 / period * math.sqrt(rho**2 - (rho - delta) ** 2)


def feeds_by(results):
    return {(r.contour, r.index, r.kinematics): r for r in results}


@pytest.mark.parametrize("rho, delta", [(1.0, 1e-4), (0.3, 1e-4), (2.0, 1e-5), (0.5, 1e-6)])
def test_cartesian_arc_matches_yeh_hsu(rho, delta):
    part = Part((Contour((Arc((0.2, -0.1), rho, 0.5, 1.3),)),))
    machine = postproc.load_machine("cartesian")
    got = allowable_feeds(part, machine, tolerance_mm=delta, kinematics=("cartesian",))[0]
    assert got.limit == "chord"
    assert got.feed_mm_s == pytest.approx(yeh_hsu(rho, delta), rel=1e-3)
    assert got.chord_error_mm <= delta


def test_line_runs_at_the_feed_cap_and_polar_centred_arc_is_bounded_by_c_velocity():
    machine = postproc.load_machine("polar")
    omega = machine.axes["C"].max_velocity
    radius = 0.05
    part = Part((Contour((Line((-1.0, 0.5), (1.0, 0.5)),)), Contour((Arc((0.0, 0.0), radius, 0.0, 2.0),))))
    got = feeds_by(allowable_feeds(part, machine, tolerance_mm=1e-4))
    assert got[(0, 0, "cartesian")].feed_mm_s == machine.max_feed_mm_s
    assert got[(0, 0, "cartesian")].limit == "max feed"
    centred = got[(1, 0, "polar")]
    # exact path, so only the table speed limits it: f <= r * omega_max (as Fanuc G12.1 does)
    assert centred.limit == "C velocity"
    assert centred.feed_mm_s == pytest.approx(radius * omega, rel=1e-6)
    assert centred.chord_error_mm < 1e-12


def test_redundant_is_never_slower_than_cartesian_or_polar():
    machine = postproc.load_machine("redundant")
    e1 = np.array([math.cos(1.0), math.sin(1.0)])
    part = Part((Contour((Line((2, 0), (1, 0)), Arc((0, 0), 1.0, 0.0, 1.0), Arc(0.7 * e1, 0.3, 1.0, 1.5))),))
    got = feeds_by(allowable_feeds(part, machine, tolerance_mm=1e-4))
    for j in range(3):
        red = got[(0, j, "redundant")].feed_mm_s
        assert red >= got[(0, j, "cartesian")].feed_mm_s * (1 - 1e-9)
        assert red >= got[(0, j, "polar")].feed_mm_s * (1 - 1e-9)
    # the arc about the table centre: polar and redundant are exact; cartesian obeys Yeh & Hsu,
    # and its last interval, across the joint into the r = 0.3 arc, binds it below that
    assert got[(0, 1, "cartesian")].feed_mm_s <= yeh_hsu(1.0, 1e-4) * (1 + 1e-3)
    alone = feeds_by(allowable_feeds(Part((Contour((Arc((0, 0), 1.0, 0.0, 1.0),)),)), machine, tolerance_mm=1e-4))
    assert alone[(0, 0, "redundant")].feed_mm_s == machine.max_feed_mm_s
    for r in got.values():
        assert r.time_s == pytest.approx(part.contours[0].segments[r.index].length / r.feed_mm_s)


def from_segment_start(contour, j, feed_mm_s, period=T):
    """Samples of segment j from its start at step f·T, the last one across its end (within the
    contour), as the allowable feed defines them."""
    offsets = np.append(contour.segment_offsets, contour.length)
    step = feed_mm_s * period
    full = int(math.floor((offsets[j + 1] - offsets[j]) / step * (1 + 1e-12)))
    s = offsets[j] + step * np.arange(full + 1)
    if j < len(contour.segments) - 1:
        s = np.append(s, min(offsets[j] + step * (full + 1), contour.length))
    elif s[-1] < offsets[j + 1] - 1e-12 and full < 2:
        s = np.linspace(offsets[j], offsets[j + 1], 3)
    return s


def faceted_circle(n=720, radius=1.0):
    a = np.linspace(0.0, 2 * math.pi, n + 1)
    p = np.column_stack([3 + radius * np.cos(a), 3 + radius * np.sin(a)])
    return Contour(tuple(Line(x, y) for x, y in zip(p[:-1], p[1:])))


def test_allowable_feed_holds_on_every_interval_of_its_segment_and_across_its_joint():
    """Every interval of a segment sampled from its start at its allowable feed, the one across
    its end included, is within the tolerance (a circle of 720 G1 facets: each facet alone is
    a line, every error is across joints; a spline of varying curvature), and on the spline 2 %
    faster misses (the facets' errors are not monotone in the feed: the joints fall elsewhere)."""
    from postproc.chord import ChordEvaluator

    machine = postproc.load_machine("cartesian")
    spline = Spline(np.array([[1.0, 0.5], [1.6, 2.0], [2.2, 0.2], [2.6, 1.8], [3.4, 0.4], [4.0, 1.2]]),
                    np.concatenate([[0.0] * 4, [1 / 3, 2 / 3], [1.0] * 4]), 3)
    for contour in (faceted_circle(), Contour((spline,))):
        got = allowable_feeds(Part((contour,)), machine, tolerance_mm=1e-4, kinematics=("cartesian",))
        tight = 0
        for r in got:
            s = from_segment_start(contour, r.index, r.feed_mm_s)
            errors = ChordEvaluator(contour, s).errors(0.0)
            assert errors.max() <= 1e-4 * (1 + 1e-9), (r.index, errors.max())
            if r.limit == "chord":
                faster = ChordEvaluator(contour, from_segment_start(contour, r.index, r.feed_mm_s * 1.02)).errors(0.0)
                tight += faster.max() > 1e-4
        if contour.segments[0].kind == "spline":
            assert tight == sum(r.limit == "chord" for r in got) == 1
    # the facets are no line at the feed cap: their joints bind them near the circle's own feed
    # (but the last ones, whose interval across the joint stops where the contour ends)
    facets = allowable_feeds(Part((faceted_circle(),)), machine, tolerance_mm=1e-4, kinematics=("cartesian",))
    assert max(r.feed_mm_s for r in facets[:600]) < 10.0


@pytest.mark.parametrize("kinematics, policy", [("cartesian", "optimize"), ("polar", "optimize"), ("redundant", "optimize"), ("redundant", "polar")])
def test_a_segment_has_the_same_numbers_evaluated_alone_or_with_the_others(kinematics, policy):
    """The search evaluates only the segments still searching (and verifies again only those
    it lowered): each segment's errors and limit scales are the ones it has when every
    segment is evaluated, bit for bit — its interval across its joint included, which runs
    on over the short facets after it."""
    from postproc.feedrate import _evaluate, _limits_for

    machine = postproc.load_machine("redundant")
    spline = Spline(np.array([[1.0, 0.5], [1.6, 2.0], [2.2, 0.2], [2.6, 1.8]]), np.array([0.0] * 4 + [1.0] * 4), 3)
    circle = faceted_circle(40)  # a contour of its own, then a line, an arc and a spline
    whole = Contour(circle.segments + (Line((5.0, 1.0), (5.0, 1.4)), Arc((5.5, 1.4), 0.5, math.pi, -1.5), spline))
    n = len(whole.segments)
    follows = np.ones(n, dtype=bool)
    follows[[len(circle.segments) - 1, n - 1]] = False
    rng = np.random.default_rng(7)
    feeds = rng.uniform(2.0, 40.0, n)
    axes = _limits_for(machine, kinematics)
    for pairs in (6, None):
        all_errors, all_model, all_scales = _evaluate(whole, machine, kinematics, feeds, 1e-4, axes, policy, follows, pairs)
        some = np.array([0, 3, 4, 17, 39, 40, 42, n - 1])
        errors, model, scales = _evaluate(whole, machine, kinematics, feeds, 1e-4, axes, policy, follows, pairs, some)
        assert np.array_equal(errors, all_errors[some]) and np.array_equal(model, all_model[some])
        assert scales.keys() == all_scales.keys()
        for name in scales:
            if kinematics == "redundant":
                # X, Y turned with the table by the angle so far: the same to rounding, 1e-9 (an XY
                # acceleration of rounding noise, 1e-12 mm/s², is a scale of 1e7 or none at all)
                cap = 1e6
                np.testing.assert_allclose(np.minimum(scales[name], cap), np.minimum(all_scales[name][some], cap), rtol=1e-9, atol=0.0, err_msg=name)
            else:
                assert np.array_equal(scales[name], all_scales[name][some]), name


def oracle_part() -> Part:
    """Sharp corners (a star), lines and arcs tangent (a rounded rectangle), a spline, and a
    pass close by the table centre: every segment longer than an interval at the feed cap
    (0.25 mm), so each interval across a joint ends on the next segment."""
    a = np.linspace(0.0, 2 * math.pi, 11)[:-1]
    r = np.where(np.arange(10) % 2 == 0, 2.0, 0.9)
    star = np.column_stack([4 + r * np.cos(a), 4 + r * np.sin(a)])
    star_contour = Contour(tuple(Line(star[i], star[(i + 1) % 10]) for i in range(10)))
    w, h, q = 2.0, 1.0, 0.5
    rounded = Contour((
        Line((-3 + q, -3), (-3 + w - q, -3)), Arc((-3 + w - q, -3 + q), q, -math.pi / 2, math.pi / 2),
        Line((-3 + w, -3 + q), (-3 + w, -3 + h - q + 0.6)), Arc((-3 + w - q, -3 + h - q + 0.6), q, 0.0, math.pi / 2),
        Line((-3 + w - q, -3 + h + 0.6), (-3 + q, -3 + h + 0.6)),
    ))
    spline = Contour((Spline(np.array([[1.0, -2.5], [1.6, -1.0], [2.2, -2.8], [2.6, -1.2], [3.4, -2.6]]),
                             np.concatenate([[0.0] * 4, [0.5], [1.0] * 4]), 3),))
    centre = Contour((Line((-1.0, 0.05), (1.0, 0.05)), Arc((1.0, 0.55), 0.5, -math.pi / 2, math.pi)))
    return Part((star_contour, rounded, spline, centre))


@pytest.mark.parametrize("tolerance_mm", [1e-4, 1e-2])
def test_the_fast_analysis_gives_the_numbers_of_the_slow_reference(tolerance_mm, monkeypatch):
    """The analysis as it was (tests/feedrate_reference.py: every trial on a contour of the
    segments still searching, every verification round on every segment) and the fast one
    (each segment's intervals on the whole contour, only the lowered segments verified
    again) give every segment the same allowable feed to 1e-9 and the same binding limit, on
    the three kinematics of the redundant machine (its three ways of moving the table); at
    the looser tolerance the axis limits bind at the corners and near the table centre.
    The reference verifies on every interval too (``VERIFY_EVERY_INTERVAL``), as the
    analysis now does (with 16 pairs its chord errors are those of fewer intervals), and
    measures cartesian chords by the closed form (``EXACT_CARTESIAN_CHORDS``); where
    its verification rounds end with no verified feed (the spline at 1e-2: its worst
    intervals far from the pairs), the analysis searches again on every interval, and its
    feed is checked on every interval here instead."""
    import feedrate_reference

    from postproc.chord import ChordEvaluator

    monkeypatch.setattr(feedrate_reference, "VERIFY_EVERY_INTERVAL", True)
    monkeypatch.setattr(feedrate_reference, "EXACT_CARTESIAN_CHORDS", True)
    machine = postproc.load_machine("redundant")
    part = oracle_part()
    fast = allowable_feeds(part, machine, tolerance_mm=tolerance_mm)
    slow = feedrate_reference.allowable_feeds(part, machine, tolerance_mm=tolerance_mm)
    assert len(fast) == len(slow) == 3 * sum(len(c.segments) for c in part.contours)
    limits = set()
    searched_again = {}
    for f, s in zip(fast, slow):
        assert (f.contour, f.index, f.kinematics) == (s.contour, s.index, s.kinematics)
        if s.feed_mm_s == 0.0 and f.feed_mm_s > 0.0 and f.kinematics == "cartesian":
            contour = part.contours[f.contour]
            sampled = from_segment_start(contour, f.index, f.feed_mm_s, machine.sampling_period_s)
            exact = ChordEvaluator(contour, sampled, analytic=False, both_directions=True).errors(0.0)
            assert f.limit == "chord" and exact.max() <= tolerance_mm * (1 + 1e-9)
            assert exact.max() == pytest.approx(f.chord_error_mm, rel=1e-9)
            searched_again[(f.contour, f.index)] = f.feed_mm_s
            continue
        if f.kinematics == "redundant" and f.limit.endswith("(C locked)") and (f.contour, f.index) in searched_again:
            # the redundant machine's table locked: that cartesian feed, above the reference's
            assert f.feed_mm_s == searched_again[(f.contour, f.index)] >= s.feed_mm_s
            continue
        assert f.feed_mm_s == pytest.approx(s.feed_mm_s, rel=1e-9, abs=0.0), (f, s)
        assert f.limit == s.limit
        if math.isnan(s.chord_error_mm):  # infeasible: no verified feed
            assert math.isnan(f.chord_error_mm) and f.feed_mm_s == 0.0
        else:
            assert f.chord_error_mm == pytest.approx(s.chord_error_mm, rel=1e-9, abs=1e-15)
        limits.add(f.limit.split(" (")[0])
    assert {"chord", "max feed"} <= limits
    assert len(searched_again) == (tolerance_mm > 1e-3)
    if tolerance_mm > 1e-3:
        assert any("acceleration" in x or "velocity" in x for x in limits), limits


def bumped_spline(bump_at: int, span_mm: float = 60.0, count: int = 121, height_mm: float = 0.004) -> Spline:
    """A long, gently curved cubic B-spline (a sine of 0.2 mm over ``span_mm``) with one
    control point raised by ``height_mm``: a short bend of high curvature in hundreds of
    intervals of low error."""
    x = np.linspace(0.0, span_mm, count)
    y = 0.2 * np.sin(x / span_mm * 2 * math.pi)
    y[bump_at] += height_mm
    knots = np.concatenate([[0.0] * 3, np.linspace(0.0, 1.0, count - 2), [1.0] * 3])
    return Spline(np.column_stack([x, y]), knots, 3)


@pytest.mark.parametrize("bump_at", [47, 74, 88])
def test_a_long_spline_meets_the_tolerance_on_every_interval_its_worst_far_from_the_pairs(bump_at):
    """The feed of a segment of hundreds of intervals whose worst interval
    (a short bend) lies between the pairs the search and the old verification sampled holds
    on every interval: recomputed on the pieces, both directed distances, at the reported
    feed. The analysis as it was (16 pairs, ``feedrate_reference``) reports a feed that
    misses there."""
    import feedrate_reference

    from postproc.chord import ChordEvaluator

    machine = postproc.load_machine("cartesian")
    contour = Contour((bumped_spline(bump_at),))
    part = Part((contour,))

    def exact_errors(feed):
        return ChordEvaluator(contour, from_segment_start(contour, 0, feed), analytic=False, both_directions=True).errors(0.0)

    got = allowable_feeds(part, machine, tolerance_mm=1e-4, kinematics=("cartesian",))[0]
    errors = exact_errors(got.feed_mm_s)
    assert len(errors) >= 200
    assert errors.max() <= 1e-4 * (1 + 1e-9)
    assert errors.max() == pytest.approx(got.chord_error_mm, rel=1e-9)
    assert got.limit == "chord" and got.feed_mm_s < machine.max_feed_mm_s
    old = feedrate_reference.allowable_feeds(part, machine, tolerance_mm=1e-4, kinematics=("cartesian",))[0]
    assert exact_errors(old.feed_mm_s).max() > 1.01e-4


@pytest.mark.parametrize("machine_name", ["cartesian", "polar"])
def test_a_part_above_the_comparison_limit_has_its_own_kinematics_feeds_and_a_note(machine_name, monkeypatch):
    """Above FEED_COMPARISON_MAX_SEGMENTS segments the plan's own kinematics alone has
    allowable feeds, the same numbers as when all three are computed, and the report (JSON,
    segment CSV, HTML page, summary) says which kinematics were left out; at the limit all
    three, as before."""
    import postproc.analysis as analysis
    from postproc.writers import report_dict, segment_csv_chunks
    from postproc.writers.html import render_html

    part = Part((Contour((Line((1.0, 0.5), (2.0, 0.5)), Arc((2.0, 1.0), 0.5, -math.pi / 2, math.pi / 2),
                          Line((2.5, 1.0), (2.5, 2.0)))), Contour((Arc((-1.0, -1.0), 0.4, 0.0, 2.0),))))
    own = machine_name
    rows = {}
    for limit in (4, 3):
        monkeypatch.setattr(analysis, "FEED_COMPARISON_MAX_SEGMENTS", limit)
        plan = postproc.plan(part, machine_name)
        feeds = plan.analysis.segment_feeds
        report = report_dict(plan)
        csv_header = next(iter(segment_csv_chunks(plan))).strip().split(",")
        page = render_html(plan, report=report)
        rows[limit] = {(f.contour, f.index, f.kinematics): (f.feed_mm_s, f.limit) for f in feeds}
        if limit == 4:  # 4 segments: all three kinematics
            assert {f.kinematics for f in feeds} == {"cartesian", "polar", "redundant"}
            assert "allowable_feed_notes" not in report and "allowable_feed_notes" not in plan.analysis.summary()
            assert {f"max_feed_mm_s_{k}" for k in ("cartesian", "polar", "redundant")} <= set(csv_header)
            assert set(report["machining_time_s"]["at_max_feed"]) == {"cartesian", "polar", "redundant"}
        else:
            assert {f.kinematics for f in feeds} == {own} and len(feeds) == 4
            (note,) = report["allowable_feed_notes"]
            others = [k for k in ("cartesian", "polar", "redundant") if k != own]
            assert all(k in note for k in others) and "4 segments, more than 3" in note
            assert plan.analysis.summary()["allowable_feed_notes"] == [note]
            assert [c for c in csv_header if c.startswith("max_feed")] == [f"max_feed_mm_s_{own}"]
            assert set(report["machining_time_s"]["at_max_feed"]) == {own}
            assert all(set(row["max_feed_mm_s"]) == {own} for row in report["segments"])
            import html as html_module

            assert html_module.escape(note) in page
    # the plan's own feeds are the same numbers either way
    assert rows[3] == {key: value for key, value in rows[4].items() if key[2] == own}


def test_a_redundant_part_above_the_search_limit_has_its_locked_table_feeds_and_a_note(monkeypatch):
    """Above REDUNDANT_SEARCH_MAX_SEGMENTS segments the redundant machine's allowable feed is
    its table locked only: the cartesian search on its X, Y (the same numbers as the
    cartesian machine's on the same axes), every limit named "(C locked)", never above the
    feed of its three policies, and a note in the report says so."""
    import postproc.analysis as analysis
    from postproc.writers import report_dict

    part = Part((Contour((Line((1.0, 0.5), (2.0, 0.5)), Arc((2.0, 1.0), 0.5, -math.pi / 2, math.pi / 2),
                          Line((2.5, 1.0), (2.5, 2.0)))), Contour((Arc((-1.0, -1.0), 0.4, 0.0, 2.0),))))
    machine = postproc.load_machine("redundant")
    full = {(f.contour, f.index): f for f in postproc.plan(part, machine).analysis.segment_feeds if f.kinematics == "redundant"}
    monkeypatch.setattr(analysis, "REDUNDANT_SEARCH_MAX_SEGMENTS", 3)
    plan = postproc.plan(part, machine)
    locked = {(f.contour, f.index): f for f in plan.analysis.segment_feeds if f.kinematics == "redundant"}
    cartesian = allowable_feeds(part, machine, kinematics=("cartesian",))
    assert len(locked) == 4
    for c in cartesian:
        f = locked[(c.contour, c.index)]
        assert f.feed_mm_s == c.feed_mm_s and f.limit == f"{c.limit} (C locked)"
        assert f.feed_mm_s <= full[(c.contour, c.index)].feed_mm_s
    notes = report_dict(plan)["allowable_feed_notes"]
    assert any("table locked only" in n and "4 segments, more than 3" in n for n in notes)


def test_an_interval_running_to_its_contours_end_ends_there_when_another_contour_follows():
    """The part's contours lie in one chain for the analysis: an interval that runs across
    the joints after its segment up to its contour's end ends at that contour's end point,
    not at the next contour's start (the same arc length in the chain). The feeds of a
    contour of short segments are the same numbers with another contour after it or alone."""
    a = np.linspace(0.0, 2 * math.pi, 61)
    ring = np.column_stack([np.cos(a), np.sin(a)])  # 60 facets of 0.1 mm, closed
    first = Contour(tuple(Line(p, q) for p, q in zip(ring[:-1], ring[1:])))
    second = Contour((Line((5.0, 5.0), (6.0, 5.0)),))
    machine = postproc.load_machine("cartesian")
    for kinematics in ("cartesian", "polar"):  # at 1e-2 mm an interval spans facets
        alone = allowable_feeds(Part((first,)), machine, tolerance_mm=1e-2, kinematics=(kinematics,))
        followed = allowable_feeds(Part((first, second)), machine, tolerance_mm=1e-2, kinematics=(kinematics,))[:60]
        assert [(f.feed_mm_s, f.limit, f.chord_error_mm) for f in followed] == [(f.feed_mm_s, f.limit, f.chord_error_mm) for f in alone]
        assert min(f.feed_mm_s for f in alone[-3:-1]) > 1.0


def test_a_segment_whose_error_is_a_saw_tooth_just_over_the_tolerance_gets_a_feed(tmp_path):
    """A facet of a drawing of short lines and bulge arcs (the benchmark's ``dxf_part``, its
    contour 45) whose interval across the joint is just over the tolerance at the start
    feed, and again at each slightly lower trial of the power law (a saw-tooth in the feed):
    the search used to creep down, never bisect, and report it infeasible (feed 0). It is
    searched again upwards from the floor: a feed that holds on every interval (the general
    evaluator, both directed distances), and no segment of the contour is infeasible."""
    import ezdxf

    from postproc.chord import ChordEvaluator
    from postproc.readers import read

    rng = np.random.default_rng(3)  # benchmarks/throughput.py::dxf_part(segments=100_000), contour 45
    for c in range(46):
        r0, k = 3.0 + 17.0 * (c + 0.5) / 100, int(rng.integers(3, 9))
    th = np.linspace(0, 2 * math.pi, 1000, endpoint=False)
    r = r0 * (1 + 0.05 * np.sin(k * th))
    doc = ezdxf.new("R2010", units=4)
    doc.modelspace().add_lwpolyline(
        [(ri * math.cos(t), ri * math.sin(t), 0.05 if i % 4 == 3 else 0.0) for i, (ri, t) in enumerate(zip(r, th))],
        format="xyb", close=True,
    )
    doc.saveas(tmp_path / "contour45.dxf")
    part = read(tmp_path / "contour45.dxf")
    machine = postproc.load_machine("cartesian")
    got = allowable_feeds(part, machine, tolerance_mm=1e-4, kinematics=("cartesian",))
    assert len(got) == 1000 and min(r.feed_mm_s for r in got) > 0.0
    contour = part.contours[0]
    # the two facets the search reported infeasible (their number in the contour as read)
    crept = [r for r in got if r.limit == "chord" and 16.0 < r.feed_mm_s < 17.0 and contour.segments[r.index].kind == "line"
             and abs(contour.segments[r.index].length - 0.0699074) < 1e-6]
    assert len(crept) == 2
    for r in crept:
        sampled = from_segment_start(contour, r.index, r.feed_mm_s, machine.sampling_period_s)
        exact = ChordEvaluator(contour, sampled, analytic=False, both_directions=True).errors(0.0)
        assert exact.max() <= 1e-4 * (1 + 1e-9) and exact.max() == pytest.approx(r.chord_error_mm, rel=1e-9)
        # the trials at and just below the start feed miss (the saw-tooth it crept down)
        above = ChordEvaluator(contour, from_segment_start(contour, r.index, 10.0, machine.sampling_period_s)).errors(0.0)
        assert above.max() > 1e-4


def test_a_helix_projection_has_the_cartesian_feed_of_a_brute_force():
    """A G18 helix's XY projection (a curve whose curvature grows along it): its allowable
    cartesian feed keeps every chord within the tolerance, and 0.2 % more does not,
    measured by brute force: 2001 points of the curve per interval against the interval's
    chord."""
    from postproc.geometry import HelixProjection

    helix = HelixProjection.from_plane_arc(180, (3.0, 1.0, 0.0), (1.0, 4.0, -2.0), (1.0, 0.0, 0.0), False, 0)
    contour = Contour((helix,))
    machine = postproc.load_machine("cartesian")
    got = allowable_feeds(Part((contour,)), machine, tolerance_mm=1e-4, kinematics=("cartesian",))[0]

    def brute(feed):
        s = from_segment_start(contour, 0, feed)
        t = np.linspace(0.0, 1.0, 2001)
        points = helix.point(s[:-1, None] + (s[1:] - s[:-1])[:, None] * t)  # (intervals, 2001, 2)
        p, q = points[:, :1], points[:, -1:]
        normal = np.concatenate([p[..., 1:] - q[..., 1:], q[..., :1] - p[..., :1]], axis=-1)
        normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
        return float(np.abs(np.sum((points - p) * normal, axis=-1)).max())

    assert got.limit == "chord" and 1.0 < got.feed_mm_s < machine.max_feed_mm_s
    assert brute(got.feed_mm_s) <= 1e-4 * (1 + 1e-6)
    assert brute(got.feed_mm_s) == pytest.approx(got.chord_error_mm, rel=1e-6)
    assert brute(got.feed_mm_s * 1.002) > 1e-4
