"""Batch conversion: many part files, one machine, one output folder (shop-floor use).

``run_batch`` reads, plans and writes every input in isolation — a file that fails is
recorded with its one-line error and the others go on — in a process pool (``jobs > 1``)
or in this process (``jobs = 1``), and writes ``OUT/batch.json`` atomically. Progress is
reported through an optional callback, in the calling process, as :class:`Event` records
(file started with its interval count, contour done, file finished), so a front end can
draw files done, intervals per second and an ETA; the library itself never prints.

Output names never escape the output folder: every stem is sanitised
(``postproc.writers.output_stem``: letters, digits, ``._-``), and inputs whose stems
coincide (``a/part.dxf`` and ``b/part.dxf``, or ``part.dxf`` and ``part.ngc``, compared
case-insensitively) get ``-2``, ``-3`` … in input order; the first keeps the plain stem
(:func:`assign_stems`). batch.json records the stem of every input.

Exit status (:attr:`BatchResult.exit_status`): 0 every file done; 2 nothing was done
because every file that failed was bad input (unreadable, unknown type) and none
succeeded; 1 otherwise when any file failed (planning, ``strict`` violations, write
errors, bad input among good files).
"""

from __future__ import annotations

import json
import os
import time
import traceback
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable, Literal, Sequence

from ._version import __version__
from .analysis import part_summary
from .errors import LimitError, PostprocError, ReaderError
from .vocabulary import EXIT_FAILED, EXIT_INPUT, EXIT_OK

__all__ = [
    "BATCH_FILE",
    "SCHEMA",
    "BatchResult",
    "Event",
    "FileResult",
    "assign_stems",
    "condense",
    "error_line",
    "part_summary",
    "run_batch",
]

SCHEMA = "postproc.batch/1"
BATCH_FILE = "batch.json"
Status = Literal["ok", "failed", "skipped"]
ErrorKind = Literal["input", "planning", "internal"]
_GERUND = {"read": "reading", "plan": "planning", "write": "writing"}


# ----------------------------------------------------------------------------- records


@dataclass(frozen=True)
class Event:
    """A progress event, delivered in the calling process.

    kind : ``"started"`` (``total_intervals`` known once the file is read), ``"contour"``
        (``done_intervals`` of ``total_intervals`` planned), ``"stage"`` (the planning is
        done and ``stage`` begins: ``"allowable feeds"``, ``"writing"``), ``"finished"``
        (``result``)
    index : the input's position in the batch
    """

    kind: Literal["started", "contour", "stage", "finished"]
    index: int
    done_intervals: int = 0
    total_intervals: int = 0
    result: "FileResult | None" = None
    stage: str = ""


@dataclass
class FileResult:
    """What happened to one input. ``outputs`` are file names inside the output folder;
    ``warnings`` the library's warnings while handling it (one line each, the same message
    repeated once with ``(×N)``), kept here and in the JSON report, never printed by the
    library (the command line shows them on stderr unless ``--quiet``);
    ``timings`` in seconds, per stage: ``read_s`` (the reader), ``order_s`` (placement and
    contour order), ``plan_s`` (sampling, kinematics, chord errors, limit checks; with
    ``--feed auto`` the schedule, whose share is ``schedule_s``), ``analysis_s`` (the
    report's analysis: the allowable feed per segment, whose share is ``feedrates_s``, and
    the segment table), ``write_s`` (every output), ``total_s`` (the file, end to end)."""

    input: str
    stem: str
    status: Status = "skipped"
    error_kind: ErrorKind | None = None
    error: str | None = None
    outputs: list = field(default_factory=list)
    intervals: int | None = None
    timings: dict = field(default_factory=dict)
    summary: dict | None = None
    warnings: list = field(default_factory=list)


@dataclass
class BatchResult:
    """Every input's :class:`FileResult` in input order, and the batch's own numbers."""

    files: list
    machine: str
    outdir: str
    jobs: int
    wall_s: float
    batch_file: str | None = None

    @property
    def counts(self) -> dict:
        return {s: sum(1 for f in self.files if f.status == s) for s in ("ok", "failed", "skipped")}

    @property
    def exit_status(self) -> int:
        failed = [f for f in self.files if f.status == "failed"]
        if not failed:
            return EXIT_OK
        if all(f.error_kind == "input" for f in failed) and not any(f.status == "ok" for f in self.files):
            return EXIT_INPUT
        return EXIT_FAILED

    def to_dict(self) -> dict:
        return {
            "schema": SCHEMA,
            "postproc_version": __version__,
            "machine": self.machine,
            "outdir": self.outdir,
            "jobs": self.jobs,
            "wall_s": round(self.wall_s, 6),
            "counts": self.counts,
            "exit_status": self.exit_status,
            "files": [asdict(f) for f in self.files],
        }


# ----------------------------------------------------------------------------- helpers


def assign_stems(paths: Sequence) -> list[str]:
    """Safe, distinct output stems for ``paths``, deterministic in input order.

    >>> assign_stems(["a/part.dxf", "b/part.dxf", "part.ngc", "../x/../../evil name.dxf"])
    ['part', 'part-2', 'part-3', 'evil_name']
    """
    from .writers import output_stem

    natural = [output_stem(p) for p in paths]
    taken = {s.lower() for s in natural}
    seen: set[str] = set()
    stems = []
    for stem in natural:
        if stem.lower() not in seen:
            seen.add(stem.lower())
            stems.append(stem)
            continue
        n = 2
        while f"{stem}-{n}".lower() in taken:
            n += 1
        candidate = f"{stem}-{n}"
        taken.add(candidate.lower())
        stems.append(candidate)
    return stems


def error_line(path, error: BaseException, *, writing: bool = False) -> str:
    """One line ``file[:line]: message`` for ``error`` raised while handling ``path``;
    ``writing``: an OSError came from writing the outputs (names the output, not the
    temporary file of the atomic write)."""
    text = " ".join(str(error).split()) or type(error).__name__
    if isinstance(error, OSError) and not isinstance(error, PostprocError):
        reason = error.strerror or text
        if writing:
            target = getattr(error, "filename2", None) or error.filename
            return f"{path}: cannot write {target}: {reason}" if target else f"{path}: cannot write outputs: {reason}"
        where = error.filename if error.filename is not None else path
        return f"{path}: cannot access {where}: {reason}" if str(where) != str(path) else f"{path}: {reason}"
    return text if text.startswith(str(path)) else f"{path}: {text}"


# ----------------------------------------------------------------------------- one file

#: Where a worker sends its events: a multiprocessing queue in pool workers, the caller's
#: callback (wrapped) when running in-process.
_emit: Callable[[Event], None] | None = None


def plain_warnings() -> None:
    """Show library warnings as their bare message, one line on stderr (they already name
    the file: ``part.dxf: skipped TEXT entity (handle 2F)``), not Python's two-line form."""
    import sys
    import warnings

    def show(message, category, filename, lineno, file=None, line=None):
        (file or sys.stderr).write(f"{message}\n")

    warnings.showwarning = show


def _init_worker(queue) -> None:
    global _emit
    _emit = queue.put
    plain_warnings()


def _send(event: Event) -> None:
    if _emit is not None:
        _emit(event)


def _prepare(part, options: dict, machine=None, path: str = ""):
    """The part as cut: rotated about its origin (``rotate_deg``), refused at once if it
    cannot fit ``machine``'s travel in any placement (before the ordering, which takes
    time on many contours), then its contours ordered and oriented (``postproc.ordering``;
    ``keep_order``, ``direction``)."""
    from .ordering import order_contours
    from .placement import rotated

    part = rotated(part, options.get("rotate_deg"))
    if machine is not None:
        _refuse_if_it_cannot_fit(part, machine, options, path)
    return order_contours(part, direction=options.get("direction", "keep"), keep_order=options.get("keep_order", False))


def _refuse_if_it_cannot_fit(part, machine, options: dict, path: str) -> None:
    """LimitError if the part cannot fit the travel (``_extent.cannot_fit``); a part over
    the interval limit is left to the planner's message (it names the limit's remedy)."""
    from ._extent import cannot_fit
    from .pipeline import DEFAULT_MAX_INTERVALS
    from .sampling import interval_count

    feed = options.get("feed_mm_s")
    feed = machine.default_feed_mm_s if feed in (None, "auto") else feed
    total = sum(interval_count(c.length, feed * machine.sampling_period_s) for c in part.contours)
    too_large = cannot_fit(part, machine) if total <= (options.get("max_intervals") or DEFAULT_MAX_INTERVALS) else None
    if too_large:  # said before minutes of ordering, planning and millions of travel violations
        raise LimitError(f"{path}: {too_large}")


def _placement_summary(plan, options: dict, ordering) -> dict:
    return {
        "table_center_mm": [float(v) for v in plan.machine.table_center_mm],
        "rotate_deg": float(options.get("rotate_deg") or 0.0),
        "contour_order": ordering.to_dict(),
    }


def condense(messages) -> list[str]:
    """Warning lines in order of first occurrence, each once: a line repeated N times once
    as ``line (×N)``."""
    counts: dict = {}
    for message in messages:
        line = " ".join(str(message).split())
        counts[line] = counts.get(line, 0) + 1
    return [line if n == 1 else f"{line} (×{n})" for line, n in counts.items()]


#: A pool worker's last message on a file's queue: every event of the file is in before it
#: (one queue, one worker: in order), while the file's result comes back by another pipe.
_FLUSHED = "flushed"


def _pooled(index: int, *args) -> FileResult:
    """``_process`` in a pool worker, then the file's last word on the event queue."""
    try:
        return _process(index, *args)
    finally:
        if _emit is not None:
            _emit((_FLUSHED, index))


def _process(index: int, path: str, stem: str, machine, outdir: str, options: dict, debug: bool) -> FileResult:
    """Read, plan and write one input; every failure becomes a FileResult, every warning a
    line of its ``warnings`` (recorded, not shown)."""
    import warnings

    if debug:  # in-process with tracebacks: warnings shown as they come, as Python does
        return _process_file(index, path, stem, machine, outdir, options, debug, [])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = _process_file(index, path, stem, machine, outdir, options, debug, caught)
        result.warnings = condense(w.message for w in caught)
    return result


def _process_file(index: int, path: str, stem: str, machine, outdir: str, options: dict, debug: bool, caught: list) -> FileResult:
    from .pipeline import plan as make_plan
    from .readers import read
    from .sampling import interval_count
    from .writers import write_outputs

    result = FileResult(input=path, stem=stem)
    clock = time.perf_counter()
    start = clock
    stage = "read"
    try:
        part = read(path, fit_tolerance_mm=options.get("fit_tolerance_mm"), **options.get("reader", {}))
        result.timings["read_s"] = round(time.perf_counter() - clock, 6)
        clock = time.perf_counter()
        part, ordering = _prepare(part, options, machine, path)
        result.timings["order_s"] = round(time.perf_counter() - clock, 6)
        stage = "plan"
        clock = time.perf_counter()
        feed = options.get("feed_mm_s")
        feed = machine.default_feed_mm_s if feed in (None, "auto") else feed
        counts = [interval_count(c.length, feed * machine.sampling_period_s) for c in part.contours]
        done = [0]
        for c in counts:
            done.append(done[-1] + c)
        total = done[-1]
        _send(Event("started", index, 0, total))

        def progress(contours_done: int, contours_total: int) -> None:
            _send(Event("contour", index, done[contours_done], total))

        stages: dict = {}
        planned = make_plan(
            part,
            machine,
            feed_mm_s=options.get("feed_mm_s"),
            tolerance_mm=options.get("tolerance_mm"),
            progress=progress,
            feedrates=options.get("feedrates", True),
            max_feed_mm_s=options.get("max_feed_mm_s"),
            timings=stages,
            **({"max_intervals": options["max_intervals"]} if options.get("max_intervals") else {}),
        )
        result.intervals = planned.intervals
        if options.get("strict") and planned.violations:
            first = planned.violations[0]
            raise LimitError(f"{len(planned.violations)} axis-limit violations (--strict), first: {first.describe()}")
        result.timings["plan_s"] = round(time.perf_counter() - clock, 6)
        if "schedule_s" in stages:  # --feed auto: the feed schedule's share of plan_s
            result.timings["schedule_s"] = round(stages["schedule_s"], 6)
        # the report's analysis (the allowable feed per segment, the segment table), made
        # here rather than on first use by a writer so that write_s is the writing
        clock = time.perf_counter()
        if getattr(planned, "feedrates", True):
            _send(Event("stage", index, planned.intervals, planned.intervals, stage="allowable feeds"))
        planned.analysis.segment_feeds
        result.timings["feedrates_s"] = round(time.perf_counter() - clock, 6)
        planned.analysis.segment_table
        planned.analysis.machining_times
        result.timings["analysis_s"] = round(time.perf_counter() - clock, 6)
        stage = "write"
        _send(Event("stage", index, planned.intervals, planned.intervals, stage="writing"))
        clock = time.perf_counter()
        written = write_outputs(
            planned, outdir, stem=stem, formats=tuple(options.get("formats", ("ngc", "csv", "json"))),
            warnings=condense(w.message for w in caught),
        )
        result.timings["write_s"] = round(time.perf_counter() - clock, 6)
        result.outputs = [p.name for p in written]
        result.summary = planned.analysis.summary()
        result.summary.update(_placement_summary(planned, options, ordering))
        result.status = "ok"
    except ReaderError as error:
        if debug:
            raise
        result.status, result.error_kind, result.error = "failed", "input", error_line(path, error)
    except PostprocError as error:
        if debug:
            raise
        result.status, result.error_kind, result.error = "failed", "planning", error_line(path, error)
    except OSError as error:
        if debug:
            raise
        # an unreadable input is bad input; a failed write is a failure of this run
        kind = "input" if stage == "read" else "planning"
        result.status, result.error_kind = "failed", kind
        result.error = error_line(path, error, writing=stage == "write")
    except Exception as error:  # a bug must not take the batch down: isolate and report it
        if debug:
            raise
        where = traceback.extract_tb(error.__traceback__)[-1]
        result.status, result.error_kind = "failed", "internal"
        result.error = (
            f"{path}: internal error while {_GERUND[stage]}: {type(error).__name__}: {' '.join(str(error).split())} "
            f"({Path(where.filename).name}:{where.lineno}; rerun with --debug for the traceback)"
        )
    result.timings["total_s"] = round(time.perf_counter() - start, 6)
    return result


# ----------------------------------------------------------------------------- batch


def worker_count(jobs: int | None, files: int) -> int:
    """Worker processes ``run_batch`` uses for ``files`` inputs (1: it runs them in-process)."""
    return min(jobs or os.cpu_count() or 1, max(1, files))


def run_batch(
    paths: Sequence,
    machine,
    outdir,
    *,
    feed_mm_s: float | str | None = None,
    feedrates: bool = True,
    max_feed_mm_s: float | None = None,
    tolerance_mm: float | None = None,
    fit_tolerance_mm: float | None = None,
    rotate_deg: float | None = None,
    keep_order: bool = False,
    direction: str = "keep",
    strict: bool = False,
    gcode_interpreter: str = "auto",
    recover: bool = False,
    max_intervals: int | None = None,
    formats: Sequence[str] = ("ngc", "csv", "json"),
    jobs: int | None = None,
    fail_fast: bool = False,
    on_event: Callable[[Event], None] | None = None,
    debug: bool = False,
    batch_file: str | None = BATCH_FILE,
) -> BatchResult:
    """Convert every part in ``paths`` on ``machine`` into ``outdir``.

    paths : part files (.dxf or G-code); each is handled in isolation
    machine : a Machine (``postproc.load_machine``)
    formats : outputs per part, from ``postproc.writers.FORMATS``
    jobs : worker processes; None = CPU count; 1 (or one input) runs in this process
    fail_fast : after the first failure start no further file (running ones finish);
        the files not started are recorded as ``skipped``
    on_event : progress callback, called in this process (see :class:`Event`)
    debug : let exceptions propagate (in-process only, for tracebacks)
    batch_file : name of the batch record in ``outdir``, None for none
    gcode_interpreter, recover : reader options (``postproc.read``: G-code front end, DXF
        recovery of guessed values)
    max_intervals : the planner's interval limit (``postproc.plan``), None for its default
    rotate_deg : rotate every part about its origin first (``postproc.placement``; the
        table centre is the machine's ``table_center_mm``: see ``placement.placed``)
    keep_order, direction : contour order and direction (``postproc.ordering``)
    """
    from .writers import FORMATS, atomic_open

    unknown = [f for f in formats if f not in FORMATS]
    if unknown:
        raise ValueError(f"output format must be one of {', '.join(FORMATS)}; got {', '.join(unknown)}")
    if jobs is not None and jobs < 1:
        raise ValueError(f"jobs must be >= 1, got {jobs}")
    from .ordering import DIRECTIONS

    if direction not in DIRECTIONS:
        raise ValueError(f"direction must be one of {', '.join(DIRECTIONS)}; got {direction!r}")
    paths = [str(p) for p in paths]
    stems = assign_stems(paths)
    outdir = Path(outdir)
    options = {
        "feed_mm_s": feed_mm_s,
        "feedrates": feedrates,
        "max_feed_mm_s": max_feed_mm_s,
        "tolerance_mm": tolerance_mm,
        "fit_tolerance_mm": fit_tolerance_mm,
        "rotate_deg": rotate_deg,
        "keep_order": keep_order,
        "direction": direction,
        "strict": strict,
        "formats": tuple(formats),
        "reader": {"gcode_interpreter": gcode_interpreter, "recover": recover},
        "max_intervals": max_intervals,
    }
    results = [FileResult(input=p, stem=s) for p, s in zip(paths, stems)]
    workers = worker_count(jobs, len(paths))
    callback = on_event or (lambda event: None)
    start = time.perf_counter()
    if workers == 1 or debug:
        workers = 1
        _run_in_process(paths, stems, machine, str(outdir), options, debug, fail_fast, results, callback)
    else:
        _run_in_pool(paths, stems, machine, str(outdir), options, workers, fail_fast, results, callback)
    batch = BatchResult(results, machine.name, str(outdir), workers, time.perf_counter() - start)
    if batch_file:
        target = outdir / batch_file
        with atomic_open(target) as handle:
            json.dump(batch.to_dict(), handle, indent=2, allow_nan=False)
            handle.write("\n")
        batch.batch_file = str(target)
    return batch


def _run_in_process(paths, stems, machine, outdir, options, debug, fail_fast, results, callback) -> None:
    global _emit
    previous, _emit = _emit, callback
    try:
        for index, (path, stem) in enumerate(zip(paths, stems)):
            result = _process(index, path, stem, machine, outdir, options, debug)
            results[index] = result
            callback(Event("finished", index, result.intervals or 0, result.intervals or 0, result))
            if fail_fast and result.status == "failed":
                break
    finally:
        _emit = previous


def _run_in_pool(paths, stems, machine, outdir, options, workers, fail_fast, results, callback) -> None:
    import multiprocessing
    import queue as queue_module
    from concurrent.futures.process import BrokenProcessPool

    # forkserver: workers are forked from a clean server that has imported postproc once,
    # not from this (possibly threaded) process; cheap starts, no fork-with-threads hazards
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(["postproc.batch", "postproc.pipeline", "postproc.readers", "postproc.writers"])
    events = context.Queue()

    flushed: set[int] = set()  # files whose every event has arrived
    ready: dict[int, FileResult] = {}  # files done, their "finished" held until then

    def drain() -> None:
        while True:
            try:
                item = events.get_nowait()
            except queue_module.Empty:
                return
            if isinstance(item, tuple) and item[0] == _FLUSHED:
                flushed.add(item[1])
            else:
                callback(item)

    def finish(every: bool = False) -> None:
        for index in sorted(ready):
            if every or index in flushed:
                result = ready.pop(index)
                callback(Event("finished", index, result.intervals or 0, result.intervals or 0, result))

    with ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_init_worker, initargs=(events,)) as pool:
        futures = {
            pool.submit(_pooled, i, p, s, machine, outdir, options, False): i for i, (p, s) in enumerate(zip(paths, stems))
        }
        pending = set(futures)
        stop = False
        try:
            while pending:
                done, pending = wait(pending, timeout=0.1, return_when=FIRST_COMPLETED)
                drain()
                for future in sorted(done, key=futures.get):
                    index = futures[future]
                    if future.cancelled():
                        continue
                    try:
                        result = future.result()
                    except BrokenProcessPool as error:
                        result = FileResult(
                            paths[index], stems[index], "failed", "internal",
                            f"{paths[index]}: internal error: a worker process died ({error})",
                        )
                        flushed.add(index)  # its worker is gone: nothing more will come
                    results[index] = result
                    ready[index] = result
                    if fail_fast and result.status == "failed" and not stop:
                        stop = True
                        for other in pending:
                            other.cancel()
                finish()
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            raise
    drain()  # the workers have exited: their queues are flushed
    finish(every=True)
