"""How the kernels are compiled: numba, cached on disk in a directory keyed by the source of
every kernel module, and a notice (``logging``) when they compile.

numba's on-disk cache checks only the source of the file that defines a function, not of
the files whose functions it calls: after an edit of one kernel module, a kernel of another
module that calls into it would load its stale compiled code. The cache directory
(``CACHE_DIR``) is therefore named by a hash of every module of this package, so any edit
selects a fresh directory; it is set for this package's kernels only (while they are
decorated: numba picks a function's cache directory then), so other numba code in the same
process keeps its own.
"""

from __future__ import annotations

import atexit
import hashlib
import logging
import math
import os
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import numba
from numba import njit
from numba.core import config, event

PACKAGE = Path(__file__).resolve().parent
#: The notices go to this logger (INFO); the command line shows them on stderr.
log = logging.getLogger("postproc.kernels")
_PREFIX = "kernels-"
#: A cache folder of other sources unused this long (s) is removed.
STALE_S = 3600.0


def source_key(package: Path = PACKAGE) -> str:
    """Hash of every module of the package (names and bytes) and of numba's version."""
    digest = hashlib.sha256(numba.__version__.encode())
    for path in sorted(package.glob("*.py")):
        digest.update(b"\0" + path.name.encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()[:16]


def _writable(folder: Path) -> bool:
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return False
    return os.access(folder, os.W_OK | os.X_OK)


def _cache_dir() -> Path:
    """NUMBA_CACHE_DIR/postproc-kernels-KEY where the user set numba's cache directory;
    else the package's __pycache__/kernels-KEY, or, if that is read-only,
    $XDG_CACHE_HOME (~/.cache)/postproc/kernels-KEY. Other keys' folders in __pycache__
    are stale and removed once unused for STALE_S (not at once: a process still running
    the sources they were compiled from may be writing there)."""
    key = source_key()
    if config.CACHE_DIR:
        return Path(config.CACHE_DIR) / f"postproc-{_PREFIX}{key}"
    own = PACKAGE / "__pycache__"
    if _writable(own):
        now = time.time()
        for old in own.glob(f"{_PREFIX}*"):
            try:
                unused = now - old.stat().st_mtime
            except OSError:
                continue
            if old.name != _PREFIX + key and unused > STALE_S:
                shutil.rmtree(old, ignore_errors=True)
        return own / (_PREFIX + key)
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "postproc" / (_PREFIX + key)


CACHE_DIR = _cache_dir()


def _compiled(**options):
    """numba's njit(cache=True, **options), cached in CACHE_DIR."""
    jit = njit(cache=True, **options)

    def decorate(func):
        saved = config.CACHE_DIR
        config.CACHE_DIR = str(CACHE_DIR)
        try:
            dispatcher = jit(func)
        finally:
            config.CACHE_DIR = saved
        _await_ahead(dispatcher)
        return dispatcher

    return decorate


#: Entry points, called from Python; they allocate their work arrays (numba's runtime).
kernel = _compiled()
#: The kernels that allocate nothing are compiled without numba's runtime (NRT): with it,
#: every call that passes arrays pays atomic reference counts on them: ~90 of the ~150 ns
#: of a call of ``_interval_deviations`` on one sample time. numba refuses to
#: compile an allocation, or a kernel that calls one, without it.
bare = _compiled(_nrt=False)
#: Small helpers inlined into their callers by numba (its IR inlining costs compile time,
#: so only where a call would cost a noticeable share of the caller's time).
inline = _compiled(_nrt=False, inline="always")


class _CompileClock(event.Listener):
    """Times the compilations of this package's kernels (the outermost ones: a kernel's
    callees compile inside it) and logs one notice when the first starts."""

    def __init__(self):
        self.seconds = 0.0
        self.noticed = False
        self._depth = 0
        self._start = 0.0
        self._lock = threading.Lock()

    @staticmethod
    def _ours(ev) -> bool:
        dispatcher = (ev.data or {}).get("dispatcher")
        module = getattr(getattr(dispatcher, "py_func", None), "__module__", "") or ""
        return module == __package__ or module.startswith(__package__ + ".")

    def on_start(self, ev):
        if not self._ours(ev):
            return
        with self._lock:
            if self._depth == 0:
                self._start = time.perf_counter()
                if not self.noticed:
                    self.noticed = True
                    log.info(
                        "compiling the numerical kernels%s (after installing or changing them; cached in %s) ...",
                        " in two processes" if _ahead is not None else "", CACHE_DIR,
                    )
            self._depth += 1

    def on_end(self, ev):
        if not self._ours(ev):
            return
        with self._lock:
            self._depth -= 1
            if self._depth == 0:
                self.seconds += time.perf_counter() - self._start


_clock = _CompileClock()
event.register("numba:compile", _clock)


def compile_seconds() -> float:
    """Seconds this process has spent compiling the kernels (0 when all came from the cache),
    waiting for the ones compiled ahead included."""
    return _clock.seconds


def kernel_name(dispatcher) -> str:
    """``module.function`` of a kernel (its module in this package)."""
    func = dispatcher.py_func
    return f"{func.__module__.rsplit('.', 1)[-1]}.{func.__qualname__}"


def cached(name: str) -> bool:
    """Whether kernel ``name`` (``module.function``) has an entry in CACHE_DIR (numba's index
    file of a function is named after its module file and qualified name)."""
    return CACHE_DIR.is_dir() and any(CACHE_DIR.rglob(f"{name}-*.nbi"))


class _Ahead:
    """The process compiling kernels ahead (``postproc._ahead``): the names it has not yet
    reported done, read from its output by a thread."""

    def __init__(self, process: subprocess.Popen, names):
        self.process = process
        self.pending = set(names)
        self.changed = threading.Condition()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        for line in self.process.stdout:
            with self.changed:
                self.pending.discard(line.strip())
                self.changed.notify_all()
        self.process.wait()
        with self.changed:  # ended (or failed): nothing more to wait for
            self.pending.clear()
            self.changed.notify_all()

    def wait(self, name: str) -> bool:
        """Wait until kernel ``name`` is done, if it is pending; whether it was."""
        with self.changed:
            if name not in self.pending:
                return False
            while name in self.pending:
                self.changed.wait()
            return True

    def stop(self):
        if self.process.poll() is None:
            self.process.terminate()
            self.process.wait()


_ahead: _Ahead | None = None


def compile_ahead(names) -> tuple[str, ...]:
    """Start a second process compiling the kernels ``names`` (``module.function``) that are
    not yet cached, if the first is not (and none runs already); returns the names it compiles. Kernels of that
    list this process then needs wait for it and load from the cache (``_await_ahead``). The
    process is stopped when this one exits."""
    global _ahead
    names = tuple(names)
    # an empty cache only: the first kernel of the list missing (the later ones may be
    # missing in a filled cache too, as the process stops with the run and a run needs
    # some of them only on some parts)
    if _ahead is not None or not names or cached(names[0]):
        return ()
    names = tuple(name for name in names if not cached(name))
    # the same package as this process's (not one the child's working folder would shadow:
    # its cache directory is named after its own sources)
    root = str(PACKAGE.parents[1])
    start = f"import sys; sys.path.insert(0, {root!r}); from postproc._ahead import main; sys.exit(main(sys.argv[1:]))"
    process = subprocess.Popen(
        [sys.executable, "-c", start, *names],
        stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
    )
    _ahead = _Ahead(process, names)
    atexit.register(_ahead.stop)
    return names


def _await_ahead(dispatcher):
    """Let ``dispatcher`` wait, before it compiles, for the process compiling it ahead (if it
    is one of its kernels and still pending); it then finds the kernel in the cache. The
    time waited outside any compilation counts as compiling (``compile_seconds``)."""
    compile = dispatcher.compile
    name = kernel_name(dispatcher)

    def awaiting(sig):
        if _ahead is not None and name in _ahead.pending:
            start = time.perf_counter()
            if _ahead.wait(name) and _clock._depth == 0:
                _clock.seconds += time.perf_counter() - start
        return compile(sig)

    dispatcher.compile = awaiting


@bare
def _norm(x, y):
    """|(x, y)| (coordinates are mm of a part: no overflow, so no need for hypot's care)."""
    return math.sqrt(x * x + y * y)
