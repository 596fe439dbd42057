"""Configuration: every tunable of the pipeline in one place."""

#: Maximum distance, in pixels, between a curve and its flattened polyline.
#: Well under the 1/16 px sample pitch (an eighth of it). Chords lie inside
#: convex arcs, so a flattened curve loses about 2/3 x tolerance of coverage
#: along its edge pixels: 0.005 here, small against the 16-sample error.
FLATTEN_TOLERANCE = 1.0 / 128.0

#: Upper bound on line segments per curve, so a curve scaled to absurd sizes
#: (1e12 px) cannot make flattening allocate without bound.
MAX_CURVE_SEGMENTS = 1024

#: Largest accepted coordinate magnitude after transforms. Beyond this, edge
#: arithmetic (x1 - x0, products) could overflow float64 to inf.
MAX_COORDINATE = 1e300

#: Largest canvas side accepted by fill_masks / fill.
MAX_CANVAS_SIDE = 32768

#: Sample counts with a defined rotated-grid pattern.
SAMPLE_COUNTS = (16, 64)
