"""The bundled part executed in LinuxCNC's own (simulated) motion controller, sampled every
servo period and measured against the plan (postproc.linuxcnc; docs/linuxcnc.md)."""

from pathlib import Path

import pytest

import postproc
from postproc.linuxcnc.harness import execute_plan

SAMPLE = Path(__file__).resolve().parents[2] / "samples" / "watch_plate.dxf"
_RUNS: dict = {}


def run(machine_name: str):
    """(plan, measurements) of the sample at the machine's default feed, run once per session."""
    if machine_name not in _RUNS:
        plan = postproc.plan(postproc.read(SAMPLE), postproc.load_machine(machine_name), feedrates=False)
        _RUNS[machine_name] = plan, execute_plan(plan)
    return _RUNS[machine_name]


def one_cycle_mm(plan) -> float:
    """How far above depth Z can be in the plunge's last servo cycle, in which LinuxCNC already
    starts the first block (an exact stop ends within a cycle): ½·a_Z·t², t the servo period."""
    from postproc.linuxcnc import config

    return 0.5 * config._limits(plan.machine, "Z")[3] * config.servo_period_s(plan.machine) ** 2


def test_cartesian_program_executes_as_planned(linuxcnc):
    """Every block after a contour's first and before its last takes T within 1 %; nothing is
    cut worse than max(planned error, tolerance) (+ the words' rounding, 1 % of δ); no XY
    motion off depth. The first and last blocks start and end at rest (the constant-feed plan
    jumps to the feed there), so they take longer."""
    plan, result = run("cartesian")
    per_contour = [{k: c[k] for k in ("contour", "interior_blocks_off_period", "blocks_over_error_list", "block_time_max_s")}
                   for c in result["contours"]]
    assert result["blocks"] == plan.intervals == 641
    assert result["interior_blocks_off_period"] == 0, per_contour
    assert result["blocks_off_period"] <= 2 * len(plan.contours)
    assert result["blocks_over_error"] == 0, per_contour
    assert result["xy_off_depth_max_mm"] <= one_cycle_mm(plan)  # 0 in the runs seen
    assert result["deviation_from_plan_max_mm"] < plan.tolerance_mm
    assert result["executed_error_max_mm"] <= result["planned_error_max_mm"] + 0.01 * plan.tolerance_mm
    assert result["executed_time_s"] == pytest.approx(plan.cycle_time_s, rel=0.01)


@pytest.mark.parametrize("machine", ["polar", "redundant"])
def test_joint_space_programs_run_but_blend_late(linuxcnc, machine):
    """The polar and redundant programs run to their end without XY motion off depth, but
    LinuxCNC's planner blends joint-space X/C blocks slower than planned: the figures the docs
    state (the HAL stream is the way to run these machines as planned)."""
    plan, result = run(machine)
    assert result["blocks"] == plan.intervals
    assert result["xy_off_depth_max_mm"] <= one_cycle_mm(plan)
    for c in result["contours"]:
        assert c["executed_time_s"] >= c["planned_time_s"] - plan.period_s
    assert result["interior_blocks_off_period"] > 0.1 * plan.intervals
