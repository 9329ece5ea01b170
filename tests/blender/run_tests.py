"""Runs the headless Blender tests with pytest inside Blender's own Python:

    blender -b --factory-startup --python tests/blender/run_tests.py -- [pytest args]

Puts python_addon on sys.path (so `import fenestra` is this checkout), makes Debian's
python3-pytest importable, and exits with pytest's exit code (Blender propagates sys.exit).
"""
import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(ROOT / "python_addon"))
sys.path.insert(0, str(HERE))
for extra in ("/usr/lib/python3/dist-packages",):
    if extra not in sys.path:
        sys.path.append(extra)

try:
    import pytest
except ImportError as error:
    print(f"run_tests.py: pytest is not importable in Blender's Python ({error}); "
          f"install python3-pytest", file=sys.stderr)
    sys.exit(2)

args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
# Test files may be named relative to tests/blender (run_all.sh -q test_export.py).
args = [str(HERE / a) if not a.startswith("-") and not pathlib.Path(a.split("::")[0]).exists()
        and (HERE / a.split("::")[0]).exists() else a for a in args]
if not any(not a.startswith("-") and pathlib.Path(a.split("::")[0]).exists() for a in args):
    args = [str(HERE), *args]
code = pytest.main(["-p", "no:cacheprovider", "--rootdir", str(HERE), *args])
sys.stdout.flush()
sys.exit(int(code))
