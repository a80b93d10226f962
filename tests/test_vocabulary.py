"""One vocabulary: the kinematics, joints, policies, exit statuses and bounds every module
uses are the objects of ``postproc.vocabulary``."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import postproc.batch as batch
import postproc.feedrate as feedrate
import postproc.machine as machine
import postproc.vocabulary as vocabulary
from postproc.batch import BatchResult, FileResult
from postproc.kinematics import KINEMATICS, OBJECTIVES, kinematics_for

PACKAGE = Path(vocabulary.__file__).resolve().parent


def test_the_kinematics_classes_speak_the_vocabulary():
    assert tuple(KINEMATICS) == vocabulary.KINEMATICS == ("cartesian", "polar", "redundant")
    for name in vocabulary.KINEMATICS:
        kind = kinematics_for(name)
        assert kind.name == name and kind.joint_names == vocabulary.JOINTS[name]
        assert kind.rotary == tuple(axis == "C" for axis in kind.joint_names)


def test_machine_and_feedrate_reexport_the_same_objects():
    assert machine.KINEMATICS is vocabulary.KINEMATICS and machine.JOINTS is vocabulary.JOINTS
    assert machine.REDUNDANCY_POLICIES is vocabulary.REDUNDANCY_POLICIES is OBJECTIVES
    assert feedrate.KINEMATICS_ORDER is vocabulary.KINEMATICS
    assert machine.load_machine("redundant").joint_names == vocabulary.JOINTS["redundant"]


@pytest.mark.parametrize(
    "statuses, kinds, expected",
    [
        (["ok", "ok"], [None, None], vocabulary.EXIT_OK),
        (["ok", "failed"], [None, "input"], vocabulary.EXIT_FAILED),
        (["failed", "failed"], ["input", "input"], vocabulary.EXIT_INPUT),
        (["failed"], ["planning"], vocabulary.EXIT_FAILED),
    ],
)
def test_batch_exit_status(statuses, kinds, expected):
    files = [FileResult(f"p{i}.dxf", f"p{i}", s, k) for i, (s, k) in enumerate(zip(statuses, kinds))]
    assert BatchResult(files, "m", ".", 1, 0.0).exit_status == expected
    assert (vocabulary.EXIT_OK, vocabulary.EXIT_FAILED, vocabulary.EXIT_INPUT) == (0, 1, 2)
    assert batch.EXIT_FAILED is vocabulary.EXIT_FAILED


def _assigned_names(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names = set()
    for node in ast.walk(tree):
        targets = node.targets if isinstance(node, ast.Assign) else [node.target] if isinstance(node, ast.AnnAssign) else []
        for target in targets:
            for leaf in ast.walk(target):
                if isinstance(leaf, ast.Name):
                    names.add(leaf.id)
    return names


def test_no_module_defines_the_shared_names_again():
    shared = {"MAX_COORDINATE_MM", "EXIT_OK", "EXIT_FAILED", "EXIT_INPUT", "EXIT_PLANNING", "JOINTS", "_JOINTS",
              "REDUNDANCY_POLICIES", "KINEMATICS"}
    for path in sorted(PACKAGE.rglob("*.py")):
        if path.name == "vocabulary.py" or "__pycache__" in path.parts:
            continue
        again = _assigned_names(path) & shared
        if path.relative_to(PACKAGE).as_posix() == "kinematics/__init__.py":
            again -= {"KINEMATICS"}  # the classes by name, keyed by each class's vocabulary name
        assert not again, f"{path.relative_to(PACKAGE)} defines {sorted(again)}"


def test_readers_refuse_beyond_the_shared_bound(tmp_path):
    from postproc.errors import ReaderError
    from postproc.readers import read

    path = tmp_path / "far.ngc"
    path.write_text(f"G21 G90\nG0 X0 Y0\nG1 X{vocabulary.MAX_COORDINATE_MM * 2:.0f} Y0 F600\nM2\n")
    with pytest.raises(ReaderError, match=r"out of range \(\|value\| ≤ 1e\+06 mm\)"):
        read(path)
