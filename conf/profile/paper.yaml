# @package _global_
# The paper's scale: learning curves out to 3,000 training scenes, test sets of 500 or more.
# `dvc exp run -S profile=paper`: its reports and figures go to reports/paper/, beside (not over)
# the default run's.
# Sized from the default run's rates: pour, the rarest success (about 25%), keeps about 0.27
# balanced seen scenes a trial (both outcomes of 2 x 25%, less the unseen-object scenes and
# the dropped ones), so 14,000 trials give it about 3,700: 15% of them (about 560) test, the
# rest (about 3,150) the training pool. Every other action has more; its curve stops at
# train.max_size (3,000) and its test set is larger.
# Validates the whole composed tree when it is resolved (meansend.config.hydra_schema).
profile: ${meansend_checked:paper}
paths:
  reports: reports/paper
  figures: reports/paper/figures
simulate:
  trials: 14000
balance:
  test_fraction: 0.15
train:
  sizes: 12    # 10 to 3,000: about 1.7 times per step
  repeats: 5
