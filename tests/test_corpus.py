"""The bad-input corpus (tests/corpus/, issue 7): every case yields exactly one clear message.

Each file in ``tests/corpus/`` has one row in ``expected.json`` (see ``make_corpus.py``): the
exit status, the one postproc error type and its ``file:line: message``, or the one warning of a
usable file. Every row is asserted through the library; a sample of rows (every category) through
the CLI as a black box: stderr is exactly one line, the exit status is the documented one, no
traceback.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import warnings
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

import postproc
from postproc.errors import LimitError, MachineError, PostprocError, ReaderError

ROOT = Path(__file__).resolve().parent.parent
CORPUS = ROOT / "tests" / "corpus"
TABLE: dict = json.loads((CORPUS / "expected.json").read_text(encoding="utf-8"))
ERRORS = {"ReaderError": ReaderError, "MachineError": MachineError, "LimitError": LimitError}
CATEGORIES = ("gcode", "dxf", "machine", "hand")


def _corpus_files() -> set[str]:
    return {
        p.relative_to(CORPUS).as_posix()
        for folder in CATEGORIES
        for p in (CORPUS / folder).iterdir()
        if p.is_file() and p.name != "expected.json"
    }


def test_every_file_has_one_expectation_and_every_expectation_a_file():
    assert _corpus_files() == set(TABLE)


def test_corpus_size_and_categories():
    assert len(TABLE) >= 200
    counts = {c: sum(name.startswith(c + "/") for name in TABLE) for c in CATEGORIES}
    assert counts["gcode"] >= 60 and counts["dxf"] >= 60 and counts["machine"] >= 60 and counts["hand"] >= 10
    total = sum(p.stat().st_size for p in CORPUS.rglob("*") if p.is_file())
    assert total < 2_000_000


def test_generated_files_are_up_to_date(tmp_path):
    """make_corpus.py reproduces the committed generated files byte for byte."""
    import runpy

    namespace = runpy.run_path(str(CORPUS / "make_corpus.py"), run_name="make_corpus")
    namespace["gcode_cases"]()
    namespace["dxf_cases"]()
    namespace["machine_cases"]()
    for name, (data, row) in namespace["CASES"].items():
        assert (CORPUS / name).read_bytes() == data, f"{name} is stale: run tests/corpus/make_corpus.py"
        assert TABLE[name] == row, f"{name}: expected.json is stale: run tests/corpus/make_corpus.py"


def _cartesian():
    return postproc.load_machine("cartesian")


def _run_library(name: str, row: dict):
    """What the library does with the case: (exception or None, warnings, result)."""
    path = str(CORPUS / name)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            if name.endswith(".yaml"):
                result = postproc.load_machine(path)
            else:
                result = postproc.read(path, gcode_interpreter="builtin")  # the corpus is the built-in reader's
                if row["status"] == 1:
                    result = postproc.plan(result, _cartesian())
        except Exception as error:  # noqa: BLE001 - the test inspects every type
            return error, caught, None
    return None, caught, result


def _location(name: str, row: dict) -> str:
    path = str(CORPUS / name)
    return path + (f":{row['line']}" if row.get("line") is not None else "") + ": "


@pytest.mark.parametrize("name", sorted(TABLE))
def test_library(name):
    row = TABLE[name]
    error, caught, result = _run_library(name, row)
    if row["status"] == 0:
        assert error is None, f"{name}: unexpected {type(error).__name__}: {error}"
        messages = [str(w.message) for w in caught]
        if row["warning"] is None:
            assert messages == []
        else:
            assert len(messages) == row.get("warning_count", 1), messages
            assert messages[0].startswith(str(CORPUS / name) + ": ")
            assert re.search(row["warning"], messages[0]), messages[0]
            if "last_warning" in row:
                assert re.search(row["last_warning"], messages[-1]), messages[-1]
        return
    assert error is not None, f"{name}: accepted, expected {row['error']}"
    assert type(error) is ERRORS[row["error"]], f"{name}: {type(error).__name__}: {error}"
    assert isinstance(error, PostprocError)
    message = str(error)
    assert "\n" not in message
    location = _location(name, row)
    assert message.startswith(location), f"{message!r} does not start with {location!r}"
    assert re.search(row["match"], message[len(location):]), message
    if isinstance(error, (ReaderError, MachineError)):
        assert error.line == row["line"]
    assert error.__cause__ is None or isinstance(error.__cause__, PostprocError)


def test_no_case_runs_code_from_the_file():
    """The YAML tags that try to build objects ran nothing (the library test loaded them all)."""
    assert not Path("/tmp/postproc_pwned").exists()
    assert not Path("/tmp/postproc-corpus-pwned").exists()


# -- the CLI as a black box, a sample of every category -------------------------------------------
def _sample() -> list[str]:
    """Two or three cases of every kind; usable cases only tiny ones (the CLI plans and writes
    them, and the report's feed search on three kinematics takes seconds per contour)."""
    chosen = ["gcode/ok_block_delete.ngc", "gcode/empty.ngc", "dxf/duplicated_points.dxf",
              "hand/machine_windows_crlf_bom.yaml"]
    for prefix in ("gcode/bad_", "gcode/limit_", "dxf/truncated_", "dxf/binary_", "dxf/spline_k",
                   "dxf/line_nonfinite_", "dxf/circle_", "dxf/bad_group_code_", "dxf/line_1e300", "dxf/line_long",
                   "machine/bad_", "hand/m", "hand/s"):
        names = sorted(n for n in TABLE if n.startswith(prefix) and TABLE[n]["status"])
        chosen += names[:: max(1, len(names) // 2)][:2]
    return sorted(set(chosen))


SAMPLE = _sample()
SAMPLE_PART = ROOT / "tests" / "corpus" / "gcode" / "ok_block_delete.ngc"


def _cli(name: str, outdir: Path) -> subprocess.CompletedProcess:
    path = str(CORPUS / name)
    args = ["--machine", path, str(SAMPLE_PART)] if name.endswith(".yaml") else [path, "--machine", "cartesian"]
    args += ["--gcode-interpreter", "builtin"]  # the corpus documents the built-in reader's refusals
    env = dict(os.environ, PYTHONWARNINGS="default")
    # not --quiet: it prints errors only, and the corpus documents the warnings too (on stderr;
    # the summary table goes to stdout, no progress display off a terminal)
    return subprocess.run([sys.executable, "-m", "postproc.cli", *args, "-o", str(outdir)],
                          capture_output=True, text=True, timeout=120, env=env, cwd=str(ROOT))


@pytest.fixture(scope="module")
def cli_results(tmp_path_factory):
    base = tmp_path_factory.mktemp("cli")
    with ThreadPoolExecutor(max_workers=3) as pool:
        done = pool.map(lambda n: (n, _cli(n, base / n.replace("/", "_"))), SAMPLE)
        return dict(done)


def test_cli_sample_covers_every_category():
    assert len(SAMPLE) >= 25
    for category in CATEGORIES:
        assert any(n.startswith(category + "/") for n in SAMPLE)
    assert {TABLE[n]["status"] for n in SAMPLE} == {0, 1, 2}


@pytest.mark.parametrize("name", SAMPLE)
def test_cli(name, cli_results, tmp_path_factory):
    row, result = TABLE[name], cli_results[name]
    assert "Traceback" not in result.stderr
    assert result.returncode == row["status"], result.stderr
    if row["status"] == 0:
        if row["warning"] is not None:
            assert re.search(row["warning"], result.stderr)
        else:
            assert result.stderr == ""
        return
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    location = _location(name, row)
    assert lines[0].startswith(location), lines[0]
    assert re.search(row["match"], lines[0][len(location):]), lines[0]
    assert result.stdout == ""


def test_cli_warning_is_one_plain_line(cli_results):
    result = cli_results["dxf/duplicated_points.dxf"] if "dxf/duplicated_points.dxf" in cli_results else None
    assert result is not None
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(str(CORPUS / "dxf/duplicated_points.dxf") + ": ")
