"""The Kinect geometry and noise model as pure functions (no renderer)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from meansend.config.render import CameraConfig, NoiseConfig, RenderConfig
from meansend.errors import ConfigError
from meansend.sensor.camera import (
    Camera,
    CameraPose,
    Intrinsics,
    backproject,
    camera_from_config,
    look_at,
    metric_depth,
    project,
)
from meansend.sensor.noise import (
    axial_sigma,
    disparity_step,
    kinect_depth,
    lateral_sigma,
    noisy_colour,
    projector_shadow,
    quantise,
    surface_angle,
)

SMALL = CameraConfig(width=160, height=120, focal_px=145.0)


def test_default_camera_matches_the_design() -> None:
    camera = camera_from_config(RenderConfig().camera)
    k = camera.intrinsics
    fov_x = np.degrees(2 * np.arctan(k.width / 2 / k.fx))
    fov_y = np.degrees(2 * np.arctan(k.height / 2 / k.fy))
    assert (k.width, k.height) == (640, 480)
    assert 56 < fov_x < 59 and 43 < fov_y < 46
    # the optical axis points from the Kinect to its target, image x to the robot's left (+y)
    forward = camera.pose.rotation[:, 2]
    np.testing.assert_allclose(forward, np.array([-1.0, 0.0, -1.0]) / np.sqrt(2), atol=1e-12)
    np.testing.assert_allclose(camera.pose.rotation[:, 0], [0.0, 1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(camera.pose.rotation.T @ camera.pose.rotation, np.eye(3), atol=1e-12)
    assert np.linalg.det(camera.pose.rotation) == pytest.approx(1.0)


def test_bad_camera_is_a_config_error_naming_the_key() -> None:
    with pytest.raises(ConfigError, match="near"):
        CameraConfig(near=5.0, far=4.0)
    with pytest.raises(ConfigError, match="up"):
        CameraConfig(position=[0.0, 0.0, 2.0], target=[0.0, 0.0, 0.0], up=[0.0, 0.0, 1.0])


def test_noise_terms_switch_one_by_one() -> None:
    cfg = NoiseConfig().only("axial", "shadow")
    enabled = {f.name: getattr(cfg, f.name).enabled for f in dataclasses.fields(cfg)}
    assert enabled == {"axial": True, "lateral": False, "quantisation": False, "shadow": True,
                       "grazing": False, "colour": False}
    assert cfg.axial.base == NoiseConfig().axial.base  # the other values are kept
    with pytest.raises(ConfigError, match="noise: unknown terms"):
        NoiseConfig().only("speckle")


def test_metric_depth_inverts_the_depth_buffer_and_blanks_out_of_range() -> None:
    k = camera_from_config(SMALL).intrinsics
    z = np.array([0.5, 0.8, 1.0, 2.5, 4.0, 6.0])
    n, f = k.clip_near, k.clip_far
    buffer = (f - f * n / z) / (f - n)  # the inverse of z = f*n/(f - (f - n)*d)
    depth = metric_depth(np.append(buffer, 1.0)[None, :], k)
    assert depth.dtype == np.float32
    np.testing.assert_allclose(depth[0, 1:5], z[1:5], rtol=1e-5)
    assert np.isnan(depth[0, [0, 5, 6]]).all()  # nearer than near, beyond far, nothing hit


def test_backproject_inverts_project() -> None:
    camera = camera_from_config(SMALL)
    rng = np.random.default_rng(1)
    points = rng.uniform([0.3, -0.4, 0.0], [1.2, 0.4, 0.3], size=(50, 3))
    uv, z = project(points, camera)
    k = camera.intrinsics
    depth = np.full((k.height, k.width), np.nan, dtype=np.float32)
    cols, rows = np.rint(uv[:, 0]).astype(int), np.rint(uv[:, 1]).astype(int)
    depth[rows, cols] = z
    mask = np.zeros(depth.shape, dtype=bool)
    mask[rows, cols] = True
    back = backproject(depth, mask, camera)
    # each pixel's point lies on the ray of its centre, within half a pixel of the original
    order = np.lexsort((cols, rows))
    half_pixel = 0.5 * np.sqrt(2) * z[order].max() / k.fx
    assert np.linalg.norm(back - points[order], axis=1).max() < half_pixel + 1e-6


def test_axial_sigma_is_nguyen_with_the_angle_term_only_above_60_degrees() -> None:
    cfg = NoiseConfig().axial
    z = np.array([1.0, 2.0, 2.0, 2.0])
    theta = np.radians([0.0, 59.0, 70.0, np.nan])
    sigma = axial_sigma(z, theta, cfg)
    base = 0.0012 + 0.0019 * (z - 0.4) ** 2
    t70 = np.radians(70.0)
    np.testing.assert_allclose(sigma[[0, 1, 3]], base[[0, 1, 3]])
    angular = 0.0001 / np.sqrt(2.0) * t70**2 / (np.pi / 2 - t70) ** 2
    assert sigma[2] == pytest.approx(base[2] + angular)


def test_lateral_sigma_formula_and_cap() -> None:
    cfg = NoiseConfig().lateral
    theta = np.radians([0.0, 45.0, 89.999])
    sigma = lateral_sigma(theta, cfg)
    assert sigma[0] == pytest.approx(0.8)
    assert sigma[1] == pytest.approx(0.8 + 0.035 * 1.0)
    assert sigma[2] == pytest.approx(cfg.max_px)


def test_quantisation_step_grows_as_z_squared() -> None:
    cfg = NoiseConfig().quantisation
    steps = {}
    for z in (1.0, 2.0, 3.0):
        levels = np.unique(quantise(np.linspace(z - 0.05, z + 0.05, 20001), 580.0, cfg))
        steps[z] = float(np.median(np.diff(levels)))
        assert steps[z] == pytest.approx(disparity_step(z, 580.0, cfg), rel=0.02)
    assert steps[2.0] / steps[1.0] == pytest.approx(4.0, rel=0.03)
    assert steps[3.0] / steps[1.0] == pytest.approx(9.0, rel=0.03)
    # the Kinect v1 resolves about 3 mm at 1 m (Khoshelham and Oude Elberink 2012)
    assert 0.002 < steps[1.0] < 0.004


def test_surface_angle_of_a_plane_facing_the_camera_is_the_ray_angle() -> None:
    k = camera_from_config(SMALL).intrinsics
    depth = np.full((k.height, k.width), 1.5)
    theta = surface_angle(depth, k)
    u = (np.arange(k.width) - k.cx) / k.fx
    v = (np.arange(k.height) - k.cy) / k.fy
    ray_angle = np.arctan(np.hypot(u[None, :], v[:, None]))
    np.testing.assert_allclose(theta, ray_angle, atol=1e-4)  # float32 arccos near 0


def test_surface_angle_of_a_tilted_plane() -> None:
    k = camera_from_config(SMALL).intrinsics
    # the plane z = 2 + 0.5*x (optical frame): normal (-0.5, 0, 1); at the centre ray (0, 0, 1)
    u = (np.arange(k.width) - k.cx) / k.fx
    depth = np.broadcast_to(2.0 / (1.0 - 0.5 * u)[None, :], (k.height, k.width))
    theta = surface_angle(depth, k)
    centre = theta[k.height // 2, k.width // 2 - 1: k.width // 2 + 1].mean()
    assert centre == pytest.approx(np.arctan(0.5), abs=2e-3)


def test_projector_shadow_is_the_disparity_gap_left_of_a_near_object() -> None:
    k = camera_from_config(SMALL).intrinsics
    depth = np.full((k.height, k.width), 2.0)
    depth[:, 80:100] = 1.0  # a near strip; the projector is to the image's right
    shadow = projector_shadow(depth, k, baseline=0.075)
    width = k.fx * 0.075 * (1 / 1.0 - 1 / 2.0)  # 5.4 px of background the projector cannot see
    row = np.nonzero(shadow[60])[0]
    assert row.min() >= 80 - np.ceil(width) and row.max() == 79
    assert len(row) == pytest.approx(width, abs=1.0)
    assert not shadow[:, 80:].any()


def test_all_terms_off_gives_the_true_depth() -> None:
    k = camera_from_config(SMALL).intrinsics
    rng = np.random.default_rng(0)
    depth = rng.uniform(1.0, 3.0, size=(k.height, k.width)).astype(np.float32)
    depth[:10] = np.nan
    out = kinect_depth(depth, k, NoiseConfig().only(), np.random.default_rng(0))
    np.testing.assert_array_equal(out, depth)


def test_grazing_and_edges_drop_depth() -> None:
    k = camera_from_config(SMALL).intrinsics
    depth = np.full((k.height, k.width), 2.0, dtype=np.float32)
    depth[40:80, 60:100] = 1.2  # a box face with occluding edges all round
    out = kinect_depth(depth, k, NoiseConfig().only("grazing"), np.random.default_rng(0))
    lost = np.isnan(out)
    # both sides of every occluding edge lose one pixel, flat parts keep all
    assert lost[60, [59, 60, 99, 100]].all() and lost[[39, 40, 79, 80], 80].all()
    assert not lost[60, 62:98].any() and not lost[10:30, 10:30].any()


def test_plane_depth_residual_matches_the_axial_formula() -> None:
    k = camera_from_config(SMALL).intrinsics
    cfg = NoiseConfig().only("axial")
    for z in (1.0, 2.0):
        depth = np.full((k.height, k.width), z, dtype=np.float32)
        out = kinect_depth(depth, k, cfg, np.random.default_rng(7))
        expected = 0.0012 + 0.0019 * (z - 0.4) ** 2
        assert np.std(out - depth) == pytest.approx(expected, rel=0.05)


def test_noise_is_deterministic_given_the_generator() -> None:
    k = camera_from_config(SMALL).intrinsics
    depth = np.full((k.height, k.width), 2.0, dtype=np.float32)
    depth[40:80, 60:100] = 1.2
    a = kinect_depth(depth, k, NoiseConfig(), np.random.default_rng(3))
    b = kinect_depth(depth, k, NoiseConfig(), np.random.default_rng(3))
    c = kinect_depth(depth, k, NoiseConfig(), np.random.default_rng(4))
    assert a.tobytes() == b.tobytes() and a.tobytes() != c.tobytes()


def test_colour_noise_is_mild_and_switchable() -> None:
    colour = np.full((50, 60, 3), 128, dtype=np.uint8)
    cfg = NoiseConfig().colour
    noisy = noisy_colour(colour, cfg, np.random.default_rng(0))
    assert noisy.dtype == np.uint8
    assert np.std(noisy.astype(float) - 128) == pytest.approx(cfg.std, rel=0.1)
    off = noisy_colour(colour, dataclasses.replace(cfg, enabled=False), np.random.default_rng(0))
    np.testing.assert_array_equal(off, colour)


def test_camera_json_round_trip() -> None:
    camera = camera_from_config(RenderConfig().camera)
    k = Intrinsics.from_json(camera.intrinsics.to_json())
    pose = CameraPose.from_json(camera.pose.to_json())
    assert k == camera.intrinsics
    np.testing.assert_array_equal(pose.rotation, camera.pose.rotation)
    again = Camera(k, pose)
    origin = np.zeros((1, 3))
    np.testing.assert_array_equal(project(origin, again)[0], project(origin, camera)[0])
    np.testing.assert_allclose(look_at([1, 0, 1], [0, 0, 0], [0, 0, 1]).rotation[:, 2],
                               np.array([-1, 0, -1]) / np.sqrt(2))
