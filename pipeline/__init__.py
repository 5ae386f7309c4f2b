"""Everything that is not Blender UI. Pure modules here never import bpy; `pipeline.blender` does."""
