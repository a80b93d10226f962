"""The kernels' on-disk cache (``postproc._kernels._jit``): keyed by the source of every
kernel module, so editing one module is picked up by the kernels of the others that call
into it (numba's own check sees only the calling kernel's file), while unchanged sources
load from the cache.

Each run is a fresh Python process on a copy of the package (a package of its own name in
a temporary folder, so the installed package and its cache are not touched).
"""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import postproc._kernels as kernels
from postproc._kernels._jit import STALE_S, source_key

PACKAGE = Path(kernels.__file__).parent

#: ``chord_offset_bound`` (certificates.py) of a fixed interval, with where its cache is and
#: how long this process compiled; ``_norm``, which it calls, lives in _jit.py.
_PROBE = """
import json, logging, sys
logging.basicConfig(level=logging.INFO, format="%(name)s: %(message)s")
import kcopy
from kcopy._jit import CACHE_DIR
from kcopy.certificates import chord_offset_bound
value = chord_offset_bound(3.0, 4.0, 6.0, 8.0, 0.5)
print(json.dumps({"value": value, "cache": str(CACHE_DIR), "compiled_s": kcopy.compile_seconds()}))
"""


def _run(root: Path) -> dict:
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    env["PYTHONPATH"] = str(root)
    done = subprocess.run([sys.executable, "-c", _PROBE], cwd=root, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return {**json.loads(done.stdout.splitlines()[-1]), "stderr": done.stderr}


def _bound(a, p, q, norm_scale=1.0):
    """``chord_offset_bound`` in Python, with |·| scaled as the edited copy scales it."""
    norm = lambda x, y: norm_scale * (x * x + y * y) ** 0.5  # noqa: E731
    a = abs(a)
    size = norm(*p) + norm(*q)
    c = norm(q[0] - p[0], q[1] - p[1])
    return min(0.25 * a * size, a * c / 4.0 + a * a * size * (2.0 / 27.0) + a * a * a * size * (9.0 / 512.0))


@pytest.fixture
def copy(tmp_path):
    shutil.copytree(PACKAGE, tmp_path / "kcopy", ignore=shutil.ignore_patterns("__pycache__"))
    return tmp_path


def test_editing_a_callee_module_is_picked_up(copy):
    first = _run(copy)
    assert first["value"] == pytest.approx(_bound(0.5, (3.0, 4.0), (6.0, 8.0)), rel=1e-15)
    assert first["compiled_s"] > 0.0  # an empty cache: compiled, and said so once
    assert first["stderr"].count("postproc.kernels: compiling the numerical kernels") == 1
    again = _run(copy)
    assert again == {**first, "compiled_s": 0.0, "stderr": ""}  # the same sources: loaded from the cache, silently
    jit = copy / "kcopy" / "_jit.py"
    source = jit.read_text()
    old = "return math.sqrt(x * x + y * y)"
    assert source.count(old) == 1
    jit.write_text(source.replace(old, "return 2.0 * math.sqrt(x * x + y * y)"))  # only _jit.py changes
    stale = Path(first["cache"])
    os.utime(stale, (stale.stat().st_atime, stale.stat().st_mtime - 2 * STALE_S))  # unused for long
    edited = _run(copy)
    assert edited["cache"] != first["cache"]
    assert edited["compiled_s"] > 0.0
    assert edited["value"] == pytest.approx(_bound(0.5, (3.0, 4.0), (6.0, 8.0), norm_scale=2.0), rel=1e-15)
    assert edited["value"] != first["value"]
    # the stale key's folder, unused for longer than STALE_S, is removed
    assert not stale.exists() and Path(edited["cache"]).is_dir()


def test_the_key_covers_every_module(copy):
    before = source_key(copy / "kcopy")
    assert before == source_key(PACKAGE)
    for path in sorted((copy / "kcopy").glob("*.py")):
        text = path.read_text()
        path.write_text(text + "\n")
        assert source_key(copy / "kcopy") != before, path.name
        path.write_text(text)
    assert source_key(copy / "kcopy") == before


def test_the_command_line_shows_the_notice_and_the_compile_time(monkeypatch, capsys):
    import logging

    import postproc._kernels
    from postproc import cli

    cli._show_compile_notices()
    cli._show_compile_notices()  # once per process, however often asked
    logging.getLogger("postproc.kernels").info("compiling the numerical kernels ...")
    monkeypatch.setattr(postproc._kernels, "compile_seconds", lambda: 12.34)
    cli._compile_done(cli._compile_seconds())
    cli._compile_done(0.0)  # nothing compiled in that run: nothing said
    assert capsys.readouterr().err.splitlines() == [
        "postproc: compiling the numerical kernels ...",
        "postproc: compiled in 12.3 s (cached for the next runs)",
    ]
