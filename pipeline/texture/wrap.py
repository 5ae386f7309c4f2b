"""§9.1 wrap modes, applied to integer texel indices as OpenGL 4.6 (§8.14.2) does."""

import numpy as np

WRAP_MODES = ("repeat", "clamp_to_edge", "mirrored_repeat")


def _mirror(a):
    return np.where(a >= 0, a, -(1 + a))


def wrap(i, size, mode):
    """Texel index i (any integer) of an axis of `size` texels brought into [0, size)."""
    if mode == "repeat":
        return np.mod(i, size)
    if mode == "clamp_to_edge":
        return np.clip(i, 0, size - 1)
    if mode == "mirrored_repeat":
        return (size - 1) - _mirror(np.mod(i, 2 * size) - size)
    raise ValueError(f"unknown wrap mode {mode!r} (expected one of {', '.join(WRAP_MODES)})")
