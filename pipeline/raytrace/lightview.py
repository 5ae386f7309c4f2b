"""Shadow rays towards a point light through the light's own view (course §10.2).

A shadow ray runs from a shaded point P straight to the light L: seen from L, all of it projects
to one image point. The only triangles that can block it are those whose projection from L covers
that point. The scene is rasterized from L into the six faces of a cube (90° perspective views),
conservatively (every pixel a triangle's projection touches, `rasterize.covering`); each shadow
ray then meets only the triangles listed at its pixel, tested exactly (Möller–Trumbore, as the
hierarchy tests them), so its hits are the hierarchy's, without walking it. Triangles so close to
the light that the views' near planes cut them are tested against every ray."""

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..ranges import ranges
from ..raster.camera import frustum, to_clip
from ..raster.clip import clip_triangles, needs_clipping
from ..raster.geometry import Soup
from ..raster.rasterize import covering
from ..scene import Camera
from .bvh import BVH, intersect_triangles

MARGIN = 0.75  # pixels: beyond a pixel's half diagonal (0.707), so every pixel a triangle touches
NEAR = 1e-6  # the views' near plane, in units of the scene's reach
PAIRS = 1 << 16  # ray-triangle tests made together
RAYS = 1 << 15  # shadow rays looked up together: their temporaries' memory reused by the next ones
WIDE = 0.01  # a triangle covering more than this share of a face's pixels is tested by every ray


@dataclass
class LightView:
    position: np.ndarray  # (3,) the light
    cameras: list  # the six faces' views: +x, −x, +y, −y, +z, −z
    size: int  # pixels along a face's side
    start: np.ndarray  # (6·size² + 1,) where each pixel's triangles start in `tri`
    tri: np.ndarray  # the triangles of every pixel, pixel after pixel, nearest to the light first
    key: np.ndarray  # pixel + (nearest distance of the triangle to the light) / reach, for `tri`
    reach: float  # beyond any distance in the scene
    every: np.ndarray  # triangles tested by every ray: wide in the view, or so close to the light that
    # the views' near planes cut them
    plane: np.ndarray  # (T, 4) each triangle's plane n·x = c, n = ±e1 × e2 turned to the light's side
    clear: np.ndarray  # (T,) n·x − c beyond which a point is clearly on the light's side (beyond
    # Möller–Trumbore's rounding), inf when the light itself is within that margin of the plane


def _face_cameras(position, near, far):
    """Cameras at the light looking along ±x, ±y, ±z with a 90° field of view."""
    cameras = []
    for axis in range(3):
        for sign in (1.0, -1.0):
            forward = np.zeros(3)
            forward[axis] = sign
            up = np.zeros(3)
            up[(axis + 1) % 3] = 1.0
            right = np.cross(forward, up)
            m = np.eye(4)
            m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = right, up, -forward, position
            cameras.append(Camera(matrix=m, fov=np.pi / 2, clip_start=near, clip_end=far))
    return cameras


def light_view(soup: Soup, position: ArrayLike) -> LightView:
    """The light view of the soup's triangles from `position`."""
    position = np.asarray(position, float)
    corners = soup.positions
    reach = max(np.abs(corners).max(), np.abs(position).max(), 1.0) if len(corners) else 1.0
    cameras = _face_cameras(position, NEAR * reach, 4.0 * reach + 1.0)
    size = int(np.clip(2 ** np.round(np.log2(4 * np.sqrt(max(len(corners), 1)))), 256, 1024))
    cells, tris = [], []
    for face, camera in enumerate(cameras):
        pixel, tri = _face_covering(soup, camera, size)
        cells.append(face * size * size + pixel)
        tris.append(tri)
    cell, tri = np.concatenate(cells), np.concatenate(tris)
    e1, e2 = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
    n = np.cross(e1, e2)
    plane = np.c_[n, np.einsum("ij,ij->i", n, corners[:, 0])]
    margin = 1e-12 * np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1) * (reach + 1.0)
    light = plane[:, :3] @ position - plane[:, 3]
    light_side = np.where(np.abs(light) > margin, np.sign(light), 0.0)
    # turned by ±1, n·x − c only changes sign (exactly); where the light is within the margin, every
    # segment to it may cross the plane
    plane *= np.where(light_side == 0, 1.0, light_side)[:, None]
    clear = np.where(light_side == 0, np.inf, margin)
    centre = corners.mean(1)
    radius = np.linalg.norm(corners - centre[:, None], axis=2).max(1)
    within = 4 * NEAR * reach  # a triangle nearer the light than this: its bounding sphere and its plane are
    near = (np.linalg.norm(centre - position, axis=1) - radius < within) & (
        np.abs(light) < within * np.linalg.norm(n, axis=1)
    )
    wide = np.bincount(tri, minlength=len(corners)) > WIDE * size * size
    keep = ~(near | wide)[tri]
    cell, tri = cell[keep], tri[keep]
    # no point of a triangle is nearer the light than its bounding sphere's nearest point
    nearest = np.maximum(np.linalg.norm(centre - position, axis=1) - radius, 0.0) / (4.0 * reach)
    key = cell + nearest[tri] * 0.5  # in [cell, cell + 0.5): a pixel's triangles stay together
    order = np.argsort(key)
    start = np.r_[0, np.cumsum(np.bincount(cell, minlength=6 * size * size))]
    return LightView(
        position,
        cameras,
        size,
        start,
        tri[order],
        key[order],
        4.0 * reach,
        np.flatnonzero(near | wide),
        plane,
        clear,
    )


def _face_covering(soup, camera, size):
    """`rasterize.covering` of one face: (pixel, triangle), the triangles wholly beyond a side of
    the face's 90° view or behind its near plane left out first (most of them: the other faces')."""
    vertices = to_clip(camera, size, size, soup.vertices)
    x, y, depth = vertices[:, 0], vertices[:, 1], vertices[:, 2]
    # which sides each vertex lies beyond, a bit each: a triangle is beyond one if its corners all are
    sides = (x > depth, x < -depth, y > depth, y < -depth, depth < camera.clip_start)
    beyond = sum(side.astype(np.int64) << bit for bit, side in enumerate(sides))
    corner = [np.take(beyond, column) for column in soup.vertex_index.T]
    tri = np.flatnonzero((corner[0] & corner[1] & corner[2]) == 0)
    clip = np.take(vertices, np.take(soup.vertex_index, tri, axis=0), axis=0)
    if needs_clipping(clip.reshape(-1, 4), camera, size, size):
        clip, _, pieces = clip_triangles(clip, camera, size, size)
        tri = tri[pieces]
    pixel, covered = covering(clip, size, size, MARGIN)
    return pixel, tri[covered]


def _pixels(view, P):
    """The face pixel (6·size² cells) each point's direction from the light falls in: the face of
    its largest component, the pixel of its projection there (as `to_clip` projects it, to its
    rounding, which MARGIN covers: the face cameras' right, up and forward axes are signed unit
    axes, so each coordinate is a component)."""
    d = P - view.position
    axis = np.argmax(np.abs(d), axis=1)
    along = np.take_along_axis(d, axis[:, None], 1)[:, 0]
    face = 2 * axis + (along < 0)
    frames = np.stack([np.stack([c.matrix[:3, 0], c.matrix[:3, 1], -c.matrix[:3, 2]]) for c in view.cameras])
    component = np.argmax(np.abs(frames), axis=2)  # (6, 3): which coordinate each axis reads
    sign = np.take_along_axis(frames, component[:, :, None], 2)[:, :, 0]
    right, up = (
        np.take(sign[:, k], face) * np.take_along_axis(d, np.take(component[:, k], face)[:, None], 1)[:, 0]
        for k in (0, 1)
    )
    scale = frustum(view.cameras[0], view.size, view.size)[0] * np.abs(along)
    n = view.size
    x = np.clip(np.floor((right / scale + 1) * (n / 2)), 0, n - 1).astype(np.int64)
    y = np.clip(np.floor((1 - up / scale) * (n / 2)), 0, n - 1).astype(np.int64)
    return face * n * n + y * n + x


def _crossing(view, side, tri):
    """Whether segments from points at `side` (n·x − c of their triangle `tri`'s plane, turned to
    the light) to the light may cross that plane: not when both ends lie clearly on its light side."""
    return side <= np.take(view.clear, tri)


def shadow_hits(
    view: LightView, bvh: BVH, origin: np.ndarray, direction: np.ndarray, t_max: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every hit in (0, t_max) of shadow rays from `origin` towards the light: (ray, distance,
    triangle), as `bvh.all_hits` finds them, from the triangles listed at each ray's pixel and
    those every ray tests, less those whose plane the ray cannot cross; RAYS rays at a time."""
    parts = [(np.zeros(0, np.int64), np.zeros(0), np.zeros(0, np.int64))]
    for s in range(0, len(origin), RAYS):
        ray, t, tri = _hits(view, bvh, origin[s : s + RAYS], direction[s : s + RAYS], t_max[s : s + RAYS])
        parts.append((ray + s, t, tri))
    return tuple(np.concatenate(c) for c in zip(*parts, strict=True))


def _hits(view, bvh, origin, direction, t_max):
    """`shadow_hits` of the rays given."""
    cell = _pixels(view, origin)
    # a pixel's triangles whose nearest point is farther than the ray's origin cannot block it
    first, end = view.start[cell], view.start[cell + 1]
    farthest = cell + (t_max / view.reach) * 0.5 + 1e-6  # with room for the keys' rounding
    count = end - first
    ray = np.repeat(np.arange(len(origin)), count)
    at = ranges(first, count)  # each pair's place in view.tri
    near = np.take(view.key, at) <= np.take(farthest, ray)
    ray, tri = ray[near], np.take(view.tri, at[near])
    keep = np.zeros(len(ray), bool)
    for s in range(0, len(ray), PAIRS):
        r, k = ray[s : s + PAIRS], tri[s : s + PAIRS]
        plane = np.take(view.plane, k, axis=0)
        side = np.einsum("ij,ij->i", plane[:, :3], np.take(origin, r, axis=0)) - plane[:, 3]
        keep[s : s + PAIRS] = _crossing(view, side, k)
    ray, tri = ray[keep], tri[keep]
    if len(view.every):  # every ray against the few triangles it may cross among these
        plane = view.plane[view.every]
        ray_w, slot = np.nonzero(_crossing(view, origin @ plane[:, :3].T - plane[:, 3], view.every))
        ray, tri = np.r_[ray, ray_w], np.r_[tri, view.every[slot]]
    out = [(np.zeros(0, np.int64), np.zeros(0), np.zeros(0, np.int64))]
    for s in range(0, len(ray), PAIRS):
        r, k = ray[s : s + PAIRS], tri[s : s + PAIRS]
        t, _, _ = intersect_triangles(bvh, k, np.take(origin, r, axis=0), np.take(direction, r, axis=0))
        hit = (t > 0) & (t < t_max[r])
        out.append((r[hit], t[hit], k[hit]))
    return tuple(np.concatenate(c) for c in zip(*out, strict=True))
