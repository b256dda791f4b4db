# The source of every param of meansend. `dvc exp run` composes this file into params.yaml
# (DVC's built-in Hydra composition); `meansend params` does the same for `dvc repro`.
defaults:
  # The typed schema first: a wrong type or an unknown key fails composition, naming the key.
  - meansend_schema
  # One config group per stage, named as the stage (stages/<name>.py, data/<name>/).
  - simulate: default
  - render: default
  - segment: default
  - featurize: default
  - balance: default
  - train: default
  - evaluate: default
  - correlate: default
  # The nine actions of docs/SPEC.md section 3, each composed into actions.<name>.
  - action@actions.pull: pull
  - action@actions.push: push
  - action@actions.lift: lift
  - action@actions.pour: pour
  - action@actions.take: take
  - action@actions.put: put
  - action@actions.unobstruct: unobstruct
  - action@actions.rake-pull: rake-pull
  - action@actions.rake-push: rake-push
  - _self_
  # Last, so that it scales what the groups above set: tiny (tests), default, paper.
  - profile: default

# Which conf/ params.yaml comes from, filled in at composition: every stage refuses a
# params.yaml whose digest is not that of the conf/ beside it (meansend/config/digest.py).
conf_digest: ${meansend_conf_digest:}

seed: 0

paths:
  simulate: data/simulate
  render: data/render
  segment: data/segment
  featurize: data/featurize
  balance: data/balance
  train: data/train
  models: models
  reports: reports
  figures: reports/figures
  rerun: reports/rerun

rerun:
  samples: 3
