"""Data safety: outputs appear complete or not at all, even under SIGKILL;
an existing output is replaced only by a complete new one; inputs are never modified."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

import postproc
from postproc.writers import atomic_open
from postproc.writers._atomic import stale_temporaries

ROOT = Path(__file__).resolve().parent.parent

SLOW_WRITER = textwrap.dedent("""
    import sys, time
    from postproc.writers import atomic_open
    with atomic_open(sys.argv[1]) as handle:
        for i in range(100000):
            handle.write(f"new line {i}\\n")
            if i == 1000:
                handle.flush()
                print("writing", flush=True)
            if i > 1000:
                time.sleep(0.001)
    print("done", flush=True)
""")


def _start_slow_writer(path: Path) -> subprocess.Popen:
    process = subprocess.Popen([sys.executable, "-c", SLOW_WRITER, str(path)], stdout=subprocess.PIPE, text=True,
                               cwd=str(ROOT))
    assert process.stdout.readline().strip() == "writing"
    return process


def _kill(process: subprocess.Popen) -> None:
    os.kill(process.pid, signal.SIGKILL)
    process.wait(timeout=30)
    assert process.returncode == -signal.SIGKILL


def test_kill_mid_write_leaves_no_output_and_only_the_named_temporary(tmp_path):
    target = tmp_path / "part.ngc"
    process = _start_slow_writer(target)
    _kill(process)
    assert not target.exists()
    left = sorted(p.name for p in tmp_path.iterdir())
    assert left == [p.name for p in stale_temporaries(target)]
    assert len(left) == 1 and left[0].startswith(f".part.ngc.{process.pid}.") and left[0].endswith(".tmp")


def test_kill_during_a_rewrite_keeps_the_old_complete_file(tmp_path):
    target = tmp_path / "part.ngc"
    old = "".join(f"old line {i}\n" for i in range(5000))
    with atomic_open(target) as handle:
        handle.write(old)
    process = _start_slow_writer(target)
    _kill(process)
    assert target.read_text() == old


def test_the_next_write_removes_temporaries_of_killed_writers_only(tmp_path):
    target = tmp_path / "part.ngc"
    _kill(_start_slow_writer(target))
    assert len(stale_temporaries(target)) == 1
    alive = tmp_path / f".part.ngc.{os.getpid()}.abc123.tmp"  # a live writer's (ours): kept
    alive.write_text("busy")
    other = tmp_path / ".other.ngc.1.abc.tmp"  # another output's: kept
    other.write_text("x")
    with atomic_open(target) as handle:
        handle.write("complete\n")
    assert target.read_text() == "complete\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([alive.name, other.name, "part.ngc"])


def test_an_exception_inside_the_block_leaves_the_old_file_and_no_temporary(tmp_path):
    target = tmp_path / "part.ngc"
    target.write_text("old\n")
    with pytest.raises(RuntimeError):
        with atomic_open(target) as handle:
            handle.write("half")
            raise RuntimeError("boom")
    assert target.read_text() == "old\n"
    assert [p.name for p in tmp_path.iterdir()] == ["part.ngc"]


def _complete(path: Path, intervals: int) -> bool:
    """Whether an output file is whole: the program ends, the CSV has every row, the JSON parses."""
    text = path.read_text()
    if path.name.endswith(".ngc"):
        return text.rstrip().splitlines()[-1].strip() in {"M2", "M30", "%"}
    if path.name.endswith(".csv"):
        return len(text.splitlines()) == intervals + 1
    json.loads(text)
    return True


def test_cli_killed_while_writing_leaves_only_complete_outputs(tmp_path):
    """A long cartesian part (20 000 intervals): kill the CLI as soon as a temporary appears."""
    part = tmp_path / "long.ngc"
    part.write_text("G21 G90\nG0 X0 Y0 Z1\nG1 Z-0.1 F60\nG1 X20\nG1 Y20\nG1 X0\nG1 Y0\nG1 X20 Y20\nM2\n")
    outdir = tmp_path / "out"
    process = subprocess.Popen([sys.executable, "-m", "postproc.cli", str(part), "--machine", "cartesian",
                                "-o", str(outdir), "-q"], cwd=str(ROOT),
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and process.poll() is None:
        if outdir.exists() and any(p.name.endswith(".tmp") for p in outdir.iterdir()):
            break
        time.sleep(0.002)
    assert process.poll() is None, "the CLI finished before it was killed"
    _kill(process)
    intervals = postproc.plan(postproc.read(part), postproc.load_machine("cartesian")).intervals
    for path in outdir.iterdir():
        if path.name.endswith(".tmp"):
            assert path.name.startswith(".") and f".{process.pid}." in path.name
        else:
            assert _complete(path, intervals), path.name


def test_inputs_are_never_modified(tmp_path):
    """Read-only inputs, output folder = input folder, a part named like its own output: untouched."""
    part = tmp_path / "plate.ngc"
    part.write_text("G21 G90\nG0 X0 Y0 Z1\nG1 Z-0.1 F60\nG1 X0.5\nG1 Y0.5\nM2\n")
    drawing = tmp_path / "plate.report.json.dxf"
    drawing.write_bytes((ROOT / "tests" / "corpus" / "dxf" / "line_zero_length.dxf").read_bytes())
    machine = tmp_path / "m.yaml"
    machine.write_text((ROOT / "machines" / "cartesian.yaml").read_text())
    inputs = (part, drawing, machine)
    for path in inputs:
        path.chmod(0o444)
    before = {p: (hashlib.sha256(p.read_bytes()).hexdigest(), p.stat().st_mtime_ns) for p in inputs}
    result = subprocess.run([sys.executable, "-m", "postproc.cli", str(part), str(drawing), "--machine", str(machine),
                             "-o", str(tmp_path), "-q"], cwd=str(ROOT), capture_output=True, text=True, timeout=300)
    # plate.ngc's program would be plate.ngc itself: refused (a writing failure, status 1)
    assert result.returncode == 1, result.stderr
    assert "plate.ngc: refusing to overwrite an input file read by this process" in result.stderr
    assert "Traceback" not in result.stderr
    assert (tmp_path / "plate.report.json.ngc").exists()  # the other part is written
    after = {p: (hashlib.sha256(p.read_bytes()).hexdigest(), p.stat().st_mtime_ns) for p in inputs}
    assert after == before
    assert not any(p.name.endswith(".tmp") for p in tmp_path.iterdir())
