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
        - ${paths.train}/${key}/curve_predictions.parquet
        - ${paths.rerun}/train/${key}:
            cache: false
        - ${paths.reports}/train/${key}/curve.csv:
            cache: false
