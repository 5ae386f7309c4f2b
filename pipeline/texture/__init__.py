"""Textures as OpenGL 4.6 defines their sampling (course §9): wrap modes, magnification and
minification filters, MIP pyramids built by box filtering, and the level-of-detail rule."""

from .sample import sample
from .texture import Sampler, Texture

__all__ = ["Sampler", "Texture", "sample"]
