"""Cancelling a render: the session stops within 0.5 s of the break, in the progressive loop
the engine uses and in a real `-f 1` render interrupted by Ctrl-C (SIGINT sets Blender's break
flag, which RenderEngine.test_break() reports); a break during the export or the scene build
ends the render when that step returns; a failing host callback stops the worker."""
import os
import signal
import subprocess
import threading
import time

import pytest

import fenestra as fx
import scenes
from conftest import blender_binary
from fenestra.progressive import Budget, run_progressive
from test_progressive import HEADER

pytestmark = pytest.mark.blender


def test_progressive_loop_cancels_quickly():
    direct, camera, sensors = scenes.build_fx()
    session = fx.Session(direct, camera=camera, sensors=sensors, threads=2,
                         rays_per_pass=1 << 18)
    start = time.monotonic()
    broke = []
    updates = []

    def test_break():
        if time.monotonic() - start > 1.5:
            broke.append(time.monotonic())
        return bool(broke)

    outcome = run_progressive(session, Budget(seconds=60.0), test_break,
                              lambda: updates.append(session.stats()["passes"]),
                              update_interval=0.5)
    assert outcome.status == "cancelled"
    # The requirement, from the break to run_progressive's return (the last update included).
    assert outcome.cancel_latency < 0.5, outcome.cancel_latency
    assert time.monotonic() - broke[0] < 0.5
    assert len(updates) >= 3  # about every update_interval, and once at the end
    assert session.stats()["passes"] > 0  # completed passes are kept


def test_budgets():
    direct, camera, sensors = scenes.build_fx()
    session = fx.Session(direct, camera=camera, sensors=sensors, threads=2, rays_per_pass=1 << 12)
    outcome = run_progressive(session, Budget(seconds=0, passes=3), lambda: False, lambda: None)
    assert outcome.status == "done" and session.stats()["passes"] == 3
    before = session.stats()["seconds"]
    start = time.monotonic()
    outcome = run_progressive(session, Budget(seconds=1.0, passes=0), lambda: False, lambda: None)
    elapsed = time.monotonic() - start
    run_seconds = session.stats()["seconds"] - before  # the core's clock: the same monotonic one
    assert outcome.status == "done"
    assert 1.0 - 1e-9 <= run_seconds <= elapsed  # the budget is used in full, never less
    # and ends as promptly as a cancel (the pass under way is abandoned at the deadline; the
    # host loop polls every 50 ms): the same 0.5 s, however loaded the machine
    assert elapsed < 1.0 + 0.5, elapsed
    assert Budget().resolved() == (None, 16)
    assert Budget(2.0, 10).progress(1.0, 2) == 0.5


def test_errors_in_the_worker_are_returned():
    class Broken:
        def run(self, passes=None, seconds=None):
            raise RuntimeError("boom")

        def cancel(self):
            pass

    outcome = run_progressive(Broken(), Budget(passes=1), lambda: False, lambda: None)
    assert outcome.status == "error" and str(outcome.error) == "boom"


# Prints when the engine's progressive loop has returned (the worker ended), on the monotonic
# clock, which on Linux is the same in every process.
STOP_TIME = """
import time
from fenestra import engine

def timed(*args, _run=engine.run_progressive, **kwargs):
    try:
        return _run(*args, **kwargs)
    finally:
        print(f"fenestra-test: stopped at {time.monotonic():.6f}", flush=True)

engine.run_progressive = timed
"""


@pytest.mark.parametrize("failing", ["on_update", "test_break"])
def test_a_failing_host_callback_stops_the_worker(failing):
    """If the host's callback raises (writing the render result, say), the session is cancelled
    and its worker joined before the error propagates: no render goes on unseen."""
    direct, camera, sensors = scenes.build_fx()
    session = fx.Session(direct, camera=camera, sensors=sensors, threads=2, rays_per_pass=1 << 14)
    start = time.monotonic()

    def fail_later():
        if time.monotonic() - start > 0.3:
            raise ValueError("host failed")
        return False

    callbacks = {"on_update": (lambda: False, fail_later), "test_break": (fail_later, lambda: None)}
    test_break, on_update = callbacks[failing]
    with pytest.raises(ValueError, match="host failed"):
        run_progressive(session, Budget(seconds=60.0), test_break, on_update, update_interval=0.1)
    # cancel returns within milliseconds; the bound leaves a loaded machine seconds of slack
    assert time.monotonic() - start < 0.3 + 5.0
    assert not any(t.name == "fenestra-session" for t in threading.enumerate())
    passes = session.stats()["passes"]
    time.sleep(0.2)
    assert session.stats()["passes"] == passes  # stopped, not running in the background


def test_ctrl_c_cancels_final_render(addon, tmp_path, user_scripts):
    from test_final_render import make_blend
    blend = make_blend(tmp_path, passes=0, time_limit=60.0)
    env = dict(os.environ, BLENDER_USER_SCRIPTS=str(user_scripts), PYTHONUNBUFFERED="1")
    proc = subprocess.Popen([blender_binary(), "-b", str(blend), "--addons", "fenestra",
                             "--python-expr", STOP_TIME, "-E", "FENESTRA", "-f", "1"], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, bufsize=1)
    lines, sent = [], None
    try:
        for line in proc.stdout:
            lines.append(line)
            if sent is None and HEADER.search(line):
                time.sleep(0.3)
                sent = time.monotonic()
                proc.send_signal(signal.SIGINT)
            if "Fenestra: cancelled" in line:
                break
        else:
            pytest.fail("render was not cancelled:\n" + "".join(lines))
        rest = proc.communicate(timeout=30)[0]  # Blender finishes the frame and quits
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert "Traceback" not in rest, rest
    latency = float(lines[-1].split("(")[1].split(" s")[0])
    assert latency < 0.5, lines[-1]
    # From the signal to the worker's end, the break polling included: the requirement, on
    # the system-wide monotonic clock both processes read (the pipe's delays do not count).
    output = "".join(lines) + rest
    stopped = float(output.split("fenestra-test: stopped at ")[1].split()[0])
    assert stopped - sent < 0.5, output


# Sends Blender SIGINT (which sets its break flag, as Esc does) from inside one step of a
# render: the export, or the Session constructor (the scene build).
BREAK_DURING = """
import os, signal, types
from fenestra import engine

def breaking(step):
    def call(*args, **kwargs):
        out = step(*args, **kwargs)
        os.kill(os.getpid(), signal.SIGINT)
        return out
    return call

if {stage!r} == "export":
    engine.export_depsgraph = breaking(engine.export_depsgraph)
else:
    engine._core = types.SimpleNamespace(Session=breaking(engine._core.Session))
"""


@pytest.mark.parametrize("stage,step", [("export", "the export"),
                                        ("session", "the scene build")])
def test_break_during_export_or_build_ends_cleanly(addon, tmp_path, user_scripts, stage, step):
    """Esc while the scene is exported or built (neither can be interrupted) is honoured as
    soon as that step returns: no pass, no traceback."""
    from conftest import run_blender
    from test_final_render import make_blend
    blend = make_blend(tmp_path, passes=0, time_limit=60.0)
    run = run_blender(["-b", str(blend), "--addons", "fenestra",
                       "--python-expr", BREAK_DURING.format(stage=stage),
                       "-E", "FENESTRA", "-f", "1"], user_scripts)
    assert f"Fenestra: cancelled during {step}, before the first pass" in run.stdout, \
        run.stdout + run.stderr
    assert "Traceback" not in run.stdout + run.stderr, run.stdout + run.stderr
    assert not HEADER.search(run.stdout)  # no pass was run
