"""A recipe's `[figure]` table: the course section(s) it illustrates, its caption and its plot.

`section` names one section ("6.1"), a range ("9.7–9.8", en dash or hyphen) or a list ("5.5, 5.6"),
each a number of the course's (course.SECTIONS). `plot` adds a chart beside the renders (PLOTS)."""

import re
from dataclasses import dataclass

from .course import SECTIONS

# drawn by plots.DRAWERS; docs/recipes.md says what each shows
PLOTS = ("scanline", "uv_distortion", "tessellation", "residual")
_PARTS = re.compile(r"\s*(?:,|–|-)\s*")


def section_numbers(text: str) -> list[str] | None:
    """The section numbers `text` names, in its order (a range gives its two ends), or None when
    a part is not a section of the course."""
    parts = _PARTS.split(text.strip())
    return parts if text.strip() and all(p in SECTIONS for p in parts) else None


def section_rule(value: object) -> tuple:
    """The recipe rule of `figure.section` (recipe.SCHEMA's convention: ok, expected, converted)."""
    ok = isinstance(value, str) and section_numbers(value) is not None
    return ok, 'course sections such as "6.1", "9.7–9.8" or "5.5, 5.6" (numbers of the course)', value


def plot_rule(value: object) -> tuple:
    """The recipe rule of `figure.plot`: one of PLOTS."""
    ok = isinstance(value, str) and value in PLOTS
    return ok, f"one of {', '.join(PLOTS)}", value


def fraction_rule(value: object) -> tuple:
    """The recipe rule of `figure.row`: a number from 0 to 1."""
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and 0 <= value <= 1
    return ok, "a number from 0 to 1", float(value) if ok else None


@dataclass(frozen=True)
class Figure:
    section: str  # as written: "9.7–9.8"
    caption: str = ""
    plot: str | None = None  # one of PLOTS
    row: float = 0.5  # scanline plot: the row's height from the top of the image, 0–1

    @property
    def numbers(self) -> list[str]:
        return section_numbers(self.section)

    @property
    def title(self) -> str:
        """The heading the report shows, e.g. §9.7–9.8 Magnification vs. Minification · Aliasing et MIP-Mapping."""
        return f"§{self.section} " + " · ".join(SECTIONS[n] for n in self.numbers)


def figure_of(data: dict) -> Figure | None:
    """The checked recipe data's figure, or None when it has no `[figure]` table."""
    return Figure(**data["figure"]) if "figure" in data else None
