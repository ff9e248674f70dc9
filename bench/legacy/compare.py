#!/usr/bin/env python3
"""Our legacy mode against the original LightGraph's own renders (../shared/data/original/).

usage: compare.py [--cli build/examples/lightgraph] [--oracle ORIGINAL_MAIN] [--out DIR]
                  [--set "FLAGS"] [LINE ...]

Renders each `.line` (the original's whole command line, run from the project root) with
`lightgraph render` and prints, per term (direct, scatter, emission, beauty), the mean ratio
ours / original and the relative RMSE inside the volume (pixels whose original alpha exceeds
0.01), as issue 16 measures them. The original's render is `orig_<line>.exr` beside the line
(../shared/data/original/ has two), else, with --oracle (the original built as
../shared/data/original/README.md says), rendered into DIR first.
"""
import argparse
import json
import os
import pathlib
import shlex
import subprocess
import sys

import numpy as np
import OpenEXR

ROOT = pathlib.Path(__file__).resolve().parents[2]
ORIGINAL = ROOT.parent / "shared" / "data" / "original"
TERMS = ("direct", "scatter", "emission")


def layers(path):
    with OpenEXR.File(str(path), separate_channels=True) as f:
        ch = {k: v.pixels.astype(np.float64) for k, v in f.channels().items()}
    out = {"beauty": np.stack([ch[c] for c in "RGB"], -1), "alpha": ch["A"]}
    for term in TERMS:
        if f"{term}.R" in ch:
            out[term] = np.stack([ch[f"{term}.{c}"] for c in "RGB"], -1)
    return out


def compare(ours, theirs):
    inside = theirs["alpha"] > 0.01
    rows = {}
    for term in ("beauty",) + TERMS:
        a, b = ours.get(term), theirs.get(term)
        if a is None or b is None or not (b[inside].mean() > 1e-9):
            continue
        ratio = a[inside].mean() / b[inside].mean()
        rmse = np.sqrt(((a[inside] - b[inside]) ** 2).mean()) / b[inside].mean()
        rows[term] = (ratio, rmse)
    alpha = ours["alpha"].mean() / theirs["alpha"].mean()
    return rows, alpha


def with_output(args, out):
    args = list(args)
    if "-exrOut" in args:
        args[args.index("-exrOut") + 1] = str(out)
    else:
        args += ["-exrOut", str(out)]
    return args


def render(cli, line_file, out_dir, extra):
    out = out_dir / (line_file.stem + "_ours.exr")
    subprocess.run([cli, "render", *with_output(shlex.split(line_file.read_text()), out), *extra], check=True, cwd=ROOT)
    return out


def render_reseeded(cli, line_file, out_dir, extra, seed):
    """Ours again with other seeds (render, graph, vertex lighting): the noise of our estimate."""
    args = with_output(shlex.split(line_file.read_text()), out_dir / "unused.exr")
    scene = json.loads(subprocess.run([cli, "render", *args, *extra, "--print-scene"], check=True, cwd=ROOT,
                                      capture_output=True, text=True).stdout)
    scene["render"]["seed"] = seed
    scene["multiple_scattering"]["graph"]["seed"] = seed
    scene["multiple_scattering"]["bake"]["seed"] = seed
    scene["volume"]["file"] = str((ROOT / scene["volume"]["file"]).resolve())
    out = out_dir / f"{line_file.stem}_ours_seed{seed}.exr"
    scene["output"]["exr"] = str(out)
    path = out_dir / f"{line_file.stem}_seed{seed}.json"
    path.write_text(json.dumps(scene))
    subprocess.run([cli, "render", str(path), "-q"], check=True, cwd=ROOT)
    return out


def original(line_file, oracle, out_dir):
    beside = line_file.parent / f"orig_{line_file.stem}.exr"
    if beside.exists():
        return beside
    out = out_dir / f"orig_{line_file.stem}.exr"
    if not out.exists():
        if not oracle:
            sys.exit(f"{line_file}: no orig_{line_file.stem}.exr beside it; give --oracle")
        subprocess.run([oracle, *with_output(shlex.split(line_file.read_text()), out)], check=True, cwd=ROOT,
                       stdout=subprocess.DEVNULL)
    return out


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--cli", default=str(ROOT / "build/examples/lightgraph"))
    parser.add_argument("--oracle", default="", help="the original's executable, for lines without a render")
    parser.add_argument("--out", default="/tmp/legacy_compare")
    parser.add_argument("--set", action="append", default=[], help="extra flags appended to the line")
    parser.add_argument("--noise", action="store_true",
                        help="also render ours with other seeds: 'net' is the RMSE against the original net of "
                             "that (ours against ours measures twice our variance, as ours against theirs does)")
    parser.add_argument("lines", nargs="*")
    a = parser.parse_args()
    out_dir = pathlib.Path(a.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    lines = [pathlib.Path(p) for p in a.lines] or sorted(ORIGINAL.glob("*.line"))
    extra = [w for s in a.set for w in shlex.split(s)]
    for line in lines:
        theirs = layers(original(line.resolve(), a.oracle, out_dir))
        ours = layers(render(a.cli, line, out_dir, extra))
        rows, alpha = compare(ours, theirs)
        noise = {}
        if a.noise:
            again = layers(render_reseeded(a.cli, line.resolve(), out_dir, extra, 1))
            noise = {t: e for t, (r, e) in compare(again, ours)[0].items()}
        def cell(t, r, e):
            if t not in noise:
                return f"{t} x{r:.3f} ({e:.3f})"
            return f"{t} x{r:.3f} ({e:.3f}, noise {noise[t]:.3f}, net {np.sqrt(max(e * e - noise[t] ** 2, 0)):.3f})"
        text = ", ".join(cell(t, r, e) for t, (r, e) in rows.items())
        print(f"{line.stem}: alpha x{alpha:.4f}; {text}")


if __name__ == "__main__":
    sys.exit(main())
