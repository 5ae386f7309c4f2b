"""Texture coordinates: the course's projections (§9.4)."""
