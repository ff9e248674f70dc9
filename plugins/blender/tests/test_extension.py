"""The add-on as a Blender extension: plugins/blender/build_extension.py zips it with the
lightgraph wheel of the packaging test (LG_LIGHTGRAPH_WHEEL), and the zip installs into a fresh
user directory of the PyPI bpy through Blender's own Install from Disk, where it bakes and renders
with the wheel's library and not the venv's package (extension_driver.py)."""
import os
import subprocess
import sys
import sysconfig
import tomllib
import zipfile
from pathlib import Path

import pytest

pytest.importorskip("bpy")
import build_extension  # noqa: E402

HERE = Path(__file__).resolve().parent


@pytest.fixture(scope="module")
def wheel():
    path = os.environ.get("LG_LIGHTGRAPH_WHEEL")
    if not path:
        pytest.skip("LG_LIGHTGRAPH_WHEEL names the packaging test's wheel (ctest test_blender_extension)")
    matches = sorted(Path(path).parent.glob(Path(path).name))
    assert matches, f"no wheel matches {path}"
    return matches[-1]


def test_the_zip_holds_the_manifest_the_addon_and_its_wheels(wheel, tmp_path):
    archive = build_extension.build(tmp_path, wheel)
    with zipfile.ZipFile(archive) as zf:
        names = set(zf.namelist())
        manifest = tomllib.loads(zf.read("blender_manifest.toml").decode())
    assert {"blender_manifest.toml", "__init__.py", "convert.py"} <= names
    assert manifest["wheels"][0] == f"./wheels/{wheel.name}"
    assert all(w[2:] in names for w in manifest["wheels"])
    assert any("/cffi-" in w for w in manifest["wheels"])


def test_the_extension_installs_from_disk_bakes_and_renders(wheel, tmp_path):
    archive = build_extension.build(tmp_path / "zip", wheel)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "LD_LIBRARY_PATH")}
    env["BLENDER_USER_RESOURCES"] = str(tmp_path / "blender")
    run = subprocess.run([sys.executable, "-S", str(HERE / "extension_driver.py"), str(archive), str(tmp_path / "run"),
                          sysconfig.get_paths()["purelib"]],
                         env=env, capture_output=True, text=True, timeout=600)
    print(run.stdout[-4000:], run.stderr[-4000:])
    assert run.returncode == 0, run.stderr[-4000:]
    assert "baked and rendered through the extension" in run.stdout
