"""Fixtures for the headless Blender tests (run inside Blender by run_tests.py)."""
import os
import pathlib
import shutil
import subprocess
import sys

import pytest

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[1]
ADDON = ROOT / "python_addon" / "fenestra"
if str(ROOT / "python_addon") not in sys.path:
    sys.path.insert(0, str(ROOT / "python_addon"))
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

try:
    import bpy  # noqa: F401
    IN_BLENDER = True
except ImportError:
    IN_BLENDER = False


def pytest_collection_modifyitems(config, items):
    if IN_BLENDER:
        return
    skip = pytest.mark.skip(reason="needs Blender: run tests/blender/run_all.sh")
    for item in items:
        if "blender" in item.keywords:
            item.add_marker(skip)


def pytest_configure(config):
    config.addinivalue_line("markers", "blender: needs bpy (runs inside Blender)")


@pytest.fixture(scope="session")
def addon():
    """The add-on enabled once for the whole run, as Blender's add-on manager does it."""
    import addon_utils
    module = addon_utils.enable("fenestra", default_set=True)
    assert module is not None, "addon_utils.enable('fenestra') failed"
    yield module
    addon_utils.disable("fenestra", default_set=True)


@pytest.fixture
def empty_file(addon):
    """An empty Blender file (no objects, no world) with the add-on enabled."""
    import bpy
    bpy.ops.wm.read_homefile(use_empty=True)
    yield bpy.context.scene


def blender_binary() -> str:
    if IN_BLENDER:
        import bpy
        if bpy.app.binary_path:
            return bpy.app.binary_path
    return shutil.which("blender") or "blender"


@pytest.fixture(scope="session")
def user_scripts(tmp_path_factory):
    """A BLENDER_USER_SCRIPTS directory whose addons/fenestra links to this checkout, so a
    child Blender finds the add-on with `--addons fenestra`."""
    scripts = tmp_path_factory.mktemp("user_scripts")
    (scripts / "addons").mkdir()
    os.symlink(ADDON, scripts / "addons" / "fenestra")
    return scripts


def run_blender(args, user_scripts=None, timeout=120, **kwargs):
    env = dict(os.environ)
    if user_scripts is not None:
        env["BLENDER_USER_SCRIPTS"] = str(user_scripts)
    return subprocess.run([blender_binary(), *args], env=env, capture_output=True, text=True,
                          timeout=timeout, **kwargs)
