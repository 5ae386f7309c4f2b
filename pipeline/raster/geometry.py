"""The scene's meshes as one world-space triangle soup with everything shading needs per triangle.

Normals follow Blender: facet normals by Newell's method (the sum of the facet's triangle cross
products), vertex normals the normalized sum of incident facet normals (course §6.2) unless the
mesh carries its own, both computed in object space and carried to the world by the normal matrix.
A triangle seen from behind has its normals reversed, as Cycles does.
"""

from dataclasses import dataclass

import numpy as np

from .. import models
from ..meshes.normals import facet_centroids, facet_normals, triangle_cross, unit, vertex_normals
from ..meshes.tangents import corner_tangents
from ..ops import numpy_ops
from ..scene import SHADING_MODES, Camera, Scene, TextureMap
from ..texture.displace import displaced


@dataclass
class Soup:
    """The scene's triangles T. What is per corner or per facet (positions, normals) is kept per
    vertex, normal and facet with an index, and gathered, with the geometric normals and the sides
    facing the viewer computed, at the triangles shading reads: a 1M-triangle frame shades about
    450k of them, and fresh memory costs a page fault per 4 KiB on its first touch. Read at more
    samples than there are triangles, they are computed for every triangle once instead."""

    vertices: np.ndarray  # (V, 3) world-space vertices: the corners are vertices[vertex_index]
    vertex_index: np.ndarray  # (T, 3)
    normal_table: np.ndarray  # (N, 3) unit world normals, as the meshes hold them
    normal_index: np.ndarray  # (T, 3) each corner's normal in normal_table
    facet_table: np.ndarray  # (F, 3) unit world facet normals, as the meshes hold them
    facet_index: np.ndarray  # (T,) each triangle's facet in facet_table
    # (T,) the sign of the object's transform's determinant: −1 where it mirrors (reversing the winding)
    winding: np.ndarray
    viewer: Camera | None  # the camera normals are turned to (`side_of`), None: as the meshes hold them
    facet_centroids: np.ndarray | None  # (T, 3), for flat-shaded objects (zeros elsewhere; None if none is)
    material: np.ndarray  # (T,) index into `materials`
    materials: list  # Material, one entry per (object, slot)
    shading: np.ndarray  # (T,) index into SHADING_MODES, per material
    affine: np.ndarray  # (T,) bool
    material_shading: np.ndarray  # (M,) shading mode of each material entry
    uvs: np.ndarray | None = None  # (T, 3, 2) texture coordinates, when any mesh has them
    uv_maps: dict | None = None  # named UV maps (T, 3, 2) texture maps read (zeros on meshes without them)
    tangents: np.ndarray | None = None  # (T, 3, 4) world tangents and signs, when a normal map needs them

    def corners_of(self, tri: np.ndarray) -> np.ndarray:
        """(n, 3, 3) world-space corners of triangles `tri`."""
        return self._gathered(tri, "corners", self._corners)

    def geometric_of(self, tri: np.ndarray) -> np.ndarray:
        """(n, 3) geometric normals (p1 − p0) × (p2 − p0) of triangles `tri`, not unit, on the side
        the mesh's normals point to."""
        return self._gathered(tri, "geometric", lambda t: self._geometric(t, np.take(self.vertex_index, t, axis=0)))

    def side_of(self, tri: np.ndarray) -> np.ndarray | None:
        """(n,) ±1 turning the normals of triangles `tri` to the viewer's side (None: no viewer)."""
        return None if self.viewer is None else self._gathered(tri, "side", self._side)

    def normals_of(self, tri: np.ndarray) -> np.ndarray:
        """(n, 3, 3) unit corner normals of triangles `tri`, facing the viewer."""
        return self._gathered(tri, "normals", self._normals)

    def facet_normals_of(self, tri: np.ndarray) -> np.ndarray:
        """(n, 3) unit facet normals of triangles `tri`, facing the viewer."""
        return self._gathered(tri, "facet_normals", self._facet_normals)

    @property
    def positions(self) -> np.ndarray:
        """(T, 3, 3) world-space corners of every triangle."""
        return self._every("corners", self._corners)

    def _gathered(self, tri, name, compute):
        """compute(tri); for more samples than triangles (many pixels of few triangles), compute
        over every triangle once and gathered instead: the same values."""
        if len(tri) <= len(self.vertex_index):
            return compute(tri)
        return np.take(self._every(name, compute), tri, axis=0)

    def _every(self, name, compute):
        """compute over every triangle, kept."""
        return _cached(self, f"_every_{name}", lambda soup: compute(np.arange(len(soup.vertex_index))))

    def _corners(self, tri):
        return np.take(self.vertices, np.take(self.vertex_index, tri, axis=0), axis=0)

    def _geometric(self, tri, corner_vertices):
        return triangle_cross(self.vertices, corner_vertices) * np.take(self.winding, tri)[:, None]

    def _side(self, tri):
        camera = self.viewer
        corner_vertices = np.take(self.vertex_index, tri, axis=0)
        if camera.projection == "perspective":
            towards_viewer = camera.position - np.take(self.vertices, corner_vertices[:, 0], axis=0)
        else:
            towards_viewer = camera.matrix[:3, 2]
        return models.viewer_side(numpy_ops, self._geometric(tri, corner_vertices), towards_viewer)

    def _normals(self, tri):
        normals = np.take(self.normal_table, np.take(self.normal_index, tri, axis=0), axis=0)
        side = self.side_of(tri)
        return normals if side is None else normals * side[:, None, None]

    def _facet_normals(self, tri):
        normals = np.take(self.facet_table, np.take(self.facet_index, tri), axis=0)
        side = self.side_of(tri)
        return normals if side is None else normals * side[:, None]

    def corner_uvs(self, texture_map: TextureMap) -> np.ndarray | None:
        """The per-corner UVs (T, 3, 2) a texture map reads (its UV map, or the meshes' own)."""
        return self.uvs if texture_map.uv_map is None else self.uv_maps[texture_map.uv_map]


def _cached(owner, name, compute):
    """compute(owner), computed once and kept on it: a Mesh's or a Soup's arrays are not changed
    once rendered (Blender caches its mesh normals the same way)."""
    if name not in owner.__dict__:
        owner.__dict__[name] = compute(owner)
    return owner.__dict__[name]


def _normals(mesh):
    """(facet normals, vertex normals), the latter None when the mesh carries corner normals."""
    facet_n = facet_normals(mesh)
    return facet_n, vertex_normals(mesh, facet_n) if mesh.normals is None else None


def _corner_normals(mesh):
    """The mesh's own corner normals, or its vertex normals at each corner (T, 3, 3)."""
    vertex_n = _cached(mesh, "_normals", _normals)[1]
    return mesh.normals if vertex_n is None else np.take(vertex_n, mesh.triangles, axis=0)


def _to_world(normals, normal_matrix, already_unit):
    """Normals carried to the world and renormalized; unit normals under a rotation with uniform
    scale only need rescaling (a full renormalization of 1M normals costs 0.04 s)."""
    gram = normal_matrix @ normal_matrix.T
    if already_unit and np.allclose(gram, gram[0, 0] * np.eye(3), rtol=0.0, atol=1e-12 * gram[0, 0]):
        return normals @ (normal_matrix / np.sqrt(gram[0, 0]))
    return unit(normals @ normal_matrix)


def _displacement(obj):
    """The object's mesh as its (first) displacement map moves it, computed once per map."""
    maps = [m.textures["displacement"] for m in obj.materials if "displacement" in m.textures]
    if not maps:
        return obj.mesh
    key = f"_displaced_{id(maps[0])}_{maps[0].strength}"
    return _cached(obj.mesh, key, lambda mesh: displaced(mesh, maps[0]))


def _object_soup(obj):
    """The object's world vertices and vertex index, its normals and facet normals (tables and each
    corner's or triangle's index into them), its winding and centroids (flat objects): vertices and
    normals are carried to the world once each, and gathered where needed."""
    mesh = _displacement(obj)
    m3, shift = obj.matrix[:3, :3], obj.matrix[:3, 3]
    normal_matrix = np.linalg.inv(m3)  # row vectors: n_world = n_object · M⁻¹
    facet_n, vertex_n = _cached(mesh, "_normals", _normals)
    if vertex_n is None:  # the mesh's own corner normals
        normal_table = _to_world(mesh.normals, normal_matrix, False).reshape(-1, 3)
        normal_index = np.arange(len(normal_table)).reshape(-1, 3)
    else:
        normal_table, normal_index = _to_world(vertex_n, normal_matrix, True), mesh.triangles
    centroids = None
    if obj.shading == "flat":
        centroids = np.take(_cached(mesh, "_centroids", facet_centroids) @ m3.T + shift, mesh.polygons, axis=0)
    return dict(
        vertices=mesh.positions @ m3.T + shift,
        vertex_index=mesh.triangles,
        normal_table=normal_table,
        normal_index=normal_index,
        facet_table=_to_world(facet_n, normal_matrix, True),
        facet_index=mesh.polygons,
        winding=np.full(len(mesh.triangles), np.sign(np.linalg.det(m3))),
        facet_centroids=centroids,
    )


def build_soup(scene: Scene, facing: bool = True) -> Soup:
    """All triangles of the scene in world space; normals turned to the camera's side when `facing`
    (the rasterizer), as the meshes hold them otherwise (the ray tracer turns them per ray)."""
    parts, materials, material_ids, shading, affine, material_shading = [], [], [], [], [], []
    drawn = [obj for obj in scene.objects if len(obj.mesh.triangles)]
    for obj in drawn:
        parts.append(_object_soup(obj))
        material_ids.append(obj.mesh.material + len(materials))
        materials.extend(obj.materials)
        mode = SHADING_MODES.index(obj.shading)
        material_shading.extend([mode] * len(obj.materials))
        shading.append(np.full(len(obj.mesh.triangles), mode))
        affine.append(np.full(len(obj.mesh.triangles), obj.interpolation == "affine"))
    if not parts:
        z, no_index = np.zeros((0, 3)), np.zeros((0, 3), np.int64)
        return Soup(
            z,
            no_index,
            z,
            no_index,
            z,
            no_index[:, 0],
            z[:, 0],
            None,
            None,
            no_index[:, 0],
            [],
            no_index[:, 0],
            np.zeros(0, bool),
            no_index[:, 0],
        )
    names = {m.uv_map for mat in materials for m in mat.textures.values()} - {None}
    tangents = None
    if any("normal" in m.textures for m in materials):
        tangents = np.concatenate([_world_tangents(o) for o in drawn])
    return Soup(
        **_concatenated(parts),
        viewer=scene.camera if facing else None,
        material=np.concatenate(material_ids),
        materials=materials,
        shading=np.concatenate(shading),
        affine=np.concatenate(affine),
        material_shading=np.array(material_shading),
        uvs=_corner_uvs(drawn, lambda mesh: mesh.uvs),
        uv_maps={name: _corner_uvs(drawn, lambda mesh, name=name: mesh.uv_maps.get(name)) for name in names},
        tangents=tangents,
    )


def _concatenated(parts):
    """The objects' `_object_soup` parts as one: indices shifted past the earlier objects' vertices
    and normals, centroids zero on objects without them (None when no object has them)."""
    if len(parts) == 1:
        return parts[0]

    def joined(key, shift=None):
        arrays = [p[key] for p in parts]
        if shift is not None:
            offsets = np.cumsum([0] + [len(p[shift]) for p in parts[:-1]])
            arrays = [a + offset for a, offset in zip(arrays, offsets, strict=True)]
        return np.concatenate(arrays)

    whole = {key: joined(key) for key in ("vertices", "normal_table", "facet_table", "winding")}
    whole["vertex_index"] = joined("vertex_index", "vertices")
    whole["normal_index"] = joined("normal_index", "normal_table")
    whole["facet_index"] = joined("facet_index", "facet_table")
    has_centroids = any(p["facet_centroids"] is not None for p in parts)
    whole["facet_centroids"] = (
        np.concatenate(
            [
                p["facet_centroids"] if p["facet_centroids"] is not None else np.zeros((len(p["winding"]), 3))
                for p in parts
            ]
        )
        if has_centroids
        else None
    )
    return whole


def _corner_uvs(objects, pick):
    """One UV set of every object's mesh, concatenated (zeros where a mesh lacks it), or None."""
    sets = [pick(_displacement(o)) for o in objects]
    if all(uvs is None for uvs in sets):
        return None
    return np.concatenate(
        [
            uvs if uvs is not None else np.zeros((len(o.mesh.triangles), 3, 2))
            for o, uvs in zip(objects, sets, strict=True)
        ]
    )


def _world_tangents(obj):
    """(T, 3, 4) tangents of the normal map's UV map carried to the world like directions (and the
    sign flipped by a mirroring transform); zeros for meshes without that map."""
    mesh = _displacement(obj)
    normal_map = next((m.textures["normal"] for m in obj.materials if "normal" in m.textures), None)
    uvs = mesh.corner_uvs(normal_map) if normal_map is not None else None
    if uvs is None:
        return np.zeros((len(mesh.triangles), 3, 4))
    t = mesh.tangents
    if t is None:
        t = _cached(
            mesh,
            f"_tangents_{normal_map.uv_map}",
            lambda m: corner_tangents(m.positions, m.triangles, uvs, _corner_normals(m)),
        )
    m3 = obj.matrix[:3, :3]
    return np.concatenate([unit(t[..., :3] @ m3.T), t[..., 3:] * np.sign(np.linalg.det(m3))], -1)
