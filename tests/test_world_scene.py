"""The scene sampler's layouts: `near` draws put the toy right next to the other object."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from meansend.config.action import ACTION_SCHEMAS, PlacementConfig
from meansend.config.simulate import SimulateConfig
from meansend.world.objects import OBJECTS
from meansend.world.scene import (
    NEAR,
    ROBOT_CLEARANCE,
    draw_layout,
    footprint_radius,
    outline_xy,
)

ANGLES = np.linspace(0.0, 2 * np.pi, 3600, endpoint=False)
DIRECTIONS = np.stack([np.cos(ANGLES), np.sin(ANGLES)])  # (2, 3600)


def separation(a: np.ndarray, b: np.ndarray) -> float:
    """Metres between the convex hulls of two (K, 2) point sets (negative: they overlap),
    up to the 0.1 degree steps of the directions tried."""
    return float(((b @ DIRECTIONS).min(axis=0) - (a @ DIRECTIONS).max(axis=0)).max())


def layouts(action: str, n: int, **placement) -> list:
    cfg = dataclasses.replace(ACTION_SCHEMAS[action](), placement=PlacementConfig(**placement))
    return [draw_layout(np.random.default_rng(i), SimulateConfig(), cfg) for i in range(n)]


@pytest.mark.parametrize("action", ["pull", "unobstruct", "rake-pull"])
def test_near_toys_lie_just_outside_the_other_footprint(action) -> None:
    gap = 0.08
    for layout in layouts(action, 80, beside=1.0, near=1.0, near_gap=gap):
        assert layout.placement == NEAR
        head = action.startswith("rake")
        other = outline_xy(layout.other, layout.other_xy, layout.other_yaw, head=head)
        toy = outline_xy(layout.toy, layout.toy_xy, layout.toy_yaw)
        assert separation(other, toy) > -0.002, layout
        centre = (other.min(axis=0) + other.max(axis=0)) / 2
        reach = np.linalg.norm(other - centre, axis=1).max()
        toy_r = np.linalg.norm(toy - layout.toy_xy, axis=1).max()
        assert np.linalg.norm(layout.toy_xy - centre) <= reach + toy_r + gap + 1e-9
        assert layout.toy_xy[0] >= 0 and np.linalg.norm(layout.toy_xy) >= ROBOT_CLEARANCE


def test_near_share_splits_the_beside_draws_only() -> None:
    drawn = [lay.placement for lay in layouts("push", 400, ontop=0.5, beside=0.5, near=0.5)]
    counts = {name: drawn.count(name) for name in set(drawn)}
    assert set(counts) == {"ontop", "beside", NEAR}
    assert 0.35 < counts[NEAR] / (counts[NEAR] + counts["beside"]) < 0.65
    assert NEAR not in {lay.placement for lay in layouts("push", 100, beside=1.0, near=0.0)}


def test_near_toys_are_much_closer_than_beside_ones() -> None:
    def median_distance(near: float) -> float:
        return float(np.median([np.linalg.norm(lay.toy_xy - lay.other_xy)
                                for lay in layouts("pull", 200, beside=1.0, near=near)]))

    assert median_distance(1.0) < 0.3 < 0.5 < median_distance(0.0)


@pytest.mark.parametrize(("data", "key"), [({"near": 1.5}, "near"),
                                           ({"near_gap": -0.01}, "near_gap"),
                                           ({"spread": 1.2}, "spread")])
def test_bad_near_params_name_their_key(data, key) -> None:
    from meansend.config import to_dataclass
    from meansend.errors import ConfigError

    with pytest.raises(ConfigError, match=f"^actions.pull.placement.{key}: "):
        to_dataclass(ACTION_SCHEMAS["pull"], {"program": "pull", "placement": data},
                     "actions.pull")


def test_inside_is_refused_for_a_partner_without_containers() -> None:
    from meansend.config import to_dataclass
    from meansend.config.action import CONTAINER_PARTNERS, PARTNERS
    from meansend.errors import ConfigError
    from meansend.world.objects import CATEGORIES

    # the config's list of partners with containers is the catalogue's
    assert set(CONTAINER_PARTNERS) == {p for p in PARTNERS
                                       if any(OBJECTS[n].container for n in CATEGORIES[p])}
    for action, partner in (("unobstruct", "obstacle"), ("rake-pull", "rake")):
        with pytest.raises(ConfigError, match=f"^actions.{action}.placement.inside: must be 0 "
                                              f"for partner '{partner}'"):
            to_dataclass(ACTION_SCHEMAS[action], {"program": ACTION_SCHEMAS[action]().program,
                                                  "placement": {"inside": 0.2}},
                         f"actions.{action}")
    assert layouts("pull", 3, inside=1.0, beside=0.0)  # a base can hold the toy


def test_ontop_toys_are_dropped_within_the_spread_of_the_room_on_top() -> None:
    for spread in (0.0, 0.9):
        for layout in layouts("pull", 60, ontop=1.0, beside=0.0, spread=spread):
            lo, hi = OBJECTS[layout.other].bounds
            c, s = np.cos(layout.other_yaw), np.sin(layout.other_yaw)
            local = np.array([[c, s], [-s, c]]) @ (layout.toy_xy - layout.other_xy)
            room = np.maximum((hi[:2] - lo[:2]) / 2 - footprint_radius(layout.toy), 0.0)
            assert (np.abs(local - (lo[:2] + hi[:2]) / 2) <= spread * room + 1e-9).all()
            assert layout.toy_z > hi[2]
