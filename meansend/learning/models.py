"""Final models: one per state space, calibrated, saved with skops beside a card, and their
predictions on the test split.

Each space's classifier is calibrated on training scenes it did not see: out-of-fold votes
of k folds of the pool, or one held-out part (`meansend.learning.calibration`); with
`calibration: none`, or a pool too small to spare both outcomes, it is fitted on the whole
pool and left as it is.
Models are written with skops, which loads only the types it is told to trust (a joblib or
pickle file runs whatever code it holds); `card.json` says what each file holds and how
well it did, and is what `meansend predict` reads first.
"""

from __future__ import annotations

import hashlib
import io
import logging
import re
import zipfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import skops.io

from meansend.artifacts import SCHEMA_VERSION, atomic_dir, params_hash, read_json, write_json
from meansend.config.learning import TrainConfig
from meansend.errors import ArtifactError
from meansend.learning.calibration import calibrate, calibration_scores, fit_calibrated
from meansend.learning.curves import FitResult, probability_of_success, stratified_subset
from meansend.learning.estimators import build_estimator, refusals
from meansend.learning.metrics import learning_auc
from meansend.learning.seeds import learning_rng
from meansend.learning.spaces import ORACLE, FeatureSet

log = logging.getLogger(__name__)

CARD = "card.json"
CARD_VERSION = 2  # 2: each model file's sha256
# What a saved model may be made of: skops refuses every other type on load.
TRUSTED_MODULES = ("sklearn.", "numpy.", "scipy.")

PREDICTIONS_SCHEMA = pa.schema([
    pa.field("scene_id", pa.int64(), nullable=False),
    pa.field("space", pa.string(), nullable=False),
    pa.field("probability", pa.float64(), nullable=False),  # predicted P(success), calibrated
    pa.field("label", pa.bool_(), nullable=False),  # the true outcome
])


@dataclass(frozen=True)
class FinalModel:
    """One space's final model: `model` gives the calibrated P(success) (it is `raw` itself
    when `calibration` is 'none'), `raw` the forest's own. `calibration` says how: the
    method, the folds (0: one held-out part), the scenes `raw` was fitted on and those whose
    votes fitted the calibration map."""

    model: Any
    raw: Any
    calibration: dict[str, Any]
    file: bytes
    """`model` as a skops file (`skops_bytes`): what `save_models` writes."""


def calibration_split(label: np.ndarray, fraction: float, rng: np.random.Generator
                      ) -> tuple[np.ndarray, np.ndarray] | None:
    """(fit, calibration) indices into the pool's labels (m,) bool, both sorted: a stratified
    `fraction` held out for calibration; None when either part would lack an outcome."""
    everything = np.arange(len(label))
    n_cal = int(round(fraction * len(label)))
    if n_cal < 2 or len(label) - n_cal < 2:
        return None
    cal = stratified_subset(label, n_cal, rng)
    fit = np.setdiff1d(everything, cal)
    if any(part.all() or not part.any() for part in (label[cal], label[fit])):
        return None
    return fit, cal


def calibration_plan(label: np.ndarray, train: TrainConfig,
                     rng: np.random.Generator) -> dict[str, Any]:
    """How the pool's labels (m,) bool allow the configured calibration: the method, folds
    (fewer when an outcome has fewer scenes) and the held-out split; 'none' if impossible."""
    if train.calibration == "none":
        return {"method": "none", "folds": 0, "split": None}
    if train.calibration_folds >= 2:
        folds = min(train.calibration_folds, int(label.sum()), int((~label).sum()))
        if folds >= 2:
            return {"method": train.calibration, "folds": folds, "split": None}
    elif (split := calibration_split(label, train.calibration_fraction, rng)) is not None:
        return {"method": train.calibration, "folds": 0, "split": split}
    return {"method": "none", "folds": 0, "split": None}


def fit_final(features: FeatureSet, pool_rows: np.ndarray, train: TrainConfig, *, action: str,
              seed: int) -> dict[str, FinalModel]:
    """space -> FinalModel fitted on `pool_rows` (all spaces on the same scenes, with one
    random_state), each with its skops file. A pool without both outcomes fits nothing and
    gives an empty mapping."""
    label = features.success[pool_rows]
    if len(pool_rows) == 0 or label.all() or not label.any():
        log.warning("%s: the training pool has %d scenes and not both outcomes: no final models",
                    action, len(pool_rows))
        return {}
    plan = calibration_plan(label, train, learning_rng(seed, action, "calibration"))
    if plan["method"] != train.calibration:
        log.warning("%s: a pool of %d scenes (%d successes) is too small to calibrate on: the "
                    "final models are not calibrated", action, len(pool_rows), int(label.sum()))
    random_state = int(learning_rng(seed, action, "final").integers(2**31 - 1))
    models = {}
    for space in train.spaces:
        x = features.matrix(space, pool_rows)
        estimator = build_estimator(train.estimator, random_state)
        what = f"space {space!r} (final model)"
        if plan["method"] == "none":
            with refusals(train.estimator, f"the {len(label)} scenes of the pool, {what}"):
                raw = model = estimator.fit(x, label)
            n_fit, n_cal = len(label), 0
        elif plan["folds"]:
            # fitted on the pool less each calibration fold, then on the whole pool
            folds = plan["folds"]
            each = len(label) * (folds - 1) // folds
            with refusals(train.estimator, f"the {len(label)} scenes of the pool, or {folds} "
                                           f"calibration fits of about {each} of them, {what}"):
                model, raw = fit_calibrated(estimator, x, label, plan["method"], folds)
            n_fit, n_cal = len(label), len(label)  # every scene's out-of-fold vote
        else:
            fit, cal = plan["split"]
            with refusals(train.estimator, f"{len(fit)} scenes of the pool (and its "
                                           f"probabilities of {len(cal)} more), {what}"):
                raw = estimator.fit(x[fit], label[fit])
                model = calibrate(raw, x[cal], label[cal], plan["method"])
            n_fit, n_cal = len(fit), len(cal)
        models[space] = FinalModel(model, raw, {"method": plan["method"], "folds": plan["folds"],
                                                "n_fit": n_fit, "n_calibration": n_cal},
                                   skops_bytes(model))
    return models


def default_space(curve: Sequence[FitResult], spaces: Sequence[str],
                  fitted: Sequence[str]) -> str | None:
    """The fitted, non-oracle space of best learning AUC (the mean over training sizes of the
    mean test accuracy over repeats, as `evaluate` computes it); ties go to the earlier space
    of `spaces`, and a curve without scores to the first such space."""
    candidates = [s for s in spaces if s in fitted and s not in ORACLE]
    if not candidates:
        return None
    best, best_auc = candidates[0], -np.inf
    for space in candidates:
        rows = [r for r in curve if r.space == space]
        sizes = sorted({r.n_train for r in rows})
        auc = learning_auc(np.array([np.mean([r.scores["accuracy"] for r in rows
                                              if r.n_train == n]) for n in sizes]))
        if np.isfinite(auc) and auc > best_auc:
            best, best_auc = space, auc
    return best


def held_out_scores(models: Mapping[str, FinalModel], features: FeatureSet,
                test_rows: np.ndarray) -> dict[str, dict[str, Any]]:
    """space -> test-split accuracy (calibrated P >= 0.5), Brier score and ECE before and
    after calibration."""
    label = features.success[test_rows]
    out = {}
    for space, final in models.items():
        x = features.matrix(space, test_rows)
        before = probability_of_success(final.raw, x) if len(x) else np.zeros(0)
        after = probability_of_success(final.model, x) if len(x) else np.zeros(0)
        accuracy = float(np.mean((after >= 0.5) == label)) if len(x) else float("nan")
        out[space] = {"accuracy": accuracy, **calibration_scores(label, before, after)}
    return out


def features_schema_id(featurize: Mapping[str, Any]) -> str:
    """A digest of the features a model reads: the artifacts' schema version and the
    featurize params that fix the histograms' layout and values."""
    return f"{SCHEMA_VERSION}-{params_hash(dict(featurize))}"


# a JSON string, or an object's id in skops' schema ("__id__": 140310310843056)
_SCHEMA_TOKEN = re.compile(r'"__id__": (\d+)|"(?:[^"\\]|\\.)*"')


def skops_bytes(model: Any) -> bytes:
    """`model` as a skops file whose bytes depend on the model alone. skops names each array's
    entry, and marks each object (`"__id__"`), by its `id()`, and stamps every entry with the
    time of writing: the ids are renumbered 0, 1, ... and the entries renamed 0.npy, 1.npy,
    ... in the order the schema first names them, and dated 1980. One pass over the schema
    does both: a forest's is a megabyte, naming hundreds of arrays."""
    written = zipfile.ZipFile(io.BytesIO(skops.io.dumps(model)))  # stored: deflated once, below
    schema = written.read("schema.json").decode()
    arrays = [e.filename for e in written.infolist() if e.filename != "schema.json"]
    quoted = {f'"{name}"': name for name in arrays}
    names: dict[str, str] = {}  # entry -> its new name, in the order the schema names them
    ids: dict[str, int] = {}

    def renumbered(match: re.Match) -> str:
        if match.group(1) is not None:
            return f'"__id__": {ids.setdefault(match.group(1), len(ids))}'
        old = quoted.get(match.group(0))
        if old is None:
            return match.group(0)
        new = names.setdefault(old, f"{len(names)}{Path(old).suffix}")
        return f'"{new}"'

    schema = _SCHEMA_TOKEN.sub(renumbered, schema)
    for old in arrays:  # any entry the schema never names (none seen) goes last
        names.setdefault(old, f"{len(names)}{Path(old).suffix}")
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", compression=zipfile.ZIP_DEFLATED) as fixed:
        entries = [("schema.json", schema.encode())]
        entries += [(new, written.read(old)) for old, new in names.items()]
        for name, data in entries:
            info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            fixed.writestr(info, data)
    return out.getvalue()


def save_models(directory: str | Path, models: Mapping[str, FinalModel], *, action: str,
                spaces: Sequence[str], train: TrainConfig, features: FeatureSet, n_train: int,
                featurize: Mapping[str, Any], params: str, default: str | None,
                scores: Mapping[str, Mapping[str, Any]]) -> dict[str, Any]:
    """`<space>.skops` per fitted model and `card.json` (returned) saying what each holds.

    The card is written whatever was fitted, so the folder always exists and says why a
    space has no model.
    """
    entries = {}
    # The folder is replaced whole: no model of an earlier run's spaces is left beside these.
    with atomic_dir(directory) as tmp:
        for space in spaces:
            final = models.get(space)
            entry: dict[str, Any] = {"fitted": final is not None, "order": features.order(space),
                                     "n_features": features.dimension(space)}
            if final is not None:
                (tmp / f"{space}.skops").write_bytes(final.file)
                entry.update({"file": f"{space}.skops",
                              "sha256": hashlib.sha256(final.file).hexdigest(), "n_train": n_train,
                              "calibration": final.calibration,
                              "test": dict(scores.get(space, {}))})
            else:
                entry["reason"] = "too few balanced scenes of both outcomes to fit a model"
            entries[space] = entry
        card = {"card_version": CARD_VERSION, "action": action, "params_hash": params,
                "estimator": train.estimator, "calibration": train.calibration,
                "default_space": default,
                "features": {"schema": features_schema_id(featurize), "featurize": dict(featurize)},
                "spaces": entries}
        write_json(tmp / CARD, card)
    return card


def read_card(directory: str | Path, *, action: str | None = None) -> dict[str, Any]:
    """The card of a model folder (made for `action`, if given); a missing or malformed one,
    or another action's, is an ArtifactError naming it."""
    path = Path(directory) / CARD
    if not path.is_file():
        raise ArtifactError(f"{path}: no model card (has `train` run for this action?)")
    card = read_json(path)
    missing = [k for k in ("card_version", "action", "spaces", "features", "default_space")
               if not isinstance(card, dict) or k not in card]
    if missing:
        raise ArtifactError(f"{path}: not a model card (no {missing[0]!r})")
    if card["card_version"] != CARD_VERSION:
        raise ArtifactError(f"{path}: card version {card['card_version']!r}, this meansend "
                            f"reads {CARD_VERSION} (re-run train)")
    if action is not None and card.get("action") != action:
        raise ArtifactError(f"{path}: made for action {card.get('action')!r}, not {action!r}")
    spaces = card["spaces"]
    if not isinstance(spaces, dict) or not all(isinstance(e, dict) for e in spaces.values()):
        raise ArtifactError(f"{path}: spaces: expected a mapping of each space to its entry")
    return card


def model_file(directory: str | Path, card: Mapping[str, Any], space: str) -> Path:
    """The model file of `space` that the card of `directory` names, checked: its own
    `<space>.skops` in the folder, with the sha256 the card records (a file copied in from
    another action or run is refused). A missing file is left to `load_model` to name."""
    source = Path(directory) / CARD
    entry = card["spaces"][space]
    if not isinstance(entry.get("file"), str):
        raise ArtifactError(f"{source}: spaces.{space}.file: missing (the model's file name)")
    if entry["file"] != f"{space}.skops":
        raise ArtifactError(f"{source}: spaces.{space}.file: {entry['file']!r}, expected "
                            f"'{space}.skops' (a model of this folder)")
    path = Path(directory) / entry["file"]
    if path.is_file():
        if not isinstance(entry.get("sha256"), str):
            raise ArtifactError(f"{source}: spaces.{space}.sha256: missing (re-run train)")
        if hashlib.sha256(path.read_bytes()).hexdigest() != entry["sha256"]:
            raise ArtifactError(f"{path}: not the model file its card {source} names (sha256 "
                                "differs: copied from another action or run? re-run train)")
    return path


def load_model(path: str | Path) -> Any:
    """A model written by `save_models`, loaded by skops trusting scikit-learn, NumPy and
    SciPy types only; anything else in the file, no readable file, or one that holds no
    fitted classifier of the outcomes False and True, is an ArtifactError."""
    path = Path(path)
    if not path.is_file():
        raise ArtifactError(f"{path}: " + ("a folder, not a model file" if path.is_dir() else
                                           "no such model file (has `train` run for this action?)"))
    try:
        untrusted = skops.io.get_untrusted_types(file=path)
    except Exception as exc:  # skops raises zip, JSON and key errors for a damaged file
        raise ArtifactError(f"{path}: not a skops model file ({type(exc).__name__})") from None
    foreign = [t for t in untrusted if not t.startswith(TRUSTED_MODULES)]
    if foreign:
        raise ArtifactError(f"{path}: refusing to load untrusted type {foreign[0]!r}")
    try:
        model = skops.io.load(path, trusted=untrusted)
    except Exception as exc:
        raise ArtifactError(f"{path}: cannot load the model ({type(exc).__name__}: {exc})") \
            from None
    # Trusted types are not enough: an array or a regressor loads as well, and fails on use.
    classes = getattr(model, "classes_", None)
    if not callable(getattr(model, "predict_proba", None)) or classes is None:
        raise ArtifactError(f"{path}: holds a {type(model).__name__}, not a fitted classifier "
                            "(no predict_proba or classes_)")
    classes = np.asarray(classes)
    if classes.dtype != bool or classes.shape != (2,) or classes[0] == classes[1]:
        raise ArtifactError(f"{path}: a classifier of the classes {classes.ravel()[:4].tolist()}, "
                            "expected the two outcomes [False, True]")
    return model


def predictions_table(features: FeatureSet, rows: np.ndarray, models: Mapping[str, Any],
                      spaces: Sequence[str]) -> pa.Table:
    """PREDICTIONS_SCHEMA rows for `rows` of `features`, space by space, in scene-id order;
    `models` maps a space to its (calibrated) classifier."""
    columns: dict[str, list] = {name: [] for name in PREDICTIONS_SCHEMA.names}
    for space in spaces:
        if space not in models or len(rows) == 0:
            continue
        probability = probability_of_success(models[space], features.matrix(space, rows))
        columns["scene_id"].extend(features.scene_id[rows].tolist())
        columns["space"].extend([space] * len(rows))
        columns["probability"].extend(probability.tolist())
        columns["label"].extend(features.success[rows].tolist())
    return pa.table({name: pa.array(values, PREDICTIONS_SCHEMA.field(name).type)
                     for name, values in columns.items()}, schema=PREDICTIONS_SCHEMA)

