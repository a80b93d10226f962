#!/bin/sh
# Make the corpus' Inkscape DXF files: make/inkscape_shapes.svg (mm: a rectangle, a circle of
# radius 3, a half disc of radius 4 drawn with an SVG arc, a cubic Bézier closed by 2 lines)
# exported by Inkscape 1.2's own DXF outputs, as "Save a copy…" does:
#   inkscape_r14_lwpoly.dxf  "Desktop Cutting Plotter (AutoCAD DXF R14)", its defaults
#                            (LWPOLYLINE output on, ROBO-Master splines off)
#   inkscape_r14_lines.dxf   the same, LWPOLYLINE output off (LINE entities)
#   inkscape_r14_robo.dxf    the same, ROBO-Master compatible spline output on, LWPOLYLINE off
#   inkscape_r12.dxf         "Desktop Cutting Plotter (R12 DXF)" (`--export-type=dxf`'s pick)
# Debian 12: apt-get install --no-install-recommends inkscape python3-cssselect; run from the
# repository root: sh tests/corpus/realworld/make/inkscape_dxf.sh tests/corpus/realworld
# Inkscape runs its Python extensions with the python3 on the PATH: Debian's is wanted.
set -eu
out=$(cd "$1" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
home=$(mktemp -d)
trap 'rm -rf "$home"' EXIT
export PATH=/usr/bin:/bin HOME="$home"
ext=org.ekips.output.dxf_outlines
export_r14() {  # $1 file, $2 POLY, $3 ROBO
    mkdir -p "$home/.config/inkscape"
    cat > "$home/.config/inkscape/preferences.xml" <<XML
<?xml version="1.0" encoding="UTF-8" standalone="no"?>
<inkscape xmlns:sodipodi="http://sodipodi.sourceforge.net/DTD/sodipodi-0.dtd"
  xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" version="1">
  <group id="extensions" $ext.POLY="$2" $ext.ROBO="$3" $ext.unit_from_document="true" />
</inkscape>
XML
    inkscape --export-extension=$ext --export-filename="$out/$1" "$here/inkscape_shapes.svg"
}
export_r14 inkscape_r14_lwpoly.dxf true false
export_r14 inkscape_r14_lines.dxf false false
export_r14 inkscape_r14_robo.dxf false true
inkscape --export-type=dxf --export-filename="$out/inkscape_r12.dxf" "$here/inkscape_shapes.svg"
