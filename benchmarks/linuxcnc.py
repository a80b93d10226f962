"""The sample part on LinuxCNC's simulated motion controller: the figures of docs/linuxcnc.md.

For each case (machine, program modes, servo cycles per sampling period) the program of
``samples/watch_plate.dxf`` at the machine's default feed runs in LinuxCNC (postproc.linuxcnc)
and is measured against the plan. Program modes:

- ``plain``: the blocks alone (default G64 blending, plunges and retracts blended in), the
  program postproc wrote before these modes;
- ``P=δ`` / ``P=δ/2``: what postproc writes, with the blending tolerance G64 P at that
  fraction of the chord tolerance (δ/2 is the default).

    python benchmarks/linuxcnc.py [--machines cartesian,polar,redundant] [--quick]

One run takes 5–15 s; the full table ≈ 3 min. Needs LinuxCNC (linuxcnc-uspace), run as an
ordinary user or as root with the user postproc-lcnc.
"""

from __future__ import annotations

import argparse
import re

import postproc
from postproc.linuxcnc.harness import execute_plan
from postproc.writers.gcode import program_chunks


def variant(program: str, mode: str, tolerance_mm: float) -> str:
    if mode == "plain":
        program = program.replace("G4 P0\n", "").replace(" G61.1", "")
        return re.sub(r"G93 G64 P[0-9.]+ Q0\n", "G93\n", program)
    fraction = {"P=δ": 1.0, "P=δ/2": 0.5}[mode]
    return re.sub(r"G64 P[0-9.]+ Q0", f"G64 P{fraction * tolerance_mm:.9f} Q0", program)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--machines", default="cartesian,polar,redundant")
    parser.add_argument("--quick", action="store_true", help="only the default modes (P=δ/2, 40 cycles)")
    args = parser.parse_args()
    cases = []
    for name in args.machines.split(","):
        if args.quick:
            cases.append((name, "P=δ/2", 40))
        elif name == "cartesian":
            cases += [(name, "plain", 5), (name, "P=δ", 5), (name, "P=δ/2", 5), (name, "P=δ", 20), (name, "P=δ/2", 20),
                      (name, "P=δ", 40), (name, "P=δ/2", 40)]
        else:
            cases += [(name, "plain", 5), (name, "P=δ/2", 5), (name, "P=δ/2", 40)]
    print("| machine | program | servo period | blocks off T by > 1 % (interior) | block time ms | cycle time s "
          "(planned) | position error µm | error as cut µm (planned) | from planned path µm | blocks cut worse "
          "(by µm) | XY travel off depth µm |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    plans = {}
    for name, mode, cycles in cases:
        if name not in plans:
            plans[name] = postproc.plan(postproc.read("samples/watch_plate.dxf"), postproc.load_machine(name), feedrates=False)
        plan = plans[name]
        program = variant("".join(program_chunks(plan, "watch_plate")), mode, plan.tolerance_mm)
        r = execute_plan(plan, program=program, servo_cycles=cycles)
        print(
            f"| {name} | {mode} | {plan.period_s / cycles * 1e3:g} ms | {r['blocks_off_period']} "
            f"({r['interior_blocks_off_period']}) | {r['block_time_min_s'] * 1e3:.2f}–{r['block_time_max_s'] * 1e3:.2f} "
            f"| {r['executed_time_s']:.3f} ({r['planned_time_s']:.3f}) | {r['position_error_max_mm'] * 1e3:.3g} "
            f"| {r['executed_error_max_mm'] * 1e3:.4f} ({r['planned_error_max_mm'] * 1e3:.4f}) "
            f"| {r['deviation_from_plan_max_mm'] * 1e3:.3f} | {r['blocks_over_error']} "
            f"({max(r['excess_error_max_mm'], 0) * 1e3:.3f}) | {r['xy_travel_off_depth_mm'] * 1e3:.3g} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
