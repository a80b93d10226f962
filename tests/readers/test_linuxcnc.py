"""LinuxCNC's own interpreter as a front end (``--gcode-interpreter linuxcnc|auto``).

Differential: on every program the built-in reader accepts (this folder's programs, the
corpus' usable G-code, LinuxCNC's installed examples) both front ends give the same Part.
What only LinuxCNC's interpreter reads (O-words, parameters, expressions, cutter
compensation) has the feed path length ``rs274 -g`` prints. LinuxCNC's example programs are
used where they are installed (``/usr/share/linuxcnc/ncfiles``; GPL-2, not copied here).
"""

from __future__ import annotations

import json
import math
import shutil
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from postproc.errors import ReaderError
from postproc.readers import read
from postproc.readers.gcode import read_gcode
from postproc.readers.linuxcnc import available, read_gcode_linuxcnc

pytestmark = pytest.mark.skipif(not available(), reason="LinuxCNC's gcode module (linuxcnc-uspace) not installed")

HERE = Path(__file__).resolve().parent
CORPUS = HERE.parent / "corpus"
NCFILES = Path("/usr/share/linuxcnc/ncfiles")
#: LinuxCNC reports inches; back in mm the numbers differ from the built-in reader's by a few ulps.
ATOL_MM = 1e-9


def _own_programs() -> dict:
    import importlib.util

    spec = importlib.util.spec_from_file_location("rs274_programs", HERE / "test_gcode_rs274.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module.OWN_PROGRAMS, module.run_rs274


OWN_PROGRAMS, run_rs274 = _own_programs()


def _corpus_programs() -> list[Path]:
    table = json.loads((CORPUS / "expected.json").read_text(encoding="utf-8"))
    return [CORPUS / name for name, row in sorted(table.items())
            if row["status"] == 0 and name.endswith(".ngc")]


def _ncfiles() -> list[Path]:
    return sorted(NCFILES.glob("*.ngc")) if NCFILES.is_dir() else []


def _quiet(reader, path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return reader(path)


def assert_same_part(a, b) -> None:
    assert len(a.contours) == len(b.contours)
    for i, (ca, cb) in enumerate(zip(a.contours, b.contours)):
        assert ca.z_mm == pytest.approx(cb.z_mm, abs=ATOL_MM), i
        assert [s.kind for s in ca.segments] == [s.kind for s in cb.segments], i
        for sa, sb in zip(ca.segments, cb.segments):
            np.testing.assert_allclose(sa.start, sb.start, rtol=0, atol=ATOL_MM)
            np.testing.assert_allclose(sa.end, sb.end, rtol=0, atol=ATOL_MM)
            assert sa.length == pytest.approx(sb.length, abs=ATOL_MM)
            if sa.kind in ("arc", "spiral"):
                np.testing.assert_allclose(sa.center, sb.center, rtol=0, atol=ATOL_MM)
                assert sa.sweep_rad == pytest.approx(sb.sweep_rad, abs=1e-9)
            if sa.kind == "spline":
                np.testing.assert_allclose(sa.control_points, sb.control_points, rtol=0, atol=ATOL_MM)
                assert sa.degree == sb.degree
            if sa.kind == "helix":
                np.testing.assert_allclose([sa.origin, sa.drift, sa.first, sa.second],
                                           [sb.origin, sb.drift, sb.first, sb.second], rtol=0, atol=ATOL_MM)
                assert sa.sweep_rad == pytest.approx(sb.sweep_rad, abs=1e-9)
    assert a.length == pytest.approx(b.length, abs=ATOL_MM * max(1, sum(len(c.segments) for c in a.contours)))
    np.testing.assert_allclose(a.drill_points_mm, b.drill_points_mm, rtol=0, atol=ATOL_MM)


def _cases():
    cases = [pytest.param(("own", name), id=f"own-{name}") for name in OWN_PROGRAMS]
    cases += [pytest.param(("file", p), id=f"corpus-{p.name}") for p in _corpus_programs()]
    cases += [pytest.param(("file", p), id=f"ncfiles-{p.name}") for p in _ncfiles()]
    return cases


@pytest.mark.parametrize("case", _cases())
def test_both_front_ends_give_the_same_part(tmp_path, case):
    kind, what = case
    if kind == "own":
        path = tmp_path / f"{what}.ngc"
        path.write_text(OWN_PROGRAMS[what])
    else:
        path = tmp_path / what.name
        shutil.copyfile(what, path)
    try:
        builtin = _quiet(read_gcode, path)
    except ReaderError:
        pytest.skip("the built-in reader refuses it (the other test's business)")
    linuxcnc = _quiet(read_gcode_linuxcnc, path)
    assert_same_part(builtin, linuxcnc)


#: LinuxCNC examples only LinuxCNC's interpreter reads: (file, contours).
ONLY_LINUXCNC = {
    "3D_Chips.ngc": 3625, "b-index.ngc": 1, "comp-g1.ngc": 2, "comp311.ngc": 2, "comp311_2.ngc": 2,
    "flowsnake.ngc": 1, "gmoccapy_2_tools_with_cutter_radius_compensation.ngc": 6, "mmount.ngc": 126,
    "spiral.ngc": 1, "threading.ngc": 159, "toplevel.ngc": 1, "useful-subroutines.ngc": 26,
}


@pytest.mark.parametrize("name", sorted(ONLY_LINUXCNC))
def test_auto_reads_through_linuxcnc_what_the_builtin_refuses_with_rs274s_length(tmp_path, name):
    if shutil.which("rs274") is None or not (NCFILES / name).exists():
        pytest.skip("rs274 or the LinuxCNC example not installed")
    path = tmp_path / name
    shutil.copyfile(NCFILES / name, path)
    with pytest.raises(ReaderError):
        read_gcode(path)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        part = read(path)
    messages = [str(w.message) for w in caught]
    assert messages[0].startswith(f"{path}: read through LinuxCNC's interpreter: the built-in reader refuses line ")
    assert len(part.contours) == ONLY_LINUXCNC[name]
    # rs274 with the same tool table as the front end: tools 1-999 with zero offsets and
    # diameters (cutter compensation with a zero radius follows the programmed path)
    table = tmp_path / "tools.tbl"
    table.write_text("".join(f"T{t} P{t} Z0 D0\n" for t in range(1, 1000)))
    moves, scale = run_rs274(path, tmp_path, table)
    expected = sum(m.length() for m in moves) * scale
    bound = sum(m.length_bound() for m in moves) * scale
    assert abs(part.length - expected) <= bound, (part.length, expected, bound)


def test_linuxcnc_refusals_name_the_line(tmp_path):
    path = tmp_path / "plane.ngc"
    path.write_text("G21 G18\nG10 L2 P1 R30\nG0 X0 Z0\nG1 X1 F10\nG2 X2 Z0 I0.5 K0\nM2\n")  # XZ arc, XY rotated
    with pytest.raises(ReaderError, match=rf"^{path}:5: arc in the XZ plane \(G18\) in an XY-rotated coordinate system"):
        read_gcode_linuxcnc(path)
    path.write_text("G21\nG1 X1 F10\nG1 X2 Y#<_undefined>\nM2\n")
    with pytest.raises(ReaderError, match=rf"^{path}:3: LinuxCNC: "):
        read_gcode_linuxcnc(path)
    path.write_text("G21\nG0 X1 A0\nG1 X2 A10 F10\nM2\n")
    with pytest.raises(ReaderError, match=rf"^{path}:3: a feed move moves the A axis \(only X Y Z are cut\)$"):
        read_gcode_linuxcnc(path)


def test_nurbs_blocks_which_the_preview_interpreter_turns_into_lines_are_refused(tmp_path):
    path = tmp_path / "g5.ngc"
    path.write_text("G21 G0 X0 Y0\nG1 F100 X1\nG5.2 X2 Y1 P1 L3\nX3 Y2 P1\nX4 Y0 P1\nG5.3\nG1 X5\nM2\n")
    with pytest.raises(ReaderError, match=rf"^{path}:6: a NURBS block \(G5\.2 … G5\.3\) is not cut$"):
        read_gcode_linuxcnc(path)
    # a one-line loop body repeats one line too: read
    path.write_text("G21 G0 X0 Y0\nG1 F100 Z-1\no100 repeat [4]\nG91 G1 X1\no100 endrepeat\nG90 G0 Z1\nM2\n")
    part = read_gcode_linuxcnc(path)
    assert part.length == pytest.approx(4.0, abs=1e-12) and len(part.contours[0].segments) == 4


def test_o_words_parameters_and_expressions(tmp_path):
    # a square drawn by a subroutine called in a loop: 3 squares of side 1, 2, 3 at Z -1
    path = tmp_path / "loop.ngc"
    path.write_text("""G21 G90
o100 sub
  G0 X0 Y0
  G1 Z-1 F100
  G1 X#1
  G1 Y#1
  G1 X0
  G1 Y0
  G0 Z1
o100 endsub
#2 = 1
o101 while [#2 LE 3]
  o100 call [#2]
  #2 = [#2 + 1]
o101 endwhile
M2
""")
    part = _quiet(read, path)
    assert len(part.contours) == 3
    assert part.length == pytest.approx(4 * (1 + 2 + 3), abs=1e-9)
    assert all(c.closed and c.z_mm == pytest.approx(-1.0, abs=1e-12) for c in part.contours)
    # the same file through the built-in reader only: refused, naming the O-word
    with pytest.raises(ReaderError, match=r"loop\.ngc:2: O-words"):
        read(path, gcode_interpreter="builtin")


def test_canned_drilling_cycles_through_linuxcnc_are_drill_points(tmp_path):
    path = tmp_path / "drill.ngc"
    path.write_text("G21 G17 G90 G0 X0 Y0 Z5\n"
                    "G98 G81 X1 Y2 Z-1 R1 F100\n"  # one hole
                    "X3 (a modal repeat)\n"
                    "G83 X4 Y2 Z-3 R1 Q0.5\n"  # pecks: several feeds down, one hole at the bottom
                    "G73 X5 Y2 Z-2 R1 Q0.4\n"
                    "G80\n"
                    "G1 Z-0.5\n"
                    "G1 X6\n"  # a feed after the cycles: a contour, no hole
                    "G91 G0 Z5.5\n"  # back to Z 5
                    "G81 X1 Y0 Z-3 R-4 L3\n"  # incremental: R at Z 1, 3 holes at X 7, 8, 9 down to Z -2
                    "G80 G90 G0 Z5\n"
                    "G81 X10 Y3 Z-1 R1 M2\n")  # the program's last block: no next line after it
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        part = read_gcode_linuxcnc(path)
    assert [str(w.message) for w in caught] == [
        f"{path}: 6 canned drilling cycles skipped (first at line 2): postproc plans contours, not holes; "
        "their 8 drill points are listed in the report"]
    np.testing.assert_allclose(part.drill_points_mm, [[1, 2, -1], [3, 2, -1], [4, 2, -3], [5, 2, -2], [7, 2, -2],
                                                      [8, 2, -2], [9, 2, -2], [10, 3, -1]], rtol=0, atol=ATOL_MM)
    (contour,) = part.contours
    assert contour.length == pytest.approx(1.0, abs=ATOL_MM)
    # what the built-in reader also reads: the same holes
    path.write_text("\n".join(path.read_text().splitlines()[:8]) + "\nM2\n")
    assert_same_part(_quiet(read_gcode, path), _quiet(read_gcode_linuxcnc, path))
    only = tmp_path / "only.ngc"
    only.write_text("G21 G0 X0 Y0 Z5\nG81 X1 Y1 Z-1 R1 F100\nX2\nG80\nM2\n")
    for reader in (read_gcode, read_gcode_linuxcnc):
        with pytest.raises(ReaderError, match=r"only\.ngc: no contours to cut \(only drilling cycles \(2 drill points\)\)"):
            _quiet(reader, only)


def test_spiral_arc_through_linuxcnc_ends_on_its_end_point(tmp_path):
    path = tmp_path / "spiral.ngc"
    path.write_text("G21 G0 X0 Y0\nG1 Z-1 F100\nG2 X10.00137 Y0 I5 J0\nG1 X12\nM2\n")
    part = read_gcode_linuxcnc(path)
    spiral, line = part.contours[0].segments
    assert spiral.kind == "spiral"
    np.testing.assert_allclose(spiral.end, [10.00137, 0.0], atol=ATOL_MM)
    assert spiral.length == pytest.approx(spiral.closed_form_length(), abs=1e-12)
    assert line.length == pytest.approx(12 - 10.00137, abs=ATOL_MM)
    assert math.isclose(part.length, spiral.length + line.length)
