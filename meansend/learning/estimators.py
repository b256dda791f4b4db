"""Classifiers from config: any scikit-learn estimator named by `_target_` (docs/SPEC.md section 8)."""

from __future__ import annotations

import contextlib
import re
from collections.abc import Iterator, Mapping
from typing import Any

from sklearn.base import ClassifierMixin, is_classifier

from meansend.errors import ConfigError

KEY = "train.estimator"


def build_estimator(config: Mapping[str, Any], random_state: int) -> ClassifierMixin:
    """A fresh, unfitted classifier from `config` (a `_target_` mapping, nested ones allowed).

    Every `random_state` parameter it has (a pipeline's steps included) is set to
    `random_state`, so that fits are reproducible. The classifier must give probabilities.
    """
    from hydra.errors import InstantiationException
    from hydra.utils import instantiate

    try:
        estimator = instantiate(dict(config), _convert_="all")
    except InstantiationException as exc:
        cause = exc.__cause__ or exc  # hydra wraps the import or constructor error
        lines = [line.strip() for line in str(cause).splitlines() if line.strip()]
        reason = (" ".join(lines[:2]) or type(cause).__name__).split(", set env var")[0]
        raise ConfigError(f"{KEY}: cannot build {config.get('_target_')!r} ({reason})") from None
    if not is_classifier(estimator):
        raise ConfigError(f"{KEY}._target_: {config.get('_target_')!r} is not a classifier")
    if not hasattr(estimator, "predict_proba"):
        raise ConfigError(f"{KEY}: {config.get('_target_')!r} gives no probabilities "
                          "(predict_proba); ROC AUC and Brier score need them")
    seeds = {name: random_state for name in estimator.get_params(deep=True)
             if name == "random_state" or name.endswith("__random_state")}
    return estimator.set_params(**seeds)


@contextlib.contextmanager
def refusals(config: Mapping[str, Any], what: str) -> Iterator[None]:
    """A ValueError of scikit-learn's while fitting or predicting with the classifier of
    `config` becomes a ConfigError naming `train.estimator` and `what` (the scenes it was
    given): a setting that holds for the 20 scenes of `check_estimator` can fail on a
    training set, as `n_neighbors: 5` on a learning curve's 2 scenes."""
    try:
        yield
    except ValueError as exc:
        reason = " ".join(str(exc).split())
        raise ConfigError(f"{KEY}: {config.get('_target_')!r} failed on {what}: {reason}") from exc


def check_estimator(config: Mapping[str, Any]) -> None:
    """Build the classifier of `config` and fit it on 20 synthetic scenes of two outcomes, so
    that a setting scikit-learn refuses only when fitting (`n_estimators: -5`) fails here,
    once, as one line naming its key, before any real fit."""
    import numpy as np

    estimator = build_estimator(config, 0)
    x = np.random.default_rng(0).normal(size=(20, 2)) + np.repeat([[0.0], [2.0]], 10, axis=0)
    y = np.repeat([0, 1], 10)
    try:
        estimator.fit(x, y)
    except (ValueError, TypeError) as exc:
        reason = " ".join(str(exc).split())
        named = re.match(r"The '(\w+)' parameter", reason)
        key = f"{KEY}.{named.group(1)}" if named else KEY
        raise ConfigError(f"{key}: {reason}") from None
