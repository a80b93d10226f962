"""Outputs of the bundled samples, to compare two commits byte for byte.

    python benchmarks/same_outputs.py write DIR       # every sample × machine × feed into DIR
    python benchmarks/same_outputs.py compare A B     # every file of A equals the one in B

``write`` runs ``postproc SAMPLE --machine M -o DIR/M[-auto]/STEM --report json,html`` for
every part in samples/ and every bundled machine, at the machine's feed and with
``--feed auto``. ``compare`` compares every file byte for byte, except batch.json, whose
timings and output folder differ from run to run: there those fields are left out. Exit
status 0 when everything is equal, 1 otherwise (the differing files are listed).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MACHINES = ("cartesian", "polar", "redundant")
#: batch.json fields that depend on the run, not on the numbers
_RUN_FIELDS = ("wall_s", "outdir", "timings")


def write(out: Path) -> None:
    parts = sorted((ROOT / "samples").glob("*.dxf")) + sorted((ROOT / "samples").glob("*.ngc"))
    for machine in MACHINES:
        for feed in (None, "auto"):
            for part in parts:
                target = out / (machine + ("-auto" if feed else "")) / f"{part.stem}{part.suffix.replace('.', '-')}"
                command = [sys.executable, "-m", "postproc", str(part.relative_to(ROOT)), "--machine", machine,
                           "-o", str(target), "--report", "json,html", "--quiet", "--jobs", "1"]
                if feed:
                    command += ["--feed", feed]
                status = subprocess.run(command, cwd=ROOT).returncode
                print(f"{status}  {' '.join(command[3:])}")


def _strip(value):
    if isinstance(value, dict):
        return {k: _strip(v) for k, v in value.items() if k not in _RUN_FIELDS}
    if isinstance(value, list):
        return [_strip(v) for v in value]
    return value


def compare(a: Path, b: Path) -> int:
    files_a = {p.relative_to(a) for p in a.rglob("*") if p.is_file()}
    files_b = {p.relative_to(b) for p in b.rglob("*") if p.is_file()}
    bad = sorted(str(p) + " (missing on one side)" for p in files_a ^ files_b)
    for name in sorted(files_a & files_b):
        left, right = (a / name).read_bytes(), (b / name).read_bytes()
        if name.name == "batch.json":
            left, right = (_strip(json.loads(x)) for x in (left, right))
        if left != right:
            bad.append(str(name))
    print(f"{len(files_a & files_b)} files compared, {len(bad)} differ")
    for name in bad:
        print("  differs:", name)
    return 1 if bad else 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("write").add_argument("out", type=Path)
    both = sub.add_parser("compare")
    both.add_argument("a", type=Path)
    both.add_argument("b", type=Path)
    args = parser.parse_args()
    if args.command == "write":
        write(args.out)
        return 0
    return compare(args.a, args.b)


if __name__ == "__main__":
    sys.exit(main())
