# The `simulate` stage of every action (see the root dvc.yaml for why each step has its own file).
# It runs in the repository root (`wdir`), so its paths and params.yaml are the root's.
vars:
  - ../../params.yaml
stages:
  simulate:
    foreach: ${actions}
    do:
      wdir: ../..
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
