"""Progressive refinement radiosity (Cohen, Chen, Wallace & Greenberg 1988), course §6's global model.

The radiosity equation of Lambertian elements, B_i = E_i + ρ_i Σ_j F_ij B_j (in radiance: what the
camera sees of a diffuse surface), solved by shooting: the lights shoot first (`lights`), then, at
each step, the patch with the most unshot power ΔB_p · A_p shoots it, and every element e receives
  ΔH_e = F(p → e) · A_p / A_e · ΔB_p,   ΔB_e = ρ_e ΔH_e,
which it owes in turn (added to its patch's unshot radiosity). The residual, the unshot power over
the power the sources put in, falls below `threshold` or the shots reach `max_iterations`.
A patch's form-factor row (hemicube, rays or stochastic rays) is computed the first time it shoots
and kept, as what the shot does (sparse: the elements it reaches), within MAX_ROW_BYTES.

With `bounces` = b (the reflections after the first, as Cycles' Max Bounces: 0 is direct light
only), unshot radiosity is kept per generation (how many times it has been reflected) and light
reflected b + 1 times is not shot again: it is accounted for in the energy balance (`beyond`).
"""

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from ..raytrace.bvh import build
from ..scene import Radiosity, Scene
from .elements import RadiosityError, extent, scene_elements
from .hemicube import HemicubeShooter
from .lights import light_irradiance
from .locate import ElementLocator
from .rays import RayShooter
from .stochastic import MAX_KEPT_HITS, PatchRays, StochasticShooter

MAX_ROW_BYTES = 1 << 30  # shots kept (~9 to 24 bytes an element reached, 20 where patches are elements)


@dataclass
class Solution:
    elements: object  # Elements
    radiosity: np.ndarray | None  # (N, 3) B, once solved
    light_irradiance: np.ndarray  # (N, 3) H from the scene's lights (direct, with shadows)
    patch_irradiance: np.ndarray  # (N, 3) H from the patches: emitters' direct light and all interreflection
    residuals: list = field(default_factory=list)  # the residual before each shot, then after the last
    shots: int = 0
    rows: int = 0  # form-factor rows computed
    emitted: float = 0.0  # power the sources put in: the emitters', and the lights' reaching the elements
    unshot: float = 0.0  # power left to shoot (the residual × emitted)
    beyond: float = 0.0  # power reflected more than bounces + 1 times, not shot
    escaped: float = 0.0  # power shot that met no element (it left the scene) or an element's back
    seconds: dict = field(default_factory=dict)

    @property
    def irradiance(self) -> np.ndarray:
        return self.light_irradiance + self.patch_irradiance

    @property
    def absorbed(self) -> float:
        """Power absorbed by the elements: Σ A_e (1 − ρ_e) H_e (mean over the channels)."""
        e = self.elements
        return float((e.area[:, None] * (1 - e.reflectance) * self.irradiance).mean(1).sum())


def _power(radiosity, area, channels=-1):
    """Power of radiosities, their 3 channels along axis `channels` and their P patches along the
    last axis once those are summed, on areas (P,): the mean over the channels times the area."""
    return radiosity.sum(channels) / 3 * area  # not .mean(): at every shot, its overhead is most of it


def _shooter(settings, elements, offset, size):
    if settings.form_factors == "stochastic":
        if len(elements.area) * settings.element_rays > MAX_KEPT_HITS:
            raise RadiosityError(
                f"radiosity.element_rays: {settings.element_rays:,} rays for each of {len(elements.area):,} "
                f"elements are more than {MAX_KEPT_HITS:,} hits to keep: give fewer rays or a larger element size"
            )
        exact = _shooter(replace(settings, form_factors="rays"), elements, offset, size)
        emitting = elements.per_patch(elements.emission).max(1) > 0
        counts = np.diff(np.r_[elements.patch_starts, len(elements.area)]) * settings.element_rays
        locate = ElementLocator(elements.origin, elements.bary, len(elements.soup.positions))
        rays = StochasticShooter(elements.soup.positions, locate, elements.normal, offset, settings.seed)
        return PatchRays(exact, rays, emitting, counts)
    if settings.form_factors == "rays":
        return RayShooter(
            elements.centroid,
            elements.normal,
            elements.area,
            elements.soup.positions,
            settings.rays,
            offset,
            settings.seed,
        )
    return HemicubeShooter(elements.corners, settings.hemicube, near=offset, far=4 * size)


def _row(shooter, elements, p, power):
    """F(p → e) as (elements e ascending, their F), the others 0; what lands on an element's back is
    lost (surfaces are one-sided: patch rays see each hit's side, the others judge it from the patch's
    centre)."""
    patches = elements.patches
    if isinstance(shooter, PatchRays):
        if not shooter.emitting[p]:
            return shooter.row(patches, p, power)
        shooter = shooter.exact
    if isinstance(shooter, HemicubeShooter):
        row = shooter.row(patches.centroid[p], patches.normal[p])
    else:
        row = shooter.row(patches.corners[p], patches.normal[p], patches.area[p])
    facing = np.einsum("ij,ij->i", patches.centroid[p] - elements.centroid, elements.normal) > 0
    at = np.flatnonzero(facing & (row > 0))
    return at, row[at].astype(np.float32)


@dataclass
class _Shot:
    """What shooting a patch p does per unit of its unshot radiosity ΔB_p, kept for its next shots."""

    elements: np.ndarray  # (k,) the elements it reaches
    gain: np.ndarray  # (k,) their ΔH_e: F(p → e) · A_p / A_e
    own_patches: np.ndarray | None  # (m,) the patches they lie in; None where each element is its patch
    reflected: np.ndarray  # (3, m) those patches' ΔB by channel: the area-weighted mean of ρ_e ΔH_e
    escaped: float  # the share of the power that reaches no element's front: 1 − Σ_e F(p → e)

    @property
    def patches(self) -> np.ndarray:
        return self.elements if self.own_patches is None else self.own_patches

    @property
    def nbytes(self) -> int:
        kept = (self.elements, self.gain, self.reflected) + (() if self.own_patches is None else (self.own_patches,))
        return sum(a.nbytes for a in kept)


def _shot(shooter, elements, p, power):
    """The _Shot of patch p (its row of form factors computed now)."""
    at, F = _row(shooter, elements, p, power)
    gain = F * (elements.patches.area[p] / np.maximum(elements.area[at], 1e-300))
    patches, reflected = elements.per_patch_of(at, elements.reflectance[at] * gain[:, None])
    escaped = max(0.0, 1.0 - float(np.sum(F, dtype=np.float64)))
    own = None if np.array_equal(patches, at) else patches.astype(np.int32)  # stochastic: patches are elements
    by_channel = np.ascontiguousarray(reflected.T, np.float32)
    return _Shot(at.astype(np.int32), gain.astype(np.float32), own, by_channel, escaped)


class _Unshot:
    """Unshot radiosity per generation, channel and patch (G, 3, P); with unlimited bounces one
    generation that every shot feeds back into, else generations 0 … b + 1, the last never shot.
    `power` is each patch's shootable unshot power (P,), kept up to date where shots land."""

    def __init__(self, elements, bounces, emission, reflected):
        self.limited = bounces is not None
        generations = bounces + 2 if self.limited else 1
        self.area = elements.patches.area
        self.values = np.zeros((generations, 3, len(self.area)))
        self.values[0] += elements.per_patch(emission).T
        self.values[min(1, generations - 1)] += elements.per_patch(reflected).T
        self.shootable = generations - 1 if self.limited else 1
        self.power = _power(self.values[: self.shootable], self.area, channels=1).sum(0)

    def take(self, p):
        """The patch's shootable unshot radiosity per generation (g, 3), now shot."""
        delta = self.values[: self.shootable, :, p].copy()
        self.values[: self.shootable, :, p] = 0.0
        self.power[p] = 0.0
        return delta

    def receive(self, patches, weights, delta):
        """Patches (k,) whose elements reflect `weights` (3, k) of each generation's delta (g, 3): a
        generation's reflection lands in the next one (unlimited bounces: back in the one)."""
        patches = patches.astype(np.intp)  # once: NumPy would convert int32 at every indexing
        weights = weights.astype(np.float64)  # NumPy 1 would keep a float64 scalar × float32 in float32
        for c in range(3):  # by channel: 1-D gathers and scatters (2-D across generations), NumPy's fastest
            if self.limited:
                self.values[1:, c][:, patches] += delta[:, c, None] * weights[c]
            else:
                self.values[0, c][patches] += delta[0, c] * weights[c]
        again = delta[:-1].sum(0) if self.limited else delta[0]  # what lands in shootable generations
        self.power[patches] += _power(again[:, None] * weights, self.area[patches], channels=0)

    def beyond(self):
        return float(_power(self.values[self.shootable :], self.area, channels=1).sum()) if self.limited else 0.0


def solve(
    scene: Scene, settings: Radiosity, progress: Callable[[int, float], None] = lambda shots, residual: None
) -> Solution:
    """The radiosity Solution of the scene with its radiosity `settings` (scene.Radiosity)."""
    clock = {"start": time.perf_counter()}
    elements = scene_elements(scene, settings)
    n, size = len(elements.area), extent(elements.corners)
    offset = 1e-6 * size
    clock["elements"] = time.perf_counter()
    H_light = np.zeros((n, 3))
    if scene.lights:
        H_light = light_irradiance(scene.lights, elements, build(elements.soup.positions), offset)
    clock["lights"] = time.perf_counter()
    rho, area = elements.reflectance, elements.area
    H_patch = np.zeros((n, 3))
    unshot = _Unshot(elements, settings.bounces, elements.emission, rho * H_light)
    emitted = float(_power(elements.emission, area).sum() + _power(H_light, area).sum())
    solution = Solution(elements, None, H_light, H_patch, emitted=emitted)
    shooter = _shooter(settings, elements, offset, size) if emitted > 0 else None
    shots, kept = {}, 0
    shot_radiosity = np.zeros((len(elements.patches.area), 3))  # what each kept row has shot, in all
    power = unshot.power
    while emitted > 0 and solution.shots < settings.max_iterations:
        residual = float(power.sum() / emitted)
        if residual <= settings.threshold:
            break
        solution.residuals.append(residual)
        progress(solution.shots, residual)
        p = int(np.argmax(power))
        shot = shots.get(p)
        if shot is None:
            shot = _shot(shooter, elements, p, power)
            solution.rows += 1
            if kept + shot.nbytes <= MAX_ROW_BYTES:
                shots[p], kept = shot, kept + shot.nbytes
        solution.escaped += power[p] * shot.escaped
        delta = unshot.take(p)
        if p in shots:  # H is linear in what p shoots: its kept row is applied once, at the end
            shot_radiosity[p] += delta.sum(0)
        else:
            H_patch[shot.elements] += shot.gain[:, None] * delta.sum(0)
        unshot.receive(shot.patches, shot.reflected, delta)
        solution.shots += 1
    for p, shot in shots.items():
        H_patch[shot.elements] += shot.gain[:, None] * shot_radiosity[p]
    solution.radiosity = elements.emission + rho * (H_light + H_patch)
    solution.residuals.append(float(power.sum() / emitted) if emitted > 0 else 0.0)
    solution.unshot, solution.beyond = float(power.sum()), unshot.beyond()
    clock["shooting"] = time.perf_counter()
    marks = list(clock.items())
    solution.seconds = {name: t - marks[i][1] for i, (name, t) in enumerate(marks[1:])}
    return solution
