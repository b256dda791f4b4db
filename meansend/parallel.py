"""Fan-out over scenes: ordered chunks in a process pool, with a progress bar.

Workers are spawned, not forked, so that no pybullet client or other state of the parent
leaks into them; each chunk opens what it needs (a simulator) inside the worker.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import TypeVar

from tqdm import tqdm

T = TypeVar("T")
R = TypeVar("R")


def chunked(items: Sequence[T], chunk_size: int) -> list[list[T]]:
    """`items` in consecutive chunks of at most `chunk_size`, in order."""
    if chunk_size < 1:
        raise ValueError(f"chunk_size must be >= 1, got {chunk_size}")
    return [list(items[i:i + chunk_size]) for i in range(0, len(items), chunk_size)]


def map_chunks(fn: Callable[[list[T]], list[R]], items: Sequence[T], *, workers: int, desc: str,
               chunk_size: int = 8) -> list[R]:
    """Apply `fn` to ordered chunks of `items`; the results, concatenated in item order.

    `fn` must be a top-level (picklable) function taking a list and returning a list. With
    `workers == 1` it runs in this process, which gives the same results.
    """
    chunks = chunked(items, chunk_size)
    results: list[list[R] | None] = [None] * len(chunks)
    with tqdm(total=len(items), desc=desc, unit="scene", leave=False,
              disable=None if len(items) > 1 else True) as bar:
        if workers <= 1 or len(chunks) <= 1:
            for i, chunk in enumerate(chunks):
                results[i] = fn(chunk)
                bar.update(len(chunk))
        else:
            context = multiprocessing.get_context("spawn")
            with ProcessPoolExecutor(max_workers=min(workers, len(chunks)), mp_context=context) as pool:
                futures = {pool.submit(fn, chunk): i for i, chunk in enumerate(chunks)}
                for future in as_completed(futures):
                    i = futures[future]
                    results[i] = future.result()
                    bar.update(len(chunks[i]))
    return [r for chunk_results in results for r in chunk_results]  # type: ignore[union-attr]
