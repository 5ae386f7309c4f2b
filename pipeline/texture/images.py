"""Where a texture's texels come from: image files (through OpenImageIO) or Ombrage's built-in
test patterns. Texels are stored bottom row first (UV (0, 0) at the image's bottom-left)."""

from pathlib import Path

import numpy as np

from .texture import Texture

BUILTIN = "builtin:"


def checker(size=256, squares=8):
    """A light / dark checkerboard of squares × squares cells, (0, 0) cell dark."""
    cell = (np.arange(size) * squares // size)
    dark = (cell[:, None] + cell[None, :]) % 2 == 0
    rgb = np.where(dark[..., None], 0.05, 0.9).astype(np.float32)
    return np.repeat(rgb, 3, axis=2)


def uvgrid(size=512, cells=8):
    """u in red, v in green, a black line around every cell: shows orientation and stretch."""
    t = (np.arange(size) + 0.5) / size
    u, v = np.meshgrid(t, t)
    line = ((u * cells) % 1 < 0.04) | ((v * cells) % 1 < 0.04)
    rgb = np.stack([u, v, np.full_like(u, 0.35)], -1)
    return np.where(line[..., None], 0.0, rgb).astype(np.float32)


PATTERNS = {"checker": checker, "uvgrid": uvgrid}


def load_texture(name, base=Path(".")):
    """The texture `builtin:<pattern>` or the image file `name` (relative to `base`).
    Raises OSError naming the file when it cannot be read."""
    if name.startswith(BUILTIN):
        pattern = name[len(BUILTIN):]
        if pattern not in PATTERNS:
            raise ValueError(f"unknown built-in texture {name!r} (expected {', '.join(BUILTIN + p for p in PATTERNS)})")
        return Texture(PATTERNS[pattern](), name=name)
    from ..imageio import read_image

    path = Path(base) / name
    if not path.is_file():
        raise OSError(f"{path}: image file not found")
    return Texture(read_image(path)[::-1], name=str(path))
