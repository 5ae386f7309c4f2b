"""The `ombrage` command line. Exit status: 0 ok, 2 bad input (one line, no traceback)."""

import argparse
import sys
from pathlib import Path

EXIT_OK, EXIT_BAD_INPUT = 0, 2


def _size(text):
    try:
        w, h = (int(x) for x in text.lower().split("x"))
        if w > 0 and h > 0:
            return w, h
    except ValueError:
        pass
    raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT, got {text!r}")


def render_command(args):
    from .imageio import write_exr, write_png
    from .raster import render
    from .recipe import load_recipe

    out = Path(args.out)
    for path in args.scenes:
        scene = load_recipe(path, size=args.size)
        for engine in args.engine:
            image = render(scene)
            stem = out / f"{Path(path).stem}.{engine}"
            write_exr(f"{stem}.exr", image)
            write_png(f"{stem}.png", image)
            print(f"{path}: {engine} -> {stem}.exr, {stem}.png")
    return EXIT_OK


def parser():
    p = argparse.ArgumentParser(prog="ombrage", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("render", help="render scene recipes to EXR (scene-linear) and PNG (sRGB)")
    r.add_argument("scenes", nargs="+", metavar="SCENE.toml")
    r.add_argument("--engine", action="append", choices=["numpy"], help="engine (repeatable; default numpy)")
    r.add_argument("--out", default="out", help="output folder (default: out)")
    r.add_argument("--size", type=_size, help="override the recipe's size, e.g. 640x480")
    r.set_defaults(func=render_command)
    return p


def main(argv=None):
    from .meshes.files import MeshFileError
    from .recipe import RecipeError
    from .platform import keep_freed_memory
    from .scene import SceneError

    args = parser().parse_args(argv)
    keep_freed_memory()
    if getattr(args, "engine", None) is None:
        args.engine = ["numpy"]
    try:
        return args.func(args)
    except (RecipeError, SceneError, MeshFileError, OSError) as e:
        print(f"ombrage: error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
