"""Light caches on disk against building them: the demo cloud at 128^3 (density scale 128),
one sun, then a sun and a sky. For each: building and writing the caches
(Scene.write_light_caches on a scene that has none), then reading them into a scene built anew
(Scene.read_light_caches, the density hash included), and the file's size.

    .venv/bin/python bench/light_cache_file.py [RUNS]
"""
import os
import sys
import tempfile
import time

import lightgraph as lg


def main() -> None:
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 2
    ctx = lg.Context()
    volume = lg.Volume.procedural("cloud", resolution=128, context=ctx)
    sun = lg.DistantLight(direction=(-0.3, -0.3, 0.0), intensity=3, context=ctx)
    sky = lg.EnvironmentLight(color=(0.3, 0.4, 0.6), context=ctx)
    with tempfile.TemporaryDirectory() as out:
        path = os.path.join(out, "caches.vdb")
        for name, lights in (("sun", [sun]), ("sun+sky", [sun, sky])):
            for _ in range(runs):
                built = lg.Scene(volume, lights, density_scale=128.0, context=ctx)
                start = time.perf_counter()
                built.write_light_caches(path, context=ctx)
                write = time.perf_counter() - start
                fresh = lg.Scene(volume, lights, density_scale=128.0, context=ctx)
                start = time.perf_counter()
                fresh.read_light_caches(path, context=ctx)
                read = time.perf_counter() - start
                print(f"{name}: build + write {write:.3f} s, read {read:.3f} s ({write / read:.0f}x), "
                      f"file {os.path.getsize(path) / 1e6:.1f} MB")


if __name__ == "__main__":
    main()
