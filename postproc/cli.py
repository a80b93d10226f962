"""Command line: ``postproc PART... --machine M [-o OUTDIR] [--feed F] [--tolerance D]``.

Thin over the library: each part is read, planned and written by library calls; library
errors become one line ``file:line: message`` on stderr and an exit status, in one place
(``_fail``). Exit status: 0 done, 1 a failure while planning (or ``--strict`` violations),
2 bad input (part file, machine file, options).
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import List, Optional

import typer

EXIT_OK = 0
EXIT_PLANNING = 1
EXIT_INPUT = 2

app = typer.Typer(add_completion=False, no_args_is_help=True, rich_markup_mode=None)


def _fail(message: str, code: int) -> None:
    typer.echo(message, err=True)
    raise typer.Exit(code)


def _summary_line(path: str, plan, written) -> str:
    errors = plan.chord_error_mm
    worst = float(errors.max()) if errors.size else 0.0
    mean = float(errors.mean()) if errors.size else 0.0
    over = int((errors > plan.tolerance_mm).sum())
    return (
        f"{path}: {plan.machine.name} ({plan.kinematics}), {len(plan.contours)} contours, "
        f"{plan.intervals} intervals, chord error max {worst:.3e} mm mean {mean:.3e} mm "
        f"(tolerance {plan.tolerance_mm:g} mm, {over} intervals over), "
        f"{len(plan.violations)} axis-limit violations, cutting time {plan.cycle_time_s:.3f} s"
        + (f" -> {', '.join(str(p) for p in written)}" if written else "")
    )


@app.command()
def run(
    parts: List[Path] = typer.Argument(..., help="Part files: .dxf or G-code (.ngc, .nc, .gcode, .tap)."),
    machine: str = typer.Option(..., "--machine", "-m", help="Machine YAML path, or a bundled machine: cartesian, polar, redundant."),
    outdir: Path = typer.Option(Path("."), "--output", "-o", help="Folder for PART.ngc, PART.blocks.csv, PART.report.json."),
    feed: Optional[float] = typer.Option(None, "--feed", "-f", help="Programmed feed in mm/s (default: the machine's)."),
    tolerance: Optional[float] = typer.Option(None, "--tolerance", "-t", help="Chord tolerance in mm (default: the machine's)."),
    fit_tolerance: Optional[float] = typer.Option(
        None, "--fit-tolerance", help="Fit runs of short G1 moves with splines within this distance (mm)."
    ),
    strict: bool = typer.Option(False, "--strict", help="Axis-limit violations are an error: no program is written."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="Print nothing but errors."),
    debug: bool = typer.Option(False, "--debug", help="Show tracebacks."),
) -> None:
    """Turn part files into inverse-time motion programs with an exact chord-error report."""
    from .errors import LimitError, MachineError, PostprocError, ReaderError
    from .machine import load_machine
    from .pipeline import plan as make_plan
    from .readers import read

    try:
        machine_def = load_machine(machine)
    except PostprocError as error:
        if debug:
            raise
        _fail(str(error), EXIT_INPUT)
    for option, value in (("--feed", feed), ("--tolerance", tolerance), ("--fit-tolerance", fit_tolerance)):
        if value is not None and not (value > 0 and value < float("inf")):
            _fail(f"postproc: {option} must be a finite number > 0, got {value}", EXIT_INPUT)

    status = EXIT_OK
    for path in parts:
        try:
            part = read(path, fit_tolerance_mm=fit_tolerance)
        except (ReaderError, MachineError, PostprocError) as error:
            if debug:
                raise
            typer.echo(str(error) if str(error).startswith(str(path)) else f"{path}: {error}", err=True)
            status = max(status, EXIT_INPUT)
            continue
        try:
            result = make_plan(part, machine_def, feed_mm_s=feed, tolerance_mm=tolerance)
            if strict and result.violations:
                first = result.violations[0]
                raise LimitError(f"{len(result.violations)} axis-limit violations, first: {first.describe()}")
            written = result.write(outdir)
        except PostprocError as error:
            if debug:
                raise
            typer.echo(f"{path}: {error}", err=True)
            status = max(status, EXIT_PLANNING)
            continue
        except OSError as error:
            if debug:
                raise
            typer.echo(f"{path}: cannot write outputs: {error}", err=True)
            status = max(status, EXIT_PLANNING)
            continue
        if not quiet:
            typer.echo(_summary_line(str(path), result, written))
    raise typer.Exit(status)


def main() -> None:
    """Console-script entry point."""
    try:
        app()
    except KeyboardInterrupt:
        sys.stderr.write("postproc: interrupted\n")
        sys.exit(130)


if __name__ == "__main__":
    main()
