# The `segment` stage of every action (see the root dvc.yaml for why each step has its own file).
# It runs in the repository root (`wdir`), so its paths and params.yaml are the root's.
vars:
  - ../../params.yaml
stages:
  segment:
    foreach: ${actions}
    do:
      wdir: ../..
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
        - meansend/__init__.py
        - meansend/errors.py
        - meansend/config
        - meansend/seeding.py
        - meansend/artifacts.py
        - meansend/parallel.py
        - meansend/ray_executor.py
        - meansend/stage.py
        - meansend/world
        - meansend/actions
        - meansend/relations.py
        - meansend/simulate.py
        - meansend/render.py
        - meansend/sensor
        - meansend/segmentation.py
        - meansend/recording/__init__.py
        - meansend/recording/camera.py
        - ${paths.simulate}/${key}/trials.parquet
        - ${paths.render}/${key}/frames.parquet
      params:
        - segment
        - rerun
      outs:
        - ${paths.segment}/${key}/points.parquet:
            persist: true
        - ${paths.segment}/${key}/dropped.parquet:
            persist: true
      metrics:
        - ${paths.reports}/segment/${key}.json:
            persist: true
            cache: false
