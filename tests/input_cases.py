"""Malformed (and odd but valid) inputs, each with the outcome a user gets: the rows of the table in
docs/input-errors.md. A case writes its files into a folder; `read` reads its input the way the
command line does (a mesh or an image through the recipe naming it) and returns the one-line error,
or None when the input is accepted."""

import struct
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "input-errors.md"


@dataclass
class Case:
    input: str  # the kind of file
    case: str  # what is wrong with it
    files: dict  # name -> bytes (or str), written into the case's folder
    outcome: str | None  # the one line after "ombrage: error: "; None: read (and rendered)
    read: str = "scene.toml"  # the file given to the reader: a recipe, a stage or a .blend

    @property
    def needs_bpy(self):
        return self.read.endswith(".blend")


def recipe(mesh="cube", texture=None):
    """A recipe of one object (a primitive or a mesh file), under a sun, textured if asked."""
    text = (
        f'[render]\nwidth = 32\nheight = 24\n[camera]\nposition = [0.0, -6.0, 2.0]\n[[lights]]\ntype = "sun"\n'
        f'direction = [0.3, 1.0, -0.5]\n[[objects]]\nmesh = "{mesh}"\nuv = "planar"\n'
    )
    if texture:
        text += f'[objects.material.textures.diffuse]\nimage = "{texture}"\n'
    return text


def ply_header(fmt, n_vertices=3, n_faces=1, vertex_type="float", extra=""):
    return (
        f"ply\nformat {fmt} 1.0\nelement vertex {n_vertices}\nproperty {vertex_type} x\nproperty float y\n"
        f"property float z\n{extra}element face {n_faces}\nproperty list uchar int vertex_indices\n"
        "end_header\n"
    )


TRIANGLE = np.array([[0, 0, 0], [1, 0, 0], [0, 0, 1]], float)


def ply_binary(order="<", n_vertices=3):
    fmt = "binary_little_endian" if order == "<" else "binary_big_endian"
    return (
        ply_header(fmt, n_vertices).encode()
        + TRIANGLE.astype(order + "f4").tobytes()
        + bytes([3])
        + np.array([0, 1, 2], order + "i4").tobytes()
    )


PLY_ASCII = ply_header("ascii") + "0 0 0\n1 0 0\n0 0 1\n3 0 1 2\n"
OBJ = "v 0 0 0\nv 1 0 0\nv 0 0 1\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n"


def png(width, height, pixels=None):
    """A greyscale PNG of `width` × `height` (zero pixels, compressed) with its header as given."""

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    rows = pixels if pixels is not None else b"".join(b"\0" + b"\0" * width for _ in range(min(height, 64)))
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0))
        + chunk(b"IDAT", zlib.compress(rows))
        + chunk(b"IEND", b"")
    )


GOOD_PNG = png(4, 4)


def exr(size=64, value=0.5):
    """A float RGBA EXR (OpenImageIO decodes it with threads of its own), one texel `value`."""
    import tempfile

    import OpenImageIO as oiio

    pixels = np.full((size, size, 4), 0.5, np.float32)
    pixels[2, 1, 0] = value
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "t.exr"
        assert oiio.ImageBuf(pixels).write(str(path))
        return path.read_bytes()


def stage(
    mesh="int[] faceVertexCounts = [4]\n        int[] faceVertexIndices = [0, 1, 2, 3]\n"
    "        point3f[] points = [(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)]\n",
    extra="",
):
    """A stage another tool wrote: a quad, seen from above, lit by a sun."""
    return (
        '#usda 1.0\n(\n    defaultPrim = "world"\n    upAxis = "Z"\n)\n\ndef Xform "world"\n{\n'
        f'    def Mesh "quad"\n    {{\n        {mesh}    }}\n'
        '    def DistantLight "sun"\n    {\n        float inputs:intensity = 1\n    }\n'
        '    def Camera "camera"\n    {\n        float focalLength = 50\n        float horizontalAperture = 36\n'
        "        float verticalAperture = 24\n        double3 xformOp:translate = (0, 0, 5)\n"
        '        uniform token[] xformOpOrder = ["xformOp:translate"]\n    }\n'
        f"{extra}}}\n"
    )


def _usdz(usda):
    """A .usdz package of a stage (built with usd-core where the cases are written)."""
    return ("usdz", usda)


QUAD_WITH = (
    "int[] faceVertexCounts = [{counts}]\n        int[] faceVertexIndices = [{indices}]\n"
    "        point3f[] points = [{points}]\n"
)
QUAD_POINTS = "(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)"
TEXTURED = """    def Material "red"
    {
        token outputs:surface.connect = </world/red/surface.outputs:surface>
        def Shader "surface"
        {
            uniform token info:id = "UsdPreviewSurface"
            color3f inputs:diffuseColor.connect = </world/red/tex.outputs:rgb>
            token outputs:surface
        }
        def Shader "tex"
        {
            uniform token info:id = "UsdUVTexture"
            asset inputs:file = @FILE@
            token inputs:wrapS = "WRAP"
            custom token ombrage:kind = "diffuse"
            float3 outputs:rgb
        }
    }
"""
BOUND = (
    "int[] faceVertexCounts = [4]\n        int[] faceVertexIndices = [0, 1, 2, 3]\n"
    f"        point3f[] points = [{QUAD_POINTS}]\n"
    '        rel material:binding = </world/red>\n        prepend apiSchemas = ["MaterialBindingAPI"]\n'
)


def textured_stage(file="tex.png", wrap="repeat"):
    return stage(
        BOUND.replace('        prepend apiSchemas = ["MaterialBindingAPI"]\n', ""),
        TEXTURED.replace("FILE", file).replace("WRAP", wrap),
    )


CASES = [
    # --- OBJ
    Case("OBJ", "valid: corners v/vt, texture coordinates", {"scene.toml": recipe("m.obj"), "m.obj": OBJ}, None),
    Case(
        "OBJ",
        "a texture-coordinate index out of range",
        {"scene.toml": recipe("m.obj"), "m.obj": OBJ.replace("3/3", "3/9")},
        "scene.toml: objects[0].mesh: m.obj: line 7: face refers to texture coordinate 9 (the file has 3)",
    ),
    Case(
        "OBJ",
        "a vertex index out of range (negative)",
        {"scene.toml": recipe("m.obj"), "m.obj": OBJ.replace("f 1/1", "f -4/1")},
        "scene.toml: objects[0].mesh: m.obj: line 7: face refers to vertex -4 (the file has 3 before it)",
    ),
    Case(
        "OBJ",
        "a NaN vertex",
        {"scene.toml": recipe("m.obj"), "m.obj": OBJ.replace("v 1 0 0", "v nan 0 0")},
        "scene.toml: objects[0].mesh: m.obj: line 2: 'v' 'nan 0 0' is not finite (or beyond ±1e+15)",
    ),
    Case(
        "OBJ",
        "a vertex with two numbers",
        {"scene.toml": recipe("m.obj"), "m.obj": OBJ.replace("v 1 0 0", "v 1 0")},
        "scene.toml: objects[0].mesh: m.obj: line 2: 'v' has 2 numbers (expected 3, 4 or 6)",
    ),
    Case(
        "OBJ",
        "a number that is not one",
        {"scene.toml": recipe("m.obj"), "m.obj": OBJ.replace("vt 1 0", "vt 1 O")},
        "scene.toml: objects[0].mesh: m.obj: line 5: 'vt' '1 O' is not numbers",
    ),
    Case(
        "OBJ",
        "a malformed corner",
        {"scene.toml": recipe("m.obj"), "m.obj": OBJ.replace("2/2", "2/2/2/2")},
        "scene.toml: objects[0].mesh: m.obj: line 7: malformed corner '2/2/2/2' (expected v, v/vt, v//vn or "
        "v/vt/vn, indices from 1 or negative)",
    ),
    Case(
        "OBJ",
        "a face of two corners",
        {"scene.toml": recipe("m.obj"), "m.obj": OBJ.replace(" 3/3", "")},
        "scene.toml: objects[0].mesh: m.obj: line 7: a face needs 3 corners (it has 2)",
    ),
    Case(
        "OBJ",
        "no faces",
        {"scene.toml": recipe("m.obj"), "m.obj": OBJ[: OBJ.index("f")]},
        "scene.toml: objects[0].mesh: m.obj: no vertices or no faces (an OBJ needs 'v' and 'f' lines)",
    ),
    Case(
        "OBJ",
        "not UTF-8 (a Latin-1 comment), CRLF line ends",
        {"scene.toml": recipe("m.obj"), "m.obj": b"# \xe9t\xe9\r\n" + OBJ.replace("\n", "\r\n").encode()},
        None,
    ),
    # --- PLY
    Case("PLY", "valid: ascii", {"scene.toml": recipe("m.ply"), "m.ply": PLY_ASCII}, None),
    Case("PLY", "valid: binary big endian", {"scene.toml": recipe("m.ply"), "m.ply": ply_binary(">")}, None),
    Case(
        "PLY",
        "binary, truncated inside the face list",
        {"scene.toml": recipe("m.ply"), "m.ply": ply_binary("<")[:-6]},
        "scene.toml: objects[0].mesh: m.ply: element 'face' row 0: the file ends inside it",
    ),
    Case(
        "PLY",
        "binary, the header claims 10¹² vertices",
        {"scene.toml": recipe("m.ply"), "m.ply": ply_binary("<").replace(b"vertex 3", b"vertex 1000000000000")},
        "scene.toml: objects[0].mesh: m.ply: element 'vertex': the header claims 1000000000000 rows of at least "
        "12 bytes, the file holds 49 bytes for them",
    ),
    Case(
        "PLY",
        "ascii, the header claims 10¹² faces",
        {"scene.toml": recipe("m.ply"), "m.ply": PLY_ASCII.replace("face 1", "face 1000000000000")},
        "scene.toml: objects[0].mesh: m.ply: element 'face': the header claims 1000000000000 rows, the file has "
        "2 lines for them",
    ),
    Case(
        "PLY",
        "a property of an unknown type",
        {"scene.toml": recipe("m.ply"), "m.ply": PLY_ASCII.replace("property float x", "property quaternion x")},
        "scene.toml: objects[0].mesh: m.ply: header line 4: unknown property type 'quaternion' (expected char, "
        "int8, uchar, uint8, short, int16, ushort, uint16, int, int32, uint, uint32, float, float32, double, "
        "float64)",
    ),
    Case(
        "PLY",
        "ascii, a short vertex line",
        {"scene.toml": recipe("m.ply"), "m.ply": PLY_ASCII.replace("1 0 0\n", "1 0\n")},
        "scene.toml: objects[0].mesh: m.ply: element 'vertex' row 1 (line 11): expected 3 values, got 2",
    ),
    Case(
        "PLY",
        "a face index out of range",
        {"scene.toml": recipe("m.ply"), "m.ply": PLY_ASCII.replace("3 0 1 2", "3 0 1 7")},
        "scene.toml: objects[0].mesh: m.ply: element 'face' row 0: vertex index 7 is not one of the 3 vertices",
    ),
    Case(
        "PLY",
        "an infinite vertex",
        {"scene.toml": recipe("m.ply"), "m.ply": PLY_ASCII.replace("1 0 0\n", "1 inf 0\n")},
        "scene.toml: objects[0].mesh: m.ply: element 'vertex' row 1: (x, y, z) = (1, inf, 0) is not finite (or "
        "beyond ±1e+15)",
    ),
    Case(
        "PLY",
        "no end_header",
        {"scene.toml": recipe("m.ply"), "m.ply": PLY_ASCII.replace("end_header", "end")},
        "scene.toml: objects[0].mesh: m.ply: no 'end_header' line",
    ),
    Case(
        "PLY",
        "not a PLY file",
        {"scene.toml": recipe("m.ply"), "m.ply": "solid cube\n"},
        "scene.toml: objects[0].mesh: m.ply: not a PLY file (the first line is not 'ply')",
    ),
    # --- images (a texture a recipe names)
    Case(
        "image",
        "valid: a PNG named .jpg (read by its content)",
        {"scene.toml": recipe(texture="t.jpg"), "t.jpg": GOOD_PNG},
        None,
    ),
    Case(
        "image",
        "a truncated PNG",
        {"scene.toml": recipe(texture="t.png"), "t.png": png(64, 64)[:60]},
        "scene.toml: objects[0].material.textures.diffuse.image: t.png: cannot read image: Read error: hit end of "
        "file in png reader / PNG read error: IDAT: Read error: hit end of file in png reader / PNG library error",
    ),
    Case(
        "image",
        "text named .png",
        {"scene.toml": recipe(texture="t.png"), "t.png": "not an image"},
        "scene.toml: objects[0].material.textures.diffuse.image: t.png: cannot read image: Not a PNG file",
    ),
    Case(
        "image",
        "a decompression bomb: 9000 × 9000 in 80 kB",
        {"scene.toml": recipe(texture="t.png"), "t.png": png(9000, 9000, b"\0" * 9001 * 9000)},
        "scene.toml: objects[0].material.textures.diffuse.image: t.png: the header claims 9000 × 9000 pixels, "
        "more than the 67,108,864 Ombrage reads",
    ),
    Case(
        "image",
        "an EXR with a NaN texel",
        {"scene.toml": recipe(texture="t.exr"), "t.exr": exr(value=np.nan)},
        "scene.toml: objects[0].material.textures.diffuse.image: t.exr: pixel (1, 2) channel 0 is nan (texels "
        "must be finite, within ±1e+15)",
    ),
    Case(
        "image",
        "missing",
        {"scene.toml": recipe(texture="t.png")},
        "scene.toml: objects[0].material.textures.diffuse.image: t.png: image file not found",
    ),
    # --- recipes and --set
    Case(
        "recipe",
        "TOML syntax error",
        {"scene.toml": "[render\nwidth = 3\n"},
        "scene.toml: TOML syntax error: Expected ']' at the end of a table declaration (at line 1, column 8)",
    ),
    Case(
        "recipe",
        "not UTF-8",
        {"scene.toml": b"# caf\xe9\n[render]\n"},
        "scene.toml: line 1: not UTF-8 text (byte 0xe9); TOML is UTF-8",
    ),
    Case(
        "recipe",
        "arrays nested 100 000 deep",
        {"scene.toml": "a = " + "[" * 100000 + "]" * 100000},
        "scene.toml: TOML nested too deeply (arrays or inline tables within each other)",
    ),
    Case(
        "recipe",
        "a huge value where a number belongs",
        {"scene.toml": 'camera.fov = "' + "w" * 100000 + '"'},
        "scene.toml: camera.fov: expected a number, got 'wwwwwwwwwwwwwwwwwwwwwwwwwww...wwwwwwwwwwwwwwwwwwwwwwwwwwww'",
    ),
    Case(
        "recipe",
        "a primitive of 10⁹ segments",
        {"scene.toml": recipe("uv_sphere") + "segments = 1000000000\n"},
        "scene.toml: objects[0].segments: must be in [3, 2048] (got 1000000000)",
    ),
    Case(
        "recipe",
        "an image 10⁶ pixels wide",
        {"scene.toml": recipe().replace("width = 32", "width = 1000000")},
        "scene.toml: render: width: must be at most 16384 (got 1000000)",
    ),
    Case(
        "recipe",
        "a light 10³⁰⁸ away (finite, but its square is not)",
        {"scene.toml": recipe().replace('type = "sun"', 'type = "point"\nposition = [0.0, 0.0, 1e308]')},
        "scene.toml: light 'light0': position: must be within ±1e+15 (got 1e+308)",
    ),
    Case(
        "recipe",
        "NaN light intensity",
        {"scene.toml": recipe().replace('type = "sun"', 'type = "sun"\nintensity = nan')},
        "scene.toml: light 'light0': intensity: must be finite (got NaN or infinity)",
    ),
    Case(
        "recipe",
        "a figure citing a section the course does not have",
        {"scene.toml": recipe() + '[figure]\nsection = "5.10"\n'},
        'scene.toml: figure.section: expected course sections such as "6.1", "9.7–9.8" or "5.5, 5.6" (numbers of '
        "the course), got '5.10'",
    ),
    Case(
        "recipe",
        "a figure without its section",
        {"scene.toml": recipe() + '[figure]\ncaption = "a sphere"\n'},
        'scene.toml: figure.section: missing (the course section the figure illustrates, e.g. "6.1")',
    ),
    Case(
        "recipe",
        "a figure asking for an unknown plot",
        {"scene.toml": recipe() + '[figure]\nsection = "6.1"\nplot = "pie"\n'},
        "scene.toml: figure.plot: expected one of scanline, uv_distortion, tessellation, residual, got 'pie'",
    ),
    Case(
        "--set",
        "a value that is not TOML",
        {"scene.toml": recipe()},
        "scene.toml: camera.fov: cannot read 'wide' as a TOML value",
        read="scene.toml --set camera.fov=wide",
    ),
    Case(
        "--set",
        "an entry past the end of an array",
        {"scene.toml": recipe()},
        "scene.toml: objects.3: no such entry (the array has 1)",
        read="scene.toml --set objects.3.shading=1",
    ),
    # --- USD
    Case(
        "USD",
        "valid: a stage another tool wrote (approximated, with a warning)",
        {"s.usda": stage()},
        None,
        read="s.usda",
    ),
    Case("USD", "valid: a .usdz package", {"s.usdz": _usdz(stage())}, None, read="s.usdz"),
    Case("USD", "valid: an EXR texture", {"s.usda": textured_stage(file="t.exr"), "t.exr": exr()}, None, read="s.usda"),
    Case(
        "USD",
        "valid: a .usdz package with its texture",
        {"s.usdz": _usdz(textured_stage(file="t.png")), "t.png": GOOD_PNG},
        None,
        read="s.usdz",
    ),
    Case(
        "USD",
        "a .usdz package whose texture is not an image",
        {"s.usdz": _usdz(textured_stage(file="t.png")), "t.png": b"not an image"},
        "s.usdz: material /world/red: s.usdz/0/t.png: cannot read image: Not a PNG file",
        read="s.usdz",
    ),
    Case(
        "USD",
        ".usda syntax error (a prim name without quotes)",
        {"s.usda": stage().replace('"quad"', "quad")},
        "s.usda: not a readable USD stage: line 9: Expected } at 'def Mesh quad' in </world>",
        read="s.usda",
    ),
    Case(
        "USD",
        "tuples nested 100 000 deep (usd-core's parser would overflow its stack)",
        {"s.usda": stage().replace("points = [", "points = " + "(" * 100000 + "[")},
        "s.usda: brackets nested 100004 deep (more than 10000, which usd-core's parser cannot take)",
        read="s.usda",
    ),
    Case(
        "USD",
        ".usdc of random bytes",
        {"s.usdc": np.random.default_rng(1).bytes(2048)},
        "s.usdc: not a readable USD stage: Sdf crate bootstrap section corrupt",
        read="s.usdc",
    ),
    Case(
        "USD",
        ".usdz that is not a zip",
        {"s.usdz": b"PK\x03\x04 not really"},
        "s.usdz: not a readable USD stage: Failed to open layer @s.usdz@",
        read="s.usdz",
    ),
    Case(
        "USD",
        "face-vertex counts and indices disagree",
        {"s.usda": stage(QUAD_WITH.format(counts="4, 3", indices="0, 1, 2, 3", points=QUAD_POINTS))},
        "s.usda: mesh /world/quad: faceVertexCounts add up to 7, faceVertexIndices has 4",
        read="s.usda",
    ),
    Case(
        "USD",
        "a face-vertex index out of range",
        {"s.usda": stage(QUAD_WITH.format(counts="4", indices="0, 1, 2, 9", points=QUAD_POINTS))},
        "s.usda: mesh /world/quad: faceVertexIndices[3] = 9 is not one of the 4 points",
        read="s.usda",
    ),
    Case(
        "USD",
        "a NaN point",
        {
            "s.usda": stage(
                QUAD_WITH.format(
                    counts="4", indices="0, 1, 2, 3", points=QUAD_POINTS.replace("(1, 1, 0)", "(nan, 1, 0)")
                )
            )
        },
        "s.usda: mesh /world/quad: points[2] is not finite",
        read="s.usda",
    ),
    Case(
        "USD",
        "a texture file missing",
        {"s.usda": textured_stage()},
        "s.usda: material /world/red: tex.png: image file not found",
        read="s.usda",
    ),
    Case(
        "USD",
        "an unknown wrap mode",
        {"s.usda": textured_stage(wrap="spiral"), "tex.png": GOOD_PNG},
        "s.usda: material /world/red: wrapS 'spiral' is not one of repeat, clamp, mirror, black",
        read="s.usda",
    ),
    # --- .blend (Blender opens it)
    Case(
        ".blend",
        "random bytes",
        {"s.blend": np.random.default_rng(2).bytes(4096)},
        "s.blend: not a .blend file (it does not start with BLENDER)",
        read="s.blend",
    ),
    Case(".blend", "empty", {"s.blend": b""}, "s.blend: not a .blend file (empty)", read="s.blend"),
    Case(
        ".blend",
        "truncated (a .blend header, then garbage)",
        {"s.blend": b"BLENDER-v405REND" + np.random.default_rng(3).bytes(4096)},
        "s.blend: Blender cannot open it: Missing DNA block (is it truncated?)",
        read="s.blend",
    ),
]


def write(case, folder):
    """Write the case's files into `folder`; a .usdz is packaged from its stage and the other files
    (which then exist only inside it)."""
    from pxr import Usd, UsdUtils

    folder = Path(folder)
    packages = {name: data[1] for name, data in case.files.items() if isinstance(data, tuple)}
    for name, data in case.files.items():
        if name not in packages:
            (folder / name).write_bytes(data.encode() if isinstance(data, str) else data)
    for name, usda in packages.items():
        source = folder / f"{Path(name).stem}.source.usda"
        source.write_text(usda)
        assert Usd.Stage.Open(str(source)) and UsdUtils.CreateNewUsdzPackage(str(source), str(folder / name))
        for packaged in [source, *(folder / n for n in case.files if n not in packages)]:
            packaged.unlink()


def table(cases=CASES):
    """The Markdown table of docs/input-errors.md."""
    rows = ["| input | case | outcome |", "|---|---|---|"]
    for c in cases:
        outcome = "exit 0, rendered" if c.outcome is None else f"exit 2: `{c.outcome.replace('|', '&#124;')}`"
        rows.append(f"| {c.input} | {c.case} | {outcome} |")
    return "\n".join(rows) + "\n"


if __name__ == "__main__":  # rewrite the table in docs/input-errors.md
    BEGIN, END = "<!-- cases: generated from tests/input_cases.py -->\n", "<!-- end of cases -->\n"
    text = DOC.read_text()
    DOC.write_text(text[: text.index(BEGIN) + len(BEGIN)] + table() + text[text.index(END) :])
