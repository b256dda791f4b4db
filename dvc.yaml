# The meansend pipeline. Paths come from params.yaml (`paths`), composed from conf/.
# Per-action stages fan out with `foreach` over `actions`; each lists exactly the params it
# reads, so changing one action's params makes only that action's chain (and the
# cross-action stages) stale. Rerun recordings are `cache: false` and no stage depends on them.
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
