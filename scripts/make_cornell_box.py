#!/usr/bin/python3
"""Writes scenes/cornell-box.gltf, odraz's default scene: the Cornell box.

Geometry and camera are the published measurements of the Cornell Program of
Computer Graphics ("Cornell Box Data", www.graphics.cornell.edu/online/box/
data.html), in millimetres, converted to metres (x 0.001).

Coordinates. The data's camera sits at (278, 273, -800) looking along +z with
+y up. Read in a right-handed frame (glTF's), that camera's right-hand
direction is forward x up = (0,0,1) x (0,1,0) = -x, so the wall at x = 556
(red in the data) appears on the LEFT of the image, as in the photographs,
and the data's polygons, counter-clockwise seen from inside, already face into
the box. So the coordinates are used unchanged (only scaled); the glTF camera
node is turned 180 degrees about +y, because a glTF camera looks down its
local -z. The script checks both facts (red left, faces inward / blocks
outward) and stops if either fails.

Camera: focal length 35 mm, film 25 mm x 25 mm, so yfov = 2 atan(12.5 / 35)
= 0.6860 rad, aspect 1.

Reflectances (Lambertian, linear Rec.709 RGB). The data gives spectral
reflectances (400-700 nm); the RGB triples used here are the reductions of
those spectra that most physically based renderers' Cornell box scenes use
(e.g. the "cornell-box" of Benedikt Bitterli's Rendering Resources and the
Mitsuba/Tungsten/PBRT ports derived from it): white (0.725, 0.71, 0.68), red
(0.63, 0.065, 0.05), green (0.14, 0.45, 0.091). They were not re-derived here;
they agree with the measured spectra's overall levels (white ~0.75 over most
of the visible range, red ~0.05 below 560 nm rising to ~0.6 above 620 nm,
green peaking at ~0.45 near 540 nm). The light's own reflectance is 0.78.

Light: the published quad 343-213 (x) by 332-227 (z) at y = 548.8 mm, lowered
by 0.3 mm (to y = 548.5) so it is not coplanar with the ceiling, facing down.
Emitted radiance (17, 12, 4) W/(m^2 sr) per channel (the warm value of the
same scenes): glTF's emissiveFactor must lie in [0, 1], so it is
(1, 12/17, 4/17) with KHR_materials_emissive_strength 17. With a 0.01365 m^2
light 0.55 m above the floor this gives a direct irradiance of about
L A / d^2 ~ 0.8 W/m^2 under the light and a floor radiance of a few tenths
once interreflections are added: a sane exposure at 0 EV without tone
mapping tricks.

Materials: core glTF pbrMetallicRoughness (baseColorFactor = the reflectance,
metallic 0, roughness 1), so other viewers show a matte box, plus the
optional project extension ODRAZ_materials_bsdf {"lobe": "lambert", "rho":
[r, g, b]}, so odraz renders exactly a Lambertian BRDF rho / pi.

Usage: /usr/bin/python3 scripts/make_cornell_box.py [output.gltf]
Standard library only. The output is deterministic (same bytes every run).
"""

import json
import math
import os
import struct
import sys

from gltf_util import Buffers, cross, dot, f32, normalize, sub

MM = 0.001  # millimetres to metres

# ---- the published geometry (mm), each a quad v0 v1 v2 v3 -------------------
LIGHT_Y = 548.8 - 0.3
LIGHT = [(343.0, LIGHT_Y, 227.0), (343.0, LIGHT_Y, 332.0), (213.0, LIGHT_Y, 332.0), (213.0, LIGHT_Y, 227.0)]
FLOOR = [(552.8, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 559.2), (549.6, 0.0, 559.2)]
CEILING = [(556.0, 548.8, 0.0), (556.0, 548.8, 559.2), (0.0, 548.8, 559.2), (0.0, 548.8, 0.0)]
BACK_WALL = [(549.6, 0.0, 559.2), (0.0, 0.0, 559.2), (0.0, 548.8, 559.2), (556.0, 548.8, 559.2)]
GREEN_WALL = [(0.0, 0.0, 559.2), (0.0, 0.0, 0.0), (0.0, 548.8, 0.0), (0.0, 548.8, 559.2)]  # data: "right wall"
RED_WALL = [(552.8, 0.0, 0.0), (549.6, 0.0, 559.2), (556.0, 548.8, 559.2), (556.0, 548.8, 0.0)]  # data: "left wall"
SHORT_BLOCK = [
    [(130.0, 165.0, 65.0), (82.0, 165.0, 225.0), (240.0, 165.0, 272.0), (290.0, 165.0, 114.0)],
    [(290.0, 0.0, 114.0), (290.0, 165.0, 114.0), (240.0, 165.0, 272.0), (240.0, 0.0, 272.0)],
    [(130.0, 0.0, 65.0), (130.0, 165.0, 65.0), (290.0, 165.0, 114.0), (290.0, 0.0, 114.0)],
    [(82.0, 0.0, 225.0), (82.0, 165.0, 225.0), (130.0, 165.0, 65.0), (130.0, 0.0, 65.0)],
    [(240.0, 0.0, 272.0), (240.0, 165.0, 272.0), (82.0, 165.0, 225.0), (82.0, 0.0, 225.0)],
]
TALL_BLOCK = [
    [(423.0, 330.0, 247.0), (265.0, 330.0, 296.0), (314.0, 330.0, 456.0), (472.0, 330.0, 406.0)],
    [(423.0, 0.0, 247.0), (423.0, 330.0, 247.0), (472.0, 330.0, 406.0), (472.0, 0.0, 406.0)],
    [(472.0, 0.0, 406.0), (472.0, 330.0, 406.0), (314.0, 330.0, 456.0), (314.0, 0.0, 456.0)],
    [(314.0, 0.0, 456.0), (314.0, 330.0, 456.0), (265.0, 330.0, 296.0), (265.0, 0.0, 296.0)],
    [(265.0, 0.0, 296.0), (265.0, 330.0, 296.0), (423.0, 330.0, 247.0), (423.0, 0.0, 247.0)],
]
CAMERA_POS = (278.0, 273.0, -800.0)
FOCAL_MM, FILM_MM = 35.0, 25.0

WHITE = (0.725, 0.71, 0.68)
RED = (0.63, 0.065, 0.05)
GREEN = (0.14, 0.45, 0.091)
LIGHT_RHO = (0.78, 0.78, 0.78)
RADIANCE = (17.0, 12.0, 4.0)


def centroid(points):
    return tuple(sum(p[i] for p in points) / len(points) for i in range(3))


def quad_normal(q):
    # Front face = counter-clockwise (glTF): n = (v1 - v0) x (v2 - v0).
    return normalize(cross(sub(q[1], q[0]), sub(q[2], q[0])))


BOX_CENTRE = (278.0, 274.4, 279.6)


def check_facing(quads, towards=None, away_from=None, what=""):
    for q in quads:
        n, c = quad_normal(q), centroid(q)
        if towards is not None and dot(n, sub(towards, c)) <= 0:
            sys.exit("make_cornell_box: %s: a face does not point into the box" % what)
        if away_from is not None and dot(n, sub(c, away_from)) <= 0:
            sys.exit("make_cornell_box: %s: a block face does not point outwards" % what)


def check_red_on_the_left():
    # Camera frame: forward +z, up +y; right-handed right = forward x up.
    right = cross((0.0, 0.0, 1.0), (0.0, 1.0, 0.0))
    red_x = dot(sub(centroid(RED_WALL), CAMERA_POS), right)
    green_x = dot(sub(centroid(GREEN_WALL), CAMERA_POS), right)
    if not (red_x < 0 < green_x):
        sys.exit("make_cornell_box: the red wall is not on the left of the image")


class Builder(Buffers):
    def __init__(self):
        super().__init__()
        self.meshes, self.nodes = [], []

    def mesh(self, name, quads, material):
        """One primitive: each quad as two triangles (v0 v1 v2, v0 v2 v3)
        with its own four vertices and flat normals."""
        pos, nrm, idx = [], [], []
        for q in quads:
            n = quad_normal(q)
            base = len(pos)
            for v in q:
                pos.append(tuple(round(x * MM, 7) for x in v))
                nrm.append(n)
            idx += [base, base + 1, base + 2, base, base + 2, base + 3]
        pos_bytes = b"".join(struct.pack("<3f", *p) for p in pos)
        nrm_bytes = b"".join(struct.pack("<3f", *n) for n in nrm)
        idx_bytes = b"".join(struct.pack("<H", i) for i in idx)
        lo = [min(p[i] for p in pos) for i in range(3)]
        hi = [max(p[i] for p in pos) for i in range(3)]
        # min/max as the float32 values actually stored.
        lo = [f32(x) for x in lo]
        hi = [f32(x) for x in hi]
        a_pos = self._accessor(self._view(pos_bytes, 34962), 5126, len(pos), "VEC3", lo, hi)
        a_nrm = self._accessor(self._view(nrm_bytes, 34962), 5126, len(nrm), "VEC3")
        a_idx = self._accessor(self._view(idx_bytes, 34963), 5123, len(idx), "SCALAR")
        self.meshes.append({
            "name": name,
            "primitives": [{"attributes": {"POSITION": a_pos, "NORMAL": a_nrm}, "indices": a_idx,
                            "material": material}],
        })
        self.nodes.append({"name": name, "mesh": len(self.meshes) - 1})


def lambert(name, rho, emissive=None):
    m = {
        "name": name,
        "pbrMetallicRoughness": {"baseColorFactor": list(rho) + [1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0},
        "extensions": {"ODRAZ_materials_bsdf": {"lobe": "lambert", "rho": list(rho)}},
    }
    if emissive is not None:
        strength = max(emissive)
        m["emissiveFactor"] = [round(e / strength, 6) for e in emissive]
        m["extensions"]["KHR_materials_emissive_strength"] = {"emissiveStrength": strength}
    return m


def build():
    check_red_on_the_left()
    check_facing([FLOOR, CEILING, BACK_WALL, RED_WALL, GREEN_WALL, LIGHT], towards=BOX_CENTRE, what="walls")
    check_facing(SHORT_BLOCK, away_from=centroid([v for q in SHORT_BLOCK for v in q]), what="short block")
    check_facing(TALL_BLOCK, away_from=centroid([v for q in TALL_BLOCK for v in q]), what="tall block")

    materials = [
        lambert("cornell-white", WHITE),
        lambert("cornell-red", RED),
        lambert("cornell-green", GREEN),
        lambert("cornell-light", LIGHT_RHO, RADIANCE),
    ]
    b = Builder()
    b.mesh("floor", [FLOOR], 0)
    b.mesh("ceiling", [CEILING], 0)
    b.mesh("back-wall", [BACK_WALL], 0)
    b.mesh("left-wall-red", [RED_WALL], 1)
    b.mesh("right-wall-green", [GREEN_WALL], 2)
    b.mesh("short-block", SHORT_BLOCK, 0)
    b.mesh("tall-block", TALL_BLOCK, 0)
    b.mesh("light", [LIGHT], 3)

    yfov = 2.0 * math.atan(0.5 * FILM_MM / FOCAL_MM)
    cameras = [{"name": "cornell-camera", "type": "perspective",
                "perspective": {"yfov": yfov, "aspectRatio": 1.0, "znear": 0.01, "zfar": 100.0}}]
    # 180 degrees about +y: the glTF camera's -z (its view direction) becomes +z.
    b.nodes.append({"name": "cornell-camera", "camera": 0, "rotation": [0.0, 1.0, 0.0, 0.0],
                    "translation": [round(x * MM, 7) for x in CAMERA_POS]})

    return {
        "asset": {"version": "2.0", "generator": "odraz scripts/make_cornell_box.py",
                  "copyright": "Geometry and camera: Cornell Program of Computer Graphics, Cornell Box Data"},
        "extensionsUsed": ["KHR_materials_emissive_strength", "ODRAZ_materials_bsdf"],
        "scene": 0,
        "scenes": [{"name": "cornell-box", "nodes": list(range(len(b.nodes)))}],
        "nodes": b.nodes,
        "cameras": cameras,
        "meshes": b.meshes,
        "materials": materials,
        "accessors": b.accessors,
        "bufferViews": b.views,
        "buffers": [b.buffer()],
    }


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "scenes", "cornell-box.gltf")
    doc = build()
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    with open(out, "w", encoding="utf-8") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    print("wrote %s" % os.path.normpath(out))


if __name__ == "__main__":
    main()
