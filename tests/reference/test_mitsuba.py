"""Our single-scattering AOV against Mitsuba 3's volpath at max_depth 2 (single scattering only)
on the same scene, converted by lightgraph.mitsuba. For each scene and each of our two paths
(the defaults: light caches and adaptive steps; the exact path: shadow rays at every step):
  - the means agree within 1% (the reference mean is that of two independent seeds);
  - our per-pixel relative RMSE against one reference is no more than the reference's own
    Monte-Carlo noise (the relative RMSE between its two seeds) plus 2%.
Sharp-edged dense volumes use shadow_step = 1 voxel: the default 3-voxel jittered shadow quadrature
over-estimates transmittance there by E[exp(-tau_hat)] >= exp(-tau) (measured +2.3% on the L shape,
< 0.2% at 1 voxel; docs/reference.md); on smooth volumes the defaults are within the tolerance.
The asymmetric L-shaped volume would fail if the (Z, Y, X) transposition, the half-texel offset or
the camera's handedness were wrong."""
import os
from pathlib import Path

import numpy as np
import pytest

import lightgraph as lg
from lightgraph import mitsuba as lgmi

WIDTH, HEIGHT = 64, 48


def data_file(name):
    path = Path(os.environ.get("LG_TEST_DATA", "")) / name
    if not path.is_file():
        pytest.fail(f"missing shared test volume {path}")
    return path


def rel_rmse(image, reference, mask):
    return float(np.sqrt(np.mean((image[mask] - reference[mask]) ** 2)) / np.mean(reference[mask]))


# The library's two single-scattering paths: its defaults (light caches, adaptive camera steps)
# and the exact one (shadow rays marched at every step, fixed steps). Both must meet the targets.
PATHS = {"defaults": {}, "exact": {"shadow_cache": "off", "primary_step_max": 1.0}}


def compare(scene, camera, spp, our_samples=64, **render):
    ref_a = lgmi.render(scene, camera, WIDTH, HEIGHT, spp=spp, max_depth=2, seed=11)
    ref_b = lgmi.render(scene, camera, WIDTH, HEIGHT, spp=spp, max_depth=2, seed=12)
    reference_mean = 0.5 * (ref_a.mean() + ref_b.mean())
    out = {}
    for path, settings in PATHS.items():
        ours = lg.render(scene, camera, WIDTH, HEIGHT, aovs=("single", "beauty"), samples=our_samples,
                         **{**render, **settings})
        single, alpha = ours["single"], ours["beauty"][..., 3]
        mask = np.broadcast_to((alpha > 0.01)[..., None], single.shape)
        assert mask.mean() > 0.05, "the volume covers too little of the image for a comparison"
        mean_error = abs(single.mean() / reference_mean - 1)
        ours_error, reference_noise = rel_rmse(single, ref_a, mask), rel_rmse(ref_b, ref_a, mask)
        print(f"{path}: mean {single.mean():.6g} vs {reference_mean:.6g} ({100 * mean_error:.2f}%), relative RMSE "
              f"{ours_error:.4f} vs reference noise {reference_noise:.4f}")
        assert mean_error <= 0.01, path
        assert ours_error <= reference_noise + 0.02, path
        out[path] = single
    return out["defaults"], ref_a


def test_homogeneous_box_under_a_distant_light():
    density = np.full((16, 16, 16), 2.0, dtype=np.float32)
    volume = lg.Volume.from_dense(density, 1 / 16, (-0.5, -0.5, -0.5))
    scene = lg.Scene(volume, [lg.DistantLight(direction=(0.4, -1, -0.25), intensity=2.0)])
    camera = lg.Camera(position=(1.2, 0.8, 2.6), look_at=(0, 0, 0), fov=45)
    compare(scene, camera, spp=512, shadow_step=1)


def test_asymmetric_volume_pins_orientation_and_offsets():
    density = np.zeros((24, 16, 8), dtype=np.float32)  # an L: long in x, a foot in +y, thin in z
    density[2:22, 2:6, 1:7] = 3.0
    density[2:7, 6:14, 1:7] = 1.5
    volume = lg.Volume.from_dense(density, 1 / 16, (-0.7, -0.5, -0.2))
    scene = lg.Scene(volume, [lg.DistantLight(direction=(0.6, -0.7, -0.4), color=(1, 0.8, 0.6), intensity=3.0)])
    camera = lg.Camera(position=(0.5, 0.6, 2.4), look_at=(0.05, 0.1, 0), fov=50)
    single, reference = compare(scene, camera, spp=512, shadow_step=1)
    mask = single > 0
    # The mirrored image is far from the reference: the comparison above can tell orientation.
    assert rel_rmse(single[:, ::-1], reference, mask) > 0.3


def test_procedural_cloud_under_a_point_light():
    volume = lg.Volume.procedural("cloud", resolution=40)
    scene = lg.Scene(volume, [lg.PointLight(position=(1.5, 1.8, 1.0), intensity=12.0, color=(1, 0.9, 0.7))])
    camera = lg.Camera(position=(0.3, 0.4, 3.4), look_at=(0, 0, 0), fov=42)
    compare(scene, camera, spp=512)


def test_mantaflow_plume_under_sun_and_sky():
    volume = lg.Volume.open(data_file("plume_f050.vdb"))
    lights = [lg.DistantLight(direction=(-0.3, 0.4, -1), intensity=2.5),
              lg.EnvironmentLight(color=(0.3, 0.45, 0.7), intensity=1.0, samples=4)]
    scene = lg.Scene(volume, lights, density_scale=2.0, emission_scale=0.0)
    camera = lg.Camera(position=(1.0, -4.5, 1.6), look_at=(1.0, 1.0, 1.5), up=(0, 0, 1), fov=45)
    compare(scene, camera, spp=256)


def test_the_converter_refuses_what_it_cannot_represent(tmp_path):
    volume = lg.Volume.procedural("cloud", resolution=16)
    camera = lg.Camera(position=(0, 0, 4), look_at=(0, 0, 0))
    with pytest.raises(lg.UnsupportedError, match="shadow_density_scale"):
        lgmi.scene_dict(lg.Scene(volume, [], shadow_density_scale=0.5), camera, 8, 8)
    with pytest.raises(lg.UnsupportedError, match="environment maps"):
        sky = tmp_path / "sky.exr"
        lg.write_image(sky, {"beauty": np.ones((8, 16, 4), dtype=np.float32)})
        lgmi.scene_dict(lg.Scene(volume, [lg.EnvironmentLight(map=str(sky))]), camera, 8, 8)
    with pytest.raises(lg.UnsupportedError, match="emission"):
        lgmi.scene_dict(lg.Scene(lg.Volume.open(data_file("fire_f040.vdb")), [], emission_scale=1.0), camera, 8, 8)
