%prog1
(uccnc_post --no-show-editor)
(Exported by FreeCAD for UC-CNC)
(Post Processor: uccnc_post, version 0.0.4)
(CAM file: )
(Output Time: 2026-12-18 05:11:05.911459)
(Units: 'mm' and 'mm/min')
(preamble: begin)
G17 (Default: XY-plane)
G54 (Default: First coordinate system)
G40 (Default: Cutter radius compensation none)
G49 (Default: Tool Length Offsets: cancel tool length)
G90 (Default: Absolute distance mode selection)
G80 (Cancel canned cycle)
(preamble: done)
(operation initialise: G54)
(operation start: G54)
G54
G0 Z7.000
(operation done: G54)
(operation finalised: G54)
(operation initialise: TC: Default Tool)
(operation start: TC: Default Tool)
(TC: Default Tool)
M6 T1
M3 S12000
(operation done: TC: Default Tool)
(operation finalised: TC: Default Tool)
(operation initialise: Profile)
(operation start: Profile)
(Profile)
(Compensated Tool Path. Diameter: 1.0)
G0 Z7.000
G0 X16.354 Y10.354
G0 Z5.000
G1 Y10.354 Z1.000 F120.000
G2 X16.500 Y10.000 I-0.354 J-0.354 K0.000 F300.000
G1 X16.500 Y0.000
G2 X16.000 Y-0.500 I-0.500 J-0.000
G1 X0.000 Y-0.500
G2 X-0.500 Y0.000 I-0.000 J0.500
G1 X-0.500 Y10.000
G2 X0.000 Y10.500 I0.500 J0.000
G1 X16.000 Y10.500
G2 X16.354 Y10.354 I0.000 J-0.500
G1 Z0.000 F120.000
G2 X16.500 Y10.000 I-0.354 J-0.354 F300.000
G1 X16.500 Y0.000
G2 X16.000 Y-0.500 I-0.500 J-0.000
G1 X0.000 Y-0.500
G2 X-0.500 Y0.000 I-0.000 J0.500
G1 X-0.500 Y10.000
G2 X0.000 Y10.500 I0.500 J0.000
G1 X16.000 Y10.500
G2 X16.354 Y10.354 I0.000 J-0.500
G0 Z7.000
G0
(operation done: Profile)
(operation finalised: Profile)
(operation initialise: Pocket)
(operation start: Pocket)
(Pocket)
G0 Z7.000
G0 X6.851 Y2.149
G0 Z5.000
G1 Z1.500 F120.000
G3 X7.000 Y2.533 I-0.388 J0.372 K0.000 F300.000
G1 Y3.713
G1 X5.287 Y2.000
G1 X3.873
G1 X6.778 Y4.906
G3 X6.467 Y5.000 I-0.297 J-0.420
G1 X5.458 Y5.000
G1 X2.467 Y2.009
G2 X2.000 Y2.533 I0.031 J0.497
G1 X2.000 Y2.956
G1 X4.044 Y5.000
G1 X2.630
G1 X2.000 Y4.370
G2 X2.630 Y5.000 I0.532 J0.098
G0 Z7.000
G0
(operation done: Pocket)
(operation finalised: Pocket)
(postamble: begin)
M05 (stop spindle)
G17 (Default: XY-plane)
G54 (Default: First coordinate system)
G40 (Default: Cutter radius compensation none)
G90 (Default: Absolute distance mode selection)
G80 (Cancel canned cycle)
M30 (Stop program and rewind code)
(postamble: done)
