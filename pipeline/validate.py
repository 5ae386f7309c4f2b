"""Scene validation: one clear error naming the object and the field, before anything renders."""

import numpy as np

from .models import MODEL_TERMS, SPECULAR_LAWS
from .scene import (
    FORM_FACTOR_METHODS,
    INTERPOLATIONS,
    LIGHT_MAP_BLENDS,
    LIGHT_TYPES,
    PROJECTIONS,
    RADIOSITY_DISPLAYS,
    RENDER_METHODS,
    SHADING_MODES,
    TEXTURE_CHANNELS,
    TEXTURE_KINDS,
    Camera,
    Light,
    Material,
    Mesh,
    Object,
    Radiosity,
    Scene,
    SceneError,
)

# Bounds on what one render may ask for, so that a typo cannot ask for more memory than the machine
# has (the rasterizer holds about 200 bytes per sample) or for days of rays.
MAX_SIDE = 16384
MAX_SAMPLES = 1 << 25  # width × height × supersample², e.g. 1920 × 1080 at 4 × 4
MAX_DEPTH = 64  # ray tracing bounces
MAX_SHADOW_SAMPLES = 4096
MAX_MAGNITUDE = 1e15  # of any number: its square and products of a few stay finite in float64
MAX_SHOTS = 10_000_000  # radiosity: patches shot
MAX_BOUNCES = 10_000  # radiosity: generations of reflected light kept apart
HEMICUBE_RESOLUTIONS = (8, 2048)  # radiosity: pixels across a hemicube's top face (even)
MAX_FORM_FACTOR_RAYS = 1024
ELEMENT_RAYS = (16, 1 << 16)  # radiosity, stochastic form factors: rays a patch casts per element


def _fail(where, field, problem):
    raise SceneError(f"{where}: {field}: {problem}")


def _finite(where, field, value, shape=None):
    a = np.asarray(value, dtype=float)
    if shape is not None and a.shape != shape:
        _fail(where, field, f"expected shape {shape}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        _fail(where, field, "must be finite (got NaN or infinity)")
    if np.any(np.abs(a) > MAX_MAGNITUDE):
        _fail(where, field, f"must be within ±{MAX_MAGNITUDE:g} (got {np.abs(a).max():g})")
    return a


def _non_negative(where, field, value, shape=None):
    a = _finite(where, field, value, shape)
    if np.any(a < 0):
        _fail(where, field, f"must be >= 0 (got {a.tolist() if a.ndim else float(a)})")
    return a


def _at_most(where, field, value, limit):
    if value > limit:
        _fail(where, field, f"must be at most {limit} (got {value})")


def _choice(where, field, value, choices):
    if value not in choices:
        _fail(where, field, f"{value!r} is not one of {', '.join(choices)}")


def _positive(where, field, value):
    if not (np.isfinite(value) and value > 0):
        _fail(where, field, f"must be > 0 (got {value})")
    _finite(where, field, value)


def validate_camera(cam: Camera) -> None:
    where = "camera"
    m = _finite(where, "matrix", cam.matrix, (4, 4))
    if abs(np.linalg.det(m[:3, :3])) < 1e-12:
        _fail(where, "matrix", "degenerate orientation (zero scale or collinear axes)")
    _choice(where, "projection", cam.projection, PROJECTIONS)
    if cam.projection == "perspective" and not (0 < cam.fov < np.pi):
        _fail(where, "fov", f"must be in (0, 180) degrees (got {np.degrees(cam.fov):g})")
    if cam.projection == "orthographic":
        _positive(where, "ortho_scale", cam.ortho_scale)
    _finite(where, "shift", cam.shift, (2,))
    _positive(where, "clip_start", cam.clip_start)
    _finite(where, "clip_end", cam.clip_end)
    if not cam.clip_end > cam.clip_start:
        _fail(where, "clip_end", f"must exceed clip_start ({cam.clip_end} <= {cam.clip_start})")


def validate_light(light: Light) -> None:
    where = f"light '{light.name}'"
    _choice(where, "type", light.type, LIGHT_TYPES)
    _non_negative(where, "color", light.color, (3,))
    _non_negative(where, "intensity", light.intensity, ())
    _finite(where, "position", light.position, (3,))
    direction = _finite(where, "direction", light.direction, (3,))
    k = _non_negative(where, "attenuation", light.attenuation, (3,))
    if light.type != "sun" and k.sum() <= 0:
        _fail(where, "attenuation", "k_c, k_l and k_q cannot all be 0")
    if light.type != "point" and np.linalg.norm(direction) == 0:
        _fail(where, "direction", "must not be the zero vector")
    if light.type == "spot":
        if not (0 < light.spot_angle <= np.pi / 2):
            _fail(where, "spot_angle", f"half-angle must be in (0, 90] degrees (got {np.degrees(light.spot_angle):g})")
        _non_negative(where, "spot_exponent", light.spot_exponent, ())
    if light.halo is not None and light.type == "sun":
        _fail(where, "halo", "a sun light is infinitely far away and has no halo sphere")
    _non_negative(where, "radius", light.radius, ())
    if light.radius > 0 and light.type == "sun":
        _fail(where, "radius", "a sun light is a direction; soft shadows need a point or spot light")
    if not (isinstance(light.shadow_samples, (int, np.integer)) and light.shadow_samples >= 1):
        _fail(where, "shadow_samples", f"must be a positive integer (got {light.shadow_samples!r})")
    _at_most(where, "shadow_samples", light.shadow_samples, MAX_SHADOW_SAMPLES)
    if light.halo is not None:
        _positive(where, "halo.radius", light.halo.radius)
        _non_negative(where, "halo.strength", light.halo.strength, ())


def validate_material(where: str, mat: Material) -> None:
    _choice(where, "model", mat.model, tuple(MODEL_TERMS))
    _choice(where, "specular_law", mat.law, SPECULAR_LAWS)
    for name in ("ambient", "diffuse", "specular", "emission"):
        _non_negative(where, name, getattr(mat, name), (3,))
    _non_negative(where, "shininess", mat.shininess, ())
    alpha = _finite(where, "alpha", mat.alpha, ())
    if not 0.0 <= alpha <= 1.0:
        _fail(where, "alpha", f"must be in [0, 1] (got {float(alpha)})")
    k_r = _non_negative(where, "reflection", mat.reflection, (3,))
    k_t = _non_negative(where, "transmission", mat.transmission, (3,))
    if np.any(k_r + k_t > 1.0):
        _fail(
            where,
            "reflection",
            f"k_r + k_t must not exceed 1 per channel (got {(k_r + k_t).tolist()}): "
            "the surface would give back more light than it receives",
        )
    ior = _finite(where, "ior", mat.ior, ())
    if not ior > 0:
        _fail(where, "ior", f"the index of refraction must be > 0 (got {float(ior)})")
    for kind, texture_map in mat.textures.items():
        _choice(where, "textures", kind, TEXTURE_KINDS)
        try:
            texture_map.sampler.validate(f"textures.{kind}")
        except ValueError as e:
            raise SceneError(f"{where}: {e}") from None
        _finite(where, f"textures.{kind}.sampler.lod_bias", texture_map.sampler.lod_bias, ())
        _choice(where, f"textures.{kind}.blend", texture_map.blend, LIGHT_MAP_BLENDS)
        _choice(where, f"textures.{kind}.channel", texture_map.channel, TEXTURE_CHANNELS)
        if texture_map.channel == "alpha" and kind != "alpha":
            _fail(where, f"textures.{kind}.channel", "only an alpha map reads an image's alpha channel")
        if kind != "environment" and not hasattr(texture_map.texture, "levels"):
            _fail(where, f"textures.{kind}", "a cube map can only be an environment map")


def validate_mesh(where: str, mesh: Mesh, n_materials: int) -> None:
    _finite(where, "mesh.positions", mesh.positions)
    t = len(mesh.triangles)
    if t and (mesh.triangles.min() < 0 or mesh.triangles.max() >= len(mesh.positions)):
        _fail(where, "mesh.triangles", "vertex index out of range")
    for name, shape in (("normals", (t, 3, 3)), ("uvs", (t, 3, 2))):
        if getattr(mesh, name) is not None:
            _finite(where, f"mesh.{name}", getattr(mesh, name), shape)
    for name, uvs in mesh.uv_maps.items():
        _finite(where, f"mesh.uv_maps[{name!r}]", uvs, (t, 3, 2))
    for name in ("polygons", "material"):
        if getattr(mesh, name).shape != (t,):
            _fail(where, f"mesh.{name}", f"expected one entry per triangle ({t})")
    if t and (mesh.material.min() < 0 or mesh.material.max() >= n_materials):
        _fail(where, "mesh.material", f"material index out of range (object has {n_materials})")


def validate_object(obj: Object) -> None:
    where = f"object '{obj.name}'"
    m = _finite(where, "matrix", obj.matrix, (4, 4))
    if abs(np.linalg.det(m[:3, :3])) < 1e-300:
        _fail(where, "matrix", "zero scale")
    _choice(where, "shading", obj.shading, SHADING_MODES)
    _choice(where, "interpolation", obj.interpolation, INTERPOLATIONS)
    if not obj.materials:
        _fail(where, "materials", "needs at least one material")
    if obj.halo is not None:
        _positive(where, "halo.radius", obj.halo.radius)
        _non_negative(where, "halo.strength", obj.halo.strength, ())
        if not np.any(np.asarray(obj.materials[0].emission, float) > 0):
            _fail(where, "halo", "a halo surrounds a luminous object (§5.9): its first material's emission is 0")
    for mat in obj.materials:
        validate_material(f"{where}: material '{mat.name}'", mat)
        for kind, texture_map in mat.textures.items():
            if kind == "environment":  # environment maps read the mirror direction, not UVs
                continue
            if texture_map.uv_map is not None and texture_map.uv_map not in obj.mesh.uv_maps:
                _fail(
                    f"{where}: material '{mat.name}'",
                    f"textures.{kind}.uv_map",
                    f"the mesh has no UV map {texture_map.uv_map!r}",
                )
            if texture_map.uv_map is None and obj.mesh.uvs is None:
                _fail(
                    f"{where}: material '{mat.name}'",
                    "textures",
                    "the mesh has no texture coordinates (give the object a uv projection)",
                )
    validate_mesh(where, obj.mesh, len(obj.materials))


def _integer(where, field, value, low, high):
    if not (isinstance(value, (int, np.integer)) and not isinstance(value, bool) and low <= value <= high):
        _fail(where, field, f"must be an integer from {low} to {high} (got {value!r})")


def validate_radiosity(settings: Radiosity) -> None:
    where = "radiosity"
    for name in ("patch_size", "element_size"):
        _non_negative(where, name, getattr(settings, name), ())
    if settings.patch_size and settings.element_size > settings.patch_size and settings.form_factors != "stochastic":
        _fail(
            where,
            "element_size",
            f"must not exceed the patch size {settings.patch_size:g} (got "
            f"{settings.element_size:g}): elements subdivide patches",
        )
    threshold = _finite(where, "threshold", settings.threshold, ())
    if not 0 < threshold < 1:
        _fail(where, "threshold", f"must be in (0, 1): a share of the power put in (got {float(threshold)})")
    _integer(where, "max_iterations", settings.max_iterations, 1, MAX_SHOTS)
    if settings.bounces is not None:
        _integer(where, "bounces", settings.bounces, 0, MAX_BOUNCES)
    _choice(where, "form_factors", settings.form_factors, FORM_FACTOR_METHODS)
    _integer(where, "hemicube", settings.hemicube, *HEMICUBE_RESOLUTIONS)
    if settings.hemicube % 2:
        _fail(where, "hemicube", f"must be even: the side faces are half as tall (got {settings.hemicube})")
    _integer(where, "rays", settings.rays, 1, MAX_FORM_FACTOR_RAYS)
    _integer(where, "element_rays", settings.element_rays, *ELEMENT_RAYS)
    _choice(where, "display", settings.display, RADIOSITY_DISPLAYS)
    _integer(where, "seed", settings.seed, 0, 2**63 - 1)


def validate_scene(scene: Scene) -> Scene:
    """The scene, once every value in it is checked: raises SceneError naming the first invalid
    object and field. The front-ends that build scenes (recipes, USD stages, Blender's depsgraph)
    call it once; the renderers take a valid scene."""
    r = scene.render
    for name in ("width", "height", "supersample"):
        value = getattr(r, name)
        if not (isinstance(value, (int, np.integer)) and value >= 1):
            _fail("render", name, f"must be a positive integer (got {value!r})")
        _at_most("render", name, value, MAX_SIDE)
    if r.width * r.height * r.supersample**2 > MAX_SAMPLES:
        _fail(
            "render",
            "supersample",
            f"{r.width} × {r.height} pixels at {r.supersample} × {r.supersample} samples "
            f"is more than the {MAX_SAMPLES:,} samples a render may take",
        )
    _non_negative("render", "background", r.background, (3,))
    _choice("render", "method", r.method, RENDER_METHODS)
    if not (isinstance(r.max_depth, (int, np.integer)) and r.max_depth >= 0):
        _fail("render", "max_depth", f"must be an integer >= 0 (got {r.max_depth!r})")
    _at_most("render", "max_depth", r.max_depth, MAX_DEPTH)
    _non_negative("render", "min_weight", r.min_weight, ())
    validate_camera(scene.camera)
    _non_negative("ambient", "color", scene.ambient.color, (3,))
    _non_negative("ambient", "intensity", scene.ambient.intensity, ())
    for light in scene.lights:
        validate_light(light)
    for obj in scene.objects:
        validate_object(obj)
    validate_radiosity(scene.radiosity)
    return scene
