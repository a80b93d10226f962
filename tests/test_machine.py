"""Machine definition: bundled machines, name resolution, validation messages."""

from __future__ import annotations

import copy
import math
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import postproc.machine as machine_module
from postproc.errors import MachineError
from postproc.machine import (
    BUNDLED_MACHINES,
    JOINTS,
    Axis,
    Machine,
    bundled_machine_dir,
    load_machine,
    parse_machine,
)

VALID = """\
name: test-xyc
kinematics: redundant
sampling_period_ms: 5
default_feed_mm_s: 10
max_feed_mm_s: 50
chord_tolerance_mm: 0.0001
table_center_mm: [1.5, -2.0]
redundancy: tolerance
axes:
  X: {travel_mm: [-25, 25], max_velocity_mm_s: 100, max_acceleration_mm_s2: 9810}
  Y: {travel_mm: [-20, 30], max_velocity_mm_s: 200, max_acceleration_mm_s2: 19620}
  C:
    travel_deg: [-180, 180]
    max_velocity_deg_s: 3600
    max_acceleration_deg_s2: 360000
output:
  decimals: 4
"""


def write(tmp_path: Path, text: str, name: str = "m.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def edit(text: str, old: str, new: str) -> str:
    """Replace exactly one occurrence of ``old`` in ``text``."""
    assert text.count(old) == 1, old
    return text.replace(old, new)


def where(path: Path, line: int) -> str:
    """Regex prefix ``file:line: `` for a pytest.raises match."""
    return "^" + re.escape(f"{path}:{line}: ")


# --------------------------------------------------------------------------- bundled


def test_bundled_machines_are_listed():
    assert BUNDLED_MACHINES == ("cartesian", "polar", "redundant")


@pytest.mark.parametrize(
    ("stem", "name", "joints"),
    [
        ("cartesian", "cartesian-xy", ("X", "Y")),
        ("polar", "polar-xc", ("X", "C")),
        ("redundant", "redundant-xyc", ("X", "Y", "C")),
    ],
)
def test_bundled_machine_loads_in_internal_units(stem, name, joints):
    m = load_machine(stem)
    assert isinstance(m, Machine)
    assert m.name == name
    assert m.kinematics == stem
    assert m.joint_names == joints == JOINTS[stem]
    assert tuple(m.axes) == joints
    assert m.sampling_period_s == pytest.approx(0.005, abs=1e-15)
    assert m.default_feed_mm_s == 10.0
    assert m.max_feed_mm_s == 50.0
    assert m.chord_tolerance_mm == pytest.approx(1e-4, abs=1e-18)
    np.testing.assert_array_equal(m.table_center_mm, [0.0, 0.0])
    assert m.table_center_mm.shape == (2,) and m.table_center_mm.dtype == np.float64
    assert m.redundancy == "min-error"
    assert m.decimals == 6
    assert m.source is not None and Path(m.source).name == f"{stem}.yaml"
    for axis_name, axis in m.axes.items():
        assert axis.name == axis_name
        if axis_name == "C":
            assert axis.rotary and axis.unit == "deg" and axis.travel is None
            assert axis.max_velocity == pytest.approx(62.83185307, abs=1e-8)  # 3600 deg/s
            assert axis.max_acceleration == pytest.approx(628.3185307, abs=1e-7)  # 36000 deg/s²
        else:
            assert not axis.rotary and axis.unit == "mm"
            assert axis.travel == (-25.0, 25.0)
            assert axis.max_velocity == 300.0
            assert axis.max_acceleration == 9810.0  # 1 g, thesis §3.4


def test_polar_reachable_radius_is_x_travel_clipped_at_zero():
    assert load_machine("polar").radius_range_mm == (0.0, 25.0)
    assert load_machine("redundant").radius_range_mm is None


def test_machine_is_frozen_and_center_read_only():
    m = load_machine("redundant")
    with pytest.raises(AttributeError):
        m.name = "other"  # type: ignore[misc]
    with pytest.raises(ValueError):
        m.table_center_mm[0] = 1.0
    assert m == load_machine("redundant.yaml")
    assert m != load_machine("polar")


def test_vector_views_in_joint_order():
    m = load_machine("redundant")
    np.testing.assert_allclose(m.max_velocities, [300.0, 300.0, math.radians(3600.0)], rtol=1e-15)
    np.testing.assert_allclose(
        m.max_accelerations, [9810.0, 9810.0, math.radians(36000.0)], rtol=1e-15
    )
    bounds = m.travel_bounds
    assert bounds.shape == (3, 2)
    np.testing.assert_array_equal(bounds[:2], [[-25.0, 25.0], [-25.0, 25.0]])
    assert bounds[2, 0] == -math.inf and bounds[2, 1] == math.inf


def test_axis_display_conversions():
    c = Axis("C", True, (-math.pi, math.pi), math.radians(3600.0), 1.0)
    x = Axis("X", False, (-25.0, 25.0), 300.0, 9810.0)
    assert c.to_display(c.max_velocity) == pytest.approx(3600.0, abs=1e-9)
    assert c.from_display(180.0) == pytest.approx(math.pi, abs=1e-15)
    assert c.travel_display == pytest.approx((-180.0, 180.0), abs=1e-12)
    assert x.to_display(1.25) == 1.25 and x.from_display(1.25) == 1.25
    assert x.travel_display == (-25.0, 25.0)
    arr = c.to_display(np.array([[0.0, math.pi / 2]]))
    assert arr.shape == (1, 2)
    np.testing.assert_allclose(arr, [[0.0, 90.0]], atol=1e-12)
    np.testing.assert_allclose(c.from_display(arr), [[0.0, math.pi / 2]], atol=1e-15)
    assert x.to_display(np.array([])).shape == (0,)


# --------------------------------------------------------------------------- resolution


def test_resolution_by_stem_file_name_and_name_field(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # no local file shadows the bundled ones
    by_stem = load_machine("redundant")
    assert load_machine("redundant.yaml") == by_stem
    assert load_machine("redundant-xyc") == by_stem
    assert load_machine(by_stem.source) == by_stem
    assert load_machine(Path(by_stem.source)) == by_stem


def test_resolution_by_path(tmp_path):
    path = write(tmp_path, VALID)
    m = load_machine(path)
    assert m.name == "test-xyc" and m.source == str(path)
    assert load_machine(str(path)) == m


def test_parsed_values_of_a_full_file(tmp_path):
    m = load_machine(write(tmp_path, VALID))
    np.testing.assert_array_equal(m.table_center_mm, [1.5, -2.0])
    assert m.redundancy == "tolerance"
    assert m.decimals == 4
    assert m.axes["Y"].travel == (-20.0, 30.0)
    assert m.axes["Y"].max_acceleration == 19620.0
    assert m.axes["C"].travel == pytest.approx((-math.pi, math.pi), abs=1e-15)
    assert m.axes["C"].max_acceleration == pytest.approx(6283.185307, abs=1e-6)


def test_optional_fields_default(tmp_path):
    text = VALID
    for line in ("table_center_mm: [1.5, -2.0]\n", "redundancy: tolerance\n",
                 "output:\n  decimals: 4\n", "    travel_deg: [-180, 180]\n"):
        text = edit(text, line, "")
    m = load_machine(write(tmp_path, text))
    np.testing.assert_array_equal(m.table_center_mm, [0.0, 0.0])
    assert m.redundancy == "min-error" and m.decimals == 6
    assert m.axes["C"].travel is None


def test_existing_local_file_wins_over_bundled(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    write(tmp_path, VALID, name="redundant.yaml")
    assert load_machine("redundant.yaml").name == "test-xyc"
    assert load_machine("redundant").name == "redundant-xyc"


def test_unknown_name_lists_bundled(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(
        MachineError,
        match=r"^unknown machine 'scara': not a file and not a bundled machine; "
        r"bundled machines: cartesian \(cartesian-xy\), polar \(polar-xc\), "
        r"redundant \(redundant-xyc\)$",
    ):
        load_machine("scara")


def test_bundled_dir_prefers_installed_package(tmp_path, monkeypatch):
    write(tmp_path, VALID, name="only.yaml")
    monkeypatch.setattr(machine_module.resources, "files", lambda package: tmp_path)
    assert bundled_machine_dir() == tmp_path
    assert load_machine("only").name == "test-xyc"


def test_bundled_dir_falls_back_to_source_checkout(monkeypatch):
    def missing(package):
        raise ModuleNotFoundError(package)

    monkeypatch.setattr(machine_module.resources, "files", missing)
    folder = Path(machine_module.__file__).resolve().parent.parent / "machines"
    assert bundled_machine_dir() == folder
    assert load_machine("polar").name == "polar-xc"


def test_bundled_dir_falls_back_when_package_has_no_yaml(tmp_path, monkeypatch):
    monkeypatch.setattr(machine_module.resources, "files", lambda package: tmp_path)
    assert bundled_machine_dir() == Path(machine_module.__file__).resolve().parent.parent / "machines"


# --------------------------------------------------------------------------- file problems


def test_missing_file(tmp_path):
    path = tmp_path / "nope.yaml"
    with pytest.raises(MachineError, match="^" + re.escape(f"{path}: no such machine file") + "$"):
        load_machine(path)


def test_directory(tmp_path):
    with pytest.raises(MachineError, match=re.escape(f"{tmp_path}: is a directory")):
        load_machine(tmp_path)


def test_empty_file(tmp_path):
    path = write(tmp_path, "# only a comment\n")
    with pytest.raises(
        MachineError, match="^" + re.escape(f"{path}: empty machine file; expected a mapping with name")
    ):
        load_machine(path)


def test_not_yaml(tmp_path):
    path = write(tmp_path, "name: a\nkinematics: [polar\n")
    with pytest.raises(MachineError, match=re.escape(f"{path}:") + r"\d+: not valid YAML: "):
        load_machine(path)


def test_control_character(tmp_path):
    path = write(tmp_path, "name: a\nkinematics: \x1f\n")
    with pytest.raises(
        MachineError, match=where(path, 2) + r"not valid YAML: unacceptable character #x001f"
    ):
        load_machine(path)


def test_not_text(tmp_path):
    path = tmp_path / "bin.yaml"
    path.write_bytes(b"name: \xff\xfe\x00")
    with pytest.raises(MachineError, match=re.escape(f"{path}: not a text (UTF-8) file")):
        load_machine(path)


def test_top_level_not_a_mapping(tmp_path):
    path = write(tmp_path, "- 1\n- 2\n")
    with pytest.raises(MachineError, match=where(path, 1) + "machine file: must be a mapping; got \\[1, 2\\]$"):
        load_machine(path)


def test_python_tag_is_rejected_not_executed(tmp_path):
    marker = tmp_path / "pwned"
    path = write(tmp_path, f"name: !!python/object/apply:os.system ['touch {marker}']\n")
    with pytest.raises(
        MachineError,
        match=where(path, 1) + r"YAML tag not allowed .*python/object/apply:os\.system",
    ):
        load_machine(path)
    assert not marker.exists()


def test_custom_tag_is_rejected():
    with pytest.raises(MachineError, match=r"^<string>:2: YAML tag not allowed"):
        parse_machine("name: a\nkinematics: !polar x\n")


def test_duplicate_key(tmp_path):
    path = write(tmp_path, edit(VALID, "max_feed_mm_s: 50\n", "max_feed_mm_s: 50\nname: again\n"))
    with pytest.raises(MachineError, match=where(path, 6) + r"name: duplicate key \(first on line 1\)$"):
        load_machine(path)


# --------------------------------------------------------------------------- schema errors

# (replace old, by new, expected line, expected message after "file:line: ")
SCHEMA_ERRORS = [
    ("kinematics: redundant", "kinematics: scara", 2,
     "kinematics: must be one of cartesian, polar, redundant; got 'scara'"),
    ("kinematics: redundant", "kinematics: 3", 2,
     "kinematics: must be one of cartesian, polar, redundant; got 3"),
    ("name: test-xyc", "name: ''", 1, "name: must be a non-empty string; got ''"),
    ("name: test-xyc", "name: 12", 1, "name: must be a non-empty string; got 12"),
    ("sampling_period_ms: 5", "sampling_period_ms: 0", 3,
     "sampling_period_ms: must be a finite number > 0; got 0"),
    ("sampling_period_ms: 5", "sampling_period_ms: -5", 3,
     "sampling_period_ms: must be a finite number > 0; got -5"),
    ("sampling_period_ms: 5", "sampling_period_ms: true", 3,
     "sampling_period_ms: must be a finite number > 0; got true (a boolean)"),
    ("sampling_period_ms: 5", "sampling_period_ms: '5'", 3,
     "sampling_period_ms: must be a finite number > 0; got '5'"),
    ("sampling_period_ms: 5", "sampling_period_ms: .nan", 3,
     "sampling_period_ms: must be a finite number > 0; got nan"),
    ("sampling_period_ms: 5", "sampling_period_ms:", 3,
     "sampling_period_ms: must be a finite number > 0; got null"),
    ("default_feed_mm_s: 10", "default_feed_mm_s: .inf", 4,
     "default_feed_mm_s: must be a finite number > 0; got inf"),
    ("default_feed_mm_s: 10", "default_feed_mm_s: 60", 4,
     "default_feed_mm_s: must be <= max_feed_mm_s (50); got 60"),
    ("max_feed_mm_s: 50", "max_feed_mm_s: [50]", 5,
     "max_feed_mm_s: must be a finite number > 0; got [50]"),
    ("chord_tolerance_mm: 0.0001", "chord_tolerance_mm: -0.0001", 6,
     "chord_tolerance_mm: must be a finite number > 0; got -0.0001"),
    ("table_center_mm: [1.5, -2.0]", "table_center_mm: [1.5]", 7,
     "table_center_mm: must be a list of 2 finite numbers [x, y] in mm; got [1.5]"),
    ("table_center_mm: [1.5, -2.0]", "table_center_mm: [1.5, .inf]", 7,
     "table_center_mm: must be a list of 2 finite numbers [x, y] in mm; got [1.5, inf]"),
    ("table_center_mm: [1.5, -2.0]", "table_center_mm: [1.5, no]", 7,
     "table_center_mm: must be a list of 2 finite numbers [x, y] in mm; got [1.5, False]"),
    ("table_center_mm: [1.5, -2.0]", "table_center_mm: 0", 7,
     "table_center_mm: must be a list of 2 finite numbers [x, y] in mm; got 0"),
    ("redundancy: tolerance", "redundancy: fastest", 8,
     "redundancy: must be one of min-error, tolerance; got 'fastest'"),
    ("name: test-xyc", "name: test-xyc\nspindle_rpm: 60000", 2,
     "spindle_rpm: unknown key; allowed keys: name, kinematics, sampling_period_ms, "
     "default_feed_mm_s, max_feed_mm_s, chord_tolerance_mm, table_center_mm, redundancy, "
     "axes, output"),
    ("name: test-xyc", "name: test-xyc\n7: seven", 1,
     "machine file: unknown key 7; allowed keys: name, kinematics"),
    ("sampling_period_ms: 5\n", "", 1, "sampling_period_ms: missing required field"),
    ("axes:\n", "axis:\n", 9, "axis: unknown key; allowed keys: name,"),
    ("  decimals: 4", "  decimals: 10", 17, "output.decimals: must be an integer 0..9; got 10"),
    ("  decimals: 4", "  decimals: -1", 17, "output.decimals: must be an integer 0..9; got -1"),
    ("  decimals: 4", "  decimals: 4.0", 17, "output.decimals: must be an integer 0..9; got 4.0"),
    ("  decimals: 4", "  decimals: true", 17,
     "output.decimals: must be an integer 0..9; got true (a boolean)"),
    ("  decimals: 4", "  digits: 4", 17, "output.digits: unknown key; allowed keys: decimals"),
    ("output:\n  decimals: 4", "output: 4", 16, "output: must be a mapping; got 4"),
    # axes
    ("  Y: {travel_mm: [-20, 30], max_velocity_mm_s: 200, max_acceleration_mm_s2: 19620}\n", "", 9,
     "axes: missing axis 'Y' required by kinematics redundant (X, Y, C)"),
    ("  Y: {", "  Z: {", 11, "axes.Z: unknown axis 'Z' for kinematics redundant; expected X, Y, C"),
    ("  X: {travel_mm: [-25, 25],", "  X: {travel_mm: [25, -25],", 10,
     "axes.X.travel_mm: min must be < max; got [25, -25]"),
    ("  X: {travel_mm: [-25, 25],", "  X: {travel_mm: [5, 5],", 10,
     "axes.X.travel_mm: min must be < max; got [5, 5]"),
    ("  X: {travel_mm: [-25, 25],", "  X: {travel_mm: [-25, 25, 30],", 10,
     "axes.X.travel_mm: must be a list of 2 finite numbers [min, max] in mm; got [-25, 25, 30]"),
    ("  X: {travel_mm: [-25, 25],", "  X: {travel_mm: [-25, x],", 10,
     "axes.X.travel_mm: must be a list of 2 finite numbers [min, max] in mm; got [-25, 'x']"),
    ("  X: {travel_mm: [-25, 25], ", "  X: {", 10, "axes.X.travel_mm: missing required field"),
    ("max_velocity_mm_s: 100", "max_velocity_mm_s: 0", 10,
     "axes.X.max_velocity_mm_s: must be a finite number > 0; got 0"),
    ("max_acceleration_mm_s2: 9810", "max_acceleration_mm_s2: false", 10,
     "axes.X.max_acceleration_mm_s2: must be a finite number > 0; got false (a boolean)"),
    ("max_velocity_mm_s: 100", "max_velocity_deg_s: 100", 10,
     "axes.X.max_velocity_deg_s: X is a linear axis: use max_velocity_mm_s (mm), "
     "not max_velocity_deg_s"),
    ("    travel_deg: [-180, 180]", "    travel_mm: [-180, 180]", 13,
     "axes.C.travel_mm: C is a rotary axis: use travel_deg (deg), not travel_mm"),
    ("    max_velocity_deg_s: 3600", "    max_velocity_deg_s: 3600\n    jerk: 1", 15,
     "axes.C.jerk: unknown key; allowed keys: travel_deg, max_velocity_deg_s, "
     "max_acceleration_deg_s2"),
    ("    max_acceleration_deg_s2: 360000\n", "", 12,
     "axes.C.max_acceleration_deg_s2: missing required field"),
    ("    travel_deg: [-180, 180]", "    travel_deg: [180, -180]", 13,
     "axes.C.travel_deg: min must be < max; got [180, -180]"),
    ("    travel_deg: [-180, 180]", "    travel_deg: 360", 13,
     "axes.C.travel_deg: must be a list of 2 finite numbers [min, max] in deg; got 360"),
    ("  C:\n    travel_deg: [-180, 180]\n    max_velocity_deg_s: 3600\n"
     "    max_acceleration_deg_s2: 360000\n", "  C: 5\n", 12, "axes.C: must be a mapping; got 5"),
    ("  C:\n", "  C: 5\n", 13, "not valid YAML: mapping values are not allowed here"),
]


@pytest.mark.parametrize(("old", "new", "line", "message"), SCHEMA_ERRORS)
def test_schema_error_message(tmp_path, old, new, line, message):
    path = write(tmp_path, edit(VALID, old, new))
    with pytest.raises(MachineError, match=where(path, line) + re.escape(message)) as info:
        load_machine(path)
    assert info.value.path == str(path) and info.value.line == line


CARTESIAN = """\
name: c
kinematics: cartesian
sampling_period_ms: 5
default_feed_mm_s: 10
max_feed_mm_s: 50
chord_tolerance_mm: 0.0001
axes:
  X: {travel_mm: [-25, 25], max_velocity_mm_s: 100, max_acceleration_mm_s2: 9810}
  Y: {travel_mm: [-25, 25], max_velocity_mm_s: 100, max_acceleration_mm_s2: 9810}
"""

POLAR = """\
name: p
kinematics: polar
sampling_period_ms: 5
default_feed_mm_s: 10
max_feed_mm_s: 50
chord_tolerance_mm: 0.0001
axes:
  X: {travel_mm: [-25, 25], max_velocity_mm_s: 100, max_acceleration_mm_s2: 9810}
  C: {max_velocity_deg_s: 3600, max_acceleration_deg_s2: 36000}
"""


def test_minimal_cartesian_and_polar_load():
    c = parse_machine(CARTESIAN)
    p = parse_machine(POLAR)
    assert c.joint_names == ("X", "Y") and p.joint_names == ("X", "C")
    assert c.source == "<string>"


@pytest.mark.parametrize(
    ("text", "old", "new", "line", "message"),
    [
        (CARTESIAN, "  Y: {", "  C: {", 9,
         "axes.C: unknown axis 'C' for kinematics cartesian; expected X, Y"),
        (CARTESIAN, "kinematics: cartesian", "kinematics: cartesian\nredundancy: min-error", 3,
         "redundancy: only applies to kinematics redundant; got kinematics 'cartesian'"),
        (POLAR, "  C: {", "  Y: {", 9,
         "axes.Y: unknown axis 'Y' for kinematics polar; expected X, C"),
        (POLAR, "  C: {max_velocity_deg_s: 3600, max_acceleration_deg_s2: 36000}\n", "", 7,
         "axes: missing axis 'C' required by kinematics polar (X, C)"),
        (POLAR, "axes:\n  X: {travel_mm: [-25, 25], max_velocity_mm_s: 100, max_acceleration_mm_s2: 9810}\n"
         "  C: {max_velocity_deg_s: 3600, max_acceleration_deg_s2: 36000}\n", "axes: []\n", 7,
         "axes: must be a mapping of axis names to limits; got []"),
        (POLAR, "travel_mm: [-25, 25]", "travel_mm: [-25, 0]", 8,
         "axes.X.travel_mm: polar X is the radius r >= 0: max must be > 0 "
         "(reachable radius is [max(min, 0), max]); got [-25, 0]"),
    ],
)
def test_kinematics_specific_errors(tmp_path, text, old, new, line, message):
    path = write(tmp_path, edit(text, old, new))
    with pytest.raises(MachineError, match=where(path, line) + re.escape(message)):
        load_machine(path)


def test_polar_radius_range_from_travel():
    m = parse_machine(edit(POLAR, "travel_mm: [-25, 25]", "travel_mm: [2, 40]"))
    assert m.radius_range_mm == (2.0, 40.0)
    m = parse_machine(edit(POLAR, "travel_mm: [-25, 25]", "travel_mm: null"))
    assert m.axes["X"].travel is None and m.radius_range_mm == (0.0, math.inf)


def test_huge_integer_is_not_finite():
    text = edit(CARTESIAN, "max_feed_mm_s: 50", "max_feed_mm_s: " + "9" * 400)
    with pytest.raises(MachineError, match=r"^<string>:5: max_feed_mm_s: must be a finite number > 0"):
        parse_machine(text)


# --------------------------------------------------------------------------- fuzzing

BASE = yaml.safe_load(VALID)

_scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(10**500), max_value=10**500),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=12),
    st.sampled_from(["X", "Y", "C", "polar", "cartesian", "min-error", "travel_mm", "decimals"]),
)
_values = st.recursive(
    _scalars,
    lambda inner: st.one_of(
        st.lists(inner, max_size=3),
        st.dictionaries(st.one_of(st.text(max_size=8), st.integers()), inner, max_size=3),
    ),
    max_leaves=8,
)


def _key_paths(node, prefix=()):
    """All key paths of nested dicts (for choosing what to mutate)."""
    out = []
    if isinstance(node, dict):
        for key, value in node.items():
            out.append(prefix + (key,))
            out.extend(_key_paths(value, prefix + (key,)))
    return out


@st.composite
def _mutated(draw):
    data = copy.deepcopy(BASE)
    for _ in range(draw(st.integers(1, 4))):
        paths = _key_paths(data)
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent = data
        for key in path[:-1]:
            parent = parent[key]
        action = draw(st.sampled_from(["delete", "replace", "add"]))
        if action == "delete":
            del parent[path[-1]]
        elif action == "replace":
            parent[path[-1]] = draw(_values)
        else:
            parent[draw(st.one_of(st.text(max_size=8), st.sampled_from(["X", "C", "Y", "travel_deg"])))] = draw(_values)
    return data


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_mutated())
def test_mutated_mapping_loads_or_raises_machine_error(data):
    text = yaml.safe_dump(data, sort_keys=False)
    try:
        m = parse_machine(text, source="fuzz.yaml")
    except MachineError as exc:
        assert str(exc).startswith("fuzz.yaml")
    else:
        assert m.joint_names == JOINTS[m.kinematics]
        assert m.sampling_period_s > 0 and math.isfinite(m.sampling_period_s)


@settings(max_examples=200, deadline=None)
@given(st.integers(0, len(VALID) - 1), st.integers(0, 5), st.text(max_size=4))
def test_mutated_text_loads_or_raises_machine_error(start, length, insert):
    text = VALID[:start] + insert + VALID[start + length:]
    try:
        parse_machine(text, source="fuzz.yaml")
    except MachineError as exc:
        assert str(exc).startswith("fuzz.yaml")


@pytest.mark.parametrize(
    ("text", "message"),
    [
        # a recursive alias is plain (self-referencing) data: the schema refuses it, in linear time
        ("a: &a [*a]\n", r"^<string>:1: a: unknown key; allowed keys: name, "),
        ("sampling_period_ms: " + "9" * 5000 + "\n", r"^<string>: not valid YAML: Exceeds the limit"),
        ("? [a, b]\n: 1\n", r"^<string>:1: not valid YAML: found unhashable key"),
        ("a: 1\n---\nb: 2\n", r"^<string>:2: not valid YAML: but found another document"),
    ],
)
def test_yaml_oddities_are_machine_errors(text, message):
    with pytest.raises(MachineError, match=message):
        parse_machine(text)
