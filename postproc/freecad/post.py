"""The FreeCAD post processor's work: Path objects in, postproc's program and reports out.

FreeCAD 0.20 loads a post module ``NAME_post.py`` and calls ``export(objectslist, filename,
argstring)``, which returns the G-code text (and writes ``filename`` unless it is ``"-"``).
The module ``postproc_post.py`` that ``postproc freecad install`` writes is a shim over this
one: it checks that FreeCAD runs on postproc's numpy, then takes ``TOOLTIP``,
``TOOLTIP_ARGS``, ``UNITS``, ``MACHINE_NAME`` and ``export`` from here.

``export`` converts the objects' Path commands (``postproc.freecad.convert_commands``),
plans the part on the chosen machine and writes, beside ``filename``:

- ``filename`` itself: postproc's program (one G93 block per sampling period), with
  FreeCAD's comments and tool changes as comments before the contour they precede;
- ``STEM.blocks.csv`` and the reports (``--report json,html``: ``STEM.report.json``,
  ``STEM.report.html``), as ``postproc PART -o DIR`` writes them;
- ``STEM.part.ngc``: the toolpath as postproc planned it (lines and arcs at full precision,
  absolute arc centres), so ``postproc STEM.part.ngc --machine M`` gives the same plan.

Every postproc error reaches FreeCAD as one ``PostError`` whose message is one line.
"""

from __future__ import annotations

import argparse
import math
import shlex
from pathlib import Path

import numpy as np

from ..errors import PostprocError
from ._convert import SNAP_MM, _comment_text, convert_commands

__all__ = ["MACHINE_NAME", "TOOLTIP", "TOOLTIP_ARGS", "UNITS", "PostError", "export", "parse_arguments", "part_gcode"]

TOOLTIP = """postproc: plans the job for a micromilling machine with sampling period T
(cartesian XY, polar XC or redundant XYC) and writes one inverse-time (G93) block per
period, with the exact chord error of every block in the reports beside the program.
Feed moves become contours (one per depth pass); rapids, plunges and retracts are
postproc's own. Drilling cycles are refused (or skipped with --skip-drilling)."""

UNITS = "G21"
MACHINE_NAME = "postproc"
REPORT_FORMATS = ("json", "html")


class PostError(Exception):
    """What FreeCAD's user sees when the job cannot be posted: one line."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse would exit FreeCAD
        usage = " ".join(self.format_usage().split()).removeprefix("usage: ")
        raise PostError(f"postproc post: {message} (arguments: {usage})")


def _feed(text: str):
    if text.strip().lower() == "auto":
        return "auto"
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number of mm/s or 'auto', got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be > 0 mm/s, got {text!r}")
    return value


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be > 0, got {text!r}")
    return value


def _snap(text: str) -> float:
    value = float(text)
    if not (math.isfinite(value) and value >= 0):
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text!r}")
    return value


def _reports(text: str) -> tuple:
    chosen = tuple(f.strip().lower() for f in text.split(",") if f.strip())
    bad = [f for f in chosen if f not in REPORT_FORMATS]
    if bad or not chosen:
        raise argparse.ArgumentTypeError(f"must be a comma-separated list of {', '.join(REPORT_FORMATS)}, got {text!r}")
    return tuple(f for f in REPORT_FORMATS if f in chosen)


parser = _Parser(prog="postproc", add_help=False)
parser.add_argument("--machine", default="redundant",
                    help="machine YAML path or bundled machine: cartesian, polar, redundant (default redundant)")
parser.add_argument("--feed", type=_feed, default=None,
                    help="feed in mm/s, or 'auto' (each segment at its allowable feed); "
                         "default: the job's lowest cutting feed (F = 0: the machine's default feed)")
parser.add_argument("--tolerance", type=_positive, default=None, help="chord tolerance in mm (default: the machine's)")
parser.add_argument("--report", type=_reports, default=("json",),
                    help="reports beside the program: json, html or json,html (default json)")
parser.add_argument("--snap", type=_snap, default=SNAP_MM,
                    help=f"coordinates this close (mm) to one met before are that one (default {SNAP_MM:g})")
parser.add_argument("--skip-drilling", action="store_true",
                    help="skip drilling cycles (G73, G81-G89) instead of refusing the job")
parser.add_argument("--strict", action="store_true", help="refuse a plan that exceeds an axis limit")

TOOLTIP_ARGS = parser.format_help()


def parse_arguments(argstring: str | None) -> argparse.Namespace:
    try:
        words = shlex.split(argstring or "")
    except ValueError as error:
        raise PostError(f"postproc post: cannot split the arguments {argstring!r}: {error}") from None
    return parser.parse_args(words)


def _active(obj) -> bool:
    if hasattr(obj, "Active") and not obj.Active:
        return False
    base = getattr(obj, "Base", None)
    return not (hasattr(base, "Active") and not base.Active)


def _operations(objectslist):
    """``(label, [(name, parameters), ...])`` per active Path object, compounds expanded."""
    out = []
    for obj in objectslist:
        if not _active(obj):
            continue
        if hasattr(obj, "Group") and not hasattr(obj, "Path"):
            out.extend(_operations(obj.Group))
            continue
        if not hasattr(obj, "Path"):
            raise PostError(f"postproc post: the object {getattr(obj, 'Label', obj)!r} is not a Path object")
        label = str(getattr(obj, "Label", "") or getattr(obj, "Name", "object"))
        out.append((label, [(c.Name, dict(c.Parameters)) for c in obj.Path.Commands]))
    return out


def _number(value: float) -> str:
    """Shortest positional decimal that reads back as ``value`` (the G-code lexer takes no
    exponents)."""
    text = np.format_float_positional(float(value), unique=True, trim="-")
    return "0" if text in ("-0", "0") else text


def part_gcode(part, clearance_mm: float = 0.5) -> str:
    """The contours of ``part`` as RS274NGC that ``postproc.read`` turns back into the same
    contours: lines and arcs (absolute centres, G90.1) at each contour's Z, a rapid between
    contours. Only lines and arcs (what FreeCAD paths give)."""
    if not part.contours:
        return "M2\n"
    safe = _number(max(c.z_mm for c in part.contours) + clearance_mm)
    lines = ["(the toolpath as postproc planned it)", "G21 G90 G90.1 G17 G94"]
    for index, contour in enumerate(part.contours):
        x, y = contour.start
        lines += [f"(contour {index})", f"G0 Z{safe}", f"G0 X{_number(x)} Y{_number(y)}", f"G1 Z{_number(contour.z_mm)} F60"]
        for segment in contour.segments:
            x, y = segment.end
            if segment.kind == "line":
                lines.append(f"G1 X{_number(x)} Y{_number(y)}")
            elif segment.kind == "arc":
                code = "G2" if segment.sweep_rad < 0 else "G3"
                turns = max(1, math.ceil(abs(segment.sweep_rad) / (2 * math.pi) - 1e-9))
                cx, cy = segment.center
                extra = f" P{turns}" if turns > 1 else ""
                lines.append(f"{code} X{_number(x)} Y{_number(y)} I{_number(cx)} J{_number(cy)}{extra}")
            else:
                raise PostprocError(f"contour {index}: a {segment.kind} segment cannot be written as G-code lines and arcs")
    lines += [f"G0 Z{safe}", "M2"]
    return "\n".join(lines) + "\n"


def _program_text(plan, conversion, title: str, header: list[str]) -> str:
    """postproc's program with FreeCAD's comments before the contours they precede."""
    from ..writers.gcode import program_chunks

    text = "".join(program_chunks(plan, title=title))
    lines = text.split("\n")
    out = lines[:3] + [f"({_comment_text(h)})" for h in header] + lines[3:]
    result, contour = [], 0
    for line in out:
        if line.startswith("(contour ") and contour < len(conversion.comments):
            result += [f"(FreeCAD: {c})" for c in conversion.comments[contour]]
            contour += 1
        elif line == "M2":
            result += [f"(FreeCAD: {c})" for c in conversion.trailing_comments]
        result.append(line)
    return "\n".join(result)


def _one_line(error: BaseException) -> str:
    return " ".join(str(error).split())


def export(objectslist, filename, argstring):
    """FreeCAD's post entry point: plan the objects' toolpath with postproc and return the
    program's text; unless ``filename`` is ``"-"``, write it to ``filename`` and the blocks,
    the reports and ``STEM.part.ngc`` beside it. Raises ``PostError`` (one line)."""
    try:
        return _export(objectslist, filename, argstring)
    except PostError:
        raise
    except PostprocError as error:
        raise PostError(f"postproc post: {_one_line(error)}") from None
    except OSError as error:
        raise PostError(f"postproc post: cannot write {error.filename or filename}: {error.strerror or error}") from None


def _export(objectslist, filename, argstring):
    import postproc

    from ..writers import atomic_open, output_stem

    args = parse_arguments(argstring)
    machine = postproc.load_machine(args.machine)
    writing = filename not in (None, "", "-")
    stem = output_stem(filename) if writing else "freecad"
    operations = _operations(objectslist)
    conversion = convert_commands(
        operations, default_feed_mm_s=machine.default_feed_mm_s, snap_mm=args.snap,
        skip_drilling=args.skip_drilling, source=stem,
    )
    if not conversion.part.contours:
        labels = ", ".join(label for label, _ in operations) or "none"
        raise PostError(f"postproc post: no feed moves in the XY plane to plan (objects: {labels})")
    feed = args.feed if args.feed is not None else conversion.feed_mm_s
    plan = postproc.plan(conversion.part, machine, feed_mm_s=feed, tolerance_mm=args.tolerance)
    if args.strict and plan.violations:
        first = plan.violations[0]
        raise PostError(f"postproc post: {len(plan.violations)} axis-limit violations (--strict), first: {first.describe()}")
    chord = plan.chord_error_mm
    header = [
        f"FreeCAD job posted by postproc_post: {len(conversion.part.contours)} contours from "
        f"{', '.join(label for label, _ in operations)}",
        f"feed {'auto' if feed == 'auto' else f'{plan.feed_mm_s:g} mm/s'}, chord error max {float(chord.max()) * 1e3:.4g} um, "
        f"tolerance {plan.tolerance_mm * 1e3:.4g} um, {len(plan.violations)} axis-limit violations",
    ]
    header += list(conversion.skipped)
    if conversion.ramps:
        header.append(f"{conversion.ramps} moves changed XY and Z together (ramps, helices): "
                      "each is a contour at the Z where it ends")
    text = _program_text(plan, conversion, stem, header)
    if writing:
        target = Path(filename)
        with atomic_open(target) as handle:
            handle.write(text)
        with atomic_open(target.with_name(f"{stem}.part.ngc")) as handle:
            handle.write(part_gcode(conversion.part, plan.clearance_mm))
        plan.write(target.parent, stem=stem, formats=("csv",) + args.report)
    return text
