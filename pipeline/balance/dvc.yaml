# The `balance` stage of every action (see the root dvc.yaml for why each step has its own file).
# It runs in the repository root (`wdir`), so its paths and params.yaml are the root's.
vars:
  - ../../params.yaml
stages:
  balance:
    foreach: ${actions}
    do:
      wdir: ../..
      cmd: >-
        python stages/balance.py --action ${key}
        --features ${paths.featurize}/${key}/features.parquet
        --trials ${paths.simulate}/${key}/trials.parquet
        --out ${paths.balance}/${key}/split.parquet
        --report ${paths.reports}/balance/${key}.json
      deps:
        - stages/balance.py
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
        - ${paths.featurize}/${key}/features.parquet
        - ${paths.simulate}/${key}/trials.parquet
      params:
        - seed
        - balance
      outs:
        - ${paths.balance}/${key}/split.parquet:
            persist: true
      metrics:
        - ${paths.reports}/balance/${key}.json:
            persist: true
            cache: false
