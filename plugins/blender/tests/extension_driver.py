"""Installs the extension zip into the PyPI bpy the way Blender's "Install from Disk" does, then
bakes and renders the tests' plume with it. Run by test_extension.py as

    python -S extension_driver.py EXTENSION.zip OUT_DIR SITE_PACKAGES

with BLENDER_USER_RESOURCES pointing at an empty directory. `-S`: the venv's SITE_PACKAGES
is added below without its own lightgraph package, so the one imported is the extension's wheel."""
import site
import sys
from pathlib import Path


def site_packages_without_lightgraph(real: Path, view: Path):
    view.mkdir(parents=True)
    for entry in real.iterdir():
        if not entry.name.startswith("lightgraph"):  # the package and its dist-info
            (view / entry.name).symlink_to(entry)
    site.addsitedir(str(view))


def main(archive: Path, out: Path, site_packages: Path):
    site_packages_without_lightgraph(site_packages, out / "site-packages")
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    try:
        import lightgraph  # noqa: F401
    except ImportError:
        pass
    else:
        raise SystemExit(f"lightgraph is importable before the extension is installed: {lightgraph.__file__}")

    import bpy
    from scene import build_scene, render

    scene, obj = build_scene(out)
    scene.render.resolution_x, scene.render.resolution_y = 32, 18
    single, _ = render(scene, out, "single", samples=4, volume_bounces=0)

    result = bpy.ops.extensions.package_install_files(filepath=str(archive), repo="user_default",
                                                      enable_on_install=True)
    assert result == {"FINISHED"}, result
    import lightgraph
    extensions = Path(bpy.utils.user_resource("EXTENSIONS"))
    package = Path(lightgraph.__file__).resolve().parent
    assert extensions.resolve() in package.parents, f"lightgraph from {package}, not the extension's wheel"
    maps = Path("/proc/self/maps").read_text()
    loaded = {line.split()[-1] for line in maps.splitlines() if "liblightgraph" in line}
    assert loaded == {str(package / "liblightgraph.so.0")}, loaded
    print(f"extension's lightgraph {lightgraph.__version__} from {package}")

    bpy.context.view_layer.objects.active = obj
    assert bpy.ops.lightgraph.bake() == {"FINISHED"}
    assert {g.name for g in obj.data.grids} >= {"density", "ms"}
    with_lg, _ = render(scene, out, "lightgraph", samples=4)
    gain = with_lg.mean() / single.mean()
    print(f"baked and rendered through the extension: with LightGraph / single scattering = {gain:.3f}")
    assert gain > 1.05, "the extension's bake added no multiple scattering"


if __name__ == "__main__":
    main(*(Path(arg).resolve() for arg in sys.argv[1:4]))
