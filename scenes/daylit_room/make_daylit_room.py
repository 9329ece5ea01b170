"""The default scene until the inner room exists: a 5 x 4 x 3 m room with one glazed south
window, on open ground, under a CIE clear sky with the sun in the south-west."""
from __future__ import annotations

import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))
import _paths  # noqa: E402,F401

import numpy as np  # noqa: E402

import fenestra as fx  # noqa: E402
from fenestra.geometry import rectangle  # noqa: E402

W, D, H = 5.0, 4.0, 3.0             # interior: x east, y north, z up
WINDOW = (1.3, 0.9, 3.7, 2.4)        # (u0, v0, u1, v1) on the south wall, metres
GROUND = 16.0                        # side of the ground square around the room


def build(tagged: bool = True) -> fx.Scene:
    """The room; `tagged` tags the window pane 1 (window), else no face is tagged."""
    scene = fx.Scene()
    scene.add_mesh(*rectangle((0, 0, 0), (W, 0, 0), (0, D, 0)), material=fx.Diffuse(0.3),
                   name="floor")
    scene.add_mesh(*rectangle((0, 0, H), (W, 0, 0), (0, D, 0)), material=fx.Diffuse(0.8),
                   name="ceiling")
    walls = [rectangle((0, 0, 0), (W, 0, 0), (0, 0, H), holes=[WINDOW]),   # south
             rectangle((0, D, 0), (W, 0, 0), (0, 0, H)),                   # north
             rectangle((0, 0, 0), (0, D, 0), (0, 0, H)),                   # west
             rectangle((W, 0, 0), (0, D, 0), (0, 0, H))]                   # east
    for name, (v, t) in zip(["wall_south", "wall_north", "wall_west", "wall_east"], walls):
        scene.add_mesh(v, t, material=fx.Diffuse(0.6), name=name)
    u0, v0, u1, v1 = WINDOW
    v, t = rectangle((u0, 0, v0), (u1 - u0, 0, 0), (0, 0, v1 - v0))
    scene.add_mesh(v, t, material=fx.Glass(1.52, 0.96), portal=np.full(len(t), 1 if tagged else 0, dtype=np.int32),
                   name="window")
    g0 = -(GROUND - W) / 2, -(GROUND - D) / 2
    scene.add_mesh(*rectangle((g0[0], g0[1], 0), (GROUND, 0, 0), (0, GROUND, 0),
                              holes=[(-g0[0], -g0[1], -g0[0] + W, -g0[1] + D)]),
                   material=fx.Diffuse(0.2), name="ground")
    scene.sky = fx.Sky.cie(12, 35.0, 220.0, horizontal_illuminance=15000.0)
    scene.sun = fx.Sun(35.0, 220.0, 70000.0)
    scene.camera = fx.Camera((4.6, 3.7, 1.6), (1.5, 0.0, 1.1), fov=75.0, width=320, height=240)
    xs, ys = np.meshgrid(np.linspace(0.5, W - 0.5, 5), np.linspace(0.5, D - 0.5, 4))
    points = np.column_stack([xs.ravel(), ys.ravel(), np.full(xs.size, 0.8)])
    scene.sensors = fx.Sensors(points, np.tile([0.0, 0.0, 1.0], (len(points), 1)))
    scene.region = (100, 140, 220, 200)
    return scene


if __name__ == "__main__":
    out = pathlib.Path(__file__).with_name("daylit_room.fenestra.json")
    build().save(str(out))
    print(f"wrote {out}")
