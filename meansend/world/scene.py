"""Scene sampling: two objects placed by the action's layout mixture, then settled.

`sample_scene` draws everything from the scene's generator (objects, colours, layout,
poses), builds the world in a freshly reset Simulator, lets it settle, and returns the
settled initial state with the live body ids. A scene whose settling fails (an object fell
off the table, or still moves after `settle_max_steps`) is drawn again from the same
generator, so the outcome is deterministic; after `settle_attempts` the last attempt is
returned with `settled=False`.
A share of the `beside` draws (`placement.near`) puts the toy right next to the other
object instead of anywhere, recorded as placement "near": without them almost every toy
that an action leaves behind would lie far from the other object, and every toy it moves
near it, so that the distance alone would tell the outcome.
Positions (3,) float64 metres and quaternions (x, y, z, w) in the robot frame.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from meansend.config.action import ActionConfig
from meansend.world import palette
from meansend.world.arm import Arm
from meansend.world.objects import CATEGORIES, OBJECTS
from meansend.world.robot import down
from meansend.world.simulator import Simulator

LAYOUTS = ("ontop", "inside", "beside", "behind")
NEAR = "near"  # the placement recorded for a `beside` draw right next to the other object
SETTLE_CHUNK = 12
ROBOT_CLEARANCE = 0.3  # metres: a toy placed `near` keeps its centre this far from the base


@dataclass
class Scene:
    """A scene's initial state, as trials.parquet stores it, plus the live body ids."""

    placement: str
    other_name: str
    other_category: str
    toy_name: str
    other_color: tuple[int, int, int]
    toy_color: tuple[int, int, int]
    other_position: np.ndarray
    other_orientation: np.ndarray
    toy_position: np.ndarray
    toy_orientation: np.ndarray
    robot_joints: np.ndarray  # (J,) radians or metres, every movable joint, pybullet order
    settled: bool
    attempts: int
    settle_steps: int
    bodies: dict[str, int] = field(default_factory=dict)
    arm: Arm | None = None


def yaw_quat(yaw: float) -> np.ndarray:
    return np.array([0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)])


def footprint_radius(name: str) -> float:
    """Radius (m) of the circle about the frame origin that holds the object's footprint."""
    lo, hi = OBJECTS[name].bounds
    return float(np.hypot(np.maximum(-lo[:2], hi[:2])[0], np.maximum(-lo[:2], hi[:2])[1]))


def _polar(r: float, bearing: float) -> np.ndarray:
    return np.array([r * math.cos(bearing), r * math.sin(bearing)])


def _local_to_world(xy: np.ndarray, centre: np.ndarray, yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return centre + np.array([c * xy[0] - s * xy[1], s * xy[0] + c * xy[1]])


def _draw_layout(rng: np.random.Generator, cfg: ActionConfig) -> str:
    w = cfg.placement
    weights = np.array([w.ontop, w.inside, w.beside, w.behind], dtype=np.float64)
    return LAYOUTS[int(rng.choice(4, p=weights / weights.sum()))]


def _draw_names(rng: np.random.Generator, partner: str, layout: str) -> tuple[str, str]:
    others = CATEGORIES[partner]
    if layout == "inside":
        others = tuple(n for n in others if OBJECTS[n].container)
    other = others[int(rng.integers(len(others)))]
    toys = tuple(n for n in CATEGORIES["toy"] if n != other)
    return other, toys[int(rng.integers(len(toys)))]


def _beside_xy(rng, sim_cfg, avoid_xy: np.ndarray, avoid_r: float, toy_r: float) -> np.ndarray:
    """A toy position anywhere in the workspace, clear of the other object's footprint."""
    bearing_max = math.radians(sim_cfg.max_bearing_deg)
    xy = avoid_xy
    for _ in range(32):
        xy = _polar(rng.uniform(sim_cfg.min_radius, sim_cfg.beside_max_radius - toy_r),
                    rng.uniform(-bearing_max, bearing_max))
        if np.linalg.norm(xy - avoid_xy) > avoid_r + toy_r + 0.02:
            break
    return xy


def outline_xy(name: str, xy: np.ndarray, yaw: float, *, head: bool = False) -> np.ndarray:
    """(K, 2) metres, robot frame: the footprint's outline points of object `name` with its
    frame at `xy`, turned by `yaw`; `head`: only a rake's head (the last 3 cm of handle on)."""
    points = OBJECTS[name].footprint
    if head:
        points = points[points[:, 0] >= OBJECTS[name].head_x - 0.03]
    c, s = math.cos(yaw), math.sin(yaw)
    return points[:, :2] @ np.array([[c, s], [-s, c]]) + xy


def _near_xy(rng, sim_cfg, cfg: ActionConfig, outline: np.ndarray, toy: str, toy_yaw: float,
             fallback) -> np.ndarray:
    """A toy position right next to `outline` (K, 2): at a random bearing about its centre,
    the toy's footprint a gap uniform in [0, near_gap] beyond the outline along that bearing.

    Along the bearing u the outline reaches h_o = max(p . u) from its centre and the toy
    max(q . -u) from its own, so a line across u separates them by at least the gap.
    Positions off the workspace or too near the robot's base are drawn again; `fallback()`
    gives a `beside` position if none fits.
    """
    centre = (outline.min(axis=0) + outline.max(axis=0)) / 2
    toy_outline = outline_xy(toy, np.zeros(2), toy_yaw)
    toy_r = float(np.linalg.norm(toy_outline, axis=1).max())
    for _ in range(32):
        u = _polar(1.0, rng.uniform(-math.pi, math.pi))
        r = ((outline - centre) @ u).max() + (toy_outline @ -u).max() \
            + rng.uniform(0.0, cfg.placement.near_gap)
        xy = centre + r * u
        radius = float(np.linalg.norm(xy))
        if xy[0] >= 0.0 and ROBOT_CLEARANCE <= radius <= sim_cfg.beside_max_radius - toy_r:
            return xy
    return fallback()


def _toy_beside(rng, sim_cfg, cfg: ActionConfig, layout: str, toy: str, toy_yaw: float,
                outline: np.ndarray, avoid_xy: np.ndarray, avoid_r: float) -> np.ndarray:
    """The toy's position for a `beside` draw, clear of the circle (`avoid_xy`, `avoid_r`),
    or for a `near` one right next to `outline` (K, 2) (`beside` if nothing near fits)."""
    beside = functools.partial(_beside_xy, rng, sim_cfg, avoid_xy, avoid_r, footprint_radius(toy))
    if layout == NEAR:
        return _near_xy(rng, sim_cfg, cfg, outline, toy, toy_yaw, beside)
    return beside()


def _place_base(rng, sim_cfg, cfg: ActionConfig, layout: str, other: str, toy: str):
    """Poses (xy, yaw, bottom z) of a base and its toy for the drawn layout."""
    bearing_max = math.radians(sim_cfg.max_bearing_deg)
    o_xy = _polar(rng.uniform(sim_cfg.min_radius, sim_cfg.max_radius),
                  rng.uniform(-bearing_max, bearing_max))
    o_yaw = rng.uniform(-math.pi, math.pi)
    t_yaw = rng.uniform(-math.pi, math.pi)
    spec = OBJECTS[other]
    lo, hi = spec.bounds
    spread = cfg.placement.spread
    if layout == "inside" and spec.container:
        half = np.array(spec.opening * 2)[:2] if len(spec.opening) == 1 else np.array(spec.opening)
        room = np.maximum(half - footprint_radius(toy), 0.0)
        t_xy = _local_to_world(rng.uniform(-spread, spread, 2) * room, o_xy, o_yaw)
        t_z = spec.rim + sim_cfg.drop_height
    elif layout in ("ontop", "inside"):
        room = np.maximum((hi[:2] - lo[:2]) / 2 - footprint_radius(toy), 0.0)
        t_xy = _local_to_world(rng.uniform(-spread, spread, 2) * room + (lo[:2] + hi[:2]) / 2,
                               o_xy, o_yaw)
        t_z = hi[2] + sim_cfg.drop_height
    elif layout == "behind":
        bearing = math.atan2(o_xy[1], o_xy[0])
        r = (np.linalg.norm(o_xy) + footprint_radius(other) + footprint_radius(toy)
             + rng.uniform(0.0, 0.12))
        t_xy = _polar(r, bearing + rng.uniform(-0.5, 0.5) * footprint_radius(other) / r)
        t_z = sim_cfg.drop_height
    else:
        t_xy = _toy_beside(rng, sim_cfg, cfg, layout, toy, t_yaw, outline_xy(other, o_xy, o_yaw),
                           o_xy, footprint_radius(other))
        t_z = sim_cfg.drop_height
    return o_xy, o_yaw, sim_cfg.drop_height, t_xy, t_yaw, t_z


def _place_obstacle(rng, sim_cfg, cfg: ActionConfig, layout: str, other: str, toy: str):
    """`behind`: the obstacle across the straight path from the robot to the toy."""
    bearing_max = math.radians(sim_cfg.max_bearing_deg)
    t_yaw = rng.uniform(-math.pi, math.pi)
    if layout == "behind":
        depth = footprint_radius(other) * 0.5
        t_r = rng.uniform(sim_cfg.min_radius + 0.25, sim_cfg.max_radius)
        bearing = rng.uniform(-bearing_max, bearing_max)
        o_r = t_r - footprint_radius(toy) - depth - rng.uniform(0.04, 0.15)
        o_xy = _polar(o_r, bearing + rng.uniform(-0.05, 0.05))
        o_yaw = bearing + rng.uniform(-0.4, 0.4)
        t_xy = _polar(t_r, bearing)
    else:
        o_xy = _polar(rng.uniform(sim_cfg.min_radius, sim_cfg.max_radius),
                      rng.uniform(-bearing_max, bearing_max))
        o_yaw = rng.uniform(-math.pi, math.pi)
        t_xy = _toy_beside(rng, sim_cfg, cfg, layout, toy, t_yaw, outline_xy(other, o_xy, o_yaw),
                           o_xy, footprint_radius(other))
    return o_xy, o_yaw, sim_cfg.drop_height, t_xy, t_yaw, sim_cfg.drop_height


def _place_rake(rng, sim_cfg, cfg: ActionConfig, layout: str, other: str, toy: str):
    """The rake's mount pose (xy, yaw, z) and the toy's: `behind` puts the head on the side
    of the toy the action works from (`head_side`: far for pulling, near for pushing)."""
    bearing_max = math.radians(sim_cfg.max_bearing_deg)
    spec = OBJECTS[other]
    t_yaw = rng.uniform(-math.pi, math.pi)
    mount_z = cfg.hold_height - spec.bounds[0][2]
    head = spec.head_x
    if layout == "behind":
        t_r = rng.uniform(sim_cfg.min_radius + head, sim_cfg.max_radius + 0.1)
        bearing = rng.uniform(-bearing_max, bearing_max)
        gap = footprint_radius(toy) + rng.uniform(0.02, 0.12)
        head_r = t_r + gap if cfg.head_side == "far" else t_r - gap
        lateral = rng.uniform(-0.6, 0.6) * (spec.bounds[1][1] - spec.bounds[0][1]) / 2
        yaw = bearing
        head_xy = _polar(head_r, bearing) + _polar(lateral, bearing + math.pi / 2)
        m_xy = head_xy - _polar(head, yaw)
        t_xy = _polar(t_r, bearing)
    else:
        m_xy = _polar(rng.uniform(sim_cfg.min_radius, sim_cfg.max_radius - head * 0.5),
                      rng.uniform(-bearing_max, bearing_max))
        yaw = math.atan2(m_xy[1], m_xy[0]) + rng.uniform(-0.2, 0.2)
        centre = m_xy + _polar(head / 2, yaw)
        # the tines are what touches a toy: `near` places it next to the head
        t_xy = _toy_beside(rng, sim_cfg, cfg, layout, toy, t_yaw,
                           outline_xy(other, m_xy, yaw, head=True), centre, head / 2 + 0.1)
    return m_xy, yaw, mount_z, t_xy, t_yaw, sim_cfg.drop_height


def _settle(sim: Simulator, bodies: dict[str, int]) -> tuple[bool, int]:
    """Step until both objects are still; False if one fell off the table or never stopped."""
    cfg = sim.cfg
    steps = 0
    while steps < cfg.settle_max_steps:
        sim.step(SETTLE_CHUNK)
        steps += SETTLE_CHUNK
        z = min(sim.pose(bodies["other"])[0][2], sim.pose(bodies["toy"])[0][2])
        if z < -0.05:
            return False, steps
        if steps >= 2 * SETTLE_CHUNK and max(sim.speed(bodies["other"]),
                                             sim.speed(bodies["toy"])) < cfg.settle_speed:
            return True, steps
    return False, steps


@dataclass(frozen=True)
class Layout:
    """A drawn scene before it is built: names, colours, and the dropped poses.

    other_xy, toy_xy (2,) metres; yaws in radians; z: bottom height (or, for a rake, the
    mount's height) above the table, metres.
    """

    placement: str  # a name of LAYOUTS, or NEAR for a `beside` draw next to the other object
    other: str
    toy: str
    other_colour: tuple[int, int, int]
    toy_colour: tuple[int, int, int]
    other_xy: np.ndarray
    other_yaw: float
    other_z: float
    toy_xy: np.ndarray
    toy_yaw: float
    toy_z: float


def draw_layout(rng: np.random.Generator, sim_cfg, cfg: ActionConfig) -> Layout:
    """Every random choice of one scene attempt, from `rng`."""
    layout = _draw_layout(rng, cfg)
    if layout == "beside" and rng.random() < cfg.placement.near:
        layout = NEAR
    other, toy = _draw_names(rng, cfg.partner, layout)
    other_colour = list(palette.OTHER.values())[int(rng.integers(len(palette.OTHER)))]
    toy_colour = list(palette.TOY.values())[int(rng.integers(len(palette.TOY)))]
    if cfg.partner == "base":
        placed = _place_base(rng, sim_cfg, cfg, layout, other, toy)
    elif cfg.partner == "obstacle":
        placed = _place_obstacle(rng, sim_cfg, cfg, layout, other, toy)
    else:
        placed = _place_rake(rng, sim_cfg, cfg, layout, other, toy)
    return Layout(layout, other, toy, other_colour, toy_colour, *placed)


def build_scene(sim: Simulator, layout: Layout, *, attempt: int = 1) -> Scene:
    """Reset `sim`, build `layout` (the robot at home, or holding the rake), let it settle."""
    category = _category(layout.other)
    rake = category == "rake"
    bodies = sim.reset()
    arm = Arm.load(sim, gripper=not rake)
    bodies["robot"] = arm.body
    if rake:
        arm.reset_to(np.array([layout.other_xy[0], layout.other_xy[1], layout.other_z]),
                     down(layout.other_yaw))
        bodies["other"] = arm.attach_rake(layout.other, layout.other_colour)
    else:
        arm.reset_home()
        bodies["other"] = sim.load_object(
            layout.other, layout.other_colour,
            (layout.other_xy[0], layout.other_xy[1], layout.other_z), yaw_quat(layout.other_yaw))
    bodies["toy"] = sim.load_object(layout.toy, layout.toy_colour,
                                    (layout.toy_xy[0], layout.toy_xy[1], layout.toy_z),
                                    yaw_quat(layout.toy_yaw))
    arm.hold()
    settled, steps = _settle(sim, bodies)
    o_pos, o_orn = sim.pose(bodies["other"])
    t_pos, t_orn = sim.pose(bodies["toy"])
    return Scene(layout.placement, layout.other, category, layout.toy, layout.other_colour,
                 layout.toy_colour, o_pos, o_orn, t_pos, t_orn, arm.joint_positions(), settled,
                 attempt, steps, bodies, arm)


def _category(name: str) -> str:
    return next(c for c in ("base", "obstacle", "rake") if name in CATEGORIES[c])


def sample_scene(sim: Simulator, cfg: ActionConfig, rng: np.random.Generator) -> Scene:
    """Draw, build and settle one scene in `sim`; see the module docstring."""
    scene = None
    for attempt in range(1, sim.cfg.settle_attempts + 1):
        layout = draw_layout(rng, sim.cfg, cfg)
        scene = build_scene(sim, layout, attempt=attempt)
        if scene.settled:
            break
    return scene
