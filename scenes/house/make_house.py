"""The article's "house" (METHOD.md): a two-storey house with many windows, seen from a room on
its second floor. Marking every window is impractical, which is the case for adaptive emission.

Geometry (metres; +x east, +y north, +z up; ground and ground-floor level z = 0; every wall,
floor and roof is a solid box, and boxes overlap wherever they meet, so no seam is open):

- Footprint x 0..10, y 0..8. Exterior walls 0.25 m thick, z -0.3..5.95; the south and north
  walls run the full length, the west and east walls (y 0.1..7.9) end inside them. Their
  outer faces are the facade (0.5), their inner faces plaster (0.65); window reveals 0.65.
- Ground floor: floor top z = 0 (slab -0.25..0), ceiling z = 2.7. Between the storeys a
  ceiling slab 2.7..2.9 and a floor slab 2.8..3.0 (they overlap). Upper floor: floor top
  z = 3.0, ceiling z = 5.7 (slab 5.7..5.9). Flat roof 5.8..6.1, 0.3 m eaves on every side.
  The slabs reach 0.15 m into the exterior walls; the walls end inside the roof.
- Interior walls 0.12 m thick, ending inside the walls they meet and inside the floor and
  ceiling slabs, with open doorways (0.9 m wide, 2.1 m high, no leaves; their sills lie
  inside the floor slab, so the floor runs through). No stair opening: the storeys are
  connected only through the outside.
    - Ground floor: living SW (x 0.25..5.44, y 0.25..3.94), kitchen SE (5.56..9.75,
      0.25..3.94), dining NW (0.25..3.94, 4.06..7.75), hall NE (4.06..9.75, 4.06..7.75).
    - Upper floor: bedroom SW (0.25..4.94, 0.25..4.44) with the camera, bedroom SE
      (5.06..9.75, 0.25..4.44), study NW (0.25..3.44, 4.56..7.75), bedroom NE (3.56..9.75,
      4.56..7.75).
- 20 windows, 10 per storey: south 3 + 3, north 3 + 3, west 2 + 2, east 2 + 2; 1.0 to 1.6 m
  wide, 1.4 m high, sills 0.9 m above each floor. Each is one pane of fx.Glass(1.52, 0.96) in
  the middle of the wall's thickness, filling the hole exactly, as its own mesh
  (`window_<facade>_<storey>_<i>`).
- Front door in the north wall of the hall (x 4.6..5.6, z 0.02..2.1), closed by an opaque leaf
  (0.5) 5 cm thick that reaches 2 cm into the jambs, head and sill.
- Ground: a 300 x 300 m square at z = 0 around the house, ρ 0.2 (0.85 in the snow variant),
  reaching to within ~2° below the horizon of every window (as the README asks of a model), with
  a hole x 0.1..9.9, y 0.1..7.9: its edge lies inside the exterior walls, so it never meets a
  floor face in the same plane.
- Materials (Diffuse): interior walls 0.65, ceilings 0.8, floors 0.35, facade 0.5, roof 0.3.
  1492 triangles in all.
- Sky: CIE type 12 (clear), sun at 35 deg elevation, azimuth 235 deg (south-west, mid
  afternoon), E_hz(sky) = 15 klux, E_n(sun) = 70 klux.

Light paths. The sun shines on the south and west facades; its beam enters every south and
west window and lays a patch on the floor (and the foot of a wall) of the living room, the
kitchen, the dining room, and upstairs of both south bedrooms and the study. In the camera's
bedroom the beam through the south window lands on the floor at x 3.1..4.9, y 1.0..1.8 (behind
and below the camera), the one through the west window at x 1.3..2.7, y 2.6..4.4 and, through
the doorway, on the study's floor (`python3 make_house.py` prints where every beam lands). The
north and east rooms get skylight, ground light and light from the sunlit rooms through the
doorways. The snow variant sends more light in by reflection from the ground, through
every window.

Camera (160 x 120): in the upper SW bedroom at (4.6, 0.6, 4.7), 1.7 m above its floor, looking
north-west: the west wall with its window on the left (sky above the horizon, the ground below
it), the corner, the west window's sun patch on the floor, and the north wall on the right with
the open doorway into the study (its west wall, a sliver of its window and its sun patch).
`scene.region` = (128, 28, 152, 52) is the bedroom's north wall right of the doorway, x
3.0..3.8, z 4.4..5.2 (1.4..2.2 m above the floor): out of the sun (`region_surfaces` checks
both), lit by the sun patches, the skylight through the windows and the light reflected in the
room. Sensors (normal +z, 0.8 m above the floor): a 3 x 3 grid in the camera's bedroom
(`CAMERA_ROOM_SENSORS`; the one at (4.0, 1.0) is in the south window's beam), then one in the
middle of every other room of both storeys (`OTHER_SENSORS`), 16 in all (`SENSORS`).

Three files are written, the same geometry each time:

- `house.fenestra.json`: no portal tags (the article's point: marking them is impractical).
- `house_tagged.fenestra.json`: every window pane tagged 1 (window), nothing else.
- `house_snow.fenestra.json`: untagged, ground ρ 0.85.

`build(closed=True)` (not written) adds a black box 2 cm thick over every pane, reaching 1 cm
into its reveal: the house is then closed, and every sensor and every pixel must read exactly 0
with the sun and sky on (tests/python/test_house_scene.py; also checked with 10^8 uniform and
4 x 10^7 adaptive rays, ground 0.2 and 0.85, on the 36 m ground it had until session 32).

Usage: python3 make_house.py [OUTPUT_DIR]   (default: this script's directory)
"""
from __future__ import annotations

import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))
import _paths  # noqa: E402,F401

import numpy as np  # noqa: E402

import fenestra as fx  # noqa: E402
from fenestra.geometry import box, merge, raycast, rectangle, slab  # noqa: E402
from _daylight import (clear_sky_and_sun, mesh_names, pane_grid, print_patch,  # noqa: E402
                       receivers, sunbeam)

# --- dimensions -------------------------------------------------------------------------------
FOOT = (0.0, 0.0, 10.0, 8.0)          # outer footprint x0, y0, x1, y1
T_EXT, T_INT = 0.25, 0.12
INSET = 0.15                          # how far the floor, ceiling slabs reach into the walls
REACH = 0.1                           # how far interior walls reach into the walls they meet
Z_EXT = (-0.3, 5.95)                  # exterior walls, bottom and top
FLOORS = (0.0, 3.0)                   # floor top of each storey
CEILINGS = (2.7, 5.7)                 # ceiling of each storey
ROOF = (5.8, 6.1)                     # roof slab z range
EAVES = 0.3
SILL, WINDOW_H = 0.9, 1.4             # above each floor
DOOR_W, DOOR_H = 0.9, 2.1             # interior doorways
# The ground's side: out to within ~2° below the windows' horizon. A 36 m square (sessions
# 1-31) ended 13 m past the west facade: the upper windows got no ground light from the band
# between the horizon and 15-20° below it, and the region read 14% dark (snow: 33%).
GROUND = 300.0

# Interior walls, per storey: (axis, centre line, from, to, [doorway starts]) where axis 1 is a
# wall running along x at y = centre (thickness along y) and axis 0 one along y at x = centre.
# "from/to" are the faces of the walls it ends against; the wall reaches REACH into them.
INTERIOR = {
    0: [(1, 4.0, 0.25, 9.75, [1.5, 7.0]),          # E-W wall: living|dining, kitchen|hall
        (0, 5.5, 0.25, 3.94, [1.5]),                # living|kitchen
        (0, 4.0, 4.06, 7.75, [5.5])],               # dining|hall
    1: [(1, 4.5, 0.25, 9.75, [2.0, 7.5]),          # bedroom SW|study, bedroom SE|bedroom NE
        (0, 5.0, 0.25, 4.44, [3.0]),                # bedroom SW|bedroom SE
        (0, 3.5, 4.56, 7.75, [5.5])],               # study|bedroom NE
}

# Windows: facade -> storey -> list of (a0, a1) along the facade (x for S/N, y for W/E).
WINDOWS = {
    "south": {0: [(1.0, 2.6), (3.4, 4.6), (7.0, 8.4)], 1: [(1.6, 3.2), (6.0, 7.2), (8.0, 9.2)]},
    "north": {0: [(1.4, 2.6), (6.0, 7.4), (8.2, 9.2)], 1: [(1.2, 2.4), (5.2, 6.4), (7.8, 9.0)]},
    "west": {0: [(1.4, 2.8), (5.2, 6.4)], 1: [(1.6, 3.0), (5.6, 6.8)]},
    "east": {0: [(1.4, 2.6), (5.2, 6.6)], 1: [(1.6, 2.8), (5.4, 6.6)]},
}
FRONT_DOOR = (4.6, 0.02, 5.6, 2.1)    # north wall: x0, z0, x1, z1
LEAF_Y = (7.80, 7.85)                 # leaf thickness inside the north wall (7.75..8.0)

SUN_ELEVATION, SUN_AZIMUTH = 35.0, 235.0
SKY_HORIZONTAL, SUN_NORMAL = 15000.0, 70000.0

WALL, CEILING, FLOOR, FACADE, ROOF_RHO, LEAF, GROUND_RHO, SNOW_RHO = \
    0.65, 0.8, 0.35, 0.5, 0.3, 0.5, 0.2, 0.85
GLASS = dict(ior=1.52, transmissivity=0.96)

CAMERA = dict(position=(4.6, 0.6, 4.7), look_at=(0.8, 4.2, 3.9), fov=75.0, width=160,
              height=120)
REGION = (128, 28, 152, 52)

# Sensors, 0.8 m above the floor. The first nine are the camera's room (upper SW bedroom).
_Z1 = FLOORS[1] + 0.8
CAMERA_ROOM_SENSORS = [(x, y, _Z1) for y in (1.0, 2.35, 3.7) for x in (1.2, 2.6, 4.0)]
OTHER_SENSORS = {
    "living": (2.8, 2.1, 0.8), "kitchen": (7.6, 2.1, 0.8), "dining": (2.1, 5.9, 0.8),
    "hall": (6.9, 5.9, 0.8), "bedroom_se": (7.4, 2.35, _Z1), "study": (1.85, 6.15, _Z1),
    "bedroom_ne": (6.6, 6.15, _Z1),
}
SENSORS = CAMERA_ROOM_SENSORS + list(OTHER_SENSORS.values())


# --- mesh helpers -----------------------------------------------------------------------------
def _submesh(mesh, keep):
    """The triangles selected by the boolean mask `keep`, with only the vertices they use."""
    v, t = mesh
    t = t[keep]
    used, inverse = np.unique(t, return_inverse=True)
    return v[used], inverse.reshape(t.shape)


def _split_wall(shell, axis, t_out, t_in):
    """A slab's shell split into (outer face, inner face, edge faces) by where the triangles
    lie along the thickness axis."""
    v, t = shell
    coord = v[t][:, :, axis]
    outer = np.all(np.isclose(coord, t_out), axis=1)
    inner = np.all(np.isclose(coord, t_in), axis=1)
    return _submesh(shell, outer), _submesh(shell, inner), _submesh(shell, ~(outer | inner))


def _storey_z(storey):
    return FLOORS[storey] + SILL, FLOORS[storey] + SILL + WINDOW_H


def windows():
    """Every window as (name, facade, a0, z0, a1, z1)."""
    out = []
    for facade, storeys in WINDOWS.items():
        for storey, spans in storeys.items():
            z0, z1 = _storey_z(storey)
            for i, (a0, a1) in enumerate(spans):
                out.append((f"window_{facade}_{storey}_{i}", facade, a0, z0, a1, z1))
    return out


def _facade_geometry(facade):
    """(lo, hi, axis, outer coordinate, inner coordinate, pane coordinate) of a facade wall."""
    x0, y0, x1, y1 = FOOT
    zlo, zhi = Z_EXT
    return {
        "south": ((x0, y0, zlo), (x1, y0 + T_EXT, zhi), 1, y0, y0 + T_EXT),
        "north": ((x0, y1 - T_EXT, zlo), (x1, y1, zhi), 1, y1, y1 - T_EXT),
        "west": ((x0, y0 + 0.1, zlo), (x0 + T_EXT, y1 - 0.1, zhi), 0, x0, x0 + T_EXT),
        "east": ((x1 - T_EXT, y0 + 0.1, zlo), (x1, y1 - 0.1, zhi), 0, x1, x1 - T_EXT),
    }[facade]


def pane(facade, a0, z0, a1, z1):
    """A window's pane: a rectangle filling its hole, in the middle of the wall."""
    _, _, axis, t_out, t_in = _facade_geometry(facade)
    tm = 0.5 * (t_out + t_in)
    if axis == 1:
        return rectangle((a0, tm, z0), (a1 - a0, 0, 0), (0, 0, z1 - z0))
    return rectangle((tm, a0, z0), (0, a1 - a0, 0), (0, 0, z1 - z0))


def pane_cover(facade, a0, z0, a1, z1, half=0.01, reach=0.01):
    """A black box closing a window: 2 cm thick around the pane, 1 cm into the reveal."""
    _, _, axis, t_out, t_in = _facade_geometry(facade)
    tm = 0.5 * (t_out + t_in)
    if axis == 1:
        return box((a0 - reach, tm - half, z0 - reach), (a1 + reach, tm + half, z1 + reach))
    return box((tm - half, a0 - reach, z0 - reach), (tm + half, a1 + reach, z1 + reach))


def interior_walls(storey):
    zlo = FLOORS[storey] - 0.1
    zhi = CEILINGS[storey] + 0.1
    walls = []
    for axis, centre, a_from, a_to, doors in INTERIOR[storey]:
        t0, t1 = centre - T_INT / 2, centre + T_INT / 2
        a0, a1 = a_from - REACH, a_to + REACH
        holes = [(d, FLOORS[storey] - 0.05, d + DOOR_W, FLOORS[storey] + DOOR_H) for d in doors]
        if axis == 1:
            lo, hi = (a0, t0, zlo), (a1, t1, zhi)
        else:
            lo, hi = (t0, a0, zlo), (t1, a1, zhi)
        shell, reveals = slab(lo, hi, axis, holes=holes)
        walls += [shell, *reveals]
    return merge(*walls)


# --- the scene --------------------------------------------------------------------------------
def build(ground_reflectance=GROUND_RHO, tagged=False, closed=False,
          ground=GROUND) -> fx.Scene:
    """The house; `tagged` tags every pane 1 (window), `closed` covers every pane with black;
    `ground` is the side of the ground's square."""
    scene = fx.Scene()
    fx0, fy0, fx1, fy1 = FOOT
    all_windows = windows()

    outer_faces, inner_faces, edges, reveals = [], [], [], []
    for facade in WINDOWS:
        lo, hi, axis, t_out, t_in = _facade_geometry(facade)
        holes = [(a0, z0, a1, z1) for _, f, a0, z0, a1, z1 in all_windows if f == facade]
        if facade == "north":
            holes.append(FRONT_DOOR)
        shell, rev = slab(lo, hi, axis, holes=holes)
        o, i, e = _split_wall(shell, axis, t_out, t_in)
        outer_faces.append(o)
        inner_faces.append(i)
        edges.append(e)
        reveals += rev
    scene.add_mesh(*merge(*outer_faces, *edges), material=fx.Diffuse(FACADE), name="facade")
    scene.add_mesh(*merge(*inner_faces), material=fx.Diffuse(WALL), name="exterior_walls_inside")
    scene.add_mesh(*merge(*reveals), material=fx.Diffuse(WALL), name="reveals")
    scene.add_mesh(*merge(interior_walls(0), interior_walls(1)), material=fx.Diffuse(WALL),
                   name="interior_walls")

    # Slabs reach INSET into the exterior walls; ceiling and floor between storeys overlap.
    sx0, sy0 = fx0 + T_EXT - INSET, fy0 + T_EXT - INSET
    sx1, sy1 = fx1 - T_EXT + INSET, fy1 - T_EXT + INSET
    scene.add_mesh(*box((sx0, sy0, FLOORS[0] - 0.25), (sx1, sy1, FLOORS[0])),
                   material=fx.Diffuse(FLOOR), name="floor_ground")
    scene.add_mesh(*box((sx0, sy0, CEILINGS[0]), (sx1, sy1, CEILINGS[0] + 0.2)),
                   material=fx.Diffuse(CEILING), name="ceiling_ground")
    scene.add_mesh(*box((sx0, sy0, FLOORS[1] - 0.2), (sx1, sy1, FLOORS[1])),
                   material=fx.Diffuse(FLOOR), name="floor_upper")
    scene.add_mesh(*box((sx0, sy0, CEILINGS[1]), (sx1, sy1, CEILINGS[1] + 0.2)),
                   material=fx.Diffuse(CEILING), name="ceiling_upper")
    scene.add_mesh(*box((fx0 - EAVES, fy0 - EAVES, ROOF[0]), (fx1 + EAVES, fy1 + EAVES, ROOF[1])),
                   material=fx.Diffuse(ROOF_RHO), name="roof")

    dx0, dz0, dx1, dz1 = FRONT_DOOR
    scene.add_mesh(*box((dx0 - 0.02, LEAF_Y[0], dz0 - 0.02), (dx1 + 0.02, LEAF_Y[1], dz1 + 0.02)),
                   material=fx.Diffuse(LEAF), name="front_door")

    for name, facade, a0, z0, a1, z1 in all_windows:
        v, t = pane(facade, a0, z0, a1, z1)
        scene.add_mesh(v, t, material=fx.Glass(**GLASS),
                       portal=np.full(len(t), 1 if tagged else 0, dtype=np.int32), name=name)
        if closed:
            scene.add_mesh(*pane_cover(facade, a0, z0, a1, z1), material=fx.Black(),
                           name=f"cover_{name}")

    gx0 = 0.5 * (fx0 + fx1) - ground / 2
    gy0 = 0.5 * (fy0 + fy1) - ground / 2
    hole = (sx0 - gx0, sy0 - gy0, sx1 - gx0, sy1 - gy0)
    scene.add_mesh(*rectangle((gx0, gy0, 0.0), (ground, 0, 0), (0, ground, 0), holes=[hole]),
                   material=fx.Diffuse(ground_reflectance), name="ground")

    clear_sky_and_sun(scene, SUN_ELEVATION, SUN_AZIMUTH, SKY_HORIZONTAL, SUN_NORMAL)
    receivers(scene, CAMERA, SENSORS, REGION)
    return scene


VARIANTS = {
    "house": dict(),
    "house_tagged": dict(tagged=True),
    "house_snow": dict(ground_reflectance=SNOW_RHO),
}


def sun_patches(scene: fx.Scene, n: int = 16) -> dict[str, dict[str, np.ndarray]]:
    """Where the sunbeam through each window lands: parallel rays aimed at a grid on the pane
    (glass ignored); window name -> {mesh name -> first-hit points}, for the sunlit windows."""
    v = np.asarray(scene.sun.direction)
    opaque = np.array([not str(nm).startswith("window_") for nm in mesh_names(scene)])
    out = {}
    for name, facade, a0, z0, a1, z1 in windows():
        _, _, axis, t_out, t_in = _facade_geometry(facade)
        if np.sign(v[axis]) != np.sign(t_out - t_in):
            continue  # the sun is behind (or along) this facade
        tm = 0.5 * (t_out + t_in)
        corner, along = [a0, tm, z0], [a1 - a0, 0, 0]
        if axis == 0:
            corner, along = [tm, a0, z0], [0, a1 - a0, 0]
        patch, through = sunbeam(scene, pane_grid(corner, along, (0, 0, z1 - z0), n, 0.02),
                                 opaque)
        if through.any():
            out[name] = patch
    return out


def camera_rays(camera: fx.Camera, px: np.ndarray, py: np.ndarray) -> np.ndarray:
    """Unit directions through film positions (px, py) in pixels (core/film/camera.cpp)."""
    p = np.asarray(camera.position, dtype=np.float64)
    f = np.asarray(camera.look_at, dtype=np.float64) - p
    f /= np.linalg.norm(f)
    r = np.cross(f, camera.up)
    r /= np.linalg.norm(r)
    d = np.cross(f, r)
    tx = np.tan(np.radians(camera.fov) / 2)
    ty = tx * camera.height / camera.width
    sx = (2 * np.ravel(px) / camera.width - 1) * tx
    sy = (2 * np.ravel(py) / camera.height - 1) * ty
    dirs = f + sx[:, None] * r + sy[:, None] * d
    return dirs / np.linalg.norm(dirs, axis=1)[:, None]


def region_surfaces(scene: fx.Scene) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """What the pixel centres of `scene.region` see: (mesh names, hit points, sunlit), where
    sunlit means a ray from the point toward the sun escapes (glass counted as clear)."""
    x0, y0, x1, y1 = scene.region
    px, py = np.meshgrid(np.arange(x0, x1) + 0.5, np.arange(y0, y1) + 0.5)
    dirs = camera_rays(scene.camera, px, py)
    origin = np.asarray(scene.camera.position, dtype=np.float64)
    names = mesh_names(scene)
    t, hit = raycast(scene.vertices, scene.triangles, np.tile(origin, (len(dirs), 1)), dirs)
    points = origin + t[:, None] * dirs
    opaque = np.array([not str(n).startswith("window_") for n in names])
    v = np.asarray(scene.sun.direction)
    _, blocker = raycast(scene.vertices, scene.triangles[opaque], points + 1e-6 * v,
                         np.tile(v, (len(points), 1)))
    return np.where(hit >= 0, names[hit], None), points, blocker < 0


def main(argv: list[str]) -> int:
    out_dir = pathlib.Path(argv[1]) if len(argv) > 1 else pathlib.Path(__file__).parent
    out_dir.mkdir(parents=True, exist_ok=True)
    for stem, options in VARIANTS.items():
        path = out_dir / f"{stem}.fenestra.json"
        scene = build(**options)
        scene.save(str(path))
        tags = np.bincount(scene.portal_tags, minlength=4)
        print(f"wrote {path}: {scene.triangle_count} triangles, tags 1/2/3 = {tags[1:].tolist()}")
    print(f"sun (elevation {SUN_ELEVATION} deg, azimuth {SUN_AZIMUTH} deg): where the beam "
          "through each sunlit window lands")
    for window, hits in sun_patches(build()).items():
        print_patch(hits, prefix=f"{window:17s} ")
    seen, points, sunlit = region_surfaces(build())
    lo, hi = points.min(axis=0), points.max(axis=0)
    print(f"region {REGION}: sees {sorted(set(seen))}, x {lo[0]:.2f}..{hi[0]:.2f}  "
          f"y {lo[1]:.2f}..{hi[1]:.2f}  z {lo[2]:.2f}..{hi[2]:.2f}, "
          f"{int(sunlit.sum())} of {sunlit.size} pixels in the sun")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
