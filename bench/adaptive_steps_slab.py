"""What adaptive camera steps cost in accuracy where light changes along a long, thin step: a
homogeneous slab 16 voxels thick (optical depth 1, albedo 0.5) seen from straight above and lit
from overhead or at 60 degrees, single scattering at the image centre against the closed form of
tests/c/test_physics.c, for fixed steps and several primary_optical_step values (256 spp).

Usage: .venv/bin/python bench/adaptive_steps_slab.py
"""
import math

import numpy as np

import lightgraph as lg


def slab_single_scattering(albedo, irradiance, tau, mu):
    k = 1 + 1 / mu
    return albedo * irradiance / (4 * math.pi) * (1 - math.exp(-tau * k)) / k


def main():
    h = 1 / 16
    nx, ny = int(8 / h), int(1 / h)
    volume = lg.Volume.from_dense(np.ones((nx, ny, 16), dtype=np.float32), h,
                                  origin=(-(nx - 1) * h / 2, -(ny - 1) * h / 2, 0.5 * h))
    camera = lg.Camera(position=(0, 0, 5), fov=2)
    variants = [("exact (no cache, fixed steps)", dict(shadow_cache="off", primary_step_max=1.0)),
                ("cache, fixed steps", dict(primary_step_max=1.0))]
    variants += [(f"cache, primary_optical_step {tau}", dict(primary_optical_step=tau)) for tau in (0.1, 0.2, 0.25, 0.5)]
    for name, direction, mu in (("overhead", (0, 0, -1), 1.0),
                                ("60 degrees", (math.sin(math.pi / 3), 0, -math.cos(math.pi / 3)), 0.5)):
        scene = lg.Scene(volume, [lg.DistantLight(direction=direction, intensity=2.0)],
                         absorption=(0.5,) * 3, scattering=(0.5,) * 3)
        expected = slab_single_scattering(0.5, 2.0, 1.0, mu)
        for label, params in variants:
            image = lg.render(scene, camera, 16, 16, aovs=("single",), samples=256, shadow_step=0.25, **params)
            got = image["single"][4:12, 4:12, 0].mean()
            print(f"{name:10} {label:34} {100 * (got / expected - 1):+6.2f}%")


if __name__ == "__main__":
    main()
