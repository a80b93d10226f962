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


def test_sub_contour_is_the_contour_of_those_segments_bit_for_bit():
    """The search's sub-contours (made from the whole contour's tables) hold the arrays
    ``Contour`` itself computes for the same segments: the search sees the same numbers."""
    from postproc.feedrate import _sub_contour

    spline = Spline(np.array([[1.0, 0.5], [1.6, 2.0], [2.2, 0.2], [2.6, 1.8]]), np.array([0.0] * 4 + [1.0] * 4), 3)
    whole = Contour(faceted_circle(12).segments + (Arc((3.0, 3.0), 0.7, 0.2, -2.0), spline, Line((5.0, 1.0), (2.0, 9.0))))
    take = np.array([0, 3, 4, 11, 12, 13, 14])
    got, want = _sub_contour(whole, take), Contour(tuple(whole.segments[i] for i in take), whole.z_mm)
    assert got.segments == want.segments and got.z_mm == want.z_mm
    for name in ("_offsets", "_kinds", "_table"):
        assert np.array_equal(getattr(got, name), getattr(want, name)), name
    assert set(want.__dict__) <= set(got.__dict__) | {"_feed_lengths"}
    s = np.linspace(0.0, want.length, 41)
    assert np.array_equal(got.point(s), want.point(s))
