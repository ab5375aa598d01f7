// scene/gltf_compressed_json.cpp: the two shapes of compressed glTF that
// tinygltf 2.7 refuses before the decoders could run, made acceptable by
// editing the JSON it is given (the file itself is never changed):
//  - EXT_meshopt_compression's placeholder fallback buffers carry no URI
//    ("uri is missing"); each becomes one zero byte as a data: URI.
//  - KHR_draco_mesh_compression's indices accessors carry no bufferView
//    ("accessor[i] invalid bufferView"); each names the Draco buffer view.
// The decoders then replace both (gltf_meshopt.cpp, gltf_draco.cpp), and
// decode_meshopt refuses any view still naming a placeholder.
// Compiled only with ODRAZ_WITH_MESHOPT or ODRAZ_WITH_DRACO.
#if ODRAZ_WITH_MESHOPT || ODRAZ_WITH_DRACO
#include <nlohmann/json.hpp>

#include "scene/gltf_internal.h"

namespace odraz::scene::detail {

std::string patch_compressed_json(const std::string& json, bool glb, std::vector<int>* placeholders) {
  const bool meshopt = ODRAZ_WITH_MESHOPT && json.find("EXT_meshopt_compression") != std::string::npos;
  const bool draco = ODRAZ_WITH_DRACO && json.find("KHR_draco_mesh_compression") != std::string::npos;
  if (!meshopt && !draco) return {};
  // ordered_json: members keep their file order (json_lite reads some
  // extensions in order).
  nlohmann::ordered_json doc = nlohmann::ordered_json::parse(json, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return {};
  bool changed = false;
  if (meshopt && doc.contains("buffers") && doc["buffers"].is_array()) {
    auto& buffers = doc["buffers"];
    for (size_t i = 0; i < buffers.size(); ++i) {
      auto& b = buffers[i];
      // A .glb's first buffer without URI is its BIN chunk, not a placeholder.
      if (!b.is_object() || b.contains("uri") || (glb && i == 0)) continue;
      b["uri"] = "data:application/octet-stream;base64,AA==";
      b["byteLength"] = 1;
      placeholders->push_back(int(i));
      changed = true;
    }
  }
  if (draco && doc.contains("meshes") && doc["meshes"].is_array() && doc.contains("accessors") &&
      doc["accessors"].is_array()) {
    auto& accessors = doc["accessors"];
    for (auto& mesh : doc["meshes"]) {
      if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
      for (auto& p : mesh["primitives"]) {
        if (!p.is_object() || !p.contains("extensions") || !p["extensions"].is_object()) continue;
        const auto& ext = p["extensions"];
        if (!ext.contains("KHR_draco_mesh_compression")) continue;
        const auto& d = ext["KHR_draco_mesh_compression"];
        if (!d.is_object() || !d.contains("bufferView") || !d["bufferView"].is_number_unsigned()) continue;
        if (!p.contains("indices") || !p["indices"].is_number_unsigned()) continue;
        const size_t ia = p["indices"].get<size_t>();
        if (ia >= accessors.size() || !accessors[ia].is_object() || accessors[ia].contains("bufferView")) continue;
        accessors[ia]["bufferView"] = d["bufferView"];
        changed = true;
      }
    }
  }
  return changed ? doc.dump() : std::string();
}

}  // namespace odraz::scene::detail

#endif  // ODRAZ_WITH_MESHOPT || ODRAZ_WITH_DRACO
