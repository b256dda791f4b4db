# The `train` stage of every action (see the root dvc.yaml for why each step has its own file).
# It runs in the repository root (`wdir`), so its paths and params.yaml are the root's.
vars:
  - ../../params.yaml
stages:
  train:
    foreach: ${actions}
    do:
      wdir: ../..
      cmd: >-
        python stages/train.py --action ${key}
        --features ${paths.featurize}/${key}/features.parquet
        --split ${paths.balance}/${key}/split.parquet
        --curve ${paths.reports}/train/${key}/curve.csv
        --curve-predictions ${paths.train}/${key}/curve_predictions.parquet
        --models ${paths.models}/${key}
        --calibration ${paths.reports}/train/${key}/calibration.json
        --predictions ${paths.train}/${key}/predictions.parquet
        --rerun ${paths.rerun}/train/${key}
      deps:
        - stages/train.py
        - meansend/__init__.py
        - meansend/errors.py
        - meansend/config
        - meansend/seeding.py
        - meansend/artifacts.py
        - meansend/parallel.py
        - meansend/ray_executor.py
        - meansend/stage.py
        - meansend/learning
        - meansend/world
        - meansend/recording/__init__.py
        - meansend/recording/predictions.py
        - ${paths.featurize}/${key}/features.parquet
        - ${paths.balance}/${key}/split.parquet
      params:
        - seed
        - train
        - featurize
        - rerun
      outs:
        - ${paths.models}/${key}:
            persist: true
        - ${paths.train}/${key}/predictions.parquet:
            persist: true
        - ${paths.train}/${key}/curve_predictions.parquet:
            persist: true
        - ${paths.reports}/train/${key}/curve.csv:
            persist: true
            cache: false
      metrics:
        - ${paths.reports}/train/${key}/calibration.json:
            persist: true
            cache: false
