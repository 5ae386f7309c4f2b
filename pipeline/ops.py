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
    add, sub, mul = staticmethod(np.add), staticmethod(np.subtract), staticmethod(np.multiply)
    maximum, minimum, cos = staticmethod(np.maximum), staticmethod(np.minimum), staticmethod(np.cos)
    floor, fmod = staticmethod(np.floor), staticmethod(np.mod)  # fmod: floored, as FLOORED_MODULO
    atan2, sqrt, absolute = staticmethod(np.arctan2), staticmethod(np.sqrt), staticmethod(np.abs)

    @staticmethod
    def div(a, b):
        b = np.asarray(b, dtype=float)
        safe = np.where(b == 0.0, 1.0, b)
        return np.where(b == 0.0, 0.0, np.divide(a, safe))

    @staticmethod
    def power(a, b):
        a = np.asarray(a, dtype=float)
        return np.where(a >= 0.0, np.power(np.maximum(a, 0.0), b), 0.0)

    @staticmethod
    def greater(a, b):
        return (np.asarray(a) > b).astype(float)

    # vectors (Vector Math node): element-wise, the same arithmetic on (..., 3) arrays
    vadd, vsub, vmul = add, sub, mul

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


    # a unit of a formula (one light's term): evaluated in place here, a node group in the node back-end
    def subgroup(self, fn, static, inputs):
        return fn(self, *static, **inputs)


numpy_ops = NumpyOps()
