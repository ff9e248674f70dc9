"""The anisotropic reference test's figures over graph and bake seeds: the two g = 0.85 scenes at
64x36, 16 spp, against the committed references of tests/reference/ms, as
tests/reference/test_multiple_scattering.py renders them (its docstring and docs/trade.md quote
these ranges).

    .venv/bin/python bench/trade/anisotropic_seeds.py [SEEDS]   (default 4: seeds 0..3)
"""
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "reference"))
import lightgraph as lg  # noqa: E402
import test_multiple_scattering as t  # noqa: E402
import held_out  # noqa: E402  (importable once the test module put bench/trade on the path)

seeds = int(sys.argv[1]) if len(sys.argv) > 1 else 4
for name in ["cloud_g85", "cloud_back_g85"]:
    ref = t.reference(name)
    for seed in range(seeds):
        ctx = lg.Context()
        scene, camera = held_out.cases(1.0)[name].build(ctx)
        h, w = ref["ms"].shape
        msg = lg.Msg.bake(lg.Graph(scene, iterations=25, seed=seed, context=ctx), context=ctx, seed=seed)
        im = lg.render(scene, camera, w, h, aovs=("beauty", "multiple"), msg=msg, samples=16, context=ctx)
        mask = im["beauty"][..., 3] > 0.01
        ms, beauty = im["multiple"] @ t.LUMINANCE, im["beauty"][..., :3] @ t.LUMINANCE
        print(f"{name} seed {seed}: MS energy x{ms[mask].mean() / ref['ms'][mask].mean():.3f}, "
              f"MS error {t.rel_error(ms, ref['ms'], ref['ms_std'], mask):.3f}, "
              f"full error {t.rel_error(beauty, ref['full'], ref['full_std'], mask):.3f}")
