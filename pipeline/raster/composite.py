"""Per-pixel compositing: opaque surface or background, transparent layers back to front
(course §5.8), and the halos of lights and luminous objects (§5.9) integrated along each view ray.

A halo is a sphere of radius R around its light; a ray passing at distance b < R gains
strength·I_l·c/(2R) per the course, c being the length of the chord it travels inside the sphere
before it meets a surface. A luminous object's halo is the same sphere about the object's origin,
glowing with its emission e instead of I_l. Between transparent layers, the halo light of each ray
segment is composited like any light behind a layer, so a halo seen through a layer of alpha t
keeps 1 − t.
"""

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .. import models
from ..ops import numpy_ops
from ..scene import Halo, Light, Scene


@dataclass(frozen=True)
class HaloSource:
    """What a luminous object's halo glows with: its emission e as the colour, about its origin
    (a light is its own source: it has the same position, color, intensity and halo)."""

    position: np.ndarray
    color: np.ndarray
    halo: Halo
    intensity: float = 1.0


def halo_sources(scene: Scene) -> list[Light | HaloSource]:
    """The scene's halos: its lights' and its luminous objects' (the emission of their first material)."""
    objects = [
        HaloSource(obj.matrix[:3, 3], np.asarray(obj.materials[0].emission, float), obj.halo)
        for obj in scene.objects
        if obj.halo is not None
    ]
    return [light for light in scene.lights if light.halo is not None] + objects


def chord(
    origin: np.ndarray,
    direction: np.ndarray,
    centre: np.ndarray,
    radius: float,
    near: float | np.ndarray,
    far: float | np.ndarray,
) -> np.ndarray:
    """Length of the ray segment [near, far] (distances along unit `direction`) inside the sphere."""
    to_centre = centre - origin
    along = np.einsum("ij,ij->i", to_centre, direction)
    b2 = np.einsum("ij,ij->i", to_centre, to_centre) - along**2
    half = np.sqrt(np.maximum(radius**2 - b2, 0.0))
    enter = np.maximum(along - half, np.maximum(near, 0.0))
    leave = np.minimum(along + half, far)
    return np.where(b2 < radius**2, np.maximum(leave - enter, 0.0), 0.0)


def halo_light(
    sources: Sequence[Light | HaloSource],
    rays: Sequence[np.ndarray],
    pixels: np.ndarray,
    near: float | np.ndarray,
    far: float | np.ndarray,
) -> np.ndarray:
    """Halo radiance (n, 3) gathered by the rays of `pixels` between distances near and far."""
    origin, direction = rays[0][pixels], rays[1][pixels]
    total = np.zeros((len(pixels), 3))
    for source in sources:
        c = chord(origin, direction, source.position, source.halo.radius, near, far)
        total += c[:, None] * models.halo_density(numpy_ops, source)
    return total


def composite(
    rgb: np.ndarray,
    alpha: np.ndarray,
    far: np.ndarray,
    layers: tuple[np.ndarray, ...],
    halo_lights: Sequence[Light | HaloSource],
    rays: Sequence[np.ndarray] | None,
) -> tuple[np.ndarray, np.ndarray]:
    """Composite transparent `layers` (pixel, distance, rgb, t), sorted by pixel then distance,
    over the opaque/background image `rgb` (P, 3) whose surfaces lie at distances `far`, and its
    `alpha`: both are updated in place (no copy of the image) and returned."""
    pixel, dist, color, t = layers
    first = np.ones(len(pixel), bool)
    first[1:] = pixel[1:] != pixel[:-1]
    start = np.maximum.accumulate(np.where(first, np.arange(len(pixel)), 0))
    rank = np.arange(len(pixel)) - start
    prev = np.where(first, 0.0, np.roll(dist, 1))
    if halo_lights:
        last = np.zeros(len(rgb))
        last[pixel] = dist  # sorted by distance, so the farthest layer is written last
        everywhere = np.arange(len(rgb))
        rgb += halo_light(halo_lights, rays, everywhere, last, far)
    for r in range(rank.max() if len(rank) else -1, -1, -1):
        sel = rank == r
        p, tt = pixel[sel], t[sel]
        rgb[p] = models.transparency(numpy_ops, tt, color[sel], rgb[p])
        alpha[p] = tt + (1 - tt) * alpha[p]
        if halo_lights:
            rgb[p] += halo_light(halo_lights, rays, p, prev[sel], dist[sel])
    return rgb, alpha
