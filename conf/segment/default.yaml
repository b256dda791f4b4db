# Colour segmentation against the known palette (DESIGN section 4).
min_points: 50  # fewer points than this for an object: the scene is dropped, with its reason
