"""postproc as a FreeCAD post processor, in real FreeCAD 0.20 (``freecadcmd``, headless).

``freecad_job.py`` builds a Job on a plate with a hole and a slot (Profile of the outline,
Profile of the hole, Pocket of the slot, Drilling of the hole), and posts it through
``postproc_post.py`` as ``postproc freecad install`` wrote it, on the three bundled machines.
FreeCAD runs with ``PYTHONPATH=<this repository>:<site-packages of a /usr/bin/python3 venv
with postproc's dependencies>`` (``POSTPROC_FREECAD_SITE``, which ``.ci/run`` sets), and
``FREECAD_USER_HOME`` in a temporary folder (no ~/.config written).

Checked: FreeCAD lists the installed post and posts through it from the Job's own output
settings (as the GUI's Post Process does); the program loads in rs274 and plunges to every pass's depth; its contours are
FreeCAD's toolpath (FreeCAD's own ``linuxcnc_post`` output at 12 decimals, read by
postproc's G-code reader, within the snap); the chord-error report beside it equals the
CLI's on the toolpath file written beside it; drilling is refused with one clear line;
numpy 1.24 loaded by FreeCAD is refused with the command line that fixes it.

Outside CI the tests skip when freecadcmd or the venv is missing; with CI=true they fail.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import warnings
from pathlib import Path

import numpy as np
import pytest

import postproc
from postproc.cli import main as cli_main
from postproc.freecad import SNAP_MM, convert_commands
from postproc.readers.gcode import read_gcode

HERE = Path(__file__).parent
REPO = HERE.parent.parent
FREECADCMD = shutil.which("freecadcmd")
#: site-packages of a /usr/bin/python3 venv with postproc's dependencies (.ci/run makes one)
SITE = os.environ.get("POSTPROC_FREECAD_SITE", "")
MACHINES = ("cartesian", "polar", "redundant")
ARGS = "--feed auto --tolerance 0.0001 --report json,html --skip-drilling"
RS274 = shutil.which("rs274")

missing = [what for what, ok in (("freecadcmd", FREECADCMD),
                                 (f"POSTPROC_FREECAD_SITE={SITE!r} with numpy", SITE and (Path(SITE) / "numpy").is_dir()),
                                 ("rs274", RS274)) if not ok]
if missing and os.environ.get("CI") != "true":
    pytestmark = pytest.mark.skip(reason=f"needs {', '.join(missing)} (run .ci/run, which installs them)")


def freecad(script: Path, home: Path, env: dict, python_path: str | None) -> subprocess.CompletedProcess:
    """Run ``freecadcmd script`` headless; fails with its output when it exits non-zero."""
    assert not missing, f"CI must have {', '.join(missing)}"
    environment = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    environment.update(env, FREECAD_USER_HOME=str(home))
    if python_path is not None:
        environment["PYTHONPATH"] = python_path
    done = subprocess.run([FREECADCMD, str(script)], env=environment, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, (done.stdout + done.stderr)[-4000:]
    return done


@pytest.fixture(scope="module")
def posted(tmp_path_factory):
    """One FreeCAD run: the job posted without --skip-drilling (refused), then on each machine."""
    root = tmp_path_factory.mktemp("freecad")
    home = root / "home"
    home.mkdir()
    with pytest.raises(SystemExit) as done:
        cli_main(["freecad", "install", "--dir", str(home)])
    assert done.value.code == 0 and (home / "postproc_post.py").is_file()
    posts = [["postproc", "--machine redundant --feed auto", str(root / "refused" / "plate.ngc")]]
    posts += [["postproc", f"--machine {m} {ARGS}", str(root / m / "plate.ngc")] for m in MACHINES]
    for _, _, filename in posts + [[None, None, str(root / "job" / "plate.nc")]]:
        Path(filename).parent.mkdir()
    out = root / "record.json"
    freecad(HERE / "freecad_job.py", home, {
        "POSTPROC_FC_OPS": "profile,pocket,drilling", "POSTPROC_FC_OUT": str(out), "POSTPROC_FC_POSTS": json.dumps(posts),
        "POSTPROC_FC_JOB_POST": json.dumps(["--machine polar --report html --skip-drilling", str(root / "job" / "plate.nc")]),
    }, f"{REPO}{os.pathsep}{SITE}")
    return root, json.loads(out.read_text())


def test_drilling_refused_as_one_line(posted):
    _, record = posted
    error = record["posts"][0]["error"]
    assert error.startswith("PostError: postproc post: plate/Drilling:8: G81 drilling cycle (G81 F1 R4 X1.5 Y2 Z0): ")
    assert "--skip-drilling" in error and "\n" not in error


def test_the_jobs_own_output_settings_post_through_postproc(posted):
    """The Job's Output tab (processor, arguments, output file) and FreeCAD's Post Process."""
    root, record = posted
    assert "postproc" in record["available_posts"]  # FreeCAD found the installed post
    job = record["job_post"]
    assert job["fail"] is False and job["filename"] == str(root / "job" / "plate.nc")
    assert job["gcode"] == (root / "job" / "plate.nc").read_text()
    assert "on polar-xc, polar kinematics)" in job["gcode"].splitlines()[0]
    assert sorted(p.name for p in (root / "job").iterdir()) == [
        "plate.blocks.csv", "plate.nc", "plate.part.ngc", "plate.report.html"]


def run_rs274(path: Path) -> list:
    done = subprocess.run([RS274, "-g", str(path)], capture_output=True, text=True, timeout=300, cwd=path.parent)
    out = done.stdout + done.stderr
    assert done.returncode == 0 and "PROGRAM_END()" in out, out[-2000:]
    return [(kind, [float(v) for v in args.split(",")][:6])
            for kind, args in re.findall(r"(STRAIGHT_FEED|STRAIGHT_TRAVERSE)\(([^)]*)\)", out)]


def assert_same(ours, theirs, where="report"):
    """Equal JSON values: integers, strings and structure exactly, floats to 1e-9 relative or 1e-15 (mm)
    (FreeCAD's process computes the same numbers in its own floating-point environment:
    ~1 ulp apart in a few of them)."""
    if isinstance(ours, dict):
        assert sorted(ours) == sorted(theirs), where
        for key in ours:
            assert_same(ours[key], theirs[key], f"{where}.{key}")
    elif isinstance(ours, list):
        assert len(ours) == len(theirs), where
        for i, (a, b) in enumerate(zip(ours, theirs)):
            assert_same(a, b, f"{where}[{i}]")
    elif isinstance(ours, float):
        assert isinstance(theirs, float) and ours == pytest.approx(theirs, rel=1e-9, abs=1e-15), where
    else:
        assert ours == theirs, where


@pytest.mark.parametrize("machine", MACHINES)
def test_posted_program_loads_in_rs274_and_cuts_freecads_toolpath(posted, machine, tmp_path):
    root, record = posted
    post = record["posts"][1 + MACHINES.index(machine)]
    assert "error" not in post, post.get("error")
    folder = root / machine
    program = folder / "plate.ngc"
    assert post["gcode"] == program.read_text()  # what FreeCAD got is what was written
    assert sorted(p.name for p in folder.iterdir()) == [
        "plate.blocks.csv", "plate.ngc", "plate.part.ngc", "plate.report.html", "plate.report.json"]

    # FreeCAD's toolpath: its own linuxcnc post at 12 decimals, read as G-code (no drilling:
    # the reader refuses G81, so the drilling operation is cut off the text)
    linuxcnc = record["linuxcnc_gcode"]
    (tmp_path / "linuxcnc.ngc").write_text(linuxcnc[: linuxcnc.index("(begin operation: Drilling)")] + "M2\n")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        reference = read_gcode(tmp_path / "linuxcnc.ngc")
    operations = [(o["label"], o["commands"]) for o in record["objects"]]
    machine_def = postproc.load_machine(machine)
    conversion = convert_commands(operations, default_feed_mm_s=machine_def.default_feed_mm_s,
                                  skip_drilling=True, source="plate")
    part = conversion.part
    assert [c.z_mm for c in part.contours] == [c.z_mm for c in reference.contours] == [0.5, 1e-6, 0.5, 1e-6, 0.5]
    for ours, theirs in zip(part.contours, reference.contours):
        assert len(ours.segments) == len(theirs.segments)
        assert abs(ours.length - theirs.length) <= 4 * SNAP_MM * len(ours.segments)
    # the program: the same contours, each plunged to its own depth, one G93 block per interval
    headers = re.findall(r"^\(contour (\d+): (\d+) intervals, length ([\d.]+) mm\)$", post["gcode"], re.M)
    assert [float(h[2]) for h in headers] == [round(c.length, 6) for c in part.contours]
    assert "(FreeCAD: M6 T1)" in post["gcode"] and "(FreeCAD: skipped: G81 drilling cycle" in post["gcode"]
    moves = run_rs274(program)
    feeds = [values for kind, values in moves if kind == "STRAIGHT_FEED"]
    intervals = [int(h[1]) for h in headers]
    assert len(feeds) == sum(n + 1 for n in intervals)  # a plunge, then one block per interval
    at = 0
    for contour, n in zip(part.contours, intervals):
        assert feeds[at][2] == pytest.approx(contour.z_mm, abs=1e-6)  # the plunge's Z
        assert all(f[2] == feeds[at][2] for f in feeds[at : at + n + 1])  # the whole pass there
        at += n + 1

    # the toolpath file beside the program reads back as the same contours (to 1 ulp: a
    # contour's first point is written as its first arc's computed start)
    back = postproc.read(folder / "plate.part.ngc")
    assert len(back.contours) == len(part.contours)
    for a, b in zip(back.contours, part.contours):
        assert a.z_mm == b.z_mm and len(a.segments) == len(b.segments)
        for p, q in zip(a.segments, b.segments):
            assert p.kind == q.kind
            assert np.abs(p.start - q.start).max() < 1e-14 and np.abs(p.end - q.end).max() < 1e-14
            if p.kind == "arc":
                assert p.center.tolist() == q.center.tolist() and p.radius == pytest.approx(q.radius, abs=1e-15)
                assert p.sweep_rad == pytest.approx(q.sweep_rad, abs=1e-14)

    # the report equals the CLI's on that file with the same options
    with pytest.raises(SystemExit) as done:
        cli_main([str(folder / "plate.part.ngc"), "--machine", machine, "--feed", "auto", "--tolerance", "0.0001",
                  "--report", "json", "-o", str(tmp_path / "cli"), "--jobs", "1", "--quiet", "--keep-order"])  # the job's order, as the post
    assert done.value.code == 0
    ours = json.loads((folder / "plate.report.json").read_text())
    cli = json.loads((tmp_path / "cli" / "plate.part.report.json").read_text())
    assert ours.pop("source") != cli.pop("source")
    assert_same(ours, cli)
    assert ours["chord_error_mm"]["max"] > 0 and len(ours["contours"]) == 5


NUMPY_SCRIPT = """
import sys, traceback
try:
    import PathScripts.PathPostProcessor as PathPostProcessor
    import numpy
    old = numpy.__version__
    sys.path[:0] = {paths!r}  # too late: FreeCAD's Path modules already imported Debian's numpy
    post = PathPostProcessor.PostProcessor.load("postproc")
    try:
        post.export([], "-", "")
    except Exception as error:
        print("REFUSED", old, str(error))
        sys.exit(0)
    sys.exit(4)
except SystemExit:
    raise
except BaseException:
    traceback.print_exc()
    sys.exit(3)
"""


def test_debian_numpy_refused_with_the_fix(posted, tmp_path):
    root, _ = posted
    script = tmp_path / "numpy_check.py"
    script.write_text(NUMPY_SCRIPT.format(paths=[str(REPO), SITE]))
    done = freecad(script, root / "home", {}, None)
    (line,) = [line for line in done.stdout.splitlines() if line.startswith("REFUSED")]
    version = line.split()[1]
    assert tuple(int(p) for p in version.split(".")[:2]) < (1, 26)  # Debian's, still loaded
    assert f"FreeCAD has loaded numpy {version} from /usr/lib/python3/dist-packages/numpy" in line
    assert "quit FreeCAD and start it as: PYTHONPATH=" in line
