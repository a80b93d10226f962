"""``postproc advise PART --machine M [--rotate] [--json] [-o DIR]``: the setup advisor.

Thin over ``postproc.advise``: reads the part, searches its placement, prints the best
placement beside the drawing's and the cartesian machine's (or, with ``--json``, the advice
record), and with ``-o DIR`` writes ``DIR/PART.advice.json`` and ``DIR/PART.advice.html``.
Errors are one line on stderr; exit status 0 done, 1 no placement fits or can be planned,
2 bad input (part, machine, options).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import typer

app = typer.Typer(add_completion=False, no_args_is_help=True, rich_markup_mode=None)


@app.command()
def advise(
    part: Path = typer.Argument(..., help="Part file: .dxf or G-code."),
    machine: str = typer.Option(..., "--machine", "-m", help="Machine YAML path, or a bundled machine: cartesian, polar, redundant."),
    rotate: bool = typer.Option(False, "--rotate", help="Search the part's rotation too (every 30°)."),
    outdir: Optional[Path] = typer.Option(None, "--output", "-o", help="Write PART.advice.json and PART.advice.html here."),
    json_out: bool = typer.Option(False, "--json", help="Print the advice record (JSON) on stdout instead of a table."),
    tolerance: Optional[float] = typer.Option(None, "--tolerance", "-t", help="Chord tolerance in mm (default: the machine's)."),
    seed: int = typer.Option(0, "--seed", help="Seed of the search's random candidates."),
    keep_order: bool = typer.Option(False, "--keep-order", help="Plan the contours in the drawing's order (as the main command's option)."),
    direction: str = typer.Option("keep", "--direction", help="keep, climb or conventional (as the main command's option)."),
    debug: bool = typer.Option(False, "--debug", help="Show tracebacks."),
) -> None:
    """Find where to clamp PART on the rotary table for the shortest cycle time (--feed auto)."""
    from .advisor import advise as run_advise
    from .advisor_report import write_advice
    from .batch import plain_warnings
    from .cli import _BadOption, _check_positive, _guard
    from .errors import LimitError
    from .machine import load_machine
    from .readers import read
    from .writers import output_stem

    if not debug:
        plain_warnings()
    with _guard(debug):
        _check_positive("--tolerance", tolerance)
        if direction not in ("keep", "climb", "conventional"):
            raise _BadOption(f"postproc advise: --direction must be keep, climb or conventional; got {direction!r}")
        machine_def = load_machine(machine)
        part_def = read(part)
        try:
            advice = run_advise(part_def, machine_def, rotate=rotate, tolerance_mm=tolerance, seed=seed, keep_order=keep_order, direction=direction)
        except LimitError as error:
            if debug:
                raise
            typer.echo(" ".join(str(error).split()), err=True)
            raise typer.Exit(1)
        if outdir is not None:
            write_advice(advice, outdir, output_stem(part), part_path=str(part), machine_arg=machine)
    if json_out:
        typer.echo(json.dumps(advice.to_dict(str(part), machine), indent=1, allow_nan=False))
    else:
        _print(advice, str(part), machine)


def _print(advice, part_path: str, machine_arg: str) -> None:
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"{part_path} on {advice.machine}", title_justify="left")
    for column in ("placement", "centre X, Y mm", "rot °", "cycle s", "max µm", "over", "viol."):
        table.add_column(column, justify="left" if column == "placement" else "right", no_wrap=column != "placement")
    rows = [("best", advice.best), ("drawing", advice.drawing)]
    if advice.kinematics != "cartesian":
        rows.append(("cartesian", advice.cartesian))
    for label, e in rows:
        x, y = e.table_center_mm
        if e.error:
            table.add_row(label, f"{x:.4f}, {y:.4f}", f"{e.rotate_deg:g}", "—", "—", "—", "—")
            continue
        table.add_row(
            label, f"{x:.4f}, {y:.4f}", f"{e.rotate_deg:g}", f"{e.cycle_time_s:.4g}", f"{e.chord_error_max_mm * 1e3:.3g}",
            str(e.over_tolerance), str(e.violations),
        )
    console = Console()
    console.print(table)
    gain = f"gain {advice.gain_over_drawing:.3f}× over the drawing's placement" if advice.drawing.usable else f"drawing's placement {advice.drawing.error or 'has travel violations'}"
    if advice.kinematics != "cartesian" and advice.gain_over_cartesian is not None:
        gain += f", {advice.gain_over_cartesian:.3f}× over the cartesian machine"
    console.print(f"{gain}; {len(advice.evaluations)} placements planned in {advice.elapsed_s:.1f} s", markup=False, highlight=False)
    if advice.note:
        console.print(advice.note, markup=False, highlight=False)
    console.print(advice.command(part_path, machine_arg), markup=False, highlight=False, soft_wrap=True)
