# @package _global_
# At least about 10,000 balanced samples per action (pour, the rarest success), as in the
# paper: for many cores.
# Validates the whole composed tree when it is resolved (meansend.config.hydra_schema).
profile: ${meansend_checked:paper}
simulate:
  trials: 30000
train:
  sizes: 12
  repeats: 10
