"""What the scene generators (make_cornell_box.py, make_scenes.py,
make_prism_scene.py) share: 3-vector helpers on tuples, float32 rounding, and
the binary buffer of a glTF file with its bufferViews and accessors.

Standard library only; the generators import it from their own folder."""

import base64
import math
import struct


def add(a, b):
    return tuple(x + y for x, y in zip(a, b))


def sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def scale(a, s):
    return tuple(x * s for x in a)


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def normalize(a):
    n = math.sqrt(dot(a, a))
    return tuple(x / n for x in a)


def f32(x):
    """x rounded to the nearest float32 (what the file stores)."""
    return struct.unpack("<f", struct.pack("<f", x))[0]


class Buffers:
    """One glTF buffer (embedded as a data URI) and the bufferViews and
    accessors into it, each 4-byte aligned."""

    def __init__(self):
        self.bin = bytearray()
        self.views, self.accessors = [], []

    def _view(self, data, target):
        self._pad()
        self.views.append({"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data), "target": target})
        self.bin += data
        return len(self.views) - 1

    def _accessor(self, view, ctype, count, typ, lo=None, hi=None):
        a = {"bufferView": view, "componentType": ctype, "count": count, "type": typ}
        if lo is not None:
            a["min"], a["max"] = lo, hi
        self.accessors.append(a)
        return len(self.accessors) - 1

    def _pad(self):
        while len(self.bin) % 4:
            self.bin.append(0)

    def buffer(self):
        """The glTF `buffers` entry (after padding the data to 4 bytes)."""
        self._pad()
        return {"byteLength": len(self.bin),
                "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(self.bin)).decode("ascii")}
