// scene/gltf_internal.h: shared by the gltf_*.cpp files of scene/ only (it
// includes tinygltf, which nothing outside scene/ may see).
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "common/error.h"
#include "scene/gltf_loader.h"
#include "scene/scene.h"

namespace odraz::scene::detail {

// Everything one load needs: the parsed model, the scene being filled and the
// maps from glTF indices to scene indices (meshes, materials and images are
// converted once, when first used, so a mesh used by several nodes becomes
// one scene::Mesh with several Instances).
struct LoadContext {
  std::string path;        // the file, as the user named it (for messages)
  std::string base_dir;    // its folder, absolute (empty: loaded from memory with no base folder)
  const tinygltf::Model* model = nullptr;
  Scene* scene = nullptr;
  std::map<int, int> mesh_map, material_map, image_map;
  std::set<std::string> warned;
  std::vector<std::string> allowed_dirs;  // canonical (LoadOptions::allowed_dirs + own folder); empty: no check
  LoadLimits limits;
  LightUnits light_units = LightUnits::Photometric;
  int variant = -1;  // KHR_materials_variants index (Scene::variant)
  size_t decoded_bytes = 0;  // charged so far (see charge)

  // Throws InputError "<path>: <element>: <what>".
  [[noreturn]] void fail(const std::string& element, const std::string& what) const;
  // Guard: counts `bytes` about to be allocated for `element` against
  // limits.decoded_bytes and throws InputError, before the allocation, when the
  // total would exceed it.
  void charge(size_t bytes, const std::string& element);
  // Adds a warning to the scene once per distinct text.
  void warn(const std::string& what);
};

// "mesh 2 \"wheel\"", "material 0", ... : how messages name an element.
std::string element_name(const char* kind, int index, const std::string& name);

// ---- accessors (gltf_geometry.cpp) -------------------------------------------
// An accessor read into floats, `components` per element, with
// normalisation and sparse substitution applied, after checking that every
// byte it touches lies inside its buffer view and buffer.
struct FloatArray {
  std::vector<float> values;
  int components = 0;
  size_t count = 0;
};
FloatArray read_float_accessor(LoadContext& ctx, int accessor, const std::string& role);
std::vector<uint32_t> read_index_accessor(LoadContext& ctx, int accessor, const std::string& role);
// The bytes [offset, offset + length) of a buffer view, checked.
struct ByteRange {
  const unsigned char* data = nullptr;
  size_t size = 0;
};
ByteRange buffer_view_bytes(LoadContext& ctx, int buffer_view, const std::string& role);
// Guard: an index accessor's buffer view must have no byteStride (glTF 2.0;
// the validator's BUFFER_VIEW_INVALID_BYTE_STRIDE); fails naming `elem`.
void check_index_view_stride(const LoadContext& ctx, const tinygltf::Accessor& a, const std::string& elem);

// Returns the scene mesh index for glTF mesh `mesh` (converting it once).
int convert_mesh(LoadContext& ctx, int mesh);

// ---- compressed data (gltf_compressed_json.cpp, gltf_meshopt.cpp, gltf_draco.cpp, gltf_webp.cpp)
// Each is compiled only when its library is (ODRAZ_WITH_MESHOPT, _DRACO,
// _WEBP in CMakeLists.txt); supported_required_extensions() lists those built.
#if ODRAZ_WITH_MESHOPT || ODRAZ_WITH_DRACO
// The glTF JSON `json` edited so that tinygltf accepts what it would refuse
// in compressed files (gltf_compressed_json.cpp): meshopt placeholder buffers
// (their indices added to *placeholders) and Draco indices accessors without
// a buffer view. Returns the edited JSON, or empty when nothing was changed.
std::string patch_compressed_json(const std::string& json, bool glb, std::vector<int>* placeholders);
#endif
#if ODRAZ_WITH_MESHOPT
// Decodes every buffer view with EXT_meshopt_compression into a new buffer
// the view then names; no other view may name a placeholder.
void decode_meshopt(LoadContext& ctx, tinygltf::Model& m, const std::vector<int>& placeholders);
#endif
#if ODRAZ_WITH_DRACO
// Decodes every primitive with KHR_draco_mesh_compression: its accessors
// then name new buffer views over the decoded values and indices.
void decode_draco(LoadContext& ctx, tinygltf::Model& m);
#endif
#if ODRAZ_WITH_WEBP
// A WebP file (RIFF "WEBP" header)?
bool is_webp(const unsigned char* b, size_t n);
// The size its header declares; false when unreadable.
bool webp_size(const unsigned char* b, size_t n, uint64_t* w, uint64_t* h);
// Decoded to 8-bit RGBA, top row first; false when corrupt.
bool decode_webp(const unsigned char* b, size_t n, int* w, int* h, std::vector<unsigned char>* rgba);
// The bytes of a "data:image/webp;base64," URI (tinygltf 2.7 leaves those
// undecoded); false for another URI or bad base64.
bool webp_data_uri(const std::string& uri, std::vector<unsigned char>* out);
#endif

// ---- materials (gltf_materials.cpp) --------------------------------------------
// Returns the scene material index for glTF material `material`.
int convert_material(LoadContext& ctx, int material);

// ---- JSON values of extensions -------------------------------------------------
// Reading numbers out of tinygltf::Value objects with range checks; `what`
// names the field in messages ("KHR_materials_ior.ior").
struct ValueReader {
  LoadContext& ctx;
  std::string element;  // e.g. "material 3 \"glass\""
  double number(const tinygltf::Value& obj, const char* key, double fallback, const std::string& what,
                double lo = -kFloatMax, double hi = kFloatMax) const;
  std::vector<double> numbers(const tinygltf::Value& obj, const char* key, std::vector<double> fallback,
                              size_t n, const std::string& what, double lo = -kFloatMax,
                              double hi = kFloatMax) const;
  std::string string(const tinygltf::Value& obj, const char* key, const std::string& fallback,
                     const std::string& what) const;
};

// ---- diagnosis of refused files (gltf_diagnose.cpp) ---------------------------
// A .glb container checked chunk by chunk (glTF 2.0 "Binary glTF Layout"):
// problem is empty when it is well formed; json and bin are its chunks
// (bin.data null without one); unknown_second: the chunk after the JSON one
// has an unknown type (to be ignored, which tinygltf 2.7 does not do).
struct GlbLayout {
  std::string problem;
  ByteRange json, bin;
  bool unknown_second = false;
};
GlbLayout check_glb(const unsigned char* bytes, size_t size, bool magic);
// The first problem of a glTF JSON document that tinygltf refused, in plain
// words naming the element ("skin 0: the required property \"joints\" is
// missing"), from the glTF 2.0 schema's required properties and the buffer
// URI rule; empty when none is found.
std::string diagnose_json(const std::string& text, bool glb);
// nlohmann::json's exception text (tinygltf's err) as one plain sentence.
std::string tidy_json_exception(const std::string& raw, const std::string& text);

// Why a URI naming a file is refused in a scene loaded from memory with no
// base folder (load_gltf_from_memory).
inline constexpr const char* kNoBaseFolder =
    "the scene was loaded from memory without a base folder, so it cannot name files (use data: URIs, a .glb's "
    "own buffer, or give a base folder)";

// Checks a resource URI string (after percent-decoding) against the rules of
// LoadOptions: returns an empty string when it is acceptable, else the reason.
std::string uri_violation(const std::string& decoded_uri);

// A data file named by an extension (e.g. a measured BRDF): `uri` relative
// to the glTF file's folder under the same rules as buffer URIs (no "..",
// no absolute path or scheme, inside the allowed folders), and an existing
// regular file. Returns its absolute, normalised path; fails naming `elem`.
std::string resolve_data_file(LoadContext& ctx, const std::string& elem, const std::string& what,
                              const std::string& uri);

// Bytes of one component of a glTF accessor componentType (0 for others).
inline size_t component_size(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;  // INT and DOUBLE are not glTF 2.0 component types
  }
}

}  // namespace odraz::scene::detail
