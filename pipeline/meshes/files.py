"""OBJ and PLY readers. A face with more than three corners is one polygon (one facet when flat
shaded); normals in the file become the mesh's own per-corner normals; UVs are kept per corner."""

import re
from pathlib import Path

import numpy as np

from .polygons import from_polygons


class MeshFileError(ValueError):
    """A mesh file that cannot be read; the message names the file and the problem."""


def _floats(lines, n, path, what):
    try:
        values = np.array(" ".join(lines).split(), dtype=float)
        return values.reshape(len(lines), n)
    except ValueError:
        raise MeshFileError(f"{path}: malformed '{what}' line (expected {n} numbers)") from None


def read_obj(path):
    text = Path(path).read_text(errors="replace")
    v = _floats(re.findall(r"^v[ \t]+(\S+[ \t]+\S+[ \t]+\S+)", text, re.M), 3, path, "v")
    vn = _floats(re.findall(r"^vn[ \t]+(\S+[ \t]+\S+[ \t]+\S+)", text, re.M), 3, path, "vn")
    vt = _floats(re.findall(r"^vt[ \t]+(\S+[ \t]+\S+)", text, re.M), 2, path, "vt")
    faces = re.findall(r"^f[ \t]+(.+?)[ \t]*$", text, re.M)
    if not len(v) or not faces:
        raise MeshFileError(f"{path}: no vertices or no faces")
    counts = np.array([len(f.split()) for f in faces])
    if counts.min() < 3:
        raise MeshFileError(f"{path}: a face has fewer than 3 corners")
    # Every corner is v, v/vt, v//vn or v/vt/vn: pad each to three slots.
    try:
        parts = np.array([(c.split("/") + ["", ""])[:3] for c in " ".join(faces).split()])
        idx = np.where(parts == "", "0", parts).astype(np.int64)
    except ValueError:
        raise MeshFileError(f"{path}: malformed 'f' line") from None
    resolve = lambda i, n: np.where(i < 0, n + i, i - 1)  # OBJ indices are 1-based, negative relative
    corner_v = resolve(idx[:, 0], len(v))
    if corner_v.min() < 0 or corner_v.max() >= len(v):
        raise MeshFileError(f"{path}: face refers to a missing vertex")
    has = lambda col, arr: len(arr) and bool(np.all(idx[:, col] != 0))
    normals = vn[resolve(idx[:, 2], len(vn))] if has(2, vn) else None
    uvs = vt[resolve(idx[:, 1], len(vt))] if has(1, vt) else None
    return from_polygons(v, counts, corner_v, corner_normals=normals, corner_uvs=uvs)


_PLY_TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2", "int16": "i2",
              "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
              "float": "f4", "float32": "f4", "double": "f8", "float64": "f8"}


def _ply_header(data, path):
    end = data.find(b"end_header")
    if not data.startswith(b"ply") or end < 0:
        raise MeshFileError(f"{path}: not a PLY file")
    body = data[data.index(b"\n", end) + 1:]
    fmt, elements = None, []
    for line in data[:end].decode("ascii", "replace").splitlines():
        words = line.split()
        if words[:1] == ["format"]:
            fmt = words[1]
        elif words[:1] == ["element"]:
            elements.append((words[1], int(words[2]), []))
        elif words[:1] == ["property"]:
            elements[-1][2].append(words[1:])
    return fmt, elements, body


def _ply_faces_binary(body, count, prop, order):
    """Parse a binary face list; runs of faces with the same corner count are read at once."""
    count_t, index_t = np.dtype(order + _PLY_TYPES[prop[1]]), np.dtype(order + _PLY_TYPES[prop[2]])
    counts, corners, offset = [], [], 0
    while len(counts) < count:
        k = int(np.frombuffer(body, count_t, 1, offset)[0])
        rec = np.dtype([("n", count_t), ("i", index_t, (k,))])
        n_left = count - len(counts)
        run = np.frombuffer(body, rec, min(n_left, (len(body) - offset) // rec.itemsize), offset)
        same = np.flatnonzero(run["n"] != k)
        run = run[: same[0] if len(same) else len(run)]
        counts.extend([k] * len(run))
        corners.append(run["i"].reshape(-1))
        offset += len(run) * rec.itemsize
    return np.array(counts), np.concatenate(corners), offset


def read_ply(path):
    data = Path(path).read_bytes()
    fmt, elements, body = _ply_header(data, path)
    if fmt not in ("ascii", "binary_little_endian", "binary_big_endian"):
        raise MeshFileError(f"{path}: unsupported PLY format {fmt!r}")
    order = ">" if fmt == "binary_big_endian" else "<"
    tokens = body.split() if fmt == "ascii" else None
    vertex, counts, corners = None, None, None
    for name, count, props in elements:
        if name == "face":
            prop = next((p for p in props if p[0] == "list"), None)
            if prop is None:
                raise MeshFileError(f"{path}: face element has no vertex index list")
            if tokens is not None:
                counts, corners, tokens = _ply_faces_ascii(tokens, count, path)
            else:
                counts, corners, used = _ply_faces_binary(body, count, prop, order)
                body = body[used:]
        else:
            if any(p[0] == "list" for p in props):
                raise MeshFileError(f"{path}: list property in element {name!r} is not supported")
            dtype = np.dtype([(p[1], order + _PLY_TYPES[p[0]]) for p in props])
            if tokens is not None:
                n = count * len(props)
                table = np.array(tokens[:n], dtype=float).reshape(count, len(props))
                tokens = tokens[n:]
                rows = {p[1]: table[:, i] for i, p in enumerate(props)}
            else:
                arr = np.frombuffer(body, dtype, count)
                body = body[count * dtype.itemsize:]
                rows = {p[1]: arr[p[1]].astype(float) for p in props}
            if name == "vertex":
                vertex = rows
    if vertex is None or counts is None or not {"x", "y", "z"} <= set(vertex):
        raise MeshFileError(f"{path}: needs vertex x, y, z and a face element")
    col = lambda *names: np.stack([vertex[n] for n in names], 1)
    positions = col("x", "y", "z")
    if corners.min() < 0 or corners.max() >= len(positions):
        raise MeshFileError(f"{path}: face refers to a missing vertex")
    normals = col("nx", "ny", "nz")[corners] if {"nx", "ny", "nz"} <= set(vertex) else None
    uv_names = next((n for n in (("u", "v"), ("s", "t"), ("texture_u", "texture_v")) if set(n) <= set(vertex)), None)
    uvs = col(*uv_names)[corners] if uv_names else None
    return from_polygons(positions, counts, corners, corner_normals=normals, corner_uvs=uvs)


def _ply_faces_ascii(tokens, count, path):
    """ASCII face list: each record is its corner count then that many indices. Record starts
    depend on earlier counts, so runs of faces with equal counts are read at once, as in binary."""
    counts, corners, pos = [], [], 0
    try:
        while len(counts) < count:
            stride = int(tokens[pos]) + 1
            block = tokens[pos: pos + stride * (count - len(counts))]
            run = np.array(block[: len(block) // stride * stride], dtype=float).astype(np.int64)
            run = run.reshape(-1, stride)
            other = np.flatnonzero(run[:, 0] != stride - 1)
            run = run[: other[0] if len(other) else len(run)]
            counts.extend([stride - 1] * len(run))
            corners.append(run[:, 1:].reshape(-1))
            pos += run.size
    except (IndexError, ValueError):
        raise MeshFileError(f"{path}: truncated or malformed face list") from None
    return np.array(counts, np.int64), np.concatenate(corners) if corners else np.zeros(0, np.int64), tokens[pos:]


def read_mesh(path):
    suffix = Path(path).suffix.lower()
    if suffix == ".obj":
        return read_obj(path)
    if suffix == ".ply":
        return read_ply(path)
    raise MeshFileError(f"{path}: unknown mesh format {suffix!r} (expected .obj or .ply)")
