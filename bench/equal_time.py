"""Equal-time comparison of emission strategies against a long reference render: mean and
RMS error of the luminance over the scene's measurement region, the variance ratio against
`uniform`, and the useful fraction. Shared by the portal and adaptive benchmarks.

The reference is itself a Monte Carlo render, so its own noise adds to every strategy's
squared error. It is rendered as two independent halves: the spread between them estimates
its per-pixel variance, which is subtracted from each strategy's mean squared error. Each
strategy runs with several seeds (two by default) and its squared error is averaged over the
runs, since per-pixel errors of light tracing are heavy-tailed."""
from __future__ import annotations

import dataclasses
import hashlib
import json
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "python_addon"))
import fenestra as fx  # noqa: E402

NO_SENSORS = fx.Sensors(np.zeros((0, 3)), np.zeros((0, 3)))
SEEDS = 2  # runs per strategy, seeds 1, 2, ...


@dataclasses.dataclass
class Strategy:
    label: str
    scene: str           # scene file
    emission: str
    defensive: float | None = None
    guiding: bool = False  # guided diffuse bounces (Session(guiding=True))
    learned_roulette: bool = True  # Session(learned_roulette=...)
    aim_at_glass: bool = True  # Session(aim_at_glass=...)


@dataclasses.dataclass
class Reference:
    mean: np.ndarray      # region luminance, both halves averaged
    variance: np.ndarray  # per-pixel variance of `mean`, from the halves' spread

    def rms(self, image: np.ndarray) -> float:
        """RMS error of `image` against the truth, the reference's own variance removed."""
        return float(np.sqrt(max(0.0, np.mean((image - self.mean) ** 2 - self.variance))))


@dataclasses.dataclass
class Result:
    strategy: Strategy
    mean: float
    rms: float
    rays: int
    useful_fraction: float
    seconds: float
    curve: list[tuple[float, float]]  # (seconds, RMS) of the first run, step by step
    rms_per_seed: list[float]         # heavy tails show as a wide spread between seeds


def region_of(scene) -> tuple[int, int, int, int]:
    if scene.region is None:
        raise ValueError("the scene has no measurement region")
    return scene.region


def session(strategy: Strategy, seed: int,
            camera_only: bool) -> tuple[fx.Session, tuple[int, int, int, int]]:
    scene = fx.load_scene(strategy.scene)
    s = fx.Session(scene, sensors=NO_SENSORS if camera_only else None,
                   emission=strategy.emission, defensive=strategy.defensive, seed=seed,
                   guiding=strategy.guiding, learned_roulette=strategy.learned_roulette,
                   aim_at_glass=strategy.aim_at_glass)
    return s, region_of(scene)


def region_image(s: fx.Session, region: tuple[int, int, int, int]) -> np.ndarray:
    x0, y0, x1, y1 = region
    return s.luminance()[y0:y1, x0:x1].astype(np.float64)


def scene_digest(scene_file: str) -> str:
    """A hash of the scene file and its binary buffer: a cached reference is for this scene."""
    path = pathlib.Path(scene_file)
    h = hashlib.sha256(path.read_bytes())
    h.update((path.parent / json.loads(path.read_text())["buffer"]).read_bytes())
    return h.hexdigest()[:12]


def reference(strategy: Strategy, seconds: float, cache_dir: pathlib.Path,
              camera_only: bool = False) -> Reference:
    """A long render of the region in two halves, cached in `cache_dir` under a name made of
    everything it depends on (the scene's digest, strategy, time, receivers)."""
    stem = pathlib.Path(strategy.scene).name.removesuffix(".fenestra.json")
    key = (f"{stem}_{scene_digest(strategy.scene)}_{strategy.emission.replace('+', '_')}"
           f"_{strategy.defensive}{'_guided' if strategy.guiding else ''}_{seconds:g}s"
           f"{'_camera' if camera_only else ''}")
    cache = cache_dir / f"{key}_halves.npy"
    cache_dir.mkdir(parents=True, exist_ok=True)
    if not cache.exists():
        halves = []
        for seed in (12345, 54321):
            s, region = session(strategy, seed, camera_only)
            s.run(seconds=seconds / 2)
            halves.append(region_image(s, region))
        np.save(cache, np.stack(halves))
    a, b = np.load(cache)
    return Reference((a + b) / 2, (a - b) ** 2 / 4)


def compare(strategies: list[Strategy], ref: Reference, seconds: float, step: float | None = None,
            camera_only: bool = False, seeds: int = SEEDS) -> list[Result]:
    """Each strategy for `seconds` per seed; `step` also records its RMS along the way."""
    results = []
    for st in strategies:
        squared, means, curve = [], [], []
        for seed in range(1, seeds + 1):
            s, region = session(st, seed, camera_only)
            while s.stats()["seconds"] < seconds:
                s.run(seconds=min(step or seconds, seconds - s.stats()["seconds"] + 1e-3))
                if seed == 1:
                    curve.append((s.stats()["seconds"], ref.rms(region_image(s, region))))
            image = region_image(s, region)
            squared.append(np.mean((image - ref.mean) ** 2 - ref.variance))
            means.append(image.mean())
            stats = s.stats()
        r = Result(st, float(np.mean(means)), float(np.sqrt(max(0.0, np.mean(squared)))),
                   stats["rays_emitted"], stats["useful_fraction"], stats["seconds"], curve,
                   [float(np.sqrt(max(0.0, q))) for q in squared])
        results.append(r)
        print(f"{st.label:40s} mean {r.mean:9.3f}  RMS {r.rms:9.4g}  rays {r.rays:>11,}"
              f"  useful {r.useful_fraction:.3g}", flush=True)
    return results


def table(results: list[Result], ref: Reference, reference_label: str,
          extra: dict[str, str] | None = None, extra_header: str = "") -> str:
    """Markdown rows; `extra` adds a column (keyed by label) under `extra_header`."""
    base = results[0].rms
    more = f" {extra_header} |" if extra is not None else ""
    rows = ["| emission | mean cd/m² | RMS cd/m² | RMS per seed | RMS ratio vs uniform "
            f"| variance ratio | rays | useful fraction |{more}",
            "|---|---|---|---|---|---|---|---|" + ("---|" if extra is not None else ""),
            f"| reference ({reference_label}) | {ref.mean.mean():.3g} | | | | | | |"
            + (" |" if extra is not None else "")]
    for r in results:
        ratio = base / r.rms if r.rms > 0 else float("inf")
        cell = f" {extra.get(r.strategy.label, '')} |" if extra is not None else ""
        per_seed = " / ".join(f"{x:.3g}" for x in r.rms_per_seed)
        rows.append(f"| {r.strategy.label} | {r.mean:.3g} | {r.rms:.3g} | {per_seed} | "
                    f"{ratio:.2f}× | {ratio ** 2:.1f}× | {r.rays:,} | {r.useful_fraction:.3g} |"
                    f"{cell}")
    return "\n".join(rows)
