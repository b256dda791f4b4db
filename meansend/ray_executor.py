"""Chunks as Ray tasks: the fan-out of `meansend.parallel` on a Ray cluster (MEANSEND_EXECUTOR=ray).

With RAY_ADDRESS set, a stage joins that cluster; without it, it starts a Ray of its own on
this machine with one CPU per worker, which ends with the stage's process. Results come back
to the stage's process in item order and it alone writes the outputs, so the nodes need no
shared filesystem, and the outputs are those of the local pool byte for byte (each chunk's
result depends on its items alone, never on where it ran).

Each node runs the workers' code from its own installed meansend (the same commit as the
node that runs `dvc`: docs/CLUSTER.md). Ray is imported here only, lazily: the default
path and `make repro` never need it.
"""

from __future__ import annotations

import logging
import os
import socket
import sys
from collections.abc import Callable, Iterator
from typing import Any, TypeVar

from meansend.errors import MeansendError
from meansend.parallel import sliding_window

T = TypeVar("T")
R = TypeVar("R")

log = logging.getLogger(__name__)

# A task whose worker process died (killed, out of memory, its node lost) runs again this
# often; an exception raised by the task's own code is not retried: it would fail again.
MAX_RETRIES = 3
# How long joining a cluster may take before it is an error. Ray's own client retries an
# unreachable address for minutes (20 tries of 10 s in 2.61) before it gives up.
CONNECT_TIMEOUT_S = 10


def _import_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise MeansendError("MEANSEND_EXECUTOR=ray: Ray is not installed "
                            "(pip install 'meansend[ray]')") from None
    return ray


def _probe(address: str) -> None:
    """MeansendError unless a TCP connection to `address` (host:port) opens within the timeout."""
    host, _, port = address.removeprefix("ray://").rpartition(":")
    if not host or not port.isdigit():
        raise MeansendError(f"RAY_ADDRESS: expected host:port, got {address!r}")
    try:
        with socket.create_connection((host, int(port)), timeout=CONNECT_TIMEOUT_S):
            pass
    except OSError as exc:
        raise MeansendError(f"RAY_ADDRESS: no Ray cluster reachable at {address} "
                            f"({exc.strerror or type(exc).__name__})") from None


def connect(workers: int) -> Any:
    """The `ray` module, connected: to RAY_ADDRESS's cluster, else to a new local one.

    A process already connected (a test's shared cluster) stays as it is. The local Ray
    gets `workers` CPUs and no dashboard; it is shut down when this process exits.
    """
    ray = _import_ray()
    if ray.is_initialized():
        return ray
    address = os.environ.get("RAY_ADDRESS", "").strip()
    options: dict[str, Any] = {"include_dashboard": False, "logging_level": logging.WARNING}
    if address and address != "auto":
        _probe(address)
        # one try of Ray's own connection loop (about 10 s), not twenty
        os.environ.setdefault("RAY_gcs_server_port_wait_time_s", "1")
    try:
        if address:
            ray.init(address=address, **options)
        else:
            # Ray runs its workers at nice 15 (so that its own daemons stay responsive); the
            # stage's chunks should run at the stage's priority, as the pool's do, or on a
            # machine shared with other work every other process takes the CPU from them.
            os.environ.setdefault("RAY_worker_niceness", "0")
            ray.init(address="local", num_cpus=workers, **options)
    except ConnectionError as exc:  # Ray's errors for a cluster it cannot reach or join
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise MeansendError(f"RAY_ADDRESS={address or '(local)'}: {first}") from None
    resources = ray.cluster_resources()
    log.info("ray: %s, %d CPUs on %d nodes", address or "a local cluster",
             int(resources.get("CPU", 0)), len([n for n in ray.nodes() if n.get("Alive")]))
    return ray


def _run_chunk(fn: Callable[[list[T]], list[R]], chunk: list[T]) -> list[R]:
    try:
        return fn(chunk)
    finally:
        # Ray kills its workers when it shuts down, so nothing a worker keeps open from one
        # task to the next is ever closed: each task closes the Simulators it opened (and
        # their temporary folders), as a chunk of the process pool did before it kept them.
        simulator = sys.modules.get("meansend.world.simulator")
        if simulator is not None:
            simulator.close_shared_simulators()


_REMOTE: dict[str, Any] = {}  # the remote function, made once per process


def _remote(ray: Any) -> Any:
    if "run_chunk" not in _REMOTE:
        _REMOTE["run_chunk"] = ray.remote(num_cpus=1, max_retries=MAX_RETRIES,
                                          retry_exceptions=False)(_run_chunk)
    return _REMOTE["run_chunk"]


def imap_ray(fn: Callable[[list[T]], list[R]], chunks: Iterator[list[T]], *, workers: int,
             in_flight: int, desc: str) -> Iterator[tuple[list[R], int]]:
    """(fn(chunk), len(chunk)) for each chunk, in order, each computed by a Ray task.

    At most `in_flight` tasks per CPU of the cluster are pending at once (a sliding window
    of object refs, taken oldest first), which bounds memory as the local pool does. `fn`
    is put in the object store once, not sent with every task.
    """
    ray = connect(workers)
    cpus = max(1, int(ray.cluster_resources().get("CPU", workers)))
    run_chunk = _remote(ray)
    fn_ref = ray.put(fn)
    yield from sliding_window(lambda chunk: run_chunk.remote(fn_ref, chunk),
                              lambda ref: _get(ray, ref, desc), chunks, cpus * in_flight,
                              cancel=ray.cancel)  # nothing left running after a failure


def _get(ray: Any, ref: Any, desc: str) -> Any:
    """The result of `ref`; the task's own MeansendError as it was raised (one line), and a
    task lost beyond its retries as a MeansendError naming the stage's fan-out."""
    try:
        return ray.get(ref)
    except ray.exceptions.RayTaskError as exc:
        if isinstance(exc.cause, MeansendError):
            raise exc.cause from None
        raise
    except ray.exceptions.RayError as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
        raise MeansendError(f"{desc}: a Ray task was lost after {MAX_RETRIES} retries "
                            f"({type(exc).__name__}: {first})") from None
