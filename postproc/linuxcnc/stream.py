"""Play a HAL stream (postproc.writers.hal) through ``halstreamer`` on a HAL servo thread and
sample what the streamer output, cycle by cycle.

``halrun`` runs a servo thread at the stream's servo period (the ``threads`` component), the
stream's HAL file (the ``streamer``), and a ``sampler`` on the same thread after it (each
joint scaled by ``config.SAMPLE_SCALE`` so ``halsampler`` prints 1e-9 mm); ``halstreamer``
feeds the stream file, ``halsampler`` records. Rows before the stream's first (row number 0:
the streamer's pins before any data) are dropped, and the copies of the last row the
streamer holds after the end; a row number repeated before that is an underrun (an error).
"""

from __future__ import annotations

import os
import pwd
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from . import config
from .run import LOCK_FILE, LinuxCNCError, _run_user

__all__ = ["play_stream"]

_PLAY = """#!/bin/sh
cd "$(dirname "$0")"
halsampler -c 0 > samples.txt &
sampler=$!
halstreamer -c 0 stream.txt &
streamer=$!
# the streamer starts disabled: fill its FIFO first, so a slow host cannot run it dry
while kill -0 $streamer 2>/dev/null && [ "$(halcmd -s getp streamer.0.curr-depth)" -lt 8000 ]; do sleep 0.01; done
halcmd setp streamer.0.enable TRUE
wait $streamer
while [ "$(halcmd -s getp streamer.0.curr-depth)" != "0" ]; do sleep 0.02; done
sleep 0.1
kill -TERM $sampler
wait $sampler
"""


def play_stream(plan, folder: Path | None = None, keep: bool = False, timeout_s: float = 600.0) -> np.ndarray:
    """Stream ``plan`` through halstreamer and return the sampled rows (m, J+1) in stream order
    (mm, deg; the last column is the row number, from 1). Raises LinuxCNCError."""
    import fcntl

    from ..writers.hal import letters, servo_cycles, stream_hal, stream_text_chunks

    if not all(shutil.which(t) for t in ("halrun", "halstreamer", "halsampler")):
        raise LinuxCNCError("LinuxCNC's HAL tools (halrun, halstreamer, halsampler) are not installed")
    user = _run_user()
    folder = Path(folder or tempfile.mkdtemp(prefix="postproc-stream-"))
    folder.mkdir(parents=True, exist_ok=True)
    axes = letters(plan)
    n = len(axes)
    servo_ns = round(plan.period_s / servo_cycles(plan) * 1e9)
    with open(folder / "stream.txt", "w") as out:
        for chunk in stream_text_chunks(plan):
            out.write(chunk)
    (folder / "stream.hal").write_text(stream_hal(plan, "stream.txt"))
    setup = [f"loadrt threads name1=servo-thread period1={servo_ns}", "source stream.hal",
             f"loadrt scale names={','.join(f'postproc-scale{j}' for j in range(n))}",
             f"loadrt sampler depth=100000 cfg={'f' * n}s"]
    for j, a in enumerate(axes):
        setup += [f"addf postproc-scale{j} servo-thread", f"setp postproc-scale{j}.gain {config.SAMPLE_SCALE:g}",
                  f"net postproc-stream-{a} postproc-scale{j}.in",
                  f"net postproc-sampled-{a} postproc-scale{j}.out sampler.0.pin.{j}"]
    setup += ["addf sampler.0 servo-thread", f"net postproc-stream-row sampler.0.pin.{n}", "start",
              "loadusr -w ./play.sh"]
    (folder / "setup.hal").write_text("\n".join(setup) + "\n")
    (folder / "play.sh").write_text(_PLAY)
    (folder / "play.sh").chmod(0o755)
    env = {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "HOME": str(folder), "LANG": "C.UTF-8"}
    command = ["halrun", "-f", "setup.hal"]
    if user is not None:
        entry = pwd.getpwnam(user)
        for path in [folder, *folder.rglob("*")]:
            os.chown(path, entry.pw_uid, entry.pw_gid)
        command = ["runuser", "-u", user, "--", "env", *(f"{k}={v}" for k, v in env.items()), *command]
    try:
        with open(LOCK_FILE, "a") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            try:
                done = subprocess.run(command, cwd=folder, env=env, capture_output=True, text=True, timeout=timeout_s)
            finally:
                fcntl.flock(lock, fcntl.LOCK_UN)
        (folder / "halrun.log").write_text(done.stdout + done.stderr)
        samples = folder / "samples.txt"
        if not samples.exists() or samples.stat().st_size == 0:
            tail = " | ".join((done.stdout + done.stderr).strip().splitlines()[-5:])
            raise LinuxCNCError(f"{folder}: the stream was not sampled (halrun exit {done.returncode}): {tail}")
        rows = np.loadtxt(samples, ndmin=2)
        rows = rows[rows[:, n] >= 1]  # before the first row: the streamer's pins before any data
        if len(rows):  # after the last row the streamer holds it: one copy stays
            last = np.flatnonzero(rows[:, n] != rows[-1, n])
            rows = rows[: (last[-1] + 2 if last.size else 1)]
        repeated = np.flatnonzero(np.diff(rows[:, n]) == 0)
        if repeated.size:
            raise LinuxCNCError(f"{folder}: the streamer ran dry at row {int(rows[repeated[0], n])} (halstreamer too slow)")
        rows[:, :n] /= config.SAMPLE_SCALE
        return rows
    except subprocess.TimeoutExpired:
        raise LinuxCNCError(f"{folder}: the stream did not finish within {timeout_s:g} s") from None
    finally:
        if not keep:
            shutil.rmtree(folder, ignore_errors=True)
