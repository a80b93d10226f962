"""The execution harness: plan a part, run its program in LinuxCNC's simulated motion
controller, measure the run against the plan (``measure.measure``)."""

from __future__ import annotations

from pathlib import Path

from . import measure as _measure
from .run import run_program

__all__ = ["execute_plan"]


def execute_plan(plan, *, ini: Path | None = None, program: str | None = None, servo_cycles: int | None = None,
                 folder: Path | None = None, keep: bool = False, timeout_s: float = 600.0) -> dict:
    """Run ``plan``'s program (written by ``postproc.writers.gcode`` unless ``program``, the
    text of a program written from this plan, is given) on the simulated machine (or the
    user's ``ini``) and return the measurements (a JSON-ready dict)."""
    from ..writers.gcode import program_chunks

    text = program if program is not None else "".join(program_chunks(plan, "part"))
    samples = run_program(text, None if ini is not None else plan.machine, ini=ini, folder=folder, keep=keep,
                          timeout_s=timeout_s, servo_cycles=servo_cycles)
    result = _measure.measure(plan, text, samples)
    result["servo_cycles"] = len(samples.line)
    return result
