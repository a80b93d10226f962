"""Atomic file output: write to a temporary file in the target folder, then rename.

The temporary file is ``.NAME.PID.RANDOM.tmp`` beside ``NAME`` (hidden, same file system, so
``os.replace`` is atomic). A process killed mid-write (SIGKILL, power loss) cannot remove its
temporary file; the next ``atomic_open`` of the same ``NAME`` removes the ones whose process is
gone. ``NAME`` itself is only ever replaced by a complete, fsynced file, and never when it is
a file this process read as an input (a part or machine file).
"""

from __future__ import annotations

import os
import re
import tempfile
from contextlib import contextmanager
from pathlib import Path

from ..errors import PostprocError
from ..readers._inputs import is_input

__all__ = ["atomic_open", "stale_temporaries"]


def _temp_pattern(name: str) -> re.Pattern:
    return re.compile(rf"^\.{re.escape(name)}\.(\d+)\.[A-Za-z0-9_]+\.tmp$")


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):
        return True  # exists (another user's), or cannot tell: leave its file alone
    return True


def stale_temporaries(path) -> list[Path]:
    """Temporary files of ``path`` left by writers that no longer run."""
    path = Path(path)
    pattern = _temp_pattern(path.name)
    try:
        entries = list(os.scandir(path.parent))
    except OSError:
        return []
    out = []
    for entry in entries:
        match = pattern.match(entry.name)
        if match and not _alive(int(match.group(1))):
            out.append(Path(entry.path))
    return out


def _fsync_folder(folder: Path) -> None:
    """Make the rename itself durable (POSIX); best effort where folders cannot be opened."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_open(path, mode: str = "w", newline: str | None = "\n"):
    """Open ``path`` for writing so that it appears complete or not at all.

    The data goes to a hidden temporary file ``.NAME.PID.RANDOM.tmp`` beside ``path``, is
    flushed and fsynced, and replaces ``path`` by ``os.replace`` only when the block exits
    without an exception; an existing file is replaced only by a complete new one. Temporary
    files of ``path`` left by killed processes are removed first.
    """
    path = Path(path)
    if is_input(path):
        raise PostprocError(f"{path}: refusing to overwrite an input file read by this process; "
                            "write the outputs into another folder")
    path.parent.mkdir(parents=True, exist_ok=True)
    for stale in stale_temporaries(path):
        try:
            stale.unlink()
        except OSError:
            pass
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.{os.getpid()}.", suffix=".tmp", dir=path.parent)
    try:
        kwargs = {} if "b" in mode else {"encoding": "utf-8", "newline": newline}
        with os.fdopen(fd, mode, **kwargs) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; outputs follow the umask
        os.replace(tmp, path)
        _fsync_folder(path.parent)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
