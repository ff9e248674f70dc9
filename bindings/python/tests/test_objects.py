"""Volumes from numpy and files, the parameter registry, the MSG cache, callbacks and handles."""
import logging

import numpy as np
import pytest

import lightgraph as lg
from conftest import data_file, lattice


def test_dense_volumes_are_indexed_x_y_z(context):
    density = np.zeros((6, 3, 2), dtype=np.float32)  # nx=6, ny=3, nz=2: asymmetric on purpose
    density[5, 0, 1] = 1.0
    density[1, 2, 0] = 0.5
    volume = lg.Volume.from_dense(density, voxel_size=0.5, origin=(1, 2, 3), context=context)
    assert volume.active_voxels == 2
    lo, hi = volume.bounds
    assert lo == pytest.approx((1 + 0.5 * 1, 2 + 0.5 * 0, 3 + 0.5 * 0))
    assert hi == pytest.approx((1 + 0.5 * 5, 2 + 0.5 * 2, 3 + 0.5 * 1))
    assert volume.voxel_size == 0.5
    assert not volume.has_emission


def test_dense_export_returns_the_input_on_its_lattice(context):
    density = np.random.default_rng(1).uniform(0.1, 1, size=(5, 3, 4)).astype(np.float32)
    density[0, :, :] = 0  # the active box then starts at x index 1
    volume = lg.Volume.from_dense(density, 0.25, (1, 2, 3), emission=density * 2, context=context)
    lo, dims, matrix = volume.index_box()
    assert lo == (1, 0, 0) and dims == (4, 3, 4)
    assert np.allclose(matrix, [[0.25, 0, 0, 1], [0, 0.25, 0, 2], [0, 0, 0.25, 3], [0, 0, 0, 1]])
    assert np.array_equal(volume.to_dense(), density[1:])
    assert np.array_equal(volume.to_dense("emission", (0, 0, 0), (5, 3, 4)), density * 2)
    with pytest.raises(lg.InvalidArgumentError, match="neither"):
        volume.to_dense("temperature")


def test_dense_input_in_fortran_order_is_not_copied_on_the_python_side():
    from lightgraph.scene import _dense

    fortran = np.asfortranarray(np.ones((4, 5, 6), dtype=np.float32))
    assert np.shares_memory(_dense(fortran, "density"), fortran)
    c_order = np.ones((4, 5, 6), dtype=np.float64)
    converted = _dense(c_order, "density")
    assert converted.flags.f_contiguous and converted.dtype == np.float32


def test_dense_volume_with_emission_and_its_errors(context):
    density = np.ones((4, 4, 4), dtype=np.float32)
    volume = lg.Volume.from_dense(density, 0.1, emission=density * 0.5, context=context)
    assert volume.has_emission
    with pytest.raises(lg.InvalidArgumentError, match="emission has shape"):
        lg.Volume.from_dense(density, 0.1, emission=np.ones((4, 4, 3)), context=context)
    with pytest.raises(lg.InvalidArgumentError, match="3-D"):
        lg.Volume.from_dense(np.ones((4, 4)), 0.1, context=context)
    bad = density.copy()
    bad[1, 2, 3] = np.nan
    with pytest.raises(lg.InvalidArgumentError, match="(?i)finite|nan"):
        lg.Volume.from_dense(bad, 0.1, context=context)
    with pytest.raises(lg.InvalidArgumentError, match="voxel"):
        lg.Volume.from_dense(density, -1.0, context=context)


def test_volumes_from_files_and_inspection(context, tmp):
    plume = data_file("plume_f050.vdb")
    grids = {grid.name: grid for grid in lg.inspect_vdb(plume, context=context)}
    assert grids["density"].value_type == "float" and grids["density"].active_voxels > 0
    volume = lg.Volume.open(plume, context=context)
    assert volume.active_voxels == grids["density"].active_voxels
    copy = tmp / "copy.vdb"
    volume.write(copy)
    assert lg.Volume.open(copy, context=context).active_voxels == volume.active_voxels


def test_file_errors_raise_by_status(context, tmp):
    with pytest.raises(lg.LightGraphIOError) as missing:
        lg.Volume.open(tmp / "missing.vdb", context=context)
    assert isinstance(missing.value, OSError) and missing.value.status == lg.LightGraphIOError.status
    corrupt = tmp / "corrupt.vdb"
    corrupt.write_bytes(b"not a vdb file at all" * 10)
    with pytest.raises(lg.FormatError):
        lg.Volume.open(corrupt, context=context)
    with pytest.raises(lg.NotFoundError, match="nope"):
        lg.Volume.open(data_file("plume_f050.vdb"), density_grid="nope", context=context)


def test_parameter_errors_name_what_was_wrong(context):
    with pytest.raises(lg.InvalidArgumentError, match="did you mean 'resolution'"):
        lg.Volume.procedural("cloud", resolutin=16, context=context)
    with pytest.raises(lg.InvalidArgumentError, match="takes int"):
        lg.Volume.procedural("cloud", resolution=16.5, context=context)
    with pytest.raises(lg.InvalidArgumentError, match="takes float3"):
        lg.Camera(position=(0, 1), context=context)
    with pytest.raises(lg.InvalidArgumentError, match="resolution"):
        lg.Volume.procedural("cloud", resolution=100000, context=context)
    with pytest.raises(lg.InvalidArgumentError, match="(?i)finite"):
        lg.DistantLight(intensity=float("nan"), context=context)
    with pytest.raises(lg.InvalidArgumentError, match="(?i)unknown.*kind|cloud"):
        lg.Volume.procedural("teapot", context=context)
    with pytest.raises(lg.InvalidArgumentError):
        lg.Light("spot", context=context)


def test_the_registry_is_the_library_s(context):
    graph = lg.parameters("graph")
    assert graph["iterations"].type == "int" and graph["iterations"].min == 1
    assert lg.parameters("light")["direction"].default == (0.0, -1.0, 0.0)
    assert "shading.scatter_mask_power" in lg.parameters()
    with pytest.raises(lg.InvalidArgumentError, match="scope"):
        lg.parameters("nonsense")


def test_render_buffer_errors(context, reference_scene):
    scene, camera, msg = reference_scene
    with pytest.raises(lg.InvalidArgumentError, match="float32"):
        lg.render_tile(scene, camera, 8, 8, 0, 0, {"beauty": np.zeros((8, 8, 4))}, context=context)
    with pytest.raises(lg.InvalidArgumentError, match="unknown AOV"):
        lg.render(scene, camera, 8, 8, aovs=("depth",), context=context)
    with pytest.raises(lg.InvalidArgumentError, match="(?i)outside|tile"):
        lg.render_tile(scene, camera, 8, 8, 6, 6, lg.allocate(4, 4), context=context)
    with pytest.raises(lg.InvalidArgumentError):
        lg.render(scene, camera, 0, 8, context=context)
    with pytest.raises(lg.InvalidArgumentError, match="quantity"):
        msg.sample([[0, 0, 0]], "colour")
    with pytest.raises(lg.InvalidArgumentError, match=r"\(N, 3\)"):
        msg.sample(np.zeros((4, 2)))


def test_msg_cache_round_trip_and_wrong_files(context, reference_scene, tmp):
    scene, _, msg = reference_scene
    path = tmp / "ms.vdb"
    msg.write(path)
    again = lg.Msg.read(scene, path, context=context)
    points = lattice()
    assert np.array_equal(again.sample(points, "raw"), msg.sample(points, "raw"))
    assert again.voxel_size == msg.voxel_size and again.active_voxels == msg.active_voxels
    with pytest.raises((lg.FormatError, lg.NotFoundError)):
        lg.Msg.read(scene, data_file("plume_f050.vdb"), context=context)
    with pytest.raises(lg.LightGraphIOError):
        lg.Msg.read(scene, tmp / "absent.vdb", context=context)


def test_host_files_with_and_without_the_emission_grid(context, reference_scene, tmp):
    scene, _, msg = reference_scene
    plain, with_emission = tmp / "host.vdb", tmp / "host_emission.vdb"
    msg.write_with_volume(plain)
    msg.write_with_volume(with_emission, emission=True)
    points = lattice()
    for path in (plain, with_emission):  # both stay an MSG and a volume to the library
        assert np.array_equal(lg.Msg.read(scene, path, context=context).sample(points, "raw"), msg.sample(points, "raw"))
        assert lg.Volume.open(path, density_grid="density", context=context).active_voxels > 0
    with pytest.raises(lg.UnsupportedError, match="ms_emission"):  # there, and a vec3 grid
        lg.Volume.open(with_emission, density_grid="ms_emission", context=context)
    with pytest.raises(lg.NotFoundError):
        lg.Volume.open(plain, density_grid="ms_emission", context=context)


def test_strided_lookup_points_and_output(reference_scene):
    _, _, msg = reference_scene
    points = lattice().astype(np.float32)
    padded = np.zeros((len(points), 4), dtype=np.float32)
    padded[:, :3] = points
    out = np.full((len(points), 5), -1, dtype=np.float32)
    msg.sample(padded[:, :3], "radiance", out=out[:, :3])
    assert np.array_equal(out[:, :3], msg.sample(points))
    assert (out[:, 3:] == -1).all()
    assert msg.sample(np.zeros((0, 3))).shape == (0, 3)


def test_graph_statistics_and_rebake_with_new_lights(context, reference_scene, tmp):
    scene, _, _ = reference_scene
    graph = lg.Graph(scene, iterations=2, points=200, context=context)
    assert graph.iterations == 2
    stats = graph.stats(0)
    assert stats.points > 50 and stats.edges > stats.points and stats.spacing > 0
    assert graph.retained_bytes > 0 and graph.stage_seconds("paths") >= 0
    brighter = lg.Scene(scene.volume, [lg.DistantLight(direction=(0.3, -1, 0.2), color=(1, 0.9, 0.8),
                                                       intensity=6, context=context)], context=context)
    base, twice = lg.Msg.bake(graph, context=context), lg.Msg.bake(graph, brighter, context=context)
    received, diffused = twice.vertex_energy(0)
    assert received[0] == pytest.approx(2 * base.vertex_energy(0)[0][0], rel=1e-5)
    assert diffused[0] == pytest.approx(received[0], rel=1e-4)  # diffusion conserves energy
    graph.write_ply(tmp / "graph.ply", 0, twice)
    assert (tmp / "graph.ply").read_text().startswith("ply")
    # The probes' figures and density response, as the C API reports them; the response
    # survives the cache.
    assert base.quality("probes") > 1000 and 0 <= base.quality("estimated_error") < 1
    assert twice.quality("graph_ratio") == pytest.approx(base.quality("graph_ratio"), rel=1e-4)
    with pytest.raises(lg.InvalidArgumentError, match="accuracy"):
        base.quality("accuracy")
    knots = base.density_response
    assert len(knots) == 8 and all(b[0] > a[0] for a, b in zip(knots, knots[1:]))
    base.write(tmp / "ms.vdb")
    assert lg.Msg.read(scene, tmp / "ms.vdb", context=context).density_response == knots


def test_kept_probes_come_as_arrays(context, reference_scene):
    """keep_probes="on": the probes as arrays, one row each, whose fluence and direct light give the
    bake's ms_to_single; an MSG baked without them raises NotFoundError."""
    scene, _, _ = reference_scene
    graph = lg.Graph(scene, iterations=2, points=200, context=context)
    msg = lg.Msg.bake(graph, probes=1024, keep_probes="on", context=context)
    probes = msg.probes()
    assert set(probes) == set(lg.Msg.PROBE_FIELDS)  # isotropic: no flux fields
    assert probes["position"].shape == (1024, 3) and probes["openness"].shape == (1024, 1)
    luminance = np.array([0.2126, 0.7152, 0.0722])
    ratio = (probes["fluence"] @ luminance).sum() / (probes["direct"] @ luminance).sum()
    assert ratio == pytest.approx(msg.quality("ms_to_single"), rel=1e-4)
    assert ((probes["openness"] >= 0) & (probes["openness"] <= 1)).all()
    with pytest.raises(lg.NotFoundError, match="keep_probes"):
        lg.Msg.bake(graph, probes=256, context=context).probes()


def test_progress_reports_and_cancellation_leave_objects_valid(reference_scene):
    scene, _, _ = reference_scene
    reports = []
    with lg.Context(progress=lambda stage, fraction: reports.append((stage, fraction))) as ctx:
        lg.Graph(scene, iterations=2, context=ctx)
        assert reports and all(0.0 <= f <= 1.0 for _, f in reports)
        ctx.set_progress(lambda stage, fraction: fraction > 0.2)
        with pytest.raises(lg.CancelledError):
            lg.Graph(scene, iterations=20, context=ctx)
        ctx.set_progress(None)
        assert lg.Graph(scene, iterations=1, context=ctx).iterations == 1


def test_an_exception_in_the_progress_callback_cancels_and_is_raised(reference_scene):
    scene, camera, _ = reference_scene

    def explode(stage, fraction):
        raise KeyboardInterrupt("stop")

    with lg.Context(progress=explode) as ctx:
        with pytest.raises(KeyboardInterrupt):
            lg.render(scene, camera, 64, 64, context=ctx)


def test_tqdm_progress_adapter(reference_scene):
    import io

    pytest.importorskip("tqdm", reason="the progress adapter needs tqdm (extra 'progress')")

    scene, _, _ = reference_scene
    shown = io.StringIO()
    progress = lg.TqdmProgress(file=shown)
    with lg.Context(progress=progress) as ctx:
        lg.Graph(scene, iterations=2, context=ctx)
    progress.close()
    assert "100%" in shown.getvalue()
    progress.cancel = True
    with lg.Context(progress=progress) as ctx, pytest.raises(lg.CancelledError):
        lg.Graph(scene, iterations=2, context=ctx)


def test_log_messages_reach_the_callback_and_the_logger(caplog):
    messages = []
    with lg.Context(log=lambda level, text: messages.append((level, text)), log_level=logging.DEBUG) as ctx:
        lg.Volume.open(data_file("plume_f050.vdb"), context=ctx)
    assert any("opened" in text for _, text in messages)
    with caplog.at_level(logging.INFO, logger="lightgraph"):
        with lg.Context(log_level=logging.INFO) as ctx:
            lg.Volume.open(data_file("plume_f050.vdb"), context=ctx)
    assert any("opened" in record.getMessage() for record in caplog.records)


def test_closed_handles_raise_and_close_is_idempotent(context):
    with lg.Volume.procedural("cloud", resolution=8, context=context) as volume:
        scene = lg.Scene(volume, context=context)
    assert volume.closed
    with pytest.raises(lg.ClosedError, match="Volume is closed"):
        volume.bounds
    volume.close()
    # The scene keeps its own reference to the library's volume.
    assert lg.Graph(scene, iterations=1, points=50, context=context).iterations == 1


def test_memory_limit_refuses_a_graph_with_the_estimate(reference_scene):
    scene, _, _ = reference_scene
    with lg.Context(memory_limit=1000) as ctx:
        with pytest.raises(lg.InvalidArgumentError, match="(?i)memory|bytes"):
            lg.Graph(scene, iterations=50, context=ctx)


def sunlit_cloud_bakes(context, **without):
    """The procedural cloud under a sun, one graph baked twice: with the defaults, and with the
    msg parameters `without` (a response turned off). Returns (volume, scene, default, other)."""
    volume = lg.Volume.procedural("cloud", resolution=128, context=context)
    light = lg.DistantLight(direction=(0.3, -1, 0.2), color=(1, 0.9, 0.8), intensity=3, context=context)
    scene = lg.Scene(volume, [light], context=context)
    graph = lg.Graph(scene, iterations=2, context=context)
    return volume, scene, lg.Msg.bake(graph, context=context), lg.Msg.bake(graph, context=context, **without)


def test_contrast_response_lowers_the_lookup_in_filaments_and_raises_it_in_gaps(context, tmp):
    """The bake's contrast response (msg parameter probe_contrast_knots): multiple scattering is
    smoother than the density, so against a bake without it (the same graph and probes) the
    lookup falls where the density exceeds its mean over the MSG voxel around the point and rises
    where it is below (measured ×0.93 / ×1.14 at contrast > 1.3 / < 0.8, ×1.007 near 1); the
    response is kept by the cache, which recomputes the mean density from the volume."""
    volume, scene, fitted, plain = sunlit_cloud_bakes(context, probe_contrast_knots=0)
    width = 2 * (round(fitted.voxel_size / volume.voxel_size) // 2) + 1
    assert width >= 3, "the test needs an MSG voxel of several density voxels"
    density = volume.to_dense().astype(np.float64)
    mean = density
    for axis in range(3):
        mean = np.apply_along_axis(lambda v: np.convolve(v, np.ones(width) / width, mode="same"), axis, mean)
    inside = np.argwhere(density > 0.05 * density.max())
    contrast = density[tuple(inside.T)] / mean[tuple(inside.T)]
    lo, _, to_world = volume.index_box()
    index = inside + np.array(lo)
    world = (np.c_[index, np.ones(len(index))] @ to_world.T)[:, :3]
    a, b = fitted.sample(world).mean(-1), plain.sample(world).mean(-1)
    lit = (a > 0) & (b > 0)
    ratio, contrast = a[lit] / b[lit], contrast[lit]
    filaments, gaps, level = contrast > 1.3, contrast < 0.8, np.abs(contrast - 1) < 0.05
    assert filaments.sum() > 100 and gaps.sum() > 100
    middle = ratio[level].mean()
    assert ratio[filaments].mean() < 0.97 * middle
    assert ratio[gaps].mean() > 1.03 * middle
    fitted.write(tmp / "ms.vdb")
    back = lg.Msg.read(scene, tmp / "ms.vdb", context=context)
    np.testing.assert_array_equal(back.sample(world), fitted.sample(world))


def test_openness_response_darkens_the_open_faces_and_brightens_the_closed_depths(context):
    """The bake's openness response (msg parameter probe_openness_knots), baked into the voxels:
    the probes find multiple scattering lower than the corrected grid where the medium is open to
    the outside and higher deep inside, at scales finer than the correction's kernel (on the
    study's scenes ×0.91–0.96 at mean transmittance to outside ≥ 0.4, ×1.06–1.25 below 0.02).
    Against a bake without it over the same graph, the lookup falls at the most open tenth of the
    medium and rises at the most closed, openness here measured independently of the bake: by
    the transmittance to the volume's edge along the six axes at the density's resolution."""
    volume, _, fitted, plain = sunlit_cloud_bakes(context, probe_openness_knots=0)
    density = volume.to_dense().astype(np.float64)
    step = 1.6 * volume.voxel_size  # the default extinction (scattering 1.5 + absorption 0.1) per voxel
    openness = np.zeros_like(density)
    for axis in range(3):
        forward = np.cumsum(density, axis=axis) - density / 2
        backward = np.flip(np.cumsum(np.flip(density, axis), axis=axis), axis) - density / 2
        openness += np.exp(-step * forward) + np.exp(-step * backward)
    openness /= 6
    inside = np.argwhere(density > 0.05 * density.max())
    open_ = openness[tuple(inside.T)]
    lo, _, to_world = volume.index_box()
    world = (np.c_[inside + np.array(lo), np.ones(len(inside))] @ to_world.T)[:, :3]
    a, b = fitted.sample(world).mean(-1), plain.sample(world).mean(-1)
    lit = (a > 0) & (b > 0)
    ratio, open_ = a[lit] / b[lit], open_[lit]
    most_open, most_closed = open_ >= np.quantile(open_, 0.9), open_ <= np.quantile(open_, 0.1)
    assert most_open.sum() > 100 and most_closed.sum() > 100
    assert ratio[most_closed].mean() > 1.03 * ratio[most_open].mean()  # measured ×1.053 (0.956, 1.007)
    assert ratio[most_open].mean() < 1.0 < ratio[most_closed].mean()
