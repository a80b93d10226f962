"""The harness's measurements on synthetic runs (no LinuxCNC needed): forward kinematics,
distances, block times, the program's block lines, the ini limits."""

import configparser
import math
from pathlib import Path

import numpy as np
import pytest

import postproc
from postproc.linuxcnc import config
from postproc.linuxcnc.measure import block_lines, block_times, distance_to_polyline, forward, measure
from postproc.linuxcnc.run import Samples, _adapt_user_ini
from postproc.writers.gcode import program_chunks

PART = "G21 G90\nG0 X0.5 Y0.2\nG1 Z-0.05 F60\nG1 X1.0 Y0.2 F600\nG3 X1.2 Y0.4 I0 J0.2\nG1 X1.2 Y0.9\nM2\n"


@pytest.fixture(scope="module", params=["cartesian", "polar", "redundant"])
def planned(request, tmp_path_factory):
    path = tmp_path_factory.mktemp("part") / "part.ngc"
    path.write_text(PART)
    plan = postproc.plan(postproc.read(path), postproc.load_machine(request.param), feed_mm_s=10, feedrates=False)
    return plan, "".join(program_chunks(plan, "part"))


def _display(plan, joints):
    return np.column_stack([np.degrees(joints[:, j]) if plan.machine.axes[n].rotary else joints[:, j]
                            for j, n in enumerate(plan.joint_names)])


def test_forward_kinematics_inverts_the_plan(planned):
    plan, _ = planned
    for cp in plan.contours:
        np.testing.assert_allclose(forward(plan.machine, _display(plan, cp.joints)), cp.points_mm, rtol=0, atol=1e-12)


def test_block_lines_are_the_planned_blocks(planned):
    plan, program = planned
    lines = program.splitlines()
    runs = block_lines(program)
    assert [len(r) for r in runs] == [cp.intervals for cp in plan.contours]
    for cp, run in zip(plan.contours, runs):
        last = lines[run[-1] - 1].split()
        assert all(lines[n - 1].startswith("G1 ") and " Z" not in lines[n - 1] for n in run)
        # the last block ends at the last planned sample (C in degrees)
        words = {w[0]: float(w[1:]) for w in last[1:-1]}
        np.testing.assert_allclose([words[n] for n in plan.joint_names], _display(plan, cp.joints[-1:])[0], atol=1e-6)


def test_distance_to_polyline_matches_brute_force():
    rng = np.random.default_rng(3)
    vertices = np.cumsum(rng.normal(size=(60, 2)), axis=0)
    points = vertices[rng.integers(0, 60, 300)] + rng.normal(scale=0.2, size=(300, 2))
    a, b = vertices[:-1], vertices[1:]
    d = b - a
    t = np.clip(np.einsum("mkj,kj->mk", points[:, None] - a, d) / np.einsum("kj,kj->k", d, d), 0, 1)
    brute = np.hypot(*(points[:, None] - (a + t[..., None] * d)).transpose(2, 0, 1)).min(axis=1)
    np.testing.assert_allclose(distance_to_polyline(points, vertices), brute, rtol=0, atol=1e-12)


def _synthetic(plan, delay_cycles: float, slow_block: int, slow_factor: float, n: int = 5):
    """Servo samples of the plan's first contour: at rest for a while, then the planned joints
    linearly interpolated at n cycles per block, starting ``delay_cycles`` after sample 0 of the
    motion, with block ``slow_block`` taking ``slow_factor`` times T."""
    cp = plan.contours[0]
    durations = np.full(cp.intervals, float(n))
    durations[slow_block] *= slow_factor
    knots = 10 + delay_cycles + np.concatenate([[0.0], np.cumsum(durations)])
    t = np.arange(int(knots[-1]) + 15, dtype=float)
    joints = _display(plan, cp.joints)
    rows = np.column_stack([np.interp(t, knots, joints[:, j]) for j in range(joints.shape[1])])
    return cp, knots, rows


def test_block_times_recover_durations_and_a_slow_block(planned):
    plan, _ = planned
    cp, knots, rows = _synthetic(plan, delay_cycles=0.0, slow_block=3, slow_factor=1.6)
    xy = forward(plan.machine, rows)
    times = block_times(xy, cp.points_mm, 10, len(xy))
    np.testing.assert_allclose(times, knots, rtol=0, atol=1e-6)


def test_measure_on_a_synthetic_exact_run(planned):
    """A run that follows the plan exactly (joints interpolated at the servo rate) measures
    as planned: every block T, no position error, the error as cut within the planned one,
    no XY motion off depth."""
    plan, program = planned
    n = config.SERVO_CYCLES_PER_PERIOD
    servo = plan.machine.sampling_period_s / n
    letters = config.coordinates(plan.machine)
    numbers = block_lines(program)
    rows, line = [], []
    safe = max(cp.contour.z_mm for cp in plan.contours) + plan.clearance_mm
    for cp, run in zip(plan.contours, numbers):
        joints = _display(plan, cp.joints)
        t = np.arange(cp.intervals * n + 1) / n
        path = np.column_stack([np.interp(t, np.arange(cp.intervals + 1), joints[:, j]) for j in range(joints.shape[1])])
        for z, block in ((safe, run[0] - 4), (cp.contour.z_mm, run[0] - 2)):  # above, then plunged
            rows += [(path[0], z)] * 10
            line += [block] * 10
        rows += [(p, cp.contour.z_mm) for p in path]
        line += [run[0]] + [run[min(int((i - 1) // n), cp.intervals - 1)] for i in range(1, len(path))]
        rows += [(path[-1], safe)] * 10
        line += [run[-1] + 3] * 10
    full = np.array([[*p[: letters.index("Z")], z, *p[letters.index("Z"):]] for p, z in rows])
    samples = Samples(full, np.array(line), np.zeros(len(line)), servo, letters)
    result = measure(plan, program, samples)
    assert result["blocks_off_period"] == 0
    assert result["block_time_max_s"] == pytest.approx(plan.machine.sampling_period_s, abs=1e-9)
    assert result["position_error_max_mm"] < 1e-9
    assert result["blocks_over_error"] == 0
    assert result["executed_error_max_mm"] <= result["planned_error_max_mm"] + 1e-9
    assert result["xy_travel_off_depth_mm"] == 0.0


def test_ini_limits_are_the_machine_limits():
    for name in ("cartesian", "polar", "redundant"):
        machine = postproc.load_machine(name)
        ini = configparser.ConfigParser(strict=False, inline_comment_prefixes=("#",))
        ini.read_string(config.ini_text(machine))
        letters = config.coordinates(machine)
        assert ini["KINS"]["KINEMATICS"] == f"trivkins coordinates={letters}"
        assert int(ini["KINS"]["JOINTS"]) == len(letters)
        assert int(ini["EMCMOT"]["SERVO_PERIOD"]) * config.SERVO_CYCLES_PER_PERIOD == round(machine.sampling_period_s * 1e9)
        for joint, letter in enumerate(letters):
            if letter == "Z":
                continue
            axis = machine.axes[letter]
            scale = 180 / math.pi if axis.rotary else 1.0
            for section in (f"AXIS_{letter}", f"JOINT_{joint}"):
                assert float(ini[section]["MAX_VELOCITY"]) == pytest.approx(axis.max_velocity * scale, rel=1e-12)
                assert float(ini[section]["MAX_ACCELERATION"]) == pytest.approx(axis.max_acceleration * scale, rel=1e-12)
            assert ini[f"JOINT_{joint}"]["TYPE"] == ("ANGULAR" if axis.rotary else "LINEAR")


SAMPLE_INI = Path("/usr/share/doc/linuxcnc/examples/sample-configs/sim/axis/axis_mm.ini")


@pytest.mark.skipif(not SAMPLE_INI.exists(), reason="LinuxCNC's sample configs are not installed")
def test_a_users_ini_gets_the_harness_display_and_sampler():
    text, letters = _adapt_user_ini(SAMPLE_INI.read_text(), SAMPLE_INI.parent)
    assert letters == "XYZ"
    ini = configparser.ConfigParser(strict=False, interpolation=None)
    ini.read_string(text)
    assert ini["DISPLAY"]["DISPLAY"] == "./postproc-ui.py"
    assert "HALFILE = postproc-sampler.hal" in text
    assert "PARAMETER_FILE = postproc.var" in text and "TOOL_TABLE = postproc.tbl" in text
    assert "HALFILE = core_sim.hal" in text  # not beside the ini: LinuxCNC finds it in hallib


def test_linuxcnc_ini_command_prints_the_limits(capsys):
    from postproc.cli import main

    with pytest.raises(SystemExit) as done:
        main(["linuxcnc-ini", "redundant"])
    assert done.value.code in (0, None)
    text = capsys.readouterr().out
    ini = configparser.ConfigParser(strict=False, inline_comment_prefixes=("#",))
    ini.read_string(text)
    assert int(ini["EMCMOT"]["SERVO_PERIOD"]) == 125000  # T / 40 for T = 5 ms
    assert ini["KINS"]["KINEMATICS"] == "trivkins coordinates=XYZC"
    assert float(ini["JOINT_3"]["MAX_ACCELERATION"]) == pytest.approx(36000.0)
    with pytest.raises(SystemExit) as done:
        main(["linuxcnc-ini", "no-such-machine"])
    assert done.value.code == 2
