"""`Arm`: the loaded robot and its naive motor primitives (docs/SPEC.md section 3).

Targets are tcp poses in the robot frame (metres, quaternions x, y, z, w); joint angles
come from pybullet's `calculateInverseKinematics`, and the joints are driven to them under
position control, a waypoint at a time along a straight line: no path planning, so the arm
may hit things, and a target out of reach is simply not reached.
A grasp closes the fingers; it holds when both fingers press on the object from opposite
sides (contact normals along the closing axis), and is then kept by a fixed constraint of
limited force, as suction is in ravens: a pinch that the fingers alone could not hold in
pybullet without fine tuning of contact stiffness.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from meansend.world.bullet import pybullet
from meansend.world.objects import OBJECTS
from meansend.world.robot import FINGER_TRAVEL, RobotJoints, down
from meansend.world.simulator import Simulator

HOME_TCP = (0.25, 0.0, 0.75)  # metres: arm raised above its base, clear of every scene
IK_EVERY = 4  # steps between waypoints
ARM_FORCE = 600.0  # N m per joint
FINGER_FORCE = 40.0  # N per finger
POSITION_GAIN = 0.25
GRASP_FORCE = 60.0  # N: the most the grasp constraint pulls with


@dataclass
class Motion:
    """What a motion did: the tcp's final distance to its target, arm links that hit things."""

    error: float = 0.0
    arm_contact: bool = False
    steps: int = 0


@dataclass
class Arm:
    sim: Simulator
    body: int
    joints: RobotJoints
    gripper: bool
    grasp: int | None = None
    rake: int | None = None
    rest: list[float] = field(default_factory=list)  # IK null-space rest pose
    opening: float = FINGER_TRAVEL  # metres per finger: where the fingers are driven to
    watched: tuple[int, ...] = ()  # bodies whose contact with the arm's links counts as a hit

    @classmethod
    def load(cls, sim: Simulator, *, gripper: bool) -> Arm:
        body, joints = sim.load_robot(gripper=gripper)
        arm = cls(sim, body, joints, gripper)
        arm.rest = [0.0] * len(joints.movable)
        return arm

    # --- kinematic set-up (before physics runs) ---
    def reset_joints(self, q: np.ndarray) -> None:
        """Set every movable joint (pybullet order) to `q`, at rest, with no physics."""
        for j, value in zip(self.joints.movable, q, strict=True):
            self.sim.client.resetJointState(self.body, j, float(value))

    def reset_to(self, position, orientation, iterations: int = 8) -> float:
        """Place the arm (no physics) with its tcp at the pose; returns the remaining error."""
        q = np.zeros(len(self.joints.movable))
        if self.gripper:
            q[[self.joints.movable.index(f) for f in self.joints.fingers]] = FINGER_TRAVEL
        self.reset_joints(q)
        for _ in range(iterations):
            q = self.ik(position, orientation)
            self.reset_joints(q)
        self.rest = list(q)
        return float(np.linalg.norm(self.tcp()[0] - np.asarray(position)))

    def reset_home(self) -> None:
        """The arm at HOME_TCP. Its joints there are solved once per Simulator: the robot is
        the same in every scene, so every solution would be the same."""
        q = self.sim.home.get(self.gripper)
        if q is None:
            self.reset_to(HOME_TCP, down(0.0))
            self.sim.home[self.gripper] = np.array(self.rest)
        else:
            self.reset_joints(q)
            self.rest = list(q)

    def ik(self, position, orientation) -> np.ndarray:
        """(J,) joint positions for the tcp pose, from the current joint state."""
        lower, upper, ranges = self.joints.limits
        q = self.sim.client.calculateInverseKinematics(
            self.body, self.joints.tcp, tuple(map(float, position)),
            tuple(map(float, orientation)), lowerLimits=lower, upperLimits=upper,
            jointRanges=ranges, restPoses=self.rest, maxNumIterations=20,
            residualThreshold=1e-4)
        return np.array(q)

    def joint_positions(self) -> np.ndarray:
        """(J,) float64: every movable joint (radians; fingers in metres), pybullet order."""
        states = self.sim.client.getJointStates(self.body, list(self.joints.movable))
        return np.array([s[0] for s in states])

    def tcp(self) -> tuple[np.ndarray, np.ndarray]:
        """The tcp's (3,) position and (4,) quaternion, robot frame."""
        state = self.sim.client.getLinkState(self.body, self.joints.tcp,
                                             computeForwardKinematics=True)
        return np.array(state[4]), np.array(state[5])

    # --- driven motion ---
    def _drive(self, q: np.ndarray) -> None:
        c = self.sim.client
        n = len(self.joints.arm)
        c.setJointMotorControlArray(self.body, list(self.joints.arm), pybullet.POSITION_CONTROL,
                                    targetPositions=list(q[:n]), forces=[ARM_FORCE] * n,
                                    positionGains=[POSITION_GAIN] * n)

    def _fingers(self, opening: float, force: float = FINGER_FORCE) -> None:
        self.opening = opening
        if self.gripper:
            self.sim.client.setJointMotorControlArray(
                self.body, list(self.joints.fingers), pybullet.POSITION_CONTROL,
                targetPositions=[opening] * 2, forces=[force] * 2)

    def hold(self) -> None:
        """Drive every joint to where it is now, fingers open: the arm keeps its pose."""
        self._drive(self.joint_positions())
        self._fingers(FINGER_TRAVEL)

    def _arm_hits(self) -> bool:
        wrist = self.joints.links["link5"]
        c = self.sim.client
        for other in self.watched:
            for point in c.getContactPoints(bodyA=self.body, bodyB=other):
                if point[3] < wrist:
                    return True
        return False

    def move(self, position, orientation, *, speed: float | None = None,
             max_steps: int = 600, tilt_to=None) -> Motion:
        """Drive the tcp along a straight line to the pose at `speed` (m/s), then let the
        joints converge; `tilt_to` is an orientation reached gradually on the way."""
        dt = self.sim.cfg.time_step
        speed = speed or self.sim.cfg.arm_speed
        start, start_orn = self.tcp()
        target = np.asarray(position, dtype=np.float64)
        end_orn = orientation if tilt_to is None else tilt_to
        n = max(IK_EVERY, int(math.ceil(np.linalg.norm(target - start) / speed / dt)))
        if tilt_to is not None:
            n = max(n, int(1.0 / dt))
        motion = Motion()
        c = self.sim.client
        step = 0
        while step < min(n, max_steps):
            step += IK_EVERY
            f = min(1.0, step / n)
            orn = c.getQuaternionSlerp(orientation, end_orn, f) if tilt_to is not None \
                else orientation
            self._drive(self.ik(start + f * (target - start), orn))
            self.sim.step(IK_EVERY)
            motion.arm_contact |= self._arm_hits()
        q = self.ik(target, end_orn)
        for _ in range(max(1, (max_steps - step) // IK_EVERY)):
            self._drive(q)
            self.sim.step(IK_EVERY)
            step += IK_EVERY
            if np.linalg.norm(self.tcp()[0] - target) < 0.01 or step >= n + 32:
                break
        motion.arm_contact |= self._arm_hits()
        motion.error = float(np.linalg.norm(self.tcp()[0] - target))
        motion.steps = step
        return motion

    def place(self, position, orientation, iterations: int = 8) -> Motion:
        """Put the tcp at the pose with no physics, as `reset_to` does but from the joints
        as they are, the fingers where they are driven, every joint at rest and held there:
        the end of a free-space move. Motion.steps: the steps that the line alone would
        take at `arm_speed`; arm_contact: the arm or tool would overlap an object there."""
        dt = self.sim.cfg.time_step
        start = self.tcp()[0]
        target = np.asarray(position, dtype=np.float64)
        fingers = [self.joints.movable.index(f) for f in self.joints.fingers]
        q = self.joint_positions()
        for _ in range(iterations):
            q = self.ik(target, orientation)
            q[fingers] = self.opening
            self.reset_joints(q)
        self._drive(q)
        c = self.sim.client
        motion = Motion()
        motion.arm_contact = any(c.getClosestPoints(self.body, other, 0.0)
                                 for other in self.watched)
        motion.error = float(np.linalg.norm(self.tcp()[0] - target))
        motion.steps = max(IK_EVERY, int(math.ceil(np.linalg.norm(target - start)
                                                   / self.sim.cfg.arm_speed / dt)))
        return motion

    # --- gripper ---
    def open(self, steps: int = 24, gap: float | None = None) -> None:
        """Release any grasp and open the fingers to `gap` metres (default: fully)."""
        if self.grasp is not None:
            self.sim.client.removeConstraint(self.grasp)
            self.grasp = None
        self._fingers(FINGER_TRAVEL if gap is None else min(gap / 2, FINGER_TRAVEL))
        self.sim.step(steps)

    def close_fingers(self, steps: int = 1) -> None:
        """Close the fingers on nothing: the closed gripper as a pusher."""
        self._fingers(0.0)
        self.sim.step(steps)

    def closing_axis(self, orientation=None) -> np.ndarray:
        """(3,) unit vector, robot frame: the axis the fingers close along (the tool's y) at
        the tool `orientation` (a quaternion; the tool's present one if None)."""
        if orientation is None:
            orientation = self.tcp()[1]
        return np.array(self.sim.client.getMatrixFromQuaternion(orientation)).reshape(3, 3)[:, 1]

    def close_on(self, body: int, steps: int = 60) -> bool:
        """Close the fingers; True (and the object held) if both press on `body` from
        opposite sides along the closing axis."""
        self._fingers(0.0)
        self.sim.step(steps)
        c = self.sim.client
        axis = self.closing_axis()
        pressing = []
        for finger, sign in zip(self.joints.fingers, (1.0, -1.0), strict=True):
            points = c.getContactPoints(bodyA=self.body, bodyB=body, linkIndexA=finger)
            pressing.append(any(sign * float(np.dot(p[7], axis)) > 0.5 for p in points))
        if not all(pressing):
            return False
        tcp_pos, tcp_orn = self.tcp()
        obj_pos, obj_orn = c.getBasePositionAndOrientation(body)
        inv_pos, inv_orn = c.invertTransform(tcp_pos, tcp_orn)
        rel_pos, rel_orn = c.multiplyTransforms(inv_pos, inv_orn, obj_pos, obj_orn)
        self.grasp = c.createConstraint(self.body, self.joints.tcp, body, -1,
                                        pybullet.JOINT_FIXED, (0, 0, 0), rel_pos, (0, 0, 0),
                                        rel_orn, (0, 0, 0, 1))
        c.changeConstraint(self.grasp, maxForce=GRASP_FORCE)
        return True

    def holding(self, body: int) -> bool:
        """The grasp holds `body` and a finger still touches it."""
        if self.grasp is None:
            return False
        c = self.sim.client
        return any(c.getContactPoints(bodyA=self.body, bodyB=body, linkIndexA=f)
                   for f in self.joints.fingers)

    # --- rake ---
    def attach_rake(self, name: str, colour) -> int:
        """Load rake `name` at the flange (its frame = tcp frame turned upside down) and fix
        it there; the robot and the rake never collide with each other."""
        c = self.sim.client
        pos, orn = self.tcp()
        flip = (1.0, 0.0, 0.0, 0.0)  # half turn about x: the rake's z up when the tcp points down
        _, rake_orn = c.multiplyTransforms(pos, orn, (0, 0, 0), flip)
        rake = self.sim.load_object(name, colour, pos, rake_orn)
        for link in range(-1, c.getNumJoints(self.body)):
            c.setCollisionFilterPair(self.body, rake, link, -1, 0)
        # constraint frames are relative to the centre of mass: the mount is at -com there
        mount = tuple(-OBJECTS[name].com)
        self.rake = c.createConstraint(self.body, self.joints.tcp, rake, -1, pybullet.JOINT_FIXED,
                                       (0, 0, 0), (0, 0, 0), mount, flip, (0, 0, 0, 1))
        c.changeConstraint(self.rake, maxForce=5000.0)
        return rake


def rake_head_depth(name: str) -> float:
    """How far (m) below the mount the rake's lowest point lies."""
    return float(-OBJECTS[name].bounds[0][2])
