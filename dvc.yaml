# The meansend pipeline. Paths come from params.yaml (`paths`), composed from conf/.
# Each per-action step has its own file, pipeline/<step>/dvc.yaml (simulate, render, segment,
# featurize, balance, train), and fans out with `foreach` over `actions`; the cross-action
# stages below read every action's outputs, and `conf` checks params.yaml against conf/, so `dvc
# repro` (this file) runs all 57 stages.
# Why one file a step: after every stage DVC re-reads and rewrites that stage's whole
# dvc.lock, and with one lock for every stage that bookkeeping slowed every run
# (docs/SPEED.md). A stage in a step file is named by its path:
# `dvc repro pipeline/render/dvc.yaml:render@lift`.
# Each per-action stage lists exactly the params it reads, so changing one action's params
# makes only that action's chain (and the stages below) stale.
# Code deps: every module of meansend a stage's script imports, directly or not (imports inside
# functions included), and the foundation every stage runs on (meansend/__init__.py, errors,
# config, seeding, artifacts, parallel, ray_executor, stage). tests/test_deps.py derives each stage's import
# closure and fails naming the stage and the module its deps miss.
# Every output is `persist: true`: DVC leaves it in place while the stage runs, so a stage that
# fails (bad params, a corrupt input) keeps the previous outputs; every writer replaces its file
# or folder atomically (meansend.artifacts), so a success leaves only this run's bytes. The cost:
# DVC's run cache does not hold stages with persistent outputs.
# Rerun recordings (paths.rerun) are written by the stages but are no DVC outputs: their bytes
# differ from run to run, and no stage reads them (git ignores them; `meansend view` opens them).
stages:
  # conf/ itself, which DVC cannot see through params.yaml: after an edit of conf/ without
  # `meansend params`, `dvc status` names this stage and `dvc repro` fails here in one line.
  # Its output's bytes never change; every simulate stage depends on it, so that a targeted
  # `dvc repro <stage>` runs this check first too, and a new digest reruns nothing else.
  conf:
    cmd: python stages/conf.py --params params.yaml --out ${paths.reports}/conf/checked.txt
    deps:
      - stages/conf.py
      - meansend/__init__.py
      - meansend/errors.py
      - meansend/config
      - meansend/seeding.py
      - meansend/artifacts.py
      - meansend/parallel.py
      - meansend/ray_executor.py
      - meansend/stage.py
      - conf
    params:
      - conf_digest
    outs:  # in git, as the reports are: a fresh clone has it, and needs no run of this check
      - ${paths.reports}/conf/checked.txt:
          persist: true
          cache: false

  evaluate:
    cmd: >-
      python stages/evaluate.py
      --curves ${paths.train}
      --metrics ${paths.reports}/evaluate/metrics.json
      --unseen ${paths.reports}/evaluate/unseen.json
      --claims ${paths.reports}/evaluate/claims.json
      --plot ${paths.reports}/evaluate/curves.csv
      --figure ${paths.figures}/learning_curves.png
      --reliability ${paths.figures}/reliability.png
      --unseen-figure ${paths.figures}/unseen.png
    deps:
      - stages/evaluate.py
      - meansend/__init__.py
      - meansend/errors.py
      - meansend/config
      - meansend/seeding.py
      - meansend/artifacts.py
      - meansend/parallel.py
      - meansend/ray_executor.py
      - meansend/stage.py
      - meansend/learning
      - ${paths.train}
    params:
      - seed
      - evaluate
      - train.spaces
    plots:
      - ${paths.reports}/evaluate/curves.csv:
          persist: true
          cache: false
          x: n_train
          y: accuracy
          template: meansend/learning/learning_curves.vega.json
      - ${paths.figures}/learning_curves.png:
          persist: true
          cache: false
      - ${paths.figures}/reliability.png:
          persist: true
          cache: false
      - ${paths.figures}/unseen.png:
          persist: true
          cache: false
    metrics:
      - ${paths.reports}/evaluate/metrics.json:
          persist: true
          cache: false
      - ${paths.reports}/evaluate/unseen.json:
          persist: true
          cache: false
    outs:
      # verdicts (strings) and lists of tests: not numbers `dvc metrics` can show
      - ${paths.reports}/evaluate/claims.json:
          persist: true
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
      - meansend/__init__.py
      - meansend/errors.py
      - meansend/config
      - meansend/seeding.py
      - meansend/artifacts.py
      - meansend/parallel.py
      - meansend/ray_executor.py
      - meansend/stage.py
      - meansend/learning
      - ${paths.train}
      - ${paths.featurize}
    params:
      - seed
      - correlate
      - evaluate.ci
      - evaluate.bootstrap
      - train.spaces
    outs:
      - ${paths.reports}/correlate/phi.csv:
          persist: true
          cache: false
    plots:
      - ${paths.figures}/relations.png:
          persist: true
          cache: false
    metrics:
      - ${paths.reports}/correlate/phi.json:
          persist: true
          cache: false
