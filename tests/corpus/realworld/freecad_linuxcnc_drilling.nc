(Exported by FreeCAD)
(Post Processor: linuxcnc_post)
(Output Time:2026-12-18 04:28:40.311364)
(begin preamble)
G17 G54 G40 G49 G80 G90
G21
(begin operation: G54)
(machine units: mm/min)
G54 
G0 Z7.000 
(finish operation: G54)
(begin operation: TC: Default Tool)
(machine units: mm/min)
(TC: Default Tool) 
M5
M6 T1 
G43 H1 
M3 S12000 
(finish operation: TC: Default Tool)
(begin operation: Drilling)
(machine units: mm/min)
(Drilling) 
(Begin Drilling) 
G0 Z7.000 
G90 
G98 
G0 X2.500 Y8.500 
G0 Z5.000 
G81 X2.500 Y8.500 Z0.000 F120.000 R5.000 
G0 X6.500 Y8.500 
G0 Z5.000 
G81 X6.500 Y8.500 Z0.000 F120.000 R5.000 
G80 
G0 Z5.000 
G0 Z7.000 
(finish operation: Drilling)
(begin postamble)
M05
G17 G54 G90 G80 G40
M2
