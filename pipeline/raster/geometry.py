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
from ..scene import SHADING_MODES, Scene, TextureMap
from ..texture.displace import displaced


@dataclass
class Soup:
    positions: np.ndarray  # (T, 3, 3) world-space corners
    corner_normals: np.ndarray  # (T, 3, 3) unit, facing the viewer
    facet_normals: np.ndarray  # (T, 3) unit, facing the viewer
    facet_centroids: np.ndarray | None  # (T, 3), for flat-shaded objects (zeros elsewhere; None if none is)
    material: np.ndarray  # (T,) index into `materials`
    materials: list  # Material, one entry per (object, slot)
    shading: np.ndarray  # (T,) index into SHADING_MODES, per material
    affine: np.ndarray  # (T,) bool
    material_shading: np.ndarray  # (M,) shading mode of each material entry
    uvs: np.ndarray | None = None  # (T, 3, 2) texture coordinates, when any mesh has them
    uv_maps: dict | None = None  # named UV maps (T, 3, 2) texture maps read (zeros on meshes without them)
    tangents: np.ndarray | None = None  # (T, 3, 4) world tangents and signs, when a normal map needs them
    geometric: np.ndarray | None = None  # (T, 3) geometric normals, on the side the mesh's normals point to
    vertices: np.ndarray | None = None  # (V, 3) world-space vertices: positions = vertices[vertex_index]
    vertex_index: np.ndarray | None = None  # (T, 3)

    def corner_uvs(self, texture_map: TextureMap) -> np.ndarray | None:
        """The per-corner UVs (T, 3, 2) a texture map reads (its UV map, or the meshes' own)."""
        return self.uvs if texture_map.uv_map is None else self.uv_maps[texture_map.uv_map]


def _cached(mesh, name, compute):
    """Mesh-derived data computed once per mesh: the arrays of a Mesh are not changed once it has
    been rendered (Blender caches its mesh normals the same way)."""
    if name not in mesh.__dict__:
        mesh.__dict__[name] = compute(mesh)
    return mesh.__dict__[name]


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


def _object_soup(obj, camera, facing):
    """The object's world vertices, corners, corner and facet normals, centroids (flat objects)
    and geometric normals: vertices and normals are carried to the world once each, then gathered
    at the corners (np.take: a third of the time of indexing)."""
    mesh = _displacement(obj)
    m3, shift = obj.matrix[:3, :3], obj.matrix[:3, 3]
    normal_matrix = np.linalg.inv(m3)  # row vectors: n_world = n_object · M⁻¹
    facet_n, vertex_n = _cached(mesh, "_normals", _normals)
    vertices = mesh.positions @ m3.T + shift
    positions = np.take(vertices, mesh.triangles, axis=0)
    geometric = triangle_cross(vertices, mesh.triangles)
    geometric *= np.sign(np.linalg.det(m3))  # a mirroring transform reverses the winding
    if camera.projection == "perspective":
        towards_viewer = np.take(camera.position - vertices, mesh.triangles[:, 0], axis=0)  # per vertex, then gathered
    else:
        towards_viewer = camera.matrix[:3, 2]
    side = models.viewer_side(numpy_ops, geometric, towards_viewer) if facing else None
    if vertex_n is None:
        corner_world = _to_world(mesh.normals, normal_matrix, False)
    else:
        corner_world = np.take(_to_world(vertex_n, normal_matrix, True), mesh.triangles, axis=0)
    facet_world = np.take(_to_world(facet_n, normal_matrix, True), mesh.polygons, axis=0)
    if facing:
        corner_world *= side[:, None, None]
        facet_world *= side[:, None]
    centroids = None
    if obj.shading == "flat":
        centroids = np.take(_cached(mesh, "_centroids", facet_centroids) @ m3.T + shift, mesh.polygons, axis=0)
    return positions, corner_world, facet_world, centroids, geometric, vertices, mesh.triangles


def build_soup(scene: Scene, facing: bool = True) -> Soup:
    """All triangles of the scene in world space; normals turned to the camera's side when `facing`
    (the rasterizer), as the meshes hold them otherwise (the ray tracer turns them per ray)."""
    parts, materials, material_ids, shading, affine, material_shading = [], [], [], [], [], []
    for obj in scene.objects:
        if not len(obj.mesh.triangles):
            continue
        parts.append(_object_soup(obj, scene.camera, facing))
        material_ids.append(obj.mesh.material + len(materials))
        materials.extend(obj.materials)
        mode = SHADING_MODES.index(obj.shading)
        material_shading.extend([mode] * len(obj.materials))
        shading.append(np.full(len(obj.mesh.triangles), mode))
        affine.append(np.full(len(obj.mesh.triangles), obj.interpolation == "affine"))
    if not parts:
        z = np.zeros((0, 3, 3))
        return Soup(
            z,
            z,
            z[:, 0],
            None,
            np.zeros(0, int),
            [],
            np.zeros(0, int),
            np.zeros(0, bool),
            np.zeros(0, int),
            geometric=z[:, 0],
            vertices=z[:, 0],
            vertex_index=np.zeros((0, 3), int),
        )

    def cat(k):
        return (
            parts[0][k]
            if len(parts) == 1
            else np.concatenate([p[k] if p[k] is not None else np.zeros_like(p[2]) for p in parts])
        )

    offsets = np.cumsum([0] + [len(p[5]) for p in parts[:-1]])
    vertex_index = np.concatenate([p[6] + offset for p, offset in zip(parts, offsets, strict=True)])
    drawn = [obj for obj in scene.objects if len(obj.mesh.triangles)]
    uvs = _corner_uvs(drawn, lambda mesh: mesh.uvs)
    names = {m.uv_map for mat in materials for m in mat.textures.values()} - {None}
    uv_maps = {name: _corner_uvs(drawn, lambda mesh, name=name: mesh.uv_maps.get(name)) for name in names}
    tangents = None
    if any("normal" in m.textures for m in materials):
        tangents = np.concatenate([_world_tangents(o) for o in drawn])
    centroids = cat(3) if any(p[3] is not None for p in parts) else None
    return Soup(
        cat(0),
        cat(1),
        cat(2),
        centroids,
        np.concatenate(material_ids),
        materials,
        np.concatenate(shading),
        np.concatenate(affine),
        np.array(material_shading),
        uvs,
        uv_maps,
        tangents,
        cat(4),
        cat(5),
        vertex_index,
    )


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
