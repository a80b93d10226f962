"""Package discovery: every package under postproc/ (found, never listed by hand) plus the
bundled machines, which live in the top-level machines/ folder (``package-dir`` in
pyproject.toml). Everything else is in pyproject.toml."""

from setuptools import find_packages, setup

setup(packages=find_packages(include=["postproc", "postproc.*"]) + ["postproc.machines"])
