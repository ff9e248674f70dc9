"""Fixtures of the binding tests: the reference scene of tests/bindings/reference_render.c,
built through the binding, and that program's raw output."""
import os
import shutil
import subprocess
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


TREE = Path(__file__).resolve().parents[3]


def loaded_library():
    """The liblightgraph this process loaded through the binding (a wheel's, a build tree's)."""
    import lightgraph._ffi  # noqa: F401  (loads the library)

    maps = Path("/proc/self/maps").read_text().splitlines()
    paths = {line.split()[-1] for line in maps if "liblightgraph.so" in line}
    assert len(paths) == 1, paths
    return Path(paths.pop())


def build_c_reference(directory):
    """reference_render.c compiled against the library the binding loaded, and run: what ctest
    gives as LG_BINDING_REFERENCE when the tests run outside it (`pytest` after a pip install)."""
    source, include = TREE / "tests" / "bindings" / "reference_render.c", TREE / "include"
    compiler = shutil.which(os.environ.get("CC", "cc"))
    if not source.is_file() or compiler is None:
        pytest.skip("the C reference needs LG_BINDING_REFERENCE (ctest), or the source tree and a C compiler")
    library = loaded_library()
    program, output = directory / "reference_render", directory / "binding_reference.bin"
    subprocess.run([compiler, "-std=c99", "-O1", f"-I{include}", str(source), str(library), "-o", str(program),
                    f"-Wl,-rpath,{library.parent}"], check=True)
    subprocess.run([str(program), str(output)], check=True, capture_output=True)
    return output


@pytest.fixture(scope="session")
def c_reference(tmp_path_factory):
    """The C program's beauty, single, multiple and lattice samples."""
    path = os.environ.get("LG_BINDING_REFERENCE")
    if path and not Path(path).is_file():
        pytest.fail(f"LG_BINDING_REFERENCE={path}: no such file")
    if not path:
        path = build_c_reference(tmp_path_factory.mktemp("c_reference"))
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
