"""Builds the Blender extension zip of the add-on: lightgraph_blender/ with its manifest, the
lightgraph wheel (bindings/python, which ships liblightgraph) and the wheels it needs that Blender
does not bundle (cffi and its pycparser; Blender has numpy). The zip installs with Blender's
Preferences > Get Extensions > Install from Disk, and nothing else.

    python plugins/blender/build_extension.py OUT_DIR [--wheel lightgraph-....whl]

Without --wheel, the lightgraph wheel is built from this tree with `pip wheel` (CMake builds the
library). The wheels are for the Python running this script, which must be Blender's (3.11 for
Blender 4.2-5.0).
"""
import argparse
import subprocess
import sys
import tempfile
import tomllib
import zipfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ADDON = HERE / "lightgraph_blender"
TREE = HERE.parents[1]
# Run-time dependencies of the lightgraph wheel that Blender's Python lacks.
EXTRA_WHEELS = ["cffi>=1.16", "pycparser"]


def pip(*args):
    subprocess.run([sys.executable, "-m", "pip", "--disable-pip-version-check", *args], check=True)


def collect_wheels(directory: Path, lightgraph_wheel: Path | None) -> list[Path]:
    if lightgraph_wheel is None:
        pip("wheel", "-q", "--no-deps", "-w", str(directory), str(TREE / "bindings" / "python"))
        lightgraph_wheel = next(directory.glob("lightgraph-*.whl"))
    pip("download", "-q", "--only-binary=:all:", "--no-deps", "-d", str(directory), *EXTRA_WHEELS)
    others = sorted(w for w in directory.glob("*.whl") if w.name != lightgraph_wheel.name)
    return [lightgraph_wheel, *others]


def manifest_with_wheels(wheels: list[Path]) -> str:
    """The tree's manifest plus the `wheels` entry (checked to parse, as Blender will)."""
    text = (ADDON / "blender_manifest.toml").read_text()
    entries = ", ".join(f'"./wheels/{w.name}"' for w in wheels)
    # Top-level keys must precede the first table ([permissions]).
    head, table, rest = text.partition("\n[")
    text = f"{head}\nwheels = [{entries}]\n{table}{rest}"
    manifest = tomllib.loads(text)
    version = manifest["version"]
    if not wheels[0].name.startswith(f"lightgraph-{version}-"):
        raise SystemExit(f"{wheels[0].name} is not lightgraph {version}, the manifest's version")
    return text


def build(out_dir: Path, lightgraph_wheel: Path | None) -> Path:
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as scratch:
        wheel_dir = Path(scratch)
        if lightgraph_wheel is not None:
            lightgraph_wheel = lightgraph_wheel.resolve()
        wheels = collect_wheels(wheel_dir, lightgraph_wheel)
        manifest = manifest_with_wheels(wheels)
        version = tomllib.loads(manifest)["version"]
        archive = out_dir / f"lightgraph-{version}-linux-x64.zip"
        with zipfile.ZipFile(archive, "w", compression=zipfile.ZIP_DEFLATED) as zf:
            zf.writestr("blender_manifest.toml", manifest)
            for source in sorted(ADDON.glob("*.py")):
                zf.write(source, source.name)
            for wheel in wheels:
                zf.write(wheel, f"wheels/{wheel.name}")
    return archive


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out_dir", type=Path)
    parser.add_argument("--wheel", type=Path, help="a lightgraph wheel already built (else pip wheel)")
    args = parser.parse_args()
    if args.wheel is not None and not args.wheel.is_file():
        parser.error(f"{args.wheel}: no such wheel")
    print(build(args.out_dir, args.wheel))


if __name__ == "__main__":
    main()
