"""The `simulate` stage's library: scenes drawn, settled, acted on, outcomes measured.

Scene i of action a draws every random choice from `scene_rng(seed, a, i)` and is built in
a freshly reset world, so a trial depends on (seed, action, i) and the params alone: the
table is byte-identical whatever the number of workers. Labels come from the physics after
the motion; the relation is computed from the settled state and is not read by any motor
program or success test.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pyarrow as pa

from meansend.actions import PROGRAMS, Outcome, Trial
from meansend.config.action import ActionConfig
from meansend.config.simulate import SimulateConfig
from meansend.parallel import map_chunks
from meansend.relations import RELATIONS, relation
from meansend.seeding import scene_rng
from meansend.world.scene import sample_scene
from meansend.world.simulator import Simulator, shared_simulator
from meansend.world.trace import Trace

_vec3 = pa.list_(pa.float64(), 3)
_quat = pa.list_(pa.float64(), 4)
_rgb = pa.list_(pa.uint8(), 3)

UNSETTLED = "unsettled"  # the failure kind of a scene that never came to rest: the arm did not act

TRIALS_SCHEMA = pa.schema([
    pa.field("scene_id", pa.int64(), nullable=False),
    pa.field("seed", pa.int64(), nullable=False),
    pa.field("action", pa.string(), nullable=False),
    pa.field("placement", pa.string(), nullable=False),
    pa.field("other_name", pa.string(), nullable=False),
    pa.field("other_category", pa.string(), nullable=False),
    pa.field("toy_name", pa.string(), nullable=False),
    pa.field("toy_category", pa.string(), nullable=False),
    pa.field("other_color", _rgb, nullable=False),
    pa.field("toy_color", _rgb, nullable=False),
    pa.field("other_position", _vec3, nullable=False),
    pa.field("other_orientation", _quat, nullable=False),
    pa.field("toy_position", _vec3, nullable=False),
    pa.field("toy_orientation", _quat, nullable=False),
    pa.field("robot_joints", pa.list_(pa.float64()), nullable=False),
    pa.field("tool_position", _vec3, nullable=False),
    pa.field("tool_orientation", _quat, nullable=False),
    pa.field("relation", pa.string(), nullable=False),
    pa.field("success", pa.bool_(), nullable=False),
    pa.field("toy_displacement", _vec3, nullable=False),
    pa.field("toy_rise", pa.float64(), nullable=False),
    pa.field("other_displacement", _vec3, nullable=False),
    pa.field("failure", pa.string(), nullable=False),
    pa.field("settle_attempts", pa.int64(), nullable=False),
])
"""One row per trial. Positions (3,) metres and quaternions (x, y, z, w), robot frame, of
the settled initial state, of each object's own frame (the centre of its footprint on its
bottom face; for a rake, its mount on the flange: see `meansend.world.objects`);
robot_joints: every movable joint in pybullet order (radians; the gripper's fingers in
metres) after settling; tool_*: the tcp (gripper fingertips or rake mount) where the
motion's stroke starts; displacements: final minus initial position; toy_rise: metres;
failure: "none" on success, else unsettled, fell, unreachable, collision, missed_grasp,
blocked or no_effect; settle_attempts: how often the scene was drawn until it settled;
placement: the layout the sampler drew (ontop, inside, beside, behind, or near: a beside
draw right next to the other object), which `relation` need not equal."""


@dataclass(frozen=True)
class SimulateJob:
    """What a worker needs besides the scene ids (picklable; the client is made inside)."""

    seed: int
    action: str
    action_cfg: ActionConfig
    simulate: SimulateConfig
    trace_scenes: int = 0  # scenes 0 .. trace_scenes-1 also return their trace
    trace_every: int = 8


@dataclass
class TrialResult:
    """A trial's row (TRIALS_SCHEMA), its trace if it is a sample scene, and the process
    time (core-seconds) and physics steps spent building and settling the scene (every
    attempt) and acting on it."""

    row: dict[str, Any]
    trace: Trace | None = None
    settle_s: float = 0.0
    act_s: float = 0.0
    settle_steps: int = 0
    act_steps: int = 0


def run_trial(sim: Simulator, job: SimulateJob, scene_id: int) -> TrialResult:
    """Draw, settle and act on one scene in `sim`; the trial's row (TRIALS_SCHEMA)."""
    t0 = time.process_time()
    s0 = sim.steps
    rng = scene_rng(job.seed, job.action, scene_id)
    scene = sample_scene(sim, job.action_cfg, rng)
    rel = relation(sim, scene.bodies["other"], scene.bodies["toy"], scene.other_name,
                   scene.toy_name)
    t1 = time.process_time()
    s1 = sim.steps
    trace = Trace.start(sim, scene) if scene_id < job.trace_scenes else None
    sim.trace = trace
    sim.trace_every = job.trace_every
    if scene.settled:
        outcome = PROGRAMS[job.action_cfg.program](Trial(sim, scene, job.action_cfg, scene.arm))
    else:
        zero = np.zeros(3)
        tcp = scene.arm.tcp()
        outcome = Outcome(False, UNSETTLED, zero, 0.0, zero, tcp[0], tcp[1])
    sim.trace = None
    t2 = time.process_time()
    row = {
        "scene_id": scene_id, "seed": job.seed, "action": job.action,
        "placement": scene.placement, "other_name": scene.other_name,
        "other_category": scene.other_category, "toy_name": scene.toy_name,
        "toy_category": "toy", "other_color": list(scene.other_color),
        "toy_color": list(scene.toy_color),
        "other_position": scene.other_position.tolist(),
        "other_orientation": scene.other_orientation.tolist(),
        "toy_position": scene.toy_position.tolist(),
        "toy_orientation": scene.toy_orientation.tolist(),
        "robot_joints": scene.robot_joints.tolist(),
        "tool_position": outcome.tool_position.tolist(),
        "tool_orientation": outcome.tool_orientation.tolist(),
        "relation": rel, "success": outcome.success,
        "toy_displacement": outcome.toy_displacement.tolist(),
        "toy_rise": outcome.toy_rise,
        "other_displacement": outcome.other_displacement.tolist(),
        "failure": outcome.failure, "settle_attempts": scene.attempts,
    }
    return TrialResult(row, trace, t1 - t0, t2 - t1, s1 - s0, sim.steps - s1)


def simulate_chunk(job: SimulateJob, scene_ids: list[int]) -> list[TrialResult]:
    """Run a chunk of scenes with this process's Simulator (one pybullet client)."""
    with shared_simulator(job.simulate) as sim:
        return [run_trial(sim, job, i) for i in scene_ids]


# A spawned worker's start-up costs as much as several trials: fewer trials than this per
# worker run faster in this process.
TRIALS_PER_WORKER = 8


def simulate_trials(job: SimulateJob, trials: int, *, workers: int,
                    chunk_size: int = 8) -> list[TrialResult]:
    """Trials 0 .. trials-1 of `job.action`, in scene order, fanned out over `workers`."""
    return map_chunks(functools.partial(simulate_chunk, job), list(range(trials)),
                      workers=workers, desc=f"simulate {job.action}", chunk_size=chunk_size,
                      min_per_worker=TRIALS_PER_WORKER)


def trials_table(results: Sequence[TrialResult]) -> pa.Table:
    """The TRIALS_SCHEMA table of `results`, in the order given."""
    columns = {f.name: [r.row[f.name] for r in results] for f in TRIALS_SCHEMA}
    return pa.table({name: pa.array(values, TRIALS_SCHEMA.field(name).type)
                     for name, values in columns.items()}, schema=TRIALS_SCHEMA)


def report(table: pa.Table) -> dict[str, Any]:
    """The metrics of reports/simulate/<a>.json: trials, success rate, success by relation."""
    relations = table.column("relation").to_pylist()
    success = table.column("success").to_pylist()
    n = len(success)
    by = {name: {"trials": 0, "success": 0} for name in RELATIONS}
    for rel, ok in zip(relations, success, strict=True):
        by[rel]["trials"] += 1
        by[rel]["success"] += int(ok)
    return {"trials": n, "success_rate": (sum(success) / n) if n else 0.0, "by_relation": by}
