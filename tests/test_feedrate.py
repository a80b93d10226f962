"""Maximum allowable feed per segment against closed forms."""

import math

import numpy as np
import pytest

import postproc
from postproc.feedrate import allowable_feeds
from postproc.geometry import Arc, Contour, Line, Part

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
    # the arc about the table centre: polar and redundant are exact, cartesian obeys Yeh & Hsu
    assert got[(0, 1, "cartesian")].feed_mm_s == pytest.approx(yeh_hsu(1.0, 1e-4), rel=1e-3)
    assert got[(0, 1, "redundant")].feed_mm_s == machine.max_feed_mm_s
    for r in got.values():
        assert r.time_s == pytest.approx(part.contours[0].segments[r.index].length / r.feed_mm_s)
