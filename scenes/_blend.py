"""Shared body of the scripts that turn a scene file into a .blend (run inside Blender)."""
import pathlib
import sys

import _paths  # noqa: F401  (python_addon on sys.path)


def write_scene_blend(scene_file: pathlib.Path, default_out: pathlib.Path, **render) -> None:
    """Writes the .blend for `scene_file` to the path after `--` on Blender's command line, or
    `default_out`, with the given render settings."""
    import addon_utils

    script = pathlib.Path(sys.argv[0]).name if sys.argv else "make_blend"
    args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    out = pathlib.Path(args[0]) if args else default_out
    if addon_utils.enable("fenestra", default_set=False) is None:
        sys.exit(f"{script}: the fenestra add-on did not enable (is the core built?)")
    from fenestra.importer import write_blend

    imported = write_blend(scene_file, out, render=render)
    for message in imported.warnings:
        print(f"{script}: {message}")
    print(f"wrote {out} ({len(imported.objects)} objects, {len(imported.materials)} materials)")
