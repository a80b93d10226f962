"""postproc.limits finds a contour's violations on arrays; here against the per-sample loop
it replaced (copied as it was), on random motions with thousands of violations of every
kind, on every bundled machine and on one with jerk limits: the same list, bit for bit."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import postproc
from postproc.limits import check_limits
from postproc.records import Violation
from postproc.sampling import blocks


def check_limits_per_sample(machine, index: int, joints: np.ndarray, period_s: float) -> list[Violation]:
    """``check_limits`` as it was: one violation at a time, converted one by one."""
    names = machine.joint_names
    found = {(name, kind): [] for name in names for kind in ("velocity", "acceleration", "travel")}
    n = len(joints) - 1
    zero = np.zeros((1, joints.shape[1]))
    for lo, hi in blocks(n + 1):
        first, last = max(lo - 1, 0), min(hi, n)
        velocity = np.diff(joints[first : last + 1], axis=0) / period_s
        padded = np.vstack([zero] * (lo == 0) + [velocity] + [zero] * (hi == n + 1))
        acceleration = np.diff(padded, axis=0) / period_s
        own = velocity[lo - first :]
        for j, name in enumerate(names):
            axis = machine.axes[name]
            checks = [("velocity", np.abs(own[:, j]), axis.max_velocity),
                      ("acceleration", np.abs(acceleration[:, j]), axis.max_acceleration)]
            for kind, value, limit in checks:
                for k in np.flatnonzero(value > limit * (1.0 + 1e-12)):
                    found[name, kind].append((lo + int(k), value[k], limit))
            if axis.travel is not None:
                low, high = axis.travel
                if machine.kinematics == "polar" and name == "X":
                    low = max(low, 0.0)
                pos = joints[lo:hi, j]
                for k in np.flatnonzero((pos < low) | (pos > high)):
                    found[name, "travel"].append((lo + int(k), pos[k], low if pos[k] < low else high))
    jerky = [j for j, name in enumerate(names) if getattr(machine.axes[name], "max_jerk", None) is not None]
    if jerky and n > 0:
        velocity = np.diff(joints[:, jerky], axis=0) / period_s
        rest = np.zeros((1, len(jerky)))
        acceleration = np.diff(np.vstack([rest, velocity, rest]), axis=0) / period_s
        jerk = np.abs(np.diff(np.vstack([rest, acceleration, rest]), axis=0) / period_s)
        for c, j in enumerate(jerky):
            name = names[j]
            limit = machine.axes[name].max_jerk
            for k in np.flatnonzero(jerk[:, c] > limit * (1.0 + 1e-12)):
                found.setdefault((name, "jerk"), []).append((min(int(k), n), jerk[k, c], limit))
    out: list[Violation] = []
    for name in names:
        axis = machine.axes[name]
        unit = axis.unit
        shown = {"velocity": f"{unit}/s", "acceleration": f"{unit}/s^2", "jerk": f"{unit}/s^3", "travel": unit}
        for kind in ("velocity", "acceleration", "jerk", "travel"):
            for k, value, bound in found.get((name, kind), ()):
                out.append(Violation(name, kind, index, k, float(axis.to_display(value)), float(axis.to_display(bound)), shown[kind]))
    return out


def with_jerk(machine):
    axes = {name: dataclasses.replace(axis, max_jerk=axis.max_acceleration * 40.0) for name, axis in machine.axes.items()}
    return dataclasses.replace(machine, axes=axes)


def as_tuples(violations):
    return [(v.axis, v.kind, v.contour, v.sample, v.value.hex(), v.limit.hex(), v.unit, type(v.sample), type(v.value))
            for v in violations]


@pytest.mark.parametrize("name", ["cartesian", "polar", "redundant"])
@pytest.mark.parametrize("jerk", [False, True])
def test_violations_on_arrays_are_the_per_sample_loop(name, jerk, monkeypatch):
    monkeypatch.setattr("postproc.sampling.PLAN_CHUNK", 1_000)
    machine = postproc.load_machine(name)
    if jerk:
        machine = with_jerk(machine)
    period = machine.sampling_period_s
    rng = np.random.default_rng(len(name) + jerk)
    for n in (0, 1, 5, 5_000):  # with PLAN_CHUNK at 1 000: several blocks
        steps = rng.normal(size=(n + 1, len(machine.joint_names))) * rng.choice([1e-4, 0.02, 2.0], size=(n + 1, 1))
        joints = np.cumsum(steps, axis=0)
        joints[::97] += 40.0  # beyond every travel now and then
        found = check_limits(machine, 4, joints, period)
        assert as_tuples(found) == as_tuples(check_limits_per_sample(machine, 4, joints, period))
        if n == 5_000:
            kinds = {(v.axis, v.kind) for v in found}
            assert len(found) > 300 and {kind for _, kind in kinds} >= {"velocity", "acceleration", "travel"} | ({"jerk"} if jerk else set())
            assert all(type(v.sample) is int and type(v.value) is float and math.isfinite(v.limit) for v in found)
