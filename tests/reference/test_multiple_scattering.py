"""Our multiple scattering (physical defaults, λ = 25, no per-scene parameter) against the small
committed Mitsuba 3 references of the four study scenes (tests/reference/ms, written by
make_ms_references.py). On luminance, inside the volume (alpha > 0.01), with the references'
own noise removed (E|x - r|^2 = |x - truth|^2 + var r):
  - the MS energy ratio is within 0.85-1.15 (the target 0.9-1.1, widened for the references' and
    our noise at 64x36);
  - the MS relative RMSE is at most 0.30 and the full image's at most 0.15 (targets 0.25 and 0.10
    at 480x270 in bench/trade/held_out.py; a small frame has fewer pixels to average noise over).
Also: the bake's own estimate of its error (lg_msg_quality) is finite and positive, and with
calibration off the same scenes miss by far more (so the test can fail)."""
import sys
from pathlib import Path

import numpy as np
import pytest

import lightgraph as lg

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1] / "bench" / "trade"))
import held_out  # noqa: E402  (the study scenes' single definition)

LUMINANCE = np.array([0.2126, 0.7152, 0.0722])


def reference(name):
    path = HERE / "ms" / f"{name}.npz"
    data = np.load(path)
    return {k: data[k].astype(np.float64) for k in ("full", "full_std", "ms", "ms_std")}


def rel_error(image, mean, std, mask):
    diff2 = (image - mean) ** 2 - std ** 2
    return float(np.sqrt(max(diff2[mask].mean(), 0.0)) / mean[mask].mean())


def render(name, ref, **bake):
    ctx = lg.Context()
    scene, camera = held_out.cases(1.0)[name].build(ctx)
    h, w = ref["ms"].shape
    graph = lg.Graph(scene, iterations=25, context=ctx)
    msg = lg.Msg.bake(graph, context=ctx, **bake)
    images = lg.render(scene, camera, w, h, aovs=("beauty", "multiple"), msg=msg, samples=16, context=ctx)
    mask = images["beauty"][..., 3] > 0.01
    assert mask.mean() > 0.05, "the volume covers too little of the frame for a comparison"
    return images["multiple"] @ LUMINANCE, images["beauty"][..., :3] @ LUMINANCE, mask, msg


@pytest.mark.parametrize("name", ["cloud", "plume", "fire", "thick"])
def test_multiple_scattering_matches_the_path_traced_reference(name):
    ref = reference(name)
    ms, beauty, mask, msg = render(name, ref)
    energy = ms[mask].mean() / ref["ms"][mask].mean()
    ms_error = rel_error(ms, ref["ms"], ref["ms_std"], mask)
    full_error = rel_error(beauty, ref["full"], ref["full_std"], mask)
    estimated = msg.quality("estimated_error")
    print(f"{name}: MS energy x{energy:.3f}, MS error {ms_error:.3f}, full error {full_error:.3f}, "
          f"bake's estimate {estimated:.3f}, graph alone x{msg.quality('graph_ratio'):.2f}")
    assert 0.85 <= energy <= 1.15
    assert ms_error <= 0.30
    assert full_error <= 0.15
    assert msg.quality("probes") > 1000
    assert np.isfinite(estimated) and 0 <= estimated < 1


@pytest.mark.parametrize("name", ["cloud_g85", "cloud_back_g85"])
def test_anisotropic_multiple_scattering_against_the_path_traced_reference(name):
    """The study's cloud at anisotropy 0.85, lit from the camera's side and from behind: the MSG's
    directional term (MsgGrid::flux, low) must keep the MS energy within 0.85-1.15 either way, as
    on the isotropic scenes (an isotropic lookup of the same fluence is x1.49 / x0.43 at 160x90,
    bench/trade/held_out.py). Measured over graph and bake seeds 0-3
    (bench/trade/anisotropic_seeds.py, 2026-12-24, the lights' next-event estimates by MIS and
    the probes' heavy tails spread): energy 0.96-0.995 on cloud_g85 and 0.935-0.97 on
    cloud_back_g85; MS error 0.12-0.145 and 0.18-0.185, full 0.11-0.13 and 0.16 (before those
    two, 2026-12-23: MS error 0.14-0.21 and 0.17-0.22).
    One von Mises-Fisher lobe for all the light (before the low orders were held apart) gave
    0.78-0.82 in energy from the sun's side and MS error 0.23-0.29, which these bounds refuse."""
    ref = reference(name)
    ms, beauty, mask, msg = render(name, ref)
    energy = ms[mask].mean() / ref["ms"][mask].mean()
    ms_error = rel_error(ms, ref["ms"], ref["ms_std"], mask)
    full_error = rel_error(beauty, ref["full"], ref["full_std"], mask)
    print(f"{name}: MS energy x{energy:.3f}, MS error {ms_error:.3f}, full error {full_error:.3f}")
    assert 0.85 <= energy <= 1.15
    assert ms_error <= 0.24
    assert full_error <= 0.20


def test_without_calibration_the_held_out_energy_is_off():
    """The uncalibrated graph estimate on the plume is far from the reference: the comparison
    above can fail, and the probes are what makes it pass."""
    ref = reference("plume")
    ms, _, mask, msg = render("plume", ref, calibration="off")
    assert msg.quality("probes") == 0
    energy = ms[mask].mean() / ref["ms"][mask].mean()
    ms_error = rel_error(ms, ref["ms"], ref["ms_std"], mask)
    print(f"plume uncalibrated: MS energy x{energy:.3f}, MS error {ms_error:.3f}")
    assert not (0.85 <= energy <= 1.15 and ms_error <= 0.30)


@pytest.mark.parametrize("phase, noise_bound", [({}, 0.01), ({"anisotropy": 0.85}, 0.03),
                                                ({"anisotropy": 0.8, "anisotropy_back": -0.4,
                                                  "anisotropy_back_weight": 0.3}, 0.011)],
                         ids=["isotropic", "g0.85", "two-lobe"])
def test_traced_bounces_match_a_brute_force_path_tracer(phase, noise_bound):
    """ms_bounces = 24 on a homogeneous box of albedo 0.6, isotropic and anisotropic (the walks
    then draw every direction from the phase, the first around the camera ray, and weigh their
    next-event estimates by it): the MSG then only stands for light
    scattered 25 times or more (≈ 0.6^24 of it, 5e-6), so the traced estimator's mean must equal
    Mitsuba's brute-force multiple scattering (full − max_depth 2) within three standard errors
    of the two means (per-pixel variances from independent halves), plus the 1% that the single
    scattering comparison (test_mitsuba.py) allows for our primary-step quadrature. The mean's
    relative standard error is bounded too: with the sun's next-event estimates following the
    walk's directions alone it was 0.55% / 4.3% / 1.4%, with the phase about the sun in their
    mixture (MediumWalk::guidedDirect) 0.55% / 1.9% / 0.8%."""
    from lightgraph import mitsuba as lgmi

    ctx = lg.Context()
    density = np.full((12, 12, 12), 3.0, dtype=np.float32)
    volume = lg.Volume.from_dense(density, 1 / 12, (-0.5, -0.5, -0.5), context=ctx)
    scene = lg.Scene(volume, [lg.DistantLight(direction=(0.4, -1, -0.25), intensity=2.0, context=ctx)],
                     scattering=(0.96,) * 3, absorption=(0.64,) * 3, context=ctx, **phase)
    camera = lg.Camera(position=(1.2, 0.8, 2.6), look_at=(0, 0, 0), fov=45, context=ctx)
    w, h = 32, 24
    msg = lg.Msg.bake(lg.Graph(scene, iterations=4, context=ctx), context=ctx)
    ours = [lg.render(scene, camera, w, h, aovs=("multiple",), msg=msg, samples=128, seed=seed, ms_bounces=24,
                      context=ctx)["multiple"] @ LUMINANCE for seed in (1, 2)]
    full = [lgmi.render(scene, camera, w, h, spp=512, max_depth=-1, seed=s) @ LUMINANCE for s in (31, 32)]
    single = [lgmi.render(scene, camera, w, h, spp=512, max_depth=2, seed=s) @ LUMINANCE for s in (33, 34)]
    reference = [f - s for f, s in zip(full, single)]

    def mean_and_error(pair):
        mean = 0.5 * (pair[0] + pair[1])
        variance = 0.25 * (pair[0] - pair[1]) ** 2  # per pixel, of the mean of the two
        return float(mean.mean()), float(np.sqrt(variance.sum()) / variance.size)

    (m_ours, e_ours), (m_ref, e_ref) = mean_and_error(ours), mean_and_error(reference)
    tolerance = 3 * np.hypot(e_ours, e_ref) + 0.01 * m_ref
    print(f"traced bounces {m_ours:.6g} ± {e_ours:.2g}, path tracer {m_ref:.6g} ± {e_ref:.2g}")
    assert m_ref > 0
    assert abs(m_ours - m_ref) <= tolerance
    assert e_ours / m_ours < noise_bound
