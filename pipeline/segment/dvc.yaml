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
