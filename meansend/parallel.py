"""Fan-out over scenes: ordered chunks in a process pool, with a progress bar.

Workers are never forked from the parent, so that no pybullet client or other state of the
parent leaks into them; each chunk opens what it needs (a simulator) inside the worker. They
are spawned (a fresh interpreter each), or, in a stage process, forked from a fork server
that the stage starts before its own imports, with the modules its workers need already
imported (`start_fork_server`): the workers then start without importing them again, and the
server's imports overlap the stage's. Results always come back in item order, so outputs do
not depend on the number of workers, nor on how the workers started.
With env MEANSEND_EXECUTOR=ray the chunks run as Ray tasks instead, on a cluster or a Ray
started for the stage (`meansend.ray_executor`), with the same order and the same bound on
the chunks in flight; the default, `local`, is the process pool.
A spawned worker, and the fork server, re-import the parent's main script (all but its
`__main__` block): the stage scripts that fan out therefore import the library inside
`main()`, so that a worker loads only what its task needs (not rerun, for one).
"""

from __future__ import annotations

import itertools
import multiprocessing
import multiprocessing.forkserver
import os
import signal
from collections import deque
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from typing import TypeVar

from tqdm import tqdm

from meansend.errors import MeansendError

T = TypeVar("T")
R = TypeVar("R")
H = TypeVar("H")  # a handle to a submitted chunk


def _lazy_chunks(items: Iterable[T], chunk_size: int) -> Iterator[list[T]]:
    if chunk_size < 1:
        raise ValueError(f"chunk_size must be >= 1, got {chunk_size}")
    iterator = iter(items)
    while chunk := list(itertools.islice(iterator, chunk_size)):
        yield chunk


EXECUTORS = ("local", "ray")
# How the process pool starts its workers: "spawn", or "forkserver" once `start_fork_server` ran.
_start_method = "spawn"


def start_fork_server(modules: Sequence[str]) -> None:
    """Start this process's fork server now, importing `modules` in it, and have every later
    pool fork its workers from that server instead of spawning them.

    For a stage process, before it imports its own modules (`meansend.stage.run_stage`): a
    forked worker has the server's working directory and environment, as they were when it
    started, so a process that changes either later must not call this. Where the platform
    has no fork server, workers are spawned as before.
    """
    global _start_method
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return
    multiprocessing.set_forkserver_preload(list(modules))
    multiprocessing.forkserver.ensure_running()  # returns at once; the server imports meanwhile
    _start_method = "forkserver"


def executor() -> str:
    """Where chunks run: env MEANSEND_EXECUTOR, `local` (the process pool, the default) or `ray`.

    Not a param: outputs never depend on it.
    """
    value = os.environ.get("MEANSEND_EXECUTOR", "").strip() or "local"
    if value not in EXECUTORS:
        raise MeansendError(f"MEANSEND_EXECUTOR: expected one of {', '.join(EXECUTORS)}, "
                            f"got {value!r}")
    return value


def pool_size(workers: int, total: int | None, min_per_worker: int) -> int:
    """How many of `workers` to spawn for `total` items: each must get `min_per_worker` of them.

    A spawned worker pays for its interpreter and imports (docs/SPEED.md), so a few
    cheap items run faster in this process; 1 means no pool. `total` None: all `workers`.
    """
    if total is None:
        return max(1, workers)
    return max(1, min(workers, total // max(1, min_per_worker)))


def imap_chunks(fn: Callable[[list[T]], list[R]], items: Iterable[T], *, workers: int, desc: str,
                chunk_size: int = 8, in_flight: int = 2, total: int | None = None,
                min_per_worker: int = 1) -> Iterator[list[R]]:
    """Yield `fn(chunk)` for ordered chunks of `items`, in order, as they are ready.

    `items` may be a lazy iterable (frames streamed from Parquet; give `total` for the bar).
    One pool serves the whole sequence; at most `in_flight` chunks per worker are pending, so
    memory stays bounded however large the inputs and results (rendered frames) are. `fn`
    must be a top-level (picklable) function taking a list and returning a list. With
    `workers == 1`, or too few items to give each worker `min_per_worker` (see `pool_size`),
    it runs in this process, which gives the same results. With MEANSEND_EXECUTOR=ray every
    chunk is a Ray task, whatever their number (`meansend.ray_executor.imap_ray`).
    """
    if total is None and isinstance(items, Sequence):
        total = len(items)
    on_ray = executor() == "ray"
    requested, workers = workers, pool_size(workers, total, min_per_worker)
    chunks = _lazy_chunks(items, chunk_size)
    with tqdm(total=total, desc=desc, unit="scene", leave=False,
              disable=None if total is None or total > 1 else True) as bar:
        if on_ray:
            from meansend.ray_executor import imap_ray

            for result, size in imap_ray(fn, chunks, workers=requested, in_flight=in_flight,
                                         desc=desc):
                bar.update(size)
                yield result
            return
        if workers <= 1 or (total is not None and total <= chunk_size):
            for chunk in chunks:
                result = fn(chunk)
                bar.update(len(chunk))
                yield result
            return
        context = multiprocessing.get_context(_start_method)
        with ProcessPoolExecutor(max_workers=workers, mp_context=context,
                                 initializer=_leave_interrupts_to_the_parent) as pool:
            for result, size in sliding_window(lambda chunk: pool.submit(fn, chunk),
                                               Future.result, chunks, workers * in_flight,
                                               cancel=Future.cancel):
                bar.update(size)
                yield result


def _leave_interrupts_to_the_parent() -> None:
    """A pool worker ignores Ctrl-C (sent to the whole process group): the stage stops the
    pool, and the workers end after their chunk, with no traceback of their own."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def sliding_window(submit: Callable[[list[T]], H], get: Callable[[H], list[R]],
                   chunks: Iterator[list[T]], window: int,
                   cancel: Callable[[H], object] | None = None) -> Iterator[tuple[list[R], int]]:
    """(result, len(chunk)) for each of `chunks`, in order: each chunk is `submit`ted (a
    handle: a pool's future, a Ray object ref) and its result taken with `get`, oldest first,
    with at most `window` chunks pending, so memory stays bounded however many chunks come.
    On a failure or an early stop, `cancel` (if given) is called on each pending handle."""
    pending: deque[tuple[H, int]] = deque()
    try:
        for chunk in chunks:
            pending.append((submit(chunk), len(chunk)))
            if len(pending) >= window:
                break
        while pending:
            handle, size = pending.popleft()
            result = get(handle)
            for chunk in chunks:
                pending.append((submit(chunk), len(chunk)))
                break
            yield result, size
    finally:
        if cancel is not None:
            for handle, _ in pending:
                cancel(handle)


def map_chunks(fn: Callable[[list[T]], list[R]], items: Iterable[T], *, workers: int, desc: str,
               chunk_size: int = 8, min_per_worker: int = 1) -> list[R]:
    """The results of `fn` over ordered chunks of `items`, concatenated in item order."""
    return [r for result in imap_chunks(fn, items, workers=workers, desc=desc, chunk_size=chunk_size,
                                        min_per_worker=min_per_worker) for r in result]
