"""Render one glTF file with Blender's Cycles, imported by Blender's own glTF importer.

Run inside the venv that compare.py makes (it has bpy from PyPI):

    python cycles_render.py '{"scene": ..., "out": ..., "width": W, "height": H, "spp": N,
                             "seed": S, "bounces": B, "threads": T, "camera": NAME or null,
                             "single_scatter": false}'

Settings that make Cycles path-trace plainly, so that it estimates the same integral as odraz:
no sample clamping (direct or indirect), light threshold 0, filter glossy 0, caustics on,
no denoising, no adaptive sampling, a box pixel filter of width 1 pixel (odraz's default
filter), view transform Standard, no exposure, 32-bit linear EXR, and a uniform white world
of radiance 1 (odraz's --sky 1,1,1). Punctual lights imported from KHR_lights_punctual are
made punctual again (radius 0, sun angle 0, no soft falloff): Blender gives new lights a
radius, glTF lights have none.
"""
import json
import sys

import bpy


def main():
    a = json.loads(sys.argv[-1])
    bpy.ops.wm.read_factory_settings(use_empty=True)
    # Blender's importer in its default lighting mode ('SPEC': 683 lm/W, as odraz reads them).
    bpy.ops.import_scene.gltf(filepath=a["scene"])
    scene = bpy.context.scene

    cams = [o for o in scene.objects if o.type == "CAMERA"]
    if a.get("camera"):
        named = [o for o in cams if o.name == a["camera"] or o.data.name == a["camera"]]
        cams = named or cams
    if not cams:
        sys.exit("cycles_render: %s has no camera after import" % a["scene"])
    scene.camera = cams[0]

    for o in scene.objects:
        if o.type == "LIGHT":
            lt = o.data
            if lt.type in ("POINT", "SPOT"):
                lt.shadow_soft_size = 0.0
                if hasattr(lt, "use_soft_falloff"):
                    lt.use_soft_falloff = False
            elif lt.type == "SUN":
                lt.angle = 0.0

    if a.get("single_scatter"):
        # Diagnostic: the Principled BSDF's single-scattering GGX (odraz's core metal lobe)
        # instead of Blender's default multiple-scattering GGX.
        for m in bpy.data.materials:
            if m.node_tree:
                for n in m.node_tree.nodes:
                    if n.type == "BSDF_PRINCIPLED":
                        n.distribution = "GGX"

    world = bpy.data.worlds.new("uniform_white")
    scene.world = world
    if hasattr(world, "use_nodes"):
        world.use_nodes = True
    nt = world.node_tree
    bg = next((n for n in nt.nodes if n.type == "BACKGROUND"), None)
    if bg is None:
        bg = nt.nodes.new("ShaderNodeBackground")
        outn = next((n for n in nt.nodes if n.type == "OUTPUT_WORLD"), None) or nt.nodes.new("ShaderNodeOutputWorld")
        nt.links.new(bg.outputs["Background"], outn.inputs["Surface"])
    bg.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    bg.inputs["Strength"].default_value = 1.0

    r = scene.render
    r.engine = "CYCLES"
    r.resolution_x, r.resolution_y, r.resolution_percentage = a["width"], a["height"], 100
    r.threads_mode = "FIXED"
    r.threads = a["threads"]
    r.film_transparent = False
    r.use_persistent_data = False
    c = scene.cycles
    c.device = "CPU"
    c.samples = a["spp"]
    c.use_adaptive_sampling = False
    c.use_denoising = False
    c.seed = a["seed"]
    c.max_bounces = a["bounces"]
    c.diffuse_bounces = c.glossy_bounces = c.transmission_bounces = c.volume_bounces = a["bounces"]
    c.transparent_max_bounces = a["bounces"] + 1
    c.sample_clamp_direct = 0.0
    c.sample_clamp_indirect = 0.0
    c.light_sampling_threshold = 0.0
    c.blur_glossy = 0.0
    c.caustics_reflective = True
    c.caustics_refractive = True
    c.pixel_filter_type = "BOX"
    c.filter_width = 1.0
    c.film_exposure = 1.0
    vs = scene.view_settings
    vs.view_transform = "Standard"
    vs.look = "None"
    vs.exposure = 0.0
    vs.gamma = 1.0
    im = r.image_settings
    im.file_format = "OPEN_EXR"
    im.color_depth = "32"
    im.color_mode = "RGB"
    im.exr_codec = "ZIP"
    r.filepath = a["out"]
    bpy.ops.render.render(write_still=True)


main()
