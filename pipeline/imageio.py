"""Image files through OpenImageIO: EXR scene-linear float RGBA (premultiplied, as Blender writes
it) and PNG 8-bit with the sRGB transfer of Blender's 'Standard' view (straight alpha)."""

import functools
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from .errors import InputError
from .files import replacing
from .quiet import c_output_silenced

MAX_PIXELS = 8192 * 8192  # the largest image read: 1 GiB as float RGBA


class ImageFileError(InputError, OSError):
    """An image file that cannot be read (an OSError too, as a missing file is)."""


PNG_FILTER_NONE = 0x08  # libpng's PNG_FILTER_NONE
SEARCH_STEPS = 64  # float32 steps searched on either side of each 8-bit code's estimated threshold


def srgb_encode(linear: ArrayLike) -> np.ndarray:
    """The sRGB transfer function (IEC 61966-2-1), clamped to [0, 1] as the 'Standard' view."""
    x = np.clip(linear, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)


def srgb_decode(encoded: ArrayLike) -> np.ndarray:
    """The inverse of the sRGB transfer function (IEC 61966-2-1): display values -> linear."""
    x = np.asarray(encoded, np.float32)
    return np.where(x <= 0.04045, x / 12.92, np.power((np.maximum(x, 0.0) + 0.055) / 1.055, 2.4)).astype(np.float32)


def _write(path, pixels, fmt, **attributes):
    """Pixels (H, W[, C]) straight to the file (no image buffer between: one conversion)."""
    import OpenImageIO as oiio

    pixels = np.require(pixels, requirements="CA")  # contiguous and aligned (Dask may hand over neither)
    height, width = pixels.shape[:2]
    spec = oiio.ImageSpec(width, height, pixels.shape[2] if pixels.ndim == 3 else 1, fmt)
    for name, value in attributes.items():
        spec.attribute(name, value)
    with replacing(path) as partial:
        out = oiio.ImageOutput.create(str(partial))
        written = out is not None and out.open(str(partial), spec) and out.write_image(pixels)
        if out is not None:
            written = out.close() and written
        if not written:
            raise OSError(f"{path}: cannot write image: {out.geterror() if out is not None else oiio.geterror()}")


def write_exr(path: Path | str, rgba: np.ndarray) -> None:
    _write(path, rgba.astype(np.float32, copy=False), "float", compression="zip")


def write_straight_tiff(path: Path | str, pixels: ArrayLike) -> None:
    """Float pixels whose colours are straight (not premultiplied by alpha) to a TIFF, which marks
    its alpha unassociated and keeps them as they are (an EXR's colours are premultiplied)."""
    _write(path, np.asarray(pixels, np.float32), "float", compression="zip", **{"oiio:UnassociatedAlpha": 1})


def srgb_bytes(linear: np.ndarray) -> np.ndarray:
    """8-bit sRGB codes rint(255 · srgb_encode(x)); float32 values read them from tables (the same
    codes in a third of the time), others compute them. NaN gives 0 (the quiet NaNs arithmetic
    makes; signalling ones next to +inf's bit pattern give 255)."""
    tables = _srgb_byte_tables() if linear.dtype == np.float32 else None
    if tables is None:
        with np.errstate(invalid="ignore"):  # NaN, cast to 0
            return np.rint(srgb_encode(linear) * 255).astype(np.uint8)
    base, split = tables
    bucket = np.right_shift(linear.view(np.uint32), 16)
    return base[bucket] + (linear >= split[bucket])


@functools.cache
def _srgb_byte_tables():
    """The codes of float32 values by the high 16 bits of their bit patterns (a bucket): the code
    of the bucket's least value, and the value where the next code begins inside it (NaN: none).
    Each code's threshold is the least float32 srgb_encode gives it, searched over the float32
    steps around srgb_decode's estimate. A bucket spans 2⁻⁷ of its values, less than one code's
    step anywhere, so none holds two thresholds. None (the codes computed) should this platform's
    float32 power not bear the search out: a threshold outside the steps searched, codes falling
    as values rise, two thresholds in a bucket."""
    code = np.arange(1, 256)
    steps = np.arange(-SEARCH_STEPS, SEARCH_STEPS + 1, dtype=np.int32)
    bits = srgb_decode((code - 0.5) / 255).view(np.int32)[:, None] + steps
    reached = np.rint(srgb_encode(bits.view(np.float32)) * 255) >= code[:, None]
    if reached[:, 0].any() or not reached[:, -1].all() or (reached[:, 1:] < reached[:, :-1]).any():
        return None
    threshold = bits[np.arange(len(code)), reached.argmax(1)].astype(np.int64)
    if (np.diff(threshold >> 16) <= 0).any():
        return None
    least = np.arange(1 << 16, dtype=np.int64) << 16  # each bucket's least bit pattern
    least[0x8000:] = -1  # negative values (the sign bit set): code 0
    base = np.searchsorted(threshold, least, side="right").astype(np.uint8)
    base[0x7F81:0x8000] = 0  # NaN
    split = np.full(1 << 16, np.nan, np.float32)
    inside = threshold > least[threshold >> 16]
    split[threshold[inside] >> 16] = threshold[inside].astype(np.int32).view(np.float32)
    return base, split


def display(rgba: np.ndarray) -> np.ndarray:
    """8-bit sRGB with straight alpha, as the PNG of a premultiplied scene-linear image."""
    rgb, alpha = rgba[..., :3], rgba[..., 3:4]
    if (alpha == 1).all():  # nothing to divide, and alpha 1 is code 255 in sRGB too: all four at once
        return srgb_bytes(rgba)
    rgb = np.divide(rgb, alpha, out=np.zeros_like(rgb), where=alpha > 0)
    encoded = np.empty(rgba.shape, np.uint8)
    encoded[..., :3] = srgb_bytes(rgb)
    encoded[..., 3:] = np.rint(np.clip(alpha, 0, 1) * 255)
    return encoded


def write_png(path: Path | str, rgba: np.ndarray) -> None:
    write_uint8(path, display(rgba))


def write_uint8(path: Path | str, pixels: np.ndarray) -> None:
    """An 8-bit image (already display-encoded) to PNG: zlib's fastest level and no row filters
    (a third of the time of the defaults, files about three times as large)."""
    # the values are straight already: without the hint the PNG writer would divide them by alpha again
    _write(
        path, pixels, "uint8", **{"png:compressionLevel": 1, "png:filter": PNG_FILTER_NONE, "oiio:UnassociatedAlpha": 1}
    )


def read_image(path: Path | str, straight: bool = False) -> np.ndarray:
    """(H, W, C) float32 pixels of an image file (its first subimage, at most 4 channels), row 0 at
    the top: colours premultiplied by alpha (as renders are), or with `straight` unassociated from it
    (as texels are), whichever the file stores. The header is checked first: an image of more than
    MAX_PIXELS pixels (a decompression bomb, or a corrupt header) is refused before any pixel is read."""
    import OpenImageIO as oiio

    hint = oiio.ImageSpec()
    hint.attribute("oiio:UnassociatedAlpha", int(straight))  # PNG, TIFF, TGA: their values as stored
    with c_output_silenced():  # libpng prints its errors too
        image = oiio.ImageInput.open(str(path), hint)
        if image is None:
            raise ImageFileError(f"{path}: cannot read image: {_reason(oiio.geterror)}")
        try:
            spec = image.spec()
            _check_size(path, spec)
            pixels = image.read_image(0, 0, 0, min(spec.nchannels, 4), oiio.FLOAT)
            if pixels is None or image.has_error:
                raise ImageFileError(f"{path}: cannot read image: {_reason(image.geterror)}")
        finally:
            image.close()
    pixels = pixels.reshape(spec.height, spec.width, -1)
    if straight and spec.alpha_channel >= 0 and not spec.get_int_attribute("oiio:UnassociatedAlpha", 0):
        _unassociate(pixels, spec.alpha_channel)  # a file of premultiplied colours (EXR)
    return pixels


def _unassociate(pixels, alpha_channel):
    """Divide the colour channels by alpha in place where alpha > 0 (straight colours)."""
    alpha = pixels[..., alpha_channel : alpha_channel + 1]
    colour = [c for c in range(pixels.shape[-1]) if c != alpha_channel]
    colours = pixels[..., colour]  # a copy (fancy indexing), divided and put back
    pixels[..., colour] = np.divide(colours, alpha, out=colours, where=alpha > 0)


def _check_size(path, spec):
    if spec.deep or spec.depth > 1:
        raise ImageFileError(f"{path}: a {'deep' if spec.deep else 'volume'} image cannot be a texture")
    if spec.width < 1 or spec.height < 1 or spec.nchannels < 1:
        raise ImageFileError(
            f"{path}: the header claims {spec.width} × {spec.height} pixels of {spec.nchannels} channels"
        )
    if spec.width * spec.height > MAX_PIXELS:
        raise ImageFileError(
            f"{path}: the header claims {spec.width} × {spec.height} pixels, more than the {MAX_PIXELS:,} Ombrage reads"
        )


def _reason(geterror):
    """OpenImageIO's error lines, repeated ones once, as one line."""
    try:
        errors = geterror()
    except UnicodeDecodeError:  # the message quotes bytes of the file that are not UTF-8
        return "a malformed file (OpenImageIO's message about it is not UTF-8 text)"
    return " / ".join(dict.fromkeys(line.strip() for line in errors.splitlines() if line.strip())) or "unknown error"
