"""The JSON report stays a summary: the first rows of its tables, every segment in a CSV of
its own with the numbers the report had before it was capped."""

import csv
import json
import math

import numpy as np

import postproc
from postproc.geometry import Arc, Contour, Line, Part
from postproc.writers import SEGMENTS_LISTED, program_chunks, segment_table
from postproc.writers.report import CONTOURS_LISTED


def zigzag(rows: int, width: float, y0: float, pitch: float = 0.2) -> Contour:
    """Lines of ``width`` mm joined by arcs: a contour of 2·rows − 1 segments."""
    segments, y = [], y0
    for r in range(rows):
        x0, x1 = (-width / 2, width / 2) if r % 2 == 0 else (width / 2, -width / 2)
        segments.append(Line((x0, y), (x1, y)))
        if r < rows - 1:
            sense = 1.0 if r % 2 == 0 else -1.0
            segments.append(Arc((x1, y + pitch / 2), pitch / 2, -sense * math.pi / 2, sense * math.pi))
            y += pitch
    return Contour(tuple(segments))


def test_report_of_many_segments_is_smaller_than_the_program_and_the_csv_has_every_row(tmp_path):
    """3000 short segments in 120 contours (more than the report lists of either): before
    the cap the report's segment rows alone outweighed the program."""
    contours = [zigzag(13, 0.05, -20.0 + 0.3 * i, pitch=0.05) for i in range(120)]  # 25 segments each
    part = Part(tuple(contours), source="many.dxf")
    plan = postproc.plan(part, "cartesian", feedrates=False)
    rows = segment_table(plan)  # what the report listed before
    assert len(rows) == 3000 > SEGMENTS_LISTED and len(plan.contours) > CONTOURS_LISTED
    written = plan.write(tmp_path, stem="many", formats=("ngc", "json"))
    assert [p.name for p in written] == ["many.ngc", "many.segments.csv", "many.report.json"]
    program, report_file = (tmp_path / "many.ngc").stat().st_size, (tmp_path / "many.report.json").stat().st_size
    assert len(json.dumps(rows, indent=2)) > program  # the whole table in JSON: bigger than the program
    assert report_file <= program, (report_file, program)
    report = json.loads((tmp_path / "many.report.json").read_text())
    assert report["segments"] == rows[:SEGMENTS_LISTED]
    assert report["segment_summary"] == {"count": 3000, "listed": SEGMENTS_LISTED, "csv": "many.segments.csv", "allowable_feed_mm_s": None}
    assert len(report["contours"]) == CONTOURS_LISTED and report["contour_count"] == 120
    with open(tmp_path / "many.segments.csv", newline="") as handle:
        table = list(csv.DictReader(handle))
    assert len(table) == 3000
    for got, want in zip(table, rows):
        assert (int(got["contour"]), int(got["index"]), got["type"]) == (want["contour"], want["index"], want["type"])
        assert float(got["length_mm"]) == want["length_mm"] and float(got["max_chord_error_mm"]) == want["max_chord_error_mm"]
        assert (got["min_radius_mm"] == "") == (want["min_radius_mm"] is None)
        if want["min_radius_mm"] is not None:
            assert float(got["min_radius_mm"]) == want["min_radius_mm"]


def test_segment_csv_carries_the_allowable_feeds_and_limits_of_every_kinematics(tmp_path):
    """A faceted circle of 150 G1 facets (every facet's feed bound across its joints) and
    an arc: each row's feed per kinematics and its binding limit, bit for bit as the rows."""
    a = np.linspace(0.0, 2 * math.pi, 151)
    facets = Contour(tuple(Line((2 + np.cos(u), np.sin(u)), (2 + np.cos(v), np.sin(v))) for u, v in zip(a[:-1], a[1:])))
    part = Part((facets, Contour((Arc((-3.0, 0.0), 0.8, 0.0, 2.0),))), source="facets.ngc")
    plan = postproc.plan(part, "redundant")
    rows = segment_table(plan)
    assert len(rows) == 151 > SEGMENTS_LISTED
    plan.write(tmp_path, stem="facets", formats=("json",))
    report = json.loads((tmp_path / "facets.report.json").read_text())
    with open(tmp_path / "facets.segments.csv", newline="") as handle:
        table = list(csv.DictReader(handle))
    assert list(table[0])[6:] == [f"{k}_{kin}" for kin in ("cartesian", "polar", "redundant") for k in ("max_feed_mm_s", "limit")]
    assert len(table) == len(rows)
    for got, want in zip(table, rows):
        for kin in ("cartesian", "polar", "redundant"):
            assert float(got[f"max_feed_mm_s_{kin}"]) == want["max_feed_mm_s"][kin]
            assert got[f"limit_{kin}"] == want["limit"][kin]
    # the summary's feed range is over every segment, not only the rows listed
    for kin, (lo, hi) in report["segment_summary"]["allowable_feed_mm_s"].items():
        feeds = [r["max_feed_mm_s"][kin] for r in rows]
        assert (lo, hi) == (min(feeds), max(feeds))
    listed = report["segment_summary"]["listed"]  # as many as keep the report within the program
    assert 0 < listed <= SEGMENTS_LISTED and report["segments"] == rows[:listed]
    assert (tmp_path / "facets.report.json").stat().st_size <= sum(len(c.encode()) for c in program_chunks(plan, title="facets"))


def test_a_small_report_lists_every_segment_and_writes_no_csv(tmp_path):
    plan = postproc.plan(Part((zigzag(3, 1.0, 0.0),), source="small.dxf"), "cartesian", feedrates=False)
    written = plan.write(tmp_path, stem="small", formats=("json",))
    assert [p.name for p in written] == ["small.report.json"]
    report = json.loads(written[0].read_text())
    assert report["segments"] == segment_table(plan) and report["segment_summary"]["csv"] is None


def _csv_rows(path):
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def test_report_of_a_small_program_of_many_segments_never_outweighs_it(tmp_path):
    """The bundled G-code sample (154 short segments, ~640 blocks): 100 segment rows with
    three kinematics' feeds would make a report twice the program's size; above 100
    segments the CSV holds them all, and the report lists as many rows as keep it within the
    program (the same numbers), whatever the order the formats are written in."""
    plan = postproc.plan(postproc.read("samples/watch_plate.ngc"), "cartesian")
    for formats in (("ngc", "json"), ("json", "ngc")):
        out = tmp_path / "-".join(formats)
        plan.write(out, stem="plate", formats=formats)
        program = (out / "plate.ngc").stat().st_size
        report = json.loads((out / "plate.report.json").read_text())
        assert (out / "plate.report.json").stat().st_size <= program
        listed = report["segment_summary"]["listed"]
        assert 0 < listed < SEGMENTS_LISTED and len(report["segments"]) == listed
        assert report["segment_summary"]["csv"] == "plate.segments.csv"
        every = _csv_rows(out / "plate.segments.csv")
        assert len(every) == report["segment_summary"]["count"] == len(segment_table(plan))
        for row, line in zip(report["segments"], every):
            assert repr(row["length_mm"]) == line["length_mm"]
            assert repr(row["max_feed_mm_s"]["polar"]) == line["max_feed_mm_s_polar"]
        # one more row would have outweighed the program
        from postproc.writers import report_dict

        one_more = report_dict(plan, segments_csv="plate.segments.csv", segments_listed=listed + 1)
        assert len((json.dumps(one_more, indent=2) + "\n").encode()) > program
