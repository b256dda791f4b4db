"""Per-scene random generators: the only source of randomness in meansend.

A scene's generator depends on (seed, action, scene index, stream) alone, so results do
not depend on the number of workers or on the order scenes are processed in.
"""

from __future__ import annotations

import hashlib

import numpy as np


def scene_rng(seed: int, action: str, scene_index: int, stream: str = "simulate") -> np.random.Generator:
    """A Generator for one scene of one action; `stream` separates the stages' draws."""
    # Python's hash() of a str is salted per process; a digest is the same everywhere.
    words = [int.from_bytes(hashlib.sha256(s.encode()).digest()[:4], "little") for s in (action, stream)]
    return np.random.default_rng(np.random.SeedSequence([int(seed), words[0], int(scene_index), words[1]]))
