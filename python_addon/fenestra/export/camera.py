"""The camera: Blender's scene camera as a pinhole fx.Camera with a horizontal field of view."""
from __future__ import annotations

import math
from typing import Callable

import numpy as np

from .. import _core
from .mesh import matrix_array


def resolution(render) -> tuple[int, int]:
    scale = render.resolution_percentage / 100.0
    return max(1, int(render.resolution_x * scale)), max(1, int(render.resolution_y * scale))


def horizontal_fov(cam, width: int, height: int) -> float:
    """Degrees, from the lens and sensor with Blender's sensor fit."""
    if cam.sensor_fit == "VERTICAL":
        sensor_x = cam.sensor_height * width / height
    elif cam.sensor_fit == "HORIZONTAL" or width >= height:
        sensor_x = cam.sensor_width
    else:  # AUTO, portrait frame: the sensor width spans the height
        sensor_x = cam.sensor_width * width / height
    return math.degrees(2.0 * math.atan(sensor_x / (2.0 * cam.lens)))


def convert_camera(camera_object, matrix_world, render, warn: Callable[[str], None]):
    cam = camera_object.data
    if cam.type != "PERSP":
        raise ValueError(f"camera '{camera_object.name}': only perspective cameras are "
                         f"supported, not {cam.type.lower()}")
    if cam.shift_x != 0 or cam.shift_y != 0:
        warn(f"camera '{camera_object.name}': lens shift is ignored")
    if render.pixel_aspect_x != render.pixel_aspect_y:
        warn("non-square pixel aspect is ignored")
    width, height = resolution(render)
    m = matrix_array(matrix_world)
    axes = m[:3, :3] / np.linalg.norm(m[:3, :3], axis=0)
    position = m[:3, 3]
    forward, up = -axes[:, 2], axes[:, 1]
    return _core.Camera(tuple(position), tuple(position + forward), up=tuple(up),
                        fov=horizontal_fov(cam, width, height), width=width, height=height)
