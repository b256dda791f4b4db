"""P(success) of each action in a novel scene, from its two point clouds, by the final models.

`scene_from_clouds` or `scene_from_capture` read and check a scene's files, `predict_scene`
predicts; `meansend predict` is these three.

A scene's features go through the same function as the pipeline's (`featurize` on a one-scene
points table, then the FeatureSet that `train` reads), so a pipeline scene's clouds give
exactly the feature matrix its model was scored on. Each action's model folder holds a card
(`card.json`, see `meansend.learning.models`): its featurize params fix the features, its
recorded feature order is checked against the matrix built here, and its default space (the
best by learning AUC) is used unless a space is named.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa

from meansend.artifacts import params_hash
from meansend.capture import (
    CaptureClouds,
    capture_clouds,
    parse_colour,
    read_camera,
    read_camera_yaml,
    read_colour,
    read_colours,
    read_depth,
    read_pose,
)
from meansend.clouds import CloudError, check_cloud, read_cloud
from meansend.config import Config, stamp_params, to_dataclass
from meansend.config.featurize import FeaturizeConfig
from meansend.config.segment import SegmentConfig
from meansend.errors import ArtifactError, MeansendError
from meansend.features.table import TRIALS_COLUMNS, featurize
from meansend.learning.curves import probability_of_success
from meansend.learning.models import (
    CARD,
    features_schema_id,
    load_model,
    model_file,
    read_card,
)
from meansend.learning.spaces import ORACLE, FeatureSet, features_from_table
from meansend.segmentation import POINTS_SCHEMA
from meansend.sensor.frames import ROLES


@dataclass(frozen=True)
class Scene:
    """A novel scene's clouds, role -> (N, 3) float64 metres, robot frame, checked; and the
    capture they came from, if any."""

    clouds: dict[str, np.ndarray]
    capture: CaptureClouds | None = None


def scene_from_clouds(toy: str | Path, other: str | Path, *, workspace_radius: float,
                      pose: str | Path | None = None, min_points: int = 1) -> Scene:
    """The scene of two cloud files (PLY, PCD, .npy), in the robot frame or, given `pose` (a
    camera YAML), in that camera's optical frame; each of at least `min_points` points."""
    camera_pose = read_pose(read_camera_yaml(pose), str(pose)) if pose else None
    clouds = {}
    for role, path in (("other", other), ("toy", toy)):
        points = read_cloud(path)
        if camera_pose is not None:
            points = camera_pose.to_robot(points)
        clouds[role] = check_cloud(points, str(path), workspace_radius, min_points)
    if np.array_equal(*(np.unique(c, axis=0) for c in clouds.values())):  # one file twice, say
        raise CloudError(f"{toy}: the toy's cloud holds the same points as {other}, the other "
                         "object's (give each object's own cloud)")
    return Scene(clouds)


def scene_from_capture(depth: str | Path, colour: str | Path, camera: str | Path, *,
                       segment: SegmentConfig, workspace_radius: float,
                       colours: Mapping[str, Any] | None = None) -> Scene:
    """The scene of an RGB-D capture's files (`meansend.capture`); `colours` (role -> RGB or
    'r,g,b', None to take the camera YAML's) overrides the colours in the camera YAML."""
    cam = read_camera(camera)
    targets = read_colours(camera)
    for role, given in (colours or {}).items():
        if given is not None:
            targets[role] = parse_colour(given, f"--{role}-colour")
    for role in ROLES:
        if role not in targets:
            raise MeansendError(f"--{role}-colour: the {role}'s colour is neither given nor "
                                f"in {camera}")
    capture = capture_clouds(read_depth(depth, cam.intrinsics), read_colour(colour, cam.intrinsics),
                             cam, targets, segment, source=str(depth))
    clouds = {role: check_cloud(points.astype(np.float64), f"{depth} ({role})", workspace_radius)
              for role, points in capture.clouds.items()}
    return Scene(clouds, capture)


@dataclass(frozen=True)
class Prediction:
    """One action's P(success) in [0, 1] by the model of `space`, whether `space` was the
    action's default, and the `params_hash` its card records (None if none)."""

    action: str
    space: str
    probability: float
    default: bool
    params_hash: str | None = None


def scene_features(other: np.ndarray, toy: np.ndarray, config: FeaturizeConfig) -> FeatureSet:
    """The one-row FeatureSet of a scene's clouds (N, 3) metres, robot frame, as `featurize`
    and `train` compute it (points stored as float32, histograms as the features table's
    float32). Its outcome and relation are unknown: False and '' stand in for them."""
    xyz = np.concatenate([other, toy]).astype(np.float32)
    roles = ["other"] * len(other) + ["toy"] * len(toy)
    points = pa.table({"scene_id": pa.array(np.zeros(len(xyz), np.int64)),
                       "role": pa.array(roles, pa.string()),
                       **{c: pa.array(xyz[:, i], pa.float32()) for i, c in enumerate("xyz")}},
                      schema=POINTS_SCHEMA)
    trials = pa.table({"scene_id": [0], "success": [False], "relation": [""], "failure": [""]},
                      schema=TRIALS_COLUMNS)
    table, _, dropped = featurize(trials, points, config, workers=1, points_source="clouds")
    if dropped:  # check_cloud refuses what featurize would drop: this is a guard, not a path
        raise CloudError(f"clouds: not featurizable ({next(iter(dropped.values()))})")
    return features_from_table(table, "clouds")


def card_featurize(card: Mapping[str, Any], source: Path) -> FeaturizeConfig:
    """The featurize params a model was trained with, checked against this code's schema."""
    features = card.get("features")
    if not isinstance(features, Mapping) or not isinstance(features.get("featurize"), Mapping):
        raise ArtifactError(f"{source}: features.featurize missing (not a model card?)")
    if features.get("schema") != features_schema_id(features["featurize"]):
        raise ArtifactError(f"{source}: features schema {features.get('schema')!r} differs from "
                            f"this meansend's {features_schema_id(features['featurize'])!r} "
                            "(re-run featurize and train)")
    try:
        return to_dataclass(FeaturizeConfig, dict(features["featurize"]), "featurize")
    except MeansendError as exc:
        raise ArtifactError(f"{source}: {exc}") from None


def choose_space(card: Mapping[str, Any], action: str, space: str | None, source: Path) -> str:
    """The space to predict with: `space` if given, else the card's default; either must be a
    known, fitted space that is not an oracle."""
    spaces = card["spaces"]
    if space is None:
        space = card["default_space"]
        if space is None:
            raise ArtifactError(f"{source}: {action} has no fitted model (too few balanced "
                                "scenes of both outcomes)")
        if not isinstance(space, str):
            raise ArtifactError(f"{source}: default_space: expected a space name, got {space!r}")
        refuse_space(space, action, spaces, f"{source}: default_space {space!r}", ArtifactError)
    else:
        refuse_space(space, action, spaces, f"--space {space}", MeansendError)
    if not spaces[space].get("fitted"):
        raise ArtifactError(f"{source}: {action} has no {space} model ({spaces[space].get('reason')})")
    return space


def refuse_space(space: str, action: str, spaces: Mapping[str, Any], name: str,
                 error: type[MeansendError]) -> None:
    """Raise `error`, its message led by `name` (the flag or card key that gave `space`), if
    `space` is an oracle or not among the card's `spaces`."""
    if space in ORACLE:
        raise error(f"{name}: the {space!r} space reads the ground-truth relation, which a "
                    "novel scene does not have")
    if space not in spaces:
        raise error(f"{name}: unknown space for {action} "
                    f"(known: {', '.join(s for s in spaces if s not in ORACLE)})")


def predict_scene(other: np.ndarray, toy: np.ndarray, *, models: str | Path,
                  actions: Sequence[str], space: str | None = None) -> dict[str, Prediction]:
    """action -> Prediction for the clouds of object A (`other`) and B (`toy`), each (N, 3)
    metres, robot frame, checked beforehand (`meansend.clouds.check_cloud`); `models` is the
    folder of per-action model folders."""
    features: dict[str, FeatureSet] = {}  # by schema id: the actions share their features
    out = {}
    for action in actions:
        folder = Path(models) / action
        card = read_card(folder, action=action)
        source = folder / CARD
        config = card_featurize(card, source)
        chosen = choose_space(card, action, space, source)
        key = card["features"]["schema"]
        if key not in features:
            features[key] = scene_features(other, toy, config)
        entry = card["spaces"][chosen]
        order = features[key].order(chosen)
        if entry.get("order") != order:
            raise ArtifactError(f"{source}: the {chosen} model reads features "
                                f"{entry.get('order')}, this meansend builds {order} "
                                "(re-run train)")
        path = model_file(folder, card, chosen)
        model = load_model(path)
        x = features[key].matrix(chosen)
        if getattr(model, "n_features_in_", x.shape[1]) != x.shape[1]:
            raise ArtifactError(f"{path}: the model reads "
                                f"{model.n_features_in_} features, the card's order {x.shape[1]}")
        probability = float(probability_of_success(model, x)[0])
        recorded = card.get("params_hash")
        out[action] = Prediction(action, chosen, probability, chosen == card["default_space"],
                                 recorded if isinstance(recorded, str) and recorded else None)
    return out


def unfitted_actions(models: str | Path, actions: Sequence[str]) -> dict[str, str]:
    """action -> why it has no model to predict with (its card's `default_space` is null: too
    few balanced scenes of both outcomes), among `actions`; a card that cannot be read is
    left to `predict_scene` to refuse."""
    out = {}
    for action in actions:
        try:
            card = read_card(Path(models) / action, action=action)
        except ArtifactError:
            continue
        if card["default_space"] is None:
            reasons = {e.get("reason") for e in card["spaces"].values() if not e.get("fitted")}
            out[action] = "; ".join(sorted(r for r in reasons if isinstance(r, str))) or \
                "no space was fitted"
    return out


def trained_otherwise(predictions: Mapping[str, Prediction], cfg: Config
                      ) -> dict[str, str | None]:
    """action -> its card's `params_hash` (None: the card records none), for the predictions
    whose hash is not train's stamp under `cfg` (`stamp_params`): models that are not what
    `dvc repro` with this params file makes (stale, or from elsewhere)."""
    return {action: p.params_hash for action, p in predictions.items()
            if p.params_hash != params_hash(stamp_params(cfg, "train", action))}


def check_actions(names: Sequence[str] | None, known: Sequence[str]) -> list[str]:
    """The actions to predict: `names` (each known), or every known action in order."""
    if not names:
        return list(known)
    for name in names:
        if name not in known:
            raise MeansendError(f"--action {name}: unknown action (known: {', '.join(known)})")
    return list(dict.fromkeys(names))
