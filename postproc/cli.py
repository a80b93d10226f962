"""Command line: ``postproc PART... --machine M [-o OUT] [--report json,html] [--jobs N]``.

Thin over the library: the inputs go to one ``postproc.batch.run_batch`` call (read, plan,
write per file, in isolation, in a process pool or in-process), the terminal shows its
progress and a summary table per part (rich), ``--json`` prints the batch record instead.

Errors are one line on stderr, ``file:line: message``. Exit status, decided in one place
(:func:`_guard` for the invocation, ``BatchResult.exit_status`` for the files):

- 0 every file done;
- 1 a file failed (planning, ``--strict`` violations, writing, or a bad file among good
  ones);
- 2 bad invocation (options, machine file) or every input is bad input and none was done.
"""

from __future__ import annotations

import json
import logging
import math
import sys
import time
from contextlib import contextmanager
from pathlib import Path
from typing import List, Optional

import typer

from .vocabulary import EXIT_FAILED, EXIT_INPUT

#: Report formats ``--report`` accepts; the program (.ngc) and velocity blocks (.blocks.csv)
#: are always written.
REPORT_FORMATS = ("json", "html")

app = typer.Typer(add_completion=False, no_args_is_help=True, rich_markup_mode=None)


class _BadOption(Exception):
    """An invalid command-line value (exit status 2)."""


@contextmanager
def _guard(debug: bool):
    """Map library and option errors to one stderr line and an exit status: the one place."""
    from .errors import PostprocError

    try:
        yield
    except typer.Exit:
        raise
    except (_BadOption, PostprocError) as error:
        if debug:
            raise
        typer.echo(" ".join(str(error).split()), err=True)
        raise typer.Exit(EXIT_INPUT)
    except OSError as error:
        if debug:
            raise
        typer.echo(f"postproc: cannot write {error.filename or ''}: {error.strerror or error}".replace(" : ", ": "), err=True)
        raise typer.Exit(EXIT_FAILED)


def _show_version(value: bool) -> None:
    if value:
        from ._version import __version__

        typer.echo(f"postproc {__version__}")
        raise typer.Exit(0)


def _check_positive(option: str, value: Optional[float]) -> None:
    if value is not None and not (value > 0 and math.isfinite(value)):
        raise _BadOption(f"postproc: {option} must be a finite number > 0, got {value}")


def _parse_feed(text: Optional[str]):
    """--feed: a number of mm/s, or 'auto'."""
    if text is None:
        return None
    if text.strip().lower() == "auto":
        return "auto"
    try:
        return float(text)
    except ValueError:
        raise _BadOption(f"postproc: --feed must be a number of mm/s or 'auto', got {text!r}") from None


def parse_point(option: str, text: Optional[str]):
    """``X,Y`` (mm) as two floats, None for None."""
    if text is None:
        return None
    parts = text.split(",")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        values = ()
    if len(values) != 2 or not all(math.isfinite(v) for v in values):
        raise _BadOption(f"postproc: {option} must be two finite numbers X,Y in mm, got {text!r}")
    return values


def _report_formats(text: str) -> tuple[str, ...]:
    chosen = [f.strip().lower() for f in text.split(",") if f.strip()]
    bad = [f for f in chosen if f not in REPORT_FORMATS]
    if bad or not chosen:
        raise _BadOption(
            f"postproc: --report must be a comma-separated list of {', '.join(REPORT_FORMATS)}; got {text!r}"
        )
    return ("ngc", "csv") + tuple(f for f in REPORT_FORMATS if f in chosen)


def _stream_formats(text: Optional[str]) -> tuple[str, ...]:
    """--stream: a controller input beside the program (not a report): only ``hal``."""
    if text is None:
        return ()
    if text.strip().lower() != "hal":
        raise _BadOption(f"postproc: --stream must be hal; got {text!r}")
    return ("hal",)


# ----------------------------------------------------------------------------- terminal


def _um(value_mm: float) -> str:
    return f"{value_mm * 1e3:.4g} µm"


def summary_table(result):
    """A rich Table for one done file (``FileResult`` with a summary); fits 80 columns."""
    from rich.table import Table
    from rich.text import Text

    s = result.summary
    table = Table(title=Text(result.input, overflow="fold"), title_justify="left", show_header=False, min_width=40)
    table.add_column("quantity", style="bold", no_wrap=True)
    table.add_column("value", overflow="fold")
    over = s["intervals_over_tolerance"]
    table.add_row("machine", f"{s['machine']} ({s['kinematics']})")
    table.add_row("contours", str(s["contours"]))
    table.add_row("cycle time", f"{s['cycle_time_s']:.3f} s cutting, {s['intervals']} intervals")
    scheduled = s.get("schedule_feed_mm_s")
    if s["feed_mm_s"] == "auto" and scheduled:
        table.add_row("feed", f"schedule {scheduled[0]:.4g} – {scheduled[1]:.4g} mm/s, ramped from and to rest")
    else:
        table.add_row("feed", f"{s['feed_mm_s']:g} mm/s (constant)")
    table.add_row(
        "chord error",
        Text(
            f"max {_um(s['chord_error_max_mm'])}, mean {_um(s['chord_error_mean_mm'])}, "
            f"tolerance {_um(s['tolerance_mm'])}",
            style="red" if over else "green",
        ),
    )
    table.add_row("over tolerance", Text(f"{over} of {s['intervals']} intervals", style="red" if over else "green"))
    feeds = s.get("allowable_feed_mm_s")
    table.add_row("allowable feed", f"{feeds[0]:.4g} – {feeds[1]:.4g} mm/s" if feeds else "— (not computed)")
    order = s.get("contour_order")
    if order:
        table.add_row("rapids", f"{order['rapid_before_mm']:.4g} → {order['rapid_after_mm']:.4g} mm" + (" (drawing's order)" if order["keep_order"] else ""))
    table.add_row("violations", Text(f"{s['violations']} axis-limit", style="red" if s["violations"] else "green"))
    for row in s.get("violation_summary", []):  # one line per axis and kind, not one per sample
        table.add_row("", Text(f"{row['axis']} {row['kind']}: {row['count']}, worst {row['worst']:.6g} {row['unit']} "
                               f"(limit {row['limit']:.6g} {row['unit']})", style="red"))
    if s.get("drill_points"):
        table.add_row("drill points", f"{s['drill_points']} (drilling cycles skipped; listed in the JSON report)")
    table.add_row("outputs", ", ".join(result.outputs))
    return table


class _Progress:
    """Files done, intervals per second and ETA on stderr; a no-op when disabled.

    Work is counted in files: a running file counts by the fraction of its intervals
    planned (contour by contour), so one long part moves the bar too.
    """

    def __init__(self, total_files: int, enabled: bool, show_warnings: bool = True):
        self.enabled = enabled
        self.show_warnings = show_warnings
        self.total_files = total_files
        self.finished: set[int] = set()
        self.running: dict[int, tuple[int, int]] = {}
        self.stages: dict[int, str] = {}  # what a planned file is doing now (allowable feeds, writing)
        self.intervals_done = 0
        self.start = time.perf_counter()
        if enabled:
            from rich.console import Console
            from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

            self.progress = Progress(
                TextColumn("{task.fields[files]}"),
                BarColumn(bar_width=24),
                TextColumn("{task.fields[rate]}"),
                TimeElapsedColumn(),
                TextColumn("ETA"),
                TimeRemainingColumn(),
                console=Console(stderr=True),
                transient=True,
            )
            self.task = self.progress.add_task("", total=total_files, files=self._files(), rate="")

    def _files(self) -> str:
        text = f"{len(self.finished)}/{self.total_files} files"
        stages = sorted(set(self.stages.values()))
        return text + (f" ({', '.join(stages)})" if stages else "")

    def __enter__(self):
        if self.enabled:
            self.progress.__enter__()
        return self

    def __exit__(self, *exc):
        if self.enabled:
            self.progress.__exit__(*exc)

    def echo_error(self, line: str, style: str = "red") -> None:
        if self.enabled:
            self.progress.console.print(line, markup=False, highlight=False, soft_wrap=True, style=style)
        else:
            typer.echo(line, err=True)

    def __call__(self, event) -> None:
        if event.kind == "stage":
            self.stages[event.index] = event.stage
        else:
            self.stages.pop(event.index, None)
        if event.kind == "finished":
            self.running.pop(event.index, None)
            self.finished.add(event.index)
            if event.result.status == "ok":
                self.intervals_done += event.result.intervals or 0
            if self.show_warnings:  # the file's warnings (kept in batch.json and its report either way)
                for line in event.result.warnings:
                    self.echo_error(line, style="yellow")
            if event.result.error:
                self.echo_error(event.result.error)
        elif event.index not in self.finished:
            self.running[event.index] = (event.done_intervals, event.total_intervals)
        if not self.enabled:
            return
        partial = sum(d / t for d, t in self.running.values() if t)
        planned = self.intervals_done + sum(d for d, _ in self.running.values())
        elapsed = max(time.perf_counter() - self.start, 1e-9)
        self.progress.update(
            self.task, completed=len(self.finished) + partial, files=self._files(), rate=f"{planned / elapsed:,.0f} intervals/s"
        )


# ----------------------------------------------------------------------------- command


@app.command()
def run(
    parts: List[Path] = typer.Argument(..., help="Part files: .dxf or G-code (.ngc, .nc, .gcode, .tap, .cnc, .txt)."),
    machine: str = typer.Option(..., "--machine", "-m", help="Machine YAML path, or a bundled machine: cartesian, polar, redundant."),
    outdir: Path = typer.Option(
        Path("."), "--output", "-o", help="Folder for PART.ngc, PART.blocks.csv, the reports and batch.json."
    ),
    feed: Optional[str] = typer.Option(
        None, "--feed", "-f",
        help="Programmed feed in mm/s (default: the machine's), or 'auto': a feed per sampling interval within the tolerance and every axis limit, as fast as they allow.",
    ),
    max_feed: Optional[float] = typer.Option(None, "--max-feed", help="Feed cap of --feed auto in mm/s (default: the machine's max_feed_mm_s)."),
    feedrates: bool = typer.Option(
        True, "--feedrates/--no-feedrates", help="Compute the allowable feed per segment for the reports (slower)."
    ),
    tolerance: Optional[float] = typer.Option(None, "--tolerance", "-t", help="Chord tolerance in mm (default: the machine's)."),
    fit_tolerance: Optional[float] = typer.Option(
        None, "--fit-tolerance", help="Fit runs of short G1 moves with splines within this distance (mm)."
    ),
    report: str = typer.Option(
        "json", "--report", "-r", help="Reports to write besides the program and blocks: json, html or json,html."
    ),
    gcode_interpreter: str = typer.Option(
        "auto", "--gcode-interpreter",
        help="G-code front end: auto (the built-in reader, and LinuxCNC's interpreter for what it refuses, when installed), builtin or linuxcnc.",
    ),
    recover: bool = typer.Option(False, "--recover", help="DXF: read values that would have to be guessed (e.g. 1.2.3) as ezdxf's recover mode does, each named in a warning."),
    max_intervals: Optional[int] = typer.Option(None, "--max-intervals", min=1, help="Refuse a part that needs more sampling intervals than this (default 10000000)."),
    stream: Optional[str] = typer.Option(
        None, "--stream", help="Also write the joints per servo cycle for LinuxCNC's halstreamer: hal (PART.stream.txt, PART.stream.hal)."
    ),
    table_center: Optional[str] = typer.Option(
        None, "--table-center", help="Rotary table centre X,Y in part coordinates (mm), instead of the machine file's."
    ),
    rotate: Optional[float] = typer.Option(
        None, "--rotate", help="Rotate the part about its origin by this many degrees (counter-clockwise) before placing it."
    ),
    keep_order: bool = typer.Option(
        False, "--keep-order", help="Cut the contours in the drawing's order from the drawing's start points."
    ),
    direction: str = typer.Option(
        "keep", "--direction", help="keep (the drawing's), climb (outer contours clockwise, holes counter-clockwise) or conventional."
    ),
    strict: bool = typer.Option(False, "--strict", help="Axis-limit violations are an error: no outputs for that part."),
    jobs: Optional[int] = typer.Option(None, "--jobs", "-j", min=1, help="Worker processes (default: CPU count; 1 = in-process)."),
    fail_fast: bool = typer.Option(False, "--fail-fast", help="Start no further file after the first failure."),
    quiet: bool = typer.Option(
        False, "--quiet", "-q",
        help="Print nothing but errors: no warnings (they stay in batch.json and the JSON report), no tables, no progress.",
    ),
    json_summary: bool = typer.Option(False, "--json", help="Print the batch record (as in batch.json) on stdout instead of tables."),
    debug: bool = typer.Option(False, "--debug", help="Show tracebacks (runs in-process)."),
    version: bool = typer.Option(
        False, "--version", callback=_show_version, is_eager=True, help="Print the version and exit."
    ),
) -> None:
    """Turn part files into inverse-time motion programs with an exact chord-error report.

    Writes OUT/PART.ngc, OUT/PART.blocks.csv, OUT/PART.report.json and/or .report.html per
    part and OUT/batch.json. Exit status: 0 done, 1 a file failed, 2 bad options or machine,
    or no input could be read.
    """
    from .batch import plain_warnings, run_batch, worker_count
    from .machine import load_machine
    from .placement import placed

    if not debug:
        plain_warnings()
    if not quiet and sys.stderr.isatty():  # on a terminal, as the progress display
        _show_compile_notices()
    compiled_before = _compile_seconds()

    with _guard(debug):
        feed_value = _parse_feed(feed)
        for option, value in (("--feed", None if feed_value == "auto" else feed_value), ("--tolerance", tolerance), ("--fit-tolerance", fit_tolerance)):
            _check_positive(option, value)
        _check_positive("--max-feed", max_feed)
        formats = _report_formats(report) + _stream_formats(stream)
        if gcode_interpreter not in ("auto", "builtin", "linuxcnc"):
            raise _BadOption(f"postproc: --gcode-interpreter must be auto, builtin or linuxcnc; got {gcode_interpreter!r}")
        center = parse_point("--table-center", table_center)
        if rotate is not None and not math.isfinite(rotate):
            raise _BadOption(f"postproc: --rotate must be a finite number of degrees, got {rotate}")
        if direction not in ("keep", "climb", "conventional"):
            raise _BadOption(f"postproc: --direction must be keep, climb or conventional; got {direction!r}")
        machine_def = placed(load_machine(machine), center)
        if worker_count(jobs, len(parts)) == 1:  # one process: a second one compiles kernels it needs later
            _compile_ahead(machine_def.kinematics)
        show_progress = not quiet and sys.stdout.isatty() and sys.stderr.isatty()
        with _Progress(len(parts), show_progress, show_warnings=not quiet) as progress:
            result = run_batch(
                parts, machine_def, outdir, feed_mm_s=feed_value, tolerance_mm=tolerance, fit_tolerance_mm=fit_tolerance,
                feedrates=feedrates, max_feed_mm_s=max_feed, gcode_interpreter=gcode_interpreter, recover=recover,
                max_intervals=max_intervals, rotate_deg=rotate, keep_order=keep_order, direction=direction,
                strict=strict, formats=formats, jobs=jobs, fail_fast=fail_fast, on_event=progress, debug=debug,
            )
    _compile_done(_compile_seconds() - compiled_before)
    if json_summary:
        typer.echo(json.dumps(result.to_dict(), indent=2, allow_nan=False))
    elif not quiet:
        _print_summary(result)
    raise typer.Exit(result.exit_status)


class _Stderr(logging.Handler):
    """Writes records to sys.stderr as it is when each is emitted (not as it was when the
    handler was made: a caller may swap it between runs in one process)."""

    def emit(self, record: logging.LogRecord) -> None:
        sys.stderr.write(self.format(record) + "\n")


def _show_compile_notices() -> None:
    """The kernels log (``postproc.kernels``, INFO) when they first compile: shown on stderr."""
    log = logging.getLogger("postproc.kernels")
    if not any(isinstance(h, _Stderr) for h in log.handlers):  # once per process
        handler = _Stderr()
        handler.setFormatter(logging.Formatter("postproc: %(message)s"))
        log.addHandler(handler)
    log.setLevel(logging.INFO)


def _compile_seconds() -> float:
    from . import _kernels

    return _kernels.compile_seconds()


def _compile_ahead(kinematics: str) -> None:
    """On an empty kernel cache, compile in a second process the kernels a run on this
    kinematics needs late (``postproc._ahead``), while this one compiles the others."""
    from . import _ahead
    from ._kernels import _jit

    _jit.compile_ahead(_ahead.names_for(kinematics))


def _compile_done(seconds: float) -> None:
    """After a run that compiled kernels for ``seconds``: how long that took, on the same logger."""
    if seconds > 0.0:
        logging.getLogger("postproc.kernels").info("compiled in %.1f s (cached for the next runs)", seconds)


def _print_summary(result) -> None:
    from rich.console import Console

    console = Console()
    for file in result.files:
        if file.status == "ok":
            console.print(summary_table(file))
    if len(result.files) > 1 or result.counts["skipped"]:
        counts = result.counts
        console.print(
            f"{len(result.files)} files: {counts['ok']} done, {counts['failed']} failed, {counts['skipped']} skipped "
            f"in {result.wall_s:.1f} s ({result.jobs} jobs) -> {result.batch_file}",
            markup=False, highlight=False,
        )


#: Subcommands besides the main job (``postproc PART ...``): name → "module:attribute" of a
#: typer app, imported only when its name is the first argument (so ``postproc part.dxf``
#: and ``--help`` import none of them).
SUBCOMMANDS: dict[str, str] = {
    "freecad": "postproc.freecad.cli:app",
    "linuxcnc-run": "postproc.linuxcnc.cli:run_app",
    "linuxcnc-ini": "postproc.linuxcnc.cli:ini_app",
    "advise": "postproc.advisor_cli:app",
}


def main(argv: list[str] | None = None) -> None:
    """Console-script entry point: ``postproc NAME ...`` runs the subcommand NAME when
    ``SUBCOMMANDS`` has it, anything else is the main job."""
    import importlib

    args = sys.argv[1:] if argv is None else list(argv)
    try:
        if args and args[0] in SUBCOMMANDS:
            module, _, attribute = SUBCOMMANDS[args[0]].partition(":")
            sub = getattr(importlib.import_module(module), attribute)
            sub(args=args[1:], prog_name=f"postproc {args[0]}")
        else:
            app(args=args, prog_name="postproc")
    except KeyboardInterrupt:
        sys.stderr.write("postproc: interrupted\n")
        sys.exit(130)


if __name__ == "__main__":
    main()
