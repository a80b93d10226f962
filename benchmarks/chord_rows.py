"""Where the exact chord-error kernel's time goes in an allowable-feed search, by row kind.

The generated drawing of ``throughput.dxf_part`` (10⁵ segments by default) is planned on a
bundled machine without feeds, then its allowable feeds are searched on the machine's own
kinematics (``postproc.feedrate.feed_table``). Every ``ChordEvaluator.errors`` call of the
search with more than ``--min-rows`` intervals is also timed once more, row kind by row kind
(one line, one arc, one joint of two, several joints, a series graph, two graphs), in
``postproc._kernels.hausdorff.errors``: rows, seconds and µs per row of each kind. The
search's wall time printed includes those second evaluations (and the ``take`` of each
kind's rows); without them it is about the wall time less their seconds.

    taskset -c 0 python benchmarks/chord_rows.py [--machine polar] [--segments 100000]

The drawing is written to a temporary directory and deleted. Run on one core; the commit is
printed with the results.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

KIND_NAMES = {0.0: "several joints", 1.0: "series graph", 2.0: "line", 3.0: "arc", 4.0: "one joint (two pieces)",
              5.0: "two series graphs"}


def main(machine_name: str, segments: int, min_rows: int) -> None:
    from throughput import dxf_part

    import postproc.chord as chord
    from postproc._kernels import hausdorff
    from postproc._kernels.layout import _G_OK
    from postproc.feedrate import feed_table
    from postproc.machine import load_machine
    from postproc.pipeline import plan
    from postproc.readers import read

    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=HERE, capture_output=True, text=True).stdout.strip()
    machine = load_machine(str(HERE.parent / "machines" / f"{machine_name}.yaml"))
    seconds, rows = Counter(), Counter()
    busy = [False]
    errors = chord.ChordEvaluator.errors

    def timed(self, alpha):
        if not busy[0] and len(self) > min_rows:
            busy[0] = True  # the kind-by-kind timing evaluates through ``take``, not again here
            kinds = self.graphs[:, _G_OK]
            alpha_all = np.broadcast_to(np.asarray(alpha, dtype=np.float64), (len(self),))
            for kind in np.unique(kinds):
                chosen = np.flatnonzero(kinds == kind)
                part = self.take(chosen)
                out = np.empty(len(chosen))
                a = np.ascontiguousarray(alpha_all[chosen])
                start = time.perf_counter()
                hausdorff.errors(part._p, part._q, a, part._first, part._kernel_pieces, part.graphs, part.refine_steps,
                                 part.both_directions, out)
                seconds[float(kind)] += time.perf_counter() - start
                rows[float(kind)] += len(chosen)
            busy[0] = False
        return errors(self, alpha)

    with tempfile.TemporaryDirectory() as tmp:
        drawing = Path(tmp) / "drawing.dxf"
        dxf_part(drawing, segments)
        part = read(drawing)
    planned = plan(part, machine, feedrates=False)
    chord.ChordEvaluator.errors = timed
    try:
        start = time.perf_counter()
        feed_table(planned, kinematics=(machine.kinematics,), redundant_policies=("locked",))
        total = time.perf_counter() - start
    finally:
        chord.ChordEvaluator.errors = errors
    print(f"commit {commit}, machine {machine_name}, {segments} segments: the search with the timing "
          f"{total:.2f} s; the kernel timed again by row kind {sum(seconds.values()):.2f} s")
    print(f"{'row kind':<26}{'rows':>12}{'seconds':>10}{'µs per row':>12}")
    for kind in sorted(rows):
        print(f"{KIND_NAMES.get(kind, str(kind)):<26}{rows[kind]:>12}{seconds[kind]:>10.2f}{seconds[kind] / rows[kind] * 1e6:>12.2f}")
    print(f"{'all':<26}{sum(rows.values()):>12}{sum(seconds.values()):>10.2f}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--machine", default="polar", help="a bundled machine (default polar)")
    parser.add_argument("--segments", type=int, default=100_000, help="segments of the generated drawing")
    parser.add_argument("--min-rows", type=int, default=20_000, help="time evaluations of more intervals than this")
    args = parser.parse_args()
    main(args.machine, args.segments, args.min_rows)
