"""The segments CSV joins a row in one pass and quotes cell by cell only when a cell holds a
comma: against the per-cell formatting it replaced (copied below), on rows of every cell
type — ints, floats, None, floats subclassed, strings with and without commas, per-kinematics
feeds and limits, the schedule's feed ranges — the same text."""

from __future__ import annotations

import numpy as np

from postproc.writers.report import _cell, segment_csv_chunks


def per_cell_line(cells) -> str:
    return ",".join(f'"{c}"' if "," in c else c for c in map(_cell, cells))


def rows_of_every_kind(rng, n: int) -> list[dict]:
    rows = []
    for i in range(n):
        feeds = {"cartesian": float(rng.uniform(1, 20)), "polar": None if i % 7 == 0 else float(rng.uniform(1, 20))}
        limits = {"cartesian": "chord", "polar": "X acceleration, C locked" if i % 5 == 0 else "C velocity"}
        rows.append({
            "contour": i // 10, "index": i % 10, "type": ["line", "arc", "spline"][i % 3],
            "length_mm": float(rng.uniform(0, 1)), "min_radius_mm": None if i % 3 == 0 else float(rng.uniform(0.1, 9)),
            "max_chord_error_mm": np.float64(rng.uniform(0, 1e-4)) if i % 11 == 0 else float(rng.uniform(0, 1e-4)),
            "feed_range_mm_s": (float(rng.uniform(1, 5)), float(rng.uniform(5, 10))) if i % 4 else None,
            "max_feed_mm_s": feeds, "limit": limits,
        })
    return rows


def test_rows_are_the_per_cell_formatting():
    rows = rows_of_every_kind(np.random.default_rng(2), 500)
    text = "".join(segment_csv_chunks(None, rows, chunk_rows=64))
    header, *lines = text.split("\n")[:-1]
    assert header.startswith("contour,index,type,length_mm,min_radius_mm,max_chord_error_mm,feed_range_min_mm_s")
    expected = []
    for row in rows:
        span = row["feed_range_mm_s"] or (None, None)
        cells = [row["contour"], row["index"], row["type"], row["length_mm"], row["min_radius_mm"], row["max_chord_error_mm"],
                 span[0], span[1]]
        for name in ("cartesian", "polar"):
            cells += [row["max_feed_mm_s"].get(name), row["limit"].get(name)]
        expected.append(per_cell_line(cells))
    assert lines == expected
    assert any('"X acceleration, C locked"' in line for line in lines)
    assert any("np.float64(" in line for line in lines)  # a float subclass: repr, as before


def test_single_feeds_rows_without_feeds_and_columns_of_one_type():
    """A feed given as one number (no kinematics: ``max_feed_mm_s`` and ``limit`` columns without
    a suffix), rows with none, a column of floats and None only, a column of strings only."""
    rng = np.random.default_rng(3)
    rows = []
    for i in range(300):
        row = {"contour": 0, "index": i, "type": "line", "length_mm": float(rng.uniform(0, 1)),
               "min_radius_mm": None if i % 2 else float(rng.uniform(0.1, 9)), "max_chord_error_mm": float(rng.uniform(0, 1e-4))}
        if i % 3:
            row["max_feed_mm_s"], row["limit"] = float(rng.uniform(1, 20)), "chord" if i % 5 else "Y velocity, at rest"
        rows.append(row)
    text = "".join(segment_csv_chunks(None, rows, chunk_rows=7))
    header, *lines = text.split("\n")[:-1]
    assert header == "contour,index,type,length_mm,min_radius_mm,max_chord_error_mm,max_feed_mm_s,limit"
    expected = [per_cell_line([r["contour"], r["index"], r["type"], r["length_mm"], r["min_radius_mm"], r["max_chord_error_mm"],
                               r.get("max_feed_mm_s"), r.get("limit")]) for r in rows]
    assert lines == expected
    assert lines[1].split(",")[4] == ""  # None: an empty cell


def test_the_feed_ranges_column_by_column_are_the_row_by_row_ones(monkeypatch):
    """``_segment_summary``'s feed range per kinematics (the same names on every row: by column)
    against its row by row loop: the same names in the same order, the same numbers; rows
    whose first feeds are None, a kinematics with none at all, ties of equal feeds."""
    from postproc.writers import report

    rng = np.random.default_rng(4)
    rows = rows_of_every_kind(rng, 400)
    for i, row in enumerate(rows):  # polar first met after cartesian's first feed; "x": never a feed
        row["max_feed_mm_s"] = {"polar": None if i < 3 else row["max_feed_mm_s"]["polar"],
                                "cartesian": float(round(row["max_feed_mm_s"]["cartesian"])), "x": None}
    fast = report._segment_summary(rows, "a.csv")
    monkeypatch.setattr(report, "_feed_ranges", lambda rows: None)
    slow = report._segment_summary(rows, "a.csv")
    assert fast == slow
    assert list(fast["allowable_feed_mm_s"]) == ["cartesian", "polar"]
