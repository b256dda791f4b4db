"""The reference workload that every benchmark's figures are divided by.

    .venv/bin/python benchmarks/reference.py

pybullet_data's `xarm/xarm6_robot.urdf` with a fixed base on `plane.urdf`, gravity -9.81,
every joint under position control to 0.3 rad, `stepSimulation()` at the default 1/240 s.
One reference unit is the process time (core-seconds) of 1,000 such steps, the best of five
repeats, each in a freshly reset world. Timed in the same run as what it is compared with,
it makes figures from machines and evenings of different load comparable: a figure in
reference units is how many of those 1,000-step runs the same core did in the same time.
"""

from __future__ import annotations

import time

import pybullet_data

from meansend.world.bullet import connect_direct, pybullet

STEPS = 1000
REPEATS = 5
TARGET = 0.3  # radians, every joint


def _build(client) -> int:
    client.resetSimulation()
    client.setGravity(0.0, 0.0, -9.81)
    data = pybullet_data.getDataPath()
    client.loadURDF(f"{data}/plane.urdf")
    robot = client.loadURDF(f"{data}/xarm/xarm6_robot.urdf", useFixedBase=True)
    joints = [j for j in range(client.getNumJoints(robot))
              if client.getJointInfo(robot, j)[2] != pybullet.JOINT_FIXED]
    client.setJointMotorControlArray(robot, joints, pybullet.POSITION_CONTROL,
                                     targetPositions=[TARGET] * len(joints))
    return robot


def reference_unit_seconds(repeats: int = REPEATS) -> float:
    """Core-seconds of 1,000 steps of the reference workload, the best of `repeats`."""
    client = connect_direct()
    try:
        best = float("inf")
        for _ in range(repeats):
            _build(client)
            start = time.process_time()
            for _ in range(STEPS):
                client.stepSimulation()
            best = min(best, time.process_time() - start)
        return best
    finally:
        client.disconnect()


if __name__ == "__main__":
    print(f"reference unit: {reference_unit_seconds() * 1e3:.2f} ms "
          f"({STEPS} steps of the xArm6 on a plane, best of {REPEATS})")
