"""The wheel holds every package of the tree and the bundled machines (built and installed
into a temporary folder, then imported from there), and the conventions of the command:
``postproc --version``, ``python -m postproc``, CI running the README's test command."""

from __future__ import annotations

import importlib.util
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import postproc

ROOT = Path(__file__).resolve().parents[1]


def _tree_packages() -> list[str]:
    """Every package of the source tree (a folder under postproc/ with an __init__.py)."""
    return sorted(
        ".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "postproc").rglob("__init__.py") if "__pycache__" not in p.parts
    )


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Path:
    """The wheel built from the tree (pip wheel --no-deps), installed with --target."""
    work = tmp_path_factory.mktemp("wheel")
    # a copy of the tree: setuptools' build/ folder would keep modules deleted since
    source = work / "src"
    shutil.copytree(ROOT, source, ignore=shutil.ignore_patterns(
        ".git", "build", "dist", "*.egg-info", "__pycache__", ".venv", "venv", "out", ".pytest_cache", ".hypothesis", "freecad-venv"))
    command = [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(work / "dist"), str(source)]
    if all(importlib.util.find_spec(name) is not None for name in ("setuptools", "wheel")):
        command.insert(4, "--no-build-isolation")  # this environment's build tools: no download
    subprocess.run(command, check=True, cwd=work, capture_output=True)
    (wheel,) = (work / "dist").glob("postproc-*.whl")
    target = work / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(target), str(wheel)],
        check=True, cwd=work, capture_output=True,
    )
    return target


def test_the_wheel_has_every_package_and_the_machines(installed):
    packages = _tree_packages()
    assert {"postproc", "postproc.writers", "postproc.kinematics"} <= set(packages)
    for name in packages:
        assert (installed.joinpath(*name.split(".")) / "__init__.py").is_file(), name
    machines = sorted(p.name for p in (ROOT / "machines").glob("*.yaml"))
    assert machines == ["cartesian.yaml", "polar.yaml", "redundant.yaml"]
    assert sorted(p.name for p in (installed / "postproc" / "machines").glob("*.yaml")) == machines


def test_the_installed_wheel_imports_and_finds_its_machines(installed, tmp_path):
    script = (
        "import importlib, json, postproc, postproc.machine as m\n"
        f"names = {_tree_packages()!r}\n"
        "files = [importlib.import_module(n).__file__ for n in names]\n"
        "machine = m.load_machine('polar')\n"
        "print(json.dumps({'files': files, 'machine': machine.source, 'bundled': list(m.BUNDLED_MACHINES),\n"
        "                  'version': postproc.__version__}))\n"
    )
    env = {**os.environ, "PYTHONPATH": str(installed)}
    out = subprocess.run([sys.executable, "-c", script], check=True, cwd=tmp_path, env=env, capture_output=True, text=True)
    found = json.loads(out.stdout)
    assert all(Path(f).resolve().is_relative_to(installed.resolve()) for f in found["files"])  # not the tree
    assert Path(found["machine"]).resolve().is_relative_to(installed.resolve())
    assert found["bundled"] == ["cartesian", "polar", "redundant"]
    assert found["version"] == postproc.__version__
    metadata = next(installed.glob("postproc-*.dist-info")) / "METADATA"
    text = metadata.read_text(encoding="utf-8")
    assert f"Version: {postproc.__version__}\n" in text
    assert "Requires-Dist: rich" in text  # imported by the command line


@pytest.mark.parametrize("command", [[sys.executable, "-m", "postproc"], [str(Path(sys.executable).with_name("postproc"))]])
def test_version(command, tmp_path):
    if not Path(command[0]).exists():
        pytest.skip("no postproc script next to this interpreter")
    out = subprocess.run(command + ["--version"], cwd=tmp_path, capture_output=True, text=True)
    assert (out.returncode, out.stdout, out.stderr) == (0, f"postproc {postproc.__version__}\n", "")


def test_python_dash_m_runs_the_command(tmp_path):
    out = subprocess.run([sys.executable, "-m", "postproc", "nothing.dxf", "-m", "cartesian", "-o", str(tmp_path)],
                         cwd=tmp_path, capture_output=True, text=True)
    assert out.returncode == 2 and out.stdout == ""
    assert out.stderr.startswith("nothing.dxf: ") and len(out.stderr.splitlines()) == 1


def _readme_block(title: str) -> list[str]:
    """The command lines of the README's fenced block after the line ``title``."""
    lines = (ROOT / "README.md").read_text(encoding="utf-8").splitlines()
    start = lines.index(title)
    fence = next(i for i in range(start, len(lines)) if lines[i].startswith("```"))
    end = next(i for i in range(fence + 1, len(lines)) if lines[i].startswith("```"))
    return [line for line in lines[fence + 1 : end] if line and not line.startswith("#")]


def test_ci_runs_the_readme_test_command():
    readme = _readme_block("Install and run the tests (what CI runs, `.ci/run`):")
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    marker = ci.index("# --- the README's test command, verbatim ---")
    assert ci[marker + 1 :] == [line for line in readme if not line.startswith(("python -m venv", ". "))]
