"""Setup advisor speed: ``postproc.advise`` on the bundled sample, one core, warm.

    python benchmarks/advise.py [--repeat 2] [--rotate]

Pins itself to one CPU, runs every advice once to load the compiled kernels (and discards
that run), then times ``repeat`` runs per machine and prints the wall and CPU time (on a
shared machine the CPU time is the one-core figure), the number of
placements planned, the best placement and its gain over the drawing's placement.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import postproc

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--rotate", action="store_true")
    parser.add_argument("--machines", default="polar,redundant")
    args = parser.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    part = postproc.read(ROOT / "samples" / "watch_plate.dxf")
    for name in args.machines.split(","):
        machine = postproc.load_machine(name)
        postproc.advise(part, machine, rotate=args.rotate)  # warm-up: kernels loaded or compiled
        times, cpu = [], []
        for _ in range(args.repeat):
            start, start_cpu = time.perf_counter(), time.process_time()
            advice = postproc.advise(part, machine, rotate=args.rotate)
            times.append(time.perf_counter() - start)
            cpu.append(time.process_time() - start_cpu)
        x, y = advice.best.table_center_mm
        print(
            f"{name:10s} wall {min(times):6.2f} s, CPU {min(cpu):6.2f} s (runs: {', '.join(f'{t:.2f}/{c:.2f}' for t, c in zip(times, cpu))}), "
            f"{len(advice.evaluations)} plans, "
            f"best centre ({x:.4f}, {y:.4f}) rot {advice.best.rotate_deg:g}: {advice.best.cycle_time_s:.4g} s, "
            f"drawing {advice.drawing.cycle_time_s:.4g} s (gain {advice.gain_over_drawing:.3f}x), "
            f"cartesian {advice.cartesian.cycle_time_s:.4g} s"
        )


if __name__ == "__main__":
    main()
