"""How texture maps are read where it is more than a colour lookup (course §9.2–§9.3), written
against an ops back-end so the NumPy engine and the Blender node groups read them alike."""

from math import pi


def coverage(o, rgb):
    """An alpha map's value: the mean of the texel's RGB (a grey map reads as itself)."""
    return o.dot(rgb, (1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0))


def equirect(o, d):
    """§9.3 environment mapping: the (u, v) of direction d (any length) on an equirectangular map,
    Blender's convention: u = atan2(d_y, −d_x)/2π + ½, v = atan2(d_z, √(d_x² + d_y²))/π + ½."""
    x, y, z = d
    u = o.add(o.mul(o.atan2(y, o.mul(x, -1.0)), 0.5 / pi), 0.5)
    v = o.add(o.mul(o.atan2(z, o.sqrt(o.add(o.mul(x, x), o.mul(y, y)))), 1.0 / pi), 0.5)
    return u, v
