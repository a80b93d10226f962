"""Axis-limit checks (postproc.limits): velocity, acceleration from rest and travel, in
display units, against hand-computed joint motions."""

from __future__ import annotations

import math

import numpy as np

import postproc
from postproc.limits import check_limits
from postproc.records import Violation

POLAR = postproc.load_machine("polar")  # X 300 mm/s, 9810 mm/s², travel [-25, 25]; C 3600 deg/s, 36000 deg/s²
T = POLAR.sampling_period_s


def test_a_motion_within_every_limit_has_no_violation():
    # X moves 0.001 mm per period (0.2 mm/s), from rest: acceleration 0.2 / T = 40 mm/s²
    joints = np.column_stack([1.0 + 0.001 * np.arange(11), np.zeros(11)])
    assert check_limits(POLAR, 0, joints, T) == []


def test_velocity_acceleration_and_travel_violations_in_display_units():
    # C jumps by 30 deg in one period: 6000 deg/s > 3600; from rest, 6000 / T = 1.2e6 deg/s² up and down
    c = np.radians([0.0, 0.0, 30.0, 30.0])
    x = np.array([1.0, 1.0, 1.0, 26.0])  # the last sample beyond the 25 mm travel, after a 5000 mm/s move
    found = check_limits(POLAR, 3, np.column_stack([x, c]), T)
    assert all(isinstance(v, Violation) and v.contour == 3 for v in found)
    by_kind = {(v.axis, v.kind, v.sample): v for v in found}
    x_velocity = by_kind["X", "velocity", 2]
    assert math.isclose(x_velocity.value, 25.0 / T) and x_velocity.limit == 300.0 and x_velocity.unit == "mm/s"
    c_velocity = by_kind["C", "velocity", 1]
    assert math.isclose(c_velocity.value, 30.0 / T, rel_tol=1e-12) and math.isclose(c_velocity.limit, 3600.0)
    assert c_velocity.unit == "deg/s"
    c_accel = [v for v in found if (v.axis, v.kind) == ("C", "acceleration")]
    assert [v.sample for v in c_accel] == [1, 2]
    assert all(math.isclose(v.value, 30.0 / T / T, rel_tol=1e-12) and v.unit == "deg/s^2" for v in c_accel)
    travel = by_kind["X", "travel", 3]
    assert (travel.value, travel.limit, travel.unit) == (26.0, 25.0, "mm")
    # joint by joint, then velocity, acceleration, travel, then sample
    order = [(v.axis, v.kind) for v in found]
    assert order == sorted(order, key=lambda key: (("X", "C").index(key[0]), ("velocity", "acceleration", "travel").index(key[1])))
    assert "C velocity 6000 deg/s exceeds 3600 deg/s" in c_velocity.describe()


def test_polar_radius_below_zero_is_a_travel_violation():
    joints = np.column_stack([np.array([0.001, 0.0005, -0.0005]), np.zeros(3)])
    found = [v for v in check_limits(POLAR, 0, joints, T) if v.kind == "travel"]
    assert [(v.sample, v.limit) for v in found] == [(2, 0.0)]
