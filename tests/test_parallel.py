"""Fan-out and seeding: results in item order and independent of the number of workers."""

from __future__ import annotations

import numpy as np
import pytest

from meansend.parallel import map_chunks, pool_size
from meansend.seeding import scene_rng


def draw(chunk: list[int]) -> list[float]:
    return [float(scene_rng(7, "lift", i).random()) for i in chunk]


def test_map_chunks_hands_fn_ordered_chunks_and_rejects_bad_sizes():
    seen: list[list[int]] = []

    def record(chunk: list[int]) -> list[int]:
        seen.append(chunk)
        return chunk

    assert map_chunks(record, range(5), workers=1, desc="t", chunk_size=2) == [0, 1, 2, 3, 4]
    assert seen == [[0, 1], [2, 3], [4]]
    with pytest.raises(ValueError, match="chunk_size"):
        map_chunks(record, [1], workers=1, desc="t", chunk_size=0)


def test_map_chunks_same_results_with_one_and_two_workers():
    items = list(range(20))
    one = map_chunks(draw, items, workers=1, desc="t", chunk_size=3)
    two = map_chunks(draw, items, workers=2, desc="t", chunk_size=3)
    assert one == two == draw(items)


def test_pool_size_gives_each_worker_enough_items():
    assert pool_size(2, 16, 8) == 2
    assert pool_size(2, 15, 8) == 1  # one worker's share would be too small: no pool
    assert pool_size(4, 1000, 8) == 4
    assert pool_size(2, 0, 8) == 1
    assert pool_size(3, None, 8) == 3  # a stream of unknown length uses every worker


def test_map_chunks_runs_in_this_process_below_min_per_worker():
    items = list(range(6))
    # a lambda cannot be pickled: this passes only because no worker is spawned
    assert map_chunks(lambda c: [x * 2 for x in c], items, workers=2, desc="t", chunk_size=2,
                      min_per_worker=4) == [x * 2 for x in items]


def test_scene_rng_depends_on_every_part_and_nothing_else():
    base = scene_rng(0, "lift", 3).random(4)
    assert np.array_equal(base, scene_rng(0, "lift", 3).random(4))
    for other in (scene_rng(1, "lift", 3), scene_rng(0, "pull", 3), scene_rng(0, "lift", 4),
                  scene_rng(0, "lift", 3, stream="render")):
        assert not np.array_equal(base, other.random(4))
