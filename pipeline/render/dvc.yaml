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
        - meansend/recording/__init__.py
        - meansend/recording/camera.py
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
        - ${paths.render}/${key}/frames.parquet:
            persist: true
