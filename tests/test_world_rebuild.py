"""Repeated rebuilds in one Simulator reuse the table, floor and robot, and leave exactly the
world (bodies, poses, joints, visual shapes, camera image) that a fresh Simulator builds."""

from __future__ import annotations

import numpy as np
import pybullet
import pytest

from meansend.config.simulate import SimulateConfig
from meansend.world import palette, rebuild
from meansend.world.simulator import Simulator

WIDTH, HEIGHT = 96, 72  # a small image: TinyRenderer's cost grows with the pixels


def trial(other: str, toy: str, xy, yaw: float, joints, category: str = "base") -> dict:
    q = [0.0, 0.0, np.sin(yaw / 2), np.cos(yaw / 2)]
    return {"other_name": other, "other_category": category, "toy_name": toy,
            "other_color": palette.OTHER["blue"], "toy_color": palette.TOY["red"],
            "other_position": [xy[0], xy[1], 0.26 if category == "rake" else 0.0],
            "other_orientation": q, "toy_position": [xy[0] + 0.2, xy[1] - 0.1, 0.0],
            "toy_orientation": [0.0, 0.0, 0.0, 1.0], "robot_joints": list(joints)}


ARM = [0.3, -0.4, -0.6, 0.1, 0.9, -0.2]
TRIALS = [
    trial("bowl", "die", (0.7, 0.1), 0.3, [*ARM, 0.06, 0.06]),
    trial("crate", "duck", (0.9, -0.3), 1.2, [-0.2, 0.1, -0.3, 0.0, 0.4, 0.5, 0.02, 0.02]),
    trial("T-rake", "ball", (0.6, 0.0), 0.1, ARM, category="rake"),
    trial("L-hook", "cylinder", (0.5, 0.3), -0.4, [0.5, 0.2, -0.9, 0.0, 0.3, 0.0],
          category="rake"),
    trial("plate", "teddy", (0.8, 0.2), -0.7, [0.0] * 8),
    trial("pot", "lego brick", (0.6, -0.2), 2.0, [*ARM[::-1], 0.0, 0.0]),
]


def snapshot(sim: Simulator, bodies: dict[str, int]) -> dict:
    """Everything about the world that a camera sees, by role rather than by body id."""
    c = sim.client
    view = c.computeViewMatrix((2.3, 0.0, 1.6), (0.7, 0.0, 0.0), (0.0, 0.0, 1.0))
    projection = c.computeProjectionMatrixFOV(43.0, WIDTH / HEIGHT, 0.5, 5.0)
    _, _, rgba, depth, seg = c.getCameraImage(WIDTH, HEIGHT, view, projection,
                                              renderer=pybullet.ER_TINY_RENDERER)
    seg = np.asarray(seg, dtype=np.int64).reshape(HEIGHT, WIDTH)
    role = np.full(seg.shape, -1)
    for index, name in enumerate(sorted(bodies)):
        role[(seg >= 0) & ((seg & 0xFFFFFF) == bodies[name])] = index
    links = {}
    for name, body in bodies.items():
        poses = [c.getBasePositionAndOrientation(body)]
        poses += [c.getLinkState(body, j, computeForwardKinematics=True)[4:6]
                  for j in range(c.getNumJoints(body))]
        shapes = [s[1:] for s in c.getVisualShapeData(body)]  # without the body id
        joints = c.getJointStates(body, list(range(c.getNumJoints(body)))) or []
        links[name] = (poses, shapes, [s[:2] for s in joints])
    return {"rgba": np.asarray(rgba, dtype=np.uint8).tobytes(),
            "depth": np.asarray(depth, dtype=np.float32).tobytes(),
            "roles": role.tobytes(), "links": links, "bodies": c.getNumBodies()}


@pytest.fixture(scope="module")
def fresh() -> list[dict]:
    """Each trial rebuilt in a Simulator of its own."""
    shots = []
    for t in TRIALS:
        with Simulator(SimulateConfig(), visual=True) as sim:
            shots.append(snapshot(sim, rebuild(sim, t)))
    return shots


def test_repeated_rebuilds_equal_fresh_ones_byte_for_byte(fresh) -> None:
    with Simulator(SimulateConfig(), visual=True) as sim:
        for t, expected in zip(TRIALS, fresh, strict=True):
            got = snapshot(sim, rebuild(sim, t))
            assert got["bodies"] == 5
            for key in ("rgba", "depth", "roles"):
                assert got[key] == expected[key], (t["other_name"], key)
            assert got["links"] == expected["links"], t["other_name"]


def test_rebuild_keeps_the_robot_only_while_the_world_is_untouched() -> None:
    with Simulator(SimulateConfig(), visual=True) as sim:
        first = rebuild(sim, TRIALS[0])
        scenery = sim.scenery
        second = rebuild(sim, TRIALS[1])
        assert second["robot"] == first["robot"] and second["table"] == first["table"]
        assert sim.client.getNumBodies() == 5 and sim.scenery.joints is scenery.joints
        rebuild(sim, TRIALS[2])  # the rake robot has no gripper: a new world
        assert not sim.scenery.gripper and sim.scenery.joints.fingers == ()
        rake_robot = sim.scenery
        rebuild(sim, TRIALS[3])  # another rake trial: the rake robot kept
        assert sim.scenery.joints is rake_robot.joints
        sim.load_object("die", palette.TOY["red"], (0.5, 0.5, 0.0), (0, 0, 0, 1))
        again = rebuild(sim, TRIALS[3])  # a stray body: built from nothing, a new robot
        assert sim.scenery.joints is not rake_robot.joints and not sim.scenery.gripper
        assert sim.client.getNumBodies() == 5 and set(again) == set(first)
        sim.reset()
        assert sim.scenery is None
