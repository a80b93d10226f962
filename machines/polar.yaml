# Polar XC micromill: one radial linear stage X and a direct-drive rotary table C.
#
# Sources (typical values, not a quote for one specific machine):
# - sampling period 5 ms and feed 10 mm/s: the Arizona State University micromill of
#   the thesis (Tables 5.1-5.3: T = 5 ms, f = 10 mm/s).
# - X: a precision linear-motor stage of the Aerotech ANT130 / ABL1000 class
#   (catalogue: a few hundred mm/s, 1-2 g); we take 300 mm/s and 1 g = 9810 mm/s^2,
#   as stated for the stage in the thesis (section 3.4).
#   X travel is the physical stroke and crosses the table centre; the polar
#   kinematics commands only the radius r >= 0, so the reachable radius is [0, 25] mm.
# - C: a direct-drive rotary table of the Aerotech ABRS / ADRS class; catalogue
#   maximum speeds are of the order of 600 rpm = 3600 deg/s, accelerations of the
#   order of 1e4-1e5 deg/s^2 depending on the load inertia.  We take 3600 deg/s and
#   36000 deg/s^2 (100 rev/s^2) for a loaded table.  C turns without end (no travel).
name: polar-xc
kinematics: polar
sampling_period_ms: 5            # thesis: T = 5 ms
default_feed_mm_s: 10            # thesis: f = 10 mm/s
max_feed_mm_s: 50                # programmed feed cap for micro end mills (3000 mm/min)
chord_tolerance_mm: 0.0001       # 0.1 um
table_center_mm: [0.0, 0.0]      # rotary table centre in part coordinates
axes:
  X: {travel_mm: [-25, 25], max_velocity_mm_s: 300, max_acceleration_mm_s2: 9810}
  C: {travel_deg: null, max_velocity_deg_s: 3600, max_acceleration_deg_s2: 36000}
output:
  decimals: 6
