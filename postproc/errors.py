"""Error hierarchy of postproc.

Every error the library raises on bad input derives from :class:`PostprocError`,
so a caller (the CLI, a CAM host) can catch one type.  Messages follow
``file:line: what is wrong (got ..., expected ...)``.
"""

from __future__ import annotations

__all__ = [
    "PostprocError",
    "ReaderError",
    "MachineError",
    "GeometryError",
    "LimitError",
]


class PostprocError(Exception):
    """Root of all postproc errors."""


class GeometryError(PostprocError, ValueError):
    """Degenerate or inconsistent geometry (zero radius, bad knots, ...)."""


class _LocatedError(PostprocError):
    """An error that can name the file and line it comes from."""

    def __init__(self, message: str, path: str | None = None, line: int | None = None):
        self.message = message
        self.path = None if path is None else str(path)
        self.line = line
        super().__init__(self._format())

    def _format(self) -> str:
        where = ""
        if self.path is not None:
            where = self.path + (f":{self.line}" if self.line is not None else "") + ": "
        return where + self.message


class ReaderError(_LocatedError, ValueError):
    """A part file cannot be read: ``part.ngc:17: G2 arc radius differs ...``."""


class MachineError(_LocatedError, ValueError):
    """A machine definition is missing, malformed or inconsistent."""


class LimitError(PostprocError):
    """A planned motion violates an axis limit and the caller asked for strictness."""
