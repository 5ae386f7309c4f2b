"""The PNG's 8-bit sRGB codes: the tables float32 values are read from give the formula's codes."""

import numpy as np

from ombrage.pipeline.imageio import _srgb_byte_tables, display, srgb_bytes, srgb_encode

ONE = int(np.float32(1.0).view(np.int32))


def formula(x):
    """rint(255 · srgb_encode(x)), computed (the codes' definition)."""
    with np.errstate(invalid="ignore"):
        return np.rint(srgb_encode(x) * 255).astype(np.uint8)


def test_srgb_codes_by_hand():
    # linear 0.5 is 1.055 · 0.5^(1/2.4) − 0.055 = 0.7354 → 187.5…; 18 % grey 0.4614 → 117.7; the
    # linear segment's end 12.92 · 0.0031308 = 0.04045 → 10.3; clamped outside [0, 1]
    x = np.array([0.5, 0.18, 0.0031308, 0.0, 1.0, -0.25, 4.0, np.inf, -np.inf, -0.0], np.float32)
    assert srgb_bytes(x).tolist() == [188, 118, 10, 0, 255, 0, 255, 255, 0, 0]
    assert srgb_bytes(np.array([np.nan], np.float32)).tolist() == [0]


def test_every_float32_near_a_code_change_gets_the_formulas_code():
    # each code's first value, found by search in the formula itself, and 4096 float32 steps on
    # either side of it: every value where a table could be off by one
    assert _srgb_byte_tables() is not None  # the tables, not the formula, give the codes here
    codes = formula(np.arange(0, ONE + 1, 4096, dtype=np.int32).view(np.float32))
    near = np.flatnonzero(np.diff(codes.astype(int)))  # coarse steps where the code changes
    around = (near[:, None] * 4096 + np.arange(-4096, 8193)).ravel()
    x = np.unique(np.clip(around, 0, ONE)).astype(np.int32).view(np.float32)
    assert len(x) > 2_000_000
    assert np.array_equal(srgb_bytes(x), formula(x))


def test_float32_values_across_the_range_get_the_formulas_code():
    step = 331  # about 3.2M of the 1.07G float32 values in [0, 1], all exponents
    x = np.arange(0, ONE + 1, step, dtype=np.int32).view(np.float32)
    assert np.array_equal(srgb_bytes(x), formula(x))
    rng = np.random.default_rng(7)
    y = rng.uniform(-0.5, 1.5, 2_000_000).astype(np.float32)
    assert np.array_equal(srgb_bytes(y), formula(y))


def test_strided_float32_values_and_an_opaque_image_get_the_formulas_codes():
    rng = np.random.default_rng(3)
    rgba = rng.uniform(0.0, 1.2, (64, 48, 4)).astype(np.float32)
    assert np.array_equal(srgb_bytes(rgba[..., :3]), formula(rgba[..., :3]))  # a strided view
    rgba[..., 3] = 1.0
    encoded = display(rgba)
    assert np.array_equal(encoded[..., :3], formula(rgba[..., :3]))
    assert (encoded[..., 3] == 255).all()


def test_nan_gives_code_0_and_float64_values_are_computed():
    nan = np.array([np.nan, -np.nan], np.float32)
    assert srgb_bytes(nan).tolist() == [0, 0]
    x = np.array([0.5, 0.18, 2.0, -1.0, np.nan])
    assert srgb_bytes(x).tolist() == [188, 118, 255, 0, 0]


def test_display_divides_by_alpha_and_keeps_it_straight():
    # premultiplied (0.25, 0.09, 0, 0.5): straight (0.5, 0.18, 0) → codes 188, 118, 0, alpha 128
    rgba = np.array([[[0.25, 0.09, 0.0, 0.5], [0.0, 0.0, 0.0, 0.0]]], np.float32)
    assert display(rgba).tolist() == [[[188, 118, 0, 128], [0, 0, 0, 0]]]
