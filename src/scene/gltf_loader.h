// scene/gltf_loader.h: glTF 2.0 (.gltf with external or embedded buffers,
// and .glb) into a scene::Scene. What is supported, and the project's own
// extensions, are described in docs/scene-format.md.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "odraz/enum_names.h"
#include "common/error.h"
#include "scene/scene.h"

namespace odraz::scene {

// Limits checked before allocating (docs/robustness.md): a small file can
// describe far more data than it holds (accessors without a buffer view, one
// accessor used by many primitives, an image header declaring 60000^2
// texels), so what the loader decodes is budgeted as a whole. Exceeding one
// is an InputError naming the element.
struct LoadLimits {
  size_t decoded_bytes = size_t(2) << 30;   // accessors and images, as decoded
  size_t resource_bytes = size_t(2) << 30;  // one external buffer or image file
  size_t primitives = size_t(1) << 20;      // summed over the file's meshes
  size_t instances = size_t(1) << 22;       // placed meshes (nodes, GPU instances)
};

// How KHR_lights_punctual intensities become the renderer's radiometric
// units (PunctualLight::intensity; docs/scene-format.md, "Light units").
enum class LightUnits {
  // The spec's photometric units, as Blender's glTF importer reads them in
  // its default ("Standard") lighting mode: point and spot intensity in
  // candela, directional in lux, at kWattsToLumens lm/W:
  //   I = intensity / 683 W/sr,  E = intensity / 683 W/m^2.
  Photometric,
  // The number as it stands: W/sr (point, spot), W/m^2 (directional).
  Raw,
};
inline constexpr double kWattsToLumens = 683.0;  // Blender's PBR_WATTS_TO_LUMENS
// "photometric", "raw" (the names a command line uses).
inline constexpr EnumNames<LightUnits, 2> kLightUnitNames{
    {{{LightUnits::Photometric, "photometric"}, {LightUnits::Raw, "raw"}}}};
inline const char* to_string(LightUnits u) { return kLightUnitNames.name(u); }
inline std::optional<LightUnits> parse_light_units(std::string_view name) { return kLightUnitNames.parse(name); }

struct LoadOptions {
  // Which glTF scene to load (`--scene N`); -1: the file's default scene
  // ("scene"), or 0 when it names none.
  int scene_index = -1;
  // Resource URIs (buffers, images, the environment map) are always refused
  // when they contain a ".." segment, are absolute, or use a scheme other
  // than data:. When allowed_dirs is non-empty, each file a URI names must in
  // addition resolve (symbolic links followed) inside the glTF file's own
  // folder or one of these folders.
  std::vector<std::string> allowed_dirs;
  LoadLimits limits;
  LightUnits light_units = LightUnits::Photometric;
  // KHR_materials_variants: the variant whose materials the primitives use
  // (`--variant NAME`); empty: the primitives' own materials. A name the
  // file does not define is an InputError naming it.
  std::string variant;
};

// Loads `path`. Throws odraz::InputError naming the file and the element
// (e.g. "x.gltf: accessor 3: count 10 x stride 12 exceeds buffer view 1 (96
// bytes)") for anything malformed, unsupported or unsafe; never returns a
// partially filled scene. Throws odraz::RuntimeError only for failures that
// are not the file's fault (out of memory).
Scene load_gltf(const std::string& path, const LoadOptions& opt = {});

// Loads a scene held in memory: glTF JSON text or GLB bytes (told apart by
// the GLB magic "glTF"), `size` bytes at `data` (not kept). Relative URIs
// resolve against `base_dir` under the same rules as for a file lying in that
// folder (LoadOptions::allowed_dirs included); with `base_dir` empty the scene
// may name no file at all (data: URIs and a .glb's own buffer only). `name`
// stands for the file in messages and in Scene::source_path. Throws like
// load_gltf; also InputError when `base_dir` is given but is not a folder.
Scene load_gltf_from_memory(const void* data, size_t size, const std::string& base_dir, const LoadOptions& opt = {},
                            const std::string& name = "<memory>");

// Extensions a file may list in extensionsRequired (all KHR; the project's
// own ODRAZ_* extensions are optional by design and refused when required).
const std::vector<std::string>& supported_required_extensions();

}  // namespace odraz::scene
