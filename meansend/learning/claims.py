"""The paper's findings, judged from paired differences with bootstrap intervals.

Every test is a difference of learning AUC between two spaces of one action (or its mean
over the actions), with the interval of its bootstrap replicates: the two spaces share
their training subsets, random states, test scenes and replicate counts, so the interval is
that of a paired difference. A test reads its interval [low, high] in one of two ways:

- `greater` (the first space learns faster): holds if low > 0, does not hold if high < 0,
  inconclusive otherwise;
- `equal` (the two learn alike, within `margin`): holds if the interval lies inside
  (-margin, +margin), does not hold if it lies wholly outside it, inconclusive otherwise.

A claim holds if every one of its tests holds, does not hold if any does not hold, and is
inconclusive otherwise. The mean over actions combines the b-th replicate of every action
(their resamplings are independent), so its interval is a bootstrap interval too.

"Where success depends on the relation" is decided from the data: the actions whose
`relation` oracle (the ground-truth label alone) has a final accuracy interval above 0.5.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from meansend.learning.evaluate import ActionSummary
from meansend.learning.metrics import percentile_interval

HOLDS, FAILS, OPEN = "holds", "does not hold", "inconclusive"
NOT_EVALUATED = "not evaluated"
MEAN = "mean over actions"


@dataclass(frozen=True)
class Contrast:
    """space minus other, read as `kind` ("greater" or "equal") over `scope`: an action
    name, MEAN, or "relation-dependent" (each action whose success depends on the relation)."""

    space: str
    other: str
    kind: str
    scope: str


CLAIMS: tuple[tuple[str, str, tuple[Contrast, ...]], ...] = (
    ("histograms_beat_pca",
     "The histogram spaces (PCA + histogram) learn faster than PCA where success depends "
     "on the relation",
     tuple(Contrast(h, "pca", "greater", "relation-dependent") for h in ("1d", "2d", "3d"))),
    ("1d_equals_2d", "1D and 2D learn about equally fast",
     (Contrast("1d", "2d", "equal", MEAN),)),
    ("3d_behind_1d_2d", "3D learns more slowly than 1D and 2D",
     (Contrast("1d", "3d", "greater", MEAN), Contrast("2d", "3d", "greater", MEAN))),
    ("pca_last", "PCA learns most slowly of pca, 1d, 2d, 3d",
     tuple(Contrast(h, "pca", "greater", MEAN) for h in ("1d", "2d", "3d"))),
    ("take_gains_nothing", "take gains nothing from the histograms",
     tuple(Contrast(h, "pca", "equal", "take") for h in ("1d", "2d", "3d"))),
    ("histograms_beat_distance",
     "Beyond the paper: the histogram spaces learn faster than the centroid distance alone "
     "where success depends on the relation (they encode more than distance)",
     tuple(Contrast(h, "distance", "greater", "relation-dependent")
           for h in ("1d", "2d", "3d"))),
)


def verdict(kind: str, low: float, high: float, margin: float) -> str:
    """The reading of one interval (see the module docstring)."""
    if not (math.isfinite(low) and math.isfinite(high)):
        return NOT_EVALUATED
    if kind == "greater":
        return HOLDS if low > 0 else FAILS if high < 0 else OPEN
    if -margin < low and high < margin:
        return HOLDS
    return FAILS if low >= margin or high <= -margin else OPEN


def combine(verdicts: list[str]) -> str:
    """A claim's verdict from its tests'."""
    judged = [v for v in verdicts if v != NOT_EVALUATED]
    if not judged:
        return NOT_EVALUATED
    if FAILS in judged:
        return FAILS
    return HOLDS if all(v == HOLDS for v in judged) else OPEN


def relation_dependent(summaries: dict[str, ActionSummary]) -> list[str] | None:
    """The actions whose relation oracle's final accuracy interval lies above 0.5; None when
    the `relation` space was not trained."""
    out = []
    for action, summary in summaries.items():
        if "relation" not in summary.spaces:
            return None
        low = summary.spaces["relation"].metrics["accuracy_ci95"][0]
        if math.isfinite(low) and low > 0.5:
            out.append(action)
    return out


def judge(summaries: dict[str, ActionSummary], *, level: float, margin: float) -> dict:
    """claims.json: every claim of CLAIMS with its tests and verdict."""
    dependent = relation_dependent(summaries)
    claims = []
    for name, statement, contrasts in CLAIMS:
        tests, notes = [], []
        for c in contrasts:
            if c.scope == "relation-dependent":
                scopes = dependent if dependent is not None else list(summaries)
                if dependent is None:
                    notes.append("no `relation` space: judged on every action")
            else:
                scopes = [c.scope]
            for scope in scopes:
                tests.append(contrast_test(summaries, c, scope, level, margin))
        claims.append({"claim": name, "statement": statement,
                       "verdict": combine([t["verdict"] for t in tests]), "tests": tests,
                       "note": "; ".join(sorted(set(notes))) or None})
    return {"metric": "learning_auc", "level": level, "margin": margin,
            "relation_dependent": dependent, "claims": claims}


def contrast_test(summaries: dict[str, ActionSummary], c: Contrast, scope: str, level: float,
                  margin: float) -> dict:
    """One test of a claim: the contrast's difference of learning AUC over `scope` (an
    action, or MEAN over all), its paired interval and verdict."""
    actions = list(summaries) if scope == MEAN else [scope]
    pairs = [(summaries[a].spaces.get(c.space), summaries[a].spaces.get(c.other))
             for a in actions if a in summaries]
    pairs = [(x, y) for x, y in pairs if x is not None and y is not None
             and math.isfinite(x.metrics["learning_auc"])
             and math.isfinite(y.metrics["learning_auc"])]
    test = {"scope": scope, "contrast": f"{c.space} - {c.other}", "kind": c.kind,
            "n_actions": len(pairs)}
    if not pairs:
        return {**test, "difference": math.nan, "ci95": [math.nan, math.nan],
                "verdict": NOT_EVALUATED}
    difference = np.mean([x.metrics["learning_auc"] - y.metrics["learning_auc"]
                          for x, y in pairs])
    replicates = np.mean([x.auc_replicates - y.auc_replicates for x, y in pairs], axis=0)
    low, high = percentile_interval(replicates, level)
    return {**test, "difference": round(float(difference), 6),
            "ci95": [round(low, 6), round(high, 6)], "verdict": verdict(c.kind, low, high, margin)}
