# The `render` stage of every action (see the root dvc.yaml for why each step has its own file).
# It runs in the repository root (`wdir`), so its paths and params.yaml are the root's.
vars:
  - ../../params.yaml
stages:
  render:
    foreach: ${actions}
    do:
      wdir: ../..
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
