"""The engine-neutral scene model: what every front-end fills and every back-end reads.

Conventions are Blender's: right-handed, Z up in the world; a camera looks down its local −Z with
+Y up; angles in radians; colours scene-linear RGB. Meshes are NumPy arrays.
"""

from dataclasses import dataclass, field

import numpy as np

from .errors import InputError
from .models import MODEL_TERMS, Terms

SHADING_MODES = ("flat", "gouraud", "phong")
INTERPOLATIONS = ("perspective", "affine")
LIGHT_TYPES = ("point", "sun", "spot")
RENDER_METHODS = ("raster", "raytrace", "radiosity")
ENGINES = ("numpy", "cycles", "eevee")  # what renders a scene: Ombrage's NumPy engine, Cycles, EEVEE
PROJECTIONS = ("perspective", "orthographic")


class SceneError(InputError):
    """A scene value that cannot be rendered; the message names the object and the field."""


def _vec(value, n=3):
    return np.asarray(value, dtype=float).reshape(n)


@dataclass
class Camera:
    matrix: np.ndarray = field(default_factory=lambda: np.eye(4))  # camera -> world
    projection: str = "perspective"
    fov: float = np.radians(39.6)  # across the larger image side (sensor fit Auto)
    ortho_scale: float = 6.0  # extent of the larger image side
    shift: tuple = (0.0, 0.0)  # in units of the larger image side, as Blender's shift_x/y
    clip_start: float = 0.1
    clip_end: float = 100.0

    @property
    def position(self) -> np.ndarray:
        return self.matrix[:3, 3]


@dataclass
class Ambient:
    color: np.ndarray = field(default_factory=lambda: np.ones(3))
    intensity: float = 0.0

    @property
    def I_a(self) -> np.ndarray:
        return _vec(self.color) * self.intensity


@dataclass
class Halo:
    radius: float = 0.5
    strength: float = 1.0


@dataclass
class Light:
    name: str = "light"
    type: str = "point"
    color: np.ndarray = field(default_factory=lambda: np.ones(3))
    intensity: float = 1.0
    position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    direction: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, -1.0]))  # travel
    attenuation: tuple = (1.0, 0.0, 0.0)  # k_c, k_l, k_q
    spot_angle: float = np.radians(30.0)  # cone half-angle
    spot_exponent: float = 1.0  # concentration p
    halo: Halo | None = None
    radius: float = 0.0  # an extended source (a disc facing the point lit) for soft shadows; 0: a point
    shadow_samples: int = 16  # samples over the disc when radius > 0, in rings × sectors strata


@dataclass
class TextureMap:
    """A texture applied to a material (course §9.2): `texture` (pipeline.texture.Texture) read
    through `sampler`; a diffuse map modulates p_d, and p_a too when `modulate_ambient`."""

    texture: object
    sampler: object
    modulate_ambient: bool = True
    show_levels: bool = False  # show the MIP level each pixel reads (LEVEL_COLORS) instead of texels
    blend: str = "multiply"  # a light map multiplies the lit colour or is added to it ("add")
    strength: float = 1.0  # displacement / bump maps: the distance one unit of the map stands for
    uv_map: str | None = None  # the mesh's UV map it reads (Mesh.uv_maps); None: the mesh's own uvs
    channel: str = "rgb"  # an alpha map's value: "rgb", the mean of its colour, or "alpha", the image's alpha


# Maps multiply their coefficient: diffuse p_d (and p_a), specular p_s, emission e, alpha t and
# gloss n (these two by the mean of its RGB; gloss in Phong shading only); a light map multiplies
# or adds to the result; an environment map (equirectangular) adds p_s·E(R), the environment seen
# in the mirror direction R of V; a displacement map moves the vertices along their normals; a
# normal map (tangent space) or a bump map (height × strength) tilts the shading normal, in Phong
# shading.
TEXTURE_KINDS = (
    "diffuse",
    "specular",
    "emission",
    "alpha",
    "gloss",
    "normal",
    "bump",
    "light",
    "environment",
    "displacement",
)
LIGHT_MAP_BLENDS = ("multiply", "add")
# §9.2: "the alpha map is often the colour texture's alpha channel" — an alpha map may read either.
TEXTURE_CHANNELS = ("rgb", "alpha")


@dataclass
class Material:
    name: str = "material"
    model: str = "blinn_phong"
    terms: Terms | None = None  # None: the model's preset
    specular_law: str | None = None  # None: "phong" for the phong model, else "blinn_phong"
    ambient: np.ndarray = field(default_factory=lambda: np.full(3, 0.2))  # p_a
    diffuse: np.ndarray = field(default_factory=lambda: np.full(3, 0.8))  # p_d
    specular: np.ndarray = field(default_factory=lambda: np.full(3, 0.5))  # p_s
    shininess: float = 32.0  # n
    emission: np.ndarray = field(default_factory=lambda: np.zeros(3))
    alpha: float = 1.0  # t: 1 opaque, 0 fully transparent
    reflection: np.ndarray = field(default_factory=lambda: np.zeros(3))  # k_r (§10.3, ray tracing)
    transmission: np.ndarray = field(default_factory=lambda: np.zeros(3))  # k_t (§10.3, ray tracing)
    ior: float = 1.5  # index of refraction inside the surface (outside: 1)
    textures: dict = field(default_factory=dict)  # kind (TEXTURE_KINDS) -> TextureMap

    @property
    def active_terms(self) -> Terms:
        return self.terms if self.terms is not None else MODEL_TERMS[self.model]

    @property
    def law(self) -> str:
        if self.specular_law is not None:
            return self.specular_law
        return "phong" if self.model == "phong" else "blinn_phong"


@dataclass
class Mesh:
    positions: np.ndarray  # (V, 3)
    triangles: np.ndarray  # (T, 3) vertex indices
    polygons: np.ndarray | None = None  # (T,) facet of each triangle; None: each its own
    normals: np.ndarray | None = None  # (T, 3, 3) per-corner normals the mesh carries, or None
    uvs: np.ndarray | None = None  # (T, 3, 2) per-corner texture coordinates, or None
    material: np.ndarray | None = None  # (T,) index into the object's materials; None: all 0
    tangents: np.ndarray | None = None  # (T, 3, 4) per-corner tangent and bitangent sign, or None (computed)
    uv_maps: dict = field(default_factory=dict)  # further UV maps by name, (T, 3, 2) each, for texture maps naming one

    def corner_uvs(self, texture_map: TextureMap) -> np.ndarray | None:
        """The per-corner UVs (T, 3, 2) a texture map reads: its named UV map, or the mesh's uvs."""
        return self.uvs if texture_map.uv_map is None else self.uv_maps[texture_map.uv_map]

    def __post_init__(self):
        self.positions = np.asarray(self.positions, dtype=float).reshape(-1, 3)
        self.triangles = np.asarray(self.triangles, dtype=np.int64).reshape(-1, 3)
        t = len(self.triangles)
        self.polygons = np.arange(t) if self.polygons is None else np.asarray(self.polygons, np.int64)
        self.material = np.zeros(t, np.int64) if self.material is None else np.asarray(self.material, np.int64)


@dataclass
class Object:
    name: str
    mesh: Mesh
    matrix: np.ndarray = field(default_factory=lambda: np.eye(4))  # object -> world
    materials: list = field(default_factory=lambda: [Material()])
    shading: str = "phong"
    interpolation: str = "perspective"
    halo: Halo | None = None  # §5.9, around a luminous object: a sphere about its origin, lit by its emission


@dataclass
class RenderSettings:
    width: int = 320
    height: int = 240
    background: np.ndarray = field(default_factory=lambda: np.full(3, 0.05))
    supersample: int = 1  # N×N samples per pixel, box filtered
    transparent: bool = False  # film transparent: background alpha 0
    method: str = "raster"  # or "raytrace" (course §10)
    max_depth: int = 5  # ray tracing: reflection / refraction bounces
    min_weight: float = 1e-3  # ray tracing: a ray whose weight falls below this is not traced
    shadows: bool = True  # ray tracing: shadow rays to every light
    seed: int = 0  # ray tracing: soft-shadow sampling


FORM_FACTOR_METHODS = ("hemicube", "rays", "stochastic")
RADIOSITY_DISPLAYS = ("solution", "combined")


@dataclass
class Radiosity:
    """Course §6's global model: the radiosity solver's settings (`pipeline.radiosity`, docs/radiosity.md)."""

    patch_size: float = 0.0  # longest patch edge (world units); 0: the scene's bounding-box diagonal / 8
    element_size: float = 0.0  # longest element edge; 0: a quarter of the patch size
    threshold: float = 1e-3  # stop when the unshot power is below this share of the power put in
    max_iterations: int = 100_000  # patches shot at most
    bounces: int | None = None  # reflections after the first (0: direct light only, as Cycles' Max Bounces); None: all
    form_factors: str = "hemicube"  # or "rays", or "stochastic" (rays cast from the shooting patch)
    hemicube: int = 128  # hemicube resolution: pixels across its top face
    rays: int = 4  # form factors by rays: shadow rays per element and patch
    element_rays: int = 1024  # stochastic form factors: rays each element casts (as a patch; emitters by rays)
    display: str = "solution"  # what method = "radiosity" shows: B, or "combined" (local direct + indirect)
    seed: int = 0  # form factors by rays: where the shadow rays end on the patches


@dataclass
class Scene:
    render: RenderSettings = field(default_factory=RenderSettings)
    camera: Camera = field(default_factory=Camera)
    ambient: Ambient = field(default_factory=Ambient)
    lights: list = field(default_factory=list)
    objects: list = field(default_factory=list)
    radiosity: Radiosity = field(default_factory=Radiosity)
