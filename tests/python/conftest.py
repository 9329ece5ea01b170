"""The in-tree package on the path, and the order the test files run in."""
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python_addon"))

# The slowest files first (tools/test.sh: `pytest -n 2 --dist loadfile` hands files to the two
# workers in collection order), so that the workers end together: alphabetically the slow
# test_portal.py came late and ran on while the other worker sat idle. Seconds per file
# under CI's load (session 35): 345, 324, 213, 172, 91, 77; the rest together ~70.
SLOWEST_FIRST = ("test_portal.py", "test_adaptive_house.py", "test_adaptive_snow_house.py",
                 "test_guiding.py", "test_learned_roulette.py", "test_aim_at_glass.py")


def pytest_collection_modifyitems(items):
    def rank(item):
        name = item.path.name
        return SLOWEST_FIRST.index(name) if name in SLOWEST_FIRST else len(SLOWEST_FIRST)

    items.sort(key=rank)  # stable: each file's tests keep their order
