"""`Trace`: the world over an action's time, sampled every few physics steps, for Rerun.

Object poses are (7,) float64: position (metres) then quaternion (x, y, z, w), of the
object's URDF frame in the robot frame; robot link poses are (L, 7) float64, the same for
each link's URDF frame, in the order of `links`, so that the viewer can draw the link's
visual meshes where the physics put them. Picklable, so workers can return it.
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
    robot_scale: float = 1.0  # simulate.robot_scale: the arm URDF's length scale
    gripper: bool = True  # the two-finger gripper (False: the rake robot's bare flange)
    t0: float = 0.0  # simulator time (s) when the action started
    times: list[float] = field(default_factory=list)
    link_poses: list[np.ndarray] = field(default_factory=list)
    other_poses: list[np.ndarray] = field(default_factory=list)
    toy_poses: list[np.ndarray] = field(default_factory=list)

    @classmethod
    def start(cls, sim, scene) -> Trace:
        """A trace of `scene` from now on (the first sample at sim_time 0)."""
        names = [name for name in scene.arm.joints.links if name not in ("base", "tcp")]
        trace = cls(names, [scene.arm.joints.links[n] for n in names], scene.bodies["robot"],
                    scene.bodies["other"], scene.bodies["toy"],
                    robot_scale=float(sim.cfg.robot_scale), gripper="left_finger" in names,
                    t0=sim.time)
        trace.capture(sim)
        return trace

    def capture(self, sim) -> None:
        c = sim.client
        self.times.append(float(sim.time - self.t0))
        states = c.getLinkStates(self.robot, self.link_ids, computeForwardKinematics=True)
        self.link_poses.append(np.array([(*state[4], *state[5]) for state in states]))
        for body, out in ((self.other, self.other_poses), (self.toy, self.toy_poses)):
            pos, orn = sim.pose(body)
            out.append(np.concatenate([pos, orn]))
