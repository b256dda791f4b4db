# @package _global_
# About 10,000 balanced samples per action, as in the paper: for many cores.
profile: paper
simulate:
  trials: 30000
train:
  sizes: 12
  repeats: 10
