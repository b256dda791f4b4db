# Colour segmentation against the known palette (docs/SPEC.md section 6).
min_points: 10             # fewer depth points than this for an object: dropped, with its reason
max_chroma_distance: 0.06  # (r, g) chromaticity distance from the palette colour (shading-free)
min_brightness: 60         # R + G + B below this: too dark for a reliable chromaticity
rim_filter: true           # drop rim pixels whose depth is off the object's (flying pixels)
rim_tolerance: 0.02        # metres from the depths of the pixel's interior neighbours
