"""Machine-readable report (JSON, schema ``postproc.report/1``): the plan's numbers and its
analysis (``plan.analysis``), formatted as plain JSON types."""

from __future__ import annotations

from operator import itemgetter, methodcaller

import numpy as np

from .._version import __version__
from ..analysis import quantization_bound_mm, violation_summary

__all__ = [
    "CONTOURS_LISTED",
    "SCHEMA",
    "SEGMENTS_LISTED",
    "VIOLATIONS_LISTED",
    "report_dict",
    "segment_csv_chunks",
    "segment_table",
]

SCHEMA = "postproc.report/1"


def _stats(values: np.ndarray) -> dict:
    if values.size == 0:
        return {"max": 0.0, "mean": 0.0, "std": 0.0}
    return {"max": float(values.max()), "mean": float(values.mean()), "std": float(values.std())}


def segment_table(plan) -> list[dict]:
    """The report's segment rows (``plan.analysis.segment_table``), copies."""
    return [dict(row) for row in plan.analysis.segment_table]


def _feed_kinematics(rows) -> list[str]:
    """The kinematics the rows give an allowable feed for ("" for a single number), in
    ``KINEMATICS`` order."""
    from ..vocabulary import KINEMATICS

    names = []
    values = list(map(methodcaller("get", "max_feed_mm_s"), rows))
    # each distinct set of names once, in order of first appearance (a drawing's 10⁵ rows)
    if set(map(type, values)) == {dict}:
        distinct = dict.fromkeys(map(tuple, values))
    else:
        distinct = dict.fromkeys(tuple(v) if isinstance(v, dict) else (("",) if v is not None else ()) for v in values)
    for keys in distinct:
        for name in keys:
            if name not in names:
                names.append(name)
    order = list(KINEMATICS) + [""]
    return sorted(names, key=lambda k: order.index(k) if k in order else len(order))


def _cell(value) -> str:
    """A CSV cell: floats as ``repr`` (read back bit for bit, as the JSON has them), None empty."""
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    return str(value)


def segment_csv_chunks(plan, rows: list[dict] | None = None, chunk_rows: int = 20_000):
    """The whole segment table as CSV text chunks (header first): contour, index, type,
    length_mm, min_radius_mm (empty: a line), max_chord_error_mm, the schedule's
    feed_range_min_mm_s / feed_range_max_mm_s (``--feed auto``), and per kinematics
    max_feed_mm_s_<kinematics> and limit_<kinematics> (when the allowable feeds were computed).
    Numbers as in the JSON report (``repr`` of the same floats)."""
    rows = plan.analysis.segment_table if rows is None else rows
    kinematics = _feed_kinematics(rows)
    auto = any("feed_range_mm_s" in row for row in rows)
    header = ["contour", "index", "type", "length_mm", "min_radius_mm", "max_chord_error_mm"]
    if auto:
        header += ["feed_range_min_mm_s", "feed_range_max_mm_s"]
    for name in kinematics:
        suffix = f"_{name}" if name else ""
        header += [f"max_feed_mm_s{suffix}", f"limit{suffix}"]
    yield ",".join(header) + "\n"
    # column by column (a drawing's 10⁵ rows), ``chunk_rows`` rows at a time (the cells' text
    # of one chunk only in memory): each cell as ``_cell`` makes it, a column of floats (and
    # None) through ``repr`` in one pass
    for lo in range(0, len(rows), chunk_rows):
        chunk = rows[lo : lo + chunk_rows]
        columns = [list(map(itemgetter(key), chunk)) for key in ("contour", "index", "type", "length_mm", "min_radius_mm",
                                                                 "max_chord_error_mm")]
        if auto:
            spans = [span or (None, None) for span in map(methodcaller("get", "feed_range_mm_s"), chunk)]
            columns += [list(map(itemgetter(0), spans)), list(map(itemgetter(1), spans))]
        if kinematics:
            feeds = list(map(methodcaller("get", "max_feed_mm_s"), chunk))
            limits = list(map(methodcaller("get", "limit"), chunk))
            all_dicts = set(map(type, feeds)) == {dict} and set(map(type, limits)) == {dict}
            for name in kinematics:
                if all_dicts:  # the usual table: a feed and a limit per kinematics on every row
                    columns += [list(map(methodcaller("get", name), feeds)), list(map(methodcaller("get", name), limits))]
                    continue
                columns.append([f.get(name) if isinstance(f, dict) else f for f in feeds])
                columns.append([(l or {}).get(name) if isinstance(f, dict) else l for f, l in zip(feeds, limits)])
        yield "\n".join(map(",".join, zip(*map(_column_text, columns)))) + "\n"


def _column_text(column: list) -> list[str]:
    """The cells of one CSV column (``_cell``); a cell holding a comma (a limit naming a
    constraint never does) quoted."""
    types = set(map(type, column))
    if types <= {float, type(None)}:  # repr(None) is "None", which no float's repr holds
        text = list(map(repr, column))
        return "\n".join(text).replace("None", "").split("\n") if type(None) in types else text
    if types <= {int, str}:
        text = list(map(str, column))
    else:
        text = list(map(_cell, column))
    if "," in "".join(text):
        text = [f'"{cell}"' if "," in cell else cell for cell in text]
    return text


def _segment_summary(rows: list[dict], csv_name: str | None, listed: int | None = None) -> dict:
    """How many segments, how many the report lists, the CSV that holds them all, and the
    allowable feed range per kinematics over all of them."""
    ranges = _feed_ranges(rows)
    if ranges is not None:
        return {
            "count": len(rows),
            "listed": min(len(rows), SEGMENTS_LISTED if listed is None else listed),
            "csv": csv_name,
            "allowable_feed_mm_s": {name: [float(lo), float(hi)] for name, (lo, hi) in ranges.items()} or None,
        }
    ranges = {}
    for row in rows:
        value = row.get("max_feed_mm_s")
        for name, feed in (value.items() if isinstance(value, dict) else ((("", value),) if value is not None else ())):
            if feed is None:
                continue
            lo, hi = ranges.get(name, (feed, feed))
            ranges[name] = (min(lo, feed), max(hi, feed))
    return {
        "count": len(rows),
        "listed": min(len(rows), SEGMENTS_LISTED if listed is None else listed),
        "csv": csv_name,
        "allowable_feed_mm_s": {name: [float(lo), float(hi)] for name, (lo, hi) in ranges.items()} or None,
    }


def _feed_ranges(rows: list[dict]) -> dict | None:
    """``_segment_summary``'s ranges column by column when every row gives its feeds as a dict
    with the same names (the usual table): per name, in the order the row by row loop meets
    them (its first row with a feed, then the dict's order), min and max of its feeds (the
    first of equal ones, as the loop keeps them); None for other tables."""
    values = list(map(methodcaller("get", "max_feed_mm_s"), rows))
    if not values or set(map(type, values)) != {dict}:
        return None
    keys = set(map(tuple, values))
    if len(keys) != 1:
        return None
    found = []
    for position, name in enumerate(next(iter(keys))):
        column = list(map(itemgetter(name), values))
        feeds = [feed for feed in column if feed is not None]
        if feeds:
            first = next(i for i, feed in enumerate(column) if feed is not None)
            found.append((first, position, name, min(feeds), max(feeds)))
    return {name: (lo, hi) for _, _, name, lo, hi in sorted(found)}


def _axis(axis) -> dict:
    unit = axis.unit
    travel = axis.travel_display
    return {
        "unit": unit,
        "travel": None if travel is None else [float(travel[0]), float(travel[1])],
        "max_velocity": float(axis.to_display(axis.max_velocity)),
        "max_acceleration": float(axis.to_display(axis.max_acceleration)),
    }


def report_dict(plan, segments_csv: str | None = None, warnings=None, segments_listed: int | None = None,
                contours_listed: int | None = None) -> dict:
    """The report as plain JSON types, keys in a fixed order: a summary, whatever the size
    of the part (the first SEGMENTS_LISTED segments, CONTOURS_LISTED contours and
    VIOLATIONS_LISTED violations one by one; ``segment_summary`` and ``contour_count`` /
    ``violation_summary`` count them all).

    segments_csv : the name of the CSV holding every segment row (``segment_csv_chunks``),
        written beside the report when the rows are more than the report lists
    warnings : the warnings of reading and planning the part (lines), kept in the report

    On a part too large for the other kinematics' allowable feeds (``postproc.analysis.
    FEED_COMPARISON_MAX_SEGMENTS``) the rows carry the plan's own kinematics' feeds only,
    and ``allowable_feed_notes`` (after ``segment_summary``, only then) says so.

    segments_listed, contours_listed : fewer rows than SEGMENTS_LISTED / CONTOURS_LISTED
        (the writer lists fewer where the report would outweigh the program)
    """
    segments_listed = SEGMENTS_LISTED if segments_listed is None else segments_listed
    contours_listed = CONTOURS_LISTED if contours_listed is None else contours_listed
    machine = plan.machine
    rows = plan.analysis.segment_table
    errors = plan.chord_error_mm
    over = int(np.count_nonzero(errors > plan.tolerance_mm))
    out = {
        "schema": SCHEMA,
        "postproc_version": __version__,
        "source": plan.part.source,
        "warnings": list(warnings or []),
        "machine": {
            "name": machine.name,
            "kinematics": machine.kinematics,
            "source": machine.source,
            "sampling_period_ms": machine.sampling_period_s * 1e3,
            "table_center_mm": [float(v) for v in machine.table_center_mm],
            "redundancy": machine.redundancy if machine.kinematics == "redundant" else None,
            "decimals": machine.decimals,
            "axes": {name: _axis(machine.axes[name]) for name in machine.joint_names},
        },
        "feed_mm_s": "auto" if plan.auto else plan.feed_mm_s,
        "schedule": plan.analysis.schedule,
        "tolerance_mm": plan.tolerance_mm,
        "intervals": plan.intervals,
        "cycle_time_s": plan.cycle_time_s,
        "quantization_bound_mm": quantization_bound_mm(plan),
        "chord_error_mm": _stats(errors),
        "intervals_over_tolerance": over,
        "machining_time_s": dict(plan.analysis.machining_times),
        "cycle_time_at_max_feed_s": plan.analysis.machining_times.get("at_max_feed"),
        "contours": [
            {
                "index": cp.index,
                "z_mm": cp.contour.z_mm,
                "closed": bool(cp.contour.closed),
                "length_mm": float(cp.contour.length),
                "intervals": cp.intervals,
                "chord_error_mm": _stats(cp.chord_error_mm),
            }
            for cp in plan.contours[:contours_listed]
        ],
        "contour_count": len(plan.contours),
        "segments": [dict(row) for row in rows[:segments_listed]],
        "segment_summary": _segment_summary(rows, segments_csv, segments_listed),
        **({"allowable_feed_notes": list(plan.analysis.feed_notes)} if plan.analysis.feed_notes else {}),
        # holes of skipped drilling cycles (postproc plans contours, not holes): X Y and bottom Z
        "drill_points_mm": np.asarray(getattr(plan.part, "drill_points_mm", np.empty((0, 3)))).tolist(),
        "violation_count": len(plan.violations),
        "violation_summary": violation_summary(plan.violations),
        "violations": [
            {
                "axis": v.axis,
                "kind": v.kind,
                "contour": v.contour,
                "sample": v.sample,
                "value": v.value,
                "limit": v.limit,
                "unit": v.unit,
            }
            for v in plan.violations[:VIOLATIONS_LISTED]
        ],
    }
    return out


#: The report lists the first this many violations one by one (``violation_summary`` has
#: them all, per axis and kind).
VIOLATIONS_LISTED = 100
#: Segment rows listed in the report (all of them in ``<stem>.segments.csv`` when more: a
#: row is ~0.5 kB of JSON, more than the program's blocks of a short segment).
SEGMENTS_LISTED = 100
#: Contours listed one by one (``contour_count`` counts them all).
CONTOURS_LISTED = 100
