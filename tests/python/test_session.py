"""Session behaviour the viewport and scripts rely on: restart with a new camera, live stats
while run() blocks in another thread, cancel, snapshots of one moment."""
import os
import pathlib
import threading
import time

import numpy as np
import pytest

import fenestra as fx

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENE = ROOT / "scenes/daylit_room/daylit_room.fenestra.json"


def _abandon_a_pass(session) -> bool:
    """Cancels a pass under way in another thread, as a view change in the viewport does;
    a few tries, for one that the cancel lands in. True once one has."""
    for _ in range(20):
        outcome = []
        worker = threading.Thread(target=lambda: outcome.append(session.run(passes=1)))
        worker.start()
        time.sleep(0.001)
        session.cancel()
        worker.join()
        session.run(passes=0)  # takes up a cancel that came after the pass had ended
        if outcome == [False]:
            return True
    return False


def _same_results(a, b):
    for read in ("luminance", "luminance_error", "illuminance", "illuminance_error",
                 "ray_entries"):
        assert np.array_equal(getattr(a, read)(), getattr(b, read)()), read
    for figure in ("passes", "rays_emitted", "rays_traced", "useful_fraction"):
        assert a.stats()[figure] == b.stats()[figure], figure


@pytest.mark.parametrize("first_width, first_height", [(None, None), (48, 36), (36, 48)])
def test_restart_with_a_new_camera_equals_a_fresh_session(first_width, first_height):
    """Same seed and threads: a restarted session repeats a fresh one bit for bit. Also from
    a film of another size, whose buffers restart makes anew; and from a film of as many
    pixels seen from elsewhere (a new view in the viewport), whose sums restart zeroes in
    place. Before the restart a pass is cancelled under way, as a view change does. With the
    fixed roulette: restart keeps what the learned one learned."""
    scene = fx.load_scene(str(SCENE))
    other = fx.Camera((1.0, 3.5, 1.5), (4.0, 0.0, 1.0), fov=60, width=48, height=36)
    first = None if first_width is None else fx.Camera(
        (4.5, 0.5, 2.0), (1.0, 3.5, 0.5), fov=60, width=first_width, height=first_height)
    options = dict(seed=5, threads=2, rays_per_pass=1 << 14, learned_roulette=False)
    s = fx.Session(scene, camera=first, **options)
    s.run(passes=1 if first else 3)
    _abandon_a_pass(s)
    s.restart(other)
    s.run(passes=4)
    fresh = fx.Session(scene, camera=other, **options)
    fresh.run(passes=4)
    _same_results(s, fresh)


@pytest.mark.parametrize("learning", [False, True])
def test_a_cancelled_pass_leaves_nothing_behind(learning):
    """A pass cancelled under way is discarded, its chunks' samples, its direct light and what
    it would have taught the strategy, the guide and the roulette: the session goes on as if
    it had never started (a time limit abandons passes the same way)."""
    scene = fx.load_scene(str(SCENE))
    options = dict(seed=5, threads=2, rays_per_pass=1 << 14)
    options.update(dict(emission="adaptive", guiding=True) if learning
                   else dict(learned_roulette=False))
    s = fx.Session(scene, **options)
    s.run(passes=3)
    assert _abandon_a_pass(s)
    s.run(passes=3)
    fresh = fx.Session(scene, **options)
    fresh.run(passes=6)
    _same_results(s, fresh)


def test_restart_in_place_equals_restart_through_fresh_buffers():
    """A film of the same size is zeroed in place, one of another size made anew: with what
    the strategy, the guide and the roulette learned kept, both lead to the same session
    (the feedback weights, made from the film, start over in both)."""
    scene = fx.load_scene(str(SCENE))
    first = fx.Camera((4.5, 0.5, 2.0), (1.0, 3.5, 0.5), fov=60, width=48, height=36)
    other = fx.Camera((1.0, 3.5, 1.5), (4.0, 0.0, 1.0), fov=60, width=48, height=36)
    larger = fx.Camera((1.0, 3.5, 1.5), (4.0, 0.0, 1.0), fov=60, width=64, height=48)
    options = dict(emission="adaptive", guiding=True, seed=7, threads=2, rays_per_pass=1 << 14)
    in_place, through = fx.Session(scene, camera=first, **options), \
        fx.Session(scene, camera=first, **options)
    for s in (in_place, through):
        s.run(passes=3)
    in_place.restart(other)
    through.restart(larger)
    through.restart(other)
    for s in (in_place, through):
        s.run(passes=4)
    _same_results(in_place, through)


def test_stats_are_live_during_run_and_cancel_is_prompt():
    scene = fx.load_scene(str(SCENE))
    s = fx.Session(scene, rays_per_pass=1 << 14)
    worker = threading.Thread(target=lambda: s.run(seconds=30))
    worker.start()
    time.sleep(1.0)
    live = s.stats()
    t0 = time.monotonic()
    s.cancel()
    worker.join()
    assert time.monotonic() - t0 < 0.2
    assert live["seconds"] > 0.5 and live["rays_per_second"] > 0
    assert s.stats()["seconds"] < 5


def test_cancel_before_run_is_not_lost():
    """A cancel that lands just before run() starts stops that run; the next run is normal."""
    scene = fx.load_scene(str(SCENE))
    s = fx.Session(scene, rays_per_pass=1 << 14)
    s.cancel()
    assert s.run(passes=5) is False
    assert s.stats()["passes"] == 0
    assert s.run(passes=1) is True
    assert s.stats()["passes"] == 1


def test_a_snapshot_beside_run_is_of_one_moment():
    """snapshot() reads the image, its error, the ray entries and the stats under one lock:
    taken while run() works in another thread, every snapshot is bit for bit the film of a
    same-seed session after the snapshot's pass count. (Separate reads, stats() then image(),
    luminance() and luminance_error(), mixed two passes about once a pass here.)"""
    scene = fx.load_scene(str(SCENE))
    camera = fx.Camera((4.6, 3.7, 1.6), (1.5, 0.0, 1.1), fov=75, width=64, height=48)
    options = dict(camera=camera, seed=3, threads=2, rays_per_pass=1 << 12)
    passes = 48
    reference = fx.Session(scene, **options)
    expected = []
    for _ in range(passes + 1):
        expected.append((reference.image(), reference.luminance(), reference.luminance_error(),
                         reference.ray_entries(), reference.stats()["rays_emitted"]))
        reference.run(passes=1)

    def check(snap):
        done = snap["stats"]["passes"]
        image, luminance, error, entries, rays = expected[done]
        got = (snap["image"], snap["luminance"], snap["luminance_error"], snap["ray_entries"])
        assert all(np.array_equal(a, b) for a, b in zip(got, (image, luminance, error, entries)))
        assert snap["stats"]["rays_emitted"] == rays
        return done

    s = fx.Session(scene, **options)
    worker = threading.Thread(target=lambda: s.run(passes=passes))
    worker.start()
    seen = set()
    while worker.is_alive():
        seen.add(check(s.snapshot()))
    worker.join()
    seen.add(check(s.snapshot()))
    assert len(seen) >= 2 and max(seen) == passes  # some taken before the end, and the end


def test_a_snapshot_of_sensors_only_has_empty_images():
    scene = fx.load_scene(str(SCENE))
    scene.camera = None  # else the scene's camera stands in
    s = fx.Session(scene, seed=1, rays_per_pass=1 << 12)
    s.run(passes=1)
    snap = s.snapshot()
    assert snap["image"].shape == (0, 0, 3)
    assert snap["luminance"].shape == snap["luminance_error"].shape == (0, 0)
    assert snap["stats"]["passes"] == 1


def test_the_time_limit_abandons_a_first_pass_longer_than_it():
    """A spent time budget stops the run, even within its first pass: a pass of 2^25 rays
    takes seconds here, and it was finished (a 1 s budget held to 134 s in Blender)."""
    s = fx.Session(fx.load_scene(str(SCENE)), emission="uniform", seed=1, rays_per_pass=1 << 25)
    start = time.monotonic()
    assert s.run(seconds=0.2)  # not cancelled
    elapsed = time.monotonic() - start
    assert s.stats()["passes"] == 0 and s.stats()["rays_emitted"] == 0
    assert elapsed < 1.5, elapsed  # the requirement: within 0.5 s of the deadline, loosely


def test_more_threads_than_the_machine_runs_are_its_cores_and_said_so():
    s = fx.Session(fx.load_scene(str(SCENE)), threads=10_000, rays_per_pass=1 << 10)
    s.run(passes=1)
    threads = s.stats()["threads"]
    assert 1 <= threads <= len(os.sched_getaffinity(0))
    assert f"threads=10000: this machine runs {threads} at once" in " ".join(s.stats()["warnings"])
