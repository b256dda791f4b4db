"""`Simulator`: one pybullet DIRECT client, the table, the floor, the robot and the objects.

One Simulator per worker (pybullet clients cannot be pickled), used as a context manager,
or `shared_simulator`'s, which a worker keeps from chunk to chunk. Every scene starts from
`reset()`, which rebuilds the world from nothing: pybullet's saveState/restoreState is not
deterministic, a fresh world is. Generated URDFs are written once per Simulator into a
private temporary folder.
Frame: the robot frame (docs/SPEC.md section 2): base at the origin on the table top (z = 0),
x forward, y left, z up; metres, seconds, kg.
"""

from __future__ import annotations

import atexit
import contextlib
import logging
import multiprocessing.util
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from meansend.config.simulate import SimulateConfig
from meansend.world import palette
from meansend.world.bullet import BulletClient, connect_direct, pybullet
from meansend.world.objects import OBJECTS
from meansend.world.robot import RobotJoints, robot_urdf
from meansend.world.urdf import object_urdf

if TYPE_CHECKING:
    from meansend.world.rebuild import Scenery

log = logging.getLogger(__name__)

# x from -0.3 to 1.9 m, y within 1.95 m: the half disc of TABLE_RADIUS (config.simulate) fits
TABLE_HALF = (1.1, 1.95, 0.025)
TABLE_CENTRE = (0.8, 0.0, -0.025)
FLOOR_Z = -0.75
FLOOR_HALF = (4.0, 4.0, 0.05)
# What a Simulator reads of SimulateConfig before any arm moves: all that the render stage
# depends on (its dvc.yaml params list them too; a config test checks that they agree).
SIMULATOR_KEYS = ("time_step", "solver_iterations", "robot_scale", "table_friction")


class Simulator:
    """A pybullet world in DIRECT mode.

    visual: also load visual shapes (meshes, colours), which rendering needs and physics does
    not; loading the xArm's visual meshes adds to every scene's build.
    """

    def __init__(self, cfg: SimulateConfig, *, visual: bool = False) -> None:
        self.cfg = cfg
        self.visual = visual
        self.client: BulletClient | None = None
        self._dir: Path | None = None
        self._urdfs: dict[tuple, str] = {}
        self.time = 0.0
        self.trace = None  # a meansend.world.trace.Trace to sample while stepping
        self.trace_every = 8
        self._steps = 0
        self._reset_at = 0  # `_steps` at the last reset(): the trace samples count from it
        self._com: dict[int, np.ndarray] = {}  # body -> centre of mass in its URDF frame
        self.home: dict[bool, np.ndarray] = {}  # gripper -> the arm's joints at home
        self._statics: tuple[int, ...] = ()  # the table and the floor
        self.scenery: Scenery | None = None  # what the last `rebuild` built, for the next

    def __enter__(self) -> Simulator:
        self.client = connect_direct()
        self._dir = Path(tempfile.mkdtemp(prefix="meansend-urdf-"))
        return self

    def __exit__(self, *exc) -> None:
        if self.client is not None:
            self.client.disconnect()
            self.client = None
        if self._dir is not None:
            shutil.rmtree(self._dir, ignore_errors=True)
            self._dir = None

    def reset(self) -> dict[str, int]:
        """An empty world with the table (and the floor); returns their body ids."""
        c = self.client
        c.resetSimulation()
        self._reset_at = self._steps
        self._com.clear()
        self.scenery = None
        c.setPhysicsEngineParameter(fixedTimeStep=self.cfg.time_step,
                                    deterministicOverlappingPairs=1,
                                    numSolverIterations=self.cfg.solver_iterations,
                                    enableConeFriction=0)
        c.setGravity(0.0, 0.0, -9.81)
        self.time = 0.0
        table_col = c.createCollisionShape(pybullet.GEOM_BOX, halfExtents=TABLE_HALF)
        table_vis = (c.createVisualShape(pybullet.GEOM_BOX, halfExtents=TABLE_HALF,
                                         rgbaColor=palette.rgba(palette.TABLE))
                     if self.visual else -1)
        table = c.createMultiBody(0.0, table_col, table_vis, basePosition=TABLE_CENTRE)
        c.changeDynamics(table, -1, lateralFriction=self.cfg.table_friction)
        # a slab rather than a plane: a plane's bounds are infinite, so every link and object
        # would be a collision pair with it on every step; the slab's top is the floor
        floor_col = c.createCollisionShape(pybullet.GEOM_BOX, halfExtents=FLOOR_HALF,
                                           collisionFramePosition=(0.0, 0.0, -FLOOR_HALF[2]))
        floor_vis = (c.createVisualShape(pybullet.GEOM_BOX, halfExtents=(4.0, 4.0, 0.001),
                                         rgbaColor=palette.rgba(palette.FLOOR))
                     if self.visual else -1)
        floor = c.createMultiBody(0.0, floor_col, floor_vis, basePosition=(0.0, 0.0, FLOOR_Z))
        self._statics = (table, floor)
        return {"table": table, "floor": floor}

    def _urdf(self, key: tuple, text_of) -> str:
        if key not in self._urdfs:
            path = self._dir / f"body-{len(self._urdfs)}.urdf"
            path.write_text(text_of(), encoding="utf-8")
            self._urdfs[key] = str(path)
        return self._urdfs[key]

    def load_robot(self, *, gripper: bool) -> tuple[int, RobotJoints]:
        """The scaled xArm6 at the origin (fixed base), all joints at zero."""
        path = self._urdf(("robot", gripper), lambda: robot_urdf(
            self.cfg.robot_scale, gripper=gripper, visual=self.visual, meshes=self._dir))
        body = self.client.loadURDF(path, (0.0, 0.0, 0.0), useFixedBase=True)
        joints = RobotJoints.of(self.client, body)
        # the base and the links welded to it cannot move, nor can the table: their contact
        # changes nothing and would cost solver time on every step
        for static in self._statics:
            for link in joints.fixed:
                self.client.setCollisionFilterPair(body, static, link, -1, 0)
        return body, joints

    def load_object(self, name: str, colour: tuple[int, int, int],
                    position, orientation) -> int:
        """Object `name` of the catalogue at `position` (3,) m, `orientation` (x, y, z, w)."""
        spec = OBJECTS[name]
        rgba = palette.rgba(colour) if self.visual else None
        path = self._urdf(("object", name, rgba), lambda: object_urdf(
            name, spec.parts, mass=spec.mass, com=spec.com, inertia=spec.inertia,
            friction=spec.friction, rolling_friction=spec.rolling_friction, rgba=rgba))
        body = self.client.loadURDF(path, tuple(map(float, position)),
                                    tuple(map(float, orientation)))
        self._com[body] = spec.com
        return body

    def remove_body(self, body: int) -> None:
        self.client.removeBody(body)
        self._com.pop(body, None)

    @property
    def steps(self) -> int:
        """Physics steps taken in this Simulator so far."""
        return self._steps

    def step(self, n: int = 1) -> None:
        for _ in range(n):
            self.client.stepSimulation()
            self._steps += 1
            self.time += self.cfg.time_step
            if self.trace is not None and (self._steps - self._reset_at) % self.trace_every == 0:
                self.trace.capture(self)

    def rest(self, bodies, max_steps: int, chunk: int = 12) -> int:
        """Step until every body of `bodies` has been slower than `settle_speed` at two
        checks `chunk` steps apart, or for `max_steps` steps; returns the steps taken.
        Bodies at rest stay where they are, so waiting longer would measure the same."""
        steps = still = 0
        while steps < max_steps:
            n = min(chunk, max_steps - steps)
            self.step(n)
            steps += n
            still = still + 1 if max(self.speed(b) for b in bodies) < self.cfg.settle_speed \
                else 0
            if still >= 2:
                break
        return steps

    def pose(self, body: int) -> tuple[np.ndarray, np.ndarray]:
        """(3,) position in metres and (4,) quaternion (x, y, z, w) of a body's URDF frame
        (for objects: the centre of the footprint on the bottom face, or a rake's mount)."""
        pos, orn = self.client.getBasePositionAndOrientation(body)  # the centre of mass
        com = self._com.get(body)
        if com is None:
            return np.array(pos), np.array(orn)
        matrix = np.array(self.client.getMatrixFromQuaternion(orn)).reshape(3, 3)
        return np.array(pos) - matrix @ com, np.array(orn)

    def speed(self, body: int) -> float:
        """Largest of the linear speed (m/s) and 0.1 m times the angular speed of a body."""
        lin, ang = self.client.getBaseVelocity(body)
        return max(float(np.linalg.norm(lin)), 0.1 * float(np.linalg.norm(ang)))


_SHARED: dict[tuple[str, bool], Simulator] = {}


@contextlib.contextmanager
def shared_simulator(cfg: SimulateConfig, *, visual: bool = False) -> Iterator[Simulator]:
    """This process's open Simulator for `cfg`, kept from one use to the next until the
    process exits: a worker runs chunk after chunk, and each new one would pay again for a
    pybullet client, its URDFs and the arm's home pose (and, rendering, the robot's meshes,
    which `rebuild` keeps while the world is untouched). What a scene gives does not depend
    on what ran before it in the client: simulate starts every scene from `reset()`, and
    `rebuild` checks what it reuses. A use that raises closes the Simulator instead."""
    key = (repr(cfg), visual)
    sim = _SHARED.pop(key, None)  # out of the cache while in use
    if sim is None:
        sim = Simulator(cfg, visual=visual).__enter__()
        _close_at_exit()
    try:
        yield sim
    except BaseException:
        sim.__exit__(None, None, None)
        raise
    if _SHARED.setdefault(key, sim) is not sim:  # a nested use put one back first
        sim.__exit__(None, None, None)


def close_shared_simulators() -> None:
    """Close every Simulator that `shared_simulator` keeps (at exit, or after a Ray task)."""
    while _SHARED:
        _SHARED.popitem()[1].__exit__(None, None, None)


atexit.register(close_shared_simulators)


def _close_at_exit() -> None:
    """A pool's worker process runs no atexit hooks when it ends, only the multiprocessing
    finalizers registered in it (those of the process it was forked from are dropped), so
    each worker registers one when it opens its first shared Simulator: else every worker
    left its URDF folder in the temporary directory."""
    if multiprocessing.parent_process() is not None and not _SHARED_FINALIZER:
        _SHARED_FINALIZER.append(multiprocessing.util.Finalize(
            None, close_shared_simulators, exitpriority=0))


_SHARED_FINALIZER: list[multiprocessing.util.Finalize] = []
