"""Ground-truth relations from poses and contact (docs/SPEC.md section 4)."""

from __future__ import annotations

import math

import numpy as np

from meansend.relations import Pose, classify

UP = np.array([0.0, 0.0, 0.0, 1.0])


def pose(x, y, z=0.0, yaw=0.0) -> Pose:
    return Pose(np.array([x, y, z]), np.array([0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]))


def test_toy_on_the_floor_of_a_bowl_is_inside() -> None:
    assert classify("bowl", pose(0.7, 0.0), "die", pose(0.72, 0.01, 0.01), True) == "inside"


def test_toy_in_a_bowl_that_does_not_touch_it_is_not_inside() -> None:
    assert classify("bowl", pose(0.7, 0.0), "die", pose(0.72, 0.01, 0.01), False) != "inside"


def test_toy_resting_on_a_plate_is_ontop() -> None:
    assert classify("plate", pose(0.7, 0.0), "small cube", pose(0.7, 0.05, 0.015), True) == "ontop"


def test_flat_bases_have_no_inside() -> None:
    assert classify("board", pose(0.7, 0.0), "die", pose(0.7, 0.0, 0.02), True) == "ontop"


def test_toy_behind_a_wall_as_seen_from_the_robot_is_behind() -> None:
    assert classify("wall", pose(0.6, 0.0), "ball", pose(0.9, 0.1), False) == "behind"


def test_toy_behind_but_outside_the_walls_width_is_beside() -> None:
    assert classify("wall", pose(0.6, 0.0), "ball", pose(0.9, 0.5), False) == "beside"


def test_toy_nearer_the_robot_than_the_wall_is_beside() -> None:
    assert classify("wall", pose(0.9, 0.0), "ball", pose(0.6, 0.0), False) == "beside"


def test_toy_in_front_of_a_held_rake_head_is_behind_its_centre() -> None:
    rake = pose(0.5, 0.0, 0.26)
    assert classify("T-rake", rake, "die", pose(0.85, 0.05), False) == "behind"
    assert classify("T-rake", rake, "die", pose(0.85, 0.4), False) == "beside"
