"""A tiny test scene where one window is seen through another: the projections of two glazed
windows overlap (METHOD.md, "Overlapping windows", equation (5)).

Geometry (metres; +x east, +y north, +z up; floor level z = 0; walls 0.1 m thick, solid boxes
that overlap at the corners):

- Room, interior x 0..3, y 0..3, z 0..2.5. Its only opening is the inner window in its south
  wall (x 0.5..2.5, z 0.4..1.9, pane at y = -0.05).
- Porch in front of it, interior x 0..3, y -1.0..-0.1, z 0..2.5, closed everywhere except the
  outer window in its south wall (x 0.4..2.6, z 0.8..2.2, pane at y = -1.05), in line with the
  inner one.
- Both panes are fx.Glass(1.52, 0.96) tagged 1 (window); nothing else is tagged. Sunlight and
  skylight reach the room only through the outer pane and then the inner pane, so every useful
  portal ray crosses two tagged triangles of the same light path.
- Ground: 20 x 20 m at z = 0, with a hole exactly under the building.
- CIE clear sky (type 12), E_hz 15 klux; sun 70 klux at 35 deg elevation, azimuth 190 deg (a
  little west of south): the beam passes both windows and lands on the room's floor (the script
  prints where).

Black exterior (`build(exterior_reflectance=rho)`, not written to a file): the ground and the
outer half of the outer window's reveal (y -1.1..-1.05, between the wall's outer face and the
pane) get fx.Diffuse(rho) instead of 0.2 and 0.7; the porch-side half keeps 0.7. With rho = 0
every light path into the porch and the room crosses the outer pane on its first segment, so
portal emission with defensive alpha = 0 is unbiased. By reciprocity, an exterior surface can
send light into the outer pane only if it is visible from the pane looking out: that is the
sky, the ground and the outer half of the reveal. The wall's outer face y = -1.1 is coplanar
with the recess's mouth, and the side, back and roof faces (and the parapet tops) have the
wall's solid between them and the pane. The inner pane is seen only from the porch, whose light
has already crossed the outer pane. tests/python/test_portal.py checks this by casting rays
out of the outer pane.

Wrong marking (`build(outer_tagged=False)`, not written to a file): only the inner pane is
tagged. Portal rays then aim at the inner pane alone, so light that reaches it after bouncing
in the porch is emitted only by the defensive uniform rays, which enter the large outer pane
often enough to resolve it in seconds: the 2 cm gap of the inner room's wrong marking, made
measurable.

The camera (64 x 48) stands in the room's north-east corner and looks down at the sunlit floor;
`scene.region` is a rectangle inside the sun patch; 6 sensors lie on the floor (z = 0.01).

Usage: python3 make_two_windows.py [OUTPUT_DIR]   (default: this script's directory)
"""
from __future__ import annotations

import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))
import _paths  # noqa: E402,F401

import numpy as np  # noqa: E402

import fenestra as fx  # noqa: E402
from fenestra.geometry import box, merge, rectangle, slab  # noqa: E402
from _daylight import clear_sky_and_sun, pane_grid, print_patch, receivers, sunbeam  # noqa: E402

T = 0.1
H = 2.5
Z_WALL = (-0.3, H + 0.25)
ROOM = (0.0, 0.0, 3.0, 3.0)          # interior x0, y0, x1, y1
PORCH_Y = (-1.0, -0.1)               # porch interior, y0..y1 (same x as the room)
INNER_WINDOW = (0.5, 0.4, 2.5, 1.9)  # x0, z0, x1, z1 in the wall y -0.1..0
OUTER_WINDOW = (0.4, 0.8, 2.6, 2.2)  # in the wall y -1.1..-1.0
PANES_Y = (-1.05, -0.05)             # outer, inner
GROUND = 20.0

SUN_ELEVATION, SUN_AZIMUTH = 35.0, 190.0
SKY_HORIZONTAL, SUN_NORMAL = 15000.0, 70000.0
WALL, CEILING, FLOOR, GROUND_RHO = 0.7, 0.8, 0.35, 0.2

CAMERA = dict(position=(2.7, 2.8, 1.6), look_at=(1.3, 1.2, 0.0), fov=70.0, width=64, height=48)
REGION = (22, 26, 40, 38)
SENSORS = [(x, y, 0.01) for y in (0.75, 1.5, 2.25) for x in (1.0, 2.0)]


def build(exterior_reflectance: float | None = None, outer_tagged: bool = True) -> fx.Scene:
    """The scene. exterior_reflectance=None is the committed scene; a number rho gives the
    ground and the outer half of the outer window's reveal fx.Diffuse(rho) (see the module
    docstring: with rho = 0 no exterior surface that can see a portal reflects light).
    outer_tagged=False tags the inner pane only: a wrong marking, which misses the light that
    bounces in the porch before the inner pane (the test-only variant of the module
    docstring)."""
    scene = fx.Scene()
    zlo, zhi = Z_WALL
    x0, y0, x1, y1 = ROOM
    py0, py1 = PORCH_Y
    inner, (inner_reveal,) = slab((x0 - T, py1, zlo), (x1 + T, y0, zhi), 1, holes=[INNER_WINDOW])
    outer, (outer_reveal,) = slab((x0 - T, py0 - T, zlo), (x1 + T, py0, zhi), 1,
                                  holes=[OUTER_WINDOW])
    north, _ = slab((x0 - T, y1, zlo), (x1 + T, y1 + T, zhi), 1)
    west, _ = slab((x0 - T, py0 - 0.05, zlo), (x0, y1 + 0.05, zhi), 0)
    east, _ = slab((x1, py0 - 0.05, zlo), (x1 + T, y1 + 0.05, zhi), 0)
    if exterior_reflectance is None:
        scene.add_mesh(*merge(inner, outer, north, west, east, inner_reveal, outer_reveal),
                       material=fx.Diffuse(WALL), name="walls")
    else:
        # The outer reveal cut at the pane: its outer half is exterior, the porch half is not.
        _, (outside,) = slab((x0 - T, py0 - T, zlo), (x1 + T, PANES_Y[0], zhi), 1,
                             holes=[OUTER_WINDOW])
        _, (inside,) = slab((x0 - T, PANES_Y[0], zlo), (x1 + T, py0, zhi), 1,
                            holes=[OUTER_WINDOW])
        scene.add_mesh(*merge(inner, outer, north, west, east, inner_reveal, inside),
                       material=fx.Diffuse(WALL), name="walls")
        scene.add_mesh(*outside, material=fx.Diffuse(exterior_reflectance),
                       name="outer_reveal_outside")
    for name, (wx0, wz0, wx1, wz1), y in (("window_outer", OUTER_WINDOW, PANES_Y[0]),
                                          ("window_inner", INNER_WINDOW, PANES_Y[1])):
        v, t = rectangle((wx0, y, wz0), (wx1 - wx0, 0, 0), (0, 0, wz1 - wz0))
        tag = 0 if name == "window_outer" and not outer_tagged else 1
        scene.add_mesh(v, t, material=fx.Glass(1.52, 0.96),
                       portal=np.full(len(t), tag, dtype=np.int32), name=name)
    for name, (fy0, fy1) in (("room", (y0, y1)), ("porch", (py0, py1))):
        scene.add_mesh(*box((x0, fy0, -0.2), (x1, fy1, 0.0)), material=fx.Diffuse(FLOOR),
                       name=f"floor_{name}")
        scene.add_mesh(*box((x0, fy0, H), (x1, fy1, H + 0.15)), material=fx.Diffuse(CEILING),
                       name=f"ceiling_{name}")
    gx0 = 0.5 * (x0 + x1) - GROUND / 2
    gy0 = 0.5 * (py0 - T + y1 + T) - GROUND / 2
    hole = (x0 - T - gx0, py0 - T - gy0, x1 + T - gx0, y1 + T - gy0)
    scene.add_mesh(*rectangle((gx0, gy0, 0.0), (GROUND, 0, 0), (0, GROUND, 0), holes=[hole]),
                   material=fx.Diffuse(GROUND_RHO if exterior_reflectance is None
                                       else exterior_reflectance), name="ground")

    clear_sky_and_sun(scene, SUN_ELEVATION, SUN_AZIMUTH, SKY_HORIZONTAL, SUN_NORMAL)
    receivers(scene, CAMERA, SENSORS, REGION)
    return scene


def sun_patch(scene: fx.Scene, n: int = 40) -> dict[str, np.ndarray]:
    """First opaque hits of the sunbeam aimed at a grid on the outer pane (glass ignored)."""
    wx0, wz0, wx1, wz1 = OUTER_WINDOW
    targets = pane_grid((wx0, PANES_Y[0], wz0), (wx1 - wx0, 0, 0), (0, 0, wz1 - wz0), n)
    opaque = np.array([m.kind != "glass" for m in scene.materials])[scene.material_ids]
    return sunbeam(scene, targets, opaque, distance=40.0)[0]


def main(argv: list[str]) -> int:
    out_dir = pathlib.Path(argv[1]) if len(argv) > 1 else pathlib.Path(__file__).parent
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / "two_windows.fenestra.json"
    scene = build()
    scene.save(str(path))
    print(f"wrote {path}: {scene.triangle_count} triangles, "
          f"{int((scene.portal_tags == 1).sum())} window triangles")
    patch = sun_patch(scene)
    print(f"sunbeam aimed at the outer pane (elevation {SUN_ELEVATION}, azimuth {SUN_AZIMUTH}):")
    print_patch(patch, width=14)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
