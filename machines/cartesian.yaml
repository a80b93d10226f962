# Cartesian XY micromill: two stacked precision linear stages under a fixed spindle.
#
# Sources (typical values, not a quote for one specific machine):
# - sampling period 5 ms and feed 10 mm/s: the Arizona State University micromill
#   used in the thesis this project reproduces (Tables 5.1-5.3: T = 5 ms, f = 10 mm/s).
# - linear axes: precision linear-motor / air-bearing XY stages of the Aerotech
#   ANT130 / ABL1000 class; their catalogue data sheets give maximum speeds of a few
#   hundred mm/s and accelerations of 1-2 g.  We take 300 mm/s and 1 g = 9810 mm/s^2,
#   1 g also being the stage acceleration stated in the thesis (section 3.4).
#   Travel +/-25 mm (a 50 mm stroke, a common size for micromilling stages).
name: cartesian-xy
kinematics: cartesian
sampling_period_ms: 5            # thesis: controller sampling period T = 5 ms
default_feed_mm_s: 10            # thesis: f = 10 mm/s
max_feed_mm_s: 50                # programmed feed cap for micro end mills (3000 mm/min)
chord_tolerance_mm: 0.0001       # 0.1 um, a fraction of micromilling form tolerances (~1 um)
table_center_mm: [0.0, 0.0]      # no rotary table; part coordinates are machine coordinates
axes:
  X: {travel_mm: [-25, 25], max_velocity_mm_s: 300, max_acceleration_mm_s2: 9810}
  Y: {travel_mm: [-25, 25], max_velocity_mm_s: 300, max_acceleration_mm_s2: 9810}
output:
  decimals: 6                    # 1 nm in mm: below stage resolution, so no rounding error
