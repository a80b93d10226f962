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
                csv_name = None
                if len(plan.analysis.segment_table) > SEGMENTS_LISTED:  # the report lists the first rows
                    csv_path = outdir / f"{stem}{SEGMENTS_SUFFIX}"
                    with atomic_open(csv_path) as table:
                        for chunk in segment_csv_chunks(plan):
                            table.write(chunk)
                    written.append(csv_path)
                    csv_name = csv_path.name
                json.dump(report_dict(plan, segments_csv=csv_name, warnings=warnings), handle, indent=2, allow_nan=False)
                handle.write("\n")
            else:
                from .html import render_html  # imports matplotlib: only when a page is made

                handle.write(render_html(plan))
        written.append(path)
    return written
