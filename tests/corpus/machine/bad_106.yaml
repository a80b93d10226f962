a: &a [x, x, x, x, x, x, x, x, x, x]
b: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a, *a]
c: &c [*b, *b, *b, *b, *b, *b, *b, *b, *b, *b]
d: &d [*c, *c, *c, *c, *c, *c, *c, *c, *c, *c]
e: &e [*d, *d, *d, *d, *d, *d, *d, *d, *d, *d]
f: &f [*e, *e, *e, *e, *e, *e, *e, *e, *e, *e]
g: &g [*f, *f, *f, *f, *f, *f, *f, *f, *f, *f]
h: &h [*g, *g, *g, *g, *g, *g, *g, *g, *g, *g]
i: &i [*h, *h, *h, *h, *h, *h, *h, *h, *h, *h]
name: test-xy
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
