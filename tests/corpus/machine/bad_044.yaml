name: test-xy
kinematics: cartesian
sampling_period_ms: 5
default_feed_mm_s: 10
max_feed_mm_s: 50
chord_tolerance_mm: 0.0001
table_center_mm: [0.0, 0.0]
axes: [X, Y]
