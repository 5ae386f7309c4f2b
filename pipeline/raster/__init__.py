"""The NumPy reference rasterizer: transform, clip, rasterize, G-buffer, shade, composite."""

from .render import render

__all__ = ["render"]
