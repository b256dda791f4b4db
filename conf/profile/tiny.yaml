# @package _global_
# For tests: seconds per stage.
profile: tiny
simulate:
  trials: 16
rerun:
  samples: 1
train:
  sizes: 3
  repeats: 2
  estimator:
    n_estimators: 20
