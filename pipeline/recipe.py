"""Scene recipes: TOML files that map one-to-one onto the scene model (see docs/recipes.md).

Every problem is reported as one line naming the file, the key and what is wrong.
"""

import inspect
import tomllib
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .errors import InputError, shown
from .figures.figure import fraction_rule, plot_rule, section_rule
from .meshes.files import MeshFileError, read_mesh
from .meshes.primitives import PRIMITIVES
from .models import MODEL_TERMS, Terms
from .scene import (
    TEXTURE_KINDS,
    Ambient,
    Camera,
    Halo,
    Light,
    Material,
    Object,
    Radiosity,
    RenderSettings,
    Scene,
    SceneError,
    TextureMap,
)
from .texture import Sampler
from .texture.images import load_texture
from .uv.project import AXIS_CHOICES, PROJECTIONS, project
from .uv.unwrap import UnwrapError, unwrap
from .validate import validate_scene


class RecipeError(InputError):
    """A recipe that cannot become a scene."""


def _is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _number(v):
    return _is_number(v), "a number", float(v) if _is_number(v) else None


def _integer(v):
    ok = isinstance(v, int) and not isinstance(v, bool)
    return ok, "an integer", v


def _string(v):
    return isinstance(v, str), "a string", v


def _boolean(v):
    return isinstance(v, bool), "true or false", v


def _numbers(n):
    def check(v):
        ok = isinstance(v, list) and len(v) == n and all(_is_number(x) for x in v)
        return ok, f"a list of {n} numbers", np.array(v, float) if ok else None

    return check


def _strings(v):
    ok = isinstance(v, list) and all(isinstance(x, str) for x in v)
    return ok, "a list of strings", v


def _named_files(v):
    ok = isinstance(v, dict) and all(isinstance(x, str) for x in v.values())
    return ok, "a table of names and file paths", v


VEC2, VEC3 = _numbers(2), _numbers(3)
PAIRS = ("numpy_cycles", "numpy_eevee", "cycles_eevee")  # [compare.<pair>] thresholds
TEXTURE = {
    "image": _string,
    "wrap": _string,
    "wrap_s": _string,
    "wrap_t": _string,
    "min_filter": _string,
    "mag_filter": _string,
    "lod_bias": _number,
    "modulate_ambient": _boolean,
    "show_levels": _boolean,
    "blend": _string,
    "strength": _number,
    "channel": _string,
    "uv_map": _string,
}
MATERIAL = {
    "name": _string,
    "model": _string,
    "terms": _strings,
    "specular_law": _string,
    "ambient": VEC3,
    "diffuse": VEC3,
    "specular": VEC3,
    "shininess": _number,
    "emission": VEC3,
    "alpha": _number,
    "reflection": VEC3,
    "transmission": VEC3,
    "ior": _number,
    "textures": {kind: TEXTURE for kind in TEXTURE_KINDS},
}
HALO = {"radius": _number, "strength": _number}
# Primitive resolutions: enough for any figure, and bounded so that a typo cannot ask for billions of faces.
MESH_LIMITS = {
    "segments": (3, 2048),
    "rings": (2, 2048),
    "subdivisions": (0, 8),
    "vertices": (3, 4096),
    "major_segments": (3, 2048),
    "minor_segments": (3, 2048),
}
MESH_OPTIONS = {
    "segments": _integer,
    "rings": _integer,
    "subdivisions": _integer,
    "vertices": _integer,
    "major_segments": _integer,
    "minor_segments": _integer,
    "size": _number,
    "radius": _number,
    "depth": _number,
    "major_radius": _number,
    "minor_radius": _number,
}
SCHEMA = {
    "render": {
        "width": _integer,
        "height": _integer,
        "background": VEC3,
        "supersample": _integer,
        "transparent": _boolean,
        "method": _string,
        "max_depth": _integer,
        "min_weight": _number,
        "shadows": _boolean,
        "seed": _integer,
    },
    "camera": {
        "type": _string,
        "position": VEC3,
        "look_at": VEC3,
        "up": VEC3,
        "rotation": VEC3,
        "fov": _number,
        "ortho_scale": _number,
        "shift": VEC2,
        "clip": VEC2,
    },
    "ambient": {"color": VEC3, "intensity": _number},
    "lights": [
        {
            "name": _string,
            "type": _string,
            "position": VEC3,
            "direction": VEC3,
            "color": VEC3,
            "intensity": _number,
            "attenuation": VEC3,
            "spot_angle": _number,
            "spot_exponent": _number,
            "halo": HALO,
            "radius": _number,
            "shadow_samples": _integer,
        }
    ],
    "objects": [
        {
            "name": _string,
            "mesh": _string,
            **MESH_OPTIONS,
            "location": VEC3,
            "rotation": VEC3,
            "scale": VEC3,
            "shading": _string,
            "interpolation": _string,
            "uv": _string,
            "uv_axis": _string,
            "uv_scale": VEC2,
            "uv_center": VEC3,
            "uv_radius": _number,
            "halo": HALO,
            "uv_maps": _named_files,
            "material": MATERIAL,
            "materials": [MATERIAL],
        }
    ],
    "radiosity": {
        "patch_size": _number,
        "element_size": _number,
        "threshold": _number,
        "max_iterations": _integer,
        "bounces": _integer,
        "form_factors": _string,
        "hemicube": _integer,
        "rays": _integer,
        "element_rays": _integer,
        "display": _string,
        "seed": _integer,
    },
    "compare": {
        "tolerance": _number,
        "share": _number,
        "mask": _number,
        "engines": _strings,
        **{pair: {"tolerance": _number, "share": _number, "mask": _number} for pair in PAIRS},
    },
    "figure": {"section": section_rule, "caption": _string, "plot": plot_rule, "row": fraction_rule},
}


def _check(data, schema, where, fail):
    """Type-check `data` against `schema`; returns the converted values."""
    if isinstance(schema, list):
        if not isinstance(data, list):
            fail(where, "expected an array of tables")
        return [_check(item, schema[0], f"{where}[{i}]", fail) for i, item in enumerate(data)]
    if not isinstance(data, dict):
        fail(where, "expected a table")
    out = {}
    for key, value in data.items():
        path = f"{where}.{key}" if where else key
        if key not in schema:
            fail(path, f"unknown key (expected one of {', '.join(schema)})")
        rule = schema[key]
        if isinstance(rule, (dict, list)):
            out[key] = _check(value, rule, path, fail)
        else:
            ok, expected, converted = rule(value)
            if not ok:
                fail(path, f"expected {expected}, got {shown(value)}")
            out[key] = converted
    return out


def _checked(data, fail):
    """`data` type-checked against SCHEMA, and the keys that depend on each other checked."""
    out = _check(data, SCHEMA, "", fail)
    figure = out.get("figure")
    if figure is not None and "section" not in figure:
        fail("figure.section", 'missing (the course section the figure illustrates, e.g. "6.1")')
    if figure is not None and "row" in figure and figure.get("plot") != "scanline":
        fail("figure.row", 'applies to plot = "scanline" only')
    return out


def euler_xyz(degrees: ArrayLike) -> np.ndarray:
    """Rotation matrix of Blender's XYZ Euler angles (X applied first), in degrees."""
    x, y, z = np.radians(degrees)
    rx = np.array([[1, 0, 0], [0, np.cos(x), -np.sin(x)], [0, np.sin(x), np.cos(x)]])
    ry = np.array([[np.cos(y), 0, np.sin(y)], [0, 1, 0], [-np.sin(y), 0, np.cos(y)]])
    rz = np.array([[np.cos(z), -np.sin(z), 0], [np.sin(z), np.cos(z), 0], [0, 0, 1]])
    return rz @ ry @ rx


def look_at(position: ArrayLike, target: ArrayLike, up: ArrayLike) -> np.ndarray | None:
    """Camera-to-world matrix of a camera at `position` whose −Z points at `target`, +Y towards `up`."""
    forward = np.asarray(target, float) - position
    right = np.cross(forward, up)
    if np.linalg.norm(forward) == 0 or np.linalg.norm(right) < 1e-12 * np.linalg.norm(forward):
        return None
    forward /= np.linalg.norm(forward)
    right /= np.linalg.norm(right)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = right, np.cross(right, forward), -forward, position
    return m


def _transform(location, rotation, scale):
    m = np.eye(4)
    m[:3, :3] = euler_xyz(rotation) * scale
    m[:3, 3] = location
    return m


class _Builder:
    def __init__(self, path):
        self.path = Path(path)
        self.textures = {}  # image name -> Texture: each image loaded (and its pyramid built) once

    def fail(self, key, problem):
        raise RecipeError(f"{self.path}: {key}: {problem}")

    def camera(self, c):
        position = c.get("position", np.array([0.0, -10.0, 0.0]))  # recipes' own: a camera looking along +Y
        if "rotation" in c:
            matrix = _transform(position, c["rotation"], np.ones(3))
        else:
            matrix = look_at(position, c.get("look_at", np.zeros(3)), c.get("up", np.array([0.0, 0, 1])))
            if matrix is None:
                self.fail("camera.look_at", "coincides with the position or lies along 'up'")
        given = _given(c, ("ortho_scale",), fov=np.radians, shift=tuple)
        if "type" in c:
            given["projection"] = c["type"]
        if "clip" in c:
            given["clip_start"], given["clip_end"] = c["clip"]
        return Camera(matrix=matrix, **given)

    def light(self, i, d):
        given = _given(
            d,
            ("type", "color", "intensity", "position", "direction", "spot_exponent", "radius", "shadow_samples"),
            attenuation=tuple,
            spot_angle=np.radians,
        )
        if "halo" in d:
            given["halo"] = Halo(**d["halo"])
        return Light(name=d.get("name", f"light{i}"), **given)

    def material(self, where, d):
        terms = None
        if "terms" in d:
            unknown = set(d["terms"]) - set(Terms.__dataclass_fields__)
            if unknown:
                self.fail(
                    f"{where}.terms",
                    f"unknown term {shown(sorted(unknown)[0])} (expected emission, ambient, diffuse, specular)",
                )
            terms = Terms(**{name: name in d["terms"] for name in Terms.__dataclass_fields__})
        if "model" in d and d["model"] not in MODEL_TERMS:
            self.fail(f"{where}.model", f"{shown(d['model'])} is not one of {', '.join(MODEL_TERMS)}")
        fields = {k: v for k, v in d.items() if k not in ("terms", "textures")}
        textures = {kind: self.texture_map(f"{where}.textures.{kind}", t) for kind, t in d.get("textures", {}).items()}
        return Material(**{"name": where, **fields, "terms": terms, "textures": textures})

    def texture_map(self, where, d):
        if "image" not in d:
            self.fail(f"{where}.image", "missing (a file or a builtin: pattern, docs/textures.md)")
        try:
            if d["image"] not in self.textures:
                self.textures[d["image"]] = load_texture(d["image"], base=self.path.parent)
        except (OSError, ValueError) as e:
            self.fail(f"{where}.image", str(e))
        both = {f"wrap_{axis}": d["wrap"] for axis in "st" if "wrap" in d}  # "wrap" sets both axes
        sampler = Sampler(**{**both, **_given(d, ("wrap_s", "wrap_t", "min_filter", "mag_filter", "lod_bias"))})
        return TextureMap(
            self.textures[d["image"]],
            sampler,
            **_given(d, ("modulate_ambient", "show_levels", "blend", "strength", "channel", "uv_map")),
        )

    def mesh(self, where, d):
        kind = d.get("mesh", "cube")
        options = {k: v for k, v in d.items() if k in MESH_OPTIONS}
        if kind in PRIMITIVES:
            allowed = inspect.signature(PRIMITIVES[kind]).parameters
            for key in options:
                if key not in allowed:
                    self.fail(f"{where}.{key}", f"not an option of mesh {kind!r} (it takes {', '.join(allowed)})")
                low, high = MESH_LIMITS.get(key, (None, None))
                if low is not None and not low <= options[key] <= high:
                    self.fail(f"{where}.{key}", f"must be in [{low}, {high}] (got {shown(options[key])})")
            return PRIMITIVES[kind](**options)
        if options:
            self.fail(f"{where}.{next(iter(options))}", f"options apply to primitives, not to file {shown(kind)}")
        path = self.path.parent / kind
        if Path(kind).suffix.lower() not in (".obj", ".ply"):
            self.fail(
                f"{where}.mesh", f"{shown(kind)} is neither a primitive ({', '.join(PRIMITIVES)}) nor an .obj/.ply file"
            )
        if not path.is_file():
            self.fail(f"{where}.mesh", f"file not found: {path}")
        try:
            return read_mesh(path)
        except MeshFileError as e:
            self.fail(f"{where}.mesh", str(e))

    def uv_map_file(self, where, file, mesh):
        """A named UV map: the texture coordinates of an OBJ or PLY file holding the object's mesh."""
        path = self.path.parent / file
        if Path(file).suffix.lower() not in (".obj", ".ply"):
            self.fail(where, f"{shown(file)} is not an .obj/.ply file (its texture coordinates are the UV map)")
        if not path.is_file():
            self.fail(where, f"file not found: {path}")
        try:
            other = read_mesh(path)
        except MeshFileError as e:
            self.fail(where, str(e))
        if other.uvs is None:
            self.fail(where, f"{path}: has no texture coordinates")
        if other.triangles.shape != mesh.triangles.shape or not np.allclose(
            other.positions[other.triangles],
            mesh.positions[mesh.triangles],
            rtol=1e-6,
            atol=1e-6 * max(1.0, float(np.abs(mesh.positions).max(initial=0.0))),
        ):
            self.fail(
                where,
                f"{path}: its triangles are not the object's mesh ({len(other.triangles)} triangles, "
                f"the mesh has {len(mesh.triangles)})",
            )
        return other.uvs

    def object(self, i, d, camera):
        """The scene object of entry i; `camera` for UVs projected along the view."""
        where = f"objects[{i}]"
        if "material" in d and "materials" in d:
            self.fail(f"{where}.materials", "give either 'material' or 'materials', not both")
        raw = d.get("materials", [d.get("material", {})])
        materials = [
            self.material(f"{where}.material" if "materials" not in d else f"{where}.materials[{k}]", m)
            for k, m in enumerate(raw)
        ]
        mesh = self.mesh(where, d)
        matrix = _transform(d.get("location", np.zeros(3)), d.get("rotation", np.zeros(3)), d.get("scale", np.ones(3)))
        self.uvs(where, d, mesh, matrix, camera)
        halo = {"halo": Halo(**d["halo"])} if "halo" in d else {}
        return Object(
            name=d.get("name", f"object{i}"),
            mesh=mesh,
            matrix=matrix,
            materials=materials,
            **_given(d, ("shading", "interpolation")),
            **halo,
        )

    def uvs(self, where, d, mesh, matrix, camera):
        """Give `mesh` the texture coordinates the entry asks for (its own, xatlas's or a projection)."""
        projection = d.get("uv", "mesh")
        if projection not in ("mesh", "xatlas") + PROJECTIONS:
            self.fail(f"{where}.uv", f"{shown(projection)} is not one of mesh, xatlas, {', '.join(PROJECTIONS)}")
        axis = d.get("uv_axis", "z")
        if axis not in AXIS_CHOICES:
            self.fail(f"{where}.uv_axis", f"{shown(axis)} is not one of {', '.join(AXIS_CHOICES)}")
        if projection == "xatlas":
            try:
                mesh.uvs = unwrap(mesh)[0]
            except UnwrapError as e:
                self.fail(f"{where}.uv", str(e))
        elif projection != "mesh":
            # along the view: the camera's rotation taken into the object's space
            view = np.linalg.inv(matrix[:3, :3]) @ camera.matrix[:3, :3] if axis == "view" else None
            mesh.uvs = project(
                projection,
                mesh.positions,
                mesh.triangles,
                axis,
                center=d.get("uv_center", np.zeros(3)),
                radius=d.get("uv_radius", 0.0),
                view=view,
            )
        for name, file in d.get("uv_maps", {}).items():
            mesh.uv_maps[name] = self.uv_map_file(f"{where}.uv_maps.{name}", file, mesh)
        if "uv_scale" in d:
            if mesh.uvs is None:
                self.fail(f"{where}.uv_scale", "the mesh has no texture coordinates to scale (set uv)")
            mesh.uvs = mesh.uvs * d["uv_scale"]

    def scene(self, data):
        render = RenderSettings(**data.get("render", {}))
        camera = self.camera(data.get("camera", {}))
        return Scene(
            render=render,
            camera=camera,
            ambient=Ambient(**data.get("ambient", {})),
            lights=[self.light(i, d) for i, d in enumerate(data.get("lights", []))],
            objects=[self.object(i, d, camera) for i, d in enumerate(data.get("objects", []))],
            radiosity=Radiosity(**data.get("radiosity", {})),
        )


def _given(d, keys, **converted):
    """The entries of `d` among `keys` and `converted` (each converted by its function, None: as is),
    for a scene-model dataclass whose own defaults stand for what the recipe leaves out."""
    given = {k: d[k] for k in keys if k in d}
    given.update({k: (f(d[k]) if f else d[k]) for k, f in converted.items() if k in d})
    return given


def _parse_toml(path):
    try:
        data = Path(path).read_bytes()
    except FileNotFoundError:
        raise RecipeError(f"{path}: file not found") from None
    except IsADirectoryError:
        raise RecipeError(f"{path}: is a folder, not a recipe") from None
    except OSError as e:
        raise RecipeError(f"{path}: cannot read: {e.strerror or e}") from None
    try:
        return tomllib.loads(data.decode("utf-8"))
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        raise RecipeError(f"{path}: line {line}: not UTF-8 text (byte 0x{data[e.start]:02x}); TOML is UTF-8") from None
    except tomllib.TOMLDecodeError as e:
        raise RecipeError(f"{path}: TOML syntax error: {e}") from None
    except RecursionError:
        raise RecipeError(f"{path}: TOML nested too deeply (arrays or inline tables within each other)") from None


def parse_value(path: Path | str, key: str, text: str) -> Any:
    """A value written as in TOML (`16`, `"flat"`, `[1, 0, 0]`), for `--set key=value`."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        raise RecipeError(f"{path}: {key}: cannot read {shown(text)} as a TOML value") from None
    except RecursionError:
        raise RecipeError(f"{path}: {key}: the value is nested too deeply") from None


def set_key(path: Path | str, data: dict, key: str, value: object) -> None:
    """Set the dotted `key` (`objects.0.material.shininess`) in the raw recipe `data`."""
    *parents, last = key.split(".")
    node = data
    for i, part in enumerate(parents + [last]):
        where = ".".join((parents + [last])[: i + 1])
        if isinstance(node, list):
            if not part.isdigit() or int(part) >= len(node):
                raise RecipeError(f"{path}: {where}: no such entry (the array has {len(node)})")
            part = int(part)
        elif not isinstance(node, dict):
            raise RecipeError(f"{path}: {where}: cannot set a key inside a value")
        if i == len(parents):
            node[part] = value
        else:
            node = node.setdefault(part, {}) if isinstance(node, dict) else node[part]


def read_recipe(path: Path | str, overrides: Iterable[tuple[str, object]] = ()) -> dict:
    """The recipe at `path` as TOML data, with `overrides` ((dotted key, value), ...) applied,
    type-checked against the schema (raw values are returned, for hashing and re-building)."""
    data = _parse_toml(path)
    for key, value in overrides:
        set_key(path, data, key, value)
    _checked(data, _Builder(path).fail)
    return data


def load_recipe(
    path: Path | str,
    size: tuple[int, int] | None = None,
    overrides: Iterable[tuple[str, object]] = (),
    data: dict | None = None,
) -> Scene:
    """Scene model of the recipe at `path` (or its already-read raw `data`), type-checked and
    validated once; `size` (w, h) overrides [render]."""
    builder = _Builder(path)
    if data is None:
        data = _parse_toml(path)
        for key, value in overrides:
            set_key(path, data, key, value)
    scene = builder.scene(_checked(data, builder.fail))
    if size is not None:
        scene.render.width, scene.render.height = size
    try:
        return validate_scene(scene)
    except SceneError as e:
        raise RecipeError(f"{path}: {e}") from None
