"""The compiled closed form of the cartesian chord error over lines and arcs
(``postproc._kernels.chords``, ``ChordEvaluator(exact_chords=True)``) against a brute-force
reference: the distance of densely sampled desired points to the chord segment, the samples
around the largest ones resampled ever more densely."""

from __future__ import annotations

import math

import numpy as np
import pytest

from postproc.chord import ChordEvaluator
from postproc.geometry import Arc, Contour, Line


def random_chain(rng, count: int, corners: bool, short: bool = False) -> Contour:
    """Lines and arcs head to tail (radii 0.05–2 mm, sweeps up to 320°, either sense), the
    tangent continuous or turning by a random corner at each joint; ``short``: each
    segment 0.02–0.1 mm long."""
    point, heading = np.array([0.3, -0.2]), 0.4
    segments = []
    for _ in range(count):
        if corners and rng.random() < 0.5:
            heading += rng.uniform(-2.5, 2.5)
        direction = np.array([math.cos(heading), math.sin(heading)])
        if rng.random() < 0.4:
            end = point + (rng.uniform(0.02, 0.1) if short else rng.uniform(0.005, 0.8)) * direction
            segments.append(Line(point, end))
            point = end
            continue
        radius = rng.uniform(0.05, 2.0)
        sense = 1.0 if rng.random() < 0.5 else -1.0
        sweep = sense * rng.uniform(0.05, math.radians(320.0) if rng.random() < 0.3 else 1.5)
        if short:
            sweep = sense * rng.uniform(0.02, 0.1) / radius
        normal = sense * np.array([-direction[1], direction[0]])
        center = point + radius * normal
        start = math.atan2(point[1] - center[1], point[0] - center[0])
        arc = Arc(center, radius, start, sweep)
        segments.append(arc)
        point = center + radius * np.array([math.cos(start + sweep), math.sin(start + sweep)])
        heading += sweep
    return Contour(tuple(segments))


def brute_force(contour: Contour, s0: float, s1: float, a: np.ndarray, b: np.ndarray, samples: int = 4001) -> float:
    """max over the desired piece [s0, s1] of its distance to the segment a b: dense samples
    (and every joint, from both sides), then three rounds of resampling around the largest."""
    chord = b - a
    c = math.hypot(*chord)
    u = chord / c if c > 0 else np.array([1.0, 0.0])

    def distance(points):
        t = (points - a) @ u
        near = a + np.clip(t, 0.0, c)[:, None] * u
        return np.hypot(*(points - near).T)

    offsets = np.append(contour.segment_offsets, contour.length)
    joints = offsets[(offsets > s0) & (offsets < s1)]
    best = 0.0
    if joints.size:  # the joint's point as the end of the segment before it
        before = np.searchsorted(offsets, joints, side="left") - 1
        best = float(distance(contour.frame(joints, before)[0]).max())
    s = np.linspace(s0, s1, samples)
    values = distance(contour.point(s))
    best = max(best, float(values.max()))
    for j in np.argsort(values)[-4:]:
        lo, hi = s[max(j - 1, 0)], s[min(j + 1, samples - 1)]
        for _ in range(3):
            fine = np.linspace(lo, hi, 201)
            v = distance(contour.point(fine))
            k = int(v.argmax())
            best = max(best, float(v[k]))
            lo, hi = fine[max(k - 1, 0)], fine[min(k + 1, 200)]
    return best


@pytest.mark.parametrize("seed, corners", [(1, False), (2, True), (3, True), (4, False)])
def test_the_closed_form_is_the_sup_of_the_distance_to_the_chord(seed, corners):
    """Random chains of lines and arcs (arcs beyond 180°, corners or tangent joints),
    intervals from 1e-9 mm to across several segments and whole arcs: the closed form
    equals the brute-force sup to 1e-12 mm, and never falls below it."""
    rng = np.random.default_rng(seed)
    contour = random_chain(rng, 30, corners)
    # samples: spread along the contour, pairs 1e-9–1e-6 mm apart astride half the joints,
    # and two windows left empty (intervals over several segments and whole arcs)
    joints = contour.segment_offsets[1:]
    astride = joints[rng.random(joints.size) < 0.5]
    s = np.concatenate([rng.uniform(0.0, contour.length, 120), astride - rng.uniform(1e-9, 1e-6, astride.size),
                        astride + rng.uniform(1e-9, 1e-6, astride.size)])
    for centre in rng.uniform(0.0, contour.length, 2):
        s = s[np.abs(s - centre) > 0.1 * contour.length]
    s = np.unique(np.concatenate([[0.0], s[(s > 0.0) & (s < contour.length)], [contour.length]]))
    evaluator = ChordEvaluator(contour, s, exact_chords=True)
    chained, _ = evaluator._over_lines_and_arcs(np.arange(len(s) - 1))
    assert chained.all()
    got = evaluator.errors(0.0)
    points = contour.point(s)
    across = 0
    for k in range(len(s) - 1):
        want = brute_force(contour, s[k], s[k + 1], points[k], points[k + 1])
        assert got[k] == pytest.approx(want, abs=1e-12), (k, s[k], s[k + 1])
        assert got[k] >= want - 1e-14  # a sup: never below the samples (but for rounding)
        across += np.any((contour.segment_offsets > s[k]) & (contour.segment_offsets < s[k + 1]))
    assert across >= 12  # the closed form across joints, not only the sagitta of one segment
    assert np.diff(s).max() > 2.0 and np.diff(s).min() < 1e-6
    # the sagitta and the general kernels agree where they apply (one line or arc, one joint)
    general = ChordEvaluator(contour, s).errors(0.0)
    np.testing.assert_allclose(got, general, rtol=0.0, atol=1e-12)


def test_a_whole_circle_and_more_in_one_interval():
    """An interval over a whole arc of 350° and the lines on either side: its far point, the
    circle point farthest from the chord (not an end of a piece), is the error."""
    arc = Arc((0.0, 0.0), 1.0, -math.pi / 2, math.radians(350.0))
    end = arc.end
    contour = Contour((Line((-0.5, -1.0), (0.0, -1.0)), arc, Line(end, end + np.array([0.5, 0.0]))))
    s = np.array([0.0, contour.length])
    got = ChordEvaluator(contour, s, exact_chords=True).errors(0.0)[0]
    points = contour.point(s)
    want = brute_force(contour, 0.0, contour.length, points[0], points[1])
    assert got == pytest.approx(want, abs=1e-12)
    # the chord runs near y = −1 (from (−0.5, −1) to the end of the last line): the top of
    # the circle is about 2 mm from it
    assert got == pytest.approx(2.0, abs=0.05)


def test_overlapping_intervals_are_each_measured_on_all_their_pieces():
    """Intervals that overlap (the allowable feed's run on across the joints after their
    segment, over the next segments' own intervals) each get every joint inside them:
    measured together or one by one, on the pieces (a spline among short lines: the general
    kernel), the same errors; before, a joint inside two intervals went to the later one
    only, and the other was measured as if smooth there."""
    from postproc.geometry import Spline

    rng = np.random.default_rng(5)
    chain = random_chain(rng, 40, corners=True, short=True)
    end = chain.segments[-1].end
    spline = Spline(np.array([end, end + [0.1, 0.05], end + [0.2, -0.05], end + [0.3, 0.02]]), np.array([0.0] * 4 + [1.0] * 4), 3)
    contour = Contour(chain.segments + (spline,))
    starts = np.sort(rng.uniform(0.0, contour.length - 0.3, 40))
    ends = starts + rng.uniform(0.05, 0.3, 40)
    assert np.any(ends[:-1] > starts[1:])  # overlapping
    together = ChordEvaluator(contour, starts, ends=ends).errors(0.0)
    alone = np.array([ChordEvaluator(contour, starts[i:i + 1], ends=ends[i:i + 1]).errors(0.0)[0] for i in range(40)])
    np.testing.assert_array_equal(together, alone)
    exact = ChordEvaluator(contour, starts, ends=ends, exact_chords=True)
    on_lines_and_arcs, _ = exact._over_lines_and_arcs(np.arange(40))
    assert 5 < on_lines_and_arcs.sum() < 40
    np.testing.assert_allclose(exact.errors(0.0)[on_lines_and_arcs], together[on_lines_and_arcs], rtol=0.0, atol=1e-12)
