"""Seeded random streams: every draw comes from (episode seed, component, index...).

``rng_for(seed, "odometry", tick)`` gives the same numbers for the same seed, component and
tick whatever else ran before, so adding a component never changes another's draws.
"""

import zlib

import numpy as np

__all__ = ["component_id", "rng_for"]


def component_id(component: str) -> int:
    """A stable 32-bit id of a component name (CRC-32, not Python's salted ``hash``)."""
    return zlib.crc32(component.encode("utf-8"))


def rng_for(seed: int, component: str, *index: int) -> np.random.Generator:
    """A generator seeded from the episode seed, a component name and integer indices."""
    if seed < 0:
        raise ValueError(f"seed = {seed}: must be >= 0")
    return np.random.default_rng([int(seed), component_id(component), *(int(i) for i in index)])
