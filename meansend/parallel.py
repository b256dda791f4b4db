"""Fan-out over scenes: ordered chunks in a process pool, with a progress bar.

Workers are spawned, not forked, so that no pybullet client or other state of the parent
leaks into them; each chunk opens what it needs (a simulator) inside the worker. Results
always come back in item order, so outputs do not depend on the number of workers.
"""

from __future__ import annotations

import multiprocessing
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from typing import TypeVar

from tqdm import tqdm

T = TypeVar("T")
R = TypeVar("R")


def chunked(items: Sequence[T], chunk_size: int) -> list[list[T]]:
    """`items` in consecutive chunks of at most `chunk_size`, in order."""
    if chunk_size < 1:
        raise ValueError(f"chunk_size must be >= 1, got {chunk_size}")
    return [list(items[i:i + chunk_size]) for i in range(0, len(items), chunk_size)]


def imap_chunks(fn: Callable[[list[T]], list[R]], items: Sequence[T], *, workers: int, desc: str,
                chunk_size: int = 8, in_flight: int = 2) -> Iterator[list[R]]:
    """Yield `fn(chunk)` for ordered chunks of `items`, in order, as they are ready.

    One pool serves the whole sequence; at most `in_flight` chunks per worker are pending, so
    memory stays bounded however large the results (rendered frames) are. `fn` must be a
    top-level (picklable) function taking a list and returning a list. With `workers == 1`
    it runs in this process, which gives the same results.
    """
    chunks = chunked(items, chunk_size)
    with tqdm(total=len(items), desc=desc, unit="scene", leave=False,
              disable=None if len(items) > 1 else True) as bar:
        if workers <= 1 or len(chunks) <= 1:
            for chunk in chunks:
                result = fn(chunk)
                bar.update(len(chunk))
                yield result
            return
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=min(workers, len(chunks)), mp_context=context) as pool:
            pending: deque[tuple[Future, int]] = deque()
            todo = iter(chunks)
            for chunk in todo:
                pending.append((pool.submit(fn, chunk), len(chunk)))
                if len(pending) >= workers * in_flight:
                    break
            while pending:
                future, size = pending.popleft()
                result = future.result()
                for chunk in todo:
                    pending.append((pool.submit(fn, chunk), len(chunk)))
                    break
                bar.update(size)
                yield result


def map_chunks(fn: Callable[[list[T]], list[R]], items: Sequence[T], *, workers: int, desc: str,
               chunk_size: int = 8) -> list[R]:
    """The results of `fn` over ordered chunks of `items`, concatenated in item order."""
    return [r for result in imap_chunks(fn, items, workers=workers, desc=desc,
                                        chunk_size=chunk_size) for r in result]
