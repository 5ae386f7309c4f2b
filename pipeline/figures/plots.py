"""The figures' plots, drawn with matplotlib (its object API and the Agg canvas: no global state,
no display) and written whole or not at all, as every output (files.replacing)."""

from pathlib import Path

import numpy as np
from matplotlib.collections import PolyCollection
from matplotlib.figure import Figure

from ..files import replacing
from ..imageio import read_image
from ..recipe import load_recipe
from ..scene import Scene
from .figure import Figure as RecipeFigure  # a recipe's [figure] table; Figure is matplotlib's
from .profile import scanline
from .stretch import stretch_maps
from .tessellation import MODES, tessellation_errors

INK, PAPER, GRID = "#dddddd", "#1d1f23", "#3a3d44"  # the report's colours
ENGINE_STYLE = {"numpy": ("#f0c040", "-"), "cycles": ("#60b0f0", "--"), "eevee": ("#f07070", ":")}
STRETCH_OCTAVES = 2  # the heat map's range: from 1/4 to 4 times the ideal stretch


def _canvas(width, height, panels=1):
    figure = Figure(figsize=(width, height), dpi=100, facecolor=PAPER, layout="constrained")
    axes = figure.subplots(1, panels, squeeze=False)[0]
    for ax in axes:
        ax.set_facecolor(PAPER)
        ax.tick_params(colors=INK, labelsize=8)
        for spine in ax.spines.values():
            spine.set_color(GRID)
    return figure, axes


def _labels(ax, title, xlabel, ylabel):
    ax.set_title(title, color=INK, fontsize=9)
    ax.set_xlabel(xlabel, color=INK, fontsize=8)
    ax.set_ylabel(ylabel, color=INK, fontsize=8)


def _save(figure, out):
    with replacing(out) as partial:
        figure.savefig(partial, format="png", facecolor=PAPER)


def draw_scanline(images: dict, row: float, out: Path) -> dict:
    """Each engine's intensity along the row at height `row` of its image ({engine: (H, W, 4)})."""
    figure, (ax,) = _canvas(6.4, 2.6)
    data = {}
    for engine, image in images.items():
        y, x, intensity = scanline(image, row)
        color, style = ENGINE_STYLE[engine]
        ax.plot(x, intensity, style, color=color, linewidth=1.2, label=engine)
        data[engine] = [None if np.isnan(v) else round(float(v), 6) for v in intensity]
    ax.grid(color=GRID, linewidth=0.5)
    ax.legend(fontsize=8, facecolor=PAPER, edgecolor=GRID, labelcolor=INK)
    _labels(
        ax,
        f"intensity along row {y} of {image.shape[0]} (§6.1: the staircase of flat shading)",
        "x (pixels)",
        "I (scene-linear)",
    )
    _save(figure, out)
    return {"row": y, "intensity": data}


def draw_uv_distortion(scene: Scene, out: Path) -> dict:
    """Each textured object's UV triangles coloured by log2 of their stretch (0: none)."""
    maps = stretch_maps(scene)
    figure, axes = _canvas(2.2 * len(maps) + 0.8, 2.6, len(maps))
    for ax, m in zip(axes, maps, strict=True):
        heat = PolyCollection(
            m.uvs,
            array=np.log2(np.maximum(m.stretch, 1e-12)),
            cmap="RdBu_r",
            clim=(-STRETCH_OCTAVES, STRETCH_OCTAVES),
            edgecolors="face",
            linewidths=0.2,
        )
        ax.add_collection(heat)
        ax.set_xlim(m.uvs[..., 0].min(), m.uvs[..., 0].max())
        ax.set_ylim(m.uvs[..., 1].min(), m.uvs[..., 1].max())
        ax.set_aspect("equal")
        _labels(ax, f"{m.name}\nL2 {m.l2:.2f} · L∞ {m.linf:.1f}", "u", "v")
    bar = figure.colorbar(heat, ax=list(axes), shrink=0.9)
    bar.set_label("log2 stretch (0: none)", color=INK, fontsize=8)
    bar.ax.tick_params(colors=INK, labelsize=8)
    _save(figure, out)
    return {m.name: {"l2": round(m.l2, 4), "linf": round(m.linf, 3)} for m in maps}


def draw_tessellation(scene: Scene, out: Path) -> dict:
    """Flat, Gouraud and Phong shading's error against the true sphere, log-log over the segments."""
    errors = tessellation_errors(scene)
    n = np.array(errors["segments"], float)
    figure, (ax,) = _canvas(4.6, 2.8)
    for mode, color in zip(MODES, ("#f0c040", "#60b0f0", "#70d070"), strict=True):
        ax.loglog(n, errors[mode], "o-", color=color, label=mode, linewidth=1.2, markersize=4)
    for order, style, start in ((1, "--", errors["flat"][0]), (2, ":", errors["gouraud"][0])):
        ax.loglog(
            n, start * (n[0] / n) ** order, style, color="#999999", linewidth=1, label=f"1/n{'²' if order == 2 else ''}"
        )
    ax.set_xticks(n, labels=[f"{v:g}" for v in n], minor=False)
    ax.set_xticks([], minor=True)
    ax.grid(color=GRID, linewidth=0.5, which="both")
    ax.legend(fontsize=8, facecolor=PAPER, edgecolor=GRID, labelcolor=INK)
    _labels(ax, "RMS error against the true sphere (§6.1–6.3)", "segments n (n/2 rings)", "RMS error")
    _save(figure, out)
    return {k: [round(v, 6) for v in values] for k, values in errors.items()}


def draw_residual(scene: Scene, out: Path, residuals: list | None = None) -> dict:
    """The radiosity solver's residual (unshot power over the power put in) against the shots, log
    scale: `residuals` as the render's solve reported them, or solved here."""
    if residuals is None:
        from ..radiosity.display import solution_of

        residuals = solution_of(scene).residuals
    figure, (ax,) = _canvas(4.6, 2.8)
    ax.semilogy(np.arange(len(residuals)), residuals, color="#f0c040", linewidth=1.2)
    ax.axhline(scene.radiosity.threshold, color="#999999", linestyle="--", linewidth=1, label="threshold")
    ax.grid(color=GRID, linewidth=0.5, which="both")
    ax.legend(fontsize=8, facecolor=PAPER, edgecolor=GRID, labelcolor=INK)
    _labels(ax, "progressive refinement (§6: radiosity)", "shots (largest unshot power first)", "unshot / emitted")
    _save(figure, out)
    return {"shots": len(residuals) - 1, "first": round(residuals[0], 6), "last": round(residuals[-1], 8)}


# Each plot from (figure, recipe path, {engine: EXR path}, {engine: render record}, output path):
# what it reads, it reads.
DRAWERS = {
    "scanline": lambda figure, recipe, exrs, records, out: draw_scanline(
        {engine: read_image(path) for engine, path in exrs.items()}, figure.row, out
    ),
    "uv_distortion": lambda figure, recipe, exrs, records, out: draw_uv_distortion(load_recipe(recipe), out),
    "tessellation": lambda figure, recipe, exrs, records, out: draw_tessellation(load_recipe(recipe), out),
    "residual": lambda figure, recipe, exrs, records, out: draw_residual(
        load_recipe(recipe), out, records.get("numpy", {}).get("residuals")
    ),
}


def draw_plot(figure: RecipeFigure, recipe: str, exrs: dict, records: dict, out: Path) -> dict:
    """The plot `figure` asks for, of the recipe at `recipe` whose renders are `exrs` ({engine: EXR
    path}) and `records` ({engine: the batch's record}), drawn to `out`; returns the plotted numbers."""
    return DRAWERS[figure.plot](figure, recipe, exrs, records, out)
