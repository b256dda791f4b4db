"""The nine motor programs on hand-built scenes: outcomes come from the physics."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from meansend.actions import PROGRAMS, Trial
from meansend.config.action import ACTION_SCHEMAS
from meansend.config.simulate import SimulateConfig
from meansend.world import palette
from meansend.world.scene import Layout, build_scene
from meansend.world.simulator import Simulator

BLUE, RED = palette.OTHER["blue"], palette.TOY["red"]


@pytest.fixture(scope="module")
def sim():
    with Simulator(SimulateConfig()) as s:
        yield s


def layout(other, toy, other_xy, toy_xy, *, toy_z=0.01, other_z=0.01, other_yaw=0.0,
           placement="beside") -> Layout:
    return Layout(placement, other, toy, BLUE, RED, np.array(other_xy), other_yaw, other_z,
                  np.array(toy_xy), 0.3, toy_z)


def act(sim, action: str, scene_layout: Layout):
    cfg = ACTION_SCHEMAS[action]()
    scene = build_scene(sim, scene_layout)
    assert scene.settled
    return PROGRAMS[action](Trial(sim, scene, cfg, scene.arm))


CASES = [
    # action, layout, expected success
    ("pull", layout("board", "small cube", (0.8, 0.1), (0.8, 0.1), toy_z=0.03), True),
    ("pull", layout("board", "small cube", (0.8, 0.1), (0.6, -0.5)), False),
    ("push", layout("board", "small cube", (0.7, 0.1), (0.7, 0.1), toy_z=0.03), True),
    ("push", layout("board", "small cube", (0.7, 0.1), (0.9, -0.6)), False),
    ("lift", layout("bowl", "die", (0.7, 0.0), (0.7, 0.0), toy_z=0.09, other_yaw=0.3), True),
    ("lift", layout("bowl", "die", (0.7, 0.0), (0.5, -0.5)), False),
    ("pour", layout("bowl", "ball", (0.7, 0.0), (0.7, 0.0), toy_z=0.09, other_yaw=0.3), True),
    ("pour", layout("bowl", "die", (0.7, 0.0), (0.5, -0.5)), False),  # nothing in the bowl
    ("take", layout("plate", "small cube", (0.5, -0.5), (0.7, 0.2)), True),
    ("take", layout("plate", "small cube", (0.5, -0.5), (1.6, 0.2)), False),  # out of reach
    ("put", layout("bin", "small cube", (0.6, -0.3), (0.7, 0.2)), True),
    ("put", layout("bin", "small cube", (1.6, -0.3), (0.7, 0.2)), False),  # the bin out of reach
    ("unobstruct", layout("block", "small cube", (0.6, 0.0), (0.85, 0.0)), True),
    ("unobstruct", layout("block", "small cube", (0.6, 0.4), (0.85, -0.3)), False),
    ("rake-pull", layout("T-rake", "small cube", (0.5, 0.0), (0.75, 0.0), other_z=0.26), True),
    ("rake-pull", layout("T-rake", "small cube", (0.5, 0.0), (0.75, 0.5), other_z=0.26), False),
    ("rake-push", layout("T-rake", "small cube", (0.5, 0.0), (1.0, 0.0), other_z=0.26), True),
    ("rake-push", layout("T-rake", "small cube", (0.5, 0.0), (1.0, 0.5), other_z=0.26), False),
]


# why these failure cases fail (out of reach, or nothing for the stroke or the tilt to move)
FAILURES = {("pour", False): "no_effect", ("take", False): "unreachable",
            ("put", False): "blocked", ("rake-push", False): "no_effect"}


@pytest.mark.parametrize(("action", "scene_layout", "expected"), CASES,
                         ids=[f"{c[0]}-{'success' if c[2] else 'failure'}" for c in CASES])
def test_program_outcome_follows_from_the_physics(sim, action, scene_layout, expected) -> None:
    outcome = act(sim, action, scene_layout)
    assert outcome.success is expected, outcome
    assert (outcome.failure == "none") is expected
    assert outcome.failure == FAILURES.get((action, expected), outcome.failure)
    assert outcome.toy_displacement.shape == (3,) and outcome.tool_orientation.shape == (4,)


def test_every_action_has_a_program_and_a_schema() -> None:
    assert set(PROGRAMS) == set(ACTION_SCHEMAS) == {
        "pull", "push", "lift", "pour", "take", "put", "unobstruct", "rake-pull", "rake-push"}


def test_flat_bases_cannot_be_grasped_at_the_rim(sim) -> None:
    outcome = act(sim, "lift", layout("plate", "die", (0.7, 0.0), (0.7, 0.0), toy_z=0.03))
    assert not outcome.success and outcome.failure == "missed_grasp"


def test_outcome_does_not_depend_on_the_layout_label(sim) -> None:
    """Nothing reads the drawn layout (or the relation): the same poses, the same outcome."""
    poses = layout("board", "small cube", (0.8, 0.1), (0.8, 0.1), toy_z=0.03)
    outcomes, labels = [], []
    for placement in ("ontop", "behind"):
        scene = build_scene(sim, dataclasses.replace(poses, placement=placement))
        assert scene.settled
        labels.append(scene.placement)
        outcomes.append(PROGRAMS["pull"](Trial(sim, scene, ACTION_SCHEMAS["pull"](), scene.arm)))
    assert labels == ["ontop", "behind"]  # the label the scene (and trials.parquet) carries changed
    np.testing.assert_array_equal(outcomes[0].toy_displacement, outcomes[1].toy_displacement)
    assert outcomes[0].success == outcomes[1].success
    assert outcomes[0].failure == outcomes[1].failure
