#!/usr/bin/python3
"""Writes the phenomenon scenes of scenes/ (one per phenomenon of light
reflection, see scenes/README.md and docs/theory.md) and the procedural sky
scenes/sky.hdr they share.

Scenes written (glTF 2.0, embedded base64 buffers, +y up, metres):
  material-gallery.gltf       13 materials under the sky map
  material-gallery-area.gltf  the same spheres under one area light
  fresnel-water.gltf          water (eta 1.33): smooth and wavy, looking down and grazing
  refraction.gltf             glass block, glass sphere (1.5), diamond octahedron (2.42) on a checker floor
  anisotropy.gltf             brushed discs (anisotropic Ward, anisotropic GGX, isotropic Ward);
                              glTF scene 1: every disc turned 90 degrees about its normal
  full-moon.gltf              Lambert, Lafortune (1,1,1) and a moon-like Lafortune lobe, lit from the camera
  whiteout.gltf               snow terrain (fresh-snow, 0.80) under a uniform overcast sky
  whiteout-sun.gltf           the same terrain under a clear sky with a low sun
  albedo-table.gltf           the 14 measured albedo presets under a uniform sky of 1
  roughness-series.gltf       Torrance-Sparrow (Beckmann) alpha 0.01..1 and the matching modified Phong
  models-compared.gltf        Ward, Lafortune and Torrance-Sparrow fitted to one another;
                              glTF scenes 1-3: each alone, framed identically, for difference images

Materials use ODRAZ_materials_bsdf (docs/scene-format.md) with a core
pbrMetallicRoughness approximation for other viewers. Lights: emissive quads,
KHR_lights_punctual, ODRAZ_environment (uniform or the sky map).

Usage: /usr/bin/python3 scripts/make_scenes.py [OUTPUT_DIR]   (default: scenes/)
Standard library only; deterministic output.
"""

import json
import math
import os
import re
import struct
import sys

from gltf_util import Buffers, add, cross, dot, f32, normalize, scale, sub

# Blender's glTF add-on constant (io_scene_gltf2/blender/com/conversion.py):
# lumens per watt, the factor between the radiometric numbers the scenes are
# authored in and KHR_lights_punctual's photometric units.
PBR_WATTS_TO_LUMENS = 683

# -------------------------------------------------------------- rotations --


def quat_from_matrix(c0, c1, c2):
    """Unit quaternion (x, y, z, w) of the rotation with columns c0, c1, c2."""
    m00, m10, m20 = c0
    m01, m11, m21 = c1
    m02, m12, m22 = c2
    tr = m00 + m11 + m22
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        q = ((m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s, 0.25 * s)
    elif m00 > m11 and m00 > m22:
        s = math.sqrt(1.0 + m00 - m11 - m22) * 2
        q = (0.25 * s, (m01 + m10) / s, (m02 + m20) / s, (m21 - m12) / s)
    elif m11 > m22:
        s = math.sqrt(1.0 + m11 - m00 - m22) * 2
        q = ((m01 + m10) / s, 0.25 * s, (m12 + m21) / s, (m02 - m20) / s)
    else:
        s = math.sqrt(1.0 + m22 - m00 - m11) * 2
        q = ((m02 + m20) / s, (m12 + m21) / s, 0.25 * s, (m10 - m01) / s)
    n = math.sqrt(dot(q, q))
    return [round(x / n, 8) for x in q]


def look_rotation(eye, target, up=(0.0, 1.0, 0.0)):
    """Rotation of a node whose local -z points from eye to target, +y up."""
    f = normalize(sub(target, eye))
    r = normalize(cross(f, up))
    u = cross(r, f)
    return quat_from_matrix(r, u, scale(f, -1.0))


def quat_about_y(deg):
    h = math.radians(deg) / 2
    return [0.0, round(math.sin(h), 8), 0.0, round(math.cos(h), 8)]


# ------------------------------------------------------------- materials --


def bsdf(name, lobe, core, **params):
    """A material: the lobe (ODRAZ_materials_bsdf) and a core approximation
    core = (base colour rgb, metallic, roughness)."""
    ext = {"lobe": lobe}
    for k, v in params.items():
        ext[k] = list(v) if isinstance(v, tuple) else v
    rgb, metallic, roughness = core
    return {
        "name": name,
        "pbrMetallicRoughness": {"baseColorFactor": list(rgb) + [1.0], "metallicFactor": metallic,
                                 "roughnessFactor": roughness},
        "extensions": {"ODRAZ_materials_bsdf": ext},
    }


def albedo_presets():
    """name -> rgb of the measured albedo presets, read from
    include/odraz/presets/albedo.h (for the core-material approximation)."""
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, "..", "include", "odraz", "presets", "albedo.h"), encoding="utf-8") as f:
        text = f.read()
    found = re.findall(r'\{"([a-z-]+)", \{([0-9.]+)f, ([0-9.]+)f, ([0-9.]+)f\}\}', text)
    return {name: tuple(float(v) for v in rgb) for name, *rgb in found}


def lambert(name, rho):
    """Lambert: rho is a number, an RGB triple or an albedo preset name."""
    if isinstance(rho, str):
        grey = albedo_presets()[rho]
    else:
        grey = rho if isinstance(rho, (tuple, list)) else (rho, rho, rho)
    return bsdf(name, "lambert", (tuple(grey), 0.0, 1.0), rho=rho)


def emitter(name, radiance):
    strength = max(radiance)
    m = lambert(name, 0.0)
    m["emissiveFactor"] = [round(e / strength, 6) for e in radiance]
    m["extensions"]["KHR_materials_emissive_strength"] = {"emissiveStrength": strength}
    return m


# ------------------------------------------------------------------ meshes --


class Mesh:
    """Triangles with optional per-vertex normals, tangents and uvs."""

    def __init__(self):
        self.pos, self.nrm, self.tan, self.uv, self.idx = [], [], [], [], []

    def vertex(self, p, n=None, t=None, uv=None):
        self.pos.append(p)
        if n is not None:
            self.nrm.append(n)
        if t is not None:
            self.tan.append(t)
        if uv is not None:
            self.uv.append(uv)
        return len(self.pos) - 1

    def quad(self, o, a, b, flat=True):
        """Corners o, o+a, o+a+b, o+b; front face towards a x b."""
        n = normalize(cross(a, b))
        i = [self.vertex(p, n if flat else None, None, uv) for p, uv in
             ((o, (0, 0)), (add(o, a), (1, 0)), (add(add(o, a), b), (1, 1)), (add(o, b), (0, 1)))]
        self.idx += [i[0], i[1], i[2], i[0], i[2], i[3]]


def sphere(center, radius, slices=32, stacks=16):
    """Latitude-longitude sphere with smooth normals, outward faces."""
    m = Mesh()
    rows = []
    for i in range(stacks + 1):
        th = math.pi * i / stacks
        row = []
        for j in range(slices + 1):
            ph = 2 * math.pi * j / slices
            n = (math.sin(th) * math.sin(ph), math.cos(th), math.sin(th) * math.cos(ph))
            row.append(m.vertex(add(center, scale(n, radius)), n, None, (j / slices, i / stacks)))
        rows.append(row)
    for i in range(stacks):
        for j in range(slices):
            a, b, c, d = rows[i][j], rows[i][j + 1], rows[i + 1][j], rows[i + 1][j + 1]
            if i > 0:
                m.idx += [a, c, b]
            if i < stacks - 1:
                m.idx += [b, c, d]
    return m


def box(lo, hi):
    """Axis-aligned box, outward faces, flat normals (a quad per face)."""
    m = Mesh()
    dx, dy, dz = (hi[0] - lo[0], 0, 0), (0, hi[1] - lo[1], 0), (0, 0, hi[2] - lo[2])
    m.quad(lo, dz, dy)                  # -x
    m.quad((hi[0], lo[1], lo[2]), dy, dz)  # +x
    m.quad(lo, dx, dz)                  # -y
    m.quad((lo[0], hi[1], lo[2]), dz, dx)  # +y
    m.quad(lo, dy, dx)                  # -z
    m.quad((lo[0], lo[1], hi[2]), dx, dy)  # +z
    return m


def disc(radius, segments=64):
    """A disc in the xz plane facing +y, with TANGENT (1, 0, 0, 1): the
    brushing direction is the local +x axis."""
    m = Mesh()
    up, t = (0.0, 1.0, 0.0), (1.0, 0.0, 0.0, 1.0)
    c = m.vertex((0.0, 0.0, 0.0), up, t, (0.5, 0.5))
    ring = []
    for j in range(segments):
        ph = 2 * math.pi * j / segments
        x, z = radius * math.cos(ph), radius * math.sin(ph)
        ring.append(m.vertex((x, 0.0, z), up, t, (0.5 + 0.5 * x / radius, 0.5 + 0.5 * z / radius)))
    for j in range(segments):
        # Counter-clockwise seen from +y: centre, next, this.
        m.idx += [c, ring[(j + 1) % segments], ring[j]]
    return m


def octahedron(radius):
    """A regular octahedron (vertices at +-radius on each axis), flat
    normals, outward faces: diamond's natural crystal habit."""
    m = Mesh()
    for sx in (1, -1):
        for sy in (1, -1):
            for sz in (1, -1):
                a, b, c = (sx * radius, 0.0, 0.0), (0.0, sy * radius, 0.0), (0.0, 0.0, sz * radius)
                if sx * sy * sz < 0:
                    b, c = c, b
                n = normalize(cross(sub(b, a), sub(c, a)))
                m.idx += [m.vertex(a, n), m.vertex(b, n), m.vertex(c, n)]
    return m


def face_down_rotation():
    """Rotation taking the octahedron's face normal (1, 1, 1) / sqrt 3 to +y
    (so that the opposite face rests on the floor)."""
    a = normalize((1.0, 1.0, 1.0))
    b = normalize((1.0, -1.0, 0.0))
    c = cross(b, a)
    # Rows b, a, c: b -> x, a -> y, c -> z; columns for quat_from_matrix.
    return quat_from_matrix((b[0], a[0], c[0]), (b[1], a[1], c[1]), (b[2], a[2], c[2]))


def heightfield(size, n, height, center=(0.0, 0.0)):
    """A square grid of n x n cells over [-size/2, size/2]^2 (about centre)
    with y = height(x, z), smooth normals from central differences."""
    m = Mesh()
    h = size / n
    eps = 1e-3
    for i in range(n + 1):
        for j in range(n + 1):
            x, z = center[0] - size / 2 + j * h, center[1] - size / 2 + i * h
            y = height(x, z)
            gx = (height(x + eps, z) - height(x - eps, z)) / (2 * eps)
            gz = (height(x, z + eps) - height(x, z - eps)) / (2 * eps)
            m.vertex((x, y, z), normalize((-gx, 1.0, -gz)), None, (j / n, i / n))
    for i in range(n):
        for j in range(n):
            a, b = i * (n + 1) + j, i * (n + 1) + j + 1
            c, d = a + (n + 1), b + (n + 1)
            # +y facing: (a, c, b) is counter-clockwise seen from above (x right, z down the page).
            m.idx += [a, c, b, b, c, d]
    return m


def checker(size, tiles, y=0.0):
    """A checkerboard floor: two meshes (even and odd tiles), facing +y."""
    even, odd = Mesh(), Mesh()
    s = size / tiles
    for i in range(tiles):
        for j in range(tiles):
            o = (-size / 2 + j * s, y, -size / 2 + i * s)
            ((i + j) % 2 and odd or even).quad(o, (0, 0, s), (s, 0, 0))
    return even, odd


# ------------------------------------------------------------------ builder --


class Gltf(Buffers):
    def __init__(self, generator_note):
        super().__init__()
        self.meshes, self.nodes = [], []
        self.materials, self.cameras, self.lights, self.scenes = [], [], [], []
        self.used = {"ODRAZ_materials_bsdf"}
        self.note = generator_note
        self._mat_index = {}

    def material(self, m):
        key = json.dumps(m, sort_keys=True)
        if key not in self._mat_index:
            self.materials.append(m)
            self._mat_index[key] = len(self.materials) - 1
            if "KHR_materials_emissive_strength" in m.get("extensions", {}):
                self.used.add("KHR_materials_emissive_strength")
        return self._mat_index[key]

    def mesh(self, name, mesh, material):
        """Adds a glTF mesh (one primitive); returns its index."""
        pos = [tuple(f32(x) for x in p) for p in mesh.pos]
        attrs = {"POSITION": self._accessor(
            self._view(b"".join(struct.pack("<3f", *p) for p in pos), 34962), 5126, len(pos), "VEC3",
            [min(p[i] for p in pos) for i in range(3)], [max(p[i] for p in pos) for i in range(3)])}
        if mesh.nrm:
            attrs["NORMAL"] = self._accessor(self._view(b"".join(struct.pack("<3f", *n) for n in mesh.nrm), 34962),
                                             5126, len(mesh.nrm), "VEC3")
        if mesh.tan:
            attrs["TANGENT"] = self._accessor(self._view(b"".join(struct.pack("<4f", *t) for t in mesh.tan), 34962),
                                              5126, len(mesh.tan), "VEC4")
        if mesh.uv and len(mesh.uv) == len(mesh.pos):
            attrs["TEXCOORD_0"] = self._accessor(
                self._view(b"".join(struct.pack("<2f", *t) for t in mesh.uv), 34962), 5126, len(mesh.uv), "VEC2")
        big = len(pos) > 65535
        idx = b"".join(struct.pack("<I" if big else "<H", i) for i in mesh.idx)
        a_idx = self._accessor(self._view(idx, 34963), 5125 if big else 5123, len(mesh.idx), "SCALAR")
        self.meshes.append({"name": name, "primitives": [{"attributes": attrs, "indices": a_idx,
                                                          "material": material}]})
        return len(self.meshes) - 1

    def node(self, name, **fields):
        n = {"name": name}
        n.update(fields)
        self.nodes.append(n)
        return len(self.nodes) - 1

    def object(self, name, mesh, material, **fields):
        """A mesh and the node placing it; returns the node index."""
        return self.node(name, mesh=self.mesh(name, mesh, self.material(material)), **fields)

    def camera(self, name, eye, target, yfov, aspect, up=(0.0, 1.0, 0.0)):
        self.cameras.append({"name": name, "type": "perspective",
                             "perspective": {"yfov": round(yfov, 6), "aspectRatio": aspect, "znear": 0.01,
                                             "zfar": 1000.0}})
        return self.node(name, camera=len(self.cameras) - 1, translation=list(eye),
                         rotation=look_rotation(eye, target, up))

    def ortho_camera(self, name, eye, target, xmag, ymag, up):
        self.cameras.append({"name": name, "type": "orthographic",
                             "orthographic": {"xmag": xmag, "ymag": ymag, "znear": 0.01, "zfar": 100.0}})
        return self.node(name, camera=len(self.cameras) - 1, translation=list(eye),
                         rotation=look_rotation(eye, target, up))

    def light(self, name, kind, color, intensity, position=None, towards=None):
        """KHR_lights_punctual: 'point' at position, or 'directional' shining
        from `position` towards `towards` (the node's -z). `intensity` is
        radiometric (point: W/sr, directional: W/m^2); the file gets the
        spec's photometric units (candela, lux) at PBR_WATTS_TO_LUMENS lm/W,
        which odraz's loader divides out again (docs/scene-format.md, "Light
        units")."""
        self.used.add("KHR_lights_punctual")
        self.lights.append({"name": name, "type": kind, "color": list(color),
                            "intensity": intensity * PBR_WATTS_TO_LUMENS})
        fields = {"extensions": {"KHR_lights_punctual": {"light": len(self.lights) - 1}}}
        if position is not None:
            fields["translation"] = list(position)
        if towards is not None:
            fields["rotation"] = look_rotation(position, towards,
                                               (0.0, 0.0, -1.0) if abs(normalize(sub(towards, position))[1]) > 0.99
                                               else (0.0, 1.0, 0.0))
        return self.node(name, **fields)

    def scene(self, name, nodes, environment=None):
        s = {"name": name, "nodes": list(nodes)}
        if environment is not None:
            self.used.add("ODRAZ_environment")
            s["extensions"] = {"ODRAZ_environment": environment}
        self.scenes.append(s)

    def document(self):
        doc = {
            "asset": {"version": "2.0", "generator": "odraz scripts/make_scenes.py (%s)" % self.note},
            "extensionsUsed": sorted(self.used),
            "scene": 0,
            "scenes": self.scenes,
            "nodes": self.nodes,
            "meshes": self.meshes,
            "materials": self.materials,
            "accessors": self.accessors,
            "bufferViews": self.views,
            "buffers": [self.buffer()],
        }
        if self.cameras:
            doc["cameras"] = self.cameras
        if self.lights:
            doc["extensions"] = {"KHR_lights_punctual": {"lights": self.lights}}
        return doc


# -------------------------------------------------------------------- sky --

SKY_W, SKY_H = 512, 256
SUN_ELEVATION = 35.0   # degrees above the horizon, at map direction +z (u = 0.5)
SUN_RADIUS = 3.0       # angular radius, degrees
SUN_IRRADIANCE = 2.5   # W/m^2 on a surface facing the sun (per channel, before the tint)
SUN_TINT = (1.0, 0.93, 0.82)


def sky_radiance(d):
    """The procedural sky's radiance towards direction d (unit, +y up):
    a horizon-to-zenith gradient, a darker ground below the horizon, a sun
    disc of SUN_IRRADIANCE and a faint glow around it."""
    h = math.asin(max(-1.0, min(1.0, d[1])))
    zenith, horizon, ground = (0.16, 0.27, 0.55), (0.62, 0.65, 0.70), (0.12, 0.11, 0.10)
    if h >= 0:
        t = math.sin(h) ** 0.7
        c = tuple(hz * (1 - t) + z * t for hz, z in zip(horizon, zenith))
    else:
        t = min(1.0, -h / math.radians(6.0))
        c = tuple(hz * (1 - t) + g * t for hz, g in zip(horizon, ground))
    e = math.radians(SUN_ELEVATION)
    sun = (0.0, math.sin(e), math.cos(e))
    ang = math.degrees(math.acos(max(-1.0, min(1.0, dot(d, sun)))))
    r = math.radians(SUN_RADIUS)
    l_sun = SUN_IRRADIANCE / (math.pi * r * r)  # E = L x solid angle (pi r^2 for a small disc)
    if ang <= SUN_RADIUS:
        c = tuple(x + l_sun * s for x, s in zip(c, SUN_TINT))
    else:
        glow = 0.6 * math.exp(-(ang - SUN_RADIUS) / 6.0)
        c = tuple(x + glow * s for x, s in zip(c, SUN_TINT))
    return c


def texel_direction(i, j):
    """Direction of texel (column i, row j) of the latitude-longitude map
    (docs/scene-format.md: u = 0.5 - phi / 2 pi, v = theta / pi)."""
    u, v = (i + 0.5) / SKY_W, (j + 0.5) / SKY_H
    th, ph = v * math.pi, (0.5 - u) * 2 * math.pi
    return (math.sin(th) * math.sin(ph), math.cos(th), math.sin(th) * math.cos(ph))


def rgbe(c):
    v = max(c)
    if v < 1e-32:
        return bytes(4)
    m, e = math.frexp(v)
    s = m * 256.0 / v
    return bytes([min(255, int(c[0] * s)), min(255, int(c[1] * s)), min(255, int(c[2] * s)), e + 128])


def write_hdr(path):
    """Radiance RGBE, new-style run-length scanlines: per channel, runs of
    4 or more equal bytes as (128 + count, byte), the rest as literal
    chunks (count <= 128, bytes)."""
    out = bytearray(b"#?RADIANCE\n# odraz scripts/make_scenes.py: procedural sky with a sun\n"
                    b"FORMAT=32-bit_rle_rgbe\n\n")
    out += ("-Y %d +X %d\n" % (SKY_H, SKY_W)).encode()
    for j in range(SKY_H):
        row = [rgbe(sky_radiance(texel_direction(i, j))) for i in range(SKY_W)]
        out += bytes([2, 2, SKY_W >> 8, SKY_W & 255])
        for ch in range(4):
            data = bytes(p[ch] for p in row)
            k, literal = 0, bytearray()
            while k < SKY_W:
                run = 1
                while k + run < SKY_W and run < 127 and data[k + run] == data[k]:
                    run += 1
                if run >= 4:
                    if literal:
                        out += bytes([len(literal)]) + literal
                        literal = bytearray()
                    out += bytes([128 + run, data[k]])
                    k += run
                    continue
                literal.append(data[k])
                k += 1
                if len(literal) == 128:
                    out += bytes([128]) + literal
                    literal = bytearray()
            if literal:
                out += bytes([len(literal)]) + literal
    with open(path, "wb") as f:
        f.write(out)


def sky_env(rotation):
    """The sky map, turned about +y so that its sun (map direction +z) comes
    from azimuth `rotation` (degrees, +z towards +x)."""
    return {"map": "sky.hdr", "rotation": rotation}


# ----------------------------------------------------------------- scenes --


def gallery_materials():
    """The material gallery's 13 materials, in display order."""
    return [
        lambert("lambert", 0.7),
        bsdf("mirror", "mirror", ((0.95,) * 3, 1.0, 0.0)),
        bsdf("glass", "dielectric", ((1.0,) * 3, 0.0, 0.0), eta=1.5),
        bsdf("gold", "conductor", ((1.0, 0.78, 0.34), 1.0, 0.0), metal="gold"),
        bsdf("silver", "conductor", ((0.97, 0.96, 0.91), 1.0, 0.0), metal="silver"),
        bsdf("copper", "conductor", ((0.96, 0.64, 0.54), 1.0, 0.0), metal="copper"),
        bsdf("aluminium", "conductor", ((0.91, 0.92, 0.92), 1.0, 0.0), metal="aluminium"),
        bsdf("torrance-sparrow-0.05", "torrance-sparrow", ((0.91, 0.92, 0.92), 1.0, 0.22), alpha=0.05,
             fresnel="conductor", metal="aluminium"),
        bsdf("torrance-sparrow-0.3", "torrance-sparrow", ((0.91, 0.92, 0.92), 1.0, 0.55), alpha=0.3,
             fresnel="conductor", metal="aluminium"),
        bsdf("ward-isotropic", "ward", ((0.6, 0.15, 0.1), 0.0, 0.4), rho_d=(0.45, 0.08, 0.05),
             rho_s=(0.2, 0.2, 0.2), alpha=0.1),
        bsdf("modified-phong", "modified-phong", ((0.1, 0.3, 0.6), 0.0, 0.4), rho_d=(0.1, 0.25, 0.55),
             rho_s=(0.3, 0.3, 0.3), n=60),
        bsdf("lafortune", "lafortune", ((0.2, 0.5, 0.2), 0.0, 0.5), config="cosine", rho_d=(0.15, 0.4, 0.12),
             rho_s=(0.4, 0.4, 0.4), n=25),
        bsdf("phong", "phong", ((0.6, 0.5, 0.1), 0.0, 0.4), kd=(0.17, 0.14, 0.03), ks=(0.3, 0.3, 0.3), n=40),
    ]


def material_gallery(area):
    g = Gltf("material gallery" + (" under an area light" if area else ""))
    nodes = [g.object("floor", box((-40.0, -0.05, -40.0), (40.0, 0.0, 8.0)), lambert("floor-grey", 0.45))]
    mats = gallery_materials()
    r = 0.4
    for k, m in enumerate(mats):
        if k < 7:
            c = (-3.0 + k * 1.0, r, -0.55)
        else:
            c = (-2.5 + (k - 7) * 1.0, r, 0.55)
        nodes.append(g.object(m["name"], sphere(c, r), m))
    aspect = 2.0
    nodes.append(g.camera("gallery-camera", (0.0, 3.2, 6.4), (0.0, 0.35, -0.1), 0.5, aspect))
    if area:
        # A 3 m x 1.2 m panel 3.5 m up, in front of the spheres, tilted
        # towards them; radiance 8 gives about 2-3 W/m^2 on the floor.
        light = Mesh()
        o = (-1.5, 3.8, 1.2)
        a, b = (3.0, 0.0, 0.0), (0.0, -0.35, 1.15)  # faces a x b = (0, -3.45, -1.05): down and back, onto the spheres
        light.quad(o, a, b)
        nodes.append(g.object("area-light", light, emitter("panel", (8.0, 7.6, 7.0))))
        g.scene("material-gallery-area", nodes)
    else:
        g.scene("material-gallery", nodes, sky_env(-40.0))
    return g


WATER_ETA = 1.33


def fresnel_water():
    g = Gltf("Fresnel reflection of water")
    # The reflected part of water (eta 1.33): a mirror with the exact
    # dielectric Fresnel factor. Deep water absorbs what it transmits, so the
    # surface shows F(theta) L_sky only.
    water = bsdf("water", "mirror", ((0.02, 0.02, 0.02), 0.0, 0.0), fresnel="dielectric", eta=WATER_ETA)
    nodes = []
    # The wavy patch on the right, x0..x1 by z0..z1; the smooth water (y = -0.1)
    # is four quads around it, and the waves fade out at the patch's border so
    # that the two meet without a seam.
    size, cx, cz = 24.0, 12.0, -7.0
    x0, x1, z0, z1 = cx - size / 2, cx + size / 2, cz - size / 2, cz + size / 2
    far = 400.0
    smooth = Mesh()
    for (xa, xb, za, zb) in ((-far, x0, -far, far), (x1, far, -far, far), (x0, x1, z1, far), (x0, x1, -far, z0)):
        smooth.quad((xa, -0.1, zb), (xb - xa, 0.0, 0.0), (0.0, 0.0, za - zb))  # faces +y
    nodes.append(g.object("smooth-water", smooth, water))

    # A few crossing swell trains, amplitude ~4 cm, faded out by a window.
    def waves(x, z):
        u, v = (x - x0) / size, (z - z0) / size
        window = (math.sin(math.pi * u) * math.sin(math.pi * v)) ** 0.5 if 0 < u < 1 and 0 < v < 1 else 0.0
        return -0.1 + window * (0.035 * math.sin(1.9 * x + 0.7 * z) + 0.025 * math.sin(-0.8 * x + 2.6 * z + 1.3)
                                + 0.012 * math.sin(4.1 * x + 3.3 * z + 0.4))

    nodes.append(g.object("wavy-water", heightfield(size, 72, waves, center=(cx, cz)), water))
    aspect = 1.5
    # Looking 17 degrees down with a 45 degree field: from 5 degrees above the
    # horizon to 40 below, where the sun (35 degrees up, straight ahead) is mirrored.
    nodes.append(g.camera("grazing", (0.0, 1.2, 6.0), (0.0, 1.2 - 10.0 * math.tan(math.radians(17.0)), -4.0), 0.79,
                          aspect))
    nodes.append(g.camera("looking-down", (-3.0, 3.0, 2.0), (-3.0, -0.1, 2.0), 0.6, aspect, up=(0.0, 0.0, -1.0)))
    g.scene("fresnel-water", nodes, sky_env(180.0))
    return g


def refraction():
    g = Gltf("refraction and total internal reflection")
    even, odd = checker(8.0, 16)
    nodes = [g.object("checker-light", even, lambert("checker-light", 0.75)),
             g.object("checker-dark", odd, lambert("checker-dark", (0.08, 0.1, 0.25)))]
    glass = bsdf("glass", "dielectric", ((1.0,) * 3, 0.0, 0.0), eta=1.5)
    diamond = bsdf("diamond", "dielectric", ((1.0,) * 3, 0.0, 0.0), eta=2.42)
    nodes.append(g.object("glass-block", box((-2.1, 0.0, -0.4), (-0.9, 0.7, 0.4)), glass))
    nodes.append(g.object("glass-sphere", sphere((0.3, 0.5, 0.0), 0.5, 48, 24), glass))
    # The diamond: an octahedron resting on a face (centre r / sqrt 3 above the floor).
    r = 0.6
    nodes.append(g.object("diamond-octahedron", octahedron(r), diamond, translation=[1.65, r / math.sqrt(3.0) + 1e-4, 0.0],
                          rotation=face_down_rotation()))
    light = Mesh()
    light.quad((-1.5, 4.0, -1.5), (3.0, 0.0, 0.0), (0.0, 0.0, 3.0))  # a x b = -y: faces down
    nodes.append(g.object("area-light", light, emitter("panel", (2.0, 2.0, 2.0))))
    nodes.append(g.camera("refraction-camera", (0.0, 1.6, 5.0), (0.0, 0.35, 0.0), 0.6, 1.6))
    g.scene("refraction", nodes, {"radiance": [0.35, 0.38, 0.42]})
    return g


DISC_X = (-1.9, 0.0, 1.9)


def anisotropy():
    g = Gltf("anisotropic reflection")
    mats = [
        bsdf("ward-anisotropic", "ward", ((0.9, 0.9, 0.9), 1.0, 0.3), rho_d=0.03, rho_s=0.75, alpha_x=0.04,
             alpha_y=0.35),
        bsdf("ggx-anisotropic", "torrance-sparrow", ((0.91, 0.92, 0.92), 1.0, 0.3), distribution="ggx",
             alpha_x=0.04, alpha_y=0.35, fresnel="conductor", metal="aluminium"),
        bsdf("ward-isotropic", "ward", ((0.9, 0.9, 0.9), 1.0, 0.3), rho_d=0.03, rho_s=0.75, alpha=0.12),
    ]
    floor = g.object("floor", box((-4.0, -0.06, -3.0), (4.0, -0.01, 3.0)), lambert("floor-dark", 0.08))
    discs = [g.mesh(m["name"], disc(0.8), g.material(m)) for m in mats]
    lights = [g.light("light-%d" % k, "point", (1.0, 1.0, 1.0), 6.0, position=(x * 1.68, 1.5, -2.0))
              for k, x in enumerate(DISC_X)]
    cam = g.camera("anisotropy-camera", (0.0, 2.2, 3.2), (0.0, 0.0, 0.1), 0.66, 2.4)
    for turn in (0.0, 90.0):
        nodes = [floor, cam] + lights
        for k, (m, x) in enumerate(zip(mats, DISC_X)):
            nodes.append(g.node("%s-%d" % (m["name"], int(turn)), mesh=discs[k], translation=[x, 0.0, 0.0],
                                rotation=quat_about_y(turn)))
        g.scene("anisotropy" if turn == 0 else "anisotropy-turned-90", nodes, {"radiance": [0.02, 0.02, 0.02]})
    return g


MOON_N = 10.0


def moon_lobe_cz():
    """cz of the moon-like Lafortune lobe (1, 1, cz, n): lit and seen from
    one direction at angle theta from the normal, f = w (sin^2 + cz cos^2)^n
    = w cz^n (1 + d sin^2)^n with d = (1 - cz) / cz, and L = f E cos theta.
    d is chosen so that L at sin theta = 0.9 equals L at the centre:
    (1 + 0.81 d)^n sqrt(1 - 0.81) = 1."""
    d = ((1.0 / math.sqrt(0.19)) ** (1.0 / MOON_N) - 1.0) / 0.81
    return 1.0 / (1.0 + d)


MOON_X = (-2.4, 0.0, 2.4)
MOON_CAMERA_Z = 100.0


def full_moon():
    g = Gltf("retroreflection: the full moon")
    cz = moon_lobe_cz()
    w = 0.8 * (MOON_N + 2.0) / (2 * math.pi) / cz ** MOON_N  # f = 0.8 (n + 2) / (2 pi) at normal incidence
    mats = [
        lambert("lambert", 0.8),
        bsdf("lafortune-retroreflective", "lafortune", ((0.8,) * 3, 0.0, 1.0), config="retroreflective", rho_d=0.0,
             rho_s=0.8, n=MOON_N),
        bsdf("lafortune-moon", "lafortune", ((0.8,) * 3, 0.0, 1.0), rho_d=0.0,
             lobe_1=[1.0, 1.0, round(cz, 6), MOON_N, round(w, 6)]),
    ]
    nodes = [g.object(m["name"], sphere((x, 0.0, 0.0), 1.0, 64, 32), m) for m, x in zip(mats, MOON_X)]
    nodes.append(g.camera("moon-camera", (0.0, 0.0, MOON_CAMERA_Z), (0.0, 0.0, 0.0), 0.036, 2.6))
    # The light sits 5 cm behind the camera: light and view directions agree
    # to within 1e-3 rad. I = 3500 W/sr gives E = 3500 / 99^2 = 0.36 W/m^2.
    nodes.append(g.light("light-at-camera", "point", (1.0, 1.0, 1.0), 3500.0, position=(0.0, 0.0, MOON_CAMERA_Z + 0.05)))
    g.scene("full-moon", nodes)
    return g


SNOW_SIZE, SNOW_CELLS = 120.0, 60
MAX_SNOW_SLOPE = 11.0  # degrees; tests/render/test_scenes.cpp's whiteout tolerance assumes it


def snow_height(x, z):
    """Rolling snow hills (Gaussian bumps); maximum slope about 10 degrees (printed by main)."""
    bumps = [(-6.0, -10.0, 2.2, 7.0), (7.0, -18.0, 3.0, 9.0), (-14.0, -30.0, 4.0, 11.0), (3.0, -4.0, 0.9, 3.5),
             (16.0, -6.0, 1.8, 6.0), (-2.0, -42.0, 5.0, 14.0)]
    return sum(0.5 * a * math.exp(-((x - cx) ** 2 + (z - cz) ** 2) / (2 * s * s)) for cx, cz, a, s in bumps)


def max_snow_slope_deg():
    worst, h, step = 0.0, 1e-3, SNOW_SIZE / SNOW_CELLS / 2
    n = int(SNOW_SIZE / step)
    for i in range(n + 1):
        for j in range(n + 1):
            x, z = -SNOW_SIZE / 2 + j * step, -SNOW_SIZE / 2 - 15.0 + i * step
            gx = (snow_height(x + h, z) - snow_height(x - h, z)) / (2 * h)
            gz = (snow_height(x, z + h) - snow_height(x, z - h)) / (2 * h)
            worst = max(worst, math.degrees(math.atan(math.hypot(gx, gz))))
    return worst


def whiteout(sun):
    g = Gltf("whiteout" + (" with a low sun" if sun else ""))
    nodes = [g.object("snow", heightfield(SNOW_SIZE, SNOW_CELLS, snow_height, center=(0.0, -15.0)),
                      lambert("fresh-snow", "fresh-snow"))]
    nodes.append(g.camera("snow-camera", (0.0, 2.0, 14.0), (0.0, 0.6, -10.0), 0.7, 1.6))
    if sun:
        # Sun 8 degrees above the horizon, from the left.
        e, az = math.radians(8.0), math.radians(-70.0)
        d = (math.cos(e) * math.sin(az), math.sin(e), math.cos(e) * math.cos(az))
        nodes.append(g.light("low-sun", "directional", (1.0, 0.85, 0.7), 8.0, position=scale(d, 50.0),
                             towards=(0.0, 0.0, 0.0)))
        g.scene("whiteout-sun", nodes, {"radiance": [0.12, 0.18, 0.30]})
    else:
        g.scene("whiteout", nodes, {"radiance": [1.0, 1.0, 1.0]})
    return g


ALBEDO_PRESETS = ["fresh-snow", "old-snow", "grass", "soil", "river", "ocean", "office-wall-paint", "paper-plate",
                  "plate", "notebook-paper", "wood-dark", "wood-light", "carpet", "blue-plastic-bin"]


def albedo_table():
    g = Gltf("measured diffuse albedos")
    nodes = [g.object("backing", box((-4.0, -0.1, -1.6), (4.0, -0.02, 1.6)), lambert("black", 0.0))]
    for k, name in enumerate(ALBEDO_PRESETS):
        row, col = divmod(k, 7)
        p = Mesh()
        o = (-3.45 + col * 1.0, 0.0, -1.05 + row * 1.1)
        p.quad(o, (0.0, 0.0, 0.9), (0.9, 0.0, 0.0))  # faces +y
        nodes.append(g.object("patch-" + name, p, lambert(name, name)))
    nodes.append(g.ortho_camera("albedo-camera", (0.0, 5.0, 0.0), (0.0, 0.0, 0.0), 3.75, 1.35, (0.0, 0.0, -1.0)))
    g.scene("albedo-table", nodes, {"radiance": [1.0, 1.0, 1.0]})
    return g


ROUGHNESS = [0.01, 0.03, 0.1, 0.2, 0.4, 0.7, 1.0]


def phong_exponent(alpha):
    """The exponent of a cos^n lobe about the mirror direction (modified
    Phong, Lafortune's cosine lobe) matching a Beckmann alpha near the peak.
    Beckmann D ~ exp(-theta_h^2 / alpha^2) matches cos^n' theta_h for the
    half-vector exponent n' = 2 / alpha^2 - 2 (Blinn-Phong); the angle to the
    mirror direction is about twice theta_h, so the mirror-lobe exponent is
    n = n' / 4 = 1 / (2 alpha^2) - 1 / 2."""
    return max(0.0, 0.5 / (alpha * alpha) - 0.5)


def roughness_series():
    g = Gltf("glossy roughness series")
    even, odd = checker(12.0, 24)
    nodes = [g.object("checker-light", even, lambert("checker-light", 0.7)),
             g.object("checker-dark", odd, lambert("checker-dark", 0.1))]
    r = 0.4
    for k, a in enumerate(ROUGHNESS):
        x = -3.3 + k * 1.1
        ts = bsdf("torrance-sparrow-%g" % a, "torrance-sparrow", ((0.97, 0.96, 0.91), 1.0, math.sqrt(a)), alpha=a,
                  distribution="beckmann", fresnel="conductor", metal="silver")
        mp = bsdf("modified-phong-%g" % round(phong_exponent(a), 1), "modified-phong", ((0.9,) * 3, 1.0, math.sqrt(a)),
                  rho_d=0.0, rho_s=0.9, n=round(phong_exponent(a), 2))
        nodes.append(g.object(ts["name"], sphere((x, r, 0.6), r), ts))
        nodes.append(g.object(mp["name"], sphere((x, r, -0.6), r), mp))
    nodes.append(g.camera("series-camera", (0.0, 2.8, 7.2), (0.0, 0.25, -0.1), 0.48, 2.4))
    g.scene("roughness-series", nodes, sky_env(-30.0))
    return g


MODEL_ALPHA = 0.25
MODEL_RHO = 0.8


def models_compared():
    g = Gltf("reflection models compared")
    n = round(phong_exponent(MODEL_ALPHA), 3)
    mats = [
        bsdf("ward", "ward", ((0.8,) * 3, 1.0, 0.5), rho_d=0.0, rho_s=MODEL_RHO, alpha=MODEL_ALPHA),
        bsdf("lafortune", "lafortune", ((0.8,) * 3, 1.0, 0.5), config="cosine", rho_d=0.0, rho_s=MODEL_RHO, n=n),
        bsdf("torrance-sparrow", "torrance-sparrow", ((0.8,) * 3, 1.0, 0.5), alpha=MODEL_ALPHA,
             distribution="beckmann", masking="v-cavity", fresnel="none", tint=MODEL_RHO),
    ]
    floor = g.object("floor", box((-6.0, -0.05, -4.0), (6.0, 0.0, 3.0)), lambert("floor-grey", 0.3))
    xs = (-1.5, 0.0, 1.5)
    trio = [g.object(m["name"], sphere((x, 0.6, 0.0), 0.6, 48, 24), m) for m, x in zip(mats, xs)]
    cam_trio = g.camera("trio-camera", (0.0, 1.6, 5.0), (0.0, 0.5, 0.0), 0.48, 2.0)
    g.scene("models-compared", [floor, cam_trio] + trio, sky_env(-40.0))
    # Each model alone at the centre, framed identically, for the difference images.
    cam_one = g.camera("single-camera", (0.0, 1.2, 3.0), (0.0, 0.6, 0.0), 0.5, 1.0)
    for m in mats:
        node = g.object(m["name"] + "-alone", sphere((0.0, 0.6, 0.0), 0.6, 48, 24), m)
        g.scene(m["name"] + "-alone", [floor, cam_one, node], sky_env(-40.0))
    return g


SCENES = {
    "material-gallery.gltf": lambda: material_gallery(False),
    "material-gallery-area.gltf": lambda: material_gallery(True),
    "fresnel-water.gltf": fresnel_water,
    "refraction.gltf": refraction,
    "anisotropy.gltf": anisotropy,
    "full-moon.gltf": full_moon,
    "whiteout.gltf": lambda: whiteout(False),
    "whiteout-sun.gltf": lambda: whiteout(True),
    "albedo-table.gltf": albedo_table,
    "roughness-series.gltf": roughness_series,
    "models-compared.gltf": models_compared,
}


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    out_dir = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "scenes")
    os.makedirs(out_dir, exist_ok=True)
    slope = max_snow_slope_deg()
    if slope > MAX_SNOW_SLOPE:
        sys.exit("make_scenes: the snow terrain is too steep (%.1f deg > %g deg): the whiteout test's bias bound "
                 "assumes gentle slopes" % (slope, MAX_SNOW_SLOPE))
    write_hdr(os.path.join(out_dir, "sky.hdr"))
    print("wrote %s" % os.path.normpath(os.path.join(out_dir, "sky.hdr")))
    for name, make in SCENES.items():
        path = os.path.join(out_dir, name)
        with open(path, "w", encoding="utf-8") as f:
            json.dump(make().document(), f, indent=1)
            f.write("\n")
        print("wrote %s (%d kB)" % (os.path.normpath(path), os.path.getsize(path) // 1024))
    print("snow terrain: steepest slope %.1f degrees" % slope)


if __name__ == "__main__":
    main()
