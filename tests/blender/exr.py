"""A minimal reader for uncompressed scanline OpenEXR files (what Blender writes with the
codec set to None), so the tests need no imaging library: {channel name: (H, W) array}."""
from __future__ import annotations

import struct

import numpy as np

_TYPES = {0: np.uint32, 1: np.float16, 2: np.float32}


def read_exr(path) -> dict[str, np.ndarray]:
    data = open(path, "rb").read()
    if data[:4] != b"\x76\x2f\x31\x01":
        raise ValueError(f"{path}: not an OpenEXR file")
    version = struct.unpack_from("<I", data, 4)[0]
    if version & 0x1E00:  # tiled, long names, deep or multi-part
        raise ValueError(f"{path}: only single-part scanline EXR is supported")
    at = 8
    header = {}
    while data[at] != 0:
        end = data.index(b"\0", at)
        name = data[at:end].decode()
        at = end + 1
        end = data.index(b"\0", at)
        kind = data[at:end].decode()
        at = end + 1
        size = struct.unpack_from("<i", data, at)[0]
        at += 4
        header[name] = (kind, data[at:at + size])
        at += size
    at += 1
    channels, raw = [], header["channels"][1]
    i = 0
    while raw[i] != 0:
        end = raw.index(b"\0", i)
        name = raw[i:end].decode()
        pixel_type, = struct.unpack_from("<i", raw, end + 1)
        channels.append((name, _TYPES[pixel_type]))
        i = end + 1 + 16
    if header["compression"][1][0] != 0:
        raise ValueError(f"{path}: compressed EXR (set the codec to None)")
    x0, y0, x1, y1 = struct.unpack("<4i", header["dataWindow"][1])
    width, height = x1 - x0 + 1, y1 - y0 + 1
    out = {name: np.empty((height, width), dtype=t) for name, t in channels}
    offsets = struct.unpack_from(f"<{height}Q", data, at)
    for offset in offsets:
        y, _size = struct.unpack_from("<ii", data, offset)
        p = offset + 8
        for name, t in channels:
            n = width * np.dtype(t).itemsize
            out[name][y - y0] = np.frombuffer(data, dtype=t, count=width, offset=p)
            p += n
    return out
