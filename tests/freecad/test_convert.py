"""The FreeCAD Path converter on command streams recorded from FreeCAD 0.20.2.

The fixtures (tests/freecad/fixtures/*.json) were written by ``freecad_job.py`` under
``freecadcmd``: the commands of every object FreeCAD hands a post processor (fixture, tool
controller, operation) and FreeCAD's own ``linuxcnc_post`` output of them at 12 decimals.
That text read by postproc's G-code reader is the independent reference for the contours.
"""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from postproc.errors import ReaderError
from postproc.freecad import SNAP_MM, convert_commands
from postproc.readers.gcode import read_gcode

FIXTURES = Path(__file__).parent / "fixtures"


def load(name):
    record = json.loads((FIXTURES / f"{name}.json").read_text())
    return record, [(o["label"], o["commands"]) for o in record["objects"]]


def linuxcnc_part(record, tmp_path):
    program = tmp_path / "linuxcnc.ngc"
    program.write_text(record["linuxcnc_gcode"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the helix's ramps
        return read_gcode(program)


def chained(contour):
    for a, b in zip(contour.segments, contour.segments[1:]):
        assert np.array_equal(a.end, b.start) or np.hypot(*(a.end - b.start)) < 1e-12


# ----------------------------------------------------------------------------- recorded


def test_profile_depth_passes_each_at_its_z_closed_exactly(tmp_path):
    record, operations = load("profile")
    conversion = convert_commands(operations, default_feed_mm_s=10.0)
    contours = conversion.part.contours
    # two operations (outline, hole) of two passes each; the last pass at FreeCAD's Z = 1e-6
    assert [c.z_mm for c in contours] == [0.5, 1e-6, 0.5, 1e-6]
    assert [len(c.segments) for c in contours] == [9, 9, 4, 4]
    for contour in contours:
        assert np.hypot(*(contour.start - contour.end)) < 1e-14  # snapped shut, not just within 1e-6
        chained(contour)
        assert min(s.length for s in contour.segments) > 0.05  # no sliver from the wobble
    # the outline: the offset rectangle 6 x 4 with corner arcs of the tool radius 0.1
    # (FreeCAD's offset is good to ~1e-6 mm)
    assert contours[0].length == pytest.approx(20 + 2 * math.pi * 0.1, abs=2e-6)
    # the wobble 6.099999950000027 → 6.099999949999999 leaves the sides exactly axis-parallel
    lines = [s for s in contours[0].segments if s.kind == "line"]
    assert sorted(np.round(np.abs(s.direction), 15).tolist() for s in lines) == [[0, 1], [0, 1], [1, 0], [1, 0]]
    # feeds: 2 mm/s horizontal (the plunges' 1 mm/s belong to no contour)
    assert conversion.feeds_mm_s == (2.0, 2.0, 2.0, 2.0)
    # comments and the tool change, before the contour that follows them
    assert conversion.comments[0] == (
        "TC: Default Tool", "M6 T1", "M3 S20000", "Profile", "Compensated Tool Path. Diameter: 0.2",
    )
    assert conversion.comments[1] == ()
    assert conversion.comments[2] == ("ProfileHole", "Compensated Tool Path. Diameter: 0.2")
    # the same contours as FreeCAD's own linuxcnc post at 12 decimals, read as G-code
    reference = linuxcnc_part(record, tmp_path)
    assert [c.z_mm for c in reference.contours] == [c.z_mm for c in contours]
    exact = convert_commands(operations, default_feed_mm_s=10.0, snap_mm=0.0)
    for ours, unsnapped, theirs in zip(contours, exact.part.contours, reference.contours):
        assert unsnapped.length == pytest.approx(theirs.length, abs=1e-10)  # 12 decimals
        # snapping moves each end point by at most √2·snap, each segment by twice that
        assert abs(ours.length - theirs.length) <= 4 * SNAP_MM * len(ours.segments)


def test_pocket_is_one_open_contour_equal_to_linuxcnc_post(tmp_path):
    record, operations = load("pocket")
    conversion = convert_commands(operations, default_feed_mm_s=10.0)
    (contour,) = conversion.part.contours
    assert contour.z_mm == 0.5 and not contour.closed and len(contour.segments) == 20
    chained(contour)
    (theirs,) = linuxcnc_part(record, tmp_path).contours
    assert contour.length == pytest.approx(theirs.length, abs=4 * SNAP_MM * 20)
    assert np.allclose(contour.start, theirs.start, atol=1e-11) and np.allclose(contour.end, theirs.end, atol=1e-11)
    assert conversion.comments[0][-1] == "Pocket"


def test_helix_arcs_each_a_contour_at_its_end_z(tmp_path):
    record, operations = load("helix")
    conversion = convert_commands(operations, default_feed_mm_s=10.0)
    contours = conversion.part.contours
    # five rings r = 0.5 .. 0.1 (tool Ø 0.2 in a hole r 0.6, step over 0.1): four helical half
    # turns down 0.25 each, then a full flat turn at the bottom
    assert conversion.ramps == 20
    assert len(contours) == 25
    for ring, radius in enumerate((0.5, 0.4, 0.3, 0.2, 0.1)):
        rings = contours[5 * ring : 5 * ring + 5]
        assert [c.z_mm for c in rings] == [0.75, 0.5, 0.25, 0.0, 0.0]
        for half in rings[:4]:
            (arc,) = half.segments
            assert arc.kind == "arc" and arc.radius == pytest.approx(radius, abs=1e-15) and arc.sweep_rad < 0  # G2
            assert arc.center.tolist() == [1.5, 2.0]
            assert half.length == pytest.approx(math.pi * radius, abs=1e-14)
        assert rings[4].closed and rings[4].length == pytest.approx(2 * math.pi * radius, abs=1e-14)
    reference = linuxcnc_part(record, tmp_path)
    assert [c.length for c in reference.contours] == pytest.approx([c.length for c in contours], abs=1e-12)


def test_unset_feeds_take_the_default():
    # FreeCAD 0.20.2 leaves F out when the tool controller's feeds are unset
    _, operations = load("profile_unset_feeds")
    assert not any("F" in p for _, commands in operations for name, p in commands if name != "G0")
    conversion = convert_commands(operations, default_feed_mm_s=7.5)
    assert conversion.feeds_mm_s == (7.5,) * 4 and conversion.feed_mm_s == 7.5


def test_drilling_refused_with_what_to_do():
    _, operations = load("drilling")
    with pytest.raises(ReaderError) as error:
        convert_commands(operations, default_feed_mm_s=10.0)
    message = str(error.value)
    assert message.startswith("FreeCAD/Drilling:8: G81 drilling cycle (G81 F1 R4 X1.5 Y2 Z0)")
    assert "--skip-drilling" in message


def test_drilling_skipped_on_request():
    _, drilling = load("drilling")
    _, profile = load("profile")
    conversion = convert_commands(drilling + profile[2:], default_feed_mm_s=10.0, skip_drilling=True)
    assert conversion.skipped == ("FreeCAD/Drilling:8: skipped G81 drilling cycle (G81 F1 R4 X1.5 Y2 Z0)",)
    assert "skipped: G81 drilling cycle [G81 F1 R4 X1.5 Y2 Z0]" in conversion.comments[0]  # no nested ( )
    assert [c.z_mm for c in conversion.part.contours] == [0.5, 1e-6, 0.5, 1e-6]


# ----------------------------------------------------------------------------- each quirk


def convert(commands, **options):
    options.setdefault("default_feed_mm_s", 10.0)
    return convert_commands([("Op", commands)], **options)


def test_modal_axes_and_two_digit_names():
    commands = [("G0", {"X": 0.0, "Y": 0.0, "Z": 1.0}), ("G1", {"Z": 0.0, "F": 1.0}),
                ("G1", {"X": 2.0, "F": 3.0}), ("G2", {"Y": -2.0, "I": 0.0, "J": -1.0, "K": 0.0}), ("G1", {"X": 0.0})]
    two_digits = [("G0" + n[1:] if len(n) == 2 else n, p) for n, p in commands]
    assert [n for n, _ in two_digits] == ["G00", "G01", "G01", "G02", "G01"]
    for stream in (commands, two_digits):
        (contour,) = convert(stream).part.contours
        assert [s.kind for s in contour.segments] == ["line", "arc", "line"]
        assert contour.segments[1].center.tolist() == [2.0, -1.0]  # I J relative to the start
        assert contour.segments[1].sweep_rad == pytest.approx(-math.pi, abs=1e-15)
        assert contour.end.tolist() == [0.0, -2.0] and contour.z_mm == 0.0
        assert contour.length == pytest.approx(4 + math.pi, abs=1e-14)


def test_k_ignored_and_relative_centres_from_the_true_start():
    # K = 0 is always there; a nonzero K (another plane's centre offset) does not move XY arcs
    for k in (0.0, 0.3):
        (contour,) = convert([("G0", {"X": 1.0, "Y": 0.0, "Z": 0.0}), ("G1", {"Z": -0.1}),
                              ("G3", {"X": -1.0, "Y": 0.0, "I": -1.0, "J": 0.0, "K": k})]).part.contours
        (arc,) = contour.segments
        assert arc.center.tolist() == [0.0, 0.0] and arc.radius == 1.0 and arc.sweep_rad == pytest.approx(math.pi)


def test_wobble_snaps_in_xy_and_z_but_not_beyond_the_tolerance():
    wobbly = [("G0", {"X": 0.0, "Y": 0.0, "Z": 0.0}), ("G1", {"X": 1.0, "Y": 1e-7, "Z": -1.7e-34, "F": 2.0}),
              ("G1", {"X": 1.0 + 3e-8, "Y": 1.0, "Z": 1.6e-34}), ("G1", {"X": 1e-7, "Y": 1.0 - 5e-8, "Z": 0.0}),
              ("G1", {"X": 1.2e-7, "Y": -1e-7, "Z": 1e-40})]
    (contour,) = convert(wobbly).part.contours
    assert contour.z_mm == 0.0 and len(contour.segments) == 4
    assert contour.segments[0].direction.tolist() == [1.0, 0.0]  # Y 1e-7 is Y 0
    assert contour.segments[1].direction.tolist() == [0.0, 1.0]  # X 1 + 3e-8 is X 1
    assert np.hypot(*(contour.start - contour.end)) < 1e-14
    assert contour.length == pytest.approx(4.0, abs=1e-15)
    # without the snap: the kinks and the gap are FreeCAD's
    (unsnapped,) = convert(wobbly, snap_mm=0.0).part.contours
    assert unsnapped.segments[0].direction[1] == pytest.approx(1e-7, rel=1e-6)
    assert np.hypot(*(unsnapped.start - unsnapped.end)) == pytest.approx(math.hypot(1.2e-7, 1e-7), rel=1e-6)
    # a real step larger than the snap is kept
    (contour,) = convert([("G0", {"X": 0.0, "Y": 0.0, "Z": 0.0}), ("G1", {"X": 1.0}),
                          ("G1", {"Y": 2 * SNAP_MM})]).part.contours
    assert contour.end.tolist() == [1.0, 2 * SNAP_MM]


def test_plunge_at_the_same_xy_starts_a_pass_rapid_xyz_ends_one():
    square = [("G1", {"X": 1.0}), ("G1", {"Y": 1.0}), ("G1", {"X": 0.0}), ("G1", {"Y": 0.0})]
    stream = [("G0", {"F": 0.0, "X": 0.0, "Y": 0.0, "Z": 2.0}), ("G1", {"Z": 0.5, "F": 1.0}), *square,
              ("G1", {"X": 0.0, "Y": 0.0, "Z": 0.0}), *square, ("G0", {"F": 0.0, "X": 3.0, "Y": 3.0, "Z": 2.0}),
              ("G1", {"Z": 0.0}), ("G1", {"X": 4.0})]
    conversion = convert(stream)
    assert [(c.z_mm, round(c.length, 12), c.closed) for c in conversion.part.contours] == [
        (0.5, 4.0, True), (0.0, 4.0, True), (0.0, 1.0, False)]
    assert conversion.feeds_mm_s == (1.0, 1.0, 1.0)


def test_zero_feed_is_the_default_and_a_contour_takes_its_lowest_feed():
    conversion = convert([("G0", {"X": 0.0, "Y": 0.0, "Z": 0.0}), ("G1", {"X": 1.0, "F": 0.0}), ("G0", {"Z": 1.0}),
                          ("G1", {"Z": 0.0, "F": 0.5}), ("G1", {"X": 2.0, "F": 3.0}), ("G1", {"X": 3.0, "F": 2.0})],
                         default_feed_mm_s=9.0)
    assert conversion.feeds_mm_s == (9.0, 2.0) and conversion.feed_mm_s == 2.0


def test_comments_and_m_codes_kept_as_comments():
    conversion = convert([("(Job (copy))", {}), ("M6", {"T": 2.0}), ("M3", {"S": 12000.0}),
                          ("G0", {"X": 0.0, "Y": 0.0, "Z": 0.0}), ("G1", {"X": 1.0}), ("(done)", {}), ("M5", {})])
    assert conversion.comments == (("Job [copy]", "M6 T2", "M3 S12000"),)
    assert conversion.trailing_comments == ("done", "M5")


@pytest.mark.parametrize(
    "command, message",
    [
        (("G91", {}), "Op:2: G91 incremental distance mode (FreeCAD paths are absolute) is not supported"),
        (("G20", {}), "Op:2: G20 inch units"),
        (("G41", {"D": 1.0}), "Op:2: D word (cutter compensation) is not supported"),
        (("G1", {"X": 1.0, "A": 3.0}), "Op:2: G1 with A words is not supported"),
        (("G2", {"X": 1.0, "Y": 0.0, "I": 0.3, "J": 0.0}), "Op:2: G2 arc radius differs at end"),
        (("Q7", {}), "Op:2: unknown FreeCAD command 'Q7'"),
    ],
)
def test_refused_commands_name_the_operation_and_command(command, message):
    with pytest.raises(ReaderError) as error:
        convert([("G0", {"X": 0.0, "Y": 0.0, "Z": 0.0}), command])
    assert str(error.value).startswith("FreeCAD/" + message)


def test_a_plane_word_is_refused_only_where_an_arc_is_cut_in_that_plane():
    assert len(convert([("G18", {}), ("G0", {"X": 0.0, "Y": 0.0, "Z": 0.0}), ("G1", {"X": 1.0})]).part.contours) == 1
    with pytest.raises(ReaderError, match=r"FreeCAD/Op:3: G2 arc in the XZ plane \(G18\) is not supported"):
        convert([("G0", {"X": 0.0, "Y": 0.0, "Z": 0.0}), ("G18", {}), ("G2", {"X": 1.0, "Z": 0.0, "I": 0.5, "K": 0.0})])


def test_bad_options():
    with pytest.raises(ReaderError, match="default feed"):
        convert([], default_feed_mm_s=0.0)
    with pytest.raises(ReaderError, match="snap tolerance"):
        convert([], snap_mm=-1.0)
