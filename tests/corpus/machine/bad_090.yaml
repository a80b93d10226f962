name: !!python/tuple [1, 2]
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
