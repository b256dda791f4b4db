"""The world: objects, palette, robot reach, scene settling, and rebuilding a scene."""

from __future__ import annotations

import numpy as np
import pytest

from meansend.config.simulate import SimulateConfig
from meansend.world import palette, rebuild
from meansend.world.arm import Arm
from meansend.world.objects import CATEGORIES, OBJECTS
from meansend.world.robot import compact_obj, down, robot_urdf
from meansend.world.scene import Layout, build_scene
from meansend.world.simulator import Simulator


@pytest.fixture(scope="module")
def sim():
    with Simulator(SimulateConfig()) as s:
        yield s


def test_catalogue_has_the_29_objects_of_design_in_four_categories() -> None:
    assert len(OBJECTS) == 29
    assert {k: len(v) for k, v in CATEGORIES.items()} == {"base": 9, "toy": 10, "obstacle": 6,
                                                           "rake": 5}
    assert set(CATEGORIES["base"]) & set(CATEGORIES["toy"]) == {"cup"}
    assert set(OBJECTS) == set().union(*CATEGORIES.values())
    for spec in OBJECTS.values():
        assert 0.005 < spec.mass < 5.0, spec.name
        extent = spec.bounds[1] - spec.bounds[0]
        assert (extent > 0.01).all() and (extent < 0.6).all(), spec.name


def test_every_object_loads_with_all_its_parts(sim) -> None:
    """The 16-sub-shape limit of createCollisionShapeArray does not apply to URDF links."""
    sim.reset()
    assert max(len(spec.parts) for spec in OBJECTS.values()) > 16
    for i, (name, spec) in enumerate(OBJECTS.items()):
        body = sim.load_object(name, palette.OTHER["blue"], (0.2 * i, 1.0, 0.5), (0, 0, 0, 1))
        shapes = sim.client.getCollisionShapeData(body, -1)
        assert len(shapes) == len(spec.parts), name


def test_palette_colours_are_distinct_and_far_from_table_floor_robot() -> None:
    colours = np.array(list(palette.PALETTE.values()), dtype=float)
    assert len({tuple(c) for c in colours}) == len(colours)
    assert set(palette.OTHER).isdisjoint(palette.TOY)
    for scenery in (palette.TABLE, palette.FLOOR, palette.ROBOT):
        assert np.linalg.norm(colours - np.array(scenery), axis=1).min() > 100


@pytest.mark.parametrize("target", [(0.5, 0.0, 0.05), (1.1, 0.3, 0.05), (0.3, -0.9, 0.1)])
def test_arm_reaches_targets_across_the_workspace(sim, target) -> None:
    sim.reset()
    arm = Arm.load(sim, gripper=True)
    assert arm.reset_to(target, down(0.4)) < 0.01


def test_arm_does_not_reach_beyond_1_3_m(sim) -> None:
    sim.reset()
    arm = Arm.load(sim, gripper=True)
    assert arm.reset_to((1.45, 0.0, 0.05), down(0.0)) > 0.1


def test_driven_motion_follows_a_straight_line_to_the_target(sim) -> None:
    sim.reset()
    arm = Arm.load(sim, gripper=True)
    arm.reset_home()
    arm.hold()
    motion = arm.move((0.7, 0.2, 0.2), down(0.3))
    assert motion.error < 0.01 and not motion.arm_contact


def test_placing_the_arm_puts_the_tcp_at_the_pose_without_physics(sim) -> None:
    sim.reset()
    arm = Arm.load(sim, gripper=True)
    arm.reset_home()
    arm.hold()
    steps = sim.steps
    motion = arm.place((0.7, 0.2, 0.2), down(0.3))
    assert sim.steps == steps  # no physics step
    assert motion.error < 0.01 and not motion.arm_contact
    assert np.allclose(arm.tcp()[0], (0.7, 0.2, 0.2), atol=0.01)
    # the steps a driven move at arm_speed would have taken, for the trial's time budget
    assert motion.steps > 0.5 / sim.cfg.arm_speed / sim.cfg.time_step


def test_placing_the_arm_into_an_object_reports_the_overlap(sim) -> None:
    sim.reset()
    arm = Arm.load(sim, gripper=True)
    arm.reset_home()
    block = sim.load_object("block", palette.OTHER["green"], (0.7, 0.0, 0.0), (0, 0, 0, 1))
    arm.watched = (block,)
    assert arm.place((0.7, 0.0, 0.1), down(0.0)).arm_contact


def test_rest_stops_once_the_objects_are_still_and_not_before(sim) -> None:
    scene = build_scene(sim, _layout())
    bodies = (scene.bodies["other"], scene.bodies["toy"])
    assert sim.rest(bodies, 240) == 24  # settled: two still checks, 12 steps apart
    sim.client.resetBaseVelocity(scene.bodies["toy"], (0.0, 0.0, 1.0))
    assert 24 < sim.rest(bodies, 240) < 240  # thrown up, it falls back and comes to rest
    sim.client.resetBaseVelocity(scene.bodies["toy"], (0.0, 0.0, 2.0))
    assert sim.rest(bodies, 12) == 12  # never longer than asked


def test_robot_base_and_objects_on_the_table_make_no_contact_pairs(sim) -> None:
    """The welded base never collides with the table, and the floor is a slab under the
    table, not an infinite plane, so nothing resting on the table pairs with it."""
    scene = build_scene(sim, _layout())
    c = sim.client
    for link in scene.arm.joints.fixed:
        assert not c.getContactPoints(bodyA=scene.bodies["robot"], bodyB=scene.bodies["table"],
                                      linkIndexA=link)
    lo, hi = c.getAABB(scene.bodies["toy"])
    assert scene.bodies["floor"] not in {b for b, _ in c.getOverlappingObjects(lo, hi) or ()}


def test_compact_collision_meshes_give_the_robot_the_same_hulls(tmp_path) -> None:
    """The compact copies of the xArm's collision meshes load as the same convex pieces
    (the same vertices in every link, the same bounding boxes) as pybullet_data's files."""
    full, compact = tmp_path / "full.urdf", tmp_path / "compact.urdf"
    full.write_text(robot_urdf(1.7, gripper=True, visual=False))
    compact.write_text(robot_urdf(1.7, gripper=True, visual=False, meshes=tmp_path))
    assert full.read_text() != compact.read_text()
    loaded = []
    with Simulator(SimulateConfig()) as s:
        c = s.client
        for path in (full, compact):
            body = c.loadURDF(str(path), (0, 0, 0), useFixedBase=True)
            links = range(-1, c.getNumJoints(body))
            loaded.append(([sorted(c.getMeshData(body, link)[1]) for link in links],
                           [c.getAABB(body, link) for link in links]))
    assert loaded[0] == loaded[1]
    assert sum(len(v) for v in loaded[0][0]) > 1000


def test_compact_obj_names_each_vertex_once_and_refuses_foreign_faces() -> None:
    text = "o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 2 3 4\n" \
           "o b\nv 2 0 0\nv 3 0 0\nv 2 1 0\nf 5 6 7\nf 7 6 5\n"
    assert compact_obj(text) == ("o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 4 4 4\n"
                                 "o b\nv 2 0 0\nv 3 0 0\nv 2 1 0\nf 5 6 7\n")
    with pytest.raises(ValueError, match="'b'"):
        compact_obj(text.replace("f 7 6 5", "f 7 6 1"))


def _layout(other="bowl", toy="die", toy_xy=(0.7, 0.0), toy_z=0.09) -> Layout:
    return Layout("inside", other, toy, palette.OTHER["green"], palette.TOY["red"],
                  np.array([0.7, 0.0]), 0.3, 0.01, np.array(toy_xy), 0.0, toy_z)


def test_a_dropped_toy_settles_inside_the_bowl(sim) -> None:
    scene = build_scene(sim, _layout())
    assert scene.settled
    assert np.linalg.norm(scene.toy_position[:2] - [0.7, 0.0]) < 0.03
    assert scene.toy_position[2] < OBJECTS["bowl"].rim
    assert abs(scene.other_position[2]) < 0.005


def test_rebuild_reproduces_the_settled_state_exactly(sim) -> None:
    scene = build_scene(sim, _layout())
    trial = {"other_name": "bowl", "other_category": "base", "toy_name": "die",
             "other_color": scene.other_color, "toy_color": scene.toy_color,
             "other_position": scene.other_position, "other_orientation": scene.other_orientation,
             "toy_position": scene.toy_position, "toy_orientation": scene.toy_orientation,
             "robot_joints": scene.robot_joints}
    with Simulator(SimulateConfig(), visual=True) as fresh:
        bodies = rebuild(fresh, trial)
        assert set(bodies) == {"robot", "table", "floor", "other", "toy"}
        for role in ("other", "toy"):
            pos, orn = fresh.pose(bodies[role])
            np.testing.assert_allclose(pos, getattr(scene, f"{role}_position"), atol=1e-6)
            np.testing.assert_allclose(orn, getattr(scene, f"{role}_orientation"), atol=1e-6)
        arm = Arm(fresh, bodies["robot"], scene.arm.joints, True)
        np.testing.assert_allclose(arm.joint_positions(), scene.robot_joints, atol=1e-6)
        colours = {s[1]: s[7] for s in fresh.client.getVisualShapeData(bodies["toy"])}
        np.testing.assert_allclose(colours[-1][:3], np.array(scene.toy_color) / 255, atol=1e-6)


def test_rake_scenes_hold_the_rake_at_the_flange(sim) -> None:
    layout = Layout("behind", "T-rake", "small cube", palette.OTHER["blue"], palette.TOY["red"],
                    np.array([0.5, 0.0]), 0.0, 0.26, np.array([0.8, 0.0]), 0.0, 0.01)
    scene = build_scene(sim, layout)
    assert scene.settled
    tcp, _ = scene.arm.tcp()
    np.testing.assert_allclose(scene.other_position, tcp, atol=0.005)
    assert scene.other_position[2] > 0.2
    trial = {"other_name": "T-rake", "other_category": "rake", "toy_name": "small cube",
             "other_color": scene.other_color, "toy_color": scene.toy_color,
             "other_position": scene.other_position, "other_orientation": scene.other_orientation,
             "toy_position": scene.toy_position, "toy_orientation": scene.toy_orientation,
             "robot_joints": scene.robot_joints}
    with Simulator(SimulateConfig()) as fresh:
        bodies = rebuild(fresh, trial)
        np.testing.assert_allclose(fresh.pose(bodies["other"])[0], scene.other_position,
                                   atol=1e-6)
        state = fresh.client.getLinkState(bodies["robot"], scene.arm.joints.tcp,
                                          computeForwardKinematics=True)
        np.testing.assert_allclose(state[4], tcp, atol=1e-6)


def test_rebuild_names_the_missing_column(sim) -> None:
    from meansend.errors import ArtifactError

    with pytest.raises(ArtifactError, match="robot_joints"):
        rebuild(sim, {"other_name": "plate", "other_category": "base", "toy_name": "die",
                      "other_color": (1, 2, 3), "toy_color": (1, 2, 3),
                      "other_position": (0, 0, 0), "other_orientation": (0, 0, 0, 1),
                      "toy_position": (0, 0, 0), "toy_orientation": (0, 0, 0, 1)})
