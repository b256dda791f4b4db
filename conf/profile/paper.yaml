# @package _global_
# The paper's scale: learning curves out to 3,000 training scenes, test sets of 500 or more.
# `dvc exp run -S profile=paper`: its reports and figures go to reports/paper/, beside (not over)
# the default run's.
# Trials are sized per action from the default run's yield: balanced seen scenes (both
# outcomes of the rarer one's count, less the unseen-object scenes and the dropped ones) per
# trial, from reports/balance/<a>.json. Each action gets the trials that give 3,000 / 0.85 =
# 3,530 balanced scenes, and 5% more: 15% of them (about 550) test, the rest (about 3,150)
# the training pool, whose curve stops at train.max_size (3,000). 69,500 trials in all.
# Validates the whole composed tree when it is resolved (meansend.config.hydra_schema).
profile: ${meansend_checked:paper}
paths:
  reports: reports/paper
  figures: reports/paper/figures
actions:              # balanced seen scenes a trial, in the default run
  pull: {trials: 6400}        # 0.58
  push: {trials: 5900}        # 0.63
  lift: {trials: 6100}        # 0.61
  pour: {trials: 14600}       # 0.25: success (the toy poured out) is the rarer outcome
  take: {trials: 8300}        # 0.45
  put: {trials: 10100}        # 0.37
  unobstruct: {trials: 6100}  # 0.61
  rake-pull: {trials: 5700}   # 0.65
  rake-push: {trials: 6300}   # 0.59
balance:
  test_fraction: 0.15
train:
  sizes: 12    # 10 to 3,000: about 1.7 times per step
  repeats: 5
