"""The post module and ``postproc freecad install`` without FreeCAD: objects that quack like
FreeCAD's (``Label``, ``Path.Commands`` of ``Name`` + ``Parameters``, ``Active``, ``Group``)."""

from __future__ import annotations

import importlib.util
import json
import math
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

import postproc
from postproc.cli import main as cli_main
from postproc.freecad import post
from postproc.freecad.cli import POST_FILE, python_path


def obj(label, commands, **extra):
    path = SimpleNamespace(Commands=[SimpleNamespace(Name=n, Parameters=dict(p)) for n, p in commands])
    return SimpleNamespace(Label=label, Path=path, **extra)


SQUARE = [("G0", {"X": 0.0, "Y": 0.0, "Z": 1.0}), ("G1", {"Z": -0.1, "F": 1.0}), ("G1", {"X": 1.0, "F": 2.0}),
          ("G1", {"Y": 1.0}), ("G1", {"X": 0.0}), ("G1", {"Y": 0.0}), ("G0", {"Z": 1.0})]
CIRCLE = [("G0", {"X": 3.0, "Y": 0.5, "Z": 1.0}), ("G1", {"Z": -0.2, "F": 1.0}),
          ("G2", {"X": 3.0, "Y": 0.5, "I": -0.5, "J": 0.0, "K": 0.0, "F": 2.0}), ("G0", {"Z": 1.0})]


def test_export_writes_program_reports_and_toolpath(tmp_path):
    objects = [obj("TC", [("(TC: 1 mm end mill)", {}), ("M6", {"T": 1.0})]), obj("Square", SQUARE),
               obj("Off", CIRCLE, Active=False), SimpleNamespace(Label="Group", Group=[obj("Circle", CIRCLE)])]
    text = post.export(objects, str(tmp_path / "job.ngc"), "--machine cartesian --report json,html --tolerance 0.001")
    assert (tmp_path / "job.ngc").read_text() == text
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "job.blocks.csv", "job.ngc", "job.part.ngc", "job.report.html", "job.report.json"]
    report = json.loads((tmp_path / "job.report.json").read_text())
    # the inactive operation is left out; the group's circle is in; each at its own depth
    assert [(c["z_mm"], round(c["length_mm"], 12)) for c in report["contours"]] == [(-0.1, 4.0), (-0.2, round(math.pi, 12))]
    assert report["tolerance_mm"] == 0.001
    # the job's feed: 2 mm/s (the lowest cutting feed), 4 mm at 2 mm/s and T = 5 ms is 400 intervals
    assert report["feed_mm_s"] == 2.0 and report["contours"][0]["intervals"] == 400
    lines = text.splitlines()
    first = lines.index("(contour 0: 400 intervals, length 4.000000 mm)")
    assert lines[first - 2 : first] == ["(FreeCAD: TC: 1 mm end mill)", "(FreeCAD: M6 T1)"]
    assert "(FreeCAD job posted by postproc_post: 2 contours from TC, Square, Circle)" in lines
    # the same plan as the library's on the toolpath file written beside the program
    plan = postproc.plan(postproc.read(tmp_path / "job.part.ngc"), "cartesian", feed_mm_s=2.0, tolerance_mm=0.001)
    assert plan.intervals == report["intervals"]
    assert float(plan.chord_error_mm.max()) == report["chord_error_mm"]["max"]


def test_export_to_dash_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    text = post.export([obj("Square", SQUARE)], "-", "--machine polar --feed 5")
    assert list(tmp_path.iterdir()) == []
    assert "(feed 5 mm/s, sampling period 5 ms, 160 intervals" in text


@pytest.mark.parametrize(
    "objects, args, message",
    [
        ([obj("Square", SQUARE)], "--machine lathe", "postproc post: unknown machine"),
        ([obj("Square", SQUARE)], "--feed fast", "postproc post: argument --feed: must be a number of mm/s or 'auto'"),
        ([obj("Square", SQUARE)], "--report pdf", "postproc post: argument --report: must be a comma-separated list"),
        ([obj("Square", SQUARE)], "--bogus", "postproc post: unrecognized arguments: --bogus"),
        ([obj("Square", SQUARE)], "--machine 'redundant", "postproc post: cannot split the arguments"),
        ([obj("Rapids", [("G0", {"X": 1.0})])], "", "postproc post: no feed moves in the XY plane to plan (objects: Rapids)"),
        ([obj("Bad", [("G0", {"X": 0.0, "Y": 0.0}), ("G2", {"X": 1.0, "Y": 0.0, "I": 0.2, "J": 0.0})])], "",
         "postproc post: freecad/Bad:2: G2 arc radius differs at end"),
        ([SimpleNamespace(Label="Stock")], "", "postproc post: the object 'Stock' is not a Path object"),
    ],
)
def test_errors_are_one_line(objects, args, message):
    with pytest.raises(post.PostError) as error:
        post.export(objects, "-", args)
    assert str(error.value).startswith(message) and "\n" not in str(error.value)


def test_strict_refuses_axis_limit_violations(tmp_path):
    with pytest.raises(post.PostError, match=r"axis-limit violations \(--strict\), first: contour 0"):
        post.export([obj("Square", SQUARE)], str(tmp_path / "job.ngc"), "--machine redundant --feed 50 --strict")
    assert not (tmp_path / "job.ngc").exists()


def test_tooltip_args_list_the_arguments():
    for option in ("--machine", "--feed", "--tolerance", "--report", "--snap", "--skip-drilling", "--strict"):
        assert option in post.TOOLTIP_ARGS
    assert post.UNITS == "G21" and post.MACHINE_NAME == "postproc"


def test_install_writes_the_post_where_freecad_looks(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("FREECAD_USER_HOME", str(tmp_path / "home"))
    with pytest.raises(SystemExit) as done:
        cli_main(["freecad", "install"])
    assert done.value.code == 0
    written = tmp_path / "home" / POST_FILE
    out = capsys.readouterr().out
    assert f"wrote {written}" in out and f"PYTHONPATH={python_path()} freecad" in out
    # the module is importable as FreeCAD imports it, knows the path, and exposes the interface
    spec = importlib.util.spec_from_file_location("postproc_post", written)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.POSTPROC_SITE_PACKAGES == python_path() and module.PROBLEM is None
    assert module.TOOLTIP_ARGS == post.TOOLTIP_ARGS and module.UNITS == "G21"
    assert module.export([obj("Square", SQUARE)], "-", "--machine cartesian") == post.export(
        [obj("Square", SQUARE)], "-", "--machine cartesian")
    monkeypatch.delenv("FREECAD_USER_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "user"))
    with pytest.raises(SystemExit):
        cli_main(["freecad", "install"])
    assert (tmp_path / "user" / ".local" / "share" / "FreeCAD" / "Macro" / POST_FILE).is_file()


def test_install_into_a_missing_folder_that_cannot_be_made(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(SystemExit) as done:
        cli_main(["freecad", "install", "--dir", str(blocker / "sub")])
    assert done.value.code == 1
    assert capsys.readouterr().err.startswith(f"postproc freecad install: cannot write {blocker / 'sub' / POST_FILE}")


def test_post_refuses_old_numpy_without_importing_postproc(tmp_path):
    """The shim checks numpy before importing postproc: a numpy 1.24 stand-in is refused."""
    fake = tmp_path / "fake"
    (fake / "numpy").mkdir(parents=True)
    (fake / "numpy" / "__init__.py").write_text("__version__ = '1.24.2'\n")
    shim = Path(postproc.freecad.__file__).parent / POST_FILE
    code = (f"import sys; sys.path.insert(0, {str(fake)!r}); import importlib.util as u; "
            f"s = u.spec_from_file_location('postproc_post', {str(shim)!r}); m = u.module_from_spec(s); "
            "s.loader.exec_module(m); print(m.PROBLEM); print('postproc.freecad.post' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    problem, imported = done.stdout.splitlines()
    assert problem.startswith("postproc post: FreeCAD has loaded numpy 1.24.2 from ")
    assert problem.endswith("quit FreeCAD and start it as: PYTHONPATH=<postproc's venv>/lib/python3.11/site-packages freecad")
    assert imported == "False"
