"""pybullet, imported and connected without its C banners on stdout.

pybullet's C code prints its build time when imported and `argv[0]=` when a client
connects, through C stdio, which reaches the stage logs at exit. Both go to /dev/null here,
so that a stage's output is its own one-line log.
"""

from __future__ import annotations

import ctypes
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def quiet_stdout() -> Iterator[None]:
    """Send file descriptor 1 (C stdio included) to /dev/null for the duration of the block."""
    sys.stdout.flush()
    libc = ctypes.CDLL(None)
    saved = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
    finally:
        libc.fflush(None)  # what C buffered while redirected is discarded, not printed later
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


with quiet_stdout():
    import pybullet  # noqa: E402
    from pybullet_utils.bullet_client import BulletClient  # noqa: E402


def connect_direct() -> BulletClient:
    """A new pybullet client in DIRECT mode (no GUI), without the connection banner."""
    with quiet_stdout():
        return BulletClient(connection_mode=pybullet.DIRECT)


__all__ = ["BulletClient", "connect_direct", "pybullet", "quiet_stdout"]
