"""The `lightgraph` command line, run as a user would: every subcommand, scene-file errors
with the key (or line and column) at fault, exit codes, and the example scenes."""
import json
import os
import pathlib
import subprocess

import OpenEXR
import pytest

CLI = os.environ.get("LIGHTGRAPH_CLI", "lightgraph")
DATA = pathlib.Path(os.environ.get("LG_TEST_DATA", "../shared/data"))
ROOT = pathlib.Path(__file__).resolve().parents[2]

SMALL_CLOUD = {
    "volume": {"procedural": "cloud", "resolution": 32},
    "shading": {"density_scale": 6.0},
    "lights": [{"type": "distant", "direction": [0.5, -1, -0.3], "intensity": 3.0}],
    "camera": {"position": [0, 0.3, 4], "look_at": [0, 0, 0], "fov": 35},
    "render": {"width": 32, "height": 24, "samples": 1},
    "multiple_scattering": {"graph": {"iterations": 2}},
}


def run(*args, cwd=None, env=None):
    return subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, cwd=cwd, timeout=300,
                          env=None if env is None else {**os.environ, **env})


def write_scene(tmp_path, scene, name="scene.json"):
    path = tmp_path / name
    path.write_text(scene if isinstance(scene, str) else json.dumps(scene, indent=2))
    return path


def exr_channels(path):
    """Layer name -> pixels (height, width, channels); OpenEXR groups R, G, B, A as "RGBA"."""
    with OpenEXR.File(str(path)) as f:
        return {name: channel.pixels.copy() for name, channel in f.channels().items()}


def test_render_writes_every_aov(tmp_path):
    scene = write_scene(tmp_path, SMALL_CLOUD)
    result = run("render", scene, "-o", tmp_path / "out.exr", "--preview", tmp_path / "out.png",
                 "--contact-sheet", tmp_path / "sheet.png", "-q")
    assert result.returncode == 0, result.stderr
    channels = exr_channels(tmp_path / "out.exr")
    assert {"RGBA", "single", "multiple", "emission"} <= set(channels)
    multiple = channels["multiple"]
    single = channels["single"]
    assert multiple.shape == (24, 32, 3)
    assert multiple.sum() > 0.05 * single.sum() > 0  # multiple scattering is there
    assert (tmp_path / "out.png").stat().st_size > 100
    sheet = subprocess.run(["oiiotool", "--info", str(tmp_path / "sheet.png")], capture_output=True, text=True)
    assert "128 x   24" in sheet.stdout or "128 x 24" in sheet.stdout  # four 32 x 24 panels


def test_output_moves_the_scenes_preview_beside_the_exr(tmp_path):
    """-o without --preview writes the scene's preview beside the EXR, named after it, not by the
    scene file; without -o the scene's paths hold."""
    scene_dir = tmp_path / "scene"
    out_dir = tmp_path / "out"
    scene_dir.mkdir()
    out_dir.mkdir()
    spec = json.loads(json.dumps(SMALL_CLOUD))
    spec["output"] = {"exr": "cloud.exr", "preview": "cloud.jpg"}
    scene = write_scene(scene_dir, spec)
    result = run("render", scene, "-o", out_dir / "frame.exr", "-q")
    assert result.returncode == 0, result.stderr
    assert (out_dir / "frame.exr").exists() and (out_dir / "frame.jpg").stat().st_size > 100
    assert not (scene_dir / "cloud.jpg").exists() and not (scene_dir / "cloud.exr").exists()
    result = run("render", scene, "-q")
    assert result.returncode == 0, result.stderr
    assert (scene_dir / "cloud.exr").exists() and (scene_dir / "cloud.jpg").exists()


def test_anisotropy_brightens_a_backlit_cloud(tmp_path):
    """shading.anisotropy reaches the renderer: a cloud lit from behind, seen against the light,
    is brighter scattering forward than isotropically (and darker scattering backward)."""
    scene = write_scene(tmp_path, SMALL_CLOUD)
    means = {}
    for g in (-0.5, 0.0, 0.85):
        out = tmp_path / f"g{g}.exr"
        result = run("render", scene, "-o", out, "-q", "--set", "lights=[{\"type\": \"distant\", \"direction\": [0, 0, 1]}]",
                     "--set", f"shading.anisotropy={g}", "--set", "multiple_scattering.enabled=false")
        assert result.returncode == 0, result.stderr
        means[g] = exr_channels(out)["single"].mean()
    assert means[0.85] > 2 * means[0.0] > 0 and means[-0.5] < 0.8 * means[0.0]


def test_set_overrides_values(tmp_path):
    scene = write_scene(tmp_path, SMALL_CLOUD)
    result = run("render", scene, "-o", tmp_path / "a.exr", "-q", "--set", "render.width=20",
                 "--set", "multiple_scattering.enabled=false", "--set", "lights.0.intensity=1")
    assert result.returncode == 0, result.stderr
    channels = exr_channels(tmp_path / "a.exr")
    assert channels["RGBA"].shape[1] == 20
    assert channels["multiple"].max() == 0


@pytest.mark.parametrize("override, fragment", [
    ("shading.densty_scale=2", "did you mean 'density_scale'"),
    ("shading.samples=2", "'samples' is not a shading parameter"),
    ("shading.density_scale=\"thick\"", "shading.density_scale: expected a number"),
    ("shading.absorption=[1,2]", "shading.absorption: expected a number or an array of three numbers"),
    ("render.width=0", "render.width: expected an integer"),
    ("render.samples=0", "'samples'"),
    ("lights.0.type=\"laser\"", "unknown light type 'laser'"),
    ("lights.0.position=[0,1,0]", "does not apply to a distant light"),
    ("camera.fov=200", "'fov'"),
    ("shading.anisotropy=1", "'anisotropy' (shading) is 1, outside its valid range (-1, 1)"),
    ("multiple_scattering.graph.iterations=1000000000", "'iterations'"),
    ("lightz=[]", "lightz: unknown section"),
    # Found by fuzz_scene: an index far past the end made the CLI allocate that many elements.
    ("lights.99999999999.intensity=1", "index 99999999999 is past the end of 'lights' (size 1)"),
    ("lights.5.intensity=1", "index 5 is past the end of 'lights' (size 1)"),
    ("extra.list.45777777777=1", "index 45777777777 is past the end of 'extra.list' (size 0)"),
    # Found by fuzz_scene (issue 20's harness): a '/' in a key split it into pointer tokens.
    ("extra/99999999999=1", "extra/99999999999: unknown section"),
    ("render.samples=1e300", "render.samples: expected an integer"),
    # Found by fuzz_scene: a value that is not JSON is a raw string, which may not be UTF-8;
    # showing it in the message threw (type_error 316) and aborted.
    ("shading=\udca1x", "shading: expected an object"),
    ("render.samples=18446744073709551615", "render.samples: expected an integer"),
    ("lights.0.intensity=1e999", "lights[0].intensity: expected a number"),
    ("render.samples=" + "[" * 50000 + "]" * 50000, "nested deeper than 256 levels"),
    ("a." * 300 + "b=1", "more than 256 parts"),
    ("render.quadrature=fancy", "parameter 'quadrature' is 'fancy'; expected unbiased or legacy"),
    ("multiple_scattering.graph.dart_region=everywhere", "parameter 'dart_region' is 'everywhere'; expected active or box"),
    ("shading.scatter_mask_density=0", "scatter_mask_density"),
    ("lights.0.color_space=ACEScg", "its spaces are 'Linear Rec.709', 'sRGB', 'Raw'"),
])
def test_bad_values_name_the_key(tmp_path, override, fragment):
    scene = write_scene(tmp_path, SMALL_CLOUD)
    result = run("render", scene, "-o", tmp_path / "x.exr", "-q", "--set", override)
    assert result.returncode == 2, result.stderr
    assert fragment in result.stderr
    assert not (tmp_path / "x.exr").exists()


def test_syntax_errors_give_line_and_column(tmp_path):
    scene = write_scene(tmp_path, '{\n  "volume": {"procedural": "cloud"},\n  "shading": {"density_scale": 2,,}\n}\n')
    result = run("render", scene, "-q")
    assert result.returncode == 2
    assert f"{scene}:3:" in result.stderr


# Issue 20: two scene files that crashed the command line (SIGABRT on an uncaught exception,
# SIGSEGV from recursion over a deep document); both are now input errors with their position.
def test_a_number_out_of_range_is_an_error_at_its_line_and_column(tmp_path):
    text = json.dumps(SMALL_CLOUD, indent=2).replace('"intensity": 3.0', '"intensity": 1e400')
    line = next(i for i, l in enumerate(text.splitlines(), 1) if "1e400" in l)
    column = text.splitlines()[line - 1].index("1e400") + 1
    result = run("render", write_scene(tmp_path, text), "-o", tmp_path / "x.exr", "-q")
    assert result.returncode == 2, result.stderr
    assert f"scene.json:{line}:{column}: number overflow parsing '1e400'" in result.stderr


def test_deep_nesting_is_refused_before_it_exhausts_the_stack(tmp_path):
    depth = 300_000  # 1.2 MB; the recursion over it overflowed an 8 MB stack
    scene = write_scene(tmp_path, '{"a": ' + "[" * depth + "]" * depth + "}")
    result = run("render", scene, "-o", tmp_path / "x.exr", "-q")
    assert result.returncode == 2, result.stderr
    assert "scene.json:1:262: nested deeper than 256 levels" in result.stderr
    # Brackets inside strings and comments are not nesting.
    text = json.dumps({**SMALL_CLOUD, "description": "[" * 1000}).replace("{", "{ // [[[[[[\n", 1)
    assert run("render", write_scene(tmp_path, text, "ok.json"), "-o", tmp_path / "ok.exr", "-q").returncode == 0


@pytest.mark.parametrize("name", sorted(p.name for p in (ROOT / "tests/fuzz/regressions").glob("scene_*.json")))
def test_fuzz_regression_scenes_are_input_errors(tmp_path, name):
    result = run("render", ROOT / "tests/fuzz/regressions" / name, "-o", tmp_path / "x.exr", "-q")
    assert result.returncode == 2, result.stderr
    assert f"{name}:" in result.stderr


def test_an_index_under_a_null_value_is_refused(tmp_path):
    """Found by fuzz_scene: an index below a null value made nlohmann turn the null into an
    array padded up to the index (std::bad_alloc)."""
    scene = write_scene(tmp_path, {**SMALL_CLOUD, "description": None})
    result = run("render", scene, "-o", tmp_path / "x.exr", "-q", "--set", "description.18446744073709=1")
    assert result.returncode == 2, result.stderr
    assert "index 18446744073709 is past the end of 'description' (size 0)" in result.stderr


def test_scene_files_over_the_size_limit_are_refused(tmp_path):
    huge = tmp_path / "huge.json"
    with open(huge, "wb") as f:
        f.truncate(65 << 20)  # sparse: no disk used
    result = run("render", huge, "-q")
    assert result.returncode == 2, result.stderr
    assert "larger than 64 MB" in result.stderr
    assert run("render", tmp_path, "-q").returncode == 1  # a directory


@pytest.mark.parametrize("path, fragment", [
    ("/dev/zero", "is not a regular file"),  # OIIO's readers used to read it for ever
    (".", "is not a regular file"),
    ("absent.exr", "cannot open image"),
])
def test_bad_environment_maps_are_errors(tmp_path, path, fragment):
    scene = write_scene(tmp_path, {**SMALL_CLOUD, "lights": [{"type": "environment", "map": path}]})
    result = run("render", scene, "-o", tmp_path / "x.exr", "-q")
    assert result.returncode == 1, result.stderr
    assert "lights[0]" in result.stderr and fragment in result.stderr, result.stderr


def test_exrs_need_no_image_plugin_and_previews_name_the_missing_one(tmp_path):
    scene = write_scene(tmp_path, SMALL_CLOUD)
    missing = {"LIGHTGRAPH_IMAGE_PLUGIN": str(tmp_path / "nowhere.so")}
    result = run("render", scene, "-o", tmp_path / "x.exr", "-q", env=missing)
    assert result.returncode == 0, result.stderr
    assert "RGBA" in exr_channels(tmp_path / "x.exr")
    result = run("render", scene, "-o", tmp_path / "y.exr", "--preview", tmp_path / "y.png", "-q", env=missing)
    assert result.returncode == 1, result.stderr
    assert "needs LightGraph's OpenImageIO plugin" in result.stderr, result.stderr
    assert "nowhere.so: absent" in result.stderr, result.stderr
    assert not (tmp_path / "y.exr").exists()  # refused before any work


def test_light_caches_are_kept_in_a_file_between_runs(tmp_path):
    caches = tmp_path / "caches.vdb"
    scene = write_scene(tmp_path, {**SMALL_CLOUD, "render": {**SMALL_CLOUD["render"], "light_cache": str(caches)}})
    first = run("render", scene, "-o", tmp_path / "a.exr", "-v")
    assert first.returncode == 0, first.stderr
    assert caches.stat().st_size > 0 and "light caches: read" not in first.stdout
    second = run("render", scene, "-o", tmp_path / "b.exr", "-v")
    assert second.returncode == 0, second.stderr
    assert "light caches: read" in second.stdout, second.stdout
    a, b = exr_channels(tmp_path / "a.exr"), exr_channels(tmp_path / "b.exr")
    assert all(a[k].tobytes() == b[k].tobytes() for k in a)
    # Another sun: the file is another scene's, so it is rebuilt (and says so).
    relit = run("render", scene, "-o", tmp_path / "c.exr", "--set", "lights.0.direction=[0.5,-1,0.3]")
    assert relit.returncode == 0, relit.stderr
    assert "built for another set of lights" in relit.stderr and "rebuilding" in relit.stderr, relit.stderr
    # A file that is not light caches is an error and stays as it was.
    other = tmp_path / "ms.vdb"
    made = run("bake", scene, "-o", other)
    assert made.returncode == 0, made.stderr
    before = other.read_bytes()
    result = run("render", scene, "-o", tmp_path / "d.exr", "--set", f'render.light_cache="{other}"')
    assert result.returncode == 1 and "not a LightGraph light-cache file" in result.stderr, result.stderr
    assert other.read_bytes() == before


def test_output_paths_are_checked_before_any_work(tmp_path):
    cache = tmp_path / "ms.vdb"
    scene = write_scene(tmp_path, {**SMALL_CLOUD, "multiple_scattering": {"cache": str(cache)}})
    for args, code, fragment in [
        (["-o", tmp_path / "missing" / "x.exr"], 1, "directory '%s' does not exist" % (tmp_path / "missing")),
        (["-o", tmp_path / "x.xyz"], 2, "no image format writes '.xyz'"),
        (["-o", tmp_path / "x.exr", "--preview", tmp_path / "missing" / "x.png"], 1, "does not exist"),
        (["-o", tmp_path / "x.exr", "--contact-sheet", tmp_path / "sheet"], 2, "no file extension"),
        (["-o", tmp_path / "x.exr", "--set", f"multiple_scattering.cache={tmp_path}/missing/ms.vdb"], 1,
         "multiple_scattering.cache: cannot write"),
    ]:
        result = run("render", scene, *args, "-q")
        assert result.returncode == code, (args, result.stderr)
        assert fragment in result.stderr, (args, result.stderr)
        assert not cache.exists(), "the bake ran before the output path was checked"
    result = run("bake", scene, "-o", tmp_path / "missing" / "ms.vdb", "-q")
    assert result.returncode == 1 and "does not exist" in result.stderr, result.stderr


def test_missing_files_are_runtime_errors(tmp_path):
    scene = write_scene(tmp_path, {"volume": {"file": "nowhere.vdb"}})
    result = run("render", scene, "-q")
    assert result.returncode == 1
    assert "volume.file" in result.stderr and "nowhere.vdb" in result.stderr
    assert run("render", tmp_path / "absent.json").returncode == 1


def test_usage_errors_exit_2():
    assert run().returncode == 2
    assert run("render").returncode == 2
    assert run("render", "x.json", "--no-such-flag").returncode == 2
    assert run("render", "--help").returncode == 0
    assert run("--version").stdout.strip() != ""


def test_bake_writes_a_grid_that_render_reuses(tmp_path):
    scene = dict(SMALL_CLOUD, multiple_scattering={"graph": {"iterations": 2}, "cache": "ms.vdb"})
    path = write_scene(tmp_path, scene)
    result = run("bake", path, "-o", tmp_path / "baked.vdb", "-q")
    assert result.returncode == 0, result.stderr
    info = run("info", tmp_path / "baked.vdb")
    assert info.returncode == 0 and "ms" in info.stdout and "vec3s" in info.stdout
    first = run("render", path, "-o", tmp_path / "1.exr", "-v")
    assert first.returncode == 0 and "create-graph" in first.stdout
    assert (tmp_path / "ms.vdb").exists()  # the cache, beside the scene
    second = run("render", path, "-o", tmp_path / "2.exr", "-v")
    assert second.returncode == 0 and "read" in second.stdout and "create-graph" not in second.stdout
    a = exr_channels(tmp_path / "1.exr")["multiple"]
    b = exr_channels(tmp_path / "2.exr")["multiple"]
    assert (a == b).all()


def test_bake_for_a_host_writes_the_density_and_the_emission_grid(tmp_path):
    path = write_scene(tmp_path, dict(SMALL_CLOUD, multiple_scattering={"graph": {"iterations": 2}}))
    result = run("bake", path, "-o", tmp_path / "host.vdb", "--for-host", "-q")
    assert result.returncode == 0, result.stderr
    info = run("info", tmp_path / "host.vdb")
    assert info.returncode == 0, info.stderr
    names = {line.split()[0] for line in info.stdout.splitlines() if line.strip()}
    assert {"ms", "ms_emission", "density"} <= names, info.stdout
    plain = run("bake", path, "-o", tmp_path / "plain.vdb", "-q")
    assert plain.returncode == 0 and "ms_emission" not in run("info", tmp_path / "plain.vdb").stdout


def test_info_lists_grids():
    plume = DATA / "plume_f050.vdb"
    if not plume.exists():
        pytest.skip("shared data not available")
    result = run("info", plume)
    assert result.returncode == 0
    assert "100555 active voxels" in result.stdout
    assert "velocity" in result.stdout and "vec3s" in result.stdout
    assert run("info", "/nonexistent.vdb").returncode == 1


ACES = pathlib.Path(os.environ.get("LG_ACES_CONFIG", "/nonexistent"))
needs_aces = pytest.mark.skipif(not ACES.is_file(), reason="LG_ACES_CONFIG is not a written ACES config")


def test_info_ocio_lists_the_builtin_config():
    result = run("info", "--ocio")
    assert result.returncode == 0, result.stderr
    assert "built-in" in result.stdout and "working space (scene_linear): Linear Rec.709" in result.stdout
    assert "  sRGB\n    Standard\n    Raw" in result.stdout
    assert run("info").returncode == 2  # neither a file nor --ocio
    missing = run("info", "--ocio", "--color-config", "/nonexistent.ocio")
    assert missing.returncode == 1 and "cannot open" in missing.stderr


@needs_aces
def test_info_ocio_lists_the_aces_config():
    result = run("info", "--ocio", "--color-config", ACES)
    assert result.returncode == 0, result.stderr
    assert "working space (scene_linear): ACEScg" in result.stdout
    assert "  sRGB - Display\n    ACES 1.0 - SDR Video" in result.stdout
    assert "ACES 1.3 Reference Gamut Compression" in result.stdout
    assert result.stderr == ""  # the written config loads without OpenColorIO warnings


@needs_aces
def test_render_in_acescg_from_the_scene_or_the_command_line(tmp_path):
    """A scene naming the ACES config renders in ACEScg (its EXR says so) and its preview takes
    the display, view and look from the command line; the flag --color-config does the same for
    a scene that names none, and a bad view is an input error listing the valid ones."""
    lights = [{"type": "distant", "direction": [0.5, -1, -0.3], "intensity": 3.0,
               "color": [1.0, 0.6, 0.3], "color_space": "lin_srgb"}]
    scene = dict(SMALL_CLOUD, lights=lights, multiple_scattering={"enabled": False})
    in_file = write_scene(tmp_path, dict(scene, color_config=str(ACES)), "aces.json")
    result = run("render", in_file, "-o", tmp_path / "a.exr", "--preview", tmp_path / "a.png", "-q",
                 "--display", "Rec.1886 Rec.709 - Display", "--view", "ACES 1.0 - SDR Video",
                 "--look", "ACES 1.3 Reference Gamut Compression")
    assert result.returncode == 0, result.stderr
    with OpenEXR.File(str(tmp_path / "a.exr")) as f:
        assert f.header()["colorSpace"] == "ACEScg"
    flagged = run("render", write_scene(tmp_path, scene), "-o", tmp_path / "b.exr", "-q", "--color-config", ACES)
    assert flagged.returncode == 0, flagged.stderr
    assert (exr_channels(tmp_path / "a.exr")["RGBA"] == exr_channels(tmp_path / "b.exr")["RGBA"]).all()
    builtin = run("render", write_scene(tmp_path, dict(scene, lights=[dict(lights[0], color_space="")])),
                  "-o", tmp_path / "c.exr", "-q")
    assert builtin.returncode == 0, builtin.stderr
    assert not (exr_channels(tmp_path / "a.exr")["RGBA"] == exr_channels(tmp_path / "c.exr")["RGBA"]).all()
    bad = run("render", in_file, "-o", tmp_path / "d.exr", "--preview", tmp_path / "d.png", "-q", "--view", "Filmic")
    assert bad.returncode == 2 and "ACES 1.0 - SDR Video" in bad.stderr
    unknown = run("render", write_scene(tmp_path, dict(scene, color_config=3)), "-q")
    assert unknown.returncode == 2 and "color_config" in unknown.stderr


@needs_aces
def test_library_warnings_reach_stderr_and_info_lines_need_verbose(tmp_path):
    """The library's log lines reach the command line's user: a light colour that the working
    space cannot hold (an ACES2065-1 primary outside ACEScg) is clamped with a warning on
    stderr, even with -q; info lines (the light caches') only with -v."""
    lights = [{"type": "distant", "direction": [0.5, -1, -0.3], "intensity": 3.0,
               "color": [0.0, 0.0, 1.0], "color_space": "ACES2065-1"}]
    scene = write_scene(tmp_path, dict(SMALL_CLOUD, lights=lights, color_config=str(ACES),
                                       multiple_scattering={"enabled": False}))
    quiet = run("render", scene, "-o", tmp_path / "q.exr", "-q")
    assert quiet.returncode == 0, quiet.stderr
    assert "lightgraph: warning:" in quiet.stderr and "was clamped" in quiet.stderr
    assert "lightgraph: info:" not in quiet.stderr
    verbose = run("render", scene, "-o", tmp_path / "v.exr", "-v")
    assert verbose.returncode == 0, verbose.stderr
    assert "lightgraph: info: light caches:" in verbose.stderr


def test_params_lists_the_registry_and_matches_the_docs():
    text = run("params")
    assert text.returncode == 0
    for name in ("density_scale", "iterations", "points_per_kernel", "primary_step", "scatter_scale"):
        assert name in text.stdout
    markdown = run("params", "--format", "markdown")
    assert markdown.stdout == (ROOT / "docs" / "parameters.md").read_text(), \
        "docs/parameters.md is stale: regenerate it with `lightgraph params --format markdown`"
    assert run("params", "--scope", "nothing").returncode == 2
    only_graph = run("params", "--scope", "graph").stdout
    assert "iterations" in only_graph and "primary_step" not in only_graph


def test_demo_renders(tmp_path):
    result = run("demo", "-o", tmp_path / "d.exr", "--preview", tmp_path / "d.png", "--width", 32, "--height", 24,
                 "--resolution", 32, "--iterations", 2, "--samples", 1, "-q")
    assert result.returncode == 0, result.stderr
    assert "multiple" in exr_channels(tmp_path / "d.exr")


@pytest.mark.parametrize("name", ["cloud", "cloud_backlit", "plume", "fire"])
def test_example_scenes_render(tmp_path, name):
    scene = ROOT / "examples" / "scenes" / f"{name}.json"
    if not name.startswith("cloud") and not (DATA / "plume_f050.vdb").exists():
        pytest.skip("shared data not available")
    result = run("render", scene, "-o", tmp_path / "e.exr", "--preview", tmp_path / "e.png", "-q",
                 "--set", "render.width=24", "--set", "render.height=32", "--set", "render.samples=1",
                 "--set", "multiple_scattering.graph.iterations=2", "--set", "multiple_scattering.cache=\"\"")
    assert result.returncode == 0, result.stderr
    rgba = exr_channels(tmp_path / "e.exr")["RGBA"]
    assert rgba[..., 3].max() > 0.1  # the volume is in view


def test_render_on_a_dask_cluster_equals_the_local_render(tmp_path):
    """`lightgraph render --dask ADDRESS` hands over to lightgraph.farm (the Python binding):
    tiles and the split bake run on the cluster, and the EXR equals the local one."""
    distributed = pytest.importorskip("distributed")
    pytest.importorskip("lightgraph.farm")
    scene = write_scene(tmp_path, {**SMALL_CLOUD, "multiple_scattering": {"graph": {"iterations": 3}},
                                   "output": {"preview": "scene.png"}})
    local = run("render", scene, "-o", tmp_path / "local.exr", "-q")
    assert local.returncode == 0, local.stderr
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None, silence_logs=40) as cluster:
        env = {**os.environ, "LIGHTGRAPH_PYTHON": os.environ.get("LIGHTGRAPH_PYTHON", str(ROOT / ".venv/bin/python"))}
        remote = subprocess.run([CLI, "render", str(scene), "--dask", cluster.scheduler_address, "-o",
                                 str(tmp_path / "farm.exr")], capture_output=True, text=True, timeout=300, env=env)
    assert remote.returncode == 0, remote.stderr
    assert "tiles" in remote.stderr and "bake" in remote.stderr  # progress from the cluster
    a, b = exr_channels(tmp_path / "local.exr"), exr_channels(tmp_path / "farm.exr")
    assert set(a) == set(b)
    for name in a:
        assert a[name].tobytes() == b[name].tobytes(), name
    assert a["multiple"].max() > 0
    # -o moves the scene's preview beside the EXR on the farm as on the command line
    assert (tmp_path / "local.png").exists() and (tmp_path / "farm.png").exists()
    assert not (tmp_path / "scene.png").exists()
    bad = subprocess.run([CLI, "render", str(scene), "--dask", "tcp://127.0.0.1:1", "-o", str(tmp_path / "x.exr"), "-q"],
                         capture_output=True, text=True, timeout=120, env={**env, "DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT": "3s"})
    assert bad.returncode == 1 and "lightgraph:" in bad.stderr
