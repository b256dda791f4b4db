"""Relational features: the fast method against the all-pairs reference, invariances, PCA."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fixtures.synthetic_scenes import synthetic_scene

from meansend import features
from meansend.config import ConfigError
from meansend.config.featurize import METHODS as config_methods
from meansend.config.featurize import FeaturizeConfig
from meansend.features import FeatureError, pca_state, relational_features
from meansend.features.bins import HistogramLayout
from meansend.features.exact import exact_counts
from meansend.features.fast import fast_counts
from meansend.features.wedges import _wedge

LAYOUT = HistogramLayout.from_config(FeaturizeConfig())
KEYS = ("hist1d", "hist2d", "hist3d")


def grid(n: int, spacing: float, offset=(0.0, 0.0, 0.0)) -> np.ndarray:
    """An n x n x n lattice: many exactly equal differences, zero components and ties."""
    axis = np.arange(n) * spacing
    return np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), -1).reshape(-1, 3) + offset


def clouds() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(7)
    flat = rng.normal(0, 0.1, (300, 3)) * [1, 1, 0]
    return {
        "random": (rng.normal(0, 0.1, (300, 3)), rng.normal(0, 0.1, (200, 3)) + [0.05, 0, 0.1]),
        "lattice": (grid(6, 0.01), grid(5, 0.01, (0.02, -0.01, 0.0))),
        "same cloud": (grid(5, 0.004), grid(5, 0.004)),
        "touching": (rng.random((300, 3)) * [0.1, 0.1, 0.0005],
                     rng.random((250, 3)) * [0.04, 0.04, 0.0005] + [0.03, 0.03, 0.0006]),
        "far apart": (rng.normal(0, 0.05, (100, 3)), rng.normal(0, 0.05, (120, 3)) + [3, -2, 2.5]),
        "flat": (flat, flat[:150] + [0.01, 0.02, 0.0]),
        "collinear": (np.outer(np.linspace(0, 0.3, 80), [1, 0, 0]),
                      np.outer(np.linspace(0, 0.2, 60), [0, 1, 1]) + [0.1, 0, 0]),
        "single points": (np.array([[0.5, 0.1, 0.0]]), np.array([[0.5, 0.1, 0.0]])),
        "ontop": synthetic_scene(rng, "ontop", 400, 300),
        "inside": synthetic_scene(rng, "inside", 400, 300),
    }


@pytest.mark.parametrize("name", list(clouds()))
def test_fast_counts_equal_the_all_pairs_reference(name):
    a, b = clouds()[name]
    a, b = a + 0.0, b + 0.0
    fast, exact = fast_counts(a, b, LAYOUT), exact_counts(a, b, LAYOUT, max_pairs=20_000)
    for key in KEYS:
        assert fast[key].sum() == exact[key].sum() == (len(a) * len(b) * (6 if key == "hist1d" else 1))
        np.testing.assert_array_equal(fast[key], exact[key], err_msg=key)


def test_features_agree_within_the_bound_and_sum_to_one():
    a, b = clouds()["ontop"]
    fast = relational_features(a, b)
    exact = relational_features(a, b, FeaturizeConfig(method="exact"))
    assert {k: v.shape for k, v in fast.items()} == {
        "pca": (18,), "hist1d": (300,), "hist2d": (225,), "hist3d": (1000,)}
    for key in KEYS:
        assert np.abs(fast[key] - exact[key]).sum() <= 0.01
        assert fast[key].dtype == np.float64 and np.all(fast[key] >= 0)
    np.testing.assert_allclose(fast["hist1d"].reshape(6, 50).sum(axis=1), 1.0)
    assert fast["hist2d"].sum() == pytest.approx(1.0)
    assert fast["hist3d"].sum() == pytest.approx(1.0)
    np.testing.assert_allclose(fast["pca"][0:3], a.mean(axis=0))
    np.testing.assert_allclose(fast["pca"][9:12], b.mean(axis=0))


def test_histograms_are_invariant_under_translation_and_point_order():
    a, b = clouds()["random"]
    base = relational_features(a, b)
    shift = np.array([0.25, -0.5, 0.125])
    moved = relational_features(a + shift, b + shift)
    rng = np.random.default_rng(3)
    shuffled = relational_features(a[rng.permutation(len(a))], b[rng.permutation(len(b))])
    for key in KEYS:
        # a translation changes d = b - a only by rounding: a pair or two may cross an edge
        assert np.abs(moved[key] - base[key]).sum() < 1e-4
        np.testing.assert_allclose(shuffled[key], base[key], rtol=0, atol=1e-15)
    np.testing.assert_allclose(moved["pca"][0:3], base["pca"][0:3] + shift)


def test_swapping_the_objects_mirrors_the_signed_histograms():
    a, b = clouds()["random"]
    ab, ba = relational_features(a, b), relational_features(b, a)
    h_ab, h_ba = ab["hist1d"].reshape(6, 50), ba["hist1d"].reshape(6, 50)
    np.testing.assert_allclose(h_ba[:3], h_ab[:3, ::-1], atol=1e-12)  # s(-d): reversed bins
    np.testing.assert_allclose(h_ba[3:], np.roll(h_ab[3:], 25, axis=1), atol=1e-12)  # angle + pi
    np.testing.assert_allclose(ba["hist2d"].reshape(15, 15), ab["hist2d"].reshape(15, 15)[:, ::-1],
                               atol=1e-12)
    np.testing.assert_allclose(ba["hist3d"].reshape(10, 10, 10),
                               ab["hist3d"].reshape(10, 10, 10)[::-1, ::-1, ::-1], atol=1e-12)


def test_out_of_range_distances_go_to_the_edge_bins():
    a, b = clouds()["far apart"]
    counts = fast_counts(a + 0.0, b + 0.0, LAYOUT)
    pairs = len(a) * len(b)
    assert counts["hist1d"][0, -1] == counts["hist1d"][2, -1] == pairs  # dx, dz > 2 m
    assert counts["hist1d"][1, 0] == pairs  # dy < -2 m
    assert counts["hist3d"][-1, 0, -1] == pairs
    assert counts["hist2d"][-1].sum() == pairs and counts["hist2d"][:, -1].sum() == pairs


@pytest.mark.parametrize("sizes", [(70, 9), (9, 70), (64, 64), (1, 130)])
def test_wedge_counts_every_dominating_pair_whichever_cloud_is_larger(sizes):
    # coarse values: many ties within and across the clouds, and across the word boundaries
    rng = np.random.default_rng(sum(sizes))
    n, m = sizes
    pa, qa = rng.integers(0, 6, n).astype(float), rng.integers(0, 6, n).astype(float)
    pb, qb = rng.integers(0, 6, m).astype(float), rng.integers(0, 6, m).astype(float)
    args = []
    for values in (pa, pb, qa, qb):
        order = np.argsort(values)
        args.append((values[order], order))
    (spa, oa), (spb, ob), (sqa, qoa), (sqb, qob) = args
    for strict in (False, True):
        for closed in (False, True):
            above = pb[None, :] > pa[:, None] if strict else pb[None, :] >= pa[:, None]
            below = qb[None, :] <= qa[:, None] if closed else qb[None, :] < qa[:, None]
            assert _wedge(spa, spb, oa, ob, sqa, sqb, qoa, qob, strict, closed) == \
                int((above & below).sum()), (strict, closed)


@pytest.mark.parametrize("axis", [LAYOUT.signed_1d, LAYOUT.signed_2d, LAYOUT.signed_3d])
def test_bins_in_s_are_intervals_of_distance(axis):
    edges = LAYOUT.edges_metres(axis)
    rng = np.random.default_rng(0)
    d = np.concatenate([rng.normal(0, 0.3, 20000), rng.normal(0, 0.003, 2000),
                        [0.0, -5.0, 5.0, 1e-18, -1e-18]])
    np.testing.assert_array_equal(np.searchsorted(edges, d, side="right"),
                                  axis.bin(LAYOUT.signed_log(d)))
    assert LAYOUT.smax == pytest.approx(math.log(201))


@pytest.mark.parametrize("bad, message", [
    (np.empty((0, 3)), "a: empty point cloud"),
    (np.array([[0.0, np.nan, 1.0]]), "a: 1 non-finite coordinates"),
    (np.zeros((4, 2)), r"a: expected an \(N, 3\) array of points, got shape \(4, 2\)"),
    (np.zeros(3), r"a: expected an \(N, 3\) array"),
])
def test_bad_clouds_are_one_line_errors(bad, message):
    with pytest.raises(FeatureError, match=message):
        relational_features(bad, np.zeros((2, 3)))


def test_unknown_method_is_a_config_error():
    with pytest.raises(ConfigError, match="method: must be one of fast, exact"):
        FeaturizeConfig(method="sampled")


def test_the_config_names_the_methods_features_has():
    # the config cannot import meansend.features (numba) to check a method, so it keeps the names
    assert set(config_methods) == set(features.METHODS)


def box_points(size, yaw: float, centre) -> np.ndarray:
    rng = np.random.default_rng(5)
    local = (rng.random((4000, 3)) - 0.5) * size
    c, s = math.cos(yaw), math.sin(yaw)
    rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    return local @ rot.T + centre


def test_pca_recovers_a_rotated_box():
    state = pca_state(box_points([0.3, 0.1, 0.02], 0.4, [0.6, -0.1, 0.01]))
    np.testing.assert_allclose(state.extents, [0.3, 0.1, 0.02], atol=0.002)
    np.testing.assert_allclose(state.centroid, [0.6, -0.1, 0.01], atol=0.002)
    np.testing.assert_allclose(state.centre, [0.6, -0.1, 0.01], atol=0.002)
    assert np.linalg.det(state.rotation) == pytest.approx(1.0)
    roll, pitch, yaw = state.euler_zyx()
    assert abs(roll) < 0.02 and abs(pitch) < 0.02 and yaw == pytest.approx(0.4, abs=0.02)
    assert state.rotation[2, 2] > 0.99  # the flat box's normal e3 points up
    np.testing.assert_allclose(state.vector()[6:], state.extents)


def test_pca_sign_convention_and_extents_order():
    tall = pca_state(box_points([0.04, 0.06, 0.3], 0.0, [0.5, 0.0, 0.15]))
    assert list(tall.extents) == sorted(tall.extents, reverse=True)
    assert tall.rotation[2, 0] > 0.99  # a tall object's e1 points up
    for k in (0, 2):
        column = tall.rotation[:, k]
        assert column[np.argmax(np.abs(column))] > 0
    single = pca_state(np.array([[0.1, 0.2, 0.3]]))
    np.testing.assert_allclose(single.extents, 0.0)
    np.testing.assert_allclose(single.rotation @ single.rotation.T, np.eye(3), atol=1e-12)


@pytest.mark.parametrize("config", [
    FeaturizeConfig(bins_1d=7, bins_2d=4, bins_3d=5, d0=0.02, dmax=1.0),
    FeaturizeConfig(bins_1d=2, bins_2d=2, bins_3d=2, smooth_sigma=0.0),
])
def test_other_layouts_agree_with_the_reference_too(config):
    layout = HistogramLayout.from_config(config)
    for name in ("random", "lattice", "far apart"):
        a, b = clouds()[name]
        fast, exact = fast_counts(a + 0.0, b + 0.0, layout), exact_counts(a + 0.0, b + 0.0, layout)
        for key in KEYS:
            np.testing.assert_array_equal(fast[key], exact[key], err_msg=f"{name} {key}")
    out = relational_features(*clouds()["random"], config)
    assert out["hist1d"].shape == (6 * config.bins_1d,) and out["hist3d"].shape == (config.bins_3d ** 3,)
