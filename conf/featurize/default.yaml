# Relational histogram features (docs/SPEC.md section 7).
d0: 0.01          # metres: s(d) = sign(d) ln(1 + |d| / d0)
dmax: 2.0         # metres: |d| beyond this goes to the edge bins
bins_1d: 50
bins_2d: 15
bins_3d: 10
smooth_sigma: 1.0 # Gaussian smoothing, in bins
method: fast      # fast (sorting, dominance counting, compiled loop) or exact (numpy all pairs);
                  # both give the same histograms
