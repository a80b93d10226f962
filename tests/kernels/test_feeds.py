"""The compiled cartesian trials of the allowable-feed search (``postproc._kernels.feeds``)
give the numbers of the numpy code they replace (``postproc.feedrate._evaluate`` and
``_iterate`` with the compiled path switched off), bit for bit: chains of lines and arcs
with corners, tangent joints and segments much shorter than an interval, several
contours in a row, trial feeds from far below to far above the segments' lengths."""

from __future__ import annotations

import math

import numpy as np
import pytest

import postproc
import postproc.feedrate as feedrate
from postproc.geometry import Arc, Contour, Line, Part


def random_chain(rng, count, start=(0.0, 0.0)):
    """A chain of ``count`` lines and arcs (lengths 0.005–0.6 mm, arcs of radius 0.05–3 mm
    turning either way, corners and tangent joints)."""
    segments = []
    point = np.array(start, dtype=np.float64)
    heading = rng.uniform(0, 2 * math.pi)
    for _ in range(count):
        length = float(np.exp(rng.uniform(math.log(0.005), math.log(0.6))))
        if rng.random() < 0.3:
            heading += rng.uniform(-2.5, 2.5)  # a corner
        if rng.random() < 0.5:
            end = point + length * np.array([math.cos(heading), math.sin(heading)])
            segments.append(Line(tuple(point), tuple(end)))
            point = end
        else:
            radius = float(rng.uniform(0.05, 3.0))
            sense = 1.0 if rng.random() < 0.5 else -1.0
            normal = np.array([-math.sin(heading), math.cos(heading)]) * sense
            center = point + radius * normal
            start_angle = math.atan2(point[1] - center[1], point[0] - center[0])
            sweep = sense * min(length / radius, 1.5 * math.pi)
            arc = Arc(tuple(center), radius, start_angle, sweep)
            segments.append(arc)
            point = np.asarray(arc.end, dtype=np.float64)
            heading += sweep
    return Contour(tuple(segments))


def joined(contours):
    whole = Contour(tuple(seg for c in contours for seg in c.segments))
    follows = np.concatenate([np.arange(len(c.segments)) < len(c.segments) - 1 for c in contours])
    return whole, follows


@pytest.fixture
def numpy_path(monkeypatch):
    """Run ``fn`` with the compiled path off: the numpy code it replaces."""

    def run(fn, *args, **kwargs):
        with monkeypatch.context() as m:
            m.setattr(feedrate, "_compiled_geometry", lambda *a: None)
            return fn(*args, **kwargs)

    return run


@pytest.mark.parametrize("machine_name", ["cartesian", "redundant"])
def test_the_compiled_trials_give_the_numpy_numbers(machine_name, numpy_path):
    rng = np.random.default_rng(11)
    machine = postproc.load_machine(machine_name)
    axes = {"X": machine.axes["X"], "Y": machine.axes["Y"]}
    whole, follows = joined([random_chain(rng, 60), random_chain(rng, 1, (5.0, 5.0)), random_chain(rng, 90, (-4.0, 2.0))])
    n = len(whole.segments)
    period = machine.sampling_period_s
    lengths = np.diff(np.append(whole.segment_offsets, whole.length))
    for trial in range(8):
        # feeds whose step is from 1e-3 of a segment to 40 segments
        feeds = lengths / period * np.exp(rng.uniform(math.log(1e-3), math.log(40.0), n))
        active = None if trial % 2 == 0 else np.sort(rng.choice(n, n // 3, replace=False))
        for pairs in (6, None):
            want = numpy_path(feedrate._evaluate, whole, machine, "cartesian", feeds, 1e-4, axes, "optimize", follows, pairs, active)
            got = feedrate._evaluate(whole, machine, "cartesian", feeds, 1e-4, axes, "optimize", follows, pairs, active)
            assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])
            assert list(got[2]) == list(want[2])
            for name in want[2]:
                assert np.array_equal(got[2][name], want[2][name]), name
            assert np.all(want[0] >= 0.0) and np.any(want[0] > 1e-4)  # chords that miss and that meet it


@pytest.mark.parametrize("tolerance_mm", [1e-4, 3e-3])
def test_the_compiled_search_gives_the_numpy_feeds(tolerance_mm, numpy_path):
    """The whole search (``_search``: the iterations, the verification) of the part as
    ``allowable_feeds`` runs it: the same feeds, limits and errors, and every feed holds
    (its largest chord error within the tolerance)."""
    rng = np.random.default_rng(5)
    machine = postproc.load_machine("cartesian")
    part = Part((random_chain(rng, 120), random_chain(rng, 40, (3.0, -3.0)), random_chain(rng, 2, (-6.0, 0.0))))
    want = numpy_path(feedrate.allowable_feeds, part, machine, tolerance_mm=tolerance_mm, kinematics=("cartesian",))
    got = feedrate.allowable_feeds(part, machine, tolerance_mm=tolerance_mm, kinematics=("cartesian",))
    assert len(got) == len(want) == 162
    for g, w in zip(got, want):
        assert (g.contour, g.index, g.kinematics, g.feed_mm_s, g.limit, g.time_s) == (w.contour, w.index, w.kinematics, w.feed_mm_s, w.limit, w.time_s)
        assert g.chord_error_mm == w.chord_error_mm or (math.isnan(g.chord_error_mm) and math.isnan(w.chord_error_mm))
        if g.feed_mm_s > 0:
            assert g.chord_error_mm <= tolerance_mm
    limits = {g.limit for g in got}
    assert "chord" in limits and len({g.feed_mm_s for g in got}) > 100


def test_the_segment_feeds_read_as_the_list():
    """``feed_table``'s columns read as ``allowable_feeds``'s list: the same rows, in order,
    by index and slice too."""
    rng = np.random.default_rng(2)
    machine = postproc.load_machine("cartesian")
    part = Part((random_chain(rng, 7), random_chain(rng, 3, (2.0, 2.0))))
    table = feedrate.feed_table(part, machine, kinematics=("cartesian", "polar"))
    rows = feedrate.allowable_feeds(part, machine, kinematics=("cartesian", "polar"))
    assert len(table) == len(rows) == 20 and list(table) == rows
    assert [table[i] for i in range(-20, 20)] == rows + rows and table[3:9] == rows[3:9]
    assert [(r.contour, r.index, r.kinematics) for r in rows[:3]] == [(0, 0, "cartesian"), (0, 0, "polar"), (0, 1, "cartesian")]
    assert rows[15].contour == 1 and rows[15].index == 0 and table.position(1, 2) == 9 and table.position(1, 3) is None
    with pytest.raises(IndexError):
        table[20]
