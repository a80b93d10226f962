"""Writers: the only code that writes files; every output appears atomically."""

from __future__ import annotations

import csv
import json
import re
from pathlib import Path

from ._atomic import atomic_open
from .blocks import block_chunks, block_header
from .gcode import program_chunks, quantization_bound_mm
from .report import SCHEMA, SEGMENTS_LISTED, report_dict, segment_csv_chunks, segment_table

__all__ = [
    "FORMATS",
    "SCHEMA",
    "atomic_open",
    "block_chunks",
    "block_header",
    "output_stem",
    "program_chunks",
    "quantization_bound_mm",
    "report_dict",
    "segment_csv_chunks",
    "segment_table",
    "write_outputs",
]

#: Output kinds and their file-name suffixes.
FORMATS = {"ngc": ".ngc", "csv": ".blocks.csv", "json": ".report.json", "html": ".report.html", "hal": ".stream.txt"}
#: The HAL file written beside a HAL stream (``hal``).
HAL_FILE_SUFFIX = ".stream.hal"
#: The whole segment table, written beside the JSON report when the report lists only
#: the first ``SEGMENTS_LISTED`` rows.
SEGMENTS_SUFFIX = ".segments.csv"


def output_stem(source) -> str:
    """A safe file stem from a part's source path (letters, digits, ``._-`` only)."""
    stem = Path(str(source or "part")).stem or "part"
    stem = re.sub(r"[^A-Za-z0-9._-]+", "_", stem).strip("._") or "part"
    return stem


def write_outputs(plan, outdir, stem: str | None = None, formats=("ngc", "csv", "json"), warnings=None) -> list[Path]:
    """Write the chosen outputs of ``plan`` into ``outdir``; returns the paths written.

    warnings : lines to keep in the JSON report (``warnings``: what the reader or the
        planner warned of while making ``plan``)"""
    unknown = [f for f in formats if f not in FORMATS]
    if unknown:
        raise ValueError(f"output format must be one of {', '.join(FORMATS)}; got {', '.join(unknown)}")
    outdir = Path(outdir)
    stem = stem or output_stem(plan.part.source)
    written = []
    for kind in formats:
        path = outdir / f"{stem}{FORMATS[kind]}"
        with atomic_open(path) as handle:
            if kind == "ngc":
                for chunk in program_chunks(plan, title=stem):
                    handle.write(chunk)
            elif kind == "csv":
                csv.writer(handle, lineterminator="\n").writerow(block_header(plan))
                for chunk in block_chunks(plan):
                    handle.write(chunk)
            elif kind == "hal":  # the rows for halstreamer, and the HAL file beside them
                from .hal import stream_hal, stream_text_chunks

                for chunk in stream_text_chunks(plan):
                    handle.write(chunk)
                with atomic_open(outdir / f"{stem}{HAL_FILE_SUFFIX}") as hal_file:
                    hal_file.write(stream_hal(plan, path.name))
                written.append(outdir / f"{stem}{HAL_FILE_SUFFIX}")
            elif kind == "json":
                csv_path = outdir / f"{stem}{SEGMENTS_SUFFIX}"
                program = outdir / f"{stem}{FORMATS['ngc']}" if "ngc" in formats[: list(formats).index("json")] else None
                text, listed = _report_text(plan, warnings, csv_path.name, program, stem)
                if listed < len(plan.analysis.segment_table):  # the report lists the first rows
                    with atomic_open(csv_path) as table:
                        for chunk in segment_csv_chunks(plan):
                            table.write(chunk)
                    written.append(csv_path)
                handle.write(text)
            else:
                from .html import render_html  # imports matplotlib: only when a page is made

                handle.write(render_html(plan))
        written.append(path)
    return written


def _report_text(plan, warnings, csv_name: str, program: Path | None, stem: str) -> tuple[str, int]:
    """The JSON report's text and the number of segment rows it lists: the first
    SEGMENTS_LISTED, or, on a part of more segments (all of them go to the CSV), as many as
    keep the report within the program's size (``program``: the file just written; else the
    program's text is counted), none if even the summary alone is larger."""
    count = len(plan.analysis.segment_table)

    def text(listed: int) -> str:
        report = report_dict(plan, segments_csv=csv_name if listed < count else None, warnings=warnings, segments_listed=listed)
        return json.dumps(report, indent=2, allow_nan=False) + "\n"

    listed = min(count, SEGMENTS_LISTED)
    out = text(listed)
    if count <= SEGMENTS_LISTED or len(out.encode()) <= _MIN_BLOCK_BYTES * plan.intervals:
        return out, listed  # every row listed, or within any program of that many blocks
    if program is not None:
        budget = program.stat().st_size
    else:
        budget = sum(len(chunk.encode()) for chunk in program_chunks(plan, title=stem))
    if len(out.encode()) <= budget:
        return out, listed
    lo, hi = 0, listed  # the most rows that fit (the size grows with them)
    while lo < hi:
        mid = (lo + hi + 1) // 2
        lo, hi = (mid, hi) if len(text(mid).encode()) <= budget else (lo, mid - 1)
    return text(lo), lo


#: A program block takes at least this many bytes (``G1 X0 Y0 F6000.000`` and a newline: 20).
_MIN_BLOCK_BYTES = 16
