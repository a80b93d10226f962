"""The HAL stream (``--stream hal``): the planned joints at the servo period, linear within
each sampling period; played through halstreamer on a HAL servo thread and sampled back, sample
for sample."""

from pathlib import Path

import numpy as np
import pytest

import postproc
from postproc.cli import main
from postproc.linuxcnc import config
from postproc.writers.hal import stream_chunks, stream_rows, stream_text_chunks

SAMPLE = Path(__file__).resolve().parents[2] / "samples" / "watch_plate.dxf"
MACHINES = ["cartesian", "polar", "redundant"]
_PLANS: dict = {}


def planned(name: str):
    if name not in _PLANS:
        _PLANS[name] = postproc.plan(postproc.read(SAMPLE), postproc.load_machine(name), feedrates=False)
    return _PLANS[name]


def _display(plan, joints):
    return np.column_stack([np.degrees(joints[:, j]) if plan.machine.axes[n].rotary else joints[:, j]
                            for j, n in enumerate(plan.joint_names)])


def _cut_rows(plan):
    """Per contour, (first row index of its cut, its cut rows) from the stream's pieces: after
    the start row, each contour is move, plunge, its cut chunks, retract."""
    pieces = [len(c) for c in stream_chunks(plan)]
    index, at, out = 1, 1, []
    for cp in plan.contours:
        at += 2
        index += pieces[at - 2] + pieces[at - 1]
        chunks = sum(1 for lo, hi in postproc.pipeline.blocks(cp.intervals, 4096) if hi > lo)
        length = sum(pieces[at : at + chunks])
        out.append((index, length))
        index += length + pieces[at + chunks]
        at += chunks + 1
    return out


@pytest.mark.parametrize("name", MACHINES)
def test_stream_is_the_plan_linear_within_each_period(name):
    plan = planned(name)
    rows = stream_rows(plan)
    n = config.SERVO_CYCLES_PER_PERIOD
    servo = plan.period_s / n
    z_at = config.coordinates(plan.machine).index("Z")
    joints_cols = [j for j in range(rows.shape[1]) if j != z_at]
    for cp, (start, length) in zip(plan.contours, _cut_rows(plan)):
        assert length == cp.intervals * n
        cut = rows[start - 1 : start + length]  # the row before the cut is its start (at depth)
        assert np.all(cut[:, z_at] == cp.contour.z_mm)
        # every n-th row is the planned sample, exactly
        np.testing.assert_array_equal(cut[::n][:, joints_cols], _display(plan, cp.joints))
        # constant joint velocity within each period: the plan's
        velocity = np.diff(cut[:, joints_cols], axis=0) / servo
        expected = np.repeat(_display(plan, np.diff(cp.joints, axis=0) / plan.period_s), n, axis=0)
        np.testing.assert_allclose(velocity, expected, rtol=1e-6, atol=1e-6)
    # the moves between contours start and end at rest within the axes' limits
    from postproc.writers.hal import _limits

    vmax, amax = _limits(plan)
    v = np.diff(rows, axis=0) / servo
    assert np.all(np.abs(v[:, z_at]) <= vmax[z_at] * (1 + 1e-9))
    cut_mask = np.zeros(len(rows) - 1, dtype=bool)
    for start, length in _cut_rows(plan):
        cut_mask[start - 1 : start - 1 + length] = True
    a = np.diff(v, axis=0) / servo
    moves = ~(cut_mask[1:] | cut_mask[:-1])
    assert np.all(np.abs(a[moves]) <= amax * (1 + 1e-9))


def test_stream_text_has_the_rows_and_their_numbers():
    plan = planned("polar")
    text = "".join(stream_text_chunks(plan))
    values = np.loadtxt(text.splitlines())
    rows = stream_rows(plan)
    np.testing.assert_array_equal(values[:, -1], np.arange(1, len(rows) + 1))
    np.testing.assert_allclose(values[:, :-1], rows, rtol=0, atol=5.1e-11)


def test_cli_writes_the_stream_and_its_hal_file(tmp_path):
    with pytest.raises(SystemExit) as done:
        main([str(SAMPLE), "-m", "cartesian", "-o", str(tmp_path), "--stream", "hal", "--no-feedrates", "-q", "-j", "1", "--keep-order"])
    assert done.value.code == 0
    hal = (tmp_path / "watch_plate.stream.hal").read_text()
    assert "loadrt streamer depth=8192 cfg=fffs" in hal and "halstreamer -c 0 watch_plate.stream.txt" in hal
    assert "setp streamer.0.enable FALSE" in hal
    assert (tmp_path / "watch_plate.stream.txt").read_text().count("\n") == len(stream_rows(planned("cartesian")))
    with pytest.raises(SystemExit) as done:
        main([str(SAMPLE), "-m", "cartesian", "-o", str(tmp_path), "--stream", "csv", "-q"])
    assert done.value.code == 2


@pytest.mark.parametrize("name", MACHINES)
def test_halstreamer_plays_the_plan_sample_for_sample(linuxcnc, name):
    """Every row reaches the servo thread, in order, once, with the stream's values (to the
    sampler's 1e-9 print resolution): the planned joints at every n-th servo cycle."""
    from postproc.linuxcnc.stream import play_stream

    plan = planned(name)
    sampled = play_stream(plan)
    rows = stream_rows(plan)
    np.testing.assert_array_equal(sampled[:, -1], np.arange(1, len(rows) + 1))
    np.testing.assert_allclose(sampled[:, :-1], rows, rtol=0, atol=6e-10)
    n = config.SERVO_CYCLES_PER_PERIOD
    z_at = config.coordinates(plan.machine).index("Z")
    cols = [j for j in range(rows.shape[1]) if j != z_at]
    for cp, (start, _) in zip(plan.contours, _cut_rows(plan)):
        knots = sampled[start - 1 : start - 1 + cp.intervals * n + 1 : n][:, cols]
        np.testing.assert_allclose(knots, _display(plan, cp.joints), rtol=0, atol=6e-10)
