"""Run a program in LinuxCNC's simulated motion controller and sample it every servo period.

``run_program`` writes a configuration folder (the ini from ``config.ini_text`` or the
user's own ini with the harness's display script and sampler added), starts ``linuxcnc``
on it (as an unprivileged user when run as root: HAL refuses root), and returns the
sampled joint position commands, ``motion.program-line`` and ``motion.current-vel``, one row
per servo cycle. The servo cycles are the controller's clock: row i is at i servo periods,
whatever the host's timing (the simulator is not realtime; the sampler runs in the servo
thread, so no row is missing unless its FIFO overflowed, which is checked).
"""

from __future__ import annotations

import json
import os
import pwd
import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from ..errors import PostprocError
from . import config

__all__ = ["LinuxCNCError", "Samples", "linuxcnc_available", "run_program", "DEFAULT_USER"]

#: The unprivileged user LinuxCNC runs as when the caller is root (``POSTPROC_LINUXCNC_USER``).
DEFAULT_USER = "postproc-lcnc"


class LinuxCNCError(PostprocError):
    """LinuxCNC is missing, failed to start, or did not run the program to its end."""


@dataclass(frozen=True)
class Samples:
    """What the controller commanded, one row per servo cycle.

    joints : (m, n) joint position commands in LinuxCNC units (mm, deg), in the order of
        ``letters`` (e.g. "XZC")
    line : (m,) int, ``motion.program-line`` (the program line whose motion is executing)
    velocity : (m,) ``motion.current-vel``, mm/s
    servo_period_s : float
    letters : str
    """

    joints: np.ndarray
    line: np.ndarray
    velocity: np.ndarray
    servo_period_s: float
    letters: str

    def axis(self, letter: str) -> np.ndarray:
        return self.joints[:, self.letters.index(letter)]


def linuxcnc_available() -> bool:
    """True when the ``linuxcnc`` launcher and ``halsampler`` are on the PATH."""
    return all(shutil.which(tool) for tool in ("linuxcnc", "halsampler", "halrun"))


def _run_user() -> str | None:
    """None when not root; else the unprivileged user to run as (it must exist)."""
    if os.geteuid() != 0:
        return None
    user = os.environ.get("POSTPROC_LINUXCNC_USER", DEFAULT_USER)
    try:
        pwd.getpwnam(user)
    except KeyError:
        raise LinuxCNCError(
            f"LinuxCNC refuses to run as root and user {user!r} does not exist: create it "
            f"(useradd -m {user}) or set POSTPROC_LINUXCNC_USER"
        ) from None
    return user


_SECTION = re.compile(r"^\s*\[([^\]]+)\]\s*$")


def _adapt_user_ini(text: str, source_dir: Path, copies: dict | None = None) -> tuple[str, str]:
    """The user's ini with the harness's display and sampler: [DISPLAY] DISPLAY replaced,
    a HALFILE appended to [HAL], relative file names made absolute (the copy lives in the
    run folder), the parameter file and tool table copied into the run folder (``copies``:
    run-folder name → source). Returns (ini text, axis letters in joint order)."""
    copies = {} if copies is None else copies
    out, section, letters, kins_coords, joints = [], None, None, None, None
    path_keys = {"HALFILE", "POSTGUI_HALFILE", "SUBROUTINE_PATH"}
    for raw in text.splitlines():
        match = _SECTION.match(raw)
        if match:
            if section == "HAL":
                out.append("HALFILE = postproc-sampler.hal")
            section = match.group(1).strip()
            out.append(raw)
            continue
        key, eq, value = raw.partition("=")
        key, value = key.strip(), value.strip()
        if section == "DISPLAY" and key == "DISPLAY":
            raw = "DISPLAY = ./postproc-ui.py"
        elif eq and key in {"PARAMETER_FILE", "TOOL_TABLE"}:
            # a copy in the run folder: the run must not rewrite the user's files
            raw = f"{key} = postproc.var" if key == "PARAMETER_FILE" else f"{key} = postproc.tbl"
            candidate = source_dir / value if not os.path.isabs(value) else Path(value)
            if candidate.exists():
                copies[raw.split(" = ")[1]] = candidate
        elif eq and key in path_keys and value and not os.path.isabs(value):
            candidate = source_dir / value
            if candidate.exists():
                raw = f"{key} = {candidate}"
        elif section == "TRAJ" and key == "COORDINATES":
            letters = "".join(value.split())
        elif section == "KINS" and key == "KINEMATICS":
            found = re.search(r"coordinates=(\w+)", value)
            kins_coords = found.group(1).upper() if found else None
        elif section == "KINS" and key == "JOINTS":
            joints = int(value)
        out.append(raw)
    if section == "HAL":
        out.append("HALFILE = postproc-sampler.hal")
    letters = kins_coords or letters
    if not letters or (joints is not None and len(letters) != joints):
        raise LinuxCNCError(
            f"the ini must name one axis letter per joint ([KINS] KINEMATICS coordinates= or [TRAJ] "
            f"COORDINATES, trivkins order); got {letters!r} for {joints} joints"
        )
    return "\n".join(out) + "\n", letters.upper()


def prepare(program: str, machine=None, ini: Path | None = None, folder: Path | None = None,
            servo_cycles: int | None = None) -> tuple[Path, str]:
    """Write the run folder: postproc.ini, the HAL files, the display script, program.ngc.
    Returns (folder, axis letters)."""
    folder = Path(folder or tempfile.mkdtemp(prefix="postproc-linuxcnc-"))
    folder.mkdir(parents=True, exist_ok=True)
    if ini is not None:
        ini = Path(ini)
        copies: dict = {}
        text, letters = _adapt_user_ini(ini.read_text(), ini.resolve().parent, copies)
        (folder / "postproc.var").write_text("")
        (folder / "postproc.tbl").write_text("T1 P1 D0.1 ;postproc\n")
        for name, source in copies.items():
            shutil.copyfile(source, folder / name)
    else:
        letters = config.coordinates(machine)
        text = config.ini_text(machine, servo_cycles=servo_cycles)
        (folder / "postproc-core.hal").write_text(config.core_hal(letters))
        (folder / "postproc.var").write_text("")
        (folder / "postproc.tbl").write_text("T1 P1 D0.1 ;postproc\n")
    (folder / "postproc.ini").write_text(text)
    (folder / "postproc-sampler.hal").write_text(config.sampler_hal(letters, scaled=ini is None))
    script = resources.files("postproc.linuxcnc").joinpath("postproc-ui.py").read_text()
    (folder / "postproc-ui.py").write_text(script)
    (folder / "postproc-ui.py").chmod(0o755)
    (folder / "program.ngc").write_text(program)
    return folder, letters


def _read_samples(path: Path, letters: str, servo_period_s: float, scale: float = config.SAMPLE_SCALE) -> Samples:
    rows = np.loadtxt(path, ndmin=2) if path.stat().st_size else np.empty((0, len(letters) + 3))
    if len(rows) == 0:
        raise LinuxCNCError(f"{path}: the sampler recorded nothing")
    tags = rows[:, 0].astype(np.int64)
    gaps = np.flatnonzero(np.diff(tags) != 1)
    if gaps.size:
        raise LinuxCNCError(f"{path}: the sampler lost servo cycles after sample {tags[gaps[0]]} (FIFO overrun)")
    n = len(letters)
    return Samples(rows[:, 1 : 1 + n] / scale, rows[:, 1 + n].astype(np.int64), rows[:, 2 + n].copy(),
                   servo_period_s, letters)


#: One LinuxCNC at a time on a host (its HAL and NML shared memory are global): runs take
#: this lock file.
LOCK_FILE = Path(tempfile.gettempdir()) / "postproc-linuxcnc.lock"


def run_program(program: str, machine=None, ini: Path | None = None, folder: Path | None = None,
                timeout_s: float = 600.0, keep: bool = False, servo_cycles: int | None = None) -> Samples:
    """Run ``program`` (the text of an .ngc) on the simulated ``machine`` (or the user's
    ``ini``) and return the servo-cycle samples. Raises LinuxCNCError."""
    import fcntl

    with open(LOCK_FILE, "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            return _run_program(program, machine, ini, folder, timeout_s, keep, servo_cycles)
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def _run_program(program, machine, ini, folder, timeout_s, keep, servo_cycles) -> Samples:
    if not linuxcnc_available():
        raise LinuxCNCError("LinuxCNC is not installed (linuxcnc, halsampler; Debian: linuxcnc-uspace)")
    user = _run_user()
    folder, letters = prepare(program, machine, ini, folder, servo_cycles)
    if ini is None:
        servo = config.servo_period_s(machine, servo_cycles)
    else:
        found = re.search(r"^\s*SERVO_PERIOD\s*=\s*(\d+)", Path(ini).read_text(), re.M)
        servo = int(found.group(1)) * 1e-9 if found else 0.001
    home = folder / "home"
    home.mkdir(exist_ok=True)
    if user is not None:
        entry = pwd.getpwnam(user)
        for path in [folder, *folder.rglob("*")]:
            os.chown(path, entry.pw_uid, entry.pw_gid)
    env = {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "HOME": str(home), "LANG": "C.UTF-8",
           "POSTPROC_RUN_TIMEOUT_S": str(timeout_s)}
    command = ["linuxcnc", str(folder / "postproc.ini")]
    if user is not None:
        command = ["runuser", "-u", user, "--", "env", *(f"{k}={v}" for k, v in env.items()), *command]
    try:
        done = subprocess.run(command, cwd=folder, env=env, capture_output=True, text=True, timeout=timeout_s + 60)
        (folder / "linuxcnc.log").write_text(done.stdout + done.stderr)
        result_file = folder / "result.json"
        if not result_file.exists():
            tail = " | ".join((done.stdout + done.stderr).strip().splitlines()[-5:])
            raise LinuxCNCError(f"{folder}: LinuxCNC did not run the program (exit {done.returncode}): {tail}")
        result = json.loads(result_file.read_text())
        if not result.get("ok"):
            raise LinuxCNCError(f"{folder}: LinuxCNC stopped at {result.get('stage')}: {'; '.join(result.get('errors', []))}")
        samples = _read_samples(folder / "samples.txt", letters, servo, config.SAMPLE_SCALE if ini is None else 1.0)
    except subprocess.TimeoutExpired:
        raise LinuxCNCError(f"{folder}: LinuxCNC did not finish within {timeout_s + 60:g} s") from None
    finally:
        if not keep:
            shutil.rmtree(folder, ignore_errors=True)
    return samples
