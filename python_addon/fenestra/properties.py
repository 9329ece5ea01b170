"""Fenestra's settings on Blender datablocks: `scene.fenestra` (render), `world.fenestra` (sky
and sun), `material.fenestra`, `light.fenestra`, `object.fenestra`."""

import bpy
from bpy.props import (BoolProperty, EnumProperty, FloatProperty, FloatVectorProperty,
                       IntProperty, PointerProperty, StringProperty)

# Face tags, as in DESIGN.md. (identifier, label, description, value)
PORTAL_KINDS = [
    ("NONE", "None", "Not part of an opening", 0),
    ("WINDOW", "Window", "Fills an aperture: a glass pane or an invisible aperture face", 1),
    ("DOOR", "Door", "Fills an aperture: a door leaf", 2),
    ("OPENING", "Opening", "Surrounds an aperture (frame, reveal): replaced by its convex hull", 3),
]
PORTAL_ATTRIBUTE = "fenestra_portal"
LUX_ATTRIBUTE = "fenestra_lux"

EMISSION_ITEMS = [
    ("uniform", "Uniform", "Rays from a disk covering the scene, no optimization"),
    ("portal", "Portal", "Rays aimed through the tagged windows, doors and openings "
                         "(with none tagged, through the window glass)"),
    ("adaptive", "Adaptive", "A density learned from where rays turn out useful"),
    ("portal+adaptive", "Portal + Adaptive", "Portal emission refined by the adaptive density"),
]


class FenestraRenderSettings(bpy.types.PropertyGroup):
    # Portal + Adaptive: the least noisy at equal time on every scene benchmarked, tagged or
    # not (docs/PERFORMANCE.md); where nothing can stand in for portals it is Adaptive.
    emission: EnumProperty(name="Emission", items=EMISSION_ITEMS, default="portal+adaptive",
                           description="How forward rays are emitted from the sky, sun and emitters")
    use_defensive: BoolProperty(
        name="Defensive Fraction", default=False,
        description="Set the fraction of rays from the fallback strategy (otherwise the "
                    "strategy's default: portal 0.1, adaptive 0.2, portal+adaptive 0.2)")
    defensive: FloatProperty(name="Fraction", min=0.0, max=1.0, default=0.1, subtype="FACTOR",
                             description="Fraction of rays from the fallback strategy: uniform "
                                         "for portal, unguided (uniform's directions over the "
                                         "scene's bounding box) for adaptive, portal for "
                                         "portal+adaptive's rays through the portals")
    guiding: BoolProperty(
        name="Guide Bounces", default=False,
        description="Learn where diffuse bounces should go, so light that reaches the view "
                    "only through a narrow opening after a bounce (a gap under a door) "
                    "converges sooner. Unbiased; each ray costs a little more")
    learned_roulette: BoolProperty(
        name="Learned Roulette", default=True,
        description="Learn which light paths to end early (those that reach nothing the "
                    "camera or the sensors see) and which to split into several (those "
                    "that do). Unbiased; converges faster on most interiors")
    aim_at_glass: BoolProperty(
        name="Aim at Glass", default=True,
        description="Let the window glass stand in for portals: under Uniform and Adaptive "
                    "half of the first bounces outside (off the ground, the facades) aim at "
                    "it, and where no faces are marked as portals Portal emission sends its "
                    "rays through it. Unbiased")
    seed: IntProperty(name="Seed", min=0, default=0,
                      description="Random seed; same seed and threads give the same image")
    threads: IntProperty(name="Threads", min=0, default=0, description="0: all cores")
    time_limit: FloatProperty(name="Time Limit", min=0.0, default=30.0, unit="TIME_ABSOLUTE",
                              description="Stop after this many seconds (0: no time limit)")
    pass_limit: IntProperty(name="Pass Limit", min=0, default=0,
                            description="Stop after this many passes (0: no pass limit; with "
                                        "no time limit either, 16 passes)")
    rays_per_pass: IntProperty(name="Rays per Pass", min=1, default=1 << 16,
                               description="Forward rays emitted in one pass")
    sky_samples: IntProperty(name="Sky Samples", min=1, default=1024,
                             description="Direct sky directions per sensor per direct pass")
    direct_passes: IntProperty(name="Direct Passes", min=1, default=64,
                               description="Passes that gather direct light at the receivers")
    use_auto_exposure: BoolProperty(
        name="Auto Exposure", default=True,
        description="Scale the Combined pass so the log-average luminance is middle grey (0.18)")
    exposure: FloatProperty(
        name="Exposure", min=0.0, default=0.01, precision=5, soft_max=1.0,
        description="Combined pass = RGB in cd/m² times this (0.01: 18 cd/m² is middle grey). "
                    "The Luminance pass is always absolute")
    viewport_pixel_size: EnumProperty(
        name="Pixel Size", default="4",
        items=[("1", "1x", "One film pixel per screen pixel"),
               ("2", "2x", "A film pixel covers 2 x 2 screen pixels (4 times fewer pixels: each "
                           "converges faster)"),
               ("4", "4x", "4 x 4 screen pixels per film pixel"),
               ("8", "8x", "8 x 8 screen pixels per film pixel")],
        description="Resolution of the viewport render (Rendered shading): light tracing "
                    "converges per pixel, so coarser pixels show the light sooner")
    viewport_display: EnumProperty(
        name="Display", default="IMAGE",
        items=[("IMAGE", "Image", "The rendered image"),
               ("RAY_ENTRIES", "Ray Entries",
                "Where emitted rays first land in view, in false colour (dark: none, yellow: "
                "the most): what the emission strategy aims at or has learned")],
        description="What the viewport render (Rendered shading) shows; switching does not "
                    "restart it")
    viewport_pass_limit: IntProperty(
        name="Viewport Pass Limit", min=0, default=1000,
        description="The viewport render stops after this many passes per view (0: never)")
    viewport_time_limit: FloatProperty(
        name="Viewport Time Limit", min=0.0, default=0.0, unit="TIME_ABSOLUTE",
        description="The viewport render stops after this many seconds per view (0: never)")


def _poll_sun_lamp(_self, obj) -> bool:
    return obj.type == "LIGHT" and obj.data.type == "SUN"


class FenestraWorldSettings(bpy.types.PropertyGroup):
    sky_model: EnumProperty(
        name="Sky", default="CIE",
        items=[("CIE", "CIE Standard Sky", "CIE standard general sky (ISO 15469) types 1-15, "
                                           "or 16: traditional CIE overcast"),
               ("UNIFORM", "Uniform", "The same luminance in every direction above the horizon"),
               ("TABLE", "Table File", "Luminance from a CSV file of theta, phi, luminance"),
               ("NONE", "None", "A black sky (light from the sun and emitters only)")])
    cie_type: IntProperty(name="CIE Type", min=1, max=16, default=12,
                          description="1-15: ISO 15469 general skies (1 overcast ... 12 clear ... "
                                      "15 turbid); 16: traditional CIE overcast")
    horizontal_illuminance: FloatProperty(
        name="Horizontal Illuminance", min=0.0, default=15000.0, unit="NONE",
        description="Illuminance from the sky on an unobstructed horizontal plane, lux (sun "
                    "excluded). For a table file: 0 keeps the file's own values")
    table_path: StringProperty(name="Table File", subtype="FILE_PATH",
                               description="CSV of theta_deg, phi_deg, luminance_cdm2 (see docs)")

    use_sun: BoolProperty(name="Sun", default=True, description="Add direct sunlight")
    sun_position: EnumProperty(
        name="Sun Position", default="LAMP",
        items=[("LAMP", "Sun Lamp", "Direction from a Sun lamp's orientation (it shines along "
                                    "its local -Z)"),
               ("LOCATION", "Place and Time", "NOAA solar position from latitude, longitude, "
                                              "date and time"),
               ("MANUAL", "Elevation and Azimuth", "Given angles")])
    sun_object: PointerProperty(name="Sun Lamp", type=bpy.types.Object, poll=_poll_sun_lamp,
                                description="Empty: the first Sun lamp in the scene")
    sun_normal_illuminance: FloatProperty(
        name="Normal Illuminance", min=0.0, default=80000.0,
        description="Direct sun illuminance on a plane facing the sun, lux (place/time and "
                    "manual modes; a Sun lamp carries its own)")
    sun_elevation: FloatProperty(name="Elevation", min=-90.0, max=90.0, default=45.0,
                                 description="Degrees above the horizon")
    sun_azimuth: FloatProperty(name="Azimuth", min=0.0, max=360.0, default=180.0,
                               description="Degrees clockwise from north (+Y)")
    latitude: FloatProperty(name="Latitude", min=-90.0, max=90.0, default=51.4769, precision=4,
                            description="Degrees, north positive")
    longitude: FloatProperty(name="Longitude", min=-180.0, max=180.0, default=0.0, precision=4,
                             description="Degrees, east positive")
    year: IntProperty(name="Year", min=1800, max=2200, default=2024)
    month: IntProperty(name="Month", min=1, max=12, default=6)
    day: IntProperty(name="Day", min=1, max=31, default=21)
    time: FloatProperty(name="Time", min=0.0, max=24.0, default=12.0, precision=3,
                        description="Local clock time in decimal hours")
    utc_offset: FloatProperty(name="UTC Offset", min=-14.0, max=14.0, default=0.0,
                              description="Hours: local time = UTC + offset (include daylight "
                                          "saving time)")
    use_refraction: BoolProperty(name="Refraction", default=True,
                                 description="Apparent elevation, with atmospheric refraction")


class FenestraMaterialSettings(bpy.types.PropertyGroup):
    type: EnumProperty(
        name="Type", default="AUTO",
        items=[("AUTO", "From Nodes", "Map the Principled BSDF (or a Diffuse, Glass or "
                                      "Emission shader)"),
               ("DIFFUSE", "Diffuse", "Lambertian reflector"),
               ("BLACK", "Black", "Absorbs everything"),
               ("GLASS", "Glass", "Thin clear glass"),
               ("EMITTER", "Emitter", "Lambertian emitting surface")])
    use_reflectance: BoolProperty(name="Override Reflectance", default=False,
                                  description="Use this reflectance instead of the base colour")
    reflectance: FloatVectorProperty(name="Reflectance", subtype="COLOR", size=3, min=0.0,
                                     max=1.0, default=(0.5, 0.5, 0.5),
                                     description="Diffuse reflectance, linear RGB")
    ior: FloatProperty(name="IOR", min=1.0, max=3.0, default=1.52,
                       description="Index of refraction of the glass (Glass type)")
    transmissivity: FloatProperty(
        name="Transmissivity", min=0.0, max=1.0, default=1.0, subtype="FACTOR",
        description="Internal transmissivity at normal incidence (0.96 for 6 mm clear float)")
    emission_luminance: FloatProperty(
        name="Luminance", min=0.0, default=1000.0,
        description="Luminance in cd/m² of the emission at strength 1 and white colour: the "
                    "emitter's RGB luminance is colour x strength x this")


class FenestraLightSettings(bpy.types.PropertyGroup):
    normal_illuminance: FloatProperty(
        name="Normal Illuminance", min=0.0, default=80000.0,
        description="Direct sun illuminance on a plane facing the sun, lux")


class FenestraObjectSettings(bpy.types.PropertyGroup):
    is_sensor_grid: BoolProperty(
        name="Sensor Grid", default=False,
        description="One illuminance sensor per face (centre, normal); not rendered as geometry. "
                    "Results go to the face attribute fenestra_lux")


classes = (FenestraRenderSettings, FenestraWorldSettings, FenestraMaterialSettings,
           FenestraLightSettings, FenestraObjectSettings)

_pointers = (
    (bpy.types.Scene, FenestraRenderSettings),
    (bpy.types.World, FenestraWorldSettings),
    (bpy.types.Material, FenestraMaterialSettings),
    (bpy.types.Light, FenestraLightSettings),
    (bpy.types.Object, FenestraObjectSettings),
)


def _tag_owner(self, _context) -> None:
    """Every Fenestra setting tags its datablock for the depsgraph when it changes, so a
    Rendered viewport (engine_viewport.view_update) sees the change: Blender does not do this
    for add-on properties by itself."""
    owner = self.id_data
    if owner is not None:
        owner.update_tag()


def _add_update_callbacks(cls) -> None:
    for value in getattr(cls, "__annotations__", {}).values():
        keywords = getattr(value, "keywords", None)
        if isinstance(keywords, dict) and "update" not in keywords:
            keywords["update"] = _tag_owner


def register() -> None:
    for cls in classes:
        _add_update_callbacks(cls)
        bpy.utils.register_class(cls)
    for owner, cls in _pointers:
        owner.fenestra = PointerProperty(type=cls, name="Fenestra")


def unregister() -> None:
    for owner, _cls in reversed(_pointers):
        del owner.fenestra
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
