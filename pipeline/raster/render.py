"""Render a scene model with the NumPy rasterizer: an (H, W, 4) premultiplied, scene-linear image."""

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..scene import Camera, Scene
from .camera import distance_per_depth, pixel_rays, to_clip
from .clip import clip_triangles, needs_clipping
from .composite import composite, halo_sources
from .geometry import Soup, build_soup
from .rasterize import corner_coordinates, covering, rasterize, screen_planes
from .shade import alpha_mapped, alphas, fragment_coverage, shade

NO_FRAGMENT = np.iinfo(np.uint64).max


def _nearest_opaque(frags, opaque, n_pixels):
    """Index of the nearest opaque fragment of each pixel (-1 where none): a z-buffer whose key
    is (depth, triangle), so ties go to the earlier triangle in whatever order fragments come."""
    idx = np.flatnonzero(opaque)
    pixel = frags.pixel[idx]
    key = (frags.depth[idx].astype(np.float32).view(np.uint32).astype(np.uint64) << np.uint64(32)) | frags.tri[
        idx
    ].astype(np.uint64)
    zbuf = np.full(n_pixels, NO_FRAGMENT, np.uint64)
    np.minimum.at(zbuf, pixel, key)
    won = zbuf[pixel] == key  # a triangle covers a pixel once: one fragment per pixel has its key
    winner = np.full(n_pixels, -1, np.int64)
    winner[pixel[won]] = idx[won]
    return winner


def _samples(frags, clip, shared, bary, tri, soup, which, planes=None):
    """Original triangle and barycentrics of fragments `which`, perspective-correct (§8: λ_i/w_i
    renormalized) or, for objects that ask for it, affine in screen space (§7). With the clipped
    triangles' screen `planes`, also the barycentrics' derivatives along x and y (for textures)."""
    ctri = frags.tri[which]
    lam = np.take(frags.lam, which, axis=0)
    inv_w = 1.0 / corner_coordinates(clip, shared, ctri, (3,))[0]
    q = lam * inv_w
    total = q.sum(1, keepdims=True)
    affine = soup.affine[tri[ctri]][:, None] if soup.affine.any() else None  # None: no object is affine

    def chosen(screen, perspective):
        return perspective if affine is None else np.where(affine, screen, perspective)

    w = chosen(lam, q / total)
    # unclipped triangles (bary None) are their own clipped triangles: barycentrics as they are
    in_original = (lambda b: b) if bary is None else (lambda b: np.einsum("nj,njk->nk", b, bary[ctri]))
    if planes is None:
        return tri[ctri], in_original(w), None

    def derivative(axis):
        dlam = planes[ctri, :, axis]
        dq = dlam * inv_w
        dw = chosen(dlam, (dq - w * dq.sum(1, keepdims=True)) / total)
        return in_original(dw)

    return tri[ctri], in_original(w), (derivative(0), derivative(1))


@dataclass
class GBuffer:
    """What each pixel sees: the nearest opaque sample and the transparent layers in front of it."""

    soup: object
    hit: np.ndarray  # pixels with an opaque surface
    tri: np.ndarray  # (len(hit),) original triangle seen there
    bary: np.ndarray  # (len(hit), 3) its barycentrics
    dbary: tuple | None  # their derivatives along x and y, when a material has textures
    far: np.ndarray  # (P,) distance along the view ray to the opaque surface (inf: none)
    layers: tuple  # (pixel, distance, tri, bary, dbary, t) of transparent samples, front to back


def _clipped(soup, camera, width, height):
    """The soup's triangles in clip space, clipped: (clip (n, 3, 4), their corners' barycentrics
    in the original triangles (None when nothing was cut), the original triangle of each, and
    (clip-space vertices, vertex index) when every triangle is the mesh's own; then clip is None:
    the corners are read from the vertices (`_corners`), not gathered for every triangle)."""
    clip_vertices = to_clip(camera, width, height, soup.vertices)
    if needs_clipping(clip_vertices, camera, width, height):
        return *clip_triangles(np.take(clip_vertices, soup.vertex_index, axis=0), camera, width, height), None
    # every triangle inside the near, far and guard-band planes: nothing to cut
    return None, None, np.arange(len(soup.vertex_index)), (clip_vertices, soup.vertex_index)


def _corners(clip, shared):
    """The clipped triangles' corners (n, 3, 4) in clip space."""
    return clip if shared is None else np.take(shared[0], shared[1], axis=0)


def covering_triangles(
    soup: Soup, camera: Camera, width: int, height: int, margin: float
) -> tuple[np.ndarray, np.ndarray]:
    """(sample, triangle) of every triangle whose projection comes within `margin` pixels of a
    sample's centre: the triangles a view ray through that centre can meet (`rasterize.covering`)."""
    clip, _, tri, shared = _clipped(soup, camera, width, height)
    pixel, clipped = covering(clip, width, height, margin, shared)
    return pixel, tri[clipped]


def gbuffer(scene: Scene, width: int, height: int) -> GBuffer:
    """Rasterize the scene at width × height samples into a G-buffer."""
    n_pixels = width * height
    soup = build_soup(scene)
    clip, bary, tri, shared = _clipped(soup, scene.camera, width, height)
    frags = rasterize(clip, width, height, shared)
    planes = screen_planes(_corners(clip, shared), width, height) if any(m.textures for m in soup.materials) else None
    t = alphas(soup, tri[frags.tri])
    mapped = np.flatnonzero(alpha_mapped(soup, tri[frags.tri]))
    if len(mapped):  # §9.2 alpha maps: t per fragment, so coverage is known before depth sorting
        t[mapped] *= fragment_coverage(soup, *_samples(frags, clip, shared, bary, tri, soup, mapped, planes))
    winner = _nearest_opaque(frags, t >= 1.0, n_pixels)
    hit = np.flatnonzero(winner >= 0)
    far = np.full(n_pixels, np.inf)
    far[hit] = frags.depth[winner[hit]] * distance_per_depth(scene.camera, width, height, hit)
    layer = np.flatnonzero(t < 1.0)
    dist = frags.depth[layer] * distance_per_depth(scene.camera, width, height, frags.pixel[layer])
    front = dist < far[frags.pixel[layer]]
    layer, dist = layer[front], dist[front]
    order = np.lexsort((frags.tri[layer], dist, frags.pixel[layer]))
    layer, dist = layer[order], dist[order]
    opaque_tri, opaque_bary, opaque_d = _samples(frags, clip, shared, bary, tri, soup, winner[hit], planes)
    layer_tri, layer_bary, layer_d = _samples(frags, clip, shared, bary, tri, soup, layer, planes)
    layers = (frags.pixel[layer], dist, layer_tri, layer_bary, layer_d, t[layer])
    return GBuffer(soup, hit, opaque_tri, opaque_bary, opaque_d, far, layers)


def render_samples(scene: Scene, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """Render at exactly width × height samples: premultiplied rgb (P, 3) and alpha (P,)."""
    n_pixels = width * height
    r = scene.render
    rgb = np.empty((n_pixels, 3))
    rgb[:] = 0.0 if r.transparent else r.background
    alpha = np.zeros(n_pixels) if r.transparent else np.ones(n_pixels)
    g = gbuffer(scene, width, height)
    rgb[g.hit] = shade(scene, g.soup, g.tri, g.bary, g.dbary)
    alpha[g.hit] = 1.0
    pixel, dist, tri, bary, dbary, t = g.layers
    layers = (pixel, dist, shade(scene, g.soup, tri, bary, dbary), t)
    halos = halo_sources(scene)
    rays = pixel_rays(scene.camera, width, height, np.arange(n_pixels)) if halos else None
    return composite(rgb, alpha, g.far, layers, halos, rays)


# Samples rasterized at once: a larger image (a big or supersampled F12) renders in bands of rows,
# each exactly the rows of the whole, so memory stays bounded whatever the resolution. (The ray
# tracer renders whole images: its soft-shadow samples follow one sequence over the image.)
SAMPLE_BUDGET = 4_000_000


def _bands(scene, n):
    """The scene as bands of whole pixel rows (columns when the image is taller than wide), each
    with the camera shifted onto it: (band scene, slice of the image's rows or columns)."""
    r = scene.render
    wide = r.width >= r.height  # bands along the shorter side keep the larger side, which the view spans
    across, along = (r.width, r.height) if wide else (r.height, r.width)
    step = max(1, SAMPLE_BUDGET // (across * n * n))  # pixel rows (or columns) per band
    for start in range(0, along, step):
        stop = min(along, start + step)
        offset = (along / 2 - (start + stop) / 2) / across  # the band's centre, in units of the larger side
        sx, sy = scene.camera.shift
        shift = (sx, sy + offset) if wide else (sx - offset, sy)
        size = dict(width=r.width, height=stop - start) if wide else dict(width=stop - start, height=r.height)
        band = dataclasses.replace(
            scene, render=dataclasses.replace(r, **size), camera=dataclasses.replace(scene.camera, shift=shift)
        )
        yield band, slice(start, stop)


def _render_pixels(scene, samples):
    r = scene.render
    n = r.supersample
    rgb, alpha = samples(scene, r.width * n, r.height * n)
    image = np.empty((r.height * n * r.width * n, 4), np.float32 if n == 1 else float)
    image[:, :3], image[:, 3] = rgb, alpha
    if n == 1:  # one sample per pixel: its own mean
        return image.reshape(r.height, r.width, 4)
    return image.reshape(r.height, n, r.width, n, 4).mean(axis=(1, 3)).astype(np.float32)


def render(scene: Scene) -> np.ndarray:
    """The scene as an (H, W, 4) float32 image: scene-linear RGB premultiplied by alpha, by the
    rasterizer or, when the scene's render method says so, the ray tracer (course §10) or the
    rasterizer showing the radiosity solution (course §6). The scene is a valid one
    (`validate.validate_scene`)."""
    r = scene.render
    if r.method == "raytrace":
        from ..raytrace.trace import trace_samples

        return _render_pixels(scene, trace_samples)
    samples = render_samples
    if r.method == "radiosity":  # course §6's global model: the radiosity solution, drawn by the rasterizer
        from ..radiosity.display import radiosity_samples as samples
    if r.width * r.height * r.supersample**2 <= SAMPLE_BUDGET:
        return _render_pixels(scene, samples)
    image = np.empty((r.height, r.width, 4), np.float32)
    for band, where in _bands(scene, r.supersample):
        part = _render_pixels(band, samples)
        if r.width >= r.height:
            image[where] = part
        else:
            image[:, where] = part
    return image
