"""lightgraph.farm on a LocalCluster of two worker processes on loopback: a tiled frame and a
split bake are bit-identical to the local results, a worker killed mid-frame costs nothing but
time, and a three-frame sequence bakes one MSG and reuses it."""
import pickle

import numpy as np
import pytest

import lightgraph as lg
from conftest import data_file

distributed = pytest.importorskip("distributed", reason="lightgraph.farm runs on Dask's distributed (extra 'farm')")
farm = pytest.importorskip("lightgraph.farm")


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                       dashboard_address=None, silence_logs=40)
    with distributed.Client(cluster) as c:
        yield c
    cluster.close()


@pytest.fixture(scope="module")
def cloud():
    volume = lg.Volume.procedural("cloud", resolution=32)
    scene = lg.Scene(volume, [lg.DistantLight(direction=(0.3, -1, 0.2), color=(1, 0.9, 0.8), intensity=3)])
    camera = lg.Camera(position=(0, 0.3, 4), look_at=(0, 0, 0), fov=35)
    return scene, camera


def test_objects_pickle_as_how_they_were_made(cloud):
    scene, camera = cloud
    again = pickle.loads(pickle.dumps(scene))
    assert again.volume.active_voxels == scene.volume.active_voxels
    assert [l.params for l in again.lights] == [l.params for l in scene.lights]
    dense = lg.Volume.from_dense(np.ones((3, 4, 5), dtype=np.float32), 0.1)
    assert pickle.loads(pickle.dumps(dense)).bounds == dense.bounds
    opened = lg.Volume.open(data_file("plume_f050.vdb"))
    assert pickle.loads(pickle.dumps(opened)).active_voxels == opened.active_voxels
    a = lg.render(scene, camera, 16, 12, samples=1)["beauty"]
    b = lg.render(again, pickle.loads(pickle.dumps(camera)), 16, 12, samples=1)["beauty"]
    assert a.tobytes() == b.tobytes()


def test_split_bake_pieces_equal_the_whole_bake_locally(cloud):
    scene, camera = cloud
    whole = lg.Msg.bake(lg.Graph(scene, iterations=5, seed=3))
    pieces = []
    for first, count in farm.split(5, 3):
        part = lg.Msg.bake(lg.Graph(scene, iterations=count, first_iteration=first, seed=3))
        pieces += [part.iteration_vertices(i) for i in range(count)]
    merged = lg.Msg.from_vertices(scene, pieces)
    for i in range(5):
        for a, b in zip(whole.iteration_vertices(i), pieces[i]):
            assert a.tobytes() == b.tobytes()
    points = np.random.default_rng(0).uniform(-1, 1, (2000, 3)).astype(np.float32)
    assert merged.sample(points, "raw").tobytes() == whole.sample(points, "raw").tobytes()
    assert merged.sample(points).max() > 0
    with pytest.raises(lg.InvalidArgumentError):
        lg.Msg.from_vertices(scene, [])
    with pytest.raises(lg.InvalidArgumentError, match="non-finite|negative"):
        lg.Msg.from_vertices(scene, [(np.zeros((1, 3)), np.full((1, 3), -1.0, np.float32))])


def test_a_tiled_frame_on_the_cluster_equals_the_local_render(client, cloud):
    scene, camera = cloud
    msg = lg.Msg.bake(lg.Graph(scene, iterations=3))
    local = lg.render(scene, camera, 40, 24, aovs=("beauty", "multiple"), msg=msg, samples=2, seed=5)
    reports = []
    remote = farm.render_frame(client, scene, camera, 40, 24, msg=msg, aovs=("beauty", "multiple"), tile_size=16,
                               samples=2, seed=5, progress=lambda stage, f: reports.append((stage, f)))
    for name in local:
        assert remote[name].tobytes() == local[name].tobytes(), name
    assert reports[-1] == ("tiles", 1.0) and len(reports) == len(farm.tiles(40, 24, 16))
    # The workers read the client's light caches (once each, for this frame's scene) rather than
    # building their own; without them (shadow_cache off) there is nothing to read.
    before = client.run(farm.light_caches_read)
    farm.render_frame(client, scene, camera, 40, 24, msg=msg, tile_size=8, samples=1)
    after = client.run(farm.light_caches_read)
    assert 1 <= sum(after.values()) - sum(before.values()) <= len(after)
    exact = farm.render_frame(client, scene, camera, 40, 24, msg=msg, tile_size=8, samples=1, shadow_cache="off")
    assert client.run(farm.light_caches_read) == after
    assert exact["beauty"].tobytes() == lg.render(scene, camera, 40, 24, msg=msg, samples=1,
                                                  shadow_cache="off")["beauty"].tobytes()


def test_a_split_bake_on_the_cluster_equals_the_local_bake(client, cloud):
    scene, camera = cloud
    local = lg.Msg.bake(lg.Graph(scene, iterations=6, seed=11), points_per_kernel=2)
    remote = farm.bake(client, scene, iterations=6, pieces=4, graph={"seed": 11}, msg={"points_per_kernel": 2})
    points = np.random.default_rng(1).uniform(-1, 1, (3000, 3)).astype(np.float32)
    assert remote.sample(points, "radiance").tobytes() == local.sample(points, "radiance").tobytes()
    a = lg.render(scene, camera, 24, 16, msg=local, aovs=("multiple",))["multiple"]
    b = lg.render(scene, camera, 24, 16, msg=remote, aovs=("multiple",))["multiple"]
    assert a.tobytes() == b.tobytes() and a.max() > 0
    # Re-baking with other lights keeps the workers' graphs (no new create-graph).
    kept = sum(client.run(farm.graphs_kept).values())
    brighter = lg.Scene(scene.volume, [lg.DistantLight(direction=(0.3, -1, 0.2), intensity=6)])
    farm.bake(client, brighter, iterations=6, pieces=4, graph={"seed": 11}, msg={"points_per_kernel": 2})
    assert sum(client.run(farm.graphs_kept).values()) == kept


def test_a_split_bake_the_probes_skip_equals_the_local_bake(client, cloud):
    # The pieces trace no probes; the merge's probes find almost no multiple scattering in this
    # near-transparent cloud and skip, and the merged MSG is zero like the whole bake's.
    scene, _ = cloud
    thin = lg.Scene(scene.volume, scene.lights, density_scale=0.01)
    local = lg.Msg.bake(lg.Graph(thin, iterations=4))
    remote = farm.bake(client, thin, iterations=4, pieces=2)
    assert local.quality("skipped") == 1 and remote.quality("skipped") == 1
    points = np.random.default_rng(2).uniform(-1, 1, (2000, 3)).astype(np.float32)
    assert remote.sample(points, "raw").tobytes() == local.sample(points, "raw").tobytes()
    assert not remote.sample(points, "raw").any()
    assert remote.iteration_vertices(0)[1].tobytes() == local.iteration_vertices(0)[1].tobytes()


def test_a_worker_killed_mid_frame_has_its_tiles_retried(client, cloud, tmp):
    scene, camera = cloud
    local = lg.render(scene, camera, 32, 32, samples=1)
    marker = tmp / "kill-one-worker"
    marker.write_text("the first tile task to find this file kills its worker")
    remote = farm.render_frame(client, scene, camera, 32, 32, tile_size=8, samples=1, _fault=str(marker))
    assert not marker.exists()  # a worker did die
    assert remote["beauty"].tobytes() == local["beauty"].tobytes()
    client.wait_for_workers(2, timeout=60)  # the nanny restarts it


def test_a_static_sequence_bakes_once_and_reuses_the_cached_msg(client, cloud, tmp):
    scene, camera = cloud
    cameras = [lg.Camera(position=(x, 0.3, 4), look_at=(0, 0, 0), fov=35) for x in (-0.3, 0.0, 0.3)]
    frames = [farm.Frame(scene, cam, 24, 16, output=str(tmp / f"frame{i}.exr")) for i, cam in enumerate(cameras)]
    images, counts = farm.render_sequence(client, frames, cache_dir=tmp / "cache", iterations=3)
    assert counts == {"baked": 1, "cached": 2}
    assert len(list((tmp / "cache").glob("ms_*.vdb"))) == 1
    assert all((tmp / f"frame{i}.exr").is_file() for i in range(3))
    # A later run of the same sequence reads the cache and renders the same frames.
    again, counts = farm.render_sequence(client, frames[:1], cache_dir=tmp / "cache", iterations=3)
    assert counts == {"baked": 0, "cached": 1}
    assert again[0]["beauty"].tobytes() == images[0]["beauty"].tobytes()


def test_the_farm_command_line_checks_its_outputs_before_reaching_the_cluster(tmp, capsys):
    """A missing output directory fails at once: the scheduler address below does not exist,
    so reaching the cluster first would fail differently (or wait for it)."""
    import json

    scene = tmp / "scene.json"
    scene.write_text(json.dumps({"volume": {"procedural": "cloud", "resolution": 16}}))
    for output, code, fragment in [(tmp / "missing" / "x.exr", 1, "does not exist"), (tmp / "x.xyz", 2, "'.xyz'")]:
        assert farm.main(["render", str(scene), "--dask", "tcp://127.0.0.1:9", "-o", str(output), "-q"]) == code
        assert fragment in capsys.readouterr().err
