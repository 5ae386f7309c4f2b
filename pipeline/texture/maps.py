"""Values of texture maps that are not colours (course §9.2), written against an ops back-end so
the NumPy engine and the Blender node groups read them alike."""


def coverage(o, rgb):
    """An alpha map's value: the mean of the texel's RGB (a grey map reads as itself)."""
    return o.dot(rgb, (1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0))
