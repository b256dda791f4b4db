"""`Trace`: the world over an action's time, sampled every few physics steps, for Rerun.

Poses are (T, 7) float64: position (metres) then quaternion (x, y, z, w), robot frame;
robot links (T, L, 7) in the order of `links`. Picklable, so workers can return it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Trace:
    links: list[str]
    link_ids: list[int]
    robot: int
    other: int
    toy: int
    times: list[float] = field(default_factory=list)
    robot_poses: list[np.ndarray] = field(default_factory=list)
    other_poses: list[np.ndarray] = field(default_factory=list)
    toy_poses: list[np.ndarray] = field(default_factory=list)
    link_half_sizes: np.ndarray | None = None  # (L, 3) metres, from the links' start AABBs
    t0: float = 0.0  # simulator time (s) when the action started

    @classmethod
    def start(cls, sim, scene) -> Trace:
        links = [name for name in scene.arm.joints.links if name not in ("base", "tcp")]
        ids = [scene.arm.joints.links[name] for name in links]
        trace = cls(links, ids, scene.bodies["robot"], scene.bodies["other"],
                    scene.bodies["toy"])
        halves = []
        for link in ids:
            lo, hi = sim.client.getAABB(trace.robot, link)
            halves.append((np.array(hi) - np.array(lo)) / 2)
        trace.link_half_sizes = np.array(halves)
        trace.t0 = sim.time
        trace.capture(sim, 0.0)
        return trace

    def capture(self, sim, t: float) -> None:
        c = sim.client
        self.times.append(float(t))
        states = c.getLinkStates(self.robot, self.link_ids, computeForwardKinematics=True)
        self.robot_poses.append(np.array([list(s[0]) + list(s[1]) for s in states]))
        for body, out in ((self.other, self.other_poses), (self.toy, self.toy_poses)):
            pos, orn = sim.pose(body)
            out.append(np.concatenate([pos, orn]))
