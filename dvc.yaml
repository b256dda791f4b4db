# The meansend pipeline. Paths come from params.yaml (`paths`), composed from conf/.
# Per-action stages fan out with `foreach` over `actions`; each lists exactly the params it
# reads, so changing one action's params makes only that action's chain (and the
# cross-action stages) stale. Rerun recordings are `cache: false` and no stage depends on them.
# Code deps: each stage's own part of meansend (docs/CONTRACTS.md), its config module included.
# The foundation (meansend/config/__init__.py and root.py, artifacts, parallel, seeding, stage)
# is in no stage's deps: after changing it, `dvc repro -f` reruns everything.
stages:
  simulate:
    foreach: ${actions}
    do:
      cmd: >-
        python stages/simulate.py --action ${key}
        --out ${paths.simulate}/${key}/trials.parquet
        --report ${paths.reports}/simulate/${key}.json
        --rerun ${paths.rerun}/simulate/${key}
      deps:
        - stages/simulate.py
        - meansend/world
        - meansend/actions
        - meansend/relations.py
        - meansend/simulate.py
        - meansend/config/simulate.py
        - meansend/config/action.py
        - meansend/recording/world.py
      params:
        - seed
        - simulate
        - actions.${key}
        - rerun
      outs:
        - ${paths.simulate}/${key}/trials.parquet
        - ${paths.rerun}/simulate/${key}:
            cache: false
      metrics:
        - ${paths.reports}/simulate/${key}.json:
            cache: false

  render:
    foreach: ${actions}
    do:
      cmd: >-
        python stages/render.py --action ${key}
        --trials ${paths.simulate}/${key}/trials.parquet
        --out ${paths.render}/${key}/frames.parquet
        --rerun ${paths.rerun}/render/${key}
      deps:
        - stages/render.py
        - meansend/sensor
        - meansend/render.py
        - meansend/world
        - meansend/config/render.py
        - ${paths.simulate}/${key}/trials.parquet
      params:
        - seed
        # what the renderer's simulator reads of `simulate` (meansend.world.simulator.SIMULATOR_KEYS)
        - simulate.time_step
        - simulate.solver_iterations
        - simulate.robot_scale
        - simulate.table_friction
        - render
        - rerun
      outs:
        - ${paths.render}/${key}/frames.parquet
        - ${paths.rerun}/render/${key}:
            cache: false

  segment:
    foreach: ${actions}
    do:
      cmd: >-
        python stages/segment.py --action ${key}
        --trials ${paths.simulate}/${key}/trials.parquet
        --frames ${paths.render}/${key}/frames.parquet
        --out ${paths.segment}/${key}/points.parquet
        --dropped ${paths.segment}/${key}/dropped.parquet
        --report ${paths.reports}/segment/${key}.json
        --rerun ${paths.rerun}/segment/${key}
      deps:
        - stages/segment.py
        - meansend/segmentation.py
        - meansend/render.py
        - meansend/sensor
        - meansend/world/palette.py
        - meansend/config/segment.py
        - ${paths.simulate}/${key}/trials.parquet
        - ${paths.render}/${key}/frames.parquet
      params:
        - segment
        - rerun
      outs:
        - ${paths.segment}/${key}/points.parquet
        - ${paths.segment}/${key}/dropped.parquet
        - ${paths.rerun}/segment/${key}:
            cache: false
      metrics:
        - ${paths.reports}/segment/${key}.json:
            cache: false

  featurize:
    foreach: ${actions}
    do:
      cmd: >-
        python stages/featurize.py --action ${key}
        --trials ${paths.simulate}/${key}/trials.parquet
        --points ${paths.segment}/${key}/points.parquet
        --out ${paths.featurize}/${key}/features.parquet
        --rerun ${paths.rerun}/featurize/${key}
      deps:
        - stages/featurize.py
        - meansend/features
        - meansend/config/featurize.py
        - meansend/recording/pca.py
        - ${paths.simulate}/${key}/trials.parquet
        - ${paths.segment}/${key}/points.parquet
      params:
        - featurize
        - rerun
      outs:
        - ${paths.featurize}/${key}/features.parquet
        - ${paths.rerun}/featurize/${key}:
            cache: false

  balance:
    foreach: ${actions}
    do:
      cmd: >-
        python stages/balance.py --action ${key}
        --features ${paths.featurize}/${key}/features.parquet
        --out ${paths.balance}/${key}/split.parquet
        --report ${paths.reports}/balance/${key}.json
      deps:
        - stages/balance.py
        - meansend/learning
        - meansend/config/learning.py
        - ${paths.featurize}/${key}/features.parquet
      params:
        - seed
        - balance
      outs:
        - ${paths.balance}/${key}/split.parquet
      metrics:
        - ${paths.reports}/balance/${key}.json:
            cache: false

  train:
    foreach: ${actions}
    do:
      cmd: >-
        python stages/train.py --action ${key}
        --features ${paths.featurize}/${key}/features.parquet
        --split ${paths.balance}/${key}/split.parquet
        --curve ${paths.reports}/train/${key}/curve.csv
        --models ${paths.models}/${key}
        --predictions ${paths.train}/${key}/predictions.parquet
        --rerun ${paths.rerun}/train/${key}
      deps:
        - stages/train.py
        - meansend/learning
        - meansend/config/learning.py
        - meansend/recording/predictions.py
        - ${paths.featurize}/${key}/features.parquet
        - ${paths.balance}/${key}/split.parquet
      params:
        - seed
        - train
        - rerun
      outs:
        - ${paths.models}/${key}
        - ${paths.train}/${key}/predictions.parquet
        - ${paths.rerun}/train/${key}:
            cache: false
        - ${paths.reports}/train/${key}/curve.csv:
            cache: false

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
