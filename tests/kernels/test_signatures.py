"""The compiled kernels keep thin signatures: the arrays and scalars that travel together
(an interval's end points and pieces, the cut path, work arrays, bounds) are passed as one
tuple, so no kernel takes more than ten arguments."""

from __future__ import annotations

import ast
from pathlib import Path

import postproc._kernels as kernels

MAX_ARGUMENTS = 10
DECORATORS = {"kernel", "bare", "inline"}


def _compiled_functions():
    for path in sorted(Path(kernels.__file__).parent.glob("*.py")):
        for node in ast.parse(path.read_text()).body:
            if isinstance(node, ast.FunctionDef) and any(
                isinstance(d, ast.Name) and d.id in DECORATORS for d in node.decorator_list
            ):
                yield path.name, node


def test_the_check_sees_the_kernels():
    names = {node.name for _, node in _compiled_functions()}
    assert {"search", "errors", "couple", "segment_parameters", "_interval_error", "_polish"} <= names


def test_no_compiled_signature_takes_more_than_ten_arguments():
    wide = [f"{file}:{node.lineno} {node.name} ({len(node.args.args)})"
            for file, node in _compiled_functions() if len(node.args.args) > MAX_ARGUMENTS]
    assert wide == []
