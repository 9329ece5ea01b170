"""Command line: ``python3 -m fenestra render SCENE [options]``."""
from __future__ import annotations

import argparse
import csv
import math
import pathlib
import sys
import time

import numpy as np


def _number(kind: type, low: float, low_included: bool = True, high: float = math.inf):
    """An argparse type: a finite `kind` at or above (or, not included, above) `low`, and at
    most `high`."""
    what = "an integer" if kind is int else "a finite number"
    bound = f"{what} {'>=' if low_included else '>'} {low}" + \
        (f" and <= {high}" if high < math.inf else "")

    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not {what}: {text!r}") from None
        if not math.isfinite(value) or value < low or (value == low and not low_included) \
                or value > high:
            raise argparse.ArgumentTypeError(f"must be {bound}, got {text}")
        return value

    return parse


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python3 -m fenestra", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("render", help="render a scene file to images, sensor values and a log")
    r.add_argument("scene", help="a *.fenestra.json scene file")
    r.add_argument("--emission", default="portal+adaptive",
                   choices=["uniform", "portal", "adaptive", "portal+adaptive"],
                   help="how forward rays are emitted (default: portal+adaptive, the least "
                        "noisy at equal time on every scene benchmarked, tagged or not)")
    r.add_argument("--defensive", type=_number(float, 0, high=1), default=None,
                   help="fraction of rays emitted by `uniform` (default: the strategy's)")
    r.add_argument("--guiding", action="store_true",
                   help="learn where diffuse bounces should go (helps light through narrow "
                        "openings after a bounce, e.g. a gap under a door)")
    r.add_argument("--learned-roulette", action=argparse.BooleanOptionalAction, default=True,
                   help="learn which paths to end and which to split (default: on)")
    r.add_argument("--aim-at-glass", action=argparse.BooleanOptionalAction, default=True,
                   help="let the glass panes stand in for portals: under uniform and "
                        "adaptive the first bounces outside aim at them, and with no portals "
                        "marked the portal strategies emit through them (default: on)")
    r.add_argument("--seconds", type=_number(float, 0, low_included=False), default=None,
                   help="time budget")
    r.add_argument("--passes", type=_number(int, 1), default=None, help="pass budget")
    r.add_argument("--seed", type=_number(int, 0, high=2**64 - 1), default=0)
    r.add_argument("--threads", type=_number(int, 0, high=2**31 - 1), default=0,
                   help="0: all cores")
    r.add_argument("--rays-per-pass", type=_number(int, 1, high=2**64 - 1), default=1 << 16)
    r.add_argument("--exposure", type=_number(float, 0), default=0.0,
                   help="PNG exposure multiplier (0: automatic)")
    r.add_argument("--out", default="out", help="output directory")
    return p


def _region_stats(session, region) -> tuple[float, float]:
    lum, err = session.luminance(), session.luminance_error()
    if lum.size == 0:
        return float("nan"), float("nan")
    if region is not None:
        x0, y0, x1, y1 = region
        lum, err = lum[y0:y1, x0:x1], err[y0:y1, x0:x1]
    # Error of the region mean, treating pixels as independent.
    return float(lum.mean()), float(np.sqrt((err.astype(np.float64) ** 2).sum()) / err.size)


def _stem(scene_path: str) -> str:
    """The outputs' name: office.v2.fenestra.json -> office.v2."""
    name = pathlib.Path(scene_path).name
    stem = name.removesuffix(".fenestra.json")
    return stem if stem and stem != name else pathlib.Path(name).stem


def render(args: argparse.Namespace) -> int:
    import fenestra as fx

    scene = fx.load_scene(args.scene)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    session = fx.Session(scene, emission=args.emission, defensive=args.defensive, seed=args.seed,
                         threads=args.threads, rays_per_pass=args.rays_per_pass,
                         guiding=args.guiding, learned_roulette=args.learned_roulette,
                         aim_at_glass=args.aim_at_glass)
    passes = args.passes if args.passes is not None else (None if args.seconds else 16)
    start = time.monotonic()
    log = []
    done = 0
    while passes is None or done < passes:
        remaining = None if args.seconds is None else args.seconds - (time.monotonic() - start)
        if remaining is not None and remaining <= 0:
            break
        if not session.run(passes=1, seconds=remaining):
            break
        st = session.stats()
        if st["passes"] == done:
            break
        done = st["passes"]
        mean, err = _region_stats(session, scene.region)
        log.append((done, st["seconds"], st["rays_emitted"], mean, err, st["useful_fraction"]))

    if done == 0 and args.seconds is not None:
        print(f"warning: {args.seconds:g} s ran out before a pass of {args.rays_per_pass} rays "
              f"finished: nothing was rendered (lower --rays-per-pass or raise --seconds)",
              file=sys.stderr)
    stem = _stem(args.scene)
    if session.width:
        session.save(str(out / f"{stem}.exr"))
        session.save(str(out / f"{stem}.png"), exposure=args.exposure)
        session.save_false_colour(str(out / f"{stem}_false_colour.png"))
    with open(out / f"{stem}_sensors.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["sensor", "x", "y", "z", "nx", "ny", "nz", "illuminance_lux", "error_lux"])
        if scene.sensors is not None:
            e, de = session.illuminance(), session.illuminance_error()
            for i, (p, n) in enumerate(zip(scene.sensors.points, scene.sensors.normals)):
                w.writerow([i, *p, *n, e[i], de[i]])
    with open(out / f"{stem}_convergence.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["pass", "seconds", "rays_emitted", "mean_luminance_cdm2",
                    "mean_error_cdm2", "useful_fraction"])
        w.writerows(log)
    st = session.stats()
    for warning in st["warnings"]:
        print(f"warning: {warning}", file=sys.stderr)
    mean, err = _region_stats(session, scene.region)
    guide = st["emission_state"].get("guide_cells_guiding")
    share = st["emission_state"].get("adaptive_share")
    roulette = st["emission_state"].get("roulette_slots_learned")
    glass = st["emission_state"].get("glass_triangles_aimed_at")
    print(f"{st['passes']} passes, {st['rays_emitted']} rays, {st['seconds']:.1f} s, "
          f"{st['rays_per_second']:.3g} rays/s, useful fraction {st['useful_fraction']:.3g}"
          + (f", {guide:.0f} cells guiding bounces" if guide is not None else "")
          + (f", {share:.0%} of rays from adaptive" if share is not None else "")
          + (f", roulette learned in {roulette:.0f} slots" if roulette is not None else "")
          + (f", {glass:.0f} glass triangles standing in for portals"
             if glass is not None else "")
          + (f"; mean luminance {mean:.4g} ± {err:.2g} cd/m²" if session.width
             else "; no camera: sensors only")
          + f" -> {out}/")
    return 0


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        return render(args)
    except (ValueError, RuntimeError, OSError) as error:
        print(f"fenestra: error: {error}", file=sys.stderr)
        return 2
