# Summaries of the learning curves (DESIGN section 7).
ci: 0.95  # confidence level of the Student-t intervals over repeats (metrics.json's accuracy_ci95, the bands)
