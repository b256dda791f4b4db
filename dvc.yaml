# The meansend pipeline. Paths come from params.yaml (`paths`), composed from conf/.
# Each per-action step has its own file, pipeline/<step>/dvc.yaml (simulate, render, segment,
# featurize, balance, train), and fans out with `foreach` over `actions`; the cross-action
# stages below read every action's outputs, so `dvc repro` (this file) runs all 56 stages.
# Why one file a step: after every stage DVC re-reads and rewrites that stage's whole
# dvc.lock, and with one lock for all 56 stages that bookkeeping slowed every run
# (docs/SPEED.md). A stage in a step file is named by its path:
# `dvc repro pipeline/render/dvc.yaml:render@lift`.
# Each per-action stage lists exactly the params it reads, so changing one action's params
# makes only that action's chain (and the stages below) stale. Rerun recordings are
# `cache: false` and no stage depends on them.
# Code deps: each stage's own part of meansend (docs/CONTRACTS.md), its config module included.
# The foundation (meansend/config/__init__.py and root.py, artifacts, parallel, seeding, stage)
# is in no stage's deps: after changing it, `dvc repro -f` reruns everything.
stages:
  evaluate:
    cmd: >-
      python stages/evaluate.py
      --curves ${paths.reports}/train
      --metrics ${paths.reports}/evaluate/metrics.json
      --plot ${paths.reports}/evaluate/curves.csv
      --figure ${paths.figures}/learning_curves.png
    deps:
      - stages/evaluate.py
      - meansend/learning
      - meansend/config/learning.py
      - ${paths.reports}/train
    params:
      - evaluate
      - train.spaces
    plots:
      - ${paths.reports}/evaluate/curves.csv:
          cache: false
          x: n_train
          y: accuracy
          template: meansend/learning/learning_curves.vega.json
      - ${paths.figures}/learning_curves.png:
          cache: false
    metrics:
      - ${paths.reports}/evaluate/metrics.json:
          cache: false

  correlate:
    cmd: >-
      python stages/correlate.py
      --predictions ${paths.train}
      --features ${paths.featurize}
      --phi ${paths.reports}/correlate/phi.json
      --csv ${paths.reports}/correlate/phi.csv
      --figure ${paths.figures}/relations.png
    deps:
      - stages/correlate.py
      - meansend/learning
      - meansend/config/learning.py
      - ${paths.train}
      - ${paths.featurize}
    params:
      - correlate
      - train.spaces
    outs:
      - ${paths.reports}/correlate/phi.csv:
          cache: false
    plots:
      - ${paths.figures}/relations.png:
          cache: false
    metrics:
      - ${paths.reports}/correlate/phi.json:
          cache: false
