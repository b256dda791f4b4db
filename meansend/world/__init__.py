"""The pybullet world of docs/SPEC.md section 2: simulator, robot, the 29 objects, scenes.

- `Simulator`: one pybullet DIRECT client (a context manager), the table and floor.
- `meansend.world.objects`: the object catalogue (`OBJECTS`, `CATEGORIES`).
- `meansend.world.palette`: the known object colours by role; table, floor, robot colours.
- `meansend.world.scene.sample_scene`: a scene drawn by an action's layout mixture, settled.
- `rebuild(sim, trial)`: a scene's initial state from its trials.parquet row, no physics.
"""

from meansend.world import palette
from meansend.world.rebuild import rebuild
from meansend.world.simulator import Simulator

__all__ = ["Simulator", "palette", "rebuild"]
