"""SHA-256 of every output of the bundled samples and of the benchmark stages, to show that a
change leaves them bit for bit the same.

Runs ``postproc`` (in this process, one job) on samples/watch_plate.dxf and .ngc for each
machine in machines/ with ``--feed 10`` and ``--feed auto`` and ``--report json,html``, and
hashes every file written; then runs the stages of benchmarks/throughput.py (sampling, the
chord errors of each kinematics, the deviations, the redundancy search with and without
C-acceleration coupling, the allowable feeds) on smaller contours and hashes their arrays.
What differs from run to run (wall and stage times, the output folder) is dropped from the
JSON files before hashing.

    python benchmarks/outputs_digest.py [--save FILE | --compare FILE] [--intervals 2000]

``--compare`` exits 1 and names every entry that differs.
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import io
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

#: Keys of the JSON outputs whose values change from run to run (times, the output folder).
VOLATILE_KEYS = frozenset({"wall_s", "timings", "outdir"})


def _digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _without_volatile(value):
    if isinstance(value, dict):
        return {k: _without_volatile(v) for k, v in value.items() if k not in VOLATILE_KEYS}
    if isinstance(value, list):
        return [_without_volatile(v) for v in value]
    return value


def _file_digest(path: Path) -> str:
    data = path.read_bytes()
    if path.suffix == ".json":
        data = json.dumps(_without_volatile(json.loads(data)), sort_keys=True).encode()
    return _digest(data)


def _array_digest(*arrays) -> str:
    h = hashlib.sha256()
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(str(a.dtype).encode() + str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def sample_digests() -> dict[str, str]:
    from postproc.cli import main as cli

    out: dict[str, str] = {}
    machines = sorted(p.stem for p in (ROOT / "machines").glob("*.yaml"))
    for source in ("watch_plate.dxf", "watch_plate.ngc"):
        for machine in machines:
            for feed in ("10", "auto"):
                with tempfile.TemporaryDirectory() as tmp:
                    argv = [str(ROOT / "samples" / source), "--machine", machine, "-o", tmp, "--feed", feed,
                            "--report", "json,html", "--jobs", "1", "--quiet"]
                    status = 0
                    with contextlib.redirect_stdout(io.StringIO()):
                        try:
                            cli(argv)
                        except SystemExit as done:
                            status = done.code or 0
                    key = f"{source} --machine {machine} --feed {feed}"
                    out[f"{key}: exit"] = str(status)
                    for path in sorted(Path(tmp).iterdir()):
                        out[f"{key}: {path.name}"] = _file_digest(path)
    return out


def benchmark_digests(intervals: int) -> dict[str, str]:
    from throughput import C_STEP, C_VELOCITY, FEED, PERIOD_S, synthetic_contour, thesis_contour

    import postproc
    from postproc.chord import ChordEvaluator
    from postproc.feedrate import allowable_feeds
    from postproc.geometry import Part
    from postproc.kinematics import Polar, polar_angles, resolve_redundancy
    from postproc.kinematics.redundant import _sampled_grid
    from postproc.pipeline import sample_contour, sample_segments

    out: dict[str, str] = {}
    mixed = synthetic_contour(intervals)
    la = synthetic_contour(intervals, seed=2, kinds=("line", "arc"))
    inv = thesis_contour(intervals)
    for name, contour in (("mixed", mixed), ("lines and arcs", la), ("involute", inv)):
        s = sample_contour(contour, FEED, PERIOD_S)
        out[f"{name}: samples"] = _array_digest(s)
        ev = ChordEvaluator(contour, s)
        polar_alpha = Polar().increments(ev.points)
        out[f"{name}: polar increments"] = _array_digest(polar_alpha)
        out[f"{name}: cartesian chord error"] = _array_digest(ev.errors(0.0))
        out[f"{name}: polar chord error"] = _array_digest(ev.errors(polar_alpha))
        both = ChordEvaluator(contour, s, both_directions=True)
        out[f"{name}: polar chord error, both directions"] = _array_digest(both.errors(polar_alpha))
        on_pieces = ChordEvaluator(contour, s, analytic=False)
        out[f"{name}: polar chord error, on the pieces"] = _array_digest(on_pieces.errors(polar_alpha))
        out[f"{name}: polar deviations"] = _array_digest(*ev.deviations(polar_alpha))
        out[f"{name}: graphs"] = _array_digest(ev.graphs)
        out[f"{name}: middle frames"] = _array_digest(*ev.middle_frame())
        red = resolve_redundancy(ev, max_alpha_rad=C_VELOCITY)
        out[f"{name}: redundant alpha"] = _array_digest(red.alpha_rad)
        out[f"{name}: redundant chord error"] = _array_digest(red.chord_error_mm)
        free = resolve_redundancy(ChordEvaluator(contour, s))
        out[f"{name}: redundant (no limit) alpha, chord error"] = _array_digest(free.alpha_rad, free.chord_error_mm)
        cpl = resolve_redundancy(ChordEvaluator(contour, s), max_alpha_rad=C_VELOCITY, max_alpha_step_rad=C_STEP)
        out[f"{name}: coupled alpha"] = _array_digest(cpl.alpha_rad)
        out[f"{name}: coupled chord error"] = _array_digest(cpl.chord_error_mm)
        tol = resolve_redundancy(ChordEvaluator(contour, s), max_alpha_rad=C_VELOCITY, objective="tolerance",
                                 tolerance_mm=1e-4, max_xy_step_mm=1.5 * FEED * PERIOD_S)
        out[f"{name}: tolerance objective, XY limit"] = _array_digest(tol.alpha_rad, tol.chord_error_mm)
        grid = np.stack([np.zeros(len(ev)), polar_alpha, red.alpha_rad])
        out[f"{name}: coupling costs"] = _array_digest(_sampled_grid(ChordEvaluator(contour, s), grid, FEED * PERIOD_S))
    s = sample_segments(la, [FEED] * len(la.segments), PERIOD_S)
    ev = ChordEvaluator(la, s)
    out["lines and arcs per segment: samples"] = _array_digest(s)
    out["lines and arcs per segment: cartesian chord error"] = _array_digest(ev.errors(0.0))
    out["lines and arcs per segment: polar chord error"] = _array_digest(ev.errors(Polar().increments(la.point(s))))
    out["involute: polar angles chord error"] = _array_digest(
        ChordEvaluator(inv, sample_contour(inv, FEED, PERIOD_S)).errors(-np.diff(polar_angles(inv.point(sample_contour(inv, FEED, PERIOD_S))))))
    machine = postproc.load_machine("redundant")
    feeds = allowable_feeds(Part((la,), source="lines and arcs"), machine)
    out["allowable feeds, lines and arcs"] = _digest(repr(feeds).encode())
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--save", type=Path, help="Write the digests to FILE (JSON).")
    group.add_argument("--compare", type=Path, help="Compare with the digests in FILE; exit 1 on any difference.")
    parser.add_argument("--intervals", type=int, default=2000, help="Size of the benchmark contours (default 2000).")
    args = parser.parse_args()
    digests = {**sample_digests(), **benchmark_digests(args.intervals)}
    if args.save:
        args.save.write_text(json.dumps(digests, indent=1, sort_keys=True) + "\n")
    if args.compare:
        saved = json.loads(args.compare.read_text())
        differ = sorted(k for k in saved.keys() | digests.keys() if saved.get(k) != digests.get(k))
        for key in differ:
            print(f"DIFFERS {key}: {saved.get(key, 'missing')[:16]} -> {digests.get(key, 'missing')[:16]}")
        print(f"{len(digests)} digests, {len(differ)} differ")
        return 1 if differ else 0
    for key, value in sorted(digests.items()):
        print(f"{value}  {key}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
