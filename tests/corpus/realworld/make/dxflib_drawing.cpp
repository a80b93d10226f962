// A small drawing written by dxflib, QCAD's DXF library (Debian libdxflib-dev 3.26.4), in the
// order of calls QCAD's own exporter makes (header and $INSUNITS, tables, the *Model_Space and
// *Paper_Space blocks, the entities, the OBJECTS section), as DXF 2000 (AC1015) and R12
// (AC1009). Build and run from the repository root (see ../SOURCES.md):
//
//   g++ -O1 -o ./dxflib_drawing tests/corpus/realworld/make/dxflib_drawing.cpp \
//       $(pkg-config --cflags --libs dxflib)
//   ./dxflib_drawing tests/corpus/realworld
//
// The drawing (mm): a 30 x 20 plate with corners rounded to radius 3 (one closed polyline of
// 4 lines and 4 bulged quarter arcs), a hole of radius 2.5 (CIRCLE), a slot of width 4 between
// centres 8 apart (2 LINEs, 2 ARCs) and an elliptical hole (ELLIPSE, semi-axes 3 and 1.5).

#include <cmath>
#include <cstdio>
#include <string>

#include <dxflib/dl_attributes.h>
#include <dxflib/dl_codes.h>
#include <dxflib/dl_dxf.h>
#include <dxflib/dl_entities.h>
#include <dxflib/dl_writer_ascii.h>

static void write_drawing(const std::string& path, DL_Codes::version version) {
    const bool r12 = version == DL_Codes::AC1009;
    DL_Dxf dxf;
    DL_WriterA* dw = dxf.out(path.c_str(), version);
    if (dw == NULL) {
        std::perror(path.c_str());
        return;
    }
    dxf.writeHeader(*dw);
    dw->dxfString(9, "$INSUNITS");  // millimetres, as QCAD writes for a drawing in mm
    dw->dxfInt(70, 4);
    dw->sectionEnd();

    dw->sectionTables();
    dxf.writeVPort(*dw);
    dw->tableLinetypes(3);
    dxf.writeLinetype(*dw, DL_LinetypeData("CONTINUOUS", "Continuous", 0, 0, 0.0));
    dxf.writeLinetype(*dw, DL_LinetypeData("BYLAYER", "", 0, 0, 0.0));
    dxf.writeLinetype(*dw, DL_LinetypeData("BYBLOCK", "", 0, 0, 0.0));
    dw->tableEnd();
    dw->tableLayers(1);
    dxf.writeLayer(*dw, DL_LayerData("0", 0), DL_Attributes("", 7, 0x00ffffff, -1, "CONTINUOUS"));
    dw->tableEnd();
    dw->tableStyle(1);
    dxf.writeStyle(*dw, DL_StyleData("Standard", 0, 0.0, 1.0, 0.0, 0, 2.5, "txt", ""));
    dw->tableEnd();
    dxf.writeView(*dw);
    dxf.writeUcs(*dw);
    dw->tableAppid(1);
    dxf.writeAppid(*dw, "ACAD");
    dw->tableEnd();
    dxf.writeDimStyle(*dw, 2.5, 1.25, 0.625, 0.625, 2.5);
    if (!r12) {
        dxf.writeBlockRecord(*dw);
        dw->tableEnd();
    }
    dw->sectionEnd();

    dw->sectionBlocks();
    if (!r12) {
        const char* spaces[] = {"*Model_Space", "*Paper_Space", "*Paper_Space0"};
        for (const char* name : spaces) {
            dxf.writeBlock(*dw, DL_BlockData(name, 0, 0.0, 0.0, 0.0));
            dxf.writeEndBlock(*dw, name);
        }
    }
    dw->sectionEnd();

    dw->sectionEntities();
    const DL_Attributes layer0("0", 256, -1, "BYLAYER", 1.0);
    // the plate: counter-clockwise from (3, 0); a quarter arc's bulge is tan(90° / 4)
    const double b = std::tan(M_PI / 8.0);
    const double plate[8][3] = {{3, 0, 0}, {27, 0, b}, {30, 3, 0}, {30, 17, b},
                                {27, 20, 0}, {3, 20, b}, {0, 17, 0}, {0, 3, b}};
    dxf.writePolyline(*dw, DL_PolylineData(8, 0, 0, 1), layer0);  // flag 1: closed
    for (const auto& v : plate) {
        dxf.writeVertex(*dw, DL_VertexData(v[0], v[1], 0.0, v[2]));
    }
    dxf.writePolylineEnd(*dw);
    dxf.writeCircle(*dw, DL_CircleData(8.0, 10.0, 0.0, 2.5), layer0);
    dxf.writeLine(*dw, DL_LineData(14.0, 8.0, 0.0, 22.0, 8.0, 0.0), layer0);
    dxf.writeArc(*dw, DL_ArcData(22.0, 10.0, 0.0, 2.0, 270.0, 90.0), layer0);
    dxf.writeLine(*dw, DL_LineData(22.0, 12.0, 0.0, 14.0, 12.0, 0.0), layer0);
    dxf.writeArc(*dw, DL_ArcData(14.0, 10.0, 0.0, 2.0, 90.0, 270.0), layer0);
    if (!r12) {  // R12 has no ELLIPSE entity (QCAD writes it as a polyline there)
        dxf.writeEllipse(*dw, DL_EllipseData(24.0, 4.0, 0.0, 3.0, 0.0, 0.0, 0.5, 0.0, 2.0 * M_PI), layer0);
    }
    dw->sectionEnd();

    if (!r12) {
        dxf.writeObjects(*dw, "QCAD_OBJECTS");
        dxf.writeObjectsEnd(*dw);
    }
    dw->dxfEOF();
    dw->close();
    delete dw;
}

int main(int argc, char** argv) {
    const std::string dir = argc > 1 ? argv[1] : ".";
    write_drawing(dir + "/dxflib_plate_r2000.dxf", DL_Codes::AC1015);
    write_drawing(dir + "/dxflib_plate_r12.dxf", DL_Codes::AC1009);
    return 0;
}
