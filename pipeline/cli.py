"""The `ombrage` command line. Exit status: 0 ok, 2 bad input (one line, no traceback)."""

import argparse
import sys
import warnings
from pathlib import Path

from .imageio import write_exr, write_png
from .raster import render
from .recipe import RecipeError, load_recipe

EXIT_OK, EXIT_BAD_INPUT = 0, 2


def _size(text):
    try:
        w, h = (int(x) for x in text.lower().split("x"))
        if w > 0 and h > 0:
            return w, h
    except ValueError:
        pass
    raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT, got {text!r}")


ENGINES = ("numpy", "cycles", "eevee")


def _blender_scene(path, model, blend):
    """The Blender scene of a recipe (built) or a .blend file (opened); saved to `blend` if asked."""
    import bpy

    from .blender import build, properties

    if Path(path).suffix == ".blend":
        bpy.ops.wm.open_mainfile(filepath=str(path))
        properties.register()
    else:
        bpy.ops.wm.read_factory_settings(use_empty=True)
        build.build_scene(model)
    if blend:
        Path(blend).parent.mkdir(parents=True, exist_ok=True)
        bpy.ops.wm.save_as_mainfile(filepath=str(Path(blend).resolve()))
    return bpy.context.scene


def _render(engine, model, bscene, exr):
    """One engine's image, with its EXR at `exr`: NumPy straight from a recipe, otherwise a render
    of the Blender scene (which Blender writes there itself)."""
    if engine == "numpy" and model is not None:
        image = render(model)
        write_exr(exr, image)
        return image
    from .blender.render import render_image

    return render_image(bscene, engine, exr)


def render_command(args):
    out = Path(args.out)
    if args.blend and len(args.scenes) > 1:
        raise RecipeError("--blend: give one scene to save")
    for path in args.scenes:
        is_blend = Path(path).suffix == ".blend"
        if is_blend and not Path(path).is_file():
            raise RecipeError(f"{path}: no such .blend file")
        model = None if is_blend else load_recipe(path, size=args.size)
        needs_blender = is_blend or args.blend or any(e != "numpy" for e in args.engine)
        bscene = _blender_scene(path, model, args.blend) if needs_blender else None
        if is_blend and args.size:
            bscene.render.resolution_x, bscene.render.resolution_y = args.size
            bscene.render.resolution_percentage = 100
        for engine in args.engine:
            stem = out / f"{Path(path).stem}.{engine}"
            image = _render(engine, model, bscene, f"{stem}.exr")
            write_png(f"{stem}.png", image)
            print(f"{path}: {engine} -> {stem}.exr, {stem}.png")
    return EXIT_OK


def preview_command(args):
    from .texture.preview import preview
    from .texture.texture import MIN_FILTERS
    from .texture.wrap import WRAP_MODES

    for value, allowed, what in ((args.filter, MIN_FILTERS, "--filter"), (args.wrap, WRAP_MODES, "--wrap")):
        for v in value:
            if v not in allowed:
                raise RecipeError(f"{what}: {v!r} is not one of {', '.join(allowed)}")
    image = preview(tuple(args.filter), tuple(args.wrap), args.size, show_levels=args.levels)
    path = Path(args.out) / ("mip-levels.png" if args.levels else "mip-wrap-preview.png")
    write_png(path, image)
    print(f"preview -> {path}")
    return EXIT_OK


def parser():
    p = argparse.ArgumentParser(prog="ombrage", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("render", help="render scene recipes or .blend files to EXR (scene-linear) and PNG (sRGB)",
                       description="Render each scene with each engine into OUT/<scene>.<engine>.exr/.png. Cycles "
                                   "and EEVEE render the recipe built as a Blender scene, with one sample at each "
                                   "pixel centre (comparable with NumPy pixel by pixel).")
    r.add_argument("scenes", nargs="+", metavar="SCENE", help="a recipe (.toml) or a .blend file")
    r.add_argument("--engine", action="append", choices=ENGINES, help="engine (repeatable; default numpy)")
    r.add_argument("--blend", metavar="OUT.blend", help="save the Blender scene built from the recipe")
    r.add_argument("--out", default="out", help="output folder (default: out)")
    r.add_argument("--size", type=_size, help="override the recipe's size, e.g. 640x480")
    r.set_defaults(func=render_command)
    v = sub.add_parser("preview", help="the MIP / wrap preview: every filter and wrap mode side by side",
                       description="A checker plane receding to the horizon above a tilted quad with UVs from −1 to 2, "
                                   "one column per (filter, wrap mode), rendered by the NumPy engine.")
    v.add_argument("--filter", action="append", help="minification filter (repeatable; default nearest and "
                                                     "linear_mipmap_linear)")
    v.add_argument("--wrap", action="append", help="wrap mode (repeatable; default all three)")
    v.add_argument("--size", type=int, default=256, help="tile width in pixels (default 256)")
    v.add_argument("--levels", action="store_true", help="tint the plane by the MIP level each pixel reads")
    v.add_argument("--out", default="out", help="output folder (default: out)")
    v.set_defaults(func=preview_command)
    return p


def main(argv=None):
    from .meshes.files import MeshFileError
    from .platform import keep_freed_memory
    from .scene import SceneError

    args = parser().parse_args(argv)
    keep_freed_memory()
    warnings.formatwarning = lambda message, *_: f"ombrage: warning: {message}\n"
    if args.command == "render" and args.engine is None:
        args.engine = ["numpy"]
    if args.command == "preview":
        args.filter = args.filter or ["nearest", "linear_mipmap_linear"]
        args.wrap = args.wrap or ["repeat", "clamp_to_edge", "mirrored_repeat"]
    try:
        return args.func(args)
    except (RecipeError, SceneError, MeshFileError, OSError) as e:
        print(f"ombrage: error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
