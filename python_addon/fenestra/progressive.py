"""A progressive render driven from a host loop (Blender's render engine, or a script): the
session runs in a worker thread with a time and/or pass budget, while the calling thread polls
for cancellation and publishes intermediate results. No Blender imports here, so it is
testable anywhere.
"""
from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

DEFAULT_PASSES = 16  # when neither budget is given


@dataclass
class Budget:
    seconds: Optional[float] = None  # None or <= 0: no time limit
    passes: Optional[int] = None  # None or <= 0: no pass limit

    def resolved(self) -> tuple[Optional[float], Optional[int]]:
        seconds = self.seconds if self.seconds and self.seconds > 0 else None
        passes = self.passes if self.passes and self.passes > 0 else None
        if seconds is None and passes is None:
            passes = DEFAULT_PASSES
        return seconds, passes

    def progress(self, elapsed: float, passes_done: int) -> float:
        seconds, passes = self.resolved()
        fractions = []
        if seconds is not None:
            fractions.append(elapsed / seconds)
        if passes is not None:
            fractions.append(passes_done / passes)
        return float(min(1.0, max(fractions)))


@dataclass
class Outcome:
    status: str  # "done", "cancelled" or "error"
    error: Optional[BaseException] = None
    cancel_latency: Optional[float] = None  # seconds from the break to the worker's end
    updates: int = 0
    seconds: float = 0.0
    warnings: list = field(default_factory=list)


STOP_TIMEOUT = 2.0  # seconds to wait for a cancelled worker when the host loop fails


def run_progressive(session, budget: Budget, test_break: Callable[[], bool],
                    on_update: Callable[[], None], poll: float = 0.05,
                    update_interval: float = 1.0) -> Outcome:
    """Runs `session` within `budget` in a worker thread. Every `poll` seconds calls
    `test_break()`; when it is true, cancels the session and waits for the worker (the core
    returns within a fraction of a second). Calls `on_update()` about every `update_interval`
    seconds while running, and once at the end (also after a cancel or an error).

    If `test_break` or `on_update` raises, the session is cancelled and the worker joined (at
    most STOP_TIMEOUT seconds) before the exception propagates: no render goes on unseen."""
    seconds, passes = budget.resolved()
    failure: list[BaseException] = []

    def work() -> None:
        try:
            session.run(passes=passes, seconds=seconds)
        except BaseException as error:  # reported by the host, never lost in the thread
            failure.append(error)

    start = time.monotonic()
    worker = threading.Thread(target=work, name="fenestra-session", daemon=True)
    worker.start()
    outcome = Outcome("done")
    last_update = start
    try:
        while worker.is_alive():
            worker.join(poll)
            if not worker.is_alive():
                break
            if test_break():
                broke = time.monotonic()
                session.cancel()
                worker.join()
                outcome.status = "cancelled"
                outcome.cancel_latency = time.monotonic() - broke
                break
            now = time.monotonic()
            if now - last_update >= update_interval:
                last_update = now
                on_update()
                outcome.updates += 1
        if failure:
            outcome.status, outcome.error = "error", failure[0]
        on_update()
        outcome.updates += 1
    finally:
        if worker.is_alive():  # the host loop raised
            session.cancel()
            worker.join(STOP_TIMEOUT)
    outcome.seconds = time.monotonic() - start
    return outcome


def auto_exposure(luminance: np.ndarray) -> float:
    """The multiplier that maps the log-average luminance to 0.18 (middle grey under Filmic
    and Standard); 1 for a black image. The core's, which `Session.save` uses for a PNG: the
    log-average is over blocks of pixels, since early in a light-tracing render most pixels
    are still 0 and the few others carry large values."""
    from . import _core
    return _core.auto_exposure(luminance)


def relative_noise(luminance: np.ndarray, error: np.ndarray) -> float:
    """The relative standard error of a typical lit pixel: the median of error / luminance over
    the pixels with a positive luminance (nan when none is lit).

    The median, because a light tracer's image always has a few pixels (fireflies, the sun disc
    seen through a window) whose error dwarfs the rest: an RMS is whatever those few pixels are
    (headers read "noise 470%" on clean images), and a trimmed RMS only moves the problem to the
    choice of how much to trim. The median ignores up to half the pixels being outliers, does not
    depend on the exposure, and for a pixel reached by n rays of similar weight is about
    1/sqrt(n), so it falls as 1/sqrt(passes). Unlit pixels have no estimate and are left out."""
    lum = np.asarray(luminance, dtype=np.float64).ravel()
    err = np.asarray(error, dtype=np.float64).ravel()
    lit = (lum > 0) & np.isfinite(lum) & np.isfinite(err)
    if not lit.any():
        return float("nan")
    return float(np.median(err[lit] / lum[lit]))


def format_stats(stats: dict, noise: float) -> str:
    """One line for Blender's header: pass, rays/s, noise, and the useful fraction of the
    latest pass (it rises as adaptive emission learns, which the cumulative one, after it,
    shows only slowly). .3g: real scenes have fractions of 0.001 and below."""
    rps = stats.get("rays_per_second", 0.0)
    noise_text = "n/a" if not np.isfinite(noise) else f"{100 * noise:.1f}%"
    overall = stats.get("useful_fraction", 0.0)
    per_pass = stats.get("useful_fraction_per_pass") or [overall]
    return (f"Pass {stats.get('passes', 0)} | {rps / 1e6:.2f} M rays/s | noise {noise_text} | "
            f"useful {per_pass[-1]:.3g} (overall {overall:.3g})")
