#!/usr/bin/env python3
"""Our legacy mode against the original LightGraph's own renders (../shared/data/original/).

usage: compare.py [--cli build/examples/lightgraph] [--iter N] [--out DIR] [LINE ...]

Renders each `.line` (the original's whole command line) with `lightgraph render` and prints,
per term (direct, scatter, emission, beauty), the mean ratio ours / original and the relative
RMSE inside the volume (pixels whose original alpha exceeds 0.01), as issue 16 measures them.
"""
import argparse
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


def render(cli, line_file, out_dir, extra):
    args = shlex.split(line_file.read_text())
    out = out_dir / (line_file.stem + "_ours.exr")
    if "-exrOut" in args:
        args[args.index("-exrOut") + 1] = str(out)
    else:
        args += ["-exrOut", str(out)]
    subprocess.run([cli, "render", *args, *extra], check=True, cwd=ROOT)
    return out


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--cli", default=str(ROOT / "build/examples/lightgraph"))
    parser.add_argument("--out", default="/tmp/legacy_compare")
    parser.add_argument("--set", action="append", default=[], help="extra flags appended to the line")
    parser.add_argument("lines", nargs="*")
    a = parser.parse_args()
    out_dir = pathlib.Path(a.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    lines = [pathlib.Path(p) for p in a.lines] or sorted(ORIGINAL.glob("*.line"))
    extra = [w for s in a.set for w in shlex.split(s)]
    for line in lines:
        theirs = layers(ORIGINAL / f"orig_{line.stem}.exr")
        ours = layers(render(a.cli, line, out_dir, extra))
        rows, alpha = compare(ours, theirs)
        text = ", ".join(f"{t} x{r:.3f} ({e:.3f})" for t, (r, e) in rows.items())
        print(f"{line.stem}: alpha x{alpha:.4f}; {text}")


if __name__ == "__main__":
    sys.exit(main())
