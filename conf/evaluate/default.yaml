# Summaries of the learning curves (docs/SPEC.md section 8).
ci: 0.95  # confidence level of the Student-t intervals over repeats (metrics.json's accuracy_ci95, the bands)
