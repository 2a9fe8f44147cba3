"""The tolerances every comparison in tests/ uses, each with its reason (one place, as stumpy's config)."""

# 8-bit colour: engine and reference evaluate the same formulas in a different
# float order, so a value on a rounding half may land one level either way.
COLOUR_TOL = 1
# depth is stored float32 (relative precision 6e-8); the engine interpolates it
# in a different order than the reference
DEPTH_RTOL = 1e-5
DEPTH_ATOL = 1e-6
# normals image: float32 unit vectors
NORMAL_ATOL = 1e-5
# Pixels the reference flags as undecidable by an exact comparison must stay
# rare, or the mask could hide a real disagreement.
MAX_AMBIGUOUS_FRACTION = 1e-3
# A float64 depth closer than this to a float32 rounding boundary may round
# either way under a different (equally valid) order of float operations.
ROUNDING_SLACK = 1e-12
# A face whose plane passes closer to the centre of projection (the eye; for an
# orthographic camera the point at infinity down the view axis) than this,
# relative to its size, is seen edge-on: the pixels it covers (through snapping)
# look along its plane, so the point seen there is any point of a segment of it.
# Its depth may be any within its corners' depths; its interpolated colour and
# normal are undecided.
EDGE_ON_SLACK = 1e-6
# A face whose edges' cross product, its corners scaled to at most 1, is below this times the edges'
# lengths has no plane float64 can name to NORMAL_ATOL: each corner is rounded by a few 1e-16 of that
# scale, which moves the cross product by about 1e-15 (|e1| + |e2|), 1e-5 of it below 1e-10 (|e1| + |e2|)
# (here with a factor of 10 to spare). Its geometric normal (a flat kernel's normal and colour) is then the
# rounding's direction, and every ray meets it edge-on.
PLANELESS_SLACK = 1e-9
# |n.l| below this: whether the light is in front of the surface (and so whether
# the specular term counts) is a rounding error's sign, which two float orders
# round apart; the colour there is undecided.
LIGHT_GATE_SLACK = 1e-6
# A point light nearer a point it lights than this times the size of their eye-space coordinates (at
# least 1): float32 cannot tell the direction between them (the difference is below its rounding, or its
# square underflows), so the light's direction there, and the colour, are undecided.
LIGHT_AT_POINT_SLACK = 1e-6
