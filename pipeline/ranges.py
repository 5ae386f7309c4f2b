"""Runs of consecutive integers, concatenated: the vectorized form of a loop over variable-length runs."""

import numpy as np


def ranges(start: np.ndarray, count: np.ndarray) -> np.ndarray:
    """The positions start[i] .. start[i] + count[i] − 1 of every range, concatenated."""
    return np.arange(count.sum()) + np.repeat(start - (np.cumsum(count) - count), count)  # one repeat, not two
