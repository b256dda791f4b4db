# Colour segmentation against the known palette (DESIGN section 4).
min_points: 20             # fewer depth points than this for an object: dropped, with its reason
max_chroma_distance: 0.06  # (r, g) chromaticity distance from the palette colour (shading-free)
min_brightness: 60         # R + G + B below this: too dark for a reliable chromaticity
erode_px: 0                # erode the colour mask before back-projection (rim outliers)
