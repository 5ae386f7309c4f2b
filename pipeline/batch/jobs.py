"""One render of a batch and the hash that tells whether its outputs are up to date: the
resolved recipe (overrides applied, files it names included by content), the engine, the size
and the Ombrage version."""

import hashlib
import json
from collections.abc import Iterable
from dataclasses import dataclass
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

from ..recipe import RecipeError, read_recipe
from ..scene import ENGINES


def ombrage_version() -> str:
    """The package version and a digest of the pipeline's code (a changed renderer re-renders)."""
    code = hashlib.sha1()
    for source in sorted(Path(__file__).parents[1].rglob("*.py")):
        code.update(source.read_bytes())
    try:
        release = version("ombrage")
    except PackageNotFoundError:
        release = "unreleased"
    return f"{release}+{code.hexdigest()[:12]}"


def check_engines(engines: Iterable[str], where: str = "--engines") -> None:
    for engine in engines:
        if engine not in ENGINES:
            raise RecipeError(f"{where}: unknown engine {engine!r} (expected {', '.join(ENGINES)})")


@dataclass(frozen=True, eq=False)  # identity: override values may be lists
class Job:
    recipe: str  # absolute path of the scene recipe
    engine: str
    name: str  # output stem: <name>.<engine>.exr / .png / .json
    overrides: tuple = ()  # ((dotted key, value), ...), as `--set` gives them
    size: tuple | None = None  # (width, height) overriding [render]
    log_dir: str | None = None  # a local worker's Blender output goes there, not to the terminal

    @property
    def stem(self) -> str:
        return f"{self.name}.{self.engine}"

    @property
    def scene(self) -> tuple:
        """What the job renders, the engine aside: its recipe, overrides and size."""
        return self.recipe, repr(self.overrides), self.size


def _files(data, base):
    """Digest of every file a string value of the recipe names (images, meshes)."""
    digest = hashlib.sha1()
    stack = [data]
    while stack:
        value = stack.pop()
        if isinstance(value, dict):
            stack.extend(value[k] for k in sorted(value))
        elif isinstance(value, list):
            stack.extend(value)
        elif isinstance(value, str) and _is_file(base / value):
            digest.update(value.encode() + (base / value).read_bytes())
    return digest.hexdigest()


def _is_file(path):
    """Whether a recipe's string names a file (a caption longer than a file name can be is not one)."""
    try:
        return path.is_file()
    except OSError:  # ENAMETOOLONG
        return False


def job_hash(job: Job, release: str) -> str:
    data = read_recipe(job.recipe, job.overrides)
    text = json.dumps(
        {
            "recipe": data,
            "files": _files(data, Path(job.recipe).parent),
            "engine": job.engine,
            "size": job.size,
            "ombrage": release,
        },
        sort_keys=True,
        default=str,
    )
    return hashlib.sha256(text.encode()).hexdigest()
