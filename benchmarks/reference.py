"""The fixed reference workload that benchmarks measure against, so that figures taken on
different days (the machines' speed varies) can be compared.

One reference unit is the time of 1,000 `stepSimulation()` calls of pybullet_data's
`xarm/xarm6_robot.urdf` with a fixed base on `plane.urdf`, gravity -9.81, every joint under
position control to 0.3 rad, at pybullet's default 1/240 s step: the best of five repeats.
"""

from __future__ import annotations

import time

import pybullet_data

from meansend.world.bullet import BulletClient, pybullet, quiet_c_output  # without C banners

STEPS = 1000
REPEATS = 5


def reference_unit_seconds(repeats: int = REPEATS) -> float:
    """Process seconds of one reference unit (1,000 steps), best of `repeats`."""
    with quiet_c_output():
        client = BulletClient(connection_mode=pybullet.DIRECT)
    try:
        client.setAdditionalSearchPath(pybullet_data.getDataPath())
        client.setGravity(0.0, 0.0, -9.81)
        client.loadURDF("plane.urdf")
        robot = client.loadURDF("xarm/xarm6_robot.urdf", useFixedBase=True)
        joints = [j for j in range(client.getNumJoints(robot))
                  if client.getJointInfo(robot, j)[2] != pybullet.JOINT_FIXED]
        client.setJointMotorControlArray(robot, joints, pybullet.POSITION_CONTROL,
                                         targetPositions=[0.3] * len(joints))
        best = float("inf")
        for _ in range(repeats):
            start = time.process_time()
            for _ in range(STEPS):
                client.stepSimulation()
            best = min(best, time.process_time() - start)
        return best
    finally:
        client.disconnect()


if __name__ == "__main__":
    import argparse

    argparse.ArgumentParser(description=__doc__.splitlines()[0]).parse_args()
    print(f"reference unit: {1e3 * reference_unit_seconds():.2f} ms (1,000 steps, best of {REPEATS})")
