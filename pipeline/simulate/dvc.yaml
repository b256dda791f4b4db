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
        - ${paths.reports}/conf/checked.txt  # the stage conf's check: a targeted repro runs it first
        - stages/simulate.py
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
        - meansend/recording/__init__.py
        - meansend/recording/world.py
      params:
        - seed
        - simulate
        - actions.${key}
        - rerun
      outs:
        - ${paths.simulate}/${key}/trials.parquet:
            persist: true
      metrics:
        - ${paths.reports}/simulate/${key}.json:
            persist: true
            cache: false
