name: [&a [x, x, x, x, x, x, x, x, x, x], &b [*a, *a, *a, *a, *a, *a, *a, *a, *a, *a], &c [*b, *b, *b, *b, *b, *b, *b, *b, *b, *b], &d [*c, *c, *c, *c, *c, *c, *c, *c, *c, *c], &e [*d, *d, *d, *d, *d, *d, *d, *d, *d, *d], &f [*e, *e, *e, *e, *e, *e, *e, *e, *e, *e], &g [*f, *f, *f, *f, *f, *f, *f, *f, *f, *f], &h [*g, *g, *g, *g, *g, *g, *g, *g, *g, *g], &i [*h, *h, *h, *h, *h, *h, *h, *h, *h, *h]]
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
