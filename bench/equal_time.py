"""Equal-time comparison of emission strategies against a long reference render: mean and
RMS error of the luminance over the scene's measurement region, the variance ratio against
`uniform`, and the useful fraction. Shared by the portal and adaptive benchmarks."""
from __future__ import annotations

import dataclasses
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "python_addon"))
import fenestra as fx  # noqa: E402


@dataclasses.dataclass
class Strategy:
    label: str
    scene: str           # scene file
    emission: str
    defensive: float | None = None


@dataclasses.dataclass
class Result:
    strategy: Strategy
    mean: float
    rms: float
    rays: int
    useful_fraction: float
    seconds: float


def region_of(scene) -> tuple[int, int, int, int]:
    if scene.region is None:
        raise ValueError("the scene has no measurement region")
    return scene.region


def render(scene_file: str, emission: str, defensive: float | None, seconds: float, seed: int,
           threads: int = 0) -> tuple[np.ndarray, dict]:
    scene = fx.load_scene(scene_file)
    session = fx.Session(scene, emission=emission, defensive=defensive, seed=seed, threads=threads)
    session.run(seconds=seconds)
    x0, y0, x1, y1 = region_of(scene)
    return session.luminance()[y0:y1, x0:x1].astype(np.float64), session.stats()


def reference(scene_file: str, emission: str, defensive: float | None, seconds: float,
              cache: pathlib.Path) -> np.ndarray:
    """A long render of the region, cached on disk (keyed by its settings)."""
    cache.parent.mkdir(parents=True, exist_ok=True)
    if cache.exists():
        return np.load(cache)
    image, _ = render(scene_file, emission, defensive, seconds, seed=12345)
    np.save(cache, image)
    return image


def compare(strategies: list[Strategy], ref: np.ndarray, seconds: float, seed: int = 1) -> list[Result]:
    results = []
    for s in strategies:
        image, st = render(s.scene, s.emission, s.defensive, seconds, seed)
        rms = float(np.sqrt(np.mean((image - ref) ** 2)))
        results.append(Result(s, float(image.mean()), rms, st["rays_emitted"], st["useful_fraction"],
                              st["seconds"]))
        print(f"{s.label:40s} mean {image.mean():9.3f}  RMS {rms:9.3f}  rays {st['rays_emitted']:>11,}"
              f"  useful {st['useful_fraction']:.4f}", flush=True)
    return results


def table(results: list[Result], ref: np.ndarray) -> str:
    base = results[0].rms
    rows = ["| emission | mean cd/m² | RMS cd/m² | RMS ratio vs uniform | variance ratio | rays | useful fraction |",
            "|---|---|---|---|---|---|---|",
            f"| reference | {ref.mean():.2f} | | | | | |"]
    for r in results:
        ratio = base / r.rms if r.rms > 0 else float("inf")
        rows.append(f"| {r.strategy.label} | {r.mean:.2f} | {r.rms:.3g} | {ratio:.2f}× | {ratio ** 2:.1f}× "
                    f"| {r.rays:,} | {r.useful_fraction:.4f} |")
    return "\n".join(rows)
