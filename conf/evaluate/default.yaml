# Summaries of the learning curves (docs/SPEC.md section 8).
ci: 0.95          # level of every interval (metrics.json's *_ci95, the bands, claims.json)
bootstrap: 1000   # replicates of the two-way bootstrap over training repeats and test scenes
margin: 0.02      # learning AUC: two spaces "learn alike" if their paired difference is within +-margin
ece_bins: 10      # equal-width probability bins of the expected calibration error and the reliability diagram
