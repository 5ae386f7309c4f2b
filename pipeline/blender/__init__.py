"""The only bpy-facing code: node groups, Blender data <-> scene model, Cycles / EEVEE drivers."""
