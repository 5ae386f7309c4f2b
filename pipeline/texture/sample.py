"""§9.5 texture lookups as OpenGL 4.6 §8.14 defines them.

λ = log2 ρ + bias, clamped to [min_lod, max_lod], with ρ the larger screen-space length of the
texture coordinates' derivatives in texels; λ ≤ 0 magnifies (mag_filter on level 0), λ > 0
minifies. NEAREST: texel ⌊u·w⌋; LINEAR: texels ⌊u·w − ½⌋ and the next, weighted by the fraction;
*_MIPMAP_NEAREST: level ⌈λ + ½⌉ − 1 (0 for λ ≤ ½); *_MIPMAP_LINEAR: levels ⌊λ⌋ and ⌊λ⌋ + 1
blended by frac(λ); levels clamp to the smallest. Wrap modes act on the integer texel indices.
"""

import numpy as np

from ..ops import numpy_ops
from .wrap import taps


def lod(texture, duv_dx, duv_dy):
    """λ_base = log2 ρ with ρ = max(‖∂(u,v)/∂x‖, ‖∂(u,v)/∂y‖) measured in texels of level 0."""
    size = np.array(texture.size, float)
    rho = np.maximum(np.linalg.norm(duv_dx * size, axis=-1), np.linalg.norm(duv_dy * size, axis=-1))
    with np.errstate(divide="ignore"):
        return np.log2(rho)


def sample_level(level, uv, linear, sampler):
    """NEAREST or LINEAR lookup of texture coordinates uv (n, 2) in one level (h, w, C)."""
    h, w = level.shape[:2]
    across = taps(numpy_ops, uv[:, 0], w, linear, sampler.wrap_s)
    up = taps(numpy_ops, uv[:, 1], h, linear, sampler.wrap_t)
    out = 0.0
    for j, b in up:
        for i, a in across:
            weight = np.asarray(a * b, np.float32)[..., None] if linear else 1.0
            out = out + weight * level[j.astype(np.int64), i.astype(np.int64)]
    return out


def level_of_detail(texture, sampler, duv_dx, duv_dy):
    """λ after the bias and the clamp."""
    return np.clip(lod(texture, duv_dx, duv_dy) + sampler.lod_bias, sampler.min_lod, sampler.max_lod)


def mip_levels(lam, n_levels, min_filter):
    """(d1, d2, f): the level(s) a minified lookup reads and the weight of d2 (§8.14.3)."""
    q = n_levels - 1
    if "_mipmap_" not in min_filter:
        zero = np.zeros(len(lam), np.int64)
        return zero, zero, np.zeros(len(lam))
    if min_filter.endswith("_nearest"):
        d = np.where(lam <= 0.5, 0, np.ceil(lam + 0.5) - 1)
        d = np.clip(d, 0, q).astype(np.int64)
        return d, d, np.zeros(len(lam))
    d1 = np.clip(np.floor(lam), 0, q).astype(np.int64)
    d2 = np.minimum(d1 + 1, q)
    return d1, d2, np.where(lam >= q, 0.0, lam - np.floor(lam))


def _per_level(levels, d, uv, linear, sampler, channels):
    out = np.empty((len(uv), channels), np.float32)
    for k in np.unique(d):
        at = d == k
        out[at] = sample_level(levels[k], uv[at], linear, sampler)
    return out


def sample(texture, sampler, uv, duv_dx, duv_dy):
    """Texture values (n, C) at coordinates uv (n, 2) whose screen-space derivatives are
    duv_dx, duv_dy (n, 2) each (per pixel along x and y)."""
    uv = np.asarray(uv, float)
    levels, channels = texture.levels, texture.pixels.shape[2]
    lam = level_of_detail(texture, sampler, duv_dx, duv_dy)
    out = np.empty((len(uv), channels), np.float32)
    mag = lam <= 0
    out[mag] = sample_level(levels[0], uv[mag], sampler.mag_filter == "linear", sampler)
    minified = ~mag
    if minified.any():
        d1, d2, f = mip_levels(lam[minified], len(levels), sampler.min_filter)
        linear = sampler.min_filter.startswith("linear")
        uv_min = uv[minified]
        first = _per_level(levels, d1, uv_min, linear, sampler, channels)
        if sampler.min_filter.endswith("_mipmap_linear"):
            second = _per_level(levels, d2, uv_min, linear, sampler, channels)
            first = (1 - f)[:, None] * first + f[:, None] * second
        out[minified] = first
    return out


# One colour per MIP level (level 0 white, then a rainbow), for the level view.
LEVEL_COLORS = np.array([[1.0, 1.0, 1.0], [1.0, 0.2, 0.2], [1.0, 0.6, 0.1], [0.95, 0.95, 0.1], [0.2, 0.9, 0.2],
                         [0.1, 0.8, 0.9], [0.2, 0.35, 1.0], [0.65, 0.3, 1.0], [1.0, 0.3, 0.8], [0.55, 0.55, 0.55],
                         [0.3, 0.3, 0.3], [0.1, 0.1, 0.1]], np.float32)


def level_view(texture, sampler, duv_dx, duv_dy):
    """The level each lookup reads, as colours (n, 3): LEVEL_COLORS[d], blended between the two
    levels of *_MIPMAP_LINEAR by frac(λ); level 0 where the texture is magnified."""
    lam = level_of_detail(texture, sampler, duv_dx, duv_dy)
    d1, d2, f = mip_levels(np.maximum(lam, 0.0), len(texture.levels), sampler.min_filter)
    mag = lam <= 0
    d1, d2, f = np.where(mag, 0, d1), np.where(mag, 0, d2), np.where(mag, 0.0, f)
    colors = LEVEL_COLORS[np.minimum(d1, len(LEVEL_COLORS) - 1)] * (1 - f)[:, None]
    return colors + LEVEL_COLORS[np.minimum(d2, len(LEVEL_COLORS) - 1)] * f[:, None]
