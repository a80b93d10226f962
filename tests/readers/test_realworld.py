"""Real-world files (tests/corpus/realworld/, sources and licences in SOURCES.md), each with
its expected outcome; G-code lengths against rs274's where rs274 is installed."""

from __future__ import annotations

import math
import shutil
import sys
import warnings
from pathlib import Path

import pytest
from ezdxf import recover

from postproc.errors import ReaderError
from postproc.readers import read

HERE = Path(__file__).resolve().parent
REALWORLD = HERE.parent / "corpus" / "realworld"


def _read(name, **options):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        part = read(REALWORLD / name, **options)
    return part, [str(w.message).split(": ", 1)[1] for w in caught]


def test_every_file_has_a_source_and_a_test():
    sources = (REALWORLD / "SOURCES.md").read_text(encoding="utf-8")
    files = sorted(p.name for p in REALWORLD.iterdir() if p.name != "SOURCES.md")
    assert files and all(f"`{name}`" in sources for name in files)
    text = Path(__file__).read_text(encoding="utf-8")
    assert all(f'"{name}"' in text for name in files)


def test_ezdxf_trash_beyond_eof():
    part, messages = _read("ezdxf_R12_with_trash_beyond_EOF.dxf")
    assert messages == ["$INSUNITS is 0 (unitless) or missing; assuming mm"]
    (contour,) = part.contours
    (arc,) = contour.segments
    assert arc.kind == "arc" and arc.radius == 1.5 and contour.closed
    assert part.length == pytest.approx(3 * math.pi, abs=1e-12)


def test_ezdxf_autocad_2_line_example():
    part, messages = _read("ezdxf_AC1003_LINE_Example.dxf")
    assert messages[0].startswith("damaged DXF read with ezdxf.recover (")
    assert messages[1:] == ["$INSUNITS is 0 (unitless) or missing; assuming mm"]
    # independent: the entities' own data as ezdxf reads it
    doc, _ = recover.readfile(REALWORLD / "ezdxf_AC1003_LINE_Example.dxf")
    expected = 0.0
    for entity in doc.modelspace():
        if entity.dxftype() == "LINE":
            expected += (entity.dxf.end - entity.dxf.start).magnitude
        else:
            span = (entity.dxf.end_angle - entity.dxf.start_angle) % 360.0 or 360.0
            expected += entity.dxf.radius * math.radians(span)
    segments = [s for c in part.contours for s in c.segments]
    assert len(segments) == 22  # 13 lines and 9 arcs, each once, no bridge
    assert part.length == pytest.approx(expected, abs=1e-12)


def test_cncjs_toolpath_is_refused_at_its_xz_arc():
    with pytest.raises(ReaderError, match=r"cncjs_toolpath\.nc:37: G2 arc in the XZ plane \(G18\) is not supported"):
        _read("cncjs_toolpath.nc")


def test_gcode_toolpath_arc_r_is_refused_like_rs274():
    with pytest.raises(ReaderError, match=r"arc-r\.nc:2: G2 arc needs I/J \(centre\) or R \(radius\) words"):
        _read("gcode-toolpath_arc-r.nc", gcode_interpreter="builtin")


def test_gcode_toolpath_arc_xy_plane_and_rs274s_length(tmp_path):
    part, messages = _read("gcode-toolpath_arc-xy-plane.nc")
    assert messages == []
    assert part.length == pytest.approx(20 + 10 * math.pi + 20 * math.sqrt(2) + 30 * math.pi, abs=1e-12)
    if shutil.which("rs274") is None:
        pytest.skip("rs274 not installed")
    sys.path.insert(0, str(HERE))
    try:
        from test_gcode_rs274 import run_rs274
    finally:
        sys.path.remove(str(HERE))
    # rs274 wants a program end (M2) after the same motion; the built-in reader does not
    path = tmp_path / "arc-xy-plane.nc"
    path.write_bytes((REALWORLD / "gcode-toolpath_arc-xy-plane.nc").read_bytes() + b"M2\r\n")
    moves, scale = run_rs274(path, tmp_path)
    assert abs(part.length - scale * sum(m.length() for m in moves)) <= scale * sum(m.length_bound() for m in moves)
