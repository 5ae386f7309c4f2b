"""Shared helpers: small scenes built directly in the scene model."""

import numpy as np
import pytest

from ombrage.pipeline import scene as S
from ombrage.pipeline.recipe import look_at


def translate(x=0.0, y=0.0, z=0.0):
    m = np.eye(4)
    m[:3, 3] = x, y, z
    return m


def make_scene(objects, lights=(), width=64, height=48, camera=None, ambient=0.0, background=(0, 0, 0), **render):
    camera = camera or S.Camera(matrix=look_at(np.array([0.0, -6.0, 0.0]), np.zeros(3), np.array([0.0, 0, 1])))
    return S.Scene(render=S.RenderSettings(width, height, np.array(background, float), **render), camera=camera,
                   ambient=S.Ambient(intensity=ambient), lights=list(lights), objects=list(objects))


def emissive(color, alpha=1.0):
    """A material showing exactly `color` (emission only)."""
    return S.Material(model="ambient", terms=S.Terms(True, False, False, False),
                      emission=np.array(color, float), alpha=alpha)


@pytest.fixture
def scene_factory():
    return make_scene


def pytest_terminal_summary(terminalreporter):
    """Print the measured agreement of the engines (the bpy tests record it)."""
    helpers = __import__("sys").modules.get("blender_helpers")
    if helpers is None or not helpers.RESULTS:
        return
    write = terminalreporter.write_line
    write("")
    write(f"{'scene':34} {'engines':16} {'worst /255':>10} {'at':>10} {'over 2/255':>11} {'mask diff':>10}")
    for name, pair, m in helpers.RESULTS:
        write(f"{name:34} {pair[:16]:16} {m['worst']:10.2f} {str(m['at']):>10} {m['over']:11.5%} {m['mask']:10.5%}")


def pytest_unconfigure(config):
    """bpy 4.5's module can hang at interpreter exit after a render; leave without its teardown."""
    bpy = __import__("sys").modules.get("bpy")
    if bpy is not None and bpy.app.version < (5, 0, 0):
        import os
        import sys

        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(getattr(config, "_ombrage_status", 0))


def pytest_sessionfinish(session, exitstatus):
    session.config._ombrage_status = int(exitstatus)
