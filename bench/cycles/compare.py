#!/usr/bin/env python3
"""odraz against Blender's Cycles on the same Khronos glTF sample models (not part of CI).

    python3 bench/cycles/compare.py [--odraz build/release/apps/odraz/odraz] [--models A,B,...]
                                    [--spp 128] [--size 256] [--out build/cycles/run]

Makes its own venv (default build/cycles/venv: bpy==5.0.* from PyPI, which needs CPython
3.11, numpy, OpenEXR, Pillow) and re-runs itself inside it. For each model, one at a time:

1. the scene file: the model's own .gltf when it has a camera (both renderers use its first
   camera); otherwise a wrapper .gltf in the output folder, the model's JSON with a perspective
   camera node added that frames the world bounding box (computed here from the accessors'
   min/max through the node hierarchy) from the front (+z, looking down -z, yfov 40 deg), and
   the model's buffers and images reached through a symbolic link to its folder. Both renderers read that file.
2. odraz: `odraz render FILE --sky 1,1,1 --max-depth D --filter box` (a uniform white sky of
   radiance 1, the default light of an unlit scene, given explicitly so that lit scenes get it
   too), twice with different seeds at spp/2 each.
3. Cycles: cycles_render.py (Blender's importer, Cycles with the plain path-tracing settings
   described there, the same white world, max_bounces D - 1: odraz counts scattering events
   with 0 = emitters seen directly, Cycles counts bounces after the first hit), twice, spp/2.
4. comparison of the linear EXRs (the mean of the two halves of each): luminance and per-channel
   ratio of means odraz/Cycles over the object pixels (pixels that are not the sky seen
   directly in both), the 32x32 block ratios (blocks that hold object pixels), the worst block
   and the share of blocks within 5 %; the noise of each block ratio is estimated from the
   difference of the two halves (sigma^2 = (X1 - X2)^2 / 4 per renderer, relative, summed)
   and reported as its RMS over the blocks.

Writes OUT/results.csv, OUT/results.md, OUT/MODEL.{odraz,cycles}.exr and OUT/MODEL.png
(odraz | Cycles | block ratio map), and prints the table.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time
import urllib.parse

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
ASSETS = os.path.join(os.path.dirname(REPO), "shared", "assets", "gltf")
MODELS = ("SpecularTest TransmissionTest AnisotropyRotationTest EmissiveStrengthTest MetalRoughSpheresNoTextures "
          "TextureTransformTest NormalTangentTest ClearCoatTest UnlitTest VertexColorTest GlamVelvetSofa "
          "IridescentDishWithOlives MaterialsVariantsShoe").split()
BLOCK = 32
TOL = 0.05


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--odraz", default=os.path.join(REPO, "build", "release", "apps", "odraz", "odraz"))
    p.add_argument("--assets", default=ASSETS, help="folder of the Khronos sample models")
    p.add_argument("--models", default=",".join(MODELS), help="comma-separated model names")
    p.add_argument("--spp", type=int, default=128, help="samples per pixel in total (two halves)")
    p.add_argument("--size", type=int, default=256, help="pixels on the long side")
    p.add_argument("--depth", type=int, default=32, help="odraz --max-depth (Cycles gets depth - 1 bounces)")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--out", default=os.path.join(REPO, "build", "cycles", "run"))
    p.add_argument("--venv", default=os.path.join(REPO, "build", "cycles", "venv"))
    p.add_argument("--cycles-single-scatter", action="store_true",
                   help="diagnostic: Cycles' Principled BSDFs with single-scattering GGX (as odraz's core lobes)")
    p.add_argument("--odraz-extra", default="",
                   help="diagnostic: more odraz render options, e.g. --odraz-extra=--no-texture-filtering")
    p.add_argument("--nearest-textures", action="store_true",
                   help="diagnostic: every sampler NEAREST in both (no texture interpolation or filtering)")
    p.add_argument("--sun", type=float, default=0.0, metavar="E",
                   help="diagnostic: add a directional light of irradiance E W/m^2 (E x 683 lux) from the "
                        "upper left front, direction (1, -1, -1) (shows which way normal maps tilt)")
    p.add_argument("--reuse", action="store_true", help="keep renders already in OUT")
    p.add_argument("--compare-only", action="store_true", help="only recompute the table from OUT's EXRs")
    return p.parse_args()


def usage_error(msg):
    print("compare.py: " + msg, file=sys.stderr)
    sys.exit(2)


def ensure_venv(venv):
    """Re-execute inside VENV (made and filled on first use)."""
    py = os.path.join(venv, "bin", "python")
    if os.path.realpath(sys.prefix) == os.path.realpath(venv):
        return
    if not os.path.exists(py):
        if sys.version_info[:2] != (3, 11):
            usage_error("bpy 5.0 needs CPython 3.11 to make the venv %s; this is %s (run it with "
                     "a python3.11, or give --venv an existing one)" % (venv, sys.version.split()[0]))
        print("making the venv %s (bpy==5.0.*, numpy, OpenEXR, Pillow)" % venv, flush=True)
        subprocess.check_call([sys.executable, "-m", "venv", venv])
        subprocess.check_call([py, "-m", "pip", "install", "-q", "bpy==5.0.*", "numpy<2", "OpenEXR", "Pillow"])
    os.execv(py, [py, os.path.abspath(__file__)] + sys.argv[1:])


# ---- scene files ----------------------------------------------------------------------------

def model_file(assets, name):
    d = os.path.join(assets, name, "glTF")
    if not os.path.isdir(d):
        return None
    g = sorted(f for f in os.listdir(d) if f.endswith(".gltf"))
    return os.path.join(d, g[0]) if g else None


def node_matrix(n):
    import numpy as np
    if "matrix" in n:
        return np.array(n["matrix"], dtype=float).reshape(4, 4).T  # glTF is column-major
    t = n.get("translation", [0, 0, 0])
    x, y, z, w = n.get("rotation", [0, 0, 0, 1])
    s = n.get("scale", [1, 1, 1])
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    m = np.eye(4)
    m[:3, :3] = r * np.array(s)[None, :]
    m[:3, 3] = t
    return m


def world_bounds(g):
    """Axis-aligned world bounds of the default scene: each primitive's POSITION min/max box
    carried through its node's world matrix (8 corners)."""
    import numpy as np
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    sc = g.get("scenes", [{}])[g.get("scene", 0)]

    def visit(i, parent):
        nonlocal lo, hi
        n = g["nodes"][i]
        m = parent @ node_matrix(n)
        if "mesh" in n:
            for prim in g["meshes"][n["mesh"]]["primitives"]:
                acc = g["accessors"][prim["attributes"]["POSITION"]]
                a, b = acc["min"], acc["max"]
                for k in range(8):
                    c = np.array([(a, b)[(k >> j) & 1][j] for j in range(3)] + [1.0])
                    w = (m @ c)[:3]
                    lo, hi = np.minimum(lo, w), np.maximum(hi, w)
        for ch in n.get("children", []):
            visit(ch, m)

    for i in sc.get("nodes", []):
        visit(i, np.eye(4))
    return lo, hi


def add_sun(g, irradiance):
    """A KHR_lights_punctual directional light shining along d = (1, -1, -1)/sqrt 3: the node's
    rotation takes its local -z to d (axis -z x d, angle acos(-z . d))."""
    d = [1 / math.sqrt(3), -1 / math.sqrt(3), -1 / math.sqrt(3)]
    ax = [d[1], -d[0], 0.0]  # (0, 0, -1) x d
    n = math.sqrt(ax[0] ** 2 + ax[1] ** 2)
    ang = math.acos(-d[2])
    q = [ax[0] / n * math.sin(ang / 2), ax[1] / n * math.sin(ang / 2), 0.0, math.cos(ang / 2)]
    ext = g.setdefault("extensions", {}).setdefault("KHR_lights_punctual", {}).setdefault("lights", [])
    ext.append({"type": "directional", "intensity": irradiance * 683.0, "name": "bench_sun"})
    g.setdefault("extensionsUsed", [])
    if "KHR_lights_punctual" not in g["extensionsUsed"]:
        g["extensionsUsed"].append("KHR_lights_punctual")
    g.setdefault("nodes", []).append({"name": "bench_sun", "rotation": q,
                                      "extensions": {"KHR_lights_punctual": {"light": len(ext) - 1}}})
    g["scenes"][g.get("scene", 0)]["nodes"].append(len(g["nodes"]) - 1)


def scene_file(path, out_dir, size, nearest=False, sun=0.0):
    """(file to render, width, height, camera name): the model itself when it has a camera,
    else a wrapper with a framing camera (URIs to the model's files through a link). With
    NEAREST (diagnostic), a wrapper in either case whose samplers all point-sample."""
    with open(path) as f:
        g = json.load(f)
    own = bool(g.get("cameras"))
    if own:
        cam = g["cameras"][0]
        aspect = cam.get("perspective", {}).get("aspectRatio") or 1.0
        w, h = (size, max(1, round(size / aspect))) if aspect >= 1 else (max(1, round(size * aspect)), size)
        if not nearest and not sun:
            return path, w, h, None
    if sun:
        add_sun(g, sun)
    if nearest:
        g["samplers"] = [dict(sm, magFilter=9728, minFilter=9728) for sm in g.get("samplers", [])]
        g["samplers"].append({"magFilter": 9728, "minFilter": 9728})
        for t in g.get("textures", []):
            t.setdefault("sampler", len(g["samplers"]) - 1)
    if own:
        return write_wrapper(g, path, out_dir), w, h, None
    lo, hi = world_bounds(g)
    ctr, ext = (lo + hi) / 2, hi - lo
    aspect = min(max(ext[0] / max(ext[1], 1e-9), 0.75), 16 / 9)
    w, h = (size, max(1, round(size / aspect))) if aspect >= 1 else (max(1, round(size * aspect)), size)
    aspect = w / h
    yfov = math.radians(40.0)
    t = math.tan(yfov / 2)
    dist = 1.08 * max(ext[1] / 2 / t, ext[0] / 2 / (t * aspect)) + ext[2] / 2
    g.setdefault("cameras", []).append({"type": "perspective", "name": "bench_camera", "perspective": {
        "yfov": yfov, "aspectRatio": aspect, "znear": max(dist - ext[2], 1e-3) * 0.01, "zfar": 4 * (dist + ext[2])}})
    g.setdefault("nodes", []).append({"name": "bench_camera", "camera": len(g["cameras"]) - 1,
                                      "translation": [float(ctr[0]), float(ctr[1]), float(ctr[2] + dist)]})
    g["scenes"][g.get("scene", 0)]["nodes"].append(len(g["nodes"]) - 1)
    return write_wrapper(g, path, out_dir), w, h, "bench_camera"


def write_wrapper(g, path, out_dir):
    # odraz refuses absolute URIs and ".." segments; it follows a symbolic link into a folder
    # given with --allow-dir. So the wrapper reaches the model's files through a link to its folder.
    stem = os.path.splitext(os.path.basename(path))[0]
    link = os.path.join(out_dir, stem + ".files")
    if os.path.islink(link):
        os.remove(link)
    os.symlink(os.path.dirname(os.path.abspath(path)), link)
    for key in ("buffers", "images"):
        for it in g.get(key, []):
            u = it.get("uri")
            if u and not u.startswith("data:"):
                it["uri"] = urllib.parse.quote(stem + ".files") + "/" + u
    out = os.path.join(out_dir, stem + ".bench.gltf")
    with open(out, "w") as f:
        json.dump(g, f)
    return out


# ---- renders ----------------------------------------------------------------------------------

def run(cmd, log):
    t0 = time.time()
    with open(log, "w") as f:
        rc = subprocess.call(cmd, stdout=f, stderr=subprocess.STDOUT)
    if rc != 0:
        with open(log) as f:
            tail = f.read()[-2000:]
        raise RuntimeError("%s failed (exit %d):\n%s" % (cmd[0], rc, tail))
    return time.time() - t0


def render_odraz(a, scene, model_dir, w, h, spp, seed, out, cam, log):
    cmd = [a.odraz, "render", scene, "-o", out, "--spp", str(spp), "--width", str(w), "--height", str(h),
           "--max-depth", str(a.depth), "--sky", "1,1,1", "--filter", "box", "--seed", str(seed),
           "-t", str(a.threads), "--allow-dir", model_dir]
    if cam:
        cmd += ["--camera", cam]
    cmd += a.odraz_extra.split()
    return run(cmd, log)


def render_cycles(a, scene, w, h, spp, seed, out, cam, log):
    args = {"scene": scene, "out": out, "width": w, "height": h, "spp": spp, "seed": seed,
            "bounces": a.depth - 1, "threads": a.threads, "camera": cam,
            "single_scatter": a.cycles_single_scatter}
    return run([sys.executable, os.path.join(HERE, "cycles_render.py"), json.dumps(args)], log)


# ---- images -----------------------------------------------------------------------------------

def read_rgb(path):
    import numpy as np
    import OpenEXR
    with OpenEXR.File(path) as f:
        ch = f.channels()
        for k in ("RGB", "RGBA"):
            if k in ch:
                return np.asarray(ch[k].pixels, dtype=np.float64)[..., :3]
        return np.stack([np.asarray(ch[c].pixels, dtype=np.float64) for c in "RGB"], axis=-1)


def write_rgb(path, img):
    import numpy as np
    import OpenEXR
    hdr = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    with OpenEXR.File(hdr, {"RGB": img.astype(np.float32)}) as f:
        f.write(path)


LUM = (0.2126, 0.7152, 0.0722)


def lum(img):
    return img[..., 0] * LUM[0] + img[..., 1] * LUM[1] + img[..., 2] * LUM[2]


def blocks(x, mask):
    """Sums of x and counts of mask over the 32x32 blocks (partial edge blocks included)."""
    import numpy as np
    h, w = x.shape
    nb_y, nb_x = -(-h // BLOCK), -(-w // BLOCK)
    s = np.zeros((nb_y, nb_x))
    n = np.zeros((nb_y, nb_x))
    for by in range(nb_y):
        for bx in range(nb_x):
            sl = (slice(by * BLOCK, (by + 1) * BLOCK), slice(bx * BLOCK, (bx + 1) * BLOCK))
            s[by, bx] = x[sl][mask[sl]].sum()
            n[by, bx] = mask[sl].sum()
    return s, n


def compare(o1, o2, c1, c2):
    import numpy as np
    o, c = (o1 + o2) / 2, (c1 + c2) / 2
    sky = lambda im: np.all(np.abs(im - 1.0) < 1e-4, axis=-1)
    obj = ~(sky(o) & sky(c))
    res = {"object_share": float(obj.mean())}
    lo, lc = lum(o), lum(c)
    res["mean_image"] = float(lo.mean() / lc.mean())
    res["mean"] = float(lo[obj].sum() / max(lc[obj].sum(), 1e-30))
    for i, k in enumerate("rgb"):
        res["mean_" + k] = float(o[..., i][obj].sum() / max(c[..., i][obj].sum(), 1e-30))
    so, n = blocks(lo, obj)
    sc, _ = blocks(lc, obj)
    s1, _ = blocks(lum(o1), obj)
    s2, _ = blocks(lum(o2), obj)
    t1, _ = blocks(lum(c1), obj)
    t2, _ = blocks(lum(c2), obj)
    # Blocks with at least a quarter of their pixels on the object and a Cycles luminance not
    # negligible against the image's (a ratio of two near-zeros says nothing).
    ok = (n >= BLOCK * BLOCK / 4) & (sc > 1e-3 * lc[obj].mean() * n)
    ratio = np.where(ok, so / np.maximum(sc, 1e-30), np.nan)
    rel_o = ((s1 - s2) / 2) / np.maximum(so, 1e-30)
    rel_c = ((t1 - t2) / 2) / np.maximum(sc, 1e-30)
    noise = np.sqrt(rel_o ** 2 + rel_c ** 2)
    r = ratio[ok]
    res["blocks"] = int(ok.sum())
    if r.size:
        worst = r[np.argmax(np.abs(r - 1))]
        res["worst_block"] = float(worst)
        res["within5"] = float(np.mean(np.abs(r - 1) <= TOL))
        res["noise_rms"] = float(np.sqrt(np.mean(noise[ok] ** 2)))
    else:
        res.update(worst_block=float("nan"), within5=float("nan"), noise_rms=float("nan"))
    return res, o, c, ratio


def to_srgb8(img):
    import numpy as np
    x = np.clip(img, 0, 1)
    x = np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)
    return (x * 255 + 0.5).astype(np.uint8)


def ratio_map(ratio, h, w):
    """Block ratio as colour: white = 1, red = odraz brighter, blue = darker, full at +-10 %;
    grey = no comparable block (sky, or too dark)."""
    import numpy as np
    out = np.zeros((h, w, 3), dtype=np.uint8)
    for by in range(ratio.shape[0]):
        for bx in range(ratio.shape[1]):
            r = ratio[by, bx]
            if not np.isfinite(r):
                col = (128, 128, 128)
            else:
                t = float(np.clip((r - 1) / 0.10, -1, 1))
                col = (255, int(255 * (1 - t)), int(255 * (1 - t))) if t > 0 else \
                      (int(255 * (1 + t)), int(255 * (1 + t)), 255)
            out[by * BLOCK:(by + 1) * BLOCK, bx * BLOCK:(bx + 1) * BLOCK] = col
    return out


def write_png(path, o, c, ratio):
    import numpy as np
    from PIL import Image
    h, w = o.shape[:2]
    gap = np.full((h, 4, 3), 255, dtype=np.uint8)
    row = np.concatenate([to_srgb8(o), gap, to_srgb8(c), gap, ratio_map(ratio, h, w)], axis=1)
    im = Image.fromarray(row)
    im = im.resize((im.width // 2, im.height // 2), Image.LANCZOS)
    im.save(path, optimize=True)


# ---- main -------------------------------------------------------------------------------------

COLS = [("model", "model"), ("mean", "mean Y (object)"), ("mean_r", "R"), ("mean_g", "G"), ("mean_b", "B"),
        ("mean_image", "mean Y (image)"), ("worst_block", "worst block"), ("within5", "blocks within 5 %"),
        ("blocks", "blocks"), ("noise_rms", "block noise (RMS)"), ("t_odraz", "odraz s"), ("t_cycles", "Cycles s")]


def fmt(k, v):
    if isinstance(v, str):
        return v
    if k in ("blocks",):
        return "%d" % v
    if k in ("t_odraz", "t_cycles"):
        return "%.0f" % v
    if k in ("within5", "noise_rms"):
        return "%.1f %%" % (100 * v)
    return "%.4f" % v


def main():
    a = parse_args()
    if not (os.path.isfile(a.odraz) and os.access(a.odraz, os.X_OK)):
        usage_error("--odraz %s is not an executable (build it: cmake --build build/release "
                 "--target odraz)" % a.odraz)
    if not os.path.isdir(a.assets):
        usage_error("--assets %s is not a folder" % a.assets)
    ensure_venv(os.path.abspath(a.venv))
    os.makedirs(a.out, exist_ok=True)
    rows = []
    for name in [m for m in a.models.split(",") if m]:
        path = model_file(a.assets, name)
        if not path:
            print("%s: not in %s, skipped" % (name, a.assets), flush=True)
            continue
        scene, w, h, cam = scene_file(path, a.out, a.size, a.nearest_textures, a.sun)
        pre = os.path.join(a.out, name)
        half = max(1, a.spp // 2)
        t_o = t_c = 0.0
        try:
            for k, seed in enumerate((1, 2)):
                oe, ce = "%s.odraz%d.exr" % (pre, k), "%s.cycles%d.exr" % (pre, k)
                if not a.compare_only and not (a.reuse and os.path.exists(oe)):
                    t_o += render_odraz(a, scene, os.path.dirname(path), w, h, half, seed, oe, cam, pre + ".odraz.log")
                if not a.compare_only and not (a.reuse and os.path.exists(ce)):
                    t_c += render_cycles(a, scene, w, h, half, seed, ce, cam, pre + ".cycles.log")
        except RuntimeError as e:
            print("%s: %s" % (name, e), flush=True)
            continue
        o1, o2 = read_rgb(pre + ".odraz0.exr"), read_rgb(pre + ".odraz1.exr")
        c1, c2 = read_rgb(pre + ".cycles0.exr"), read_rgb(pre + ".cycles1.exr")
        if o1.shape != c1.shape:
            print("%s: image sizes differ (odraz %s, Cycles %s)" % (name, o1.shape, c1.shape), flush=True)
            continue
        res, o, c, ratio = compare(o1, o2, c1, c2)
        write_rgb(pre + ".odraz.exr", o)
        write_rgb(pre + ".cycles.exr", c)
        write_png(pre + ".png", o, c, ratio)
        res.update(model=name, t_odraz=t_o, t_cycles=t_c, width=w, height=h, spp=2 * half)
        rows.append(res)
        print("  ".join("%s=%s" % (k, fmt(k, res[k])) for k, _ in COLS), flush=True)
    if not rows:
        sys.exit("no model compared")
    # Merge with earlier rows of other models (runs one model at a time append to the table).
    csv_path = os.path.join(a.out, "results.json")
    old = {}
    if os.path.exists(csv_path):
        with open(csv_path) as f:
            old = {r["model"]: r for r in json.load(f)}
    for r in rows:
        old[r["model"]] = r
    order = [m for m in MODELS if m in old] + sorted(m for m in old if m not in MODELS)
    allrows = [old[m] for m in order]
    with open(csv_path, "w") as f:
        json.dump(allrows, f, indent=1)
    with open(os.path.join(a.out, "results.csv"), "w") as f:
        keys = [k for k, _ in COLS] + ["width", "height", "spp"]
        f.write(",".join(keys) + "\n")
        for r in allrows:
            f.write(",".join(str(r.get(k, "")) for k in keys) + "\n")
    md = ["| " + " | ".join(t for _, t in COLS) + " |", "|" + "---|" * len(COLS)]
    for r in allrows:
        md.append("| " + " | ".join(fmt(k, r[k]) for k, _ in COLS) + " |")
    with open(os.path.join(a.out, "results.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    print("\n".join(md))


if __name__ == "__main__":
    main()
