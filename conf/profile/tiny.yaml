# @package _global_
# For tests: seconds per stage. The Kinect renders at half resolution (same field of view),
# which is what the end-to-end test needs, at a quarter of the cost.
# Validates the whole composed tree when it is resolved (meansend.config.hydra_schema).
profile: ${meansend_checked:tiny}
simulate:
  trials: 16
render:
  camera:
    width: 320
    height: 240
    focal_px: 290.0
rerun:
  samples: 1
train:
  sizes: 3
  repeats: 2
  estimator:
    n_estimators: 20
