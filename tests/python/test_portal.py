"""Portal emission (Algorithm 1 of shared/METHOD.md) end to end, on the scenes of issue 3.

- Unbiasedness where every light path enters through a marked portal: `two_windows` and
  `inner_room` (window + doorway tagged) built with a black exterior
  (`build(exterior_reflectance=0.0)`: black ground and black window reveals outside the pane;
  the generators' docstrings argue, and `test_only_black_surfaces_see_the_portals_from_outside`
  checks, that no other exterior surface can see a portal; the inner room's runs leave the
  black ground out altogether). With a lit exterior, defensive alpha = 0 misses the light that
  reaches a portal after a bounce outside, by construction. On the inner room the comparison
  with uniform has power on the wide-gap variant of make_inner_room.py, where uniform resolves
  the inner room; with the 2 cm gap it can only catch gross errors.
- The article's wrong marking (`inner_room_gap`, committed scene): alpha = 0 reads far too
  dark (0.18 of the right answer at the inner sensors, 0.11 for the region; the article saw
  1/5.7 = 0.175). alpha = 0.1 recovers the light: at the outer-room sensors of the committed
  scene, everywhere on the wide-gap variant (see below), and on `two_windows` marked wrongly
  (inner pane only), where the missed light, bounced in the porch, is resolved in seconds.
- A portal render of a scene without portal faces, with aim_at_glass off (so its glass does not
  stand in for them), warns and is the uniform render, bit for bit.
- On the inner room with a lit ground (0.2, cut to 12 m), portal with alpha = 0.1 agrees with
  adaptive.

Statistics. Every comparison is |a - b| < 4 sqrt(sigma_a^2 + sigma_b^2), with sigma from
session.illuminance_error() for sensors and sqrt(sum sigma_p^2) / n over luminance_error() for
the mean over scene.region. Each run is rendered pass by pass, so the region-mean error is
also estimated from the spread of the per-pass region means (direct_passes = passes, so every
pass is an independent, complete estimate); the two agree within ~10% on every run measured,
and `test_region_error_estimate_matches_spread_over_passes` checks it where the estimate is
well resolved. All runs use fixed seeds and 2 threads, so results are reproducible.

What CI time cannot resolve (measured, 2 cores):
- uniform in the inner room: its light passes a 2 cm gap. On the committed scene (a 30 m
  ground inside the uniform disk) 8.4 M uniform rays leave the inner sensors at 70-75% errors.
  The black-exterior runs leave the ground out (a black ground reflects nothing), so the disk
  covers only the building: 100 M uniform rays, about 20 s, bring the inner sensors to ~10% and
  the region to ~20%. On the committed scene, uniform is compared at the outer sensors only.
- portal in the inner room: 12.6 M rays (192 passes) leave the region mean at ~3% and the
  inner sensors at 1-2% on the black exterior, and the right marking's run on the committed
  scene at 1.3-1.8% and 0.7-1.7% (session 35; in session 12 they read 12-13% and 5-8%).
- adaptive in the inner room has much heavier tails (measured on the geometry before the
  doorway moved north): per-pass kurtosis up to ~800 at the inner sensors over 67 M rays. Most
  runs read 10-25% low with a 2-5% error estimate and a few carry a rare ray of large weight
  (one defensive uniform ray finding a path its learned density has not), so whether its
  comparisons pass depends on the seed; the seeds here were fixed before the results were
  seen.
- portal with alpha = 0.1 and the wrong (gap-only) marking on the committed 2 cm gap: the
  light that bounces in the outer room before the gap is carried only by the 10% uniform
  rays, of which about 1 in 10^7 reaches the inner room. In CI time almost none does, so the
  estimate equals alpha = 0's and its error estimate knows nothing of the missing part:
  unbiased, but only after billions of rays. So its agreement is asserted at the outer-room
  sensors there, and for the inner room on the test-only variant `build(gap=WIDE_GAP,
  ground=SMALL_GROUND)` (a 2 m gap under a raised leaf, a 12 m ground), where the defensive
  rays resolve that light to 1.5-4% at the inner sensors in 17 M rays. The 2 cm gap's version
  of that test cannot pass in CI time.
"""
from __future__ import annotations

import functools
import importlib.util
import pathlib
import time

import numpy as np
import pytest

import fenestra as fx
from fenestra import geometry

if not fx.core_available():
    pytest.skip(f"fenestra core not built: {fx.core_import_error()}", allow_module_level=True)

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENES = ROOT / "scenes"
RAYS_PER_PASS = 1 << 16
THREADS = 2
K = 4.0  # sigmas

# Two-sided 99.9% band of sqrt(chi2_k / k) for k = 63 (scipy.stats.chi2.ppf([5e-4, 1 - 5e-4],
# 63) / 63): the ratio of the spread of 64 per-pass means to the true sigma of their mean
# (more passes give a narrower band, so this one is conservative for them).
CHI63_999 = (np.sqrt(0.51516), np.sqrt(1.69180))


def _module(name: str, path: pathlib.Path):
    spec = importlib.util.spec_from_file_location(f"test_portal_{name}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


IR = _module("inner_room", SCENES / "inner_room" / "make_inner_room.py")
TW = _module("two_windows", SCENES / "two_windows" / "make_two_windows.py")
INNER = IR.inner_sensor_indices()                                   # 0..5
OUTER = [i for i in range(len(IR.INNER_SENSORS) + len(IR.OUTER_SENSORS)) if i not in INNER]


@functools.lru_cache(maxsize=None)
def scene(key: str) -> fx.Scene:
    if key == "tw_black":
        return TW.build(exterior_reflectance=0.0)
    if key == "tw_black_inner":  # only the inner pane tagged: a wrong marking
        return TW.build(exterior_reflectance=0.0, outer_tagged=False)
    if key == "ir_black":  # without the (black) ground: make_inner_room.build()
        return IR.build(exterior_reflectance=0.0, ground=0.0)
    if key == "ir":
        return fx.load_scene(str(SCENES / "inner_room" / "inner_room.fenestra.json"))
    if key == "ir_gap":
        return fx.load_scene(str(SCENES / "inner_room" / "inner_room_gap.fenestra.json"))
    if key == "irwb":  # the wide-gap variant, black exterior, no ground
        return IR.build(exterior_reflectance=0.0, ground=0.0, gap=IR.WIDE_GAP)
    if key == "irs":  # the committed 2 cm gap with its lit ground cut to 12 m
        return IR.build(ground=IR.SMALL_GROUND)
    if key in ("irw", "irw_gap"):  # the test-only wide-gap variant (make_inner_room.py)
        return IR.build(gap_tags=key == "irw_gap", gap=IR.WIDE_GAP, ground=IR.SMALL_GROUND)
    raise KeyError(key)


class Run:
    """One rendered session: region mean and sensors with their errors."""

    def __init__(self, scene_key, emission, defensive, passes, seed):
        sc = scene(scene_key)
        session = fx.Session(sc, emission=emission, defensive=defensive, seed=seed,
                             threads=THREADS, rays_per_pass=RAYS_PER_PASS, direct_passes=passes)
        x0, y0, x1, y1 = sc.region
        start, prev, batches = time.perf_counter(), 0.0, []
        for k in range(1, passes + 1):
            assert session.run(passes=1)
            m = float(session.luminance()[y0:y1, x0:x1].astype(np.float64).mean())
            batches.append(k * m - (k - 1) * prev)  # this pass's own estimate
            prev = m
        self.seconds = time.perf_counter() - start
        self.label = f"{scene_key} {emission} alpha={defensive}"
        L = session.luminance()[y0:y1, x0:x1].astype(np.float64)
        dL = session.luminance_error()[y0:y1, x0:x1].astype(np.float64)
        self.region = L.mean()
        self.region_sigma = np.sqrt((dL ** 2).sum()) / L.size
        self.region_sigma_batch = np.std(batches, ddof=1) / np.sqrt(passes)
        self.E = session.illuminance()
        self.dE = session.illuminance_error()
        self.stats = session.stats()
        assert self.stats["rays_emitted"] == passes * RAYS_PER_PASS
        assert np.isfinite(self.E).all() and np.isfinite(self.region)
        print(f"\n{self.label}: {passes} x {RAYS_PER_PASS} rays, {self.seconds:.1f} s, "
              f"useful {self.stats['useful_fraction']:.3g}\n"
              f"  region {self.region:.4g} +- {self.region_sigma:.2g} (per pixel) "
              f"+- {self.region_sigma_batch:.2g} (passes)\n"
              f"  E  {np.array2string(self.E, precision=4, max_line_width=200)}\n"
              f"  dE {np.array2string(self.dE, precision=2, max_line_width=200)}")

    def rel(self, which):
        """Relative errors: 'region' or an index array of sensors."""
        if isinstance(which, str):
            return self.region_sigma / self.region
        return self.dE[which] / self.E[which]


# The runs, each rendered once per module and shared by the tests (seed, passes). Passes are
# sized to what the tests ask of each, with margin: the whole file took 345 s beside the other
# pytest worker in session 35 (447 s before its two slowest runs were cut to size).
RUNS = {
    "tw_black uniform": ("tw_black", "uniform", None, 256, 11),
    "tw_black portal0": ("tw_black", "portal", 0.0, 64, 12),
    "tw_black portal01": ("tw_black", "portal", 0.1, 64, 13),
    "tw_black_inner portal0": ("tw_black_inner", "portal", 0.0, 64, 14),
    "tw_black_inner portal01": ("tw_black_inner", "portal", 0.1, 64, 15),
    "ir_black portal0": ("ir_black", "portal", 0.0, 192, 21),
    "ir_black portal01": ("ir_black", "portal", 0.1, 192, 22),
    "ir_black adaptive": ("ir_black", "adaptive", None, 384, 23),
    "ir_black portal+adaptive": ("ir_black", "portal+adaptive", None, 192, 28),
    "ir_black uniform": ("ir_black", "uniform", None, 1536, 24),
    "irwb uniform": ("irwb", "uniform", None, 512, 25),
    "irwb portal0": ("irwb", "portal", 0.0, 64, 26),
    "irwb portal01": ("irwb", "portal", 0.1, 64, 27),
    # The right marking's answer for the wrong-marking tests, which ask it < 8% at the inner
    # sensors: 192 passes read 0.7-1.7% at seeds 31, 131, 231 and 331 (session 35; in session
    # 12, with the transport of then, 192 passes broke 8% at 2 of 6 seeds and 576 read 2.1-6%).
    "ir portal01": ("ir", "portal", 0.1, 192, 31),
    "ir uniform": ("ir", "uniform", None, 128, 33),
    # Every ray enters the inner room and bounces there: 0.7 s a pass. The wrong-marking test
    # asks < 3% at the inner sensors; 16 passes read 0.7-1.4% (seeds 41, 141; session 35).
    "ir_gap portal0": ("ir_gap", "portal", 0.0, 16, 41),
    "ir_gap portal01": ("ir_gap", "portal", 0.1, 64, 42),
    "irw portal01": ("irw", "portal", 0.1, 192, 51),
    "irw_gap portal0": ("irw_gap", "portal", 0.0, 32, 52),
    "irw_gap portal01": ("irw_gap", "portal", 0.1, 256, 53),
    "irw uniform": ("irw", "uniform", None, 256, 54),
    "irs portal01": ("irs", "portal", 0.1, 192, 61),
    "irs adaptive": ("irs", "adaptive", None, 384, 62),
    "irs uniform": ("irs", "uniform", None, 128, 63),
}


@functools.lru_cache(maxsize=None)
def run(name: str) -> Run:
    return Run(*RUNS[name])


def z_score(a: float, da: float, b: float, db: float) -> float:
    s = np.hypot(da, db)
    return abs(a - b) / s if s > 0 else (0.0 if a == b else np.inf)


def assert_resolved(r: Run, region_rel: float, inner_rel: float):
    """The run resolves the inner room: a positive region mean and inner sensors, with
    relative errors below the given bounds (a bound broken by one rare, heavy ray is a
    finding about the estimator, not noise to ignore)."""
    assert r.region > 0 and (r.E > 0).all(), (r.label, r.region, r.E)
    assert r.rel("region") < region_rel, (r.label, "region", r.rel("region"))
    assert (r.rel(INNER) < inner_rel).all(), (r.label, "inner sensors", r.rel(INNER))


def assert_agree(a: Run, b: Run, sensors, region=True):
    """Region mean (optional) and the given sensors agree within K combined sigma."""
    bad = []
    if region:
        z = z_score(a.region, a.region_sigma, b.region, b.region_sigma)
        print(f"{a.label} vs {b.label}: region {a.region:.4g} vs {b.region:.4g}, z = {z:.2f}")
        if not z < K:
            bad.append(("region", a.region, a.region_sigma, b.region, b.region_sigma, z))
    for s in sensors:
        z = z_score(a.E[s], a.dE[s], b.E[s], b.dE[s])
        print(f"  sensor {s}: {a.E[s]:.5g} +- {a.dE[s]:.2g} vs {b.E[s]:.5g} +- {b.dE[s]:.2g}, "
              f"z = {z:.2f}")
        if not z < K:
            bad.append((f"sensor {s}", a.E[s], a.dE[s], b.E[s], b.dE[s], z))
    assert not bad, f"{a.label} vs {b.label}, beyond {K} sigma: {bad}"


# ---------------------------------------------------------------------------------------------
# The black-exterior scene variants


@pytest.mark.parametrize("gen, stem", [(IR, "inner_room"), (TW, "two_windows")],
                         ids=["inner_room", "two_windows"])
def test_default_build_is_the_committed_scene(gen, stem):
    """build() with the default exterior_reflectance is the committed file, mesh for mesh."""
    built = gen.build()
    committed = fx.load_scene(str(SCENES / stem / f"{stem}.fenestra.json"))
    assert built.meshes == committed.meshes
    np.testing.assert_array_equal(built.vertices, committed.vertices)
    np.testing.assert_array_equal(built.triangles, committed.triangles)
    np.testing.assert_array_equal(built.portal_tags, committed.portal_tags)
    np.testing.assert_array_equal(built.material_ids, committed.material_ids)
    assert [repr(m) for m in built.materials] == [repr(m) for m in committed.materials]


@pytest.mark.parametrize("gen", [IR, TW], ids=["inner_room", "two_windows"])
def test_black_exterior_changes_only_the_exterior(gen):
    """The variant keeps the camera, region, sensors, sky, sun and portal tags; the only meshes
    that change are the ground and the window reveal, cut at the pane, whose outer half is the
    only other mesh made black."""
    base, black = gen.build(), gen.build(exterior_reflectance=0.0)
    assert black.region == base.region
    np.testing.assert_array_equal(black.sensors.points, base.sensors.points)
    assert (black.camera.width, black.camera.height) == (base.camera.width, base.camera.height)
    # The same tagged triangles (the split reveal adds untagged ones).
    for tag in (1, 2, 3):
        np.testing.assert_array_equal(black.triangles[black.portal_tags == tag].shape,
                                      base.triangles[base.portal_tags == tag].shape)
        np.testing.assert_array_equal(
            black.vertices[black.triangles[black.portal_tags == tag]],
            base.vertices[base.triangles[base.portal_tags == tag]])

    def by_name(s):
        return {n: (s.materials[s.material_ids[f]], s.triangles[f:f + c], s.vertices)
                for n, f, c in s.meshes}

    b, k = by_name(base), by_name(black)
    changed = sorted(n for n in k if n not in b or repr(k[n][0]) != repr(b[n][0]))
    outside = [n for n in k if n.endswith("_outside")]
    assert changed == sorted(["ground", *outside]) and len(outside) == 1, changed
    for n in changed:
        assert k[n][0].kind == "diffuse" and max(k[n][0].reflectance) == 0.0, n
    # Same total reveal area, split in two at the pane.
    area = lambda s: 0.5 * np.linalg.norm(np.cross(  # noqa: E731
        s.vertices[s.triangles[:, 1]] - s.vertices[s.triangles[:, 0]],
        s.vertices[s.triangles[:, 2]] - s.vertices[s.triangles[:, 0]]), axis=1).sum()
    np.testing.assert_allclose(area(black), area(base), rtol=1e-12)
    if gen is IR:  # the runs' variant: the same without its black ground
        bare = by_name(IR.build(exterior_reflectance=0.0, ground=0.0))
        assert sorted(bare) == sorted(n for n in k if n != "ground")
        for n in bare:
            assert repr(bare[n][0]) == repr(k[n][0])
            np.testing.assert_array_equal(bare[n][2][bare[n][1]], k[n][2][k[n][1]])
        with pytest.raises(ValueError, match="black ground"):
            IR.build(ground=0.0)


def _look_out(sc, axis, plane, facing, a_range, z_range, n=3000, seed=1):
    """Cast rays from uniform points on an aperture's outer face (facing -1 or +1 along world
    `axis`, 0 = x or 1 = y) out into the world with a cosine distribution, ignoring glass. By
    reciprocity the surfaces hit are exactly those that can send light into the aperture.
    Returns {mesh name or 'sky': (count, rho)}."""
    rng = np.random.default_rng(seed)
    other = 1 - axis
    p = np.zeros((n, 3))
    p[:, axis] = plane + facing * 1e-7
    p[:, other] = rng.uniform(*a_range, n)
    p[:, 2] = rng.uniform(*z_range, n)
    u1, phi = rng.random(n), 2 * np.pi * rng.random(n)
    d = np.zeros((n, 3))
    d[:, axis] = facing * np.sqrt(1 - u1)
    d[:, other], d[:, 2] = np.sqrt(u1) * np.cos(phi), np.sqrt(u1) * np.sin(phi)
    names = np.empty(sc.triangle_count, dtype=object)
    for name, first, count in sc.meshes:
        names[first:first + count] = name
    kinds = np.array([sc.materials[i].kind for i in sc.material_ids])
    opaque = np.flatnonzero(kinds != "glass")
    _, hit = geometry.raycast(sc.vertices, sc.triangles[opaque], p, d)
    hits = np.where(hit >= 0, names[opaque[np.maximum(hit, 0)]], "sky").astype(str)
    rho = {n: max(sc.materials[sc.material_ids[f]].reflectance) for n, f, _ in sc.meshes}
    return {h: (int(c), rho.get(h, 0.0)) for h, c in zip(*np.unique(hits, return_counts=True))}


def _apertures(gen):
    """{name: (axis, plane, facing, along-wall range, z range)} of each aperture's outer face."""
    if gen is IR:
        (wx0, wz0, wx1, wz1), (dx0, dz0, dx1, dz1) = IR.WINDOW, IR.DOORWAY
        return {"window pane": (1, IR.WINDOW_PANE_Y, -1, (wx0, wx1), (wz0, wz1)),
                "doorway hull's outer face": (1, IR.OUTER[3] + IR.T, 1, (dx0, dx1), (dz0, dz1))}
    wx0, wz0, wx1, wz1 = TW.OUTER_WINDOW
    return {"outer pane": (1, TW.PANES_Y[0], -1, (wx0, wx1), (wz0, wz1))}


@pytest.mark.parametrize("gen", [IR, TW], ids=["inner_room", "two_windows"])
def test_only_black_surfaces_see_the_portals_from_outside(gen):
    """The docstring argument, checked: looking out of each aperture, the black-exterior variant
    shows only the sky and black surfaces; the committed scene shows lit ones (ground 0.2, the
    outer reveal 0.7), which is why alpha = 0 is biased there."""
    for what, face in _apertures(gen).items():
        black = _look_out(gen.build(exterior_reflectance=0.0), *face)
        print(what, "black exterior:", black)
        assert black.get("sky", (0,))[0] > 1000
        lit = {h: v for h, v in black.items() if h != "sky" and v[1] > 0}
        assert not lit, f"{what}: lit exterior surfaces see the portal: {lit}"
        base = _look_out(gen.build(), *face)
        print(what, "committed:", base)
        assert base["ground"][0] > 500 and base["ground"][1] == pytest.approx(0.2)
    # The pane sees the reveal outside it, which the variant blackens besides the ground.
    black = _look_out(gen.build(exterior_reflectance=0.0), *next(iter(_apertures(gen).values())))
    assert any(h.endswith("_outside") and c > 100 for h, (c, _) in black.items()), black


# ---------------------------------------------------------------------------------------------
# 1. two_windows, black exterior


@pytest.mark.parametrize("alpha", ["portal0", "portal01"])
def test_two_windows_black_exterior_portal_agrees_with_uniform(alpha):
    """Overlapping windows (rejection by N = 2 crossings): portal with alpha = 0 and 0.1
    agrees with uniform on the region mean and all 6 sensors. 16.8 M uniform rays give the
    region about 1.3%, the four sunlit sensors 0.07% and the two shaded ones 0.8%. The 4-sigma
    bands (about 0.3% sunlit, 3.4% shaded) are smaller than what the lit exterior of the
    committed scene adds there (0.6% and 4-4.7%, measured with alpha = 0.1), so these sensors
    would catch alpha = 0 missing the exterior's light; the region (band 5%, exterior 0.4%)
    would not."""
    u, p = run("tw_black uniform"), run(f"tw_black {alpha}")
    assert u.rel("region") < 0.02 and (u.rel(np.arange(6)) < 0.012).all()
    assert p.rel("region") < 0.006 and (p.rel(np.arange(6)) < 0.006).all()
    assert p.stats["useful_fraction"] > 10 * u.stats["useful_fraction"]
    assert_agree(p, u, range(6))


@pytest.mark.parametrize("name", ["tw_black uniform", "tw_black portal0", "tw_black portal01",
                                  "irwb uniform", "irwb portal0", "irwb portal01",
                                  "ir_black portal0", "ir_black portal01", "ir portal01",
                                  "irw uniform", "irw portal01", "irw_gap portal01"])
def test_region_error_estimate_matches_spread_over_passes(name):
    """The per-pixel formula sqrt(sum sigma_p^2) / n for the region mean against the spread of
    the per-pass region means, inside the chi2_63 band (every run here has 64 passes or more).
    The formula ignores the correlation between pixels that one ray lights together (a path
    through the gap lands on several region pixels); the spread over passes does not, so this
    checks that the comparisons' region sigma is not too small. All runs are shared with the
    tests below; the heavy-tailed inner-room uniform and adaptive runs are left out (their
    per-pass means are dominated by a few rays, so their spread is no estimate)."""
    r = run(name)
    ratio = r.region_sigma_batch / r.region_sigma
    print(name, "batch / formula:", ratio)
    assert CHI63_999[0] < ratio < CHI63_999[1], ratio


# ---------------------------------------------------------------------------------------------
# 2. inner_room (window + doorway tagged), black exterior


@pytest.mark.parametrize("a, b", [("portal0", "portal01"), ("portal0", "adaptive"),
                                  ("portal01", "adaptive"), ("portal01", "portal+adaptive")])
def test_inner_room_black_exterior_estimators_agree_pairwise(a, b):
    """Portal alpha = 0, portal alpha = 0.1, adaptive and portal+adaptive agree on the region
    mean and all 8 sensors. 12.6 M portal rays: region error ~8%, inner sensors 2.5-4.4%; 25 M
    adaptive rays: region 2.2%, inner sensors 1.9-2.9% (session 7, with the roulette against
    the emitted flux; before it adaptive's inner sensors reached only 3.6-8.6%); 12.6 M
    portal+adaptive rays, with the density rebuilt after every pass: region ~8%, inner sensors
    ~2% (session 15)."""
    ra, rb = run(f"ir_black {a}"), run(f"ir_black {b}")
    for r in (ra, rb):
        assert_resolved(r, 0.45, 0.08)
    assert_agree(ra, rb, range(len(ra.E)))


@pytest.mark.parametrize("other", ["portal0", "portal01", "adaptive", "portal+adaptive"])
def test_inner_room_black_exterior_agrees_with_uniform(other):
    """Portal (alpha = 0 and 0.1), adaptive and portal+adaptive against uniform on the region
    mean and all 8 sensors. 100 M uniform rays (the scene without its black ground, so that
    the uniform disk covers only the building) bring the inner sensors to about 10% and the
    region to about 20%: the 4-sigma bands at the inner sensors (about +-50%) exclude a reading
    as far off as the gap-only alpha = 0's (0.18 of the truth); the region's (about +-95%) say
    little. The test with power is the wide-gap one below."""
    u, r = run("ir_black uniform"), run(f"ir_black {other}")
    assert_resolved(u, 0.25, 0.13)
    assert (u.rel(OUTER) < 0.01).all()
    assert_agree(u, r, range(len(u.E)))


def test_inner_room_wide_gap_black_exterior_portal_agrees_with_uniform_with_power():
    """The comparison above on the wide-gap variant (black exterior, no ground, 2 m gap under
    the raised leaf), where uniform resolves the inner room in seconds: portal with alpha = 0
    and 0.1 agrees with uniform on the region mean and all 8 sensors, and the 4-sigma bands are
    narrow enough to catch a bias of 15% on the region and 5% at any sensor (34 M uniform rays:
    region ~3%, inner sensors ~1%; 4 M portal rays: ~2% and ~0.6%)."""
    u = run("irwb uniform")
    assert_resolved(u, 0.035, 0.012)
    for alpha in ("portal0", "portal01"):
        p = run(f"irwb {alpha}")
        assert_resolved(p, 0.025, 0.009)
        assert K * np.hypot(u.region_sigma, p.region_sigma) < 0.15 * u.region
        assert (K * np.hypot(u.dE, p.dE) < 0.05 * u.E).all(), (u.dE, p.dE, u.E)
        assert_agree(u, p, range(len(u.E)))


# ---------------------------------------------------------------------------------------------
# 3. wrong marking: only the gap under the door (lit exterior)


def _correct():
    """The right marking on the same committed scene: portal alpha = 0.1 (inner_room)."""
    return run("ir portal01")


def _below(a: float, da: float, b: float, db: float) -> float:
    """How many combined sigmas a lies below b."""
    return (b - a) / np.hypot(da, db)


def test_wrong_marking_alpha0_reads_far_too_dark():
    """Committed inner_room_gap, alpha = 0: below a third of the right answer by more than
    4 sigma at every inner sensor and for their mean, and darker by more than 4 sigma at every
    sensor (the outer ones too: the gap marking sends almost nothing into the outer room). The
    mean's sigma is bounded by the mean of the sensors' sigmas, whatever their correlation.
    What the gap marking does emit is the daylight that crosses the slot first: the sun on
    its dark lining and the low sky seen through the window (make_inner_room.py); the rest has
    bounced in the outer room, as in the article (5.7x). The region mean (the right answer's is
    known to ~5% in CI time) is below a third by more than 4 sigma as well."""
    g, c = run("ir_gap portal0"), _correct()
    assert g.rel(INNER).max() < 0.03 and c.rel(INNER).max() < 0.08
    ratios = g.E / c.E
    mg, mc = g.E[INNER].mean(), c.E[INNER].mean()
    sg, sc = g.dE[INNER].mean(), c.dE[INNER].mean()
    print(f"gap alpha=0 / right: inner sensors {np.array2string(ratios[INNER], precision=3)}, "
          f"their mean {mg / mc:.3f} +- {mg / mc * np.hypot(sg / mg, sc / mc):.3f} "
          f"(article 1/5.7 = {1 / 5.7:.3f}); outer {np.array2string(ratios[OUTER], precision=3)}"
          f"; region {g.region / c.region:.3f} ({g.region:.3g} +- {g.region_sigma:.2g} vs "
          f"{c.region:.3g} +- {c.region_sigma:.2g})")
    for s in range(len(g.E)):
        assert _below(g.E[s], g.dE[s], c.E[s], c.dE[s]) > K, (s, g.E[s], c.E[s])
    for s in INNER:
        z = _below(g.E[s], g.dE[s], c.E[s] / 3, c.dE[s] / 3)
        assert z > K, (s, g.E[s], c.E[s], z)
    assert _below(mg, sg, mc / 3, sc / 3) > K, (mg, sg, mc, sc)
    z = _below(g.region, g.region_sigma, c.region / 3, c.region_sigma / 3)
    assert z > K, (g.region, g.region_sigma, c.region, c.region_sigma, z)


def test_wrong_marking_alpha01_agrees_at_outer_sensors():
    """alpha = 0.1 with the gap marking: at the outer-room sensors, where the uniform part
    resolves the light that alpha = 0 never emits, it agrees with the right marking and with
    uniform, while alpha = 0 is off by far more than 4 sigma."""
    g01, g0, c, u = run("ir_gap portal01"), run("ir_gap portal0"), _correct(), run("ir uniform")
    for r in (g01, c, u):
        assert (r.rel(OUTER) < 0.06).all(), (r.label, r.rel(OUTER))
    assert_agree(g01, c, OUTER, region=False)
    assert_agree(g01, u, OUTER, region=False)
    assert_agree(c, u, OUTER, region=False)
    for s in OUTER:
        assert c.E[s] - g0.E[s] > K * np.hypot(c.dE[s], g0.dE[s]), (s, g0.E[s], c.E[s])


def test_wrong_marking_alpha01_recovers_the_light_through_a_wide_gap():
    """The test-only variant (make_inner_room.py: the leaf raised to leave a 2 m gap, a 12 m
    ground): with only the gap marked, alpha = 0.1 agrees with the right marking and with
    uniform on the region mean and at all 8 sensors. That the comparison has power is asserted
    too: at every sensor the 4-sigma band excludes what alpha = 0 reads (30% to 57% of the right
    answer in the inner room), so an alpha = 0.1 that lost the light bounced in the outer room
    would fail. The region, lit mostly straight through the wide gap (alpha = 0 reads 77% of it),
    is compared but has only ~3 sigma of such power. (On the committed 2 cm gap that light is
    carried by ~1e-7 of the defensive rays and cannot be resolved in CI time; the module
    docstring.)"""
    g01, g0, c, u = (run("irw_gap portal01"), run("irw_gap portal0"), run("irw portal01"),
                     run("irw uniform"))
    every = range(len(c.E))
    assert_resolved(g01, 0.1, 0.05)
    assert_resolved(u, 0.1, 0.03)
    assert_resolved(c, 0.02, 0.02)
    z = abs(c.region - g0.region) / np.hypot(c.region_sigma, g01.region_sigma)
    print(f"region: alpha=0 reads {g0.region / c.region:.3f} of the right answer, "
          f"{z:.1f} sigma of the comparison away")
    for s in every:
        z = abs(c.E[s] - g0.E[s]) / np.hypot(c.dE[s], g01.dE[s])
        print(f"sensor {s}: alpha=0 reads {g0.E[s] / c.E[s]:.3f} of the right answer, "
              f"{z:.1f} sigma of the comparison away")
        assert z > K, (s, g0.E[s], c.E[s], z)
    assert_agree(g01, c, every)
    assert_agree(g01, u, every)
    assert_agree(c, u, every)


def test_two_windows_wrong_marking_alpha01_recovers_the_porch_light():
    """two_windows (black exterior) with only the inner pane tagged: alpha = 0 misses the light
    that bounces in the porch before the inner pane and reads low by more than 4 sigma at every
    sensor (1-9%); alpha = 0.1 agrees with uniform on the region mean and all 6 sensors, and at
    every sensor its 4-sigma band against uniform excludes alpha = 0's reading, so the
    comparison would catch an alpha = 0.1 that lost the porch light. (The region, in the sun
    patch, is lit almost entirely straight through both panes: alpha = 0 is 2% low there, within
    its band.) The committed inner room's wrong marking cannot be resolved in CI time; this is
    the same estimator on a scene where it can."""
    u = run("tw_black uniform")
    g0, g1 = run("tw_black_inner portal0"), run("tw_black_inner portal01")
    tags = scene("tw_black_inner").portal_tags
    assert (tags == 1).sum() == 2 and (scene("tw_black").portal_tags == 1).sum() == 4
    for s in range(len(u.E)):
        assert u.E[s] - g0.E[s] > K * np.hypot(u.dE[s], g0.dE[s]), (s, g0.E[s], u.E[s])
        assert abs(u.E[s] - g0.E[s]) > K * np.hypot(u.dE[s], g1.dE[s]), (s, g0.E[s], u.E[s])
    assert_agree(g1, u, range(len(u.E)))


# ---------------------------------------------------------------------------------------------
# 4. no portal faces


def _untagged_room(tags: bool):
    """A 3 x 3 x 2.5 m room with a glazed south window and ground, no face tagged (tags=True
    passes explicit all-zero tag arrays, tags=False passes portal=None)."""
    W, D, H = 3.0, 3.0, 2.5
    x0, z0, x1, z1 = 0.75, 0.9, 2.25, 2.1
    s = fx.Scene()

    def add(mesh, material, name):
        s.add_mesh(*mesh, material=material, name=name,
                   portal=np.zeros(len(mesh[1]), dtype=np.int32) if tags else None)

    add(geometry.rectangle((0, 0, 0), (W, 0, 0), (0, D, 0)), fx.Diffuse(0.5), "floor")
    add(geometry.rectangle((0, 0, H), (W, 0, 0), (0, D, 0)), fx.Diffuse(0.7), "ceiling")
    add(geometry.rectangle((0, 0, 0), (W, 0, 0), (0, 0, H), holes=[(x0, z0, x1, z1)]),
        fx.Diffuse(0.6), "south wall")
    add(geometry.merge(geometry.rectangle((0, D, 0), (W, 0, 0), (0, 0, H)),
                       geometry.rectangle((0, 0, 0), (0, D, 0), (0, 0, H)),
                       geometry.rectangle((W, 0, 0), (0, D, 0), (0, 0, H))),
        fx.Diffuse(0.6), "walls")
    add(geometry.rectangle((x0, 0, z0), (x1 - x0, 0, 0), (0, 0, z1 - z0)),
        fx.Glass(1.52, 0.96), "window")
    add(geometry.rectangle((-2, -4, 0), (7, 0, 0), (0, 9, 0), holes=[(2, 4, 5, 7)]),
        fx.Diffuse(0.2), "ground")
    s.sky = fx.Sky.cie(12, 40, 200, horizontal_illuminance=10000)
    s.sun = fx.Sun(40, 200, 60000)
    return s


@pytest.mark.parametrize("tags", [False, True], ids=["portal=None", "all-zero tags"])
@pytest.mark.parametrize("alpha", [None, 0.0, 0.5])
def test_no_portal_faces_warns_and_renders_uniform_bit_for_bit(tags, alpha):
    """Without portal faces, and with aim_at_glass off (so the glass does not stand in for
    them, test_aim_at_glass.py), `portal` emits with `uniform` and says so in
    stats()["warnings"]. It is the same strategy drawing from the same random stream
    (PortalEmission delegates sample() to its UniformEmission and neither learns), so the
    images, sensors and errors are bit-identical to emission="uniform" with the same seed,
    whatever alpha."""
    sc = _untagged_room(tags)
    assert not sc.portal_tags.any()
    camera = fx.Camera((1.5, 2.8, 1.4), (1.5, 0.0, 1.1), fov=75, width=16, height=12)
    sensors = fx.Sensors(np.array([[0.75, 1.0, 0.85], [1.5, 1.5, 0.85]]),
                         np.array([[0, 0, 1.0], [0, 0, 1.0]]))
    out = {}
    for emission in ("uniform", "portal"):
        s = fx.Session(sc, camera=camera, sensors=sensors, emission=emission,
                       defensive=alpha if emission == "portal" else None, seed=5,
                       threads=THREADS, rays_per_pass=1 << 14, aim_at_glass=False)
        s.run(passes=4)
        out[emission] = s
    u, p = out["uniform"], out["portal"]
    warnings = p.stats()["warnings"]
    assert any("no portal faces" in w and "uniform" in w for w in warnings), warnings
    assert not any("portal" in w for w in u.stats()["warnings"])
    assert p.stats()["emission"] == "portal"
    assert u.illuminance().min() > 100 and u.luminance().max() > 0
    for f in ("luminance", "luminance_error", "image", "illuminance", "illuminance_error",
              "ray_entries"):
        assert getattr(p, f)().tobytes() == getattr(u, f)().tobytes(), f
    assert p.stats()["useful_fraction"] == u.stats()["useful_fraction"]


# ---------------------------------------------------------------------------------------------
# 5. inner_room with a lit ground (0.2): portal alpha = 0.1 against adaptive


def test_lit_ground_inner_room_portal_alpha01_agrees_with_adaptive():
    """Both are unbiased for any marking: on the committed 2 cm gap with its lit ground cut to
    12 m, they agree on the region mean and all 8 sensors, and adaptive agrees with uniform at
    the outer sensors. Both runs must resolve the inner room (region < 45%, inner sensors < 8%)
    for the comparison to mean anything. With the committed 30 m ground the disk is 2.5x wider
    and adaptive's inner sensors are heavy-tailed at 25 M rays: 4 of 8 seeds (two generators)
    left one above 8%, up to 22%, so that comparison would hold at some seeds only. With the
    12 m ground the test's seeds read 1.1-2.5%, and five seed pairs with PCG32 1.2-6.3%
    (docs/VALIDATION.md)."""
    p, a, u = run("irs portal01"), run("irs adaptive"), run("irs uniform")
    assert_agree(a, u, OUTER, region=False)
    for r in (p, a):
        assert_resolved(r, 0.45, 0.08)
    assert_agree(p, a, range(len(p.E)))
