"""Write the generated cases of the bad-input corpus and its expectations table.

    python tests/corpus/make_corpus.py          # rewrites gcode/ dxf/ machine/ and expected.json

Every case is a file and one row of ``expected.json``::

    "gcode/arc_radius_differs_01.ngc": {"status": 2, "error": "ReaderError", "line": 3,
                                         "match": "G2 arc radius differs at end"}

* ``status`` — the CLI's exit status: 2 bad input (the file is refused), 1 the file is read but
  planning refuses it (resource bounds), 0 the file is usable.
* ``error`` — the one postproc error type the library raises (status 1 and 2): ``ReaderError``
  from ``postproc.read``, ``MachineError`` from ``postproc.load_machine``, ``LimitError`` from
  ``postproc.plan`` on the bundled cartesian machine.
* ``line`` — the line the message must name (``file:line: …``), or null: ``file: …``.
* ``match`` — a regular expression searched in the message after the location.
* ``warning`` — (status 0) a regular expression that exactly one warning must match; the
  file is read with no other warning. ``"warning": null``: read with no warning at all.

Hand-made cases live in ``hand/``; their rows are ``HAND`` below and are merged in.
Everything here is deterministic (no ezdxf document writer: its output carries GUIDs and
dates), so re-running the script reproduces the committed files byte for byte.
"""

from __future__ import annotations

import io
import json
import random
import shutil
from pathlib import Path

HERE = Path(__file__).resolve().parent
GENERATED = ("gcode", "dxf", "machine")

CASES: dict[str, tuple[bytes, dict]] = {}


def case(name: str, data, *, status: int, error: str | None = None, line: int | None = None,
         match: str | None = None, warning: str | None = None) -> None:
    if name in CASES:
        raise SystemExit(f"duplicate case {name}")
    if isinstance(data, str):
        data = data.encode("utf-8")
    row: dict = {"status": status}
    if status:
        row.update(error=error, line=line, match=match)
    else:
        row["warning"] = warning
    CASES[name] = (data, row)


# =========================================================================== G-code
def gcode_cases() -> None:
    head = "G21 G90 G17\nG0 X0 Y0 Z1\nG1 Z-0.1 F60\n"  # 3 lines; the next line is line 4
    n = 0

    def bad(text: str, line: int, match: str, *, full: bool = False) -> None:
        nonlocal n
        n += 1
        case(f"gcode/bad_{n:03d}.ngc", (text if full else head + text + "\nM2\n"),
             status=2, error="ReaderError", line=line, match=match)

    # -- syntax errors (lexer) --------------------------------------------------------------
    bad("G1 X1 Y", 4, r"malformed word 'Y': expected a letter followed by a number")
    bad("G1 X1..5", 4, r"malformed word")
    bad("G1 X--1", 4, r"malformed word 'X--1'")
    bad("G1 X1 (unclosed comment", 4, r"unclosed, unopened or nested comment")
    bad("G1 X1) Y2", 4, r"unclosed, unopened or nested comment")
    bad("G1 (a (b) c) X1", 4, r"comments do not nest")
    bad("G1 X1 *5", 4, r"malformed word: expected a letter at '\*5'")
    bad("G1 X1 Y2 @", 4, r"expected a letter at '@'")
    bad("1 G1 X1", 4, r"expected a letter at '1G1X1'")
    bad("G1 X1 X2", 4, r"multiple X words on one line")
    bad("G1 X1 N10", 4, r"N word \(line number\) must come first")
    bad("#1=2\nG1 X#1", 4, r"parameters and expressions")
    bad("G1 X[1+2]", 4, r"parameters and expressions")
    bad("O100 sub\nO100 endsub", 4, r"O-words")
    bad("N10 O100 call", 4, r"O-words")
    bad("G-1 X1", 4, r"malformed G code G-1")
    bad("G1.55 X1", 4, r"malformed G code G1\.55")
    bad("G1 X1 M3.5", 4, r"malformed M code M3\.5")
    bad("G1 X1e5", 4, r"E word is not supported")
    bad("G1 X1 $", 4, r"expected a letter at '\$'")
    bad("G1 X1 Y=2", 4, r"malformed word 'Y=2'")
    bad("G1 X1 Y2\nG1 X\tY", 5, r"malformed word")
    bad("G1 X1,5", 4, r"expected a letter at ',5'")
    bad("G1 X0x1F", 4, r"multiple X words on one line")
    bad("G1 X\u00b95", 4, r"malformed word")  # superscript one
    bad("G1 X1\nG1 X2 Y\u2212" "3", 5, r"malformed word")  # U+2212 minus sign
    bad("G1 X1 ((", 4, r"comment")
    bad("G1 X1 Y1\n" * 5 + "G1 X2 Y!", 9, r"malformed word 'Y!': expected a letter followed by a number")
    # -- unknown or unsupported words and codes ----------------------------------------------
    bad("G99.9 X1", 4, r"unknown G code G99\.9")
    bad("G300 X1", 4, r"unknown G code G300")
    bad("G7.5 X1", 4, r"unknown G code G7\.5")
    bad("M999", 4, r"unknown M code M999")
    bad("M70", 4, r"M70 \(save modal state\) is not supported")
    for letter in "ABCUVW":
        bad(f"G1 X1 {letter}10", 4, rf"{letter} axis is not supported \(only X Y Z axes\)")
    bad("G1 X1 D1", 4, r"D word \(cutter compensation\) is not supported")
    bad("G1 X1 L2", 4, r"L word")
    bad("G1 X1 K1", 4, r"K word with no G2 or G3 to use it")
    bad("G1 X1 I1", 4, r"I word with no G2 or G3 to use it")
    bad("G1 X1 R1", 4, r"R word with no G2 or G3 to use it")
    bad("G1 X1 P1", 4, r"P word with no G2 G3 G4 G5 G64, canned cycle or M code to use it")
    bad("G1 X1 Q1", 4, r"Q word with no G5 G64, canned cycle or M code")
    for code, what in (("G5", None), ("G5.2", "G5.2 NURBS blocks"), ("G18 G2 X1 Z-0.1 I0.5 J0", None),
                       ("G19 G3 Y1 Z-0.1 I0.5 K0", None), ("G41", "G41 cutter compensation"),
                       ("G42", "G42 cutter compensation"), ("G91 G81 X1 Y1 Z-1 R1", None),
                       ("G92", "G92 coordinate offsets"), ("G0 G28", None),
                       ("G33", "G33 threading"), ("G38.2", "G38.2 probing"), ("G10", "G10 offset setting"),
                       ("G53 G2 X1 I1", None), ("G7", "G7 lathe diameter mode")):
        if what is not None:
            bad(f"{code} X1", 4, rf"{what} is not supported")
            continue
        # the CAM dialect reads these codes; what is refused is the feature they are used for
        bad(code if "X" in code else f"{code} X1", 4, {
            # an XZ / YZ arc is cut as its XY projection (a helix too), its centre words checked
            "G5": r"G5 needs both P and Q \(the second control point's offset from the end\)",
            "G18": r"J word on a G2 arc in the XZ plane \(G18\) \(it takes I and K\)",
            "G19": r"I word on a G3 arc in the YZ plane \(G19\) \(it takes J and K\)",
            "G91": r"G81 canned cycle in incremental distance mode \(G91\) is not supported",
            "G0 ": r"G28 and a motion code on one line both use the axis words",
            "G53": r"G53 \(machine coordinates\) with G2: only G0 and G1 move in G53",
        }[code[:3]])
    # -- modal and motion errors ---------------------------------------------------------------
    bad("X1 Y1", 1, r"axis words without a motion mode", full=True)
    bad("G80 X1", 4, r"axis words with G80")
    bad("G4", 4, r"G4 dwell needs a P word")
    bad("G1 G2 X1", 4, r"two G codes from the motion group on one line: G1 and G2")
    bad("G90 G91 X1", 4, r"two G codes from the distance group")
    bad("G20 G21 X1", 4, r"two G codes from the units group on one line: G20 and G21")  # mixed units
    bad("G17 G18 X1", 4, r"two G codes from the plane group on one line: G17 and G18")
    # -- arcs whose end radius differs ---------------------------------------------------------
    for i, (end, centre) in enumerate([("X2 Y0.1", "I1 J0"), ("X2.1 Y0", "I1 J0"), ("X0 Y3", "I1 J0"),
                                       ("X1 Y1.5", "I1 J0"), ("X0.5 Y0.6", "I0.5 J0")]):
        bad(f"G2 {end} {centre}", 4, r"G2 arc radius differs at end by [0-9.e-]+ mm \(start [0-9.]+, end [0-9.]+;")
        bad(f"G3 {end} {centre}", 4, r"G3 arc radius differs at end by")
    bad("G20\nG2 X0.1 Y0 I0.04 J0", 5, r"G2 arc radius differs at end by 0\.02 in \(start 0\.04, end 0\.06;")
    # -- R too small for the chord, and other impossible arcs ---------------------------------
    for r in ("0.1", "0.4", "-0.49", "0.498"):
        bad(f"G2 X1 Y0 R{r}", 4, rf"G2 arc radius R{r.lstrip('-') if False else r} is too small to reach the end point "
                                 r"\(half the chord is 0\.5 mm\)")
    bad("G3 X10 Y10 R1", 4, r"G3 arc radius R1 is too small .*half the chord is 7\.07107 mm")
    bad("G2 X0 Y0 R1", 4, r"G2 R arc ends where it starts \(a full circle needs I/J\)")
    bad("G2 X1 Y0", 4, r"G2 arc needs I/J \(centre\) or R \(radius\) words")
    bad("G2 X1 Y0 I0 J0", 4, r"G2 arc has zero radius")
    bad("G2 X1 Y0 R1 I1", 4, r"G2 mixes R and I/J arc formats")
    bad("G2 X1 Y0 I0.5 F-1", 4, r"negative F word F-1 \(a feed rate must be ≥ 0")
    bad("G2 X0 Y0 I1 P0", 4, r"G2 P \(turns\) must be 1 or greater, got 0")
    bad("G2 X0 Y0 I1 P1.5", 4, r"G2 P \(turns\) must be an integer, got 1\.5")
    bad("G90.1\nG2 X1 Y0 I0.5", 5, r"J word missing in G2 arc with absolute centre \(G90\.1\)")
    # -- coordinates of 1e300 and other out-of-range numbers --------------------------------
    bad("G1 X1" + "0" * 300, 4, r"X coordinate 1e\+300 mm is out of range \(\|value\| ≤ 1e\+06 mm\)")
    bad("G1 Y-1" + "0" * 300, 4, r"Y coordinate -1e\+300 mm is out of range")
    bad("G1 X1" + "0" * 400, 4, r"number out of range in X1000")
    bad("G1 X1000001", 4, r"X coordinate 1000001 mm is out of range")
    bad("G20\nG1 X40000", 5, r"X coordinate 1016000 mm is out of range")
    bad("G91\nG1 X900000\nG1 X900000", 6, r"X coordinate 1800000 mm is out of range")
    bad("G1 Z1" + "0" * 300, 4, r"Z coordinate 1e\+300 mm is out of range")
    bad("G2 X1 Y0 I1" + "0" * 300 + " J0", 4, r"G2 arc centre out of range")
    bad("G1 X1 F1" + "0" * 400, 4, r"number out of range in F1000")
    # -- usable with one warning, or fine --------------------------------------------------------
    case("gcode/ok_ramp.ngc", head + "G1 X1 Z-0.2\nG1 X2\nM2\n", status=0,
         warning=r"1 feed moves change Z together with XY \(ramps/helices\)")
    case("gcode/ok_helix.ngc", head + "G2 X0 Y0 Z-0.5 I1 J0 P3\nM2\n", status=0,
         warning=r"1 feed moves change Z together with XY")
    case("gcode/ok_plane_helix.ngc", head + "G18 G2 X1 Y1 Z-0.1 I0.5 K0\nG19 G3 X0 Y0 Z-0.1 J-0.5 K0\nM2\n", status=0,
         warning=r"2 helices along Y or X \(G18/G19 arcs that also move Y or X\) cut as their XY projection")
    case("gcode/ok_mixed_units.ngc", head + "G1 X1\nG20 G1 X0.1\nG21 G1 X5\nM2\n", status=0)
    case("gcode/ok_after_m2_not_read.ngc", head + "G1 X1\nM2\nthis is not G-code ((( #1\n", status=0)
    case("gcode/ok_after_percent_not_read.ngc", "%\n" + head + "G1 X1\n%\nG1 X1 garbage ]]\n", status=0)
    case("gcode/ok_block_delete.ngc", head + "/G1 X1\nM2\n", status=0)
    case("gcode/ok_r_arc_half_circle.ngc", head + "G2 X1 Y0 R0.5\nM2\n", status=0)
    case("gcode/ok_xz_arc.ngc", head + "G18 G2 X1 Z-0.1 I0.5 K0\nM2\n", status=0,
         warning=r"1 arc in the XZ or YZ plane \(G18/G19\) cut as its XY projection \(first at line 4\)")
    case("gcode/ok_yz_arc_full_circle.ngc", head + "G19 G3 Y0 Z-0.1 J0.5 K0\nM2\n", status=0,
         warning=r"1 arc in the XZ or YZ plane \(G18/G19\) cut as its XY projection \(first at line 4\)")
    case("gcode/ok_crlf.ngc", (head + "G1 X1\nM2\n").replace("\n", "\r\n"), status=0)
    case("gcode/ok_lower_case_spaces.ngc", "g21 g90\ng0 x 0 y 0 z 1\ng1 z - 0 . 1 f 6 0\ng1 x 1 . 5\nm2\n", status=0)
    nothing = r"no contours to cut \(no feed moves in the XY plane\)$"
    case("gcode/empty.ngc", "", status=2, error="ReaderError", line=None, match=nothing)
    case("gcode/only_comments.ngc", "(nothing)\n; here\n\n%\n%\n", status=2, error="ReaderError", line=None,
         match=nothing)
    case("gcode/only_rapids.ngc", "G0 X1 Y1\nG0 X2 Z3\nM2\n", status=2, error="ReaderError", line=None, match=nothing)
    # -- read, but planning refuses it: resource bounds (status 1) --------------------------
    case("gcode/limit_long_line.ngc", head + "G1 X999999\nM2\n", status=1, error="LimitError", line=None,
         match=r"sampling at 10 mm/s and 5 ms needs 19999980 intervals, more than the limit of 10000000")
    case("gcode/limit_many_turns.ngc", head + "G2 X0 Y0 I1 J0 P1000000\nM2\n", status=1, error="LimitError",
         line=None, match=r"needs 125663707 intervals, more than the limit of 10000000")
    # -- undecodable bytes: replaced, then reported where they are -------------------------
    case("gcode/bad_bytes.ngc", head.encode() + b"G1 X1 \xff\xfe\n", status=2, error="ReaderError", line=4,
         match=r"expected a letter at '\ufffd\ufffd'")
    case("gcode/nul_byte.ngc", head.encode() + b"G1 X1\x00\n", status=2, error="ReaderError", line=4,
         match=r"expected a letter at '\\x00'")


# =========================================================================== DXF (ASCII R12, binary)
HEADER_MM = ["0", "SECTION", "2", "HEADER", "9", "$INSUNITS", "70", "4", "0", "ENDSEC"]  # lines 1-10


def tags(*pairs) -> list[str]:
    out = []
    for code, value in pairs:
        out += [str(code), str(value)]
    return out


def line_entity(x0=0.0, y0=0.0, x1=1.0, y1=0.0, handle=None) -> list[str]:
    return tags(("0", "LINE"), *([("5", handle)] if handle else []), (8, "0"),
                (10, x0), (20, y0), (30, 0.0), (11, x1), (21, y1), (31, 0.0))


def circle_entity(x=0.0, y=0.0, r=1.0) -> list[str]:
    return tags(("0", "CIRCLE"), (8, "0"), (10, x), (20, y), (30, 0.0), (40, r))


def arc_entity(x=0.0, y=0.0, r=1.0, a0=0.0, a1=90.0) -> list[str]:
    return tags(("0", "ARC"), (8, "0"), (10, x), (20, y), (30, 0.0), (40, r), (50, a0), (51, a1))


def ellipse_entity(major=(2.0, 0.0), ratio=0.5, t0=0.0, t1=6.283185307179586) -> list[str]:
    return tags(("0", "ELLIPSE"), (8, "0"), (10, 0.0), (20, 0.0), (30, 0.0), (11, major[0]), (21, major[1]),
                (31, 0.0), (40, ratio), (41, t0), (42, t1))


def lwpolyline_entity(points, closed=False) -> list[str]:
    out = tags(("0", "LWPOLYLINE"), (100, "AcDbEntity"), (8, "0"), (100, "AcDbPolyline"), (90, len(points)), (70, 1 if closed else 0))
    for p in points:
        out += tags((10, p[0]), (20, p[1]), *([(42, p[2])] if len(p) > 2 else []))
    return out


def spline_entity(control, knots, degree=3, weights=None, flags=8) -> list[str]:
    out = tags(("0", "SPLINE"), (100, "AcDbEntity"), (8, "0"), (100, "AcDbSpline"), (70, flags), (71, degree), (72, len(knots)), (73, len(control)), (74, 0))
    out += tags(*[(40, k) for k in knots])
    if weights is not None:
        out += tags(*[(41, w) for w in weights])
    for p in control:
        out += tags((10, p[0]), (20, p[1]), (30, 0.0))
    return out


def dxf(*entities: list[str], header: list[str] | None = HEADER_MM, eof: bool = True,
        version: str = "AC1015") -> list[str]:
    """A minimal ASCII DXF (R2000 tags, no TABLES/OBJECTS, which ezdxf supplies)."""
    head = header if header is not None else []
    if header is not None and version:
        head = header[:4] + ["9", "$ACADVER", "1", version] + header[4:]
    body = ["0", "SECTION", "2", "ENTITIES"] + [t for e in entities for t in e] + ["0", "ENDSEC"]
    return head + body + (["0", "EOF"] if eof else [])


def text(lines: list[str]) -> str:
    return "\n".join(lines) + "\n"


def first_line_of(lines: list[str], code: str, value: str, after: int = 0) -> int:
    """1-based line number of the value line of the first tag (code, value) after ``after``."""
    for i in range(after, len(lines) - 1, 2):
        if lines[i].strip() == code and lines[i + 1].strip() == value:
            return i + 2
    raise ValueError((code, value))


def to_binary(lines: list[str]) -> bytes:
    from ezdxf.lldxf.tagwriter import BinaryTagWriter
    from ezdxf.lldxf.types import DXFTag, TYPE_TABLE

    stream = io.BytesIO()
    writer = BinaryTagWriter(stream, dxfversion="AC1015")
    writer.write_signature()
    for code, value in zip(lines[0::2], lines[1::2]):
        code = int(code)
        kind = TYPE_TABLE.get(code, str)
        writer.write_tag(DXFTag(code, kind(value) if kind is not str else value))
    return stream.getvalue()


def dxf_cases() -> None:
    good = dxf(line_entity(0, 0, 1, 0), arc_entity(0, 0, 1, 0, 90), circle_entity(5, 5, 1),
               lwpolyline_entity([(10, 0), (11, 0, 0.5), (11, 1)]), line_entity(20, 0, 21, 0))
    case("dxf/ok_minimal.dxf", text(good), status=0)
    case("dxf/ok_binary.dxf", to_binary(good), status=0)
    # -- missing or empty sections ---------------------------------------------------------
    case("dxf/empty.dxf", "", status=2, error="ReaderError", line=None, match=r"^empty file \(not a DXF file\)$")
    case("dxf/no_header.dxf", text(dxf(line_entity(), header=None)), status=0,
         warning=r"\$INSUNITS is 0 \(unitless\) or missing; assuming mm")
    case("dxf/no_entities_section.dxf", text(HEADER_MM + ["0", "EOF"]), status=2, error="ReaderError", line=None,
         match=r"^no contours to cut \(no entities in the model space\)$")
    case("dxf/empty_entities.dxf", text(dxf()), status=2, error="ReaderError", line=None,
         match=r"^no contours to cut \(no entities in the model space\)$")
    case("dxf/only_eof.dxf", "0\nEOF\n", status=2, error="ReaderError", line=None,
         match=r"^not a DXF file: no SECTION found$")
    for name in ("no_eof", "no_eof_no_newline"):
        data = text(dxf(line_entity(), eof=False))
        case(f"dxf/{name}.dxf", data if name == "no_eof" else data.rstrip("\n"), status=0,
             warning=r"damaged DXF read with ezdxf\.recover")
    # -- truncated ASCII: a cut inside or before ENTITIES loses entities: refused -----------
    lines = good
    start = first_line_of(lines, "2", "ENTITIES")
    end = len(lines) - 4
    for i, cut in enumerate(sorted({start + 2, start + 7, start + 20, start + 41, start + 60, end - 10, end - 1})):
        case(f"dxf/truncated_{i:02d}.dxf", text(lines[:cut]), status=2, error="ReaderError", line=None,
             match=rf"^truncated DXF: the file ends at line {cut} inside the ENTITIES section \(no ENDSEC, no EOF\)$")
    for i, cut in enumerate((3, 8)):
        case(f"dxf/truncated_header_{i}.dxf", text(lines[:cut]), status=2, error="ReaderError", line=None,
             match=rf"^truncated DXF: the file ends at line {cut} before the ENTITIES section")
    case("dxf/truncated_mid_line.dxf", text(lines)[: len(text(lines[:start + 30])) - 3], status=2,
         error="ReaderError", line=None, match=r"^truncated DXF: the file ends at line \d+ inside the ENTITIES")
    # -- truncated or garbled binary ---------------------------------------------------------
    binary = to_binary(good)
    for i, cut in enumerate((30, 100, len(binary) // 2, len(binary) - 40, len(binary) - 5)):
        case(f"dxf/binary_truncated_{i}.dxf", binary[:cut], status=2, error="ReaderError", line=None,
             match=r"^truncated or damaged binary DXF \(.+\)$")
    case("dxf/binary_sentinel_only.dxf", binary[:22], status=2, error="ReaderError", line=None,
         match=r"^truncated or damaged binary DXF \(missing EOF tag\.\)$")
    rng = random.Random(7)
    for i in range(3):
        data = bytearray(binary)
        for _ in range(40):
            data[rng.randrange(22, len(data))] = rng.randrange(256)
        case(f"dxf/binary_garbled_{i}.dxf", bytes(data), status=2, error="ReaderError", line=None,
             match=r"^truncated or damaged binary DXF \(.+\)$")
    # -- not DXF at all ---------------------------------------------------------------------------
    case("dxf/random_bytes.dxf", random.Random(3).randbytes(3000), status=2,
         error="ReaderError", line=1, match=r"^invalid DXF: ")
    case("dxf/plain_text.dxf", "this is not a drawing\nat all\n", status=2, error="ReaderError", line=1,
         match=r'^invalid DXF: Invalid group code "this is not a drawing"$')
    case("dxf/spline_no_knots.dxf", text(dxf(spline_entity([(0, 0), (1, 1), (2, 0), (3, 1)], []))), status=0)  # ezdxf: open uniform knots
    case("dxf/gcode_named_dxf.dxf", "G21 G90\nG1 X1 F60\nM2\n", status=2, error="ReaderError", line=1,
         match=r'^invalid DXF: Invalid group code "G21 G90"$')
    case("dxf/utf16.dxf", text(good).encode("utf-16"), status=2, error="ReaderError", line=1,
         match=r"^invalid DXF: Invalid group code")
    # -- wrong group codes --------------------------------------------------------------------
    for i, bogus in enumerate(("1O", "x", "-", "1.5", "99999999999999999999", "")):
        lines = list(good)
        where = first_line_of(lines, "11", "1", after=start) - 2  # index of the group code line
        if bogus == "":
            lines[where] = "  "
        else:
            lines[where] = bogus
        case(f"dxf/bad_group_code_{i}.dxf", text(lines), status=2, error="ReaderError", line=where + 1,
             match=r"^invalid DXF: Invalid group code")
    lines = list(good)
    where = first_line_of(lines, "40", "1", after=start)
    lines[where - 1] = "one"
    case("dxf/bad_float_value.dxf", text(lines), status=2, error="ReaderError", line=where,
         match=r'^invalid DXF: Invalid tag \(40, "one"\)$')
    lines = list(good)
    del lines[start + 4]  # drop one line: every following tag pairs code with value wrongly
    case("dxf/odd_line_count.dxf", text(lines), status=2, error="ReaderError", line=27,
         match=r'^invalid DXF: Invalid group code "0\.0"$')
    # -- non-finite and huge coordinates ------------------------------------------------------
    for i, value in enumerate(("nan", "inf", "-inf", "NaN", "1e309")):
        case(f"dxf/line_nonfinite_{i}.dxf", text(dxf(line_entity(0, 0, value, 0))), status=2, error="ReaderError",
             line=None, match=r"^LINE entity \(handle [0-9A-F]+\): non-finite coordinate")
    case("dxf/circle_nan_center.dxf", text(dxf(circle_entity("nan", 0, 1))), status=2, error="ReaderError",
         line=None, match=r"^CIRCLE entity \(handle [0-9A-F]+\): non-finite coordinate")
    case("dxf/circle_inf_radius.dxf", text(dxf(circle_entity(0, 0, "inf"))), status=2, error="ReaderError",
         line=None, match=r"^CIRCLE entity \(handle [0-9A-F]+\): non-finite coordinate \[inf\]")
    case("dxf/arc_nan_angle.dxf", text(dxf(arc_entity(0, 0, 1, "nan", 90))), status=2, error="ReaderError",
         line=None, match=r"^ARC entity \(handle [0-9A-F]+\): non-finite")
    case("dxf/lwpolyline_nan.dxf", text(dxf(lwpolyline_entity([(0, 0), ("nan", 1)]))), status=2,
         error="ReaderError", line=None, match=r"^LWPOLYLINE entity \(handle [0-9A-F]+\): non-finite")
    case("dxf/lwpolyline_inf_bulge.dxf", text(dxf(lwpolyline_entity([(0, 0, "inf"), (1, 1)]))), status=2,
         error="ReaderError", line=None, match=r"^LWPOLYLINE entity \(handle [0-9A-F]+\): non-finite")
    case("dxf/ellipse_nan.dxf", text(dxf(ellipse_entity(("nan", 0)))), status=2, error="ReaderError",
         line=None, match=r"^ELLIPSE entity \(handle [0-9A-F]+\): ")
    case("dxf/spline_nan_point.dxf", text(dxf(spline_entity([(0, 0), (1, "nan"), (2, 0), (3, 1)],
                                                            [0, 0, 0, 0, 1, 1, 1, 1]))), status=2,
         error="ReaderError", line=None, match=r"^SPLINE entity \(handle [0-9A-F]+\): ")
    case("dxf/spline_nan_knot.dxf", text(dxf(spline_entity([(0, 0), (1, 1), (2, 0), (3, 1)],
                                                           [0, 0, 0, 0, "nan", 1, 1, 1]))), status=2,
         error="ReaderError", line=None, match=r"^SPLINE entity \(handle [0-9A-F]+\): ")
    case("dxf/line_1e300.dxf", text(dxf(line_entity(0, 0, "1e300", 0))), status=2, error="ReaderError",
         line=None, match=r"^LINE entity \(handle [0-9A-F]+\): coordinate 1e\+300 mm is out of range \(\|value\| ≤ 1e\+06 mm\)$")
    case("dxf/circle_1e300_radius.dxf", text(dxf(circle_entity(0, 0, "1e300"))), status=2, error="ReaderError",
         line=None, match=r"^CIRCLE entity \(handle [0-9A-F]+\): coordinate 1e\+300 mm is out of range")
    case("dxf/spline_1e300_point.dxf", text(dxf(spline_entity([(0, 0), (1, "1e300"), (2, 0), (3, 1)],
                                                             [0, 0, 0, 0, 1, 1, 1, 1]))), status=2,
         error="ReaderError", line=None, match=r"^SPLINE entity \(handle [0-9A-F]+\): coordinate 1e\+300 mm is out of range")
    case("dxf/ellipse_1e300.dxf", text(dxf(ellipse_entity(("1e300", 0)))), status=2, error="ReaderError",
         line=None, match=r"^ELLIPSE entity \(handle [0-9A-F]+\): non-finite coordinate")
    case("dxf/line_1e5_metres.dxf", text(dxf(line_entity(0, 0, 2000, 0),
                                             header=HEADER_MM[:7] + ["6"] + HEADER_MM[8:])), status=2,
         error="ReaderError", line=None, match=r"^LINE entity \(handle [0-9A-F]+\): coordinate 2000000 mm is out of range")
    case("dxf/line_long_within_range.dxf", text(dxf(line_entity(0, 0, 999999, 0))), status=1, error="LimitError",
         line=None, match=r"needs 19999980 intervals, more than the limit of 10000000")
    # -- zero or negative radius, zero length ---------------------------------------------------
    case("dxf/circle_zero_radius.dxf", text(dxf(circle_entity(0, 0, 0))), status=2, error="ReaderError",
         line=None, match=r"^no contours to cut \(only zero-length or zero-radius entities: 1 CIRCLE\)$")
    case("dxf/circle_negative_radius.dxf", text(dxf(circle_entity(0, 0, -2))), status=2, error="ReaderError",
         line=None, match=r"^CIRCLE entity \(handle [0-9A-F]+\): radius must be > 0, got -2\.0$")
    case("dxf/arc_zero_radius.dxf", text(dxf(arc_entity(0, 0, 0))), status=2, error="ReaderError",
         line=None, match=r"^no contours to cut \(only zero-length or zero-radius entities: 1 ARC\)$")
    case("dxf/arc_negative_radius.dxf", text(dxf(arc_entity(0, 0, -1))), status=2, error="ReaderError",
         line=None, match=r"^ARC entity \(handle [0-9A-F]+\): radius must be > 0, got -1\.0$")
    case("dxf/arc_zero_sweep.dxf", text(dxf(line_entity(), arc_entity(5, 5, 1, 30, 30))), status=0,
         warning=r"dropped zero-length ARC entity \(handle [0-9A-F]+\)")
    case("dxf/arc_tiny_radius.dxf", text(dxf(line_entity(), arc_entity(5, 5, 1e-6, 0, 90))), status=0,
         warning=r"dropped zero-length ARC entity")
    case("dxf/line_zero_length.dxf", text(dxf(line_entity(), line_entity(3, 3, 3, 3))), status=0,
         warning=r"dropped zero-length LINE entity \(handle [0-9A-F]+\)")
    case("dxf/line_below_tolerance.dxf", text(dxf(line_entity(), line_entity(3, 3, 3 + 5e-5, 3))), status=0,
         warning=r"dropped zero-length LINE entity")
    case("dxf/duplicated_points.dxf", text(dxf(lwpolyline_entity([(0, 0), (1, 0), (1, 0), (1, 1)]))), status=0,
         warning=r"dropped 1 zero-length segment\(s\) of LWPOLYLINE entity")
    case("dxf/duplicated_points_many.dxf",
         text(dxf(lwpolyline_entity([(0, 0), (0, 0), (1, 0), (1, 0), (1, 0), (1, 1), (1, 1)]))), status=0,
         warning=r"dropped 4 zero-length segment\(s\) of LWPOLYLINE entity")
    case("dxf/polyline_all_one_point.dxf", text(dxf(line_entity(), lwpolyline_entity([(2, 2), (2, 2), (2, 2)]))),
         status=0, warning=r"dropped zero-length LWPOLYLINE entity")
    case("dxf/duplicate_lines.dxf", text(dxf(line_entity(), line_entity())), status=0)
    # -- ellipses -------------------------------------------------------------------------------
    case("dxf/ellipse_zero_ratio.dxf", text(dxf(ellipse_entity(ratio=0.0))), status=2, error="ReaderError",
         line=None, match=r"^ELLIPSE entity \(handle [0-9A-F]+\): ")
    case("dxf/ellipse_zero_major.dxf", text(dxf(ellipse_entity(major=(0.0, 0.0)))), status=2,
         error="ReaderError", line=None, match=r"^ELLIPSE entity \(handle [0-9A-F]+\): ")
    # -- splines with bad knots or too few control points -----------------------------------
    cp = [(0, 0), (1, 1), (2, 0), (3, 1)]
    for name, control, knots, degree, weights, match in [
        ("knots_one_short", cp, [0, 0, 0, 0, 1, 1, 1], 3, None, r""),
        ("knots_one_extra", cp, [0, 0, 0, 0, 0.5, 1, 1, 1, 1], 3, None, r""),
        ("knots_decreasing", cp, [0, 0, 0, 0, 1, 0.5, 1, 1], 3, None, r""),
        ("knots_all_equal", cp, [1, 1, 1, 1, 1, 1, 1, 1], 3, None, r""),
        ("two_control_points", cp[:2], [0, 0, 0, 0, 1, 1], 3, None, r""),
        ("one_control_point", cp[:1], [0, 1], 1, None, r""),
        ("no_control_points", [], [0, 0, 1, 1], 1, None, r""),
        ("degree_zero", cp, [0, 1, 2, 3, 4], 0, None, r""),
        ("weights_zero", cp, [0, 0, 0, 0, 1, 1, 1, 1], 3, [1, 0, 1, 1], r""),
        ("weights_negative", cp, [0, 0, 0, 0, 1, 1, 1, 1], 3, [1, -1, 1, 1], r""),
        ("weights_wrong_count", cp, [0, 0, 0, 0, 1, 1, 1, 1], 3, [1, 2], r""),
    ]:
        case(f"dxf/spline_{name}.dxf", text(dxf(spline_entity(control, knots, degree, weights, 12 if weights else 8))),
             status=2, error="ReaderError", line=None, match=r"^SPLINE entity \(handle [0-9A-F]+\): " + match)
    case("dxf/spline_zero_length.dxf", text(dxf(line_entity(), spline_entity([(5, 5)] * 4, [0, 0, 0, 0, 1, 1, 1, 1]))),
         status=0, warning=r"dropped zero-length SPLINE entity")
    # -- units, blocks, unsupported entities ---------------------------------------------------
    units = ["0", "SECTION", "2", "HEADER", "9", "$INSUNITS", "70", "99", "0", "ENDSEC"]
    case("dxf/unknown_insunits.dxf", text(dxf(line_entity(), header=units)), status=2, error="ReaderError",
         line=None, match=r"^unknown \$INSUNITS 99 \(expected 0…24\)$")
    case("dxf/text_only_and_line.dxf", text(dxf(line_entity(), tags(("0", "TEXT"), (8, "0"), (10, 0), (20, 0),
                                                                    (30, 0), (40, 1), (1, "hello")))),
         status=0, warning=r"skipped TEXT entity \(handle [0-9A-F]+\)")
    case("dxf/tilted_circle.dxf", text(dxf(line_entity(), circle_entity(0, 0, 1) + tags((210, 0), (220, 1), (230, 0)))),
         status=0, warning=r"skipped CIRCLE entity \(handle [0-9A-F]+\): extrusion .* is not parallel to Z")
    case("dxf/zero_extrusion.dxf", text(dxf(circle_entity(0, 0, 1) + tags((210, 0), (220, 0), (230, 0)))),
         status=2, error="ReaderError", line=None, match=r"^CIRCLE entity \(handle [0-9A-F]+\): ")
    case("dxf/insert_missing_block.dxf", text(dxf(tags(("0", "INSERT"), (8, "0"), (2, "NOPE"), (10, 0), (20, 0),
                                                        (30, 0)))),
         status=2, error="ReaderError", line=None,
         match=r'^INSERT entity \(handle [0-9A-F]+\): Required block definition for "NOPE" does not exist')


# =========================================================================== machine YAML
MACHINE = """\
name: test-xy
kinematics: cartesian
sampling_period_ms: 5
default_feed_mm_s: 10
max_feed_mm_s: 50
chord_tolerance_mm: 0.0001
table_center_mm: [0.0, 0.0]
axes:
  X: {travel_mm: [-25, 25], max_velocity_mm_s: 300, max_acceleration_mm_s2: 9810}
  Y: {travel_mm: [-25, 25], max_velocity_mm_s: 300, max_acceleration_mm_s2: 9810}
output:
  decimals: 6
"""
POLAR = """\
name: test-xc
kinematics: polar
sampling_period_ms: 5
default_feed_mm_s: 10
max_feed_mm_s: 50
chord_tolerance_mm: 0.0001
axes:
  X: {travel_mm: [-25, 25], max_velocity_mm_s: 300, max_acceleration_mm_s2: 9810}
  C: {travel_deg: null, max_velocity_deg_s: 3600, max_acceleration_deg_s2: 36000}
"""
TOP_LINE = {key: i + 1 for i, key in enumerate(
    ["name", "kinematics", "sampling_period_ms", "default_feed_mm_s", "max_feed_mm_s", "chord_tolerance_mm",
     "table_center_mm", "axes"])}
TOP_LINE["output"] = 11


def machine_cases() -> None:
    n = 0

    def bad(text: str, line: int | None, match: str) -> None:
        nonlocal n
        n += 1
        case(f"machine/bad_{n:03d}.yaml", text, status=2, error="MachineError", line=line, match=match)

    def replace(key: str, value: str) -> str:
        lines = MACHINE.splitlines()
        index = TOP_LINE[key] - 1
        lines[index] = f"{key}: {value}"
        return "\n".join(lines) + "\n"

    # -- missing fields ---------------------------------------------------------------------------
    for key in ("name", "kinematics", "sampling_period_ms", "default_feed_mm_s", "max_feed_mm_s",
                "chord_tolerance_mm"):
        lines = [x for x in MACHINE.splitlines() if not x.startswith(key + ":")]
        bad("\n".join(lines) + "\n", 1, rf"^{key}: missing required field$")
    lines = MACHINE.splitlines()[:7] + MACHINE.splitlines()[10:]
    bad("\n".join(lines) + "\n", 1, r"^axes: missing required field$")
    for field in ("travel_mm", "max_velocity_mm_s", "max_acceleration_mm_s2"):
        import re as _re

        row = _re.sub(rf"{field}: (\[[^\]]*\]|[^,}}]+),? ?", "", MACHINE.splitlines()[8]).replace(", }", "}")
        text_ = "\n".join(MACHINE.splitlines()[:8] + [row] + MACHINE.splitlines()[9:]) + "\n"
        bad(text_, 9, rf"^axes\.X\.{field}: missing required field$")
    bad(MACHINE.replace("  Y: {travel_mm: [-25, 25], max_velocity_mm_s: 300, max_acceleration_mm_s2: 9810}\n", ""),
        8, r"^axes: missing axis 'Y' required by kinematics cartesian \(X, Y\)$")
    bad(POLAR.replace("max_velocity_deg_s: 3600, ", ""), 9, r"^axes\.C\.max_velocity_deg_s: missing required field$")
    bad(POLAR.replace("  C: {travel_deg: null, max_velocity_deg_s: 3600, max_acceleration_deg_s2: 36000}\n", ""),
        7, r"^axes: missing axis 'C' required by kinematics polar \(X, C\)$")
    # -- wrong types ---------------------------------------------------------------------------------
    for key in ("sampling_period_ms", "default_feed_mm_s", "max_feed_mm_s", "chord_tolerance_mm"):
        for value, got in (("fast", "'fast'"), ("true", r"true \(a boolean\)"), ("[1, 2]", r"\[1, 2\]"),
                           ("null", "null"), ("'5'", "'5'"), ("{a: 1}", "a mapping")):
            bad(replace(key, value), TOP_LINE[key], rf"^{key}: must be a finite number > 0; got {got}$")
    bad(replace("name", "42"), 1, r"^name: must be a non-empty string; got 42$")
    bad(replace("name", "''"), 1, r"^name: must be a non-empty string; got ''$")
    bad(replace("name", "[a]"), 1, r"^name: must be a non-empty string")
    bad(replace("table_center_mm", "[1]"), 7, r"^table_center_mm: must be a list of 2 finite numbers \[x, y\] in mm")
    bad(replace("table_center_mm", "[a, b]"), 7, r"^table_center_mm: must be a list of 2 finite numbers")
    bad(replace("table_center_mm", "[.nan, 0]"), 7, r"^table_center_mm: must be a list of 2 finite numbers")
    bad("\n".join(MACHINE.splitlines()[:7]) + "\naxes: [X, Y]\n", 8, r"^axes: must be a mapping of axis names to limits; got \['X', 'Y'\]")
    bad(MACHINE.replace("decimals: 6", "decimals: 10"), 12, r"^output\.decimals: must be an integer 0\.\.9; got 10$")
    bad(MACHINE.replace("decimals: 6", "decimals: 1.5"), 12, r"^output\.decimals: must be an integer 0\.\.9; got 1\.5$")
    bad(MACHINE.replace("decimals: 6", "decimals: true"), 12, r"^output\.decimals: must be an integer")
    bad(MACHINE.replace("travel_mm: [-25, 25], max_velocity_mm_s: 300, max_acceleration_mm_s2: 9810}\n  Y",
                        "travel_mm: 25, max_velocity_mm_s: 300, max_acceleration_mm_s2: 9810}\n  Y"),
        9, r"^axes\.X\.travel_mm: must be a list of 2 finite numbers \[min, max\] in mm; got 25$")
    bad(MACHINE.replace("X: {travel_mm: [-25, 25]", "X: {travel_mm: [-25, 25, 30]"), 9,
        r"^axes\.X\.travel_mm: must be a list of 2 finite numbers")
    bad(MACHINE.replace("X: {travel_mm: [-25, 25]", "X: {travel_mm: [25, -25]"), 9,
        r"^axes\.X\.travel_mm: min must be < max; got \[25, -25\]$")
    bad(MACHINE.replace("X: {travel_mm: [-25, 25]", "X: {travel_mm: [-.inf, .inf]"), 9,
        r"^axes\.X\.travel_mm: must be a list of 2 finite numbers")
    bad("\n".join(MACHINE.splitlines()[:8] + ["  X: 300"] + MACHINE.splitlines()[9:]) + "\n", 9,
        r"^axes\.X: must be a mapping; got 300$")
    # -- negative, zero and non-finite limits ---------------------------------------------------
    for field, good_value in (("max_velocity_mm_s", "300"), ("max_acceleration_mm_s2", "9810")):
        for value, got in (("-300", "-300"), ("0", "0"), ("-.inf", "-inf"), (".inf", "inf"), (".nan", "nan"),
                           ("1e400", "'1e400'")):
            bad(MACHINE.replace("X: {travel_mm: [-25, 25], max_velocity_mm_s: 300, max_acceleration_mm_s2: 9810}",
                                "X: {travel_mm: [-25, 25], max_velocity_mm_s: 300, max_acceleration_mm_s2: 9810}"
                                .replace(f"{field}: {good_value}", f"{field}: {value}")),
                9, rf"^axes\.X\.{field}: must be a finite number > 0; got {got}$")
    bad(replace("sampling_period_ms", "-5"), 3, r"^sampling_period_ms: must be a finite number > 0; got -5$")
    bad(replace("chord_tolerance_mm", "0"), 6, r"^chord_tolerance_mm: must be a finite number > 0; got 0$")
    bad(POLAR.replace("max_velocity_deg_s: 3600", "max_velocity_deg_s: -3600"), 9,
        r"^axes\.C\.max_velocity_deg_s: must be a finite number > 0; got -3600$")
    bad(POLAR.replace("X: {travel_mm: [-25, 25]", "X: {travel_mm: [-25, -1]"), 8,
        r"^axes\.X\.travel_mm: polar X is the radius r >= 0: max must be > 0")
    bad(replace("default_feed_mm_s", "60"), 4, r"^default_feed_mm_s: must be <= max_feed_mm_s \(50\); got 60$")
    # -- unknown kinematics, keys, axes ---------------------------------------------------------
    for value, got in (("scara", "'scara'"), ("Polar", "'Polar'"), ("1", "1"), ("null", "null"),
                       ("[cartesian]", r"\['cartesian'\]"), ("'cartesian '", "'cartesian '")):
        bad(replace("kinematics", value), 2, rf"^kinematics: must be one of cartesian, polar, redundant; got {got}$")
    bad(MACHINE + "spindle_rpm: 60000\n", 13, r"^spindle_rpm: unknown key; allowed keys: name, kinematics")
    bad(MACHINE + "Name: other\n", 13, r"^Name: unknown key")
    bad(MACHINE.replace("axes:\n", "axes:\n  C: {max_velocity_deg_s: 1, max_acceleration_deg_s2: 1}\n"), 9,
        r"^axes\.C: unknown axis 'C' for kinematics cartesian; expected X, Y$")
    bad(MACHINE.replace("X: {travel_mm", "X: {max_speed: 1, travel_mm"), 9, r"^axes\.X\.max_speed: unknown key")
    bad(MACHINE.replace("X: {travel_mm: [-25, 25]", "X: {travel_deg: [-25, 25]"), 9,
        r"^axes\.X\.travel_deg: X is a linear axis: use travel_mm \(mm\), not travel_deg$")
    bad(MACHINE + "redundancy: min-error\n", 13, r"^redundancy: only applies to kinematics redundant")
    bad(MACHINE + "1: one\n", 1, r"^machine file: unknown key 1; allowed keys")
    bad(MACHINE.replace("decimals: 6", "digits: 6"), 12, r"^output\.digits: unknown key; allowed keys: decimals$")
    bad(MACHINE + "name: again\n", 13, r"^name: duplicate key \(first on line 1\)$")
    # -- YAML tags that try to build objects ----------------------------------------------------
    for i, tag in enumerate(("!!python/object/apply:os.system ['touch /tmp/postproc_pwned']",
                             "!!python/object/new:os.system ['echo pwned']",
                             "!!python/name:os.system", "!!python/module:os",
                             "!!python/object:postproc.machine.Machine {}",
                             "!!python/tuple [1, 2]", "!custom 5")):
        bad(replace("name", tag), 1, r"^YAML tag not allowed \(only plain data is read, with the safe loader\)")
    bad(MACHINE.replace("max_velocity_mm_s: 300", "max_velocity_mm_s: !!python/object/apply:builtins.eval ['300']", 1),
        9, r"^YAML tag not allowed")
    bad(replace("sampling_period_ms", "!!binary aGVsbG8="), 3, r"^sampling_period_ms: must be a finite number > 0; got a bytes")
    bad(replace("sampling_period_ms", "!!timestamp 2001-12-14"), 3, r"^sampling_period_ms: must be a finite number > 0; got a date")
    # -- not YAML, not a mapping ---------------------------------------------------------------------
    bad("", None, r"^empty machine file; expected a mapping with name, kinematics")
    bad("# only a comment\n", None, r"^empty machine file")
    bad("- a\n- b\n", 1, r"^machine file: must be a mapping; got \['a', 'b'\]$")
    bad("cartesian\n", 1, r"^machine file: must be a mapping; got 'cartesian'$")
    bad("name: [unclosed\n", 2, r"^not valid YAML: ")
    bad("name: x\n\tkinematics: cartesian\n", 2, r"^not valid YAML: found character '\\t' that cannot start any token")
    bad("a: b: c\n", 1, r"^not valid YAML: mapping values are not allowed here")
    bad("name: *nope\n", 1, r"^not valid YAML: found undefined alias 'nope'")
    bad("--- {}\n--- {}\n", 2, r"^not valid YAML: but found another document \(expected a single document in the stream\)$")
    bad("[" * 5000 + "]" * 5000 + "\n", None, r"^not valid YAML: nesting too deep")
    bad("name: x\nsampling_period_ms: 1" + "0" * 5000 + "\n", None, r"^not valid YAML: ")
    case("machine/bad_bytes.yaml", b"name: \xff\xfe\n", status=2, error="MachineError", line=None,
         match=r"^not a text \(UTF-8\) file: undecodable byte at offset 6$")
    case("machine/nul_byte.yaml", b"name: x\x00\n", status=2, error="MachineError", line=1,
         match=r"^not valid YAML: unacceptable character #x0000")
    laughs = "".join(f"{c}: &{c} [{', '.join(['*' + p] * 10) if p else ', '.join(['x'] * 10)}]\n"
                     for p, c in zip([""] + list("abcdefgh"), "abcdefghi"))
    bad(laughs + MACHINE, 1, r"^a: unknown key; allowed keys")  # a billion laughs: 10⁹ leaves, read in ms
    levels = "abcdefghi"
    nested = ["&a [" + ", ".join(["x"] * 10) + "]"] + [
        f"&{c} [" + ", ".join(["*" + p] * 10) + "]" for p, c in zip(levels, levels[1:])]
    bad(replace("name", "[" + ", ".join(nested) + "]"), 1,
        r"^name: must be a non-empty string; got a list of 9 items$")  # and its message is short


def write_all() -> dict:
    for folder in GENERATED:
        shutil.rmtree(HERE / folder, ignore_errors=True)
        (HERE / folder).mkdir()
    gcode_cases()
    dxf_cases()
    machine_cases()
    table = {}
    for name, (data, row) in sorted(CASES.items()):
        (HERE / name).write_bytes(data)
        table[name] = row
    hand = json.loads((HERE / "hand" / "expected.json").read_text(encoding="utf-8"))
    table.update({f"hand/{name}": row for name, row in hand.items()})
    with open(HERE / "expected.json", "w", encoding="utf-8", newline="\n") as handle:
        json.dump(table, handle, indent=1, sort_keys=True, ensure_ascii=False)
        handle.write("\n")
    return table


if __name__ == "__main__":
    table = write_all()
    print(f"{len(table)} cases in {HERE / 'expected.json'}")
