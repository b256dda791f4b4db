ci: 0.95  # confidence level of the intervals over repeats
