"""The files this process has read as inputs, so that no writer ever replaces one.

``postproc part.ngc -o .`` would otherwise write its program ``./part.ngc`` over the part
itself (``os.replace`` ignores the target's permissions). Readers call ``remember_input``;
``writers.atomic_open`` refuses to replace a remembered file. Files are identified by
(device, inode), so another spelling of the same path or a hard link is caught too.
"""

from __future__ import annotations

import os
import threading

__all__ = ["is_input", "remember_input"]

_INPUTS: set[tuple[int, int]] = set()
_LOCK = threading.Lock()


def _identity(path) -> tuple[int, int] | None:
    try:
        status = os.stat(path)
    except (OSError, ValueError):
        return None
    return status.st_dev, status.st_ino


def remember_input(path) -> None:
    identity = _identity(path)
    if identity is not None:
        with _LOCK:
            _INPUTS.add(identity)


def is_input(path) -> bool:
    identity = _identity(path)
    return identity is not None and identity in _INPUTS
