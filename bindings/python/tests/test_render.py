"""Rendering through the binding equals the C API's result bit for bit, for any tiling and from
several Python threads at once."""
import threading
import time

import numpy as np
import pytest

import lightgraph as lg
from conftest import HEIGHT, REFERENCE_RENDER, WIDTH, lattice


def render_reference(context, scene, camera, msg, **overrides):
    return lg.render(scene, camera, WIDTH, HEIGHT, aovs=("beauty", "single", "multiple"), msg=msg,
                     context=context, **{**REFERENCE_RENDER, **overrides})


def test_frame_is_bit_identical_to_the_c_api(context, reference_scene, c_reference):
    images = render_reference(context, *reference_scene)
    for name in ("beauty", "single", "multiple"):
        assert images[name].tobytes() == c_reference[name].tobytes(), name
    assert images["multiple"].mean() > 0  # the comparison is not between two empty images


def test_msg_lookup_is_bit_identical_to_the_c_api(reference_scene, c_reference):
    _, _, msg = reference_scene
    samples = msg.sample(lattice())
    assert samples.tobytes() == c_reference["samples"].tobytes()
    assert samples.max() > 0


def test_tiles_written_into_views_of_a_frame_equal_the_whole_frame(context, reference_scene, c_reference):
    scene, camera, msg = reference_scene
    frame = lg.allocate(WIDTH, HEIGHT, ("beauty", "multiple"))
    tiles = [(x, y) for y in range(0, HEIGHT, 7) for x in range(0, WIDTH, 9)]
    for x0, y0 in reversed(tiles):  # any order
        views = {name: image[y0:y0 + 7, x0:x0 + 9] for name, image in frame.items()}
        lg.render_tile(scene, camera, WIDTH, HEIGHT, x0, y0, views, msg=msg, context=context, **REFERENCE_RENDER)
    assert frame["beauty"].tobytes() == c_reference["beauty"].tobytes()
    assert frame["multiple"].tobytes() == c_reference["multiple"].tobytes()


def test_aov_buffers_may_have_padded_pixels(context, reference_scene, c_reference):
    scene, camera, msg = reference_scene
    padded = np.full((HEIGHT, WIDTH, 5), -1, dtype=np.float32)
    lg.render_tile(scene, camera, WIDTH, HEIGHT, 0, 0, {"single": padded}, msg=msg, context=context,
                   **REFERENCE_RENDER)
    assert padded[..., :3].tobytes() == np.ascontiguousarray(c_reference["single"]).tobytes()
    assert (padded[..., 3:] == -1).all()  # nothing written past the AOV's channels


def test_threads_rendering_tiles_of_one_scene_get_the_serial_result(context, reference_scene, c_reference):
    scene, camera, msg = reference_scene
    frame = lg.allocate(WIDTH, HEIGHT, ("beauty",))["beauty"]
    rows = list(range(HEIGHT))
    errors = []

    def worker(start):
        try:
            for y in rows[start::4]:
                lg.render_tile(scene, camera, WIDTH, HEIGHT, 0, y, {"beauty": frame[y:y + 1]}, msg=msg,
                               context=context, **REFERENCE_RENDER)
        except Exception as error:  # pragma: no cover - reported below
            errors.append(error)

    threads = [threading.Thread(target=worker, args=(start,)) for start in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert not errors
    assert frame.tobytes() == c_reference["beauty"].tobytes()


def test_threads_sampling_one_msg_get_the_serial_result(reference_scene):
    _, _, msg = reference_scene
    points = np.random.default_rng(3).uniform(-1, 1, size=(20000, 3)).astype(np.float32)
    serial = msg.sample(points, "emission")
    results = [None] * 4

    def worker(index):
        results[index] = msg.sample(points, "emission")

    threads = [threading.Thread(target=worker, args=(i,)) for i in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    for result in results:
        assert result.tobytes() == serial.tobytes()


def test_the_gil_is_released_while_a_frame_renders(context, reference_scene):
    scene, camera, msg = reference_scene
    done = threading.Event()
    ticks = 0

    def render():
        lg.render(scene, camera, 240, 144, msg=msg, context=context, samples=4)
        done.set()

    thread = threading.Thread(target=render)
    thread.start()
    while not done.is_set():  # with the GIL held by the render, this loop could not run
        ticks += 1
        time.sleep(0.001)
    thread.join()
    assert ticks >= 5


def test_check_image_path_refuses_what_write_image_would_and_writes_nothing(context, tmp):
    lg.check_image_path(tmp / "ok.exr", context=context)
    assert not (tmp / "ok.exr").exists()
    with pytest.raises(lg.LightGraphIOError, match="does not exist"):
        lg.check_image_path(tmp / "missing" / "x.exr", context=context)
    with pytest.raises(lg.InvalidArgumentError, match="'.xyz'"):
        lg.check_image_path(tmp / "x.xyz", context=context)


def test_write_image_round_trips_through_openexr(context, reference_scene, tmp):
    OpenEXR = pytest.importorskip("OpenEXR", reason="the OpenEXR package (extra 'test') reads the file back")

    images = render_reference(context, *reference_scene)
    path = tmp / "frame.exr"
    lg.write_image(path, images, context=context)
    with OpenEXR.File(str(path)) as exr:
        channels = exr.channels()
        assert np.array_equal(channels["single"].pixels, images["single"])
        assert np.array_equal(channels["multiple"].pixels, images["multiple"])
        assert np.array_equal(channels["RGBA"].pixels, images["beauty"])
    preview = tmp / "frame.png"
    lg.write_image(preview, {"beauty": images["beauty"]}, context=context, exposure=1)
    assert preview.stat().st_size > 100


def test_light_caches_written_and_read_render_the_same_frame(context, reference_scene, tmp):
    scene, camera, msg = reference_scene
    path = tmp / "caches.vdb"
    scene.write_light_caches(path, context=context, **REFERENCE_RENDER)
    volume, light = scene.volume, scene.lights[0]
    fresh = lg.Scene(volume, [light], context=context)
    fresh.read_light_caches(path, context=context)
    a = render_reference(context, scene, camera, msg)
    b = render_reference(context, fresh, camera, msg)
    assert a["beauty"].tobytes() == b["beauty"].tobytes()
    other = lg.Scene(volume, [light], density_scale=2.0, context=context)
    with pytest.raises(lg.InvalidArgumentError, match="shadow medium"):
        other.read_light_caches(path, context=context)
