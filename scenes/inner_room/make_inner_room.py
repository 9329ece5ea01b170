"""The article's "inner room" (METHOD.md): a windowless room lit only through the 2 cm gap under
its closed door, beside a daylit outer room.

Geometry (metres; +x east, +y north, +z up; floor level z = 0; walls 0.2 m thick, solid boxes):

- Outer room, interior x 0..6, y 0..5, z 0..3. A large glazed window in the south wall
  (x 1..5, z 0.9..2.4, one pane of fx.Glass(1.52, 0.96) in the middle of the wall, y = -0.1)
  and an open doorway without a leaf at the east end of the north wall (x 4.9..5.9, z 0..2.2).
- Inner room, interior x 6.2..10.2, y 0..4, z 0..3, east of the outer room; the two share the
  wall x 6..6.2. No windows. Its door (y 1.5..2.4, z 0..2.1) in the shared wall is closed by a
  Diffuse leaf 4 cm thick (x 6.14..6.18, inset 2 cm from the inner room's face) whose bottom edge
  is 2 cm above the threshold: the slot x 6.14..6.18, y 1.5..2.4, z 0..0.02 is the only way
  into the inner room. Walls are boxes that overlap at the corners (same material where their
  faces coincide) and run past the floor and roof slabs, so no seam is open.
- Ground: a 30 x 30 m square at z = 0 with a hole exactly under the building's footprint.
- Materials (Diffuse): walls 0.7, ceilings 0.8, floors 0.35, the door leaf 0.5, the dark
  lining of the slot under it (the rubber threshold strip, the leaf's bottom edge and the
  2 cm of jamb beside them) 0.1, ground 0.2.
- Sky: CIE type 12 (clear), sun at 32 deg elevation, azimuth 225 deg (south-west),
  E_hz(sky) = 15 klux, E_n(sun) = 70 klux.

Light path. The sun enters through the south window heading north-east and lays its patch on
the outer room's floor in front of the shared wall, partly up the wall and into the door's
recess (`python3 make_inner_room.py` prints where). Light reflected in the outer room, above
all by the sunlit recess and floor in front of the leaf, passes the slot under the leaf and
lights a fan of the inner room's floor in front of the door and a low band of the far walls.

What the slot sees directly, and so what a marking of the gap alone emits (the article's wrong
marking, which reads 5.7x too dark because the rest "arrives after bouncing in the outer room";
here 0.18 = 1/5.4 at the inner sensors, tests/python/test_portal.py):
- The sun, on the lining: at 32 deg the beam drops 3.5 cm over the slot's 4 cm depth, so it
  lands on the threshold strip just inside (0.3% of the beam): about 4/5 of the gap-only
  reading. The lining is dark so that this stays small; lined like the leaf (0.5) it was some
  40% of the inner room's light.
- The low south-western sky through the lower window (about 1/5): the slot's 1:2 aspect passes
  only directions within atan(0.5 cos theta) of the horizontal, which reach the window's sill
  only for x < 4.3.
- The doorway hardly at all: from the slot, the north wall's east end is seen past the door
  recess's jambs only west of x ~5.5 and below ~0.3 m, so the northern sky shows as a sliver at
  the horizon (blocking the doorway changes the gap-only reading by under 1%).

Camera (160 x 120): at (8.9, 0.5, 1.5) in the inner room, looking north-west to the right of the
door: the door wall fills the left of the frame (the leaf, and the gap as a thin bright line
where the camera sees the sunlit recess through it), the corner and the north wall the right.
`scene.region` = (112, 48, 160, 64) is the low band of the north wall (y = 4, x 7.1..8.4,
z 0.1..0.6) right of the door, where the fan of light rising through the gap lands first (the
slot passes only directions within ~26 deg of the horizontal); it does not include the gap
itself. Sensors (normal +z): six in the inner room, four 5 cm above the floor and two
at 0.8 m, then two in the outer room at 0.8 m (the second one in the sunbeam).

Black exterior (`build(exterior_reflectance=rho)`, not written to a file): the ground and the
outer half of the south window's reveal (y -0.2..-0.1, between the wall's outer face and the
pane) get fx.Diffuse(rho) instead of 0.2 and 0.7; the inner half keeps 0.7 (it lies behind the
pane, so its light has already crossed a portal). With rho = 0 every light path that reaches
the interior crosses a marked portal on its first segment (the sky or the sun straight into the
pane or into the doorway's hull), which is the case where portal emission with defensive
alpha = 0 is unbiased. The argument, by reciprocity: an exterior surface can send light into a
portal only if it is visible from the portal's outer face, looking out. From the pane (recessed
0.1 m in the wall) one sees the sky, the ground and the outer half of the reveal, nothing else:
the wall's outer face y = -0.2 is coplanar with the recess's mouth, and every other exterior face
(west, east, north faces, roof and wall tops, the wall parts below ground) lies behind that plane
or above the parapet, with the wall's solid between it and the pane. The doorway's hull is the
box y 5..5.2 of the doorway, so its whole reveal (threshold, jambs, head) is on the hull's own
faces: light reaching the reveal from outside crosses the hull's outer face first. From that
outer face (y = 5.2, coplanar with the north wall's outer face) one sees only the sky and the
ground: the inner room's walls end at y = 4.2, behind that plane, and the roof and wall tops are
behind the north wall's solid. So the ground and the outer reveal are the only exterior
surfaces that can see a portal; tests/python/test_portal.py checks this by casting rays out of
both apertures. `build(exterior_reflectance=0, ground=0)` leaves the black ground out: it
changes no light, but the uniform disk then covers only the building, so the uniform
reference in the tests needs some 6 times fewer rays for the same error.

Test-only variant (`build(gap=WIDE_GAP, ground=SMALL_GROUND)`, not written to a file): the leaf
raised to leave a 2 m gap and the ground cut to 12 x 12 m. With the 2 cm gap, the light that
bounces in the outer room before the gap reaches the inner room under a gap-only marking only
through the defensive uniform rays, about 1 in 10^7 of them; the wide gap and the smaller scene
(the uniform disk covers the scene's bounding sphere: 240 instead of 1400 m^2) make that
measurable in seconds, so tests/python/test_portal.py uses the variant to show that alpha = 0.1
recovers that light and alpha = 0 does not. Both knobs change the cost of the defensive rays,
not the estimator.

Two files are written:

- `inner_room.fenestra.json`: portal tags as a user marks the outer room's openings, the
  article's "toward the outer door and window": the window pane is tagged 1 (window), and the
  reveal of the open north doorway (threshold, both jambs and head, one connected group) is
  tagged 3 (opening), so its convex hull is the doorway's box, whose inner and outer faces span
  the aperture.
- `inner_room_gap.fenestra.json`: the same scene, with the article's wrong marking "toward the
  gap under the door" and nothing else tagged. The slot has no faces of its own, and an aperture
  face must not block light, so the tagged faces are the four that line the slot: the threshold
  strip under the leaf, the leaf's bottom face and the two 2 cm strips of the jambs beside them,
  welded into one connected mesh of 8 triangles, tagged 3 (opening). Their corners are exactly
  the slot's eight corners, so their convex hull is the slot's box: its two 0.9 x 0.02 m faces
  x = 6.14 and x = 6.18 are the gap's apertures, and no other face is tagged.

Usage: python3 make_inner_room.py [OUTPUT_DIR]   (default: this script's directory)
"""
from __future__ import annotations

import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))
import _paths  # noqa: E402,F401

import numpy as np  # noqa: E402

import fenestra as fx  # noqa: E402
from fenestra.geometry import box, merge, rectangle, slab, weld  # noqa: E402
from _daylight import clear_sky_and_sun, pane_grid, print_patch, receivers, sunbeam  # noqa: E402

T = 0.2                              # wall thickness
H = 3.0                              # interior height, both rooms
Z_WALL = (-0.4, H + 0.3)             # walls run past the floor slab and the roof slab
OUTER = (0.0, 0.0, 6.0, 5.0)         # interior x0, y0, x1, y1
INNER = (6.2, 0.0, 10.2, 4.0)
WINDOW = (1.0, 0.9, 5.0, 2.4)        # south wall: x0, z0, x1, z1
WINDOW_PANE_Y = -0.1
DOORWAY = (4.9, 0.0, 5.9, 2.2)       # north wall, open: x0, z0, x1, z1
DOOR = (1.5, 0.0, 2.4, 2.1)          # shared wall x 6..6.2: y0, z0, y1, z1
LEAF_X = (6.14, 6.18)                # leaf thickness, 2 cm in from the inner room's face
GAP = 0.02                           # the leaf's bottom edge above the threshold
GROUND = 30.0                        # side of the ground square
WIDE_GAP, SMALL_GROUND = 2.0, 12.0   # the test-only variant (module docstring)

SUN_ELEVATION, SUN_AZIMUTH = 32.0, 225.0
SKY_HORIZONTAL, SUN_NORMAL = 15000.0, 70000.0

WALL, CEILING, FLOOR, LEAF, LINING, GROUND_RHO = 0.7, 0.8, 0.35, 0.5, 0.1, 0.2

CAMERA = dict(position=(8.9, 0.5, 1.5), look_at=(6.7, 2.9, 0.2), fov=65.0, width=160,
              height=120)
REGION = (112, 48, 160, 64)

INNER_SENSORS = [(6.5, 1.95, 0.05), (7.0, 2.3, 0.05), (7.6, 1.6, 0.05), (8.5, 2.6, 0.05),
                 (7.5, 3.0, 0.8), (9.2, 1.2, 0.8)]
OUTER_SENSORS = [(3.0, 2.5, 0.8), (4.5, 1.5, 0.8)]


def _tags(triangles: np.ndarray, tag: int) -> np.ndarray:
    return np.full(len(triangles), tag, dtype=np.int32)


def door_frame(gap: float = GAP) -> tuple[tuple, tuple]:
    """The interior door's reveal (jambs, head, threshold) without the faces that line the gap,
    and those faces: the slot under the leaf, welded into one connected group."""
    y0, z0, y1, z1 = DOOR
    wx0, wx1 = OUTER[2], INNER[0]
    lx0, lx1 = LEAF_X
    slot = (lx0 - wx0, 0.0, lx1 - wx0, gap)    # in each jamb's (x, z) from its corner
    frame = merge(
        rectangle((wx0, y0, z1), (wx1 - wx0, 0, 0), (0, y1 - y0, 0)),                    # head
        rectangle((wx0, y0, z0), (wx1 - wx0, 0, 0), (0, y1 - y0, 0),                     # threshold
                  holes=[(lx0 - wx0, 0.0, lx1 - wx0, y1 - y0)]),
        *[rectangle((wx0, y, z0), (wx1 - wx0, 0, 0), (0, 0, z1 - z0), holes=[slot])      # jambs
          for y in (y0, y1)])
    lining = weld(merge(
        rectangle((lx0, y0, z0), (lx1 - lx0, 0, 0), (0, y1 - y0, 0)),          # threshold strip
        rectangle((lx0, y0, z0 + gap), (lx1 - lx0, 0, 0), (0, y1 - y0, 0)),    # leaf's bottom
        *[rectangle((lx0, y, z0), (lx1 - lx0, 0, 0), (0, 0, gap)) for y in (y0, y1)]))
    return frame, lining


def leaf(gap: float = GAP) -> tuple:
    """The door leaf's box without its bottom face (that one lines the gap)."""
    y0, _, y1, z1 = DOOR
    lx0, lx1 = LEAF_X
    v, t = box((lx0, y0, gap), (lx1, y1, z1))
    return v, t[2:]  # box(): the first two triangles are the bottom face


def build(gap_tags: bool = False, exterior_reflectance: float | None = None, gap: float = GAP,
          ground: float = GROUND, tagged: bool = True) -> fx.Scene:
    """The scene; gap_tags=False tags the outer window and doorway, True only the door gap;
    tagged=False tags nothing (the window's glass then stands in for the portals).
    exterior_reflectance=None is the committed scene; a number rho gives the ground and the
    outer half of the window reveal (outside the pane) fx.Diffuse(rho): with rho = 0 no
    exterior surface that can see a portal reflects light (see the module docstring).
    gap and ground (the slot's height under the leaf, the ground square's side) make the
    test-only variant of the module docstring; the committed files use the defaults.
    ground=0 leaves the ground out, which only a black one (exterior_reflectance=0) allows."""
    scene = fx.Scene()
    zlo, zhi = Z_WALL

    def tags(triangles: np.ndarray, tag: int) -> np.ndarray:
        return _tags(triangles, tag if tagged else 0)

    ox0, oy0, ox1, oy1 = OUTER
    ix0, iy0, ix1, iy1 = INNER

    # Walls: solid slabs; those that end against another wall run 0.1 m into it.
    south, (window_reveal,) = slab((ox0 - T, oy0 - T, zlo), (ix1 + T, oy0, zhi), 1,
                                   holes=[WINDOW])
    north_outer, (doorway,) = slab((ox0 - T, oy1, zlo), (ox1 + T, oy1 + T, zhi), 1,
                                   holes=[DOORWAY])
    west, _ = slab((ox0 - T, oy0 - 0.1, zlo), (ox0, oy1 + 0.1, zhi), 0)
    shared, _ = slab((ox1, oy0 - 0.1, zlo), (ix0, oy1 + 0.1, zhi), 0, holes=[DOOR])
    north_inner, _ = slab((ix0 - 0.1, iy1, zlo), (ix1 + T, iy1 + T, zhi), 1)
    east_inner, _ = slab((ix1, iy0 - 0.1, zlo), (ix1 + T, iy1 + 0.1, zhi), 0)
    scene.add_mesh(*merge(south, north_outer, west, shared, north_inner, east_inner),
                   material=fx.Diffuse(WALL), name="walls")
    # The south window's reveal is plain wall; the north doorway's is the opening's frame.
    if exterior_reflectance is None:
        scene.add_mesh(*window_reveal, material=fx.Diffuse(WALL), name="window_reveal")
    else:
        # The same reveal cut at the pane: its outer half is exterior, its inner half is not.
        _, (outside,) = slab((ox0 - T, oy0 - T, zlo), (ix1 + T, WINDOW_PANE_Y, zhi), 1,
                             holes=[WINDOW])
        _, (inside,) = slab((ox0 - T, WINDOW_PANE_Y, zlo), (ix1 + T, oy0, zhi), 1,
                            holes=[WINDOW])
        scene.add_mesh(*outside, material=fx.Diffuse(exterior_reflectance),
                       name="window_reveal_outside")
        scene.add_mesh(*inside, material=fx.Diffuse(WALL), name="window_reveal")
    scene.add_mesh(*doorway, material=fx.Diffuse(WALL),
                   portal=tags(doorway[1], 0 if gap_tags else 3), name="doorway_reveal")
    frame, lining = door_frame(gap)
    scene.add_mesh(*frame, material=fx.Diffuse(WALL), name="door_frame")
    scene.add_mesh(*lining, material=fx.Diffuse(LINING),
                   portal=tags(lining[1], 3 if gap_tags else 0), name="door_gap_lining")
    scene.add_mesh(*leaf(gap), material=fx.Diffuse(LEAF), name="door_leaf")

    wx0, wz0, wx1, wz1 = WINDOW
    pane = rectangle((wx0, WINDOW_PANE_Y, wz0), (wx1 - wx0, 0, 0), (0, 0, wz1 - wz0))
    scene.add_mesh(*pane, material=fx.Glass(1.52, 0.96),
                   portal=tags(pane[1], 0 if gap_tags else 1), name="window")

    # Floor and ceiling slabs fill each room's footprint exactly; the walls run past them.
    for name, (x0, y0, x1, y1) in (("outer", OUTER), ("inner", INNER)):
        scene.add_mesh(*box((x0, y0, -0.3), (x1, y1, 0.0)), material=fx.Diffuse(FLOOR),
                       name=f"floor_{name}")
        scene.add_mesh(*box((x0, y0, H), (x1, y1, H + 0.2)), material=fx.Diffuse(CEILING),
                       name=f"ceiling_{name}")
    # The threshold of the shared wall's door is the wall's own slab below it (door_frame).

    # Ground at floor level, with a hole exactly under the walls' outer footprint. ground=0
    # leaves it out, which only a black ground allows: it would reflect nothing, and the lower
    # hemisphere is black.
    if ground > 0.0:
        gx0 = 0.5 * (ox0 - T + ix1 + T) - ground / 2
        gy0 = 0.5 * (oy0 - T + oy1 + T) - ground / 2
        footprint = [(ox0 - T - gx0, oy0 - T - gy0, ox1 + T - gx0, oy1 + T - gy0),
                     (ix0 - gx0, iy0 - T - gy0, ix1 + T - gx0, iy1 + T - gy0)]
        rho = GROUND_RHO if exterior_reflectance is None else exterior_reflectance
        scene.add_mesh(*rectangle((gx0, gy0, 0.0), (ground, 0, 0), (0, ground, 0),
                                  holes=footprint), material=fx.Diffuse(rho), name="ground")
    elif exterior_reflectance != 0.0:
        raise ValueError("ground=0 (no ground) needs exterior_reflectance=0 (a black ground)")

    clear_sky_and_sun(scene, SUN_ELEVATION, SUN_AZIMUTH, SKY_HORIZONTAL, SUN_NORMAL)
    receivers(scene, CAMERA, INNER_SENSORS + OUTER_SENSORS, REGION)
    return scene


def inner_sensor_indices() -> list[int]:
    return list(range(len(INNER_SENSORS)))


def sun_patch(scene: fx.Scene, n: int = 40) -> dict[str, np.ndarray]:
    """Where the sunbeam through the window lands: trace parallel rays aimed at a grid on the
    pane (glass ignored) and return the first-hit points per mesh name, and under
    "_blocked_fraction" the share of the pane its reveal shades."""
    wx0, wz0, wx1, wz1 = WINDOW
    targets = pane_grid((wx0, WINDOW_PANE_Y, wz0), (wx1 - wx0, 0, 0), (0, 0, wz1 - wz0), n)
    opaque = np.array([m.kind != "glass" for m in scene.materials])[scene.material_ids]
    patch, through = sunbeam(scene, targets, opaque)
    patch["_blocked_fraction"] = np.array([1.0 - through.mean()])
    return patch


def main(argv: list[str]) -> int:
    out_dir = pathlib.Path(argv[1]) if len(argv) > 1 else pathlib.Path(__file__).parent
    out_dir.mkdir(parents=True, exist_ok=True)
    for stem, gap in (("inner_room", False), ("inner_room_gap", True)):
        path = out_dir / f"{stem}.fenestra.json"
        scene = build(gap_tags=gap)
        scene.save(str(path))
        tags = np.bincount(scene.portal_tags, minlength=4)
        print(f"wrote {path}: {scene.triangle_count} triangles, tags 1/2/3 = {tags[1:].tolist()}")
    patch = sun_patch(build())
    print(f"sun patch (elevation {SUN_ELEVATION} deg, azimuth {SUN_AZIMUTH} deg) through the "
          f"window; {100 * patch.pop('_blocked_fraction')[0]:.0f}% of the pane is shaded by "
          "its reveal:")
    print_patch(patch)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
