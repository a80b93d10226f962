"""Batch runner: per-file isolation, distinct safe output names, batch.json, exit status,
progress events, the same outputs in a process pool as in-process."""

import json

import pytest

import postproc
from postproc.batch import BATCH_FILE, Event, assign_stems, error_line, run_batch

TINY = "G21 G90\nG0 X0.5 Y0\nG1 Z-0.05 F60\nG1 X1.0 Y0 F600\nG3 X1.2 Y0.2 I0 J0.2\nM2\n"
SQUARE = "G21 G90\nG0 X1 Y1\nG1 Z-0.05 F60\nG1 X1.5 Y1 F600\nG1 X1.5 Y1.5\nG1 X1 Y1.5\nG1 X1 Y1\nM2\n"
BROKEN = "G21 G90\nG1 X1 Y1 F600\nG2 X0 Y0 R0.1\nM2\n"


@pytest.fixture
def inputs(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    files = {
        "a": tmp_path / "a" / "part.ngc",
        "b": tmp_path / "b" / "part.ngc",
        "square": tmp_path / "square.ngc",
        "broken": tmp_path / "broken.ngc",
    }
    files["a"].write_text(TINY)
    files["b"].write_text(SQUARE)
    files["square"].write_text(SQUARE)
    files["broken"].write_text(BROKEN)
    return files


@pytest.fixture(scope="module")
def cartesian():
    return postproc.load_machine("cartesian")


def test_stems_are_safe_distinct_and_deterministic():
    assert assign_stems(["a/part.dxf", "b/part.dxf", "part.ngc"]) == ["part", "part-2", "part-3"]
    # a suffixed name never takes a stem another input has by right
    assert assign_stems(["x/part.dxf", "y/part.dxf", "part-2.dxf"]) == ["part", "part-3", "part-2"]
    assert assign_stems(["Part.dxf", "part.ngc"]) == ["Part", "part-2"]  # case-insensitive file systems
    assert assign_stems(["../../etc/passwd", "/abs/dir/..dxf", "we ird;name.ngc", ""]) == ["passwd", "part", "we_ird_name", "part-2"]
    for stem in assign_stems(["../../x.dxf", "a/../../y z.ngc", "\\\\server\\share\\w.dxf"]):
        assert "/" not in stem and "\\" not in stem and not stem.startswith(".")


def test_error_line_is_one_located_line(tmp_path):
    from postproc.errors import ReaderError

    assert error_line("p.ngc", ReaderError("bad\nthing", path="p.ngc", line=3)) == "p.ngc:3: bad thing"
    assert error_line("p.ngc", postproc.PostprocError("feed must be > 0")) == "p.ngc: feed must be > 0"
    denied = PermissionError(13, "Permission denied", "p.ngc")
    assert error_line("p.ngc", denied) == "p.ngc: Permission denied"
    replace = IsADirectoryError(21, "Is a directory", "out/.p.ngc.x.tmp", None, "out/p.ngc")
    assert error_line("p.ngc", replace, writing=True) == "p.ngc: cannot write out/p.ngc: Is a directory"


def _run(inputs, machine, outdir, **options):
    order = [inputs[k] for k in ("a", "b", "broken", "square")]
    return run_batch(order, machine, outdir, **options)


def test_bad_file_is_isolated_and_recorded(tmp_path, inputs, cartesian):
    out = tmp_path / "out"
    result = _run(inputs, cartesian, out, jobs=1)
    assert [f.status for f in result.files] == ["ok", "ok", "failed", "ok"]
    assert [f.stem for f in result.files] == ["part", "part-2", "broken", "square"]
    broken = result.files[2]
    assert broken.error_kind == "input" and broken.error.startswith(f"{inputs['broken']}:3: ") and "\n" not in broken.error
    assert result.exit_status == 1 and result.counts == {"ok": 3, "failed": 1, "skipped": 0}
    for stem in ("part", "part-2", "square"):
        for suffix in (".ngc", ".blocks.csv", ".report.json"):
            assert (out / f"{stem}{suffix}").is_file()
    assert not list(out.glob("broken*")) and not list(out.glob(".*.tmp"))
    # a/part.ngc and b/part.ngc did not overwrite each other
    assert json.loads((out / "part.report.json").read_text())["source"] == str(inputs["a"])
    assert json.loads((out / "part-2.report.json").read_text())["source"] == str(inputs["b"])

    record = json.loads((out / BATCH_FILE).read_text())
    assert record["schema"] == "postproc.batch/1" and record["exit_status"] == 1 and record["jobs"] == 1
    files = record["files"]
    assert [f["input"] for f in files] == [str(inputs[k]) for k in ("a", "b", "broken", "square")]
    assert files[0]["outputs"] == ["part.ngc", "part.blocks.csv", "part.report.json"]
    assert files[2]["error"] == broken.error and files[2]["outputs"] == [] and files[2]["summary"] is None
    assert set(files[0]["timings"]) == {"read_s", "order_s", "plan_s", "feedrates_s", "analysis_s", "write_s", "total_s"}
    summary = files[3]["summary"]
    plan = postproc.plan(postproc.read(inputs["square"]), cartesian)
    assert summary["intervals"] == plan.intervals == files[3]["intervals"]
    assert summary["chord_error_max_mm"] == float(plan.chord_error_mm.max())
    assert summary["contours"] == 1 and summary["violations"] == len(plan.violations)


def test_pool_writes_the_same_outputs_as_in_process(tmp_path, inputs, cartesian):
    one = _run(inputs, cartesian, tmp_path / "one", jobs=1)
    two = _run(inputs, cartesian, tmp_path / "two", jobs=2)
    assert two.jobs == 2
    assert [(f.stem, f.status, f.error, f.outputs) for f in one.files] == [(f.stem, f.status, f.error, f.outputs) for f in two.files]
    for f in one.files:
        for name in f.outputs:
            assert (tmp_path / "one" / name).read_bytes() == (tmp_path / "two" / name).read_bytes()


def test_fail_fast_skips_the_rest(tmp_path, inputs, cartesian):
    result = run_batch([inputs["broken"], inputs["a"], inputs["square"]], cartesian, tmp_path, jobs=1, fail_fast=True)
    assert [f.status for f in result.files] == ["failed", "skipped", "skipped"]
    assert result.exit_status == 2  # nothing done, the only failure was bad input
    assert not (tmp_path / "part.ngc").exists()


def test_exit_status_policy(tmp_path, inputs, cartesian):
    missing = tmp_path / "missing.ngc"
    assert run_batch([inputs["broken"], missing], cartesian, tmp_path / "x", jobs=1).exit_status == 2
    assert run_batch([inputs["a"]], cartesian, tmp_path / "y", jobs=1).exit_status == 0
    # --strict: violations are a planning failure (1), no outputs for that part
    centre = tmp_path / "centre.ngc"
    centre.write_text("G21 G90\nG0 X-0.5 Y0.001\nG1 Z-0.05 F60\nG1 X0.5 Y0.001 F600\nM2\n")
    result = run_batch([centre], postproc.load_machine("polar"), tmp_path / "z", jobs=1, strict=True)
    assert result.exit_status == 1 and result.files[0].error_kind == "planning"
    assert result.files[0].error.startswith(f"{centre}: ") and "axis-limit violations (--strict), first: contour 0" in result.files[0].error
    assert not (tmp_path / "z" / "centre.ngc").exists()


def test_internal_error_is_isolated(tmp_path, inputs, cartesian, monkeypatch):
    import postproc.pipeline as pipeline

    real = pipeline.plan

    def flaky(part, machine, **options):
        if part.source.endswith("square.ngc"):
            raise ZeroDivisionError("boom")
        return real(part, machine, **options)

    monkeypatch.setattr(pipeline, "plan", flaky)
    result = run_batch([inputs["square"], inputs["a"]], cartesian, tmp_path, jobs=1)
    assert [f.status for f in result.files] == ["failed", "ok"]
    assert result.files[0].error_kind == "internal" and result.exit_status == 1
    assert result.files[0].error.startswith(f"{inputs['square']}: internal error while planning: ZeroDivisionError: boom (")
    with pytest.raises(ZeroDivisionError):
        run_batch([inputs["square"]], cartesian, tmp_path, jobs=1, debug=True)


def test_unwritable_output_is_a_failure_of_that_file(tmp_path, inputs, cartesian):
    out = tmp_path / "out"
    out.mkdir()
    (out / "square.ngc").mkdir()  # a folder where the program should go
    result = run_batch([inputs["square"], inputs["a"]], cartesian, out, jobs=1)
    assert [f.status for f in result.files] == ["failed", "ok"]
    assert result.files[0].error_kind == "planning"
    assert result.files[0].error == f"{inputs['square']}: cannot write {out / 'square.ngc'}: Is a directory"
    assert not list(out.glob(".*.tmp"))


@pytest.mark.parametrize("jobs", [1, 2])
def test_progress_events(tmp_path, inputs, cartesian, jobs):
    events: list[Event] = []
    run_batch([inputs["a"], inputs["square"], inputs["broken"]], cartesian, tmp_path, jobs=jobs, on_event=events.append)
    finished = [e for e in events if e.kind == "finished"]
    assert sorted(e.index for e in finished) == [0, 1, 2]
    for index in (0, 1):
        started = [e for e in events if e.kind == "started" and e.index == index]
        contours = [e for e in events if e.kind == "contour" and e.index == index]
        assert len(started) == 1 and contours and contours[-1].done_intervals == started[0].total_intervals
        done = next(e for e in finished if e.index == index)
        assert done.result.intervals == started[0].total_intervals
        # after the planning, the stages in order: the allowable feeds, then the writing
        mine = [e for e in events if e.index == index]
        stages = [e.stage for e in mine if e.kind == "stage"]
        assert stages == ["allowable feeds", "writing"]
        kinds = [e.kind for e in mine]
        assert kinds.index("stage") > max(i for i, k in enumerate(kinds) if k == "contour") and kinds[-1] == "finished"


def test_bad_arguments(tmp_path, cartesian):
    with pytest.raises(ValueError, match="output format must be one of ngc, csv, json, html, hal; got pdf"):
        run_batch([], cartesian, tmp_path, formats=("pdf",))
    with pytest.raises(ValueError, match="jobs must be >= 1, got 0"):
        run_batch([], cartesian, tmp_path, jobs=0)
    assert run_batch([], cartesian, tmp_path).exit_status == 0


@pytest.mark.parametrize("feed", [None, "auto"])
def test_timings_name_every_stage_and_add_up_to_the_file(tmp_path, inputs, cartesian, feed):
    """Per-stage seconds in the batch record (and ``postproc --json``): the stages follow one
    another, so they add up to no more than the file's total; the schedule is part of the
    plan, the allowable feeds part of the analysis."""
    result = run_batch([inputs["square"]], cartesian, tmp_path / "out", jobs=1, feed_mm_s=feed)
    timings = result.files[0].timings
    stages = ["read_s", "order_s", "plan_s", "analysis_s", "write_s"]
    assert set(timings) == set(stages) | {"feedrates_s", "total_s"} | ({"schedule_s"} if feed == "auto" else set())
    assert all(timings[k] >= 0.0 for k in timings)
    assert sum(timings[k] for k in stages) <= timings["total_s"] + 1e-5  # each rounded to 1 µs
    assert timings["feedrates_s"] <= timings["analysis_s"] + 1e-6
    if feed == "auto":
        assert 0.0 < timings["schedule_s"] <= timings["plan_s"] + 1e-6
    assert json.loads((tmp_path / "out" / BATCH_FILE).read_text())["files"][0]["timings"] == timings
