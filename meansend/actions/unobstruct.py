"""unobstruct: push the obstacle sideways, out of the straight path from robot to toy.

The path is the gripper's: rays from near the robot base to the toy's centre, at two
heights and offset sideways by the gripper's half width; it is blocked when a ray meets the
obstacle before the toy. Success: blocked before, free after, the toy moved less than
`max_toy_motion`.
"""

from __future__ import annotations

import numpy as np

from meansend.actions.program import WORK_SPEED, Outcome, Trial, finish, yaw_of

RAY_START = 0.25  # metres from the base: outside the robot's own links
RAY_OFFSETS = (-0.04, 0.0, 0.04)
RAY_HEIGHTS = (0.02, 0.06)


def path_blocked(trial: Trial) -> bool:
    toy = trial.centre("toy")
    u = toy[:2] / max(float(np.linalg.norm(toy[:2])), 1e-9)
    side = np.array([-u[1], u[0]])
    starts, ends = [], []
    for offset in RAY_OFFSETS:
        for height in RAY_HEIGHTS:
            a = np.r_[u * RAY_START + side * offset, height]
            b = np.r_[toy[:2] + side * offset, height]
            starts.append(a.tolist())
            ends.append(b.tolist())
    hits = trial.sim.client.rayTestBatch(starts, ends)
    return any(hit[0] == trial.other for hit in hits)


def run(trial: Trial) -> Outcome:
    cfg = trial.cfg
    blocked_before = path_blocked(trial)
    toy_xy = trial.centre("toy")[:2]
    c = trial.centre("other")
    u = c[:2] / max(float(np.linalg.norm(c[:2])), 1e-9)
    v = np.array([-u[1], u[0]])
    # push towards the side of the path the obstacle already leans to
    s = 1.0 if toy_xy[0] * c[1] - toy_xy[1] * c[0] >= 0 else -1.0
    behind, ahead = trial.extent("other", s * v)
    start = c[:2] - s * v * (behind + cfg.margin)
    trial.arm.close_fingers()
    trial.approach(start, yaw_of(u), cfg.tool_height)
    pos, orn = trial.arm.tcp()
    end = pos.copy()
    end[:2] += s * v * cfg.push_distance
    trial.move(end, orn, speed=WORK_SPEED)
    trial.retreat(0.3)
    trial.rest(cfg.wait_steps)
    toy_moved = float(np.linalg.norm(trial.sim.pose(trial.toy)[0] - trial.scene.toy_position))
    success = blocked_before and not path_blocked(trial) and toy_moved < cfg.max_toy_motion
    return finish(trial, success)

