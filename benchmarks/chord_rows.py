"""Where the exact chord-error kernel's time goes in an allowable-feed search, by row kind.

The generated drawing of ``throughput.dxf_part`` (10⁵ segments by default) is planned on a
bundled machine without feeds, then its allowable feeds are searched on the machine's own
kinematics (``postproc.feedrate.feed_table``). Every ``ChordEvaluator.errors`` call of the
search with more than ``--min-rows`` intervals is also timed once more, row kind by row kind
(one line, one arc, one joint of two, several joints, a series graph, two graphs), in
``postproc._kernels.hausdorff.errors``: rows, seconds and µs per row of each kind; and, on
every tenth row across joints of lines and arcs, which pieces the corner certificates
measure at a vertex alone (``_corner_pieces``, ``_end_pieces_at_vertices``). The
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
    corners, chains = Counter(), Counter()  # the certificates' answers: 0 neither … 3 both pieces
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
            _certificates(self, alpha_all, kinds, corners, chains)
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
    for name, counts in (("one joint: pieces measured at the vertex", corners),
                         ("several joints of lines and arcs: end pieces at their vertex", chains)):
        total_rows = sum(counts.values())
        if total_rows:
            shares = ", ".join(f"{label} {counts[k] / total_rows:.0%}" for k, label in
                               ((3, "both"), (1, "the first"), (2, "the last"), (0, "neither")))
            print(f"{name} (every tenth row, {total_rows}): {shares}")


def _certificates(evaluator, alpha, kinds, corners, chains) -> None:
    """Tally the corner certificates on every tenth row across one joint (LOCAL_PAIR) and
    across several joints of lines and arcs (LOCAL_NONE, every piece closed-form)."""
    from postproc._kernels.certificates import _corner_pieces, _end_pieces_at_vertices
    from postproc._kernels.layout import LOCAL_NONE, LOCAL_PAIR

    closed = evaluator._closed_pieces if np.any(kinds == LOCAL_NONE) else None
    first = evaluator._first if closed is not None else None
    for i in np.flatnonzero((kinds == LOCAL_PAIR) | (kinds == LOCAL_NONE))[::10]:
        (px, py), (qx, qy), a = evaluator.start_points[i], evaluator.end_points[i], float(alpha[i])
        c, s = np.cos(a), np.sin(a)
        dx, dy = c * qx - s * qy - px, s * qx + c * qy - py
        if kinds[i] == LOCAL_PAIR:
            corners[_corner_pieces(evaluator.graphs[i], px, py, qx, qy, dx, dy, a)] += 1
        elif np.all(closed[first[i]:first[i + 1], 0] != 0.0):
            chains[_end_pieces_at_vertices(closed, first[i], first[i + 1], px, py, qx, qy, dx, dy, a)] += 1


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--machine", default="polar", help="a bundled machine (default polar)")
    parser.add_argument("--segments", type=int, default=100_000, help="segments of the generated drawing")
    parser.add_argument("--min-rows", type=int, default=20_000, help="time evaluations of more intervals than this")
    args = parser.parse_args()
    main(args.machine, args.segments, args.min_rows)
