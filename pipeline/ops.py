"""The NumPy back-end of the course's formulas (`pipeline.models`).

Formulas are written against a small set of operations that exist one-for-one as Blender's Math
and Vector Math nodes, so the same formula can be evaluated here or emitted as a node tree.
Scalars are arrays of shape (...,), vectors (..., 3); Python numbers and length-3 arrays broadcast.
Each operation follows the node's semantics where they differ from plain NumPy: division by zero
gives 0, normalizing a zero vector gives the zero vector, and a power of a negative base is 0.
"""

import numpy as np


class NumpyOps:
    """Evaluate a formula on arrays."""

    # scalars (Math node)
    @staticmethod
    def add(a, b):
        return np.add(a, b)

    @staticmethod
    def sub(a, b):
        return np.subtract(a, b)

    @staticmethod
    def mul(a, b):
        return np.multiply(a, b)

    @staticmethod
    def div(a, b):
        b = np.asarray(b, dtype=float)
        safe = np.where(b == 0.0, 1.0, b)
        return np.where(b == 0.0, 0.0, np.divide(a, safe))

    @staticmethod
    def maximum(a, b):
        return np.maximum(a, b)

    @staticmethod
    def minimum(a, b):
        return np.minimum(a, b)

    @staticmethod
    def power(a, b):
        a = np.asarray(a, dtype=float)
        return np.where(a >= 0.0, np.power(np.maximum(a, 0.0), b), 0.0)

    @staticmethod
    def greater(a, b):
        return (np.asarray(a) > b).astype(float)

    @staticmethod
    def cos(a):
        return np.cos(a)

    # vectors (Vector Math node)
    @staticmethod
    def vadd(a, b):
        return np.add(a, b)

    @staticmethod
    def vsub(a, b):
        return np.subtract(a, b)

    @staticmethod
    def vmul(a, b):
        return np.multiply(a, b)

    @staticmethod
    def scale(v, s):
        return np.multiply(v, np.asarray(s, dtype=float)[..., None])

    @staticmethod
    def dot(a, b):
        return np.einsum("...i,...i->...", *np.broadcast_arrays(a, b))

    @staticmethod
    def length(v):
        return np.sqrt(NumpyOps.dot(v, v))

    @staticmethod
    def normalize(v):
        n = NumpyOps.length(v)
        return NumpyOps.scale(v, NumpyOps.div(1.0, n))


numpy_ops = NumpyOps()
