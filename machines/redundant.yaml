# Redundant XYC micromill: an XY linear stage pair carrying a direct-drive rotary table.
#
# Sources (typical values, not a quote for one specific machine):
# - sampling period 5 ms and feed 10 mm/s: the Arizona State University micromill of
#   the thesis (Tables 5.1-5.3: T = 5 ms, f = 10 mm/s).
# - X, Y: precision linear-motor / air-bearing stages of the Aerotech ANT130 / ABL1000
#   class (catalogue: a few hundred mm/s, 1-2 g); we take 300 mm/s and
#   1 g = 9810 mm/s^2, the stage acceleration stated in the thesis (section 3.4).
# - C: a direct-drive rotary table of the Aerotech ABRS / ADRS class; catalogue
#   maximum speeds of the order of 600 rpm = 3600 deg/s, accelerations of the order
#   of 1e4-1e5 deg/s^2 depending on the load; we take 3600 deg/s and 36000 deg/s^2.
name: redundant-xyc
kinematics: redundant
sampling_period_ms: 5            # thesis: T = 5 ms
default_feed_mm_s: 10            # thesis: f = 10 mm/s
max_feed_mm_s: 50                # programmed feed cap for micro end mills (3000 mm/min)
chord_tolerance_mm: 0.0001       # 0.1 um
table_center_mm: [0.0, 0.0]      # rotary table centre in part coordinates
redundancy: min-error            # choose the table increment that minimises chord error
axes:
  X: {travel_mm: [-25, 25], max_velocity_mm_s: 300, max_acceleration_mm_s2: 9810}
  Y: {travel_mm: [-25, 25], max_velocity_mm_s: 300, max_acceleration_mm_s2: 9810}
  C: {travel_deg: null, max_velocity_deg_s: 3600, max_acceleration_deg_s2: 36000}
output:
  decimals: 6
