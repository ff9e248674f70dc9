"""Fixtures of the binding tests: the reference scene of tests/bindings/reference_render.c,
built through the binding, and that program's raw output."""
import os
from pathlib import Path

import numpy as np
import pytest

import lightgraph as lg

WIDTH, HEIGHT = 40, 24


@pytest.fixture(scope="session")
def context():
    with lg.Context() as ctx:
        yield ctx


@pytest.fixture(scope="session")
def reference_scene(context):
    """(scene, camera, msg) exactly as reference_render.c builds them."""
    volume = lg.Volume.procedural("cloud", resolution=32, context=context)
    light = lg.DistantLight(direction=(0.3, -1, 0.2), color=(1, 0.9, 0.8), intensity=3, context=context)
    scene = lg.Scene(volume, [light], context=context)
    camera = lg.Camera(position=(0, 0.3, 4), look_at=(0, 0, 0), fov=35, context=context)
    graph = lg.Graph(scene, iterations=3, seed=7, context=context)
    msg = lg.Msg.bake(graph, context=context)
    return scene, camera, msg


REFERENCE_RENDER = {"samples": 2, "seed": 5}


def lattice():
    """The 5^3 lookup points of reference_render.c, in its order (i fastest)."""
    k, j, i = np.meshgrid(np.arange(5), np.arange(5), np.arange(5), indexing="ij")
    return np.stack([-0.8 + 0.4 * i, -0.8 + 0.4 * j, -0.8 + 0.4 * k], axis=-1).reshape(-1, 3)


@pytest.fixture(scope="session")
def c_reference():
    """The C program's beauty, single, multiple and lattice samples."""
    path = os.environ.get("LG_BINDING_REFERENCE")
    if not path or not Path(path).is_file():
        pytest.fail("LG_BINDING_REFERENCE must name reference_render's output (run through ctest)")
    raw = np.fromfile(path, dtype="<f4")
    sizes = [HEIGHT * WIDTH * 4, HEIGHT * WIDTH * 3, HEIGHT * WIDTH * 3, 125 * 3]
    assert raw.size == sum(sizes)
    parts = np.split(raw, np.cumsum(sizes)[:-1])
    return {
        "beauty": parts[0].reshape(HEIGHT, WIDTH, 4),
        "single": parts[1].reshape(HEIGHT, WIDTH, 3),
        "multiple": parts[2].reshape(HEIGHT, WIDTH, 3),
        "samples": parts[3].reshape(125, 3),
    }


@pytest.fixture()
def tmp(tmp_path):
    return tmp_path


def data_file(name):
    path = Path(os.environ.get("LG_TEST_DATA", Path(__file__).resolve().parents[3] / ".." / "shared" / "data")) / name
    if not path.is_file():
        pytest.fail(f"missing shared test volume {path}")
    return path
