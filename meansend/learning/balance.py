"""Balance by COG distance, and the held-out test split (docs/SPEC.md section 8).

Scenes that hold an unseen object (`balance.unseen_objects`, a fixed partition of the 29
objects) are set apart first: they form the `unseen` part, a second test set that measures
generalisation to objects no training scene holds. Of the other (seen) scenes, the test split
is drawn next, stratified by outcome, so that no decision about the training pool looks at
a test scene; the rest is the training pool. Each of the three parts is then balanced on its
own: every scene of its rarer outcome is kept, and as many scenes of the commoner outcome
are drawn, without replacement, each the nearest in COG distance to one kept scene (visited
in random order). The two outcomes then have about the same distance distribution, so a
classifier cannot predict the outcome from the distance between the objects alone (as far
as the distributions can be matched: the report gives the KS statistic before and after).
"""

from __future__ import annotations

import bisect
import logging
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
from scipy.stats import ks_2samp

from meansend.artifacts import read_table, unique_ids
from meansend.errors import ArtifactError
from meansend.learning.seeds import learning_rng

log = logging.getLogger(__name__)

SPLIT_SCHEMA = pa.schema([
    pa.field("scene_id", pa.int64(), nullable=False),
    pa.field("split", pa.string(), nullable=False),  # one of PARTS
])
PARTS = ("train", "test", "unseen")
# The columns of `meansend.simulate.TRIALS_SCHEMA` that balance reads: which objects a scene holds.
OBJECTS_SCHEMA = pa.schema([
    pa.field("scene_id", pa.int64(), nullable=False),
    pa.field("other_name", pa.string(), nullable=False),
    pa.field("toy_name", pa.string(), nullable=False),
])




def read_split(path: str | Path, params: Mapping[str, Any] | None = None,
               action: str | None = None) -> pa.Table:
    """Read balance's `split.parquet`: each scene once, each labelled with one of PARTS; else
    an ArtifactError naming the file (an unknown label would silently count as training)."""
    table = read_table(path, SPLIT_SCHEMA, params=params, action=action)
    unique_ids(path, table.column("scene_id").to_pylist())
    for scene_id, label in zip(table.column("scene_id").to_pylist(),
                               table.column("split").to_pylist(), strict=True):
        if label not in PARTS:
            raise ArtifactError(f"{path}: scene {scene_id} has split {label!r} "
                                f"(expected one of {', '.join(PARTS)})")
    return table


@dataclass(frozen=True)
class Balanced:
    """The kept scenes, sorted by id: scene_id (n,) int64, split (n,) str; and the report."""

    scene_id: np.ndarray
    split: np.ndarray
    report: dict[str, Any]

    def table(self) -> pa.Table:
        return pa.table({"scene_id": pa.array(self.scene_id, pa.int64()),
                         "split": pa.array(self.split.tolist(), pa.string())}, schema=SPLIT_SCHEMA)


def stratified_test_mask(success: np.ndarray, test_fraction: float,
                         rng: np.random.Generator) -> np.ndarray:
    """(N,) bool, True for test scenes: `test_fraction` of each outcome, rounded.

    An outcome with two or more scenes puts at least one in each part; a single scene
    goes to training, where it is of more use.
    """
    mask = np.zeros(len(success), dtype=bool)
    for outcome in (False, True):
        members = np.flatnonzero(success == outcome)
        count = int(round(test_fraction * len(members)))
        if len(members) >= 2:
            count = min(max(count, 1), len(members) - 1)
        else:
            count = 0
        mask[rng.permutation(members)[:count]] = True
    return mask


def match_by_distance(reference: np.ndarray, candidates: np.ndarray, rng: np.random.Generator,
                      caliper: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Pairs (reference index, candidate index) matched on distance (metres), without replacement.

    Reference scenes are visited in random order; each takes the unused candidate nearest
    to it (the nearer of its two sorted neighbours, the lower on a tie). With `caliper` > 0
    a reference scene whose nearest unused candidate is farther than `caliper` stays
    unmatched. Returns two (k,) int64 arrays, k <= min(n, m).
    """
    order = np.argsort(candidates, kind="stable")
    values, ids = candidates[order].tolist(), order.tolist()
    matched_reference, matched_candidate = [], []
    for i in rng.permutation(len(reference)):
        if not values:
            break
        r = reference[i]
        j = bisect.bisect_left(values, r)
        if j == len(values) or (j > 0 and r - values[j - 1] <= values[j] - r):
            j -= 1
        if caliper > 0 and abs(values[j] - r) > caliper:
            continue
        matched_reference.append(int(i))
        matched_candidate.append(ids.pop(j))
        del values[j]
    return (np.asarray(matched_reference, dtype=np.int64),
            np.asarray(matched_candidate, dtype=np.int64))


def balance_part(success: np.ndarray, distance: np.ndarray, rng: np.random.Generator,
                 caliper: float = 0.0) -> np.ndarray:
    """Sorted indices of a half-positive, half-negative subset matched on `distance`.

    The rarer outcome is the reference: all of it is kept, unless `caliper` > 0 leaves some
    of it unmatched.
    """
    positives, negatives = np.flatnonzero(success), np.flatnonzero(~success)
    if len(positives) <= len(negatives):
        keep, pool = positives, negatives
    else:
        keep, pool = negatives, positives
    reference, drawn = match_by_distance(distance[keep], distance[pool], rng, caliper)
    return np.sort(np.concatenate([keep[reference], pool[drawn]]))


def ks(success: np.ndarray, distance: np.ndarray) -> tuple[float, float]:
    """Two-sample KS statistic and p-value of the positives' vs negatives' distances (NaN if one is empty)."""
    positives, negatives = distance[success], distance[~success]
    if len(positives) == 0 or len(negatives) == 0:
        return float("nan"), float("nan")
    with warnings.catch_warnings():
        # with tied distances the exact p-value can fail; scipy then falls back to the
        # asymptotic one, which is what we want, and says so in a warning per call
        warnings.simplefilter("ignore", RuntimeWarning)
        result = ks_2samp(positives, negatives)
    return float(result.statistic), float(result.pvalue)


def check_objects(names: list[str], key: str = "balance.unseen_objects") -> None:
    """A ConfigError naming `key[i]` for the first name that is not one of the 29 objects."""
    from meansend.errors import ConfigError
    from meansend.world.objects import OBJECTS

    for i, name in enumerate(names):
        if name not in OBJECTS:
            raise ConfigError(f"{key}[{i}]: unknown object {name!r} (known: {', '.join(OBJECTS)})")


def unseen_mask(objects: pa.Table, scene_id: np.ndarray, unseen_objects: list[str],
                source: str) -> np.ndarray:
    """(N,) bool, True where scene `scene_id[i]` holds an object of `unseen_objects`.

    `objects` has the OBJECTS_SCHEMA columns (simulate's trials); a scene id missing from
    it is an ArtifactError naming `source`.
    """
    ids = objects.column("scene_id").to_numpy().astype(np.int64)
    names = [np.asarray(objects.column(c).to_pylist(), dtype=object)
             for c in ("other_name", "toy_name")]
    held = np.isin(names[0], list(unseen_objects)) | np.isin(names[1], list(unseen_objects))
    order = np.argsort(ids, kind="stable")
    index = np.clip(np.searchsorted(ids[order], scene_id), 0, max(len(ids) - 1, 0))
    found = (ids[order][index] == scene_id) if len(ids) else np.zeros(len(scene_id), bool)
    if not np.all(found):
        raise ArtifactError(f"{source}: scene ids {scene_id[~found][:3].tolist()} of the "
                            "features are not in the trials")
    return held[order][index]


def balance(scene_id: np.ndarray, success: np.ndarray, distance: np.ndarray, *, action: str,
            seed: int, test_fraction: float, caliper: float = 0.0,
            unseen: np.ndarray | None = None) -> Balanced:
    """Balance one action's scenes and split them; see the module docstring.

    scene_id (N,) int64, success (N,) bool, distance (N,) float64 metres between the
    perceived centroids; unseen (N,) bool, True for a scene with an unseen object (None:
    none). Scenes with a non-finite distance are left out and counted. `caliper` (metres,
    0 for none) bounds the distance between matched scenes.
    """
    finite = np.isfinite(distance)
    ids, outcome, dist = scene_id[finite], success[finite], distance[finite]
    held_out = np.zeros(len(ids), bool) if unseen is None else np.asarray(unseen, bool)[finite]
    seen = np.flatnonzero(~held_out)
    test = np.zeros(len(ids), bool)
    test[seen] = stratified_test_mask(outcome[seen], test_fraction,
                                      learning_rng(seed, action, "split"))
    kept, parts = [], []
    for index, (name, in_part) in enumerate((("train", ~test & ~held_out), ("test", test),
                                             ("unseen", held_out))):
        rows = np.flatnonzero(in_part)
        chosen = rows[balance_part(outcome[rows], dist[rows],
                                   learning_rng(seed, action, "balance", index), caliper)]
        kept.append(chosen)
        parts.append(np.full(len(chosen), name, dtype=object))
    rows, split = np.concatenate(kept), np.concatenate(parts)
    order = np.argsort(ids[rows], kind="stable")
    rows, split = rows[order], split[order]

    n_pos, n_neg = int(outcome[seen].sum()), int((~outcome[seen]).sum())
    in_seen = split != "unseen"
    before = ks(outcome[seen], dist[seen])
    after = ks(outcome[rows[in_seen]], dist[rows[in_seen]])
    notes = []
    if (~finite).any():
        notes.append(f"{int((~finite).sum())} scenes without a finite COG distance left out")
    if min(n_pos, n_neg) == 0:
        notes.append("one outcome only (%s): nothing to balance, the split is empty"
                     % ("no successes" if n_pos == 0 else "no failures"))
    elif not (split == "test").any():
        notes.append("too few scenes of the rarer outcome for a test split")
    n_unseen = int(held_out.sum())
    if n_unseen and not (split == "unseen").any():
        notes.append(f"{n_unseen} scenes with an unseen object, not both outcomes: "
                     "no unseen test set")
    report = {
        "available": int(len(scene_id)), "available_seen": int(len(seen)),
        "available_unseen": n_unseen, "available_positives": int(outcome.sum()),
        "available_negatives": int((~outcome).sum()), "dropped_nonfinite_distance": int((~finite).sum()),
        "positives": int(outcome[rows[in_seen]].sum()),  # of train and test
        "negatives": int((~outcome[rows[in_seen]]).sum()),
        "train": int((split == "train").sum()), "test": int((split == "test").sum()),
        "unseen": int((split == "unseen").sum()),
        "matched_outcome": None if min(n_pos, n_neg) == 0 else
        ("negatives" if n_pos <= n_neg else "positives"),
        "caliper": caliper, "ks_before": before[0], "ks_pvalue_before": before[1],
        "ks_after": after[0], "ks_pvalue_after": after[1],
        "note": "; ".join(notes) or None,
    }
    for note in notes:
        log.warning("%s: %s", action, note)
    return Balanced(ids[rows], split.astype(str) if len(split) else np.zeros(0, dtype=str), report)


@dataclass(frozen=True)
class SplitRows:
    """Row indices into a FeatureSet of each part of a split: (k,) int64 each, by scene id."""

    pool: np.ndarray
    test: np.ndarray
    unseen: np.ndarray


def split_rows(split: pa.Table, rows_of: Any, source: str) -> SplitRows:
    """The parts of `split` (SPLIT_SCHEMA) as rows, by `rows_of(scene_ids, source)` of a
    FeatureSet; an unknown part name is an ArtifactError."""
    part = np.asarray(split.column("split").to_pylist(), dtype=object)
    unknown = sorted(set(part.tolist()) - set(PARTS))
    if unknown:
        raise ArtifactError(f"{source}: unknown split {unknown[0]!r} (expected one of "
                            f"{', '.join(PARTS)})")
    rows = rows_of(split.column("scene_id").to_numpy(), source)
    return SplitRows(*(rows[part == name] for name in PARTS))
