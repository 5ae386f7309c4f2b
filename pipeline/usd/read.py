"""A USD stage as a scene model, with no bpy: exactly, from the `ombrage:` attributes of a stage
Ombrage exported; approximately, from UsdPreviewSurface and UsdLux, for a stage another tool
wrote (each approximation named in a warning)."""

import os
import re
import tempfile
import warnings
import zipfile
from contextlib import contextmanager
from functools import partial
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from ..bounded import memory_bounded, unbounded
from ..errors import InputError, shown
from ..models import Terms
from ..quiet import c_output_silenced
from ..scene import Ambient, Camera, Halo, Light, Material, Mesh, Object, RenderSettings, Scene, SceneError, TextureMap
from ..texture import Sampler
from ..texture.images import load_texture
from ..validate import validate_scene
from .schema import NS, WRAP_FROM_USD, from_gf, shininess

LIGHT_KINDS = {"SphereLight": "point", "DistantLight": "sun"}
# usd-core allocates what a corrupt stage claims: the read may take this much memory (and its worker
# threads' stacks) and 64 bytes per byte of the file (its arrays, decompressed, and the scene model
# built from them), no more
# usd-core's text parser recurses per bracket and overflows its stack at some 50 000 nested tuples
MAX_NESTING = 10000
OPENING, CLOSING = np.frombuffer(b"([{", np.uint8), np.frombuffer(b")]}", np.uint8)
MEMORY_BASE, MEMORY_PER_BYTE = (1 << 30) + (16 << 20) * (os.cpu_count() or 1), 64


class StageError(InputError):
    """A stage that cannot be read: the message names the file, the prim and the problem."""


class _PrimError(ValueError):
    """A problem in the prim being read (scene_from_stage names the file and the prim)."""


def _get(prim, name):
    """The value of an authored Ombrage attribute, or None."""
    attr = prim.GetAttribute(NS + name)
    return attr.Get() if attr and attr.HasAuthoredValue() else None


def _authored(prim, convert=None, **attributes):
    """The Ombrage attributes `prim` has authored, by scene-model field ({field: attribute name}),
    each through `convert`; the dataclass's own defaults stand for the rest."""
    convert = convert or (lambda value: value)
    return {field: convert(value) for field, name in attributes.items() if (value := _get(prim, name)) is not None}


def _vec(value):
    return np.array(value, float)


def _world(prim):
    from pxr import Usd, UsdGeom

    return from_gf(UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(Usd.TimeCode.Default()))


def _render(root, notes):
    if not root or _get(root, "render:width") is None:
        notes.append(
            "image size 640 × 480 at one sample per pixel, black background and no ambient light "
            "(no ombrage:render / ombrage:ambient attributes)"
        )
        return RenderSettings(width=640, height=480, background=np.zeros(3)), Ambient()
    return (
        RenderSettings(
            width=_get(root, "render:width"),
            height=_get(root, "render:height"),
            background=_vec(_get(root, "render:background")),
            supersample=_get(root, "render:supersample"),
            transparent=_get(root, "render:transparent"),
            **_authored(
                root,
                method="render:method",
                max_depth="render:maxDepth",
                min_weight="render:minWeight",
                shadows="render:shadows",
                seed="render:seed",
            ),
        ),
        Ambient(color=_vec(_get(root, "ambient:color")), intensity=float(_get(root, "ambient:intensity"))),
    )


def _camera(stage, render, notes):
    from pxr import UsdGeom

    cameras = [p for p in stage.Traverse() if p.IsA(UsdGeom.Camera)]
    if not cameras:
        notes.append("the default camera (the stage has none)")
        return Camera()
    prim = next((p for p in cameras if _get(p, "camera")), cameras[0])
    m = _world(prim)
    m[:3, :3] /= np.linalg.norm(m[:3, :3], axis=0)
    if _get(prim, "fov") is not None:
        return Camera(
            matrix=m,
            projection=_get(prim, "projection"),
            fov=_get(prim, "fov"),
            ortho_scale=_get(prim, "orthoScale"),
            shift=tuple(_get(prim, "shift")),
            clip_start=_get(prim, "clip")[0],
            clip_end=_get(prim, "clip")[1],
        )
    cam = UsdGeom.Camera(prim).GetCamera()
    aperture = (
        max(cam.horizontalAperture, cam.verticalAperture)
        if render.width >= render.height
        else min(cam.horizontalAperture, cam.verticalAperture)
    )
    near, far = cam.clippingRange.min, cam.clippingRange.max
    if cam.projection == cam.Orthographic:
        return Camera(matrix=m, projection="orthographic", ortho_scale=aperture / 10, clip_start=near, clip_end=far)
    return Camera(matrix=m, fov=2 * np.arctan(0.5 * aperture / cam.focalLength), clip_start=near, clip_end=far)


def _light(prim, notes):
    m = _world(prim)
    direction = -m[:3, 2] / np.linalg.norm(m[:3, 2])
    kind = _get(prim, "type")
    if kind is not None:
        return Light(
            name=prim.GetName(),
            type=kind,
            color=_vec(_get(prim, "color")),
            intensity=_get(prim, "intensity"),
            position=m[:3, 3].copy(),
            direction=direction,
            attenuation=tuple(_get(prim, "attenuation")),
            spot_angle=_get(prim, "spotAngle"),
            spot_exponent=_get(prim, "spotExponent"),
            halo=_halo(prim),
            **_authored(prim, radius="radius", shadow_samples="shadowSamples"),
        )
    kind = LIGHT_KINDS.get(prim.GetTypeName())
    if kind is None:
        notes.append(
            f"light {prim.GetPath()}: a {prim.GetTypeName()} is left out (the course has point, spot and sun lights)"
        )
        return None
    from pxr import UsdLux

    light = UsdLux.LightAPI(prim)
    intensity = (light.GetIntensityAttr().Get() or 1.0) * 2 ** (light.GetExposureAttr().Get() or 0.0)
    color = light.GetColorAttr().Get()
    angle = prim.GetAttribute("inputs:shaping:cone:angle").Get() if kind == "point" else None
    notes.append(f"light {prim.GetPath()}: I_l = color × intensity × 2^exposure ({intensity:g}), no attenuation")
    return Light(
        name=prim.GetName(),
        type="spot" if angle else kind,
        color=_vec(color if color else (1, 1, 1)),
        intensity=float(intensity),
        position=m[:3, 3].copy(),
        direction=direction,
        spot_angle=np.radians(angle) if angle else Light.spot_angle,
    )


def _input(shader, name, default):
    """A UsdPreviewSurface input's authored value, or `default` (connections are not followed)."""
    value = shader.GetInput(name)
    if not value:
        return default
    v = value.Get()
    return default if v is None else v


def _wrap(shader, name):
    value = _input(shader, name, "repeat")
    if value not in WRAP_FROM_USD:
        raise _PrimError(f"{name} {shown(value)} is not one of {', '.join(WRAP_FROM_USD)}")
    return WRAP_FROM_USD[value]


def _texture_map(shader, base):
    prim = shader.GetPrim()
    file = _input(shader, "file", None)
    if not getattr(file, "path", None):
        raise _PrimError("a UsdUVTexture without a file")
    sampler = Sampler(
        wrap_s=_wrap(shader, "wrapS"),
        wrap_t=_wrap(shader, "wrapT"),
        **_authored(
            prim, min_filter="minFilter", mag_filter="magFilter", lod_bias="lodBias", min_lod="minLod", max_lod="maxLod"
        ),
    )
    with unbounded():  # OpenImageIO's decoders start threads; the image's own header bounds it
        texture = load_texture(file.path, base=base)
    return TextureMap(
        texture,
        sampler,
        uv_map=_uv_map_read(shader),
        **_authored(
            prim,
            modulate_ambient="modulateAmbient",
            show_levels="showLevels",
            blend="blend",
            strength="strength",
            channel="channel",
        ),
    )


def _uv_map_read(shader):
    """The UV map a UsdUVTexture reads: its `st` reader's primvar, None for `st` (the render map)."""
    st = shader.GetInput("st")
    source = st.GetConnectedSource() if st else None
    if not source:
        return None
    from pxr import UsdShade

    varname = _input(UsdShade.Shader(source[0].GetPrim()), "varname", "st")
    return None if varname == "st" else str(varname)


def _shaders(material_prim):
    from pxr import UsdShade

    return [UsdShade.Shader(p) for p in material_prim.GetChildren() if p.IsA(UsdShade.Shader)]


def _material(prim, base, notes):
    """The scene model's material of a Material prim (None: unbound)."""
    if prim is None:
        grey = Material().diffuse  # Lambert in the default p_d, for p_a as well
        return Material(name="default", model="ambient_diffuse", ambient=grey, diffuse=grey)
    shaders = _shaders(prim)
    textures = {
        _get(s.GetPrim(), "kind"): _texture_map(s, base)
        for s in shaders
        if s.GetIdAttr().Get() == "UsdUVTexture" and _get(s.GetPrim(), "kind")
    }
    if _get(prim, "model") is not None:
        terms = _get(prim, "terms")
        return Material(
            name=prim.GetName(),
            model=_get(prim, "model"),
            terms=None if terms is None else Terms(**{t: t in terms for t in Terms.__dataclass_fields__}),
            specular_law=_get(prim, "specularLaw"),
            ambient=_vec(_get(prim, "ambient")),
            diffuse=_vec(_get(prim, "diffuse")),
            specular=_vec(_get(prim, "specular")),
            shininess=float(_get(prim, "shininess")),
            emission=_vec(_get(prim, "emission")),
            alpha=float(_get(prim, "alpha")),
            textures=textures,
            **_authored(prim, _vec, reflection="reflection", transmission="transmission"),
            **_authored(prim, float, ior="ior"),
        )
    surface = next((s for s in shaders if s.GetIdAttr().Get() == "UsdPreviewSurface"), None)
    if surface is None:
        notes.append(f"material {prim.GetPath()}: no UsdPreviewSurface, grey Lambert")
        return _material(None, base, notes)
    diffuse = _vec(_input(surface, "diffuseColor", (0.18, 0.18, 0.18)))
    specular = (
        _vec(_input(surface, "specularColor", (0, 0, 0)))
        if _input(surface, "useSpecularWorkflow", 0)
        else np.full(3, 0.04)
    )
    rough = float(_input(surface, "roughness", 0.5))
    notes.append(
        f"material {prim.GetPath()}: Blinn-Phong with p_a = p_d = diffuseColor, p_s = specularColor "
        f"(0.04 in the metallic workflow), n = 2/roughness⁴ − 2 = {shininess(rough):.3g}"
    )
    return Material(
        name=prim.GetName(),
        model="blinn_phong",
        ambient=diffuse,
        diffuse=diffuse,
        specular=specular,
        shininess=shininess(rough),
        emission=_vec(_input(surface, "emissiveColor", (0, 0, 0))),
        alpha=float(_input(surface, "opacity", 1.0)),
    )


def _corner_values(primvar, counts, indices):
    """A primvar's values per face-vertex (corner), whatever its interpolation; None if absent."""
    if not primvar or not primvar.HasValue():
        return None
    values = np.array(primvar.ComputeFlattened(), float)
    interpolation = primvar.GetInterpolation()
    if interpolation == "faceVarying":
        return values
    if interpolation in ("vertex", "varying"):
        return values[indices]
    if interpolation == "uniform":
        return np.repeat(values, counts, axis=0)
    return np.broadcast_to(values.reshape(1, -1), (len(indices), values.shape[-1] if values.ndim > 1 else 1))


def fan(counts: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """(triangle corners (T, 3) as face-vertex indices, polygon of each triangle): a fan from each
    polygon's first corner, as Blender splits quads into loop triangles."""
    counts = np.asarray(counts, np.int64)
    starts = np.cumsum(counts) - counts
    n = np.maximum(counts - 2, 0)
    polygon = np.repeat(np.arange(len(counts)), n)
    j = np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
    first = starts[polygon]
    return np.stack([first, first + j + 1, first + j + 2], 1), polygon


def _topology(mesh):
    """(points, face-vertex counts, face-vertex indices) of a Mesh, checked against each other."""
    points = np.array(mesh.GetPointsAttr().Get() or [], float).reshape(-1, 3)
    counts = np.array(mesh.GetFaceVertexCountsAttr().Get() or [], np.int64)
    indices = np.array(mesh.GetFaceVertexIndicesAttr().Get() or [], np.int64)
    if not np.isfinite(points).all():
        raise _PrimError(f"points[{np.flatnonzero(~np.isfinite(points).all(axis=1))[0]}] is not finite")
    if len(counts) and counts.min() < 3:
        raise _PrimError(f"faceVertexCounts[{np.argmin(counts)}] is {counts.min()} (a face needs 3 vertices)")
    if counts.sum() != len(indices):
        raise _PrimError(f"faceVertexCounts add up to {counts.sum()}, faceVertexIndices has {len(indices)}")
    if len(indices) and (indices.min() < 0 or indices.max() >= len(points)):
        bad = np.flatnonzero((indices < 0) | (indices >= len(points)))[0]
        raise _PrimError(f"faceVertexIndices[{bad}] = {indices[bad]} is not one of the {len(points)} points")
    return points, counts, indices


def _mesh(prim, materials_of, base, notes):
    from pxr import UsdGeom, UsdShade

    mesh = UsdGeom.Mesh(prim)
    points, counts, indices = _topology(mesh)
    corners, polygon = fan(counts)
    if mesh.GetOrientationAttr().Get() == "leftHanded":
        corners = corners[:, ::-1]
    primvars = UsdGeom.PrimvarsAPI(prim)
    normals = primvars.GetPrimvar("normals") if primvars.HasPrimvar("normals") else None
    normal_values = _corner_values(normals, counts, indices) if normals else None
    if normal_values is None and mesh.GetNormalsAttr().HasValue():
        raw = np.array(mesh.GetNormalsAttr().Get(), float)
        normal_values = raw if len(raw) == len(indices) else raw[indices]
    uvs = _corner_values(primvars.GetPrimvar("st"), counts, indices) if primvars.HasPrimvar("st") else None
    for name, values, width in (("normals", normal_values, 3), ("primvars:st", uvs, 2)):
        if values is not None and values.shape != (len(indices), width):
            raise _PrimError(
                f"{name} has {len(values)} values of {values.shape[1:] or 1} for {len(indices)} face-vertices"
            )
    uv_maps = {}
    for primvar in primvars.GetPrimvars():
        name = primvar.GetPrimvarName()
        if name != "st" and primvar.GetTypeName().role == "TextureCoordinate":  # named UV maps (light maps')
            values = _corner_values(primvar, counts, indices)
            if values is None or values.shape != (len(indices), 2):
                raise _PrimError(f"primvars:{name} is not a UV map of the mesh's {len(indices)} face-vertices")
            uv_maps[str(name)] = values[corners]
    binding = UsdShade.MaterialBindingAPI(prim)
    bound = binding.ComputeBoundMaterial()[0]
    slots, face_material = [materials_of(bound.GetPrim() if bound else None)], np.zeros(len(counts), np.int64)
    for i, subset in enumerate(binding.GetMaterialBindSubsets(), start=1):
        material = UsdShade.MaterialBindingAPI(subset.GetPrim()).ComputeBoundMaterial()[0]
        slots.append(materials_of(material.GetPrim() if material else None))
        faces = np.array(subset.GetIndicesAttr().Get() or [], np.int64)
        if len(faces) and (faces.min() < 0 or faces.max() >= len(counts)):
            raise _PrimError(f"GeomSubset {subset.GetPath()} names a face beyond the mesh's {len(counts)}")
        face_material[faces] = i
    return Mesh(
        points,
        indices[corners],
        polygons=polygon,
        normals=None if normal_values is None else normal_values[corners],
        uvs=None if uvs is None else uvs[corners],
        material=face_material[polygon],
        uv_maps=uv_maps,
    ), slots


def _open(path):
    """The stage at `path`, or StageError with USD's reason (its own printout silenced)."""
    from pxr import Tf, Usd

    with open(path, "rb") as f:
        head = f.read(5)
    if head == b"#usda":
        _check_text(path, Path(path).read_bytes())
    try:
        stage = Usd.Stage.Open(str(path))
    except Tf.ErrorException as e:
        raise StageError(f"{path}: not a readable USD stage: {_usd_reason(_text(e), path)}") from None
    if stage is None:
        raise StageError(f"{path}: not a readable USD stage")
    return stage


def _check_text(path, data):
    """What usd-core's text parser cannot take: bytes that are not UTF-8 (its messages quote them, and
    then cannot be printed) and brackets nested so deep that its recursion overflows the stack."""
    try:
        data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        raise StageError(f"{path}: line {line}: not UTF-8 text (byte 0x{data[e.start]:02x})") from None
    depth, deepest = 0, 0
    for start in range(0, len(data), 1 << 24):
        codes = np.frombuffer(data, np.uint8, min(1 << 24, len(data) - start), start)
        steps = np.isin(codes, OPENING).astype(np.int32) - np.isin(codes, CLOSING)
        running = depth + np.cumsum(steps, dtype=np.int64)
        deepest, depth = max(deepest, int(running.max(initial=depth))), int(running[-1]) if len(running) else depth
    if deepest > MAX_NESTING:
        raise StageError(
            f"{path}: brackets nested {deepest} deep (more than {MAX_NESTING}, which usd-core's parser cannot take)"
        )


def _text(error):
    try:
        return str(error)
    except UnicodeDecodeError:  # usd-core quoting bytes of the file that are not UTF-8
        return "its error message is not UTF-8 text"


def _usd_reason(text, path):
    """The first of USD's error messages, without its C++ location or the file's own name."""
    messages = re.findall(r"Error in '[^']*' at line \d+ in file [^:]+ : '(.*?)'\s*(?=\n\s*Error in|$)", text, re.S)
    reason = (messages[0] if messages else text).strip()
    reason = re.sub(r"pxrInternal_v\w+?__pxrReserved__::", "", reason)
    where = re.match(rf"{re.escape(str(Path(path).resolve()))}:(\d+):\d+: ", reason) or re.match(
        rf"{re.escape(str(path))}:(\d+):\d+: ", reason
    )
    return f"line {where[1]}: {reason[where.end() :]}" if where else reason


def _read(path, prim, what, read):
    """`read()`, its problems reported as StageError naming the file and the prim."""
    from pxr import Tf

    try:
        return read()
    except StageError:
        raise
    except (_PrimError, InputError, OSError) as e:  # the prim's problem, or a texture file's (which it names)
        raise StageError(f"{path}: {what} {prim.GetPath()}: {e}") from None
    except MemoryError:
        raise StageError(
            f"{path}: {what} {prim.GetPath()}: needs more memory than a stage of this size may (a corrupt array size?)"
        ) from None
    except (TypeError, ValueError, IndexError, KeyError, ArithmeticError, AttributeError, Tf.ErrorException) as e:
        text = _text(e).strip()
        reason = text.splitlines()[0] if text else type(e).__name__
        raise StageError(f"{path}: {what} {prim.GetPath()}: cannot be read ({type(e).__name__}: {reason})") from None


def scene_from_stage(path: Path | str) -> Scene:
    """The scene model of the USD stage at `path`; warns, in one message, what was approximated."""
    if not Path(path).is_file():
        raise StageError(f"{path}: no such USD stage")
    budget = MEMORY_BASE + MEMORY_PER_BYTE * Path(path).stat().st_size
    with c_output_silenced(), memory_bounded(budget):  # USD prints its warnings and errors on stderr as well
        scene, notes, problems = _scene(path)
    try:
        validate_scene(scene)
    except SceneError as e:
        raise StageError(f"{path}: {e}") from None
    if problems:
        warnings.warn(f"{path}: read without what these name: " + "; ".join(problems), stacklevel=2)
    if notes:
        warnings.warn(f"{path}: not an Ombrage stage, approximated: " + "; ".join(dict.fromkeys(notes)), stacklevel=2)
    return scene


@contextmanager
def _asset_folder(path):
    """The folder a stage's texture files are found in: the stage's own, or, for a .usdz package,
    its files extracted to a temporary folder (they are stored uncompressed: no larger than it)."""
    if Path(path).suffix != ".usdz":
        yield Path(path).parent
        return
    try:
        with zipfile.ZipFile(path) as package, tempfile.TemporaryDirectory() as folder:
            files = package.infolist()
            if (
                any(f.compress_type != zipfile.ZIP_STORED for f in files)
                or sum(f.file_size for f in files) > Path(path).stat().st_size
            ):
                raise StageError(f"{path}: a .usdz package stores its files uncompressed, this one does not")
            package.extractall(folder)
            try:
                yield Path(folder)
            except StageError as e:  # a texture inside the package: named as such
                raise StageError(str(e).replace(f"{folder}/", f"{path}/")) from None
    except zipfile.BadZipFile as e:
        raise StageError(f"{path}: not a readable .usdz package: {e}") from None


def _scene(path):
    """(scene model, notes on what was approximated, composition errors) of the stage at `path`."""
    stage = _open(path)
    with _asset_folder(path) as base:
        return _convert(path, stage, base)


def _convert(path, stage, base):
    from pxr import UsdGeom, UsdLux

    notes = []
    problems = [str(e) for e in stage.GetCompositionErrors()]
    root = stage.GetDefaultPrim()
    render, ambient = _read(path, root, "prim", lambda: _render(root, notes))
    scene = Scene(
        render=render,
        camera=_read(path, stage.GetPseudoRoot(), "camera of", lambda: _camera(stage, render, notes)),
        ambient=ambient,
    )
    materials = {}

    def materials_of(prim):
        key = None if prim is None else prim.GetPath()
        if key not in materials:
            materials[key] = (
                _material(prim, base, notes)
                if prim is None
                else _read(path, prim, "material", lambda: _material(prim, base, notes))
            )
        return materials[key]

    for prim in stage.Traverse():
        if not UsdGeom.Imageable(prim) or UsdGeom.Imageable(prim).ComputeVisibility() == UsdGeom.Tokens.invisible:
            continue
        if (
            prim.HasAPI(UsdLux.LightAPI)
            or prim.IsA(UsdLux.BoundableLightBase)
            or prim.IsA(UsdLux.NonboundableLightBase)
        ):
            light = _read(path, prim, "light", partial(_light, prim, notes))
            if light is not None:
                scene.lights.append(light)
        elif prim.IsA(UsdGeom.Mesh):
            obj = _read(path, prim, "mesh", partial(_object, prim, materials_of, base, notes))
            if obj is not None:
                scene.objects.append(obj)
    return scene, notes, problems


def _object(prim, materials_of, base, notes):
    mesh, slots = _mesh(prim, materials_of, base, notes)
    if not len(mesh.triangles):
        return None
    return Object(
        name=prim.GetName(),
        mesh=mesh,
        matrix=_world(prim),
        materials=slots,
        halo=_halo(prim),
        **_authored(prim, shading="shading", interpolation="interpolation"),
    )


def _halo(prim):
    """A light's or a luminous object's halo (§5.9), from its ombrage: attributes, or None."""
    radius = _get(prim, "halo:radius")
    return None if radius is None else Halo(radius, _get(prim, "halo:strength"))
