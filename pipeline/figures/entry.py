"""A scene's figure in a comparison: its course section and caption, and its plot drawn beside
the renders (images/<scene>.plot.png), for metrics.json and the report."""

from pathlib import Path

from .figure import figure_of


def figure_entry(entry: dict, data: dict, images: Path) -> dict | None:
    """{"section", "title", "caption", "plot"} of a scene entry whose recipe data has a `[figure]`
    (None otherwise); the plot ({"kind", "png", "data"}) when it asks for one and, for a plot of
    the renders, at least one engine rendered."""
    figure = figure_of(data)
    if figure is None:
        return None
    out = {"section": figure.section, "title": figure.title, "caption": figure.caption, "plot": None}
    records = {e: r for e, r in entry["engines"].items() if not r["error"]}
    exrs = {e: images / f"{entry['scene']}.{e}.exr" for e in records}
    if figure.plot and (exrs or figure.plot != "scanline"):
        from .plots import draw_plot  # matplotlib, only for the figures that plot

        rel = f"images/{entry['scene']}.plot.png"
        out["plot"] = {
            "kind": figure.plot,
            "png": rel,
            "data": draw_plot(figure, entry["recipe"], exrs, records, images.parent / rel),
        }
    return out
