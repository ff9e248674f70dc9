"""The original LightGraph command line through `lightgraph render`: the author's scene lines
(SPEC-lightgraph.md §11) with our volumes in place of theirs, the mapping onto our parameters,
and the original's undefined behaviour turned into clear errors."""
import os
import pathlib
import subprocess

import numpy as np
import OpenEXR
import pytest

CLI = os.environ.get("LIGHTGRAPH_CLI", "lightgraph")
DATA = pathlib.Path(os.environ.get("LG_TEST_DATA", "../shared/data"))
PLUME, FIRE = DATA / "plume_f050.vdb", DATA / "fire_f040.vdb"

pytestmark = pytest.mark.skipif(not PLUME.exists(), reason="shared data not available")

# SPEC §11, with {vdb} and {ibl} for the file paths.
SCENES = {
    "bunny": "-camPos 0,17,120 -vdbIn {vdb} -exrOut {out} -light env:0:1,1,1:1.0:20:{ibl} -ptsPerKernel 2 "
             "-scatterScale 2 -scatterDensityScale 0.35 -scatterDensityMin 0.025 -densityScale 1 -iter 100 -samples 3",
    "cloud": "-camPos 1312,64.19,46.88 -camRot 0.44,87.98,0 -camYRot 0 -focal 85 -vdbIn {vdb} -exrOut {out} "
             "-light dir:0:1,0.89,0.79:0.7:-41.80,-180,0.0 -light dir:0:0.05,0.10,0.15:0.35:0,1.05,0.0 "
             "-light dir:0:0.05,0.10,0.15:0.35:0,131,0.0 -ptsPerKernel 1 -scatterScale 3.0 -scatterDensityScale 0.5 "
             "-scatterDensityMin 0.025 -densityScale 0.1 -densityMax 0.25 -scatterDensityMaskPower 0.25 -iter 25 "
             "-primaryStep 1 -shadowStep 3 -volumeColor 1.0 -scattering 1.5 -cutoff 0.001",
    "explosion": "-camPos 0,22,150 -focal 50 -vdbIn {vdb} -exrOut {out} -light dir:45:1,0.89,0.79:0.7:-48.80,-311.86,0.0 "
                 "-light env:0:1,1,1:0.35:3:{ibl} -ptsPerKernel 2 -scatterScale 3.0 -scatterDensityScale 1.0 "
                 "-scatterDensityMin 0.025 -densityScale 0.5 -iter 500 -cutoff 0.0025 -primaryStep 1 -shadowStep 2 "
                 "-emissionScale 3 -scatterDensityMaskPower 1.0 -volumeColor 0.1 "
                 "-tempColorRamp 0.0,0.33,0.66,1.0/0,0,0:1.0,0.076,0.0:1.0,0.322,0.0:1.0,0.45,0.15/0.35/1.5 "
                 "-scattering 1.0,1.25,1.5 -samples 3",
    "godRays": "-camPos -159.63,42.10,-161.74 -camRot 3.58,-134.10,0.0 -focal 30 -vdbIn {vdb} -exrOut {out} "
               "-light dir:0:1,0.89,0.79:1.4:-48.80,-311.86,0.0 -light dir:0:0.05,0.1,0.15:0.25:0,-49.15,0.0 "
               "-light dir:0:0.05,0.1,0.15:0.25:0,-219.71,0.0 -ptsPerKernel 2 -scatterScale 3 -scatterDensityScale 1.0 "
               "-scatterDensityMin 0.05 -densityScale 0.35 -iter 25 -cutoff 0.001 -primaryStep 2 -shadowStep 6",
    "smokePlume": "-camPos 11.47,11.13,108.3 -camRot 4.7,0,0 -focal 50 -vdbIn {vdb} -exrOut {out} "
                  "-light dir:0:1,0.89,0.79:0.7:-48.80,105.6,0.0 -light dir:0:0.15,0.15,0.15:0.35:-11.64,-94.21,0.0 "
                  "-light dir:0:0.06,0.08,0.1:0.1:0,38.78,0.0 -ptsPerKernel 2 -scatterScale 2.0 -scatterDensityScale 1.0 "
                  "-scatterDensityMin 0.075 -densityScale 1.0 -densityMax 0.25 -iter 500 -primaryStep 1 -shadowStep 3 "
                  "-cutoff 0.0025 -volumeColor 0.8,0.9,1.0 -scattering 0.75,1.15,1.5 -samples 2",
    "snowSim": "-camPos -2.56,1.46,3.04 -camRot -17.73,-37.79,0 -focal 50 -vdbIn {vdb} -exrOut {out} "
               "-light dir:0:1,0.89,0.79:0.7:-48.80,-232.06,0.0 -light dir:0:0.05,0.10,0.15:0.35:-17.2,-61.78,0.0 "
               "-ptsPerKernel 5 -scatterScale 1.0 -scatterDensityScale 0.001 -scatterDensityMin 0.025 -densityScale 1.0 "
               "-densityMax 0.25 -iter 500 -primaryStep 1 -shadowStep 2 -volumeColor 1.0 -scattering 1.5 -samples 9",
}
LEGACY_CHANNELS = {"R", "G", "B", "A", "direct.R", "direct.G", "direct.B", "scatter.R", "scatter.G", "scatter.B",
                   "emission.R", "emission.G", "emission.B"}


@pytest.fixture(scope="module")
def ibl(tmp_path_factory):
    path = tmp_path_factory.mktemp("ibl") / "ibl.exr"
    sky = np.full((16, 32, 3), 0.5, dtype=np.float32)
    sky[:5] *= 3  # a brighter upper sky
    OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}, {"RGB": sky}).write(str(path))
    return path


def run(args, cwd=None):
    return subprocess.run([CLI, "render", *args], capture_output=True, text=True, cwd=cwd, timeout=600)


def channel_names(path):
    with OpenEXR.File(str(path), separate_channels=True) as f:
        return set(f.channels())


@pytest.mark.parametrize("name", sorted(SCENES))
def test_author_scene_lines_run(tmp_path, ibl, name):
    vdb = FIRE if name == "explosion" else PLUME
    line = SCENES[name].format(vdb=vdb, ibl=ibl, out=tmp_path / f"{name}.exr").split()
    # Repeated flags overwrite (SPEC §1.1): a small image and fewer iterations (each throws the
    # original's 10^6 darts); the explosion keeps 8, several per worker task, where the
    # original's per-task state aborted (SPEC §8 B1).
    line += ["-resWidth", "32", "-resHeight", "18", "-iter", "8" if name == "explosion" else "3"]
    result = run(line)
    assert result.returncode == 0, result.stderr
    assert channel_names(tmp_path / f"{name}.exr") == LEGACY_CHANNELS


ORIGINAL = DATA / "original"
ROOT = pathlib.Path(__file__).resolve().parents[2]


def legacy_layers(path):
    with OpenEXR.File(str(path), separate_channels=True) as f:
        ch = {k: v.pixels.astype(np.float64) for k, v in f.channels().items()}
    out = {"alpha": ch["A"], "beauty": np.stack([ch[c] for c in "RGB"], -1)}
    for term in ("direct", "scatter", "emission"):
        if f"{term}.R" in ch:
            out[term] = np.stack([ch[f"{term}.{c}"] for c in "RGB"], -1)
    return out


@pytest.mark.skipif(not (ORIGINAL / "plume_f050.line").exists(), reason="the original's renders are not available")
@pytest.mark.parametrize("name, terms", [("plume_f050", ("direct", "scatter")),
                                         ("fire_f040", ("direct", "scatter", "emission"))])
def test_published_lines_look_like_the_original(tmp_path, name, terms):
    """The original's own command lines, as it rendered them (25 iterations, its samples): every
    term's mean within 5% of the original's and its relative RMSE inside the volume within 10%
    (15% for multiple scattering), the beauty within 5% (bench/legacy/compare.py measures them)."""
    args = (ORIGINAL / f"{name}.line").read_text().split()
    args[args.index("-exrOut") + 1] = str(tmp_path / "ours.exr")
    result = run(args, cwd=ROOT)
    assert result.returncode == 0, result.stderr
    ours, theirs = legacy_layers(tmp_path / "ours.exr"), legacy_layers(ORIGINAL / f"orig_{name}.exr")
    inside = theirs["alpha"] > 0.01
    assert abs(ours["alpha"][inside].mean() / theirs["alpha"][inside].mean() - 1) < 0.03
    for term in ("beauty",) + terms:
        a, b = ours[term][inside], theirs[term][inside]
        ratio = a.mean() / b.mean()
        rmse = np.sqrt(((a - b) ** 2).mean()) / b.mean()
        assert abs(ratio - 1) <= 0.05, f"{term}: mean x{ratio:.3f}"
        if term != "beauty":
            assert rmse <= (0.15 if term == "scatter" else 0.10), f"{term}: in-volume RMSE {rmse:.3f}"


def test_print_scene_gives_the_mapped_scene(tmp_path):
    """--print-scene writes the scene file a line maps to (what a user converts scripts with)."""
    import json
    result = run(["-vdbIn", str(PLUME), "-exrOut", str(tmp_path / "x.exr"), "-iter", "7", "-densityScale", "2",
                  "--print-scene"])
    assert result.returncode == 0, result.stderr
    scene = json.loads(result.stdout)
    assert scene["multiple_scattering"]["graph"]["iterations"] == 7
    for section in ("render", ):
        assert scene[section]["quadrature"] == "legacy"
    assert scene["multiple_scattering"]["graph"]["quadrature"] == "legacy"
    assert scene["multiple_scattering"]["bake"]["quadrature"] == "legacy"
    assert not (tmp_path / "x.exr").exists()  # nothing rendered


def test_legacy_look_matches_the_mapping(tmp_path):
    """A camera on the plume: the image has the volume, single and multiple scattering."""
    out = tmp_path / "plume.exr"
    result = run(["-vdbIn", str(PLUME), "-exrOut", str(out), "-camPos", "1,1.2,6.5", "-resWidth", "48",
                  "-resHeight", "36", "-light", "dir:0:1,1,1:1:-60,30,0", "-iter", "8", "-densityScale", "0.3"])
    assert result.returncode == 0, result.stderr
    with OpenEXR.File(str(out)) as f:
        layers = {name: c.pixels.copy() for name, c in f.channels().items()}
    assert layers["RGBA"][..., 3].max() > 0.5
    assert layers["direct"].sum() > 0 and layers["scatter"].sum() > 0
    assert np.allclose(layers["RGBA"][..., :3], layers["direct"] + layers["scatter"] + layers["emission"], rtol=1e-5,
                       atol=1e-6)


def test_default_output_and_plain_words(tmp_path):
    vdb = tmp_path / "smoke.vdb"
    vdb.write_bytes(PLUME.read_bytes())
    result = run(["ignored-word", "-vdbIn", str(vdb), "-resWidth", "16", "-resHeight", "9", "-iter", "2"])
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "smoke.exr").exists()  # foo.vdb -> foo.exr


@pytest.mark.parametrize("args, fragment", [
    (["-camPos", "1,2"], "-camPos: '1,2' needs one or three"),
    (["-camPos", "1,2,"], "-camPos"),
    (["-absorption", "abc"], "-absorption: 'abc' is not a number"),
    (["-resWidth"], "-resWidth: needs a value"),
    (["-tempColorRamp", "0,0.7,0.5/0,0,0:1,1,1:1,0,0/0/1"], "positions must increase"),
    (["-tempColorRamp", "0,1/0,0,0/0/1"], "2 positions but 1 colours"),
    (["-light", "spot:0:1,1,1:1:0,0,0"], "'spot' is not a light type"),
    (["-light", "dir:0:1,1,1:1"], "expected dir:"),
    (["-exrOut", "out.png"], "must end in .exr"),
    (["-samples", "0"], "-samples: must be at least 1"),
    (["-iter", "0"], "-iter: must be at least 1"),
    (["-bogus"], "-bogus: is not a valid option"),
])
def test_undefined_behaviour_becomes_errors(tmp_path, args, fragment):
    result = run(["-vdbIn", str(PLUME), "-exrOut", str(tmp_path / "x.exr"), *args])
    assert result.returncode == 2, result.stderr
    assert fragment in result.stderr


def test_vdb_is_required(tmp_path):
    result = run(["-exrOut", str(tmp_path / "x.exr")])
    assert result.returncode == 2 and "-vdbIn: is required" in result.stderr
