# The `featurize` stage of every action (see the root dvc.yaml for why each step has its own file).
# It runs in the repository root (`wdir`), so its paths and params.yaml are the root's.
vars:
  - ../../params.yaml
stages:
  featurize:
    foreach: ${actions}
    do:
      wdir: ../..
      cmd: >-
        python stages/featurize.py --action ${key}
        --trials ${paths.simulate}/${key}/trials.parquet
        --points ${paths.segment}/${key}/points.parquet
        --out ${paths.featurize}/${key}/features.parquet
        --rerun ${paths.rerun}/featurize/${key}
      deps:
        - stages/featurize.py
        - meansend/__init__.py
        - meansend/errors.py
        - meansend/config
        - meansend/seeding.py
        - meansend/artifacts.py
        - meansend/parallel.py
        - meansend/ray_executor.py
        - meansend/stage.py
        - meansend/features
        - meansend/world
        - meansend/render.py
        - meansend/sensor
        - meansend/segmentation.py
        - meansend/recording/__init__.py
        - meansend/recording/pca.py
        - ${paths.simulate}/${key}/trials.parquet
        - ${paths.segment}/${key}/points.parquet
      params:
        - featurize
        - rerun
      outs:
        - ${paths.featurize}/${key}/features.parquet:
            persist: true
