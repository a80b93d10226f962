"""``postproc linuxcnc-run PART --machine M`` and ``postproc linuxcnc-ini MACHINE``."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Optional

import typer

from ..vocabulary import EXIT_FAILED, EXIT_INPUT, EXIT_OK

run_app = typer.Typer(add_completion=False, no_args_is_help=True, rich_markup_mode=None)
ini_app = typer.Typer(add_completion=False, no_args_is_help=True, rich_markup_mode=None)



def _fail(error) -> None:
    typer.echo(" ".join(str(error).split()), err=True)
    raise typer.Exit(EXIT_INPUT)


def summary_lines(result: dict) -> list[str]:
    """The run's figures, one per line (µm, ms)."""
    T = result["sampling_period_s"]
    um = lambda v: f"{v * 1e3:.4g} µm"  # noqa: E731
    return [
        f"{result['machine']} ({result['kinematics']}): {result['blocks']} blocks, servo period "
        f"{result['servo_period_s'] * 1e3:g} ms",
        f"time            planned {result['planned_time_s']:.4f} s, executed {result['executed_time_s']:.4f} s",
        f"block periods   {result['block_time_min_s'] * 1e3:.3f} – {result['block_time_max_s'] * 1e3:.3f} ms "
        f"(T = {T * 1e3:g} ms); off by > 1 %: {result['blocks_off_period']} "
        f"({result['interior_blocks_off_period']} not first or last of a contour)",
        f"position        max {um(result['position_error_max_mm'])} from the plan at the planned block times",
        f"error as cut    max {um(result['executed_error_max_mm'])} (planned {um(result['planned_error_max_mm'])}, "
        f"tolerance {um(result['tolerance_mm'])}); from the planned path max {um(result['deviation_from_plan_max_mm'])}",
        f"over            {result['blocks_over_error']} blocks cut worse than max(planned, tolerance), by up to "
        f"{um(max(result['excess_error_max_mm'], 0.0))}",
        f"depth           XY moved off depth below the safe height: {um(result['xy_travel_off_depth_mm'])}, "
        f"up to {um(result['xy_off_depth_max_mm'])} off",
    ]


def passed(result: dict) -> bool:
    """Every interior block within 1 % of T, no XY motion off depth, nothing cut worse than
    max(planned error, tolerance) beyond the words' rounding."""
    return (result["interior_blocks_off_period"] == 0 and result["xy_travel_off_depth_mm"] == 0.0
            and result["blocks_over_error"] == 0)


@run_app.command()
def linuxcnc_run(
    part: Path = typer.Argument(..., help="Part file (.dxf or G-code)."),
    machine: str = typer.Option(..., "--machine", "-m", help="Machine YAML path or bundled name."),
    feed: Optional[str] = typer.Option(None, "--feed", "-f", help="Feed in mm/s (default: the machine's), or 'auto' (the feed schedule)."),
    tolerance: Optional[float] = typer.Option(None, "--tolerance", "-t", help="Chord tolerance in mm."),
    ini: Optional[Path] = typer.Option(None, "--ini", help="Your LinuxCNC ini (default: one made from the machine)."),
    program: Optional[Path] = typer.Option(None, "--program", help="Run this program (written by postproc from the same part, machine, feed) instead of writing one."),
    servo_cycles: Optional[int] = typer.Option(None, "--servo-cycles", min=1, help="Servo cycles per sampling period in the generated ini (default 40)."),
    json_out: Optional[Path] = typer.Option(None, "--json", help="Write every measurement (per contour) to this JSON file."),
    keep: Optional[Path] = typer.Option(None, "--keep", help="Keep the LinuxCNC run folder here (ini, HAL files, samples)."),
) -> None:
    """Run PART's program in LinuxCNC's simulated motion controller and measure it against the
    plan: block periods, positions, the error as cut, XY motion off depth. Exit 0 when every
    interior block keeps its period, nothing moves in XY off depth and nothing is cut worse
    than max(planned error, tolerance); 1 otherwise; 2 on bad input or no LinuxCNC."""
    import postproc

    from ..errors import PostprocError
    from ..writers._atomic import atomic_open
    from .harness import execute_plan

    try:
        if feed is not None and feed != "auto":
            try:
                feed = float(feed)
            except ValueError:
                raise PostprocError(f"postproc: --feed must be a number (mm/s) or 'auto', got {feed!r}") from None
            if not (feed > 0 and math.isfinite(feed)):
                raise PostprocError(f"postproc: --feed must be a finite number > 0, got {feed}")
        machine_def = postproc.load_machine(machine)
        plan = postproc.plan(postproc.read(part), machine_def, feed_mm_s=feed, tolerance_mm=tolerance, feedrates=False)
        text = program.read_text() if program is not None else None
        result = execute_plan(plan, ini=ini, program=text, servo_cycles=servo_cycles, folder=keep, keep=keep is not None)
    except (PostprocError, OSError) as error:
        _fail(error)
    result["part"] = str(part)
    for line in summary_lines(result):
        typer.echo(line)
    if json_out is not None:
        with atomic_open(json_out) as out:
            json.dump(result, out, indent=1, allow_nan=False)
    raise typer.Exit(EXIT_OK if passed(result) else EXIT_FAILED)


@ini_app.command()
def linuxcnc_ini(
    machine: str = typer.Argument(..., help="Machine YAML path or bundled name."),
    full: bool = typer.Option(False, "--full", help="The harness's whole simulated-machine ini (its HAL files and display script: linuxcnc-run --keep DIR writes them)."),
    servo_cycles: Optional[int] = typer.Option(None, "--servo-cycles", min=1, help="Servo cycles per sampling period (default 40)."),
) -> None:
    """Print the LinuxCNC ini sections ([KINS], [TRAJ], [AXIS_*], [JOINT_*], and the servo
    period in [EMCMOT]) that give the controller postproc's machine limits."""
    import postproc

    from ..errors import PostprocError
    from . import config

    try:
        machine_def = postproc.load_machine(machine)
    except PostprocError as error:
        _fail(error)
    if full:
        typer.echo(config.ini_text(machine_def, servo_cycles=servo_cycles), nl=False)
    else:
        servo_ns = round(config.servo_period_s(machine_def, servo_cycles) * 1e9)
        typer.echo(f"[EMCMOT]\n# {machine_def.sampling_period_s * 1e3:g} ms sampling period = "
                   f"{round(machine_def.sampling_period_s * 1e9 / servo_ns)} servo cycles\nSERVO_PERIOD = {servo_ns}\n")
        typer.echo(config.limits_sections(machine_def), nl=False)
