"""The machine schema as one field table: the key lists, the documented schema and the
optional per-axis ``max_jerk``."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from postproc.errors import MachineError
from postproc.machine import AXIS_FIELDS, TOP_FIELDS, load_machine, parse_machine, schema_markdown

ROOT = Path(__file__).resolve().parents[1]

BASE = """\
name: jerk-xc
kinematics: polar
sampling_period_ms: 5
default_feed_mm_s: 10
max_feed_mm_s: 50
chord_tolerance_mm: 0.0001
axes:
  X: {travel_mm: [-25, 25], max_velocity_mm_s: 300, max_acceleration_mm_s2: 9810XJ}
  C: {max_velocity_deg_s: 3600, max_acceleration_deg_s2: 36000CJ}
"""


def _text(x_jerk: str = "", c_jerk: str = "") -> str:
    return BASE.replace("XJ", x_jerk).replace("CJ", c_jerk)


def test_schema_doc_is_the_rendered_table():
    assert (ROOT / "docs" / "machine-schema.md").read_text(encoding="utf-8") == schema_markdown()


def test_rendered_schema_names_every_key_once():
    text = schema_markdown()
    for spec in TOP_FIELDS:
        assert text.count(f"| `{spec.key}` |") == 1, spec.key
    for f in AXIS_FIELDS:
        assert f"| `{f.linear_key}` | `{f.rotary_key}` |" in text
    assert "max_jerk_mm_s3" in text and "max_jerk_deg_s3" in text


def test_error_messages_list_the_table_keys():
    with pytest.raises(MachineError) as info:
        parse_machine(BASE.replace("XJ", "").replace("CJ", "") + "spindle: 1\n", "m.yaml")
    assert str(info.value) == (
        "m.yaml:10: spindle: unknown key; allowed keys: name, kinematics, sampling_period_ms, default_feed_mm_s, "
        "max_feed_mm_s, chord_tolerance_mm, table_center_mm, redundancy, axes, output"
    )


def test_max_jerk_absent_is_none_and_the_machine_is_unchanged():
    machine = parse_machine(_text())
    assert machine.axes["X"].max_jerk is None and machine.axes["C"].max_jerk is None
    for name in ("cartesian", "polar", "redundant"):  # the bundled files state none
        assert all(axis.max_jerk is None for axis in load_machine(name).axes.values())


def test_max_jerk_in_internal_units():
    machine = parse_machine(_text(", max_jerk_mm_s3: 2500000", ", max_jerk_deg_s3: 18000000.0"))
    assert machine.axes["X"].max_jerk == 2.5e6  # mm/s³
    assert machine.axes["C"].max_jerk == math.radians(1.8e7)  # rad/s³
    assert machine.axes["C"].to_display(machine.axes["C"].max_jerk) == pytest.approx(1.8e7, rel=1e-15)


@pytest.mark.parametrize(
    "x_jerk, c_jerk, message",
    [
        (", max_jerk_mm_s3: 0", "", "m.yaml:8: axes.X.max_jerk_mm_s3: must be a finite number > 0; got 0"),
        (", max_jerk_mm_s3: -1", "", "m.yaml:8: axes.X.max_jerk_mm_s3: must be a finite number > 0; got -1"),
        (", max_jerk_mm_s3: .inf", "", "m.yaml:8: axes.X.max_jerk_mm_s3: must be a finite number > 0; got inf"),
        (", max_jerk_mm_s3: fast", "", "m.yaml:8: axes.X.max_jerk_mm_s3: must be a finite number > 0; got 'fast'"),
        ("", ", max_jerk_deg_s3: .nan", "m.yaml:9: axes.C.max_jerk_deg_s3: must be a finite number > 0; got nan"),
        (", max_jerk_deg_s3: 5", "",
         "m.yaml:8: axes.X.max_jerk_deg_s3: X is a linear axis: use max_jerk_mm_s3 (mm), not max_jerk_deg_s3"),
        ("", ", max_jerk_mm_s3: 5",
         "m.yaml:9: axes.C.max_jerk_mm_s3: C is a rotary axis: use max_jerk_deg_s3 (deg), not max_jerk_mm_s3"),
    ],
)
def test_max_jerk_errors(x_jerk, c_jerk, message):
    with pytest.raises(MachineError, match="^" + re.escape(message) + "$"):
        parse_machine(_text(x_jerk, c_jerk), "m.yaml")


def test_unknown_axis_key_lists_the_limits_every_file_has():
    # the message is pinned by the corpus (tests/corpus/expected.json): max_jerk is accepted, not listed
    with pytest.raises(MachineError) as info:
        parse_machine(_text(", jerk: 1"), "m.yaml")
    assert str(info.value) == (
        "m.yaml:8: axes.X.jerk: unknown key; allowed keys: travel_mm, max_velocity_mm_s, max_acceleration_mm_s2"
    )
