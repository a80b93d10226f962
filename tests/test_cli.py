"""Command line: exit statuses, exact one-line errors, summary tables at 80 columns,
--json / --quiet, report formats, batch over the bundled samples plus a broken file."""

import json
from pathlib import Path

import pytest
from rich.console import Console
from typer.testing import CliRunner

from postproc.batch import FileResult
from postproc.cli import _Progress, app, summary_table

ROOT = Path(__file__).resolve().parents[1]
SAMPLES = sorted((ROOT / "samples").glob("*.dxf")) + sorted((ROOT / "samples").glob("*.ngc"))
TINY = "G21 G90\nG0 X0.5 Y0\nG1 Z-0.05 F60\nG1 X1.0 Y0 F600\nG3 X1.2 Y0.2 I0 J0.2\nM2\n"
BROKEN = "G21 G90\nG1 X1 Y1 F600\nG2 X0 Y0 R0.1\nM2\n"


def invoke(*args, env=None):
    return CliRunner().invoke(app, [str(a) for a in args], env={"COLUMNS": "80", **(env or {})})


@pytest.fixture
def tiny(tmp_path):
    path = tmp_path / "tiny.ngc"
    path.write_text(TINY)
    return path


@pytest.fixture
def broken(tmp_path):
    path = tmp_path / "broken.ngc"
    path.write_text(BROKEN)
    return path


def test_batch_over_the_samples_and_a_broken_file(tmp_path, broken):
    out = tmp_path / "out"
    # json only: the HTML report of the samples runs the slow redundancy search (tests/writers)
    result = invoke(*SAMPLES, broken, "--machine", "cartesian", "-o", out, "--jobs", "2")
    assert result.exit_code == 1, result.output
    errors = result.stderr.splitlines()
    assert len(errors) == 1 and errors[0].startswith(f"{broken}:3: ")
    stems = ["watch_plate", "watch_plate-2"]  # watch_plate.dxf and watch_plate.ngc
    for stem in stems:
        for suffix in (".ngc", ".blocks.csv", ".report.json"):
            assert (out / f"{stem}{suffix}").is_file(), stem + suffix
    assert not list(out.glob("*.html")) and not list(out.glob("broken*"))
    record = json.loads((out / "batch.json").read_text())
    assert [f["status"] for f in record["files"]] == ["ok"] * len(SAMPLES) + ["failed"]
    assert [f["stem"] for f in record["files"]][: len(SAMPLES)] == stems
    assert record["files"][-1]["error"] == errors[0]
    assert all(len(line) <= 80 for line in result.stdout.splitlines())
    assert result.stdout.count("samples/watch_plate") == 2
    assert f"{len(SAMPLES) + 1} files: {len(SAMPLES)} done, 1 failed, 0 skipped" in result.stdout


def test_single_part_summary_fits_80_columns(tmp_path):
    result = invoke(SAMPLES[0], "-m", "polar", "-o", tmp_path, "--keep-order")  # the drawing's order: these numbers
    assert result.exit_code == 0 and result.stderr == ""
    lines = result.stdout.splitlines()
    assert lines and max(len(line) for line in lines) <= 80
    text = result.stdout
    for label in ("contours", "cycle time", "feed", "chord error", "over tolerance", "allowable feed", "violations", "outputs"):
        assert label in text
    assert "3.205 s cutting, 641 intervals" in text and "10 mm/s (constant)" in text and "14 axis-limit" in text
    assert "files:" not in text  # no batch line for one part


def test_feed_auto_summary_shows_the_schedule(tmp_path):
    result = invoke(SAMPLES[0], "-m", "cartesian", "--feed", "auto", "-o", tmp_path)
    assert result.exit_code == 0 and result.stderr == ""
    lines = result.stdout.splitlines()
    assert max(len(line) for line in lines) <= 80
    assert "ramped from and to rest" in result.stdout and "0 axis-limit" in result.stdout
    assert "0 of " in result.stdout  # intervals over tolerance


def test_summary_table_wraps_long_names_at_80_columns():
    summary = {
        "machine": "redundant-xyc", "kinematics": "redundant", "contours": 12, "intervals": 1234567,
        "cycle_time_s": 6172.835, "feed_mm_s": 10.0, "chord_error_max_mm": 1.23456e-4, "chord_error_mean_mm": 3.2e-6,
        "tolerance_mm": 1e-4, "intervals_over_tolerance": 12, "allowable_feed_mm_s": [0.12345, 49.9],
        "violations": 3,
    }
    result = FileResult("deep/" * 30 + "a_really_long_part_name.dxf", "a_really_long_part_name", "ok",
                        outputs=["a_really_long_part_name" + s for s in (".ngc", ".blocks.csv", ".report.json", ".report.html")],
                        summary=summary)
    console = Console(width=80, record=True, file=open("/dev/null", "w"))
    console.print(summary_table(result))
    text = console.export_text()
    assert max(len(line) for line in text.splitlines()) <= 80
    assert "0.1235 – 49.9 mm/s" in text and "max 0.1235 µm" in text and "12 of 1234567 intervals" in text
    assert "a_really_long_part_name.dxf" in text.replace("\n", "").replace(" ", "")


def test_json_summary_is_the_batch_record(tmp_path, tiny):
    out = tmp_path / "out"  # not the input's folder: tiny.ngc would overwrite the input
    result = invoke(tiny, "-m", "redundant", "-o", out, "--json", "--report", "html")
    assert result.exit_code == 0, result.output
    record = json.loads(result.stdout)
    assert record["schema"] == "postproc.batch/1" and record["exit_status"] == 0
    assert record == json.loads((out / "batch.json").read_text())
    (entry,) = record["files"]
    assert entry["outputs"] == ["tiny.ngc", "tiny.blocks.csv", "tiny.report.html"]
    assert entry["summary"]["kinematics"] == "redundant" and entry["summary"]["intervals"] == 17
    assert not (out / "tiny.report.json").exists()


def test_quiet_prints_only_errors(tmp_path, tiny, broken):
    result = invoke(tiny, broken, "-m", "cartesian", "-o", tmp_path / "out", "-q")
    assert result.exit_code == 1 and result.stdout == ""
    assert len(result.stderr.splitlines()) == 1 and result.stderr.startswith(f"{broken}:3: ")


@pytest.mark.parametrize(
    "args, message",
    [
        (["-m", "cartesian", "--report", "pdf"], "postproc: --report must be a comma-separated list of json, html; got 'pdf'"),
        (["-m", "cartesian", "--feed", "0"], "postproc: --feed must be a finite number > 0, got 0.0"),
        (["-m", "cartesian", "--tolerance", "nan"], "postproc: --tolerance must be a finite number > 0, got nan"),
        (
            ["-m", "lathe"],
            "unknown machine 'lathe': not a file and not a bundled machine; bundled machines: "
            "cartesian (cartesian-xy), polar (polar-xc), redundant (redundant-xyc)",
        ),
    ],
)
def test_bad_invocation_is_one_line_and_status_2(tmp_path, tiny, args, message):
    result = invoke(tiny, "-o", tmp_path / "out", *args)
    assert result.exit_code == 2
    assert result.stderr == message + "\n" and result.stdout == ""
    assert not (tmp_path / "out").exists()


def test_every_input_bad_is_status_2(tmp_path, broken):
    missing = tmp_path / "missing.dxf"
    result = invoke(broken, missing, "-m", "cartesian", "-o", tmp_path / "out")
    assert result.exit_code == 2
    lines = result.stderr.splitlines()
    # errors stream as files finish (pool order), so compare them as a set
    lines = sorted(lines, key=lambda line: not line.startswith(f"{broken}:"))
    assert len(lines) == 2 and lines[0].startswith(f"{broken}:3: ") and lines[1].startswith(f"{missing}: ")
    assert json.loads((tmp_path / "out" / "batch.json").read_text())["counts"] == {"ok": 0, "failed": 2, "skipped": 0}


def test_strict_violations_are_status_1(tmp_path):
    result = invoke(SAMPLES[0], "-m", "polar", "-o", tmp_path, "--strict", "-q", "--keep-order")
    assert result.exit_code == 1
    assert result.stderr == (
        f"{SAMPLES[0]}: 14 axis-limit violations (--strict), first: contour 0 sample 369: "
        "C acceleration 39806 deg/s^2 exceeds 36000 deg/s^2\n"
    )
    assert not (tmp_path / "watch_plate.ngc").exists()


def test_fail_fast_stops_after_the_first_failure(tmp_path, tiny, broken):
    result = invoke(broken, tiny, "-m", "cartesian", "-o", tmp_path / "out", "--fail-fast", "--jobs", "1")
    assert result.exit_code == 2  # the only failure was bad input and nothing was done
    assert "2 files: 0 done, 1 failed, 1 skipped" in result.stdout
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["batch.json"]


def test_unwritable_output_folder_is_status_1(tmp_path, tiny):
    blocker = tmp_path / "file"
    blocker.write_text("")
    result = invoke(tiny, "-m", "cartesian", "-o", blocker / "out")
    assert result.exit_code == 1
    lines = result.stderr.splitlines()
    assert lines[0].startswith(f"{tiny}: cannot write ") and lines[-1].startswith("postproc: cannot write ")
    assert len(lines) == 2


def test_help_lists_every_option():
    result = invoke("--help")
    assert result.exit_code == 0
    for option in ("--machine", "--output", "--report", "--jobs", "--fail-fast", "--quiet", "--json", "--strict", "--debug"):
        assert option in result.stdout


def test_progress_counts_files_and_partial_work():
    from postproc.batch import Event

    progress = _Progress(2, enabled=True)
    with progress:
        progress(Event("started", 0, 0, 100))
        progress(Event("contour", 0, 50, 100))
        task = progress.progress.tasks[0]
        assert task.completed == pytest.approx(0.5) and task.fields["files"] == "0/2 files"
        progress(Event("finished", 0, 100, 100, FileResult("a.ngc", "a", "ok", intervals=100)))
        progress(Event("contour", 0, 100, 100))  # late event of a finished file: ignored
        assert task.completed == pytest.approx(1.0) and task.fields["files"] == "1/2 files"
        assert progress.intervals_done == 100 and "intervals/s" in task.fields["rate"]
