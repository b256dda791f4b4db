"""Random generators of the learning stages, keyed by what they decide, never by worker."""

from __future__ import annotations

import hashlib

import numpy as np


def learning_rng(seed: int, action: str, stream: str, *indices: int) -> np.random.Generator:
    """A Generator for one decision of one action (`stream` names it, `indices` locate it).

    The same (seed, action, stream, indices) give the same draws in any process, so a
    learning curve does not depend on the number of workers or the order of its fits.
    """
    words = [int.from_bytes(hashlib.sha256(s.encode()).digest()[:4], "little")
             for s in (action, stream)]
    return np.random.default_rng(np.random.SeedSequence(
        [int(seed), words[0], words[1], *(int(i) for i in indices)]))
