// apps/odraz/cmd_info.cpp: `odraz info SCENE`: what a scene holds.
#include <algorithm>
#include <cstdio>

#include "cli.h"
#include "common/error.h"
#include "commands.h"
#include "render/integrator.h"
#include "render/lights.h"
#include "render/material.h"
#include "render/texture.h"
#include "scene/describe.h"
#include "scene/gltf_loader.h"

namespace odraz::cli {

int cmd_info(int argc, char** argv) {
  std::string path;
  scene::LoadOptions opt;
  bool extensions = false;
  Command c("odraz info SCENE [--scene N] | odraz info --extensions",
            "Lists the meshes, triangles (unique and instanced), instances, lights, materials and the\n"
            "lobes they map to, cameras and the bounds of a glTF 2.0 file (.gltf or .glb), and the\n"
            "effects the renderer simulates or skips for it (with reasons) and the kernel it picks\n"
            "for the path integrator (seen from the first camera). Everything goes to stdout.\n",
            "");
  c.positional("SCENE", &path, "glTF 2.0 scene (.gltf or .glb)", false);
  c.integer("--scene", &opt.scene_index, -1, 1 << 20, "which glTF scene of the file (-1: its default scene)", "-1");
  std::string light_units;
  bool no_default_light = false;
  c.text("--light-units", &light_units, scene::kLightUnitNames.choices(),
         "KHR_lights_punctual intensities: photometric (candela,\nlux; 683 lm/W, as Blender reads them) or raw (W/sr, W/m^2)",
         "photometric");
  c.text("--variant", &opt.variant, "NAME", "describe the scene with this KHR_materials_variants variant", "none");
  c.flag("--no-default-light", &no_default_light,
         "analyse a scene with no light as dark, as `odraz render\n--no-default-light` renders it");
  c.flag("--extensions", &extensions,
         "list the glTF extensions odraz supports (those a file may\nlist in extensionsRequired), one a line, and exit");
  if (!c.parse(argc, argv, "expects exactly one SCENE file")) return 0;
  if (extensions) {
    if (!path.empty()) throw UsageError{"--extensions takes no SCENE"};
    for (const std::string& e : scene::supported_required_extensions()) std::puts(e.c_str());
    return 0;
  }
  if (!light_units.empty()) {
    auto u = scene::parse_light_units(light_units);
    if (!u) throw UsageError{"--light-units " + scene::kLightUnitNames.refusal(light_units)};
    opt.light_units = *u;
  }
  if (path.empty()) throw UsageError{"expects exactly one SCENE file"};
  const scene::Scene s = scene::load_gltf(path, opt);
  std::fputs(scene::describe(s).c_str(), stdout);
  // The renderer's mapping of each material onto library lobes.
  std::puts("lobes (as the renderer maps each material):");
  for (size_t i = 0; i < s.materials.size(); ++i)
    std::printf("  %zu \"%s\": %s\n", i, s.materials[i].name.c_str(), render::describe_lobes(s.materials[i]).c_str());
  if (s.materials.empty() || std::any_of(s.meshes.begin(), s.meshes.end(), [](const scene::Mesh& m) {
        return std::any_of(m.primitives.begin(), m.primitives.end(),
                           [](const scene::Primitive& p) { return p.material < 0; });
      }))
    std::printf("  default material: %s\n", render::describe_lobes(scene::Material{}).c_str());
  // The renderer's scene analysis (as `odraz render` runs it, from the first
  // camera or the framing one). Content the renderer would refuse (an
  // unreadable environment map, a bad ODRAZ lobe) is reported in place of
  // the analysis: the description above stays useful for fixing it.
  try {
    const render::Textures textures(s);
    const render::Materials materials(s, textures);
    const scene::Bounds bounds = s.world_bounds();
    // As `odraz render` builds them: a scene with no light gets the default sky.
    const render::Lights lights(s, materials, bounds, !no_default_light);
    const scene::Camera cam = !s.cameras.empty() ? s.cameras[0] : scene::default_camera(bounds, 1.0f);
    const Vec3 eye(cam.camera_to_world[3]);
    const render::SceneFeatures f =
        render::analyze_scene(s, materials, lights, cam.type == scene::Camera::Type::Perspective ? &eye : nullptr);
    std::printf("kernel (path integrator, --kernel auto): %s\n",
                render::to_string(render::choose_kernel(render::IntegratorKind::Path, f)));
    if (f.max_useful_depth >= 0) std::printf("max useful depth: %d\n", f.max_useful_depth);
    std::printf("effects:\n%s", render::format_effects(f).c_str());
  } catch (const InputError& e) {
    std::printf("effects: not analysed: %s\n", e.what());
  }
  return 0;
}

}  // namespace odraz::cli
