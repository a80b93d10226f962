"""The writers' numbers in numpy (``postproc.writers._numbers``) against Python's ``%``
formatting, character for character: values of every magnitude and sign, exact ties (ties to
even), the neighbours of every rounding boundary, minus zero, exponent forms that round up to
the next power of ten; and the program and blocks CSV of real plans both ways."""

from __future__ import annotations

import numpy as np
import pytest

from postproc.writers import _numbers
from postproc.writers._numbers import table_text


def python_fixed(values, decimals: int, drop_minus_zero: bool) -> list[str]:
    out = []
    for v in values:
        text = f"{v:.{decimals}f}"
        if drop_minus_zero and text.startswith("-") and float(text) == 0.0:
            text = text[1:]
        out.append(text)
    return out


def fixed_values(rng, decimals: int) -> np.ndarray:
    magnitude = 10.0 ** rng.uniform(-decimals - 3, 6.4, 4000)
    random = magnitude * rng.choice([-1.0, 1.0], 4000)
    # the rounding boundaries (n + ½)·10^-d and their neighbours; exact binary ties
    n = rng.integers(0, 10**6, 500)
    boundary = (n + 0.5) / 10.0**decimals
    neighbours = np.concatenate([boundary, np.nextafter(boundary, 0), np.nextafter(boundary, np.inf)])
    ties = rng.integers(0, 2**12, 500) / 2.0 ** rng.integers(1, 12, 500)
    special = np.array([0.0, -0.0, 1e-300, -1e-300, 5e-324, -(10.0**-decimals) / 2, 0.5, 1.5, 2.5, 4.5e6, -4.4e6, 1.0, -1.0])
    values = np.concatenate([random, neighbours, -neighbours, ties, -ties, special])
    return values[np.abs(values) * 10.0**decimals < 2.0**51]


@pytest.mark.parametrize("decimals", [1, 2, 3, 6, 9])
@pytest.mark.parametrize("drop", [False, True])
def test_fixed_decimals_are_pythons(decimals, drop):
    values = fixed_values(np.random.default_rng(decimals), decimals)
    text = table_text([("f", values, decimals, drop), "\n"])
    assert text.split("\n")[:-1] == python_fixed(values.tolist(), decimals, drop)


def exponent_values(rng) -> np.ndarray:
    random = 10.0 ** rng.uniform(-16, 6.99, 5000)
    powers = 10.0 ** np.arange(-16, 7)
    near = np.concatenate([powers, np.nextafter(powers, 0), np.nextafter(powers, np.inf)])
    round_up = (10**7 - 0.5) * 10.0 ** np.arange(-22, -1)  # 9.9999995·10^k: the mantissa rounds to 10.000000
    round_up = np.concatenate([round_up, np.nextafter(round_up, 0), np.nextafter(round_up, np.inf)])
    values = np.concatenate([random, near, round_up, [0.0, 1.2345675e-5, 3.0e-10, 5e-5]])
    return values[(values == 0) | ((values >= 1e-16) & (values < 1e7))]


def test_exponent_forms_are_pythons():
    values = exponent_values(np.random.default_rng(4))
    text = table_text([("e", values, 6), "\n"])
    assert text.split("\n")[:-1] == [f"{v:.6e}" for v in values.tolist()]


def test_integers_and_a_whole_row():
    rng = np.random.default_rng(5)
    k = np.concatenate([np.arange(0, 1200), rng.integers(0, 10**12, 300)])
    a, b = rng.normal(0, 50, len(k)), 10.0 ** rng.uniform(-15, 2, len(k))
    text = table_text(["7,", ("d", k), ",", ("f", a, 9, True), ",", ("e", b, 6), ",programmed\n"])
    expected = "".join(f"7,{i},{x},{y:.6e},programmed\n" for i, x, y in zip(k.tolist(), python_fixed(a.tolist(), 9, True), b.tolist()))
    assert text == expected
    floats = table_text([("d", k.astype(np.float64)), "\n"])  # integral floats, as the CSV's k
    assert floats == "".join(f"{i}\n" for i in k.tolist())


@pytest.mark.parametrize("part", [
    ("f", np.array([1.0, np.nan]), 6, False), ("f", np.array([np.inf]), 6, False), ("f", np.array([1e10]), 9, False),
    ("f", np.array([1.0]), 0, False), ("e", np.array([1e-17]), 6), ("e", np.array([2e7]), 6), ("e", np.array([-1e-5]), 6),
    ("e", np.array([-0.0]), 6), ("d", np.array([-1])), ("d", np.array([1.5])),
])
def test_values_it_does_not_format_are_left_to_percent(part):
    assert table_text([part, "\n"]) is None


@pytest.mark.parametrize("machine", ["cartesian", "polar", "redundant"])
def test_program_and_blocks_are_the_percent_formatting(machine, monkeypatch):
    """The bundled sample's program and blocks CSV on each machine, in numpy and by ``%``."""
    from pathlib import Path

    import postproc
    from postproc.writers import block_chunks, program_chunks
    from postproc.writers import blocks as blocks_module
    from postproc.writers import gcode as gcode_module

    root = Path(__file__).resolve().parents[2]
    part = postproc.read(root / "samples" / "watch_plate.dxf")
    plan = postproc.plan(part, postproc.load_machine(machine), feedrates=False)
    fast = "".join(program_chunks(plan)), "".join(block_chunks(plan))
    calls = []
    real = _numbers.table_text
    monkeypatch.setattr(gcode_module, "table_text", lambda parts: calls.append(1) or real(parts))
    assert "".join(program_chunks(plan)) == fast[0] and calls  # the numpy path was taken
    monkeypatch.setattr(gcode_module, "table_text", lambda parts: None)
    monkeypatch.setattr(blocks_module, "table_text", lambda parts: None)
    assert ("".join(program_chunks(plan)), "".join(block_chunks(plan))) == fast
