"""Quiet means quiet: ``--quiet`` prints errors only; warnings are printed otherwise, and
kept either way in batch.json (``postproc --json``) and the JSON report."""

import json

import ezdxf
import pytest
from typer.testing import CliRunner

from postproc.batch import condense, run_batch
from postproc.cli import app

BROKEN = "G21 G90\nG1 X1 Y1 F600\nG2 X0 Y0 R0.1\nM2\n"


def invoke(*args):
    return CliRunner().invoke(app, [str(a) for a in args], env={"COLUMNS": "80"})


@pytest.fixture
def warned(tmp_path):
    """A square with two TEXT entities and a zero-length LINE: read, with two warnings."""
    doc = ezdxf.new("R2010", units=4)
    msp = doc.modelspace()
    msp.add_lwpolyline([(0, 0), (1, 0), (1, 1), (0, 1)], close=True)
    texts = [msp.add_text("HELLO").dxf.handle, msp.add_text("WORLD").dxf.handle]
    line = msp.add_line((3, 3), (3, 3)).dxf.handle
    path = tmp_path / "warned.dxf"
    doc.saveas(path)
    return path, [f"{path}: skipped TEXT entity (handle {texts[0]}) (and 1 more like it)",
                  f"{path}: dropped zero-length LINE entity (handle {line})"]


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_warnings_are_printed_unless_quiet_and_kept_either_way(tmp_path, warned, jobs):
    path, expected = warned
    broken = tmp_path / "broken.ngc"
    broken.write_text(BROKEN)
    loud = invoke(path, broken, "-m", "cartesian", "-o", tmp_path / "loud", "--no-feedrates", "--jobs", jobs)
    assert loud.exit_code == 1
    lines = loud.stderr.splitlines()
    # each file's lines when it finishes (in a pool, in either order)
    errors = [line for line in lines if line.startswith(f"{broken}:3: ")]
    assert [line for line in lines if line.startswith(str(path))] == expected and len(errors) == 1 and len(lines) == 3
    quiet = invoke(path, broken, "-m", "cartesian", "-o", tmp_path / "quiet", "--no-feedrates", "--jobs", jobs, "-q")
    assert quiet.exit_code == 1 and quiet.stdout == ""
    assert quiet.stderr.splitlines() == errors  # the error, nothing else
    record = json.loads((tmp_path / "quiet" / "batch.json").read_text())
    assert record["files"][0]["warnings"] == expected and record["files"][1]["warnings"] == []
    report = json.loads((tmp_path / "quiet" / "warned.report.json").read_text())
    assert report["warnings"] == expected
    # --json: the same record on stdout, warnings still only on stderr (none with -q)
    both = invoke(path, "-m", "cartesian", "-o", tmp_path / "json", "--no-feedrates", "--jobs", jobs, "-q", "--json")
    assert both.exit_code == 0 and both.stderr == ""
    assert json.loads(both.stdout)["files"][0]["warnings"] == expected


def test_the_library_records_warnings_and_prints_nothing(tmp_path, warned, capfd):
    import postproc

    path, expected = warned
    result = run_batch([path], postproc.load_machine("cartesian"), tmp_path / "out", jobs=1, feedrates=False)
    assert result.files[0].warnings == expected
    captured = capfd.readouterr()
    assert captured.out == "" and captured.err == ""


def test_repeated_lines_are_condensed_with_a_count():
    assert condense(["a: x", "b:  y", "a: x", "a: x"]) == ["a: x (×3)", "b: y"]
