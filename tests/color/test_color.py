"""Colour management under the ACES CG config studios use (OpenColorIO), through the Python
binding: conversions into the working space, environment maps, previews, tagged EXRs, MSG files.

$LG_ACES_CONFIG is the config scripts/write-aces-config.py writes into the build tree.
"""
import os
from pathlib import Path

import numpy as np
import pytest

import lightgraph as lg

ocio = pytest.importorskip("PyOpenColorIO", reason="needs PyPI's opencolorio (requirements.txt)")
OpenEXR = pytest.importorskip("OpenEXR", reason="needs the 'test' extra (OpenEXR)")
Image = pytest.importorskip("PIL.Image", reason="needs Pillow (a dependency of matplotlib)")

ACES = os.environ.get("LG_ACES_CONFIG", "")
pytestmark = pytest.mark.skipif(not Path(ACES).is_file(), reason="LG_ACES_CONFIG is not a written ACES config")

# Linear Rec.709 (D65) -> ACEScg (AP1, ACES white; Bradford adaptation): the published matrix.
SRGB_TO_ACESCG = np.array([[0.613097, 0.339523, 0.047379],
                           [0.070194, 0.916354, 0.013452],
                           [0.020616, 0.109570, 0.869815]])
AP1_XY = (0.713, 0.293, 0.165, 0.830, 0.128, 0.044, 0.32168, 0.33767)
AP0_XY = (0.7347, 0.2653, 0.0, 1.0, 0.0001, -0.0770, 0.32168, 0.33767)
W, H = 48, 27


def context(config=None):
    return lg.Context(threads=2, color_config=config)


def frame(ctx, light_color=(1, 1, 1), light_space="", shading=None, env=None, ms=False, aovs=("beauty",)):
    """A small procedural cloud under a sun (and optionally an environment light) in `ctx`."""
    volume = lg.Volume.procedural("cloud", resolution=32, context=ctx)
    lights = [lg.DistantLight(direction=(0.6, -0.55, -0.45), color=light_color, intensity=5, context=ctx,
                              **({"color_space": light_space} if light_space else {}))]
    if env is not None:
        lights.append(lg.EnvironmentLight(context=ctx, **env))
    scene = lg.Scene(volume, lights, context=ctx, density_scale=8, **(shading or {}))
    camera = lg.Camera(position=(0, 0.35, 4.6), look_at=(0, 0, 0), fov=40, context=ctx)
    msg = None
    if ms:
        graph = lg.Graph(scene, context=ctx, iterations=2, points=200)
        msg = lg.Msg.bake(graph, scene, context=ctx, probes=256)
    return lg.render(scene, camera, W, H, aovs=aovs, msg=msg, context=ctx, samples=1), (scene, msg)


def test_the_config_is_the_aces_one():
    ctx = context(ACES)
    assert ctx.working_space == "ACEScg"
    assert ctx.color_config == ACES
    assert "sRGB - Display" in ctx.color_names("displays")
    assert "ACES 1.0 - SDR Video" in ctx.color_names("views", "sRGB - Display")
    assert "ACES 1.3 Reference Gamut Compression" in ctx.color_names("looks")
    assert context().working_space == "Linear Rec.709"


def test_grey_renders_identically_under_both_configs():
    builtin, _ = frame(context(), ms=True)
    aces, _ = frame(context(ACES), ms=True)
    assert np.array_equal(builtin["beauty"], aces["beauty"])


def test_coloured_light_and_medium_follow_the_srgb_to_acescg_matrix():
    light, albedo = np.array([1.0, 0.55, 0.2]), np.array([0.9, 0.7, 0.5])
    ramp = np.array([1.0, 0.3, 0.05])
    shading = {"volume_color": tuple(albedo), "color_space": "lin_srgb", "emission_scale": 0.0,
               "emission_ramp": "0:0,0,0 1:%g,%g,%g" % tuple(ramp)}
    aces, _ = frame(context(ACES), light_color=tuple(light), light_space="lin_srgb", shading=shading)
    # The same scene given in ACEScg directly, rendered under the built-in config (no conversion).
    direct = dict(shading, volume_color=tuple(SRGB_TO_ACESCG @ albedo), color_space="",
                  emission_ramp="0:0,0,0 1:%g,%g,%g" % tuple(SRGB_TO_ACESCG @ ramp))
    expected, _ = frame(context(), light_color=tuple(SRGB_TO_ACESCG @ light), shading=direct)
    scale = expected["beauty"][..., :3].max()
    assert scale > 0.05
    assert np.abs(aces["beauty"] - expected["beauty"]).max() <= 1e-5 * scale


def test_out_of_range_colour_space_names_the_spaces():
    ctx = context(ACES)
    with pytest.raises(lg.InvalidArgumentError, match="not a colour space.*ACEScg"):
        lg.DistantLight(direction=(0, -1, 0), color=(1, 1, 1), color_space="Rec.709 sRGB", context=ctx)


def write_map_twins(directory: Path):
    """An sRGB-encoded 8-bit PNG sky and its exactly decoded linear EXR twin."""
    rng = np.random.default_rng(3)
    codes = (rng.random((16, 32, 3)) * 255).round().astype(np.uint8)
    codes[:8] = np.clip(codes[:8].astype(int) + 60, 0, 255).astype(np.uint8)  # a brighter upper half
    png = directory / "sky.png"
    Image.fromarray(codes).save(png)
    v = codes.astype(np.float64) / 255
    linear = np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4).astype(np.float32)
    exr = directory / "sky.exr"
    channels = {c: np.ascontiguousarray(linear[..., i]) for i, c in enumerate("RGB")}
    OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION}, channels).write(str(exr))
    return png, exr


@pytest.mark.parametrize("config", ["built-in", "aces"])
def test_srgb_png_map_renders_as_its_linear_exr_twin(tmp_path, config):
    png, exr = write_map_twins(tmp_path)
    ctx = context(ACES if config == "aces" else None)
    twin_space = {} if config == "built-in" else {"map_color_space": "Linear Rec.709 (sRGB)"}
    from_png, _ = frame(ctx, env={"map": str(png), "intensity": 1.0, "samples": 4})
    from_exr, _ = frame(ctx, env={"map": str(exr), "intensity": 1.0, "samples": 4, **twin_space})
    scale = from_exr["beauty"][..., :3].max()
    assert np.abs(from_png["beauty"] - from_exr["beauty"]).max() <= 2e-4 * scale
    # Read as linear (what happened before colour management) it would be far brighter: the sky's
    # light about doubles, the frame (the sun's share the same in both) by 1.185 with exact,
    # converged shadow rays (1.18-1.19 cached).
    as_linear, _ = frame(ctx, env={"map": str(png), "intensity": 1.0, "samples": 4,
                                   "map_color_space": ctx.working_space if config == "built-in" else "ACEScg"})
    assert as_linear["beauty"][..., :3].mean() > 1.12 * from_exr["beauty"][..., :3].mean()


def reference_display(beauty, display, view, look="", exposure=0.0):
    config = ocio.Config.CreateFromFile(ACES)
    group = ocio.GroupTransform()
    if look:
        group.appendTransform(ocio.LookTransform(src="ACEScg", dst="ACEScg", looks=look))
    group.appendTransform(ocio.DisplayViewTransform(src="ACEScg", display=display, view=view))
    rgb = np.ascontiguousarray(beauty[..., :3] * np.float32(2.0 ** exposure), dtype=np.float32)
    config.getProcessor(group).getDefaultCPUProcessor().applyRGB(rgb)
    return np.clip(rgb, 0, 1)


@pytest.mark.parametrize("display,view,look,exposure", [
    ("sRGB - Display", "ACES 1.0 - SDR Video", "", 0.0),
    ("Rec.1886 Rec.709 - Display", "ACES 1.0 - SDR Video", "ACES 1.3 Reference Gamut Compression", 1.5),
    ("sRGB - Display", "Un-tone-mapped", "", -1.0),
])
def test_preview_pixels_equal_pyopencolorio(tmp_path, display, view, look, exposure):
    ctx = context(ACES)
    images, _ = frame(ctx, light_color=(1.0, 0.6, 0.3), light_space="lin_srgb")
    path = tmp_path / "preview.png"
    lg.write_image(path, images, context=ctx, display=display, view=view, look=look, exposure=exposure)
    written = np.asarray(Image.open(path)).astype(np.float64) / 255
    expected = reference_display(images["beauty"], display, view, look, exposure)
    assert np.abs(written - expected).max() <= 0.5 / 255 + 1e-4


def test_unknown_display_view_and_look_list_the_valid_ones(tmp_path):
    ctx = context(ACES)
    images, _ = frame(ctx)
    for params, listed in [({"display": "sRGB"}, "sRGB - Display"),
                           ({"view": "Standard"}, "ACES 1.0 - SDR Video"),
                           ({"look": "Filmic"}, "ACES 1.3 Reference Gamut Compression")]:
        with pytest.raises(lg.InvalidArgumentError, match=listed):
            lg.write_image(tmp_path / "p.png", images, context=ctx, **params)


def exr_header_and_rgb(path):
    with OpenEXR.File(str(path)) as f:
        header = dict(f.header())
        rgb = np.stack([f.channels()[c].pixels for c in "RGB"], axis=-1) if "R" in f.channels() \
            else f.channels()["RGBA"].pixels[..., :3]
    return header, rgb


def test_exr_says_its_working_space_and_converts_to_an_output_space(tmp_path):
    ctx = context(ACES)
    images, _ = frame(ctx, light_color=(1.0, 0.6, 0.3), light_space="lin_srgb", aovs=("beauty", "single"))
    working, output = tmp_path / "acescg.exr", tmp_path / "aces2065.exr"
    lg.write_image(working, images, context=ctx)
    lg.write_image(output, images, context=ctx, output_color_space="ACES2065-1")
    header, rgb = exr_header_and_rgb(working)
    assert header["colorSpace"] == "ACEScg"
    assert np.allclose(header["chromaticities"], AP1_XY, atol=1e-6)
    assert np.array_equal(rgb, images["beauty"][..., :3])
    header, rgb = exr_header_and_rgb(output)
    assert header["colorSpace"] == "ACES2065-1"
    assert np.allclose(header["chromaticities"], AP0_XY, atol=1e-6)
    expected = np.ascontiguousarray(images["beauty"][..., :3], dtype=np.float32)
    config = ocio.Config.CreateFromFile(ACES)
    config.getProcessor("ACEScg", "ACES2065-1").getDefaultCPUProcessor().applyRGB(expected)
    assert np.abs(rgb - expected).max() <= 1e-5 * expected.max()
    with OpenEXR.File(str(output)) as f:  # alpha is not a colour
        assert np.array_equal(f.channels()["A"].pixels if "A" in f.channels() else f.channels()["RGBA"].pixels[..., 3],
                              images["beauty"][..., 3])


def test_builtin_exr_is_tagged_linear_rec709(tmp_path):
    ctx = context()
    images, _ = frame(ctx)
    lg.write_image(tmp_path / "b.exr", images, context=ctx)
    header, _ = exr_header_and_rgb(tmp_path / "b.exr")
    assert header["colorSpace"] == "Linear Rec.709"
    assert np.allclose(header["chromaticities"], (0.64, 0.33, 0.30, 0.60, 0.15, 0.06, 0.3127, 0.3290), atol=1e-6)


def test_msg_records_its_working_space(tmp_path):
    aces = context(ACES)
    _, (scene, msg) = frame(aces, ms=True)
    path = tmp_path / "ms.vdb"
    msg.write(path)
    assert lg.Msg.read(scene, path, context=aces) is not None
    builtin = context()
    _, (other, _) = frame(builtin)
    with pytest.raises(lg.InvalidArgumentError, match="'ACEScg'.*'Linear Rec.709'"):
        lg.Msg.read(other, path, context=builtin)


def test_lights_of_another_working_space_are_refused():
    ctx = context()
    light = lg.DistantLight(direction=(0, -1, 0), context=ctx)
    ctx.set_color_config(ACES)
    volume = lg.Volume.procedural("cloud", resolution=16, context=ctx)
    with pytest.raises(lg.InvalidArgumentError, match="'Linear Rec.709'.*'ACEScg'"):
        lg.Scene(volume, [light], context=ctx)


def test_builtin_colours_named_in_the_working_space_are_not_touched():
    """Under the built-in config a colour given in the working space by any of its names (or by
    none) renders bit for bit the same: nothing is converted, as before colour management."""
    ctx = context()
    shading = {"volume_color": (0.9, 0.7, 0.5), "emission_ramp": "0:0,0,0 1:1,0.3,0.05"}
    plain, _ = frame(ctx, light_color=(1.0, 0.55, 0.2), shading=shading, ms=True)
    for name in ("Linear Rec.709", "lin_srgb", "scene_linear"):
        named, _ = frame(ctx, light_color=(1.0, 0.55, 0.2), light_space=name,
                         shading=dict(shading, color_space=name), ms=True)
        assert np.array_equal(plain["beauty"], named["beauty"]), name
