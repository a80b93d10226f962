"""Kernels compiled ahead in a second process (``postproc._ahead``, ``_jit.compile_ahead``).

The second process is only of use if it compiles each kernel for the argument types a run
passes (numba compiles, and caches, one machine code per argument types), and if the run
then loads that kernel from the cache instead of compiling it again.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from numba import typeof

from postproc import _ahead
from postproc.batch import run_batch
from postproc.machine import load_machine

ROOT = Path(__file__).resolve().parents[2]


def _recorded(monkeypatch):
    """Replace every kernel compiled ahead by one that records its argument types."""
    import importlib

    seen: dict[str, set] = {}
    for name in set().union(*_ahead.AHEAD.values()):
        module_name, function = name.split(".")
        module = importlib.import_module(f"postproc._kernels.{module_name}")
        kernel = getattr(module, function)

        def recording(*args, _kernel=kernel, _name=name):
            seen.setdefault(_name, set()).add(tuple(typeof(a) for a in args))
            return _kernel(*args)

        monkeypatch.setattr(module, function, recording)
    return seen


@pytest.mark.parametrize("kinematics", sorted(_ahead.AHEAD))
def test_the_kernels_compiled_ahead_get_the_types_a_run_passes(kinematics, monkeypatch, tmp_path):
    seen = _recorded(monkeypatch)
    for name in _ahead.names_for(kinematics):
        _ahead.WARMUPS[name]()
    ahead = {name: seen.pop(name) for name in _ahead.names_for(kinematics)}
    assert all(ahead.values())
    # the quick start's part, and a part of lines and arcs only (the feeds' compiled search)
    parts = [ROOT / "samples" / "watch_plate.dxf", ROOT / "samples" / "watch_plate.ngc"]
    run_batch(parts, load_machine(kinematics), tmp_path, feed_mm_s="auto", jobs=1)
    for name in _ahead.names_for(kinematics):  # every kernel compiled ahead is one a run needs
        assert seen.get(name), name
        assert seen[name] <= ahead[name], name  # ... with the argument types compiled ahead


_PROBE = """
import json, sys
sys.path.insert(0, sys.argv.pop(1))  # this postproc, not the decoy in the working folder
import numpy as np
from numba.core import event
compiled = []
class Compiles(event.Listener):
    def on_start(self, ev):
        compiled.append(ev.data["dispatcher"].py_func.__qualname__)
    def on_end(self, ev):
        pass
event.register("numba:compile", Compiles())
from postproc import _ahead
from postproc._kernels import _jit
started = _jit.compile_ahead(sys.argv[1:])
evaluator = _ahead._evaluator(exact_chords=True)
errors = evaluator.errors(np.zeros(len(evaluator)))
print(json.dumps({"started": list(started), "compiled": compiled, "errors": errors.tolist(),
                  "compiled_s": _jit.compile_seconds()}))
"""


def _probe(cache: Path, names=("chords.line_arc_errors",)) -> dict:
    """The probe run from a folder holding a package named postproc that cannot be imported
    (as a source checkout shadows the installed package there): the second process must
    import the run's own package, whose cache directory it fills."""
    import postproc

    decoy = cache / "decoy"
    (decoy / "postproc").mkdir(parents=True, exist_ok=True)
    (decoy / "postproc" / "__init__.py").write_text("raise ImportError('a decoy')\n")
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    env["NUMBA_CACHE_DIR"] = str(cache / "numba")
    env.pop("PYTHONPATH", None)
    command = [sys.executable, "-c", _PROBE, str(Path(postproc.__file__).parents[1]), *names]
    done = subprocess.run(command, env=env, cwd=decoy, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.splitlines()[-1])


def test_a_run_loads_what_the_second_process_compiled(tmp_path):
    first = _probe(tmp_path)
    assert first["started"] == ["chords.line_arc_errors"]
    assert "line_arc_errors" not in first["compiled"]  # waited for, then loaded from the cache
    assert first["compiled_s"] > 0.0  # the wait counts as compiling
    evaluator = _ahead._evaluator(exact_chords=True)
    assert first["errors"] == evaluator.errors(np.zeros(len(evaluator))).tolist()
    again = _probe(tmp_path)  # cached: no second process
    assert again["started"] == [] and again["compiled"] == [] and again["errors"] == first["errors"]
    # the first of the list cached: a filled cache, whatever later kernels it lacks
    later = _probe(tmp_path, ("chords.line_arc_errors", "feeds.cartesian_search_step"))
    assert later["started"] == []
