"""Meshes for the scene model: primitive builders and OBJ / PLY readers."""
