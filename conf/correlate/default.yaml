# phi between predicted success and each relation, on the test scenes (docs/SPEC.md section 8).
# 1d by default: the most generic histogram, and unlike 2d (d_xy, dz) it keeps the direction
# from the other object to the toy, which `behind` (obstacles, rakes) is about.
space: 1d
threshold: 0.5  # predicted success is P(success) >= threshold
