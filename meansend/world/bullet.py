"""pybullet, imported and connected without its C banners on stdout.

pybullet's C code prints its build time (to stderr) when imported and `argv[0]=` (to
stdout, through C stdio, flushed at exit) when a client connects. Both go to /dev/null
here, so that a stage's output is its own one-line log; Python exceptions are unaffected.
"""

from __future__ import annotations

import ctypes
import functools
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def quiet_c_output() -> Iterator[None]:
    """Send file descriptors 1 and 2 (C stdio included) to /dev/null for the block."""
    sys.stdout.flush()
    sys.stderr.flush()
    libc = ctypes.CDLL(None)
    saved = [os.dup(1), os.dup(2)]
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        libc.fflush(None)  # what C buffered while redirected is discarded, not printed later
        for fd, copy in zip((1, 2), saved, strict=True):
            os.dup2(copy, fd)
            os.close(copy)
        os.close(devnull)


with quiet_c_output():
    import pybullet  # noqa: E402
    from pybullet_utils.bullet_client import BulletClient  # noqa: E402


class _Client(BulletClient):
    """A BulletClient that binds each pybullet function to its client once: the base class
    builds a new `functools.partial` on every attribute access, about 1,000 a trial."""

    def __getattr__(self, name):
        attribute = super().__getattr__(name)
        if name != "disconnect" and isinstance(attribute, functools.partial):
            self.__dict__[name] = attribute
        return attribute


def connect_direct() -> BulletClient:
    """A new pybullet client in DIRECT mode (no GUI), without the connection banner."""
    with quiet_c_output():
        return _Client(connection_mode=pybullet.DIRECT)


__all__ = ["BulletClient", "connect_direct", "pybullet", "quiet_c_output"]
