"""Lets scene scripts import the in-tree `fenestra` package."""
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python_addon"))
