"""Blender UI of the extension: properties, operators, panels and the render engine.

Only UI lives here; everything it shows is computed in `pipeline`. The panels, operators and the
NumPy render engine are the Blender-extension milestone; this package is where they register.
"""

import bpy

CLASSES: tuple[type, ...] = ()


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)


def unregister():
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
