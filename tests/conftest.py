"""Standard shapes shared by the tests."""

import math

import numpy as np
import pytest

from postproc.geometry import Arc, Contour, Line


@pytest.fixture
def unit_square() -> Contour:
    """Closed CCW unit square from the origin, length 4 mm."""
    corners = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.0, 0.0]])
    return Contour(tuple(Line(a, b) for a, b in zip(corners[:-1], corners[1:])))


@pytest.fixture
def quarter_arc() -> Arc:
    """r = 1 mm CCW quarter arc about the origin from (1, 0) to (0, 1)."""
    return Arc((0.0, 0.0), 1.0, 0.0, math.pi / 2)


@pytest.fixture
def full_circle() -> Arc:
    """r = 0.5 mm full CW circle about (1, 2)."""
    return Arc((1.0, 2.0), 0.5, 0.0, -2 * math.pi)


@pytest.fixture
def zero_length_line() -> Line:
    return Line((0.3, 0.3), (0.3, 0.3))


def pytest_collection_modifyitems(config, items):
    """With pytest-xdist (``-n``, ``--dist loadgroup``: pyproject.toml) the tests that run
    LinuxCNC's simulated motion controller stay in one worker (two LinuxCNC instances cannot
    share one machine's HAL), and so do FreeCAD's."""
    for item in items:
        parts = item.path.parts
        if "linuxcnc" in parts[:-1]:
            item.add_marker(pytest.mark.xdist_group("linuxcnc"))
        elif "freecad" in parts[:-1]:
            item.add_marker(pytest.mark.xdist_group("freecad"))
