#!/usr/bin/python3
"""Writes scenes/prism.gltf: Newton's experiment. A narrow beam of white light
through a dispersive glass prism fans out into a spectrum on a white screen.

Physics. Dense flint glass: n_d = 1.62, Abbe number V_d = 36, so
KHR_materials_dispersion "dispersion" = 20 / 36; the renderer's index is the
Cauchy law through n_d and V_d (include/odraz/dispersion.h):
n(400 nm) ~ 1.650, n(550 nm) ~ 1.624, n(700 nm) ~ 1.612. An equilateral prism
(apex angle A = 60 degrees) is set at minimum deviation for 550 nm: the ray
inside runs parallel to the base, the incidence angle is
theta_1 = asin(n sin(A / 2)) ~ 54.3 degrees and the deviation
delta = 2 theta_1 - A ~ 48.6 degrees; blue (larger n) is deviated more than
red, by about d delta / d n = 2 sin(A / 2) / cos(theta_1) ~ 1.7 rad per unit
of n, i.e. a fan of ~ 0.065 rad (3.7 degrees) from 400 to 700 nm.

Layout (metres; the prism's axis is +y, the beam travels in the x-z plane;
the constants below the imports):
  * prism: side 0.25, from y = -0.25 to 0.25, apex towards +z, centred on
    the origin;
  * light: a vertical emissive strip 4 mm wide and 0.7 m tall, 0.5 m before
    the middle of the entrance face, facing it, radiance 5000 (white);
  * aperture wall: black, across the beam 5 cm before the prism, with an
    opening 10 cm wide and 0.4 m tall, so that the screen does not see the
    strip (which emits in every direction) directly;
  * lens: a cylindrical plano-convex lens (axis +y) without dispersion,
    ior 1.5, convex face of radius 0.2 m (64 flat facets) towards the prism,
    aperture 10 cm, 14 mm thick at the centre, 12 cm after the exit face on
    the exit beam, in a black mount (a plate around it) so that light
    missing it does not reach the screen; it images the strip onto the
    screen, so that a screen point sees the light through the whole lens
    (far more caustic paths found than through a bare slit);
  * screen: white Lambert (0.8), 0.3 x 0.2 m, perpendicular to the exit
    beam at the best focus for 550 nm, found by tracing a fan of rays from
    the strip through prism and lens in 2D (printed when the script runs);
  * a dim uniform sky (0.02) so the rest of the scene is visible.
Cameras: "screen" (the first one, the default) looks at the screen from the
prism's apex side; "spectroscope" looks back through the exit face at the
slit, which appears as a spectrum (the same dispersion seen by the eye).

Usage: /usr/bin/python3 scripts/make_prism_scene.py [output.gltf]
Standard library only; the output is deterministic.
"""

import json
import math
import os
import struct
import sys

from gltf_util import Buffers, add, cross, dot, f32, normalize, scale, sub

N_D, ABBE = 1.62, 36.0
DISPERSION = 20.0 / ABBE
DESIGN_NM = 550.0

SIDE, HALF_HEIGHT = 0.25, 0.25
LIGHT_DISTANCE, LIGHT_WIDTH, LIGHT_HALF_HEIGHT, RADIANCE = 0.5, 0.004, 0.35, 5000.0
SLIT_DISTANCE, SLIT_WIDTH, SLIT_HALF_HEIGHT, WALL_HALF = 0.05, 0.1, 0.2, 1.2
LENS_DISTANCE, LENS_APERTURE, LENS_RADIUS, LENS_CENTRE, LENS_IOR, LENS_SEGMENTS = 0.12, 0.1, 0.2, 0.014, 1.5, 64
MOUNT_HALF = 0.4
SCREEN_HALF_WIDTH, SCREEN_HALF_HEIGHT, SCREEN_RHO = 0.15, 0.1, 0.8
SKY = 0.02


def cauchy(lam):
    """n(lambda) as include/odraz/dispersion.h computes it."""
    lf, lc, ld = 486.1, 656.3, 587.6
    b = (N_D - 1.0) / (ABBE * (1.0 / lf ** 2 - 1.0 / lc ** 2))
    return max(N_D - b / ld ** 2 + b / lam ** 2, 1.0)


def direction(phi):
    """Unit vector in the x-z plane at angle phi from +x towards +z."""
    return (math.cos(phi), 0.0, math.sin(phi))


UP = (0.0, 1.0, 0.0)


def quad(centre, a_half, b_half):
    """Corners of the quad centre +- a_half +- b_half, counter-clockwise seen
    from the side a x b points to (glTF front face)."""
    return [add(add(centre, scale(a_half, -1)), scale(b_half, -1)), add(add(centre, a_half), scale(b_half, -1)),
            add(add(centre, a_half), b_half), add(add(centre, scale(a_half, -1)), b_half)]


def layout():
    h = SIDE * math.sqrt(3.0) / 2.0
    apex, left, right = (0.0, 2.0 * h / 3.0), (-SIDE / 2.0, -h / 3.0), (SIDE / 2.0, -h / 3.0)
    n = cauchy(DESIGN_NM)
    theta1 = math.asin(n * math.sin(math.radians(30.0)))
    # Entrance face (apex-left) has outward normal at 150 degrees; the ray
    # inside runs along +x; outside it arrives at 150 - 180 + theta1 degrees.
    phi_in = math.radians(-30.0) + theta1
    phi_out = -phi_in
    d_in, d_out = direction(phi_in), direction(phi_out)
    m_in = ((apex[0] + left[0]) / 2.0, 0.0, (apex[1] + left[1]) / 2.0)
    m_out = ((apex[0] + right[0]) / 2.0, 0.0, (apex[1] + right[1]) / 2.0)
    return {
        "prism": [(apex[0], apex[1]), (left[0], left[1]), (right[0], right[1])],
        "n": n, "theta1": theta1, "deviation": 2.0 * theta1 - math.radians(60.0),
        "d_in": d_in, "d_out": d_out, "m_in": m_in, "m_out": m_out,
    }


def extrude(poly, half_height):
    """A convex polygon of the x-z plane ((x, z) points, either winding)
    extruded from y = -half_height to +half_height: side quads and two fan
    caps, every face pointing outwards."""
    lo, hi = -half_height, half_height
    c = (sum(p[0] for p in poly) / len(poly), sum(p[1] for p in poly) / len(poly))
    faces = []
    for i in range(len(poly)):
        a, b = poly[i], poly[(i + 1) % len(poly)]
        q = [(a[0], lo, a[1]), (b[0], lo, b[1]), (b[0], hi, b[1]), (a[0], hi, a[1])]
        nrm = cross(sub(q[1], q[0]), sub(q[2], q[0]))
        mid = ((a[0] + b[0]) / 2.0 - c[0], 0.0, (a[1] + b[1]) / 2.0 - c[1])
        if dot(nrm, mid) < 0:
            q = [q[1], q[0], q[3], q[2]]
        faces.append(q)
    top = [(p[0], hi, p[1]) for p in poly]
    if cross(sub(top[1], top[0]), sub(top[2], top[0]))[1] < 0:
        top = top[::-1]
    bottom = [(p[0], lo, p[1]) for p in poly]
    if cross(sub(bottom[1], bottom[0]), sub(bottom[2], bottom[0]))[1] > 0:
        bottom = bottom[::-1]
    return faces + [top, bottom]


# ---- a 2D ray tracer in the x-z plane (to place the screen at focus) --------
def refract2(d, n, eta):
    """Snell: unit direction d through a surface of unit normal n (either
    side), relative index eta = n_to / n_from. None under total internal
    reflection."""
    cos_i = -(d[0] * n[0] + d[1] * n[1])
    if cos_i < 0:
        n, cos_i = (-n[0], -n[1]), -cos_i
    k = 1.0 - (1.0 - cos_i * cos_i) / (eta * eta)
    if k < 0:
        return None
    t = cos_i / eta - math.sqrt(k)
    return (d[0] / eta + t * n[0], d[1] / eta + t * n[1])


def hit_segment(o, d, a, b):
    """Distance along the ray o + t d to segment ab, or None."""
    e = (b[0] - a[0], b[1] - a[1])
    den = d[0] * (-e[1]) + d[1] * e[0]
    if abs(den) < 1e-15:
        return None
    w = (a[0] - o[0], a[1] - o[1])
    t = (w[0] * (-e[1]) + w[1] * e[0]) / den
    u = (d[0] * w[1] - d[1] * w[0]) / den
    if t > 1e-9 and 0.0 <= u <= 1.0:
        return t
    return None


def trace2(o, d, solids, lam):
    """Follows a ray through convex solids [(polygon, n(lambda))] (refraction
    only); returns the last origin and direction and the number of interfaces
    crossed, or None (total internal reflection)."""
    inside = None
    crossed = 0
    for _ in range(16):
        best = None
        for k, (poly, n) in enumerate(solids):
            if inside is not None and k != inside:
                continue
            for i in range(len(poly)):
                a, b = poly[i], poly[(i + 1) % len(poly)]
                t = hit_segment(o, d, a, b)
                if t is not None and (best is None or t < best[0]):
                    best = (t, k, a, b)
        if best is None:
            return o, d, crossed
        crossed += 1
        t, k, a, b = best
        o = (o[0] + t * d[0], o[1] + t * d[1])
        e = (b[0] - a[0], b[1] - a[1])
        nrm = (-e[1], e[0])
        ln = math.hypot(*nrm)
        nrm = (nrm[0] / ln, nrm[1] / ln)
        n = solids[k][1](lam)
        d = refract2(d, nrm, 1.0 / n if inside is not None else n)
        if d is None:
            return None
        inside = None if inside is not None else k
    return None


class Builder(Buffers):
    def __init__(self):
        super().__init__()
        self.meshes, self.nodes = [], []

    def mesh(self, name, polygons, material):
        """One primitive, flat shaded (no normals): each polygon (3 or 4
        vertices, counter-clockwise = front) fanned into triangles."""
        pos, idx = [], []
        for poly in polygons:
            base = len(pos)
            pos += [tuple(f32(x) for x in p) for p in poly]
            for k in range(1, len(poly) - 1):
                idx += [base, base + k, base + k + 1]
        pos_bytes = b"".join(struct.pack("<3f", *p) for p in pos)
        idx_bytes = b"".join(struct.pack("<H", i) for i in idx)
        lo = [min(p[i] for p in pos) for i in range(3)]
        hi = [max(p[i] for p in pos) for i in range(3)]
        a_pos = self._accessor(self._view(pos_bytes, 34962), 5126, len(pos), "VEC3", lo, hi)
        a_idx = self._accessor(self._view(idx_bytes, 34963), 5123, len(idx), "SCALAR")
        self.meshes.append({"name": name, "primitives": [{"attributes": {"POSITION": a_pos}, "indices": a_idx,
                                                          "material": material}]})
        self.nodes.append({"name": name, "mesh": len(self.meshes) - 1})

    def camera(self, name, eye, target, yfov, aspect):
        """A glTF camera node at eye looking at target (+y up): the node's
        rotation turns local -z to the view direction."""
        f = normalize(sub(target, eye))
        r = normalize(cross(f, UP))
        u = cross(r, f)
        # Rotation matrix columns: r, u, -f (local x, y, z in world).
        m = [[r[0], u[0], -f[0]], [r[1], u[1], -f[1]], [r[2], u[2], -f[2]]]
        tr = m[0][0] + m[1][1] + m[2][2]
        if tr > 0:
            s = math.sqrt(tr + 1.0) * 2
            q = ((m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s, 0.25 * s)
        else:
            i = max(range(3), key=lambda k: m[k][k])
            j, k = (i + 1) % 3, (i + 2) % 3
            s = math.sqrt(1.0 + m[i][i] - m[j][j] - m[k][k]) * 2
            q = [0.0, 0.0, 0.0, (m[k][j] - m[j][k]) / s]
            q[i] = 0.25 * s
            q[j] = (m[j][i] + m[i][j]) / s
            q[k] = (m[k][i] + m[i][k]) / s
            q = tuple(q)
        self.cameras.append({"name": name, "type": "perspective",
                             "perspective": {"yfov": yfov, "aspectRatio": aspect, "znear": 0.01}})
        self.nodes.append({"name": name, "camera": len(self.cameras) - 1, "translation": [round(x, 7) for x in eye],
                           "rotation": [round(x, 9) for x in q]})


def lambert(name, rho):
    return {"name": name,
            "pbrMetallicRoughness": {"baseColorFactor": [rho, rho, rho, 1.0], "metallicFactor": 0.0,
                                     "roughnessFactor": 1.0},
            "extensions": {"KHR_materials_specular": {"specularFactor": 0.0}}}


def lens_polygon(centre, axis, across):
    """Plano-convex cylindrical lens: the convex face (radius LENS_RADIUS,
    LENS_SEGMENTS flat facets) towards -axis, the flat face towards +axis."""
    half = LENS_CENTRE / 2.0
    pts = []
    for k in range(LENS_SEGMENTS + 1):
        s = -LENS_APERTURE / 2.0 + LENS_APERTURE * k / LENS_SEGMENTS
        sag = LENS_RADIUS - math.sqrt(LENS_RADIUS ** 2 - s * s)
        e = -half + sag
        pts.append((centre[0] + e * axis[0] + s * across[0], centre[2] + e * axis[2] + s * across[2]))
    for s in (LENS_APERTURE / 2.0, -LENS_APERTURE / 2.0):
        pts.append((centre[0] + half * axis[0] + s * across[0], centre[2] + half * axis[2] + s * across[2]))
    return pts


def focus(light_c, d_in, t_in, solids, lam, lens_c, d_out):
    """Where the rays from the light's centre line meet after prism and lens:
    fans of rays across the beam, traced in 2D; returns the distance along
    d_out from the lens centre that minimises the spread (least squares) and
    that spread (m, RMS)."""
    rays = []
    for k in range(-40, 41):
        ang = 0.004 * k  # radians around the beam axis
        d = (math.cos(ang) * d_in[0] - math.sin(ang) * d_in[2], math.sin(ang) * d_in[0] + math.cos(ang) * d_in[2])
        r = trace2((light_c[0], light_c[2]), d, solids, lam)
        if r is None or r[2] != 4:  # through the prism and the lens
            continue
        rays.append((r[0], r[1]))
    best = None
    for step in range(0, 3000):
        dist = 0.2 + step * 0.001
        plane_p = (lens_c[0] + dist * d_out[0], lens_c[2] + dist * d_out[2])
        xs = []
        for o, dd in rays:
            den = dd[0] * d_out[0] + dd[1] * d_out[2]
            if den <= 1e-6:
                continue
            t = ((plane_p[0] - o[0]) * d_out[0] + (plane_p[1] - o[1]) * d_out[2]) / den
            q = (o[0] + t * dd[0], o[1] + t * dd[1])
            xs.append(q[0] * (-d_out[2]) + q[1] * d_out[0])
        if len(xs) < 10:
            continue
        m = sum(xs) / len(xs)
        rms = math.sqrt(sum((x - m) ** 2 for x in xs) / len(xs))
        if best is None or rms < best[1]:
            best = (dist, rms, len(xs), m)
    return best


def build():
    L = layout()
    d_in, d_out, m_in, m_out = L["d_in"], L["d_out"], L["m_in"], L["m_out"]
    t_in = cross(UP, d_in)  # in-plane, perpendicular to the beam
    t_out = cross(UP, d_out)
    materials = [
        {"name": "dense flint", "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 0.0,
                                                         "roughnessFactor": 0.0},
         "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1.0},
                        "KHR_materials_volume": {"thicknessFactor": 0.2},
                        "KHR_materials_ior": {"ior": N_D},
                        "KHR_materials_dispersion": {"dispersion": round(DISPERSION, 6)}}},
        lambert("screen", SCREEN_RHO),
        lambert("black", 0.0),
        {"name": "strip light", "pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1], "metallicFactor": 0.0},
         "emissiveFactor": [1.0, 1.0, 1.0],
         "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": RADIANCE},
                        "KHR_materials_specular": {"specularFactor": 0.0}}},
        {"name": "lens glass (no dispersion)",
         "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 0.0, "roughnessFactor": 0.0},
         "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1.0},
                        "KHR_materials_volume": {"thicknessFactor": 0.02},
                        "KHR_materials_ior": {"ior": LENS_IOR}}},
    ]
    b = Builder()
    b.cameras = []
    b.mesh("prism", extrude(L["prism"], HALF_HEIGHT), 0)
    lens_c = add(m_out, scale(d_out, LENS_DISTANCE))
    lens = lens_polygon(lens_c, d_out, t_out)
    b.mesh("cylindrical lens", extrude(lens, HALF_HEIGHT), 4)
    light_c = sub(m_in, scale(d_in, LIGHT_DISTANCE))
    solids = [(L["prism"], cauchy), (lens, lambda lam: LENS_IOR)]
    f = focus(light_c, d_in, t_in, solids, DESIGN_NM, lens_c, d_out)
    screen_distance = f[0]
    screen_c = add(lens_c, scale(d_out, screen_distance))
    spread = {}
    for lam in (450.0, 550.0, 650.0):
        spread[lam] = focus(light_c, d_in, t_in, [(L["prism"], cauchy), (lens, lambda x: LENS_IOR)], lam, lens_c,
                            d_out)
    # Screen facing the prism: a x b = -d_out.
    s_a = t_out if dot(cross(t_out, UP), d_out) < 0 else scale(t_out, -1.0)
    b.mesh("screen", [quad(screen_c, scale(s_a, SCREEN_HALF_WIDTH), scale(UP, SCREEN_HALF_HEIGHT))], 1)
    # Light strip facing the prism (a x b = +d_in).
    l_a = t_in if dot(cross(t_in, UP), d_in) > 0 else scale(t_in, -1.0)
    b.mesh("light", [quad(light_c, scale(l_a, LIGHT_WIDTH / 2), scale(UP, LIGHT_HALF_HEIGHT))], 3)
    # Aperture wall: four pieces around the opening, between light and prism,
    # so that the screen does not see the light directly.
    wall_c = sub(m_in, scale(d_in, SLIT_DISTANCE))
    w_a = scale(l_a, -1.0)
    pieces = []
    half_gap = SLIT_WIDTH / 2
    for sgn in (-1.0, 1.0):  # left and right of the opening, full height
        off = sgn * (half_gap + (WALL_HALF - half_gap) / 2)
        pieces.append(quad(add(wall_c, scale(w_a, off)), scale(w_a, (WALL_HALF - half_gap) / 2), scale(UP, WALL_HALF)))
    for sgn in (-1.0, 1.0):  # above and below the opening
        off = sgn * (SLIT_HALF_HEIGHT + (WALL_HALF - SLIT_HALF_HEIGHT) / 2)
        pieces.append(quad(add(wall_c, scale(UP, off)), scale(w_a, half_gap),
                           scale(UP, (WALL_HALF - SLIT_HALF_HEIGHT) / 2)))
    b.mesh("aperture wall", pieces, 2)
    # Lens mount: a black plate around the lens (just behind its flat face),
    # so that light missing the lens does not reach the screen unfocused.
    mount_c = add(lens_c, scale(d_out, LENS_CENTRE / 2.0 + 0.002))
    m_a = t_out
    mount = []
    for sgn in (-1.0, 1.0):
        off = sgn * (LENS_APERTURE / 2.0 + MOUNT_HALF / 2.0)
        mount.append(quad(add(mount_c, scale(m_a, off)), scale(m_a, MOUNT_HALF / 2.0), scale(UP, HALF_HEIGHT + 0.1)))
    b.mesh("lens mount", mount, 2)
    # Cameras: the screen seen from the lens' side, and the spectroscope
    # view (back through the exit face towards the light).
    u_apex = t_out if t_out[2] > 0 else scale(t_out, -1.0)
    eye = add(add(lens_c, scale(d_out, 0.6 * screen_distance)), add(scale(u_apex, 0.12), (0.0, 0.06, 0.0)))
    b.camera("screen", eye, screen_c, 0.5, 16.0 / 9.0)
    eye2 = add(m_out, scale(d_out, 0.07))
    b.camera("spectroscope", eye2, sub(m_out, scale(d_out, 1.0)), 0.30, 16.0 / 9.0)
    doc = {
        "asset": {"version": "2.0", "generator": "odraz scripts/make_prism_scene.py"},
        "extensionsUsed": ["KHR_materials_transmission", "KHR_materials_volume", "KHR_materials_ior",
                           "KHR_materials_dispersion", "KHR_materials_emissive_strength", "KHR_materials_specular",
                           "ODRAZ_environment"],
        "scene": 0,
        "scenes": [{"name": "prism", "nodes": list(range(len(b.nodes))),
                    "extensions": {"ODRAZ_environment": {"radiance": [SKY, SKY, SKY]}}}],
        "nodes": b.nodes,
        "cameras": b.cameras,
        "meshes": b.meshes,
        "materials": materials,
        "accessors": b.accessors,
        "bufferViews": b.views,
        "buffers": [b.buffer()],
    }
    L["screen_distance"] = screen_distance
    L["focus"] = f
    L["spread"] = spread
    return doc, L


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "scenes", "prism.gltf")
    doc, L = build()
    with open(out, "w", encoding="utf-8") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    print("wrote %s (n(550) = %.4f, incidence %.2f deg, deviation %.2f deg; n(400) = %.4f, n(700) = %.4f)" % (
        os.path.normpath(out), L["n"], math.degrees(L["theta1"]), math.degrees(L["deviation"]), cauchy(400.0),
        cauchy(700.0)))
    print("screen %.3f m behind the lens (RMS spot %.2f mm at 550 nm from %d rays)" % (
        L["screen_distance"], 1e3 * L["focus"][1], L["focus"][2]))
    for lam, (dist, rms, n, m) in sorted(L["spread"].items()):
        print("  %.0f nm: best focus %.3f m, spot %.2f mm, centre %+.1f mm across the beam" % (lam, dist, 1e3 * rms,
                                                                                             1e3 * m))


if __name__ == "__main__":
    main()
