"""The interactive (viewport) render, without Blender: the pinhole camera that covers a 3D
view's region, and a progressive render that keeps running in a background thread and
restarts when the view or the scene changes. The engine (engine.py) feeds it from
`view_update`/`view_draw` and draws its latest image; nothing here imports bpy, and the worker
thread touches only core objects, never Blender data.

Threads. One worker per scene build: it builds the `Session` (the BVH; the constructor releases
the GIL, so the UI keeps running), then runs one pass at a time. Between passes it applies the
latest requested view with `Session.restart(camera)`, which keeps the BVH and what the emission
strategy learned. A new view or a new scene cancels the pass under way (`Session.cancel()`
returns within milliseconds), so the main thread never waits for a pass. A new scene starts a
new worker; the previous one notices its generation is stale and ends after its current step.

A BVH build cannot be cancelled, so builds are coalesced: at most one is in flight, and a scene
that arrives meanwhile waits as the one pending build (a newer one replaces it). The worker
that was building drops its stale session and builds the pending scene next.
"""
from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass
from typing import Optional

import numpy as np

MAX_FILM_PIXELS = 4_000_000


@dataclass(frozen=True)
class ViewFrame:
    """A symmetric pinhole frustum that covers a region's perspective projection (which may be
    off-centre: a camera view that is panned or zoomed, lens shift), and where its film lands in
    the region.

    position, look_at, up, fov (horizontal, degrees), width, height: the fx.Camera.
    rect: (x0, y0, x1, y1) of the film in region pixels, origin bottom-left (Blender's)."""
    position: tuple
    look_at: tuple
    up: tuple
    fov: float
    width: int
    height: int
    rect: tuple

    def camera(self):
        from . import _core
        return _core.Camera(self.position, self.look_at, up=self.up, fov=self.fov,
                            width=self.width, height=self.height)


def view_frame(view_matrix, window_matrix, region_width: int, region_height: int,
               scale: float = 1.0) -> Optional[ViewFrame]:
    """The ViewFrame of a 3D view: `view_matrix` world -> view (looking down -Z, Y up),
    `window_matrix` the projection, both 4x4 (any nested sequence); `scale` the film's pixels
    per region pixel. None for an orthographic projection (no pinhole camera matches it).

    A perspective projection maps u = x/(-z), v = y/(-z) to x_ndc = P00 u - P02 and
    y_ndc = P11 v - P12, so the region spans u in [(P02 - 1)/P00, (P02 + 1)/P00] and likewise
    for v. The film is the smallest symmetric frustum around the view axis holding that span,
    with square pixels of the region's pitch divided by `scale`."""
    view = np.asarray(view_matrix, dtype=np.float64).reshape(4, 4)
    proj = np.asarray(window_matrix, dtype=np.float64).reshape(4, 4)
    if abs(proj[3, 3]) > 1e-9 or abs(proj[3, 2]) < 1e-12:
        return None
    w, h = max(1, int(region_width)), max(1, int(region_height))
    p00, p02, p11, p12 = proj[0, 0], proj[0, 2], proj[1, 1], proj[1, 2]
    if not (p00 > 0 and p11 > 0):
        return None
    u0, u1 = (p02 - 1) / p00, (p02 + 1) / p00
    v0, v1 = (p12 - 1) / p11, (p12 + 1) / p11
    pitch = (u1 - u0) / (w * max(scale, 1e-3))
    half_u, half_v = max(abs(u0), abs(u1)), max(abs(v0), abs(v1))
    width = max(1, math.ceil(2 * half_u / pitch - 1e-3))
    height = max(1, math.ceil(2 * half_v / pitch - 1e-3))
    if width * height > MAX_FILM_PIXELS:
        shrink = math.sqrt(MAX_FILM_PIXELS / (width * height))
        pitch /= shrink
        width = max(1, math.ceil(2 * half_u / pitch - 1e-3))
        height = max(1, math.ceil(2 * half_v / pitch - 1e-3))
    half_u, half_v = width * pitch / 2, height * pitch / 2
    fov = math.degrees(2 * math.atan(half_u))

    inverse = np.linalg.inv(view)
    position = inverse[:3, 3]
    up = inverse[:3, 1] / np.linalg.norm(inverse[:3, 1])
    forward = -inverse[:3, 2] / np.linalg.norm(inverse[:3, 2])

    def px(u):  # film tangent coordinate -> region pixel
        return (p00 * u - p02 + 1) / 2 * w

    def py(v):
        return (p11 * v - p12 + 1) / 2 * h

    rect = (px(-half_u), py(-half_v), px(half_u), py(half_v))

    def rounded(values, digits=9):  # so that the same view compares equal
        return tuple(round(float(c), digits) for c in values)

    return ViewFrame(rounded(position), rounded(position + forward), rounded(up),
                     round(fov, 9), width, height, rounded(rect, 6))


@dataclass
class Snapshot:
    """The latest image of a viewport render and what it shows."""
    rgb: np.ndarray  # (H, W, 3) linear RGB, cd/m², row 0 at the top
    luminance: np.ndarray  # (H, W) cd/m²
    error: np.ndarray  # (H, W) standard error of the luminance
    entries: np.ndarray  # (H, W) ray entries per emitted ray (Session.ray_entries)
    frame: ViewFrame
    stats: dict
    serial: int  # increases with every finished pass or restart


class ViewportRender:
    """A progressive render that runs until stopped, in a background thread.

    rebuild(scene, frame): a new scene (a new Session, built in the worker).
    set_view(frame): the same scene from another view (Session.restart at the next pass
        boundary; the pass under way is cancelled).
    snapshot(): the latest image and statistics, from any thread.
    stop(): ends the worker; called when the engine is freed."""

    def __init__(self, session_options: dict, pass_limit: int = 0, time_limit: float = 0.0):
        self.options = dict(session_options)
        self.pass_limit = pass_limit if pass_limit and pass_limit > 0 else None
        self.time_limit = time_limit if time_limit and time_limit > 0 else None
        self._cond = threading.Condition()
        self._generation = 0
        self._stopped = False
        self._session = None  # the current generation's session, once built
        self._frame: Optional[ViewFrame] = None  # the view the session renders
        self._pending: Optional[ViewFrame] = None  # a view to switch to
        self._requested: Optional[ViewFrame] = None  # the last view asked for
        self._serial = 0
        self._view_start = 0.0  # monotonic time of the last (re)start
        self._state = "idle"  # idle, building, rendering, done, error, stopped
        self._error: Optional[str] = None
        self._threads: list[threading.Thread] = []
        self._building = False  # a worker is in the Session constructor
        self._next_build: Optional[tuple] = None  # (generation, scene, frame) waiting for it
        self.drawn_serial = -1  # set by whoever draws the snapshots
        self.status_text = ""  # the header line last shown for it

    # -- control (main thread) ------------------------------------------------------------

    def rebuild(self, scene, frame: ViewFrame, session_options: Optional[dict] = None) -> None:
        with self._cond:
            if self._stopped:
                return
            if session_options is not None:
                self.options = dict(session_options)
            self._generation += 1
            generation = self._generation
            old, self._session = self._session, None
            self._frame, self._pending, self._requested = None, None, frame
            self._state, self._error = "building", None
            self._serial += 1
            self._cond.notify_all()
            queued = self._building
            if queued:  # the worker building takes this scene next
                self._next_build = (generation, scene, frame)
            self._building = True
        if old is not None:
            old.cancel()
        if queued:
            return
        self._threads = [t for t in self._threads if t.is_alive()]
        worker = threading.Thread(target=self._work, args=(generation, scene, frame),
                                  name=f"fenestra-viewport-{generation}", daemon=True)
        self._threads.append(worker)
        worker.start()

    def fail(self, message: str) -> None:
        """Drops the current scene (its worker ends) and shows `message` as the error, e.g.
        when the scene could not be exported; a later rebuild() starts again."""
        with self._cond:
            if self._stopped:
                return
            self._generation += 1
            session, self._session = self._session, None
            self._frame = self._pending = self._requested = None
            self._next_build = None
            self._state, self._error = "error", message
            self._serial += 1
            self._cond.notify_all()
        if session is not None:
            session.cancel()

    def set_view(self, frame: ViewFrame) -> None:
        with self._cond:
            if self._stopped or frame == self._requested:
                return
            self._requested = frame
            session = self._session
            if session is None:  # still building: it starts with this view
                self._pending = frame
                return
            self._pending = frame
            self._cond.notify_all()
        session.cancel()

    def set_limits(self, pass_limit: int = 0, time_limit: float = 0.0) -> None:
        """Pass and time budget per view (0: none); a render that was done goes on when the
        budget grows."""
        with self._cond:
            self.pass_limit = pass_limit if pass_limit and pass_limit > 0 else None
            self.time_limit = time_limit if time_limit and time_limit > 0 else None
            self._cond.notify_all()

    @property
    def building(self) -> bool:
        """Whether a scene is being built (the BVH: it cannot be cancelled)."""
        return self._building

    @property
    def requested(self) -> Optional[ViewFrame]:
        return self._requested

    def stop(self, timeout: float = 2.0) -> bool:
        """Cancels and joins the workers; True when they all ended within `timeout` seconds (a
        worker still building a BVH finishes that on its own objects, then ends)."""
        with self._cond:
            self._stopped = True
            self._generation += 1
            self._next_build = None
            session, self._session = self._session, None
            self._state = "stopped"
            self._cond.notify_all()
        deadline = time.monotonic() + timeout
        for worker in self._threads:
            while worker.is_alive() and time.monotonic() < deadline:
                if session is not None:
                    session.cancel()  # until the worker is gone: each cancel stops one run
                worker.join(0.02)
        alive = any(t.is_alive() for t in self._threads)
        self._threads = [t for t in self._threads if t.is_alive()]
        return not alive

    # -- state (any thread) ---------------------------------------------------------------

    @property
    def state(self) -> str:
        return self._state

    @property
    def error(self) -> Optional[str]:
        return self._error

    @property
    def serial(self) -> int:
        return self._serial

    @property
    def active(self) -> bool:
        """Whether more images are coming (building or rendering)."""
        return self._state in ("building", "rendering")

    def snapshot(self) -> Optional[Snapshot]:
        with self._cond:
            session, frame, serial = self._session, self._frame, self._serial
            if session is None or frame is None:
                return None
            film = session.snapshot()  # all of one moment, while the worker runs passes
        return Snapshot(film["image"], film["luminance"], film["luminance_error"],
                        film["ray_entries"], frame, film["stats"], serial)

    # -- the worker -----------------------------------------------------------------------

    def _limit_reached(self, session) -> bool:
        passes = session.stats()["passes"]
        if self.pass_limit is not None and passes >= self.pass_limit:
            return True
        if self.time_limit is not None and time.monotonic() - self._view_start >= self.time_limit:
            return True
        return False

    def _build(self, generation: int, scene, frame: ViewFrame):
        """Builds Sessions until no newer scene waits: (generation, session, frame) of the
        last one, or None if it failed (the error is shown) or is stale."""
        from . import _core
        while True:
            with self._cond:
                pending, self._pending = self._pending, None
            if pending is not None:
                frame = pending
            try:
                session = _core.Session(scene, camera=frame.camera(), sensors=None,
                                        **self.options)
                error = None
            except Exception as failure:  # reported in the viewport's header, never lost here
                session, error = None, str(failure)
            with self._cond:
                if self._next_build is not None:
                    generation, scene, frame = self._next_build
                    self._next_build = None
                    continue  # this session is stale: build the newer scene
                self._next_build = None
                self._building = False
                if generation != self._generation:
                    return None
                if error is not None:
                    self._state, self._error = "error", error
                    self._serial += 1
                    return None
                return generation, session, frame

    def _work(self, generation: int, scene, frame: ViewFrame) -> None:
        built = self._build(generation, scene, frame)
        if built is None:
            return
        generation, session, frame = built
        with self._cond:
            if generation != self._generation:
                return
            self._session, self._frame = session, frame
            self._view_start = time.monotonic()
            self._state = "rendering"
            self._serial += 1
        while True:
            with self._cond:
                while True:
                    if generation != self._generation:
                        return
                    pending, self._pending = self._pending, None
                    if pending is not None and pending != self._frame:
                        try:
                            session.restart(pending.camera())
                        except Exception as error:
                            self._state, self._error = "error", str(error)
                            self._serial += 1
                            return
                        self._frame = pending
                        self._view_start = time.monotonic()
                        self._state = "rendering"
                        self._serial += 1
                    if not self._limit_reached(session):
                        if self._state == "done":  # the budget grew
                            self._state = "rendering"
                            self._serial += 1
                        break
                    if self._state != "done":
                        self._state = "done"
                        self._serial += 1
                    self._cond.wait()  # until a new view, a new scene or stop
            try:
                session.run(passes=1)
            except Exception as error:
                with self._cond:
                    if generation == self._generation:
                        self._state, self._error = "error", str(error)
                        self._serial += 1
                return
            with self._cond:
                if generation == self._generation:
                    self._serial += 1
