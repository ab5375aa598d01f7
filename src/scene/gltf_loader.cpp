// scene/gltf_loader.cpp: reading the file with tinygltf, the rules for
// resource URIs, the node hierarchy, cameras, punctual lights and the
// ODRAZ_environment extension. Geometry is in gltf_geometry.cpp, materials
// and images in gltf_materials.cpp.
#include "scene/gltf_loader.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <new>
#include <regex>
#include <sstream>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "scene/gltf_internal.h"

namespace odraz::scene {

namespace fs = std::filesystem;

// ============================================================================
// detail: shared helpers
// ============================================================================
namespace detail {

void LoadContext::fail(const std::string& element, const std::string& what) const {
  throw InputError(path + ": " + element + ": " + what);
}

void LoadContext::charge(size_t bytes, const std::string& element) {
  if (decoded_bytes > limits.decoded_bytes || bytes > limits.decoded_bytes - decoded_bytes)
    fail(element, "decoding it would take the scene's decoded data past the limit of " +
                      std::to_string(limits.decoded_bytes) + " bytes (" + std::to_string(decoded_bytes) +
                      " so far, " + std::to_string(bytes) + " more)");
  decoded_bytes += bytes;
}

void LoadContext::warn(const std::string& what) {
  if (warned.insert(what).second) scene->warnings.push_back(what);
}

std::string element_name(const char* kind, int index, const std::string& name) {
  std::string s = std::string(kind) + " " + std::to_string(index);
  if (!name.empty()) s += " \"" + name + "\"";
  return s;
}

std::string uri_violation(const std::string& uri) {
  if (uri.empty()) return "the URI is missing or empty (only the first buffer of a .glb may omit it)";
  // A scheme is letters/digits/+-. before the first ':' (RFC 3986), and must
  // come before any '/'.
  const size_t colon = uri.find(':');
  const size_t slash = uri.find_first_of("/\\");
  if (colon != std::string::npos && (slash == std::string::npos || colon < slash)) {
    const std::string scheme = uri.substr(0, colon);
    const bool is_scheme = !scheme.empty() && std::isalpha(static_cast<unsigned char>(scheme[0])) &&
                           std::all_of(scheme.begin(), scheme.end(), [](char c) {
                             return std::isalnum(static_cast<unsigned char>(c)) || c == '+' || c == '-' ||
                                    c == '.';
                           });
    if (is_scheme) {
      if (scheme.size() == 1) return "absolute paths (\"" + scheme + ":\") are not allowed";
      std::string lower = scheme;
      std::transform(lower.begin(), lower.end(), lower.begin(),
                     [](unsigned char c) { return char(std::tolower(c)); });
      if (lower == "data")
        return "a data: URI must be base64 with a media type tinygltf reads (application/octet-stream, "
               "application/gltf-buffer, image/png, image/jpeg, image/bmp, image/gif)";
      return "the scheme \"" + scheme + ":\" is not supported (only relative paths and data: URIs)";
    }
  }
  if (uri[0] == '/' || uri[0] == '\\') return "absolute paths are not allowed";
  // Any ".." segment could climb out of the glTF file's folder.
  size_t start = 0;
  while (start <= uri.size()) {
    const size_t end = uri.find_first_of("/\\", start);
    const std::string seg = uri.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (seg == "..") return "\"..\" segments are not allowed (resources must lie in the glTF file's folder or below)";
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return {};
}

// ---- ValueReader ------------------------------------------------------------
double ValueReader::number(const tinygltf::Value& obj, const char* key, double fallback, const std::string& what,
                           double lo, double hi) const {
  if (!obj.IsObject() || !obj.Has(key)) return fallback;
  const tinygltf::Value& v = obj.Get(key);
  if (!v.IsNumber()) ctx.fail(element, what + " must be a number");
  const double x = v.GetNumberAsDouble();
  // Guard: JSON cannot hold NaN, but 1e400 parses as infinity.
  if (!std::isfinite(x) || x < lo || x > hi) {
    std::ostringstream os;
    os << what << " = " << x << " is outside [" << lo << ", " << hi << "]";
    ctx.fail(element, os.str());
  }
  return x;
}

std::vector<double> ValueReader::numbers(const tinygltf::Value& obj, const char* key, std::vector<double> fallback,
                                         size_t n, const std::string& what, double lo, double hi) const {
  if (!obj.IsObject() || !obj.Has(key)) return fallback;
  const tinygltf::Value& v = obj.Get(key);
  if (!v.IsArray() || v.ArrayLen() != n)
    ctx.fail(element, what + " must be an array of " + std::to_string(n) + " numbers");
  std::vector<double> out(n);
  for (size_t i = 0; i < n; ++i) {
    const tinygltf::Value& e = v.Get(int(i));
    if (!e.IsNumber()) ctx.fail(element, what + " must be an array of " + std::to_string(n) + " numbers");
    out[i] = e.GetNumberAsDouble();
    if (!std::isfinite(out[i]) || out[i] < lo || out[i] > hi) {
      std::ostringstream os;
      os << what << "[" << i << "] = " << out[i] << " is outside [" << lo << ", " << hi << "]";
      ctx.fail(element, os.str());
    }
  }
  return out;
}

std::string ValueReader::string(const tinygltf::Value& obj, const char* key, const std::string& fallback,
                                const std::string& what) const {
  if (!obj.IsObject() || !obj.Has(key)) return fallback;
  const tinygltf::Value& v = obj.Get(key);
  if (!v.IsString()) ctx.fail(element, what + " must be a string");
  return v.Get<std::string>();
}

}  // namespace detail

using detail::element_name;
using detail::LoadContext;

const std::vector<std::string>& supported_required_extensions() {
  static const std::vector<std::string> k = {
      "KHR_lights_punctual",         "KHR_materials_emissive_strength", "KHR_materials_ior",
      "KHR_materials_transmission",  "KHR_materials_volume",            "KHR_materials_specular",
      "KHR_materials_anisotropy",    "KHR_materials_dispersion",        "KHR_texture_transform",
      "EXT_mesh_gpu_instancing",     "KHR_mesh_quantization",           "KHR_materials_unlit",
      "KHR_materials_pbrSpecularGlossiness", "KHR_materials_variants",
      "KHR_materials_clearcoat",     "KHR_materials_sheen",             "KHR_materials_diffuse_transmission",
      "KHR_materials_iridescence",
  // The decoders of compressed data, where this build has their library
  // (CMakeLists.txt: ODRAZ_WITH_DRACO, _MESHOPT, _WEBP).
#if ODRAZ_WITH_DRACO
      "KHR_draco_mesh_compression",
#endif
#if ODRAZ_WITH_MESHOPT
      "EXT_meshopt_compression",
#endif
#if ODRAZ_WITH_WEBP
      "EXT_texture_webp",
#endif
  };
  return k;
}

namespace {

constexpr int kMaxNodeDepth = 256;
constexpr const char* kOwnMaterialExt = "ODRAZ_materials_bsdf";
constexpr const char* kOwnEnvExt = "ODRAZ_environment";

bool is_supported(const std::string& ext) {
  const auto& s = supported_required_extensions();
  return std::find(s.begin(), s.end(), ext) != s.end();
}

// ============================================================================
// File access for tinygltf: every resource goes through these callbacks, so
// a URI that breaks the rules is refused before anything is read.
// ============================================================================
struct FsState {
  std::string base_prefix;               // absolute folder of the glTF file, with a trailing '/'
  bool no_files = false;                 // loaded from memory with no base folder: no URI may name a file
  std::vector<fs::path> allowed;         // canonical; empty: no containment check
  std::string violation;                 // the first refused URI, with the reason
  std::string bad_data_uri;              // the first data: URI tinygltf could not decode itself
  size_t max_bytes = 0;                  // LoadLimits::resource_bytes
};

bool starts_with_data_scheme(const std::string& uri) {
  if (uri.size() < 5) return false;
  std::string head = uri.substr(0, 5);
  std::transform(head.begin(), head.end(), head.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return head == "data:";
}

// A URI for messages: data: URIs cut after their media type.
std::string short_uri(const std::string& uri) {
  if (!starts_with_data_scheme(uri) || uri.size() <= 48) return uri;
  const size_t comma = uri.find(',');
  return uri.substr(0, std::min<size_t>(comma == std::string::npos ? 40 : comma + 1, 48)) + "...";
}

bool path_inside(const fs::path& p, const fs::path& dir) {
  auto pi = p.begin();
  for (auto di = dir.begin(); di != dir.end(); ++di, ++pi) {
    if (di->empty()) continue;  // trailing separator
    if (pi == p.end() || *pi != *di) return false;
  }
  return true;
}

// Returns true when `abs` (tinygltf's join of the glTF folder and the decoded
// URI) may be read.
bool resource_allowed(FsState* st, const std::string& abs) {
  // Guard: tinygltf also tries "./<uri>" (the working directory) when a file
  // is missing beside the glTF file; never look there.
  if (abs.rfind(st->base_prefix, 0) != 0) return false;
  const std::string uri = abs.substr(st->base_prefix.size());
  // tinygltf decodes base64 data: URIs of a few media types itself and takes
  // any other data: URI for a file name: never a file; remembered for the
  // message in case it was a buffer (an image's is reported when used).
  if (starts_with_data_scheme(uri)) {
    if (st->bad_data_uri.empty())
      st->bad_data_uri = "URI \"" + short_uri(uri) + "\": " + detail::uri_violation(uri);
    return false;
  }
  if (const std::string why = detail::uri_violation(uri); !why.empty()) {
    if (st->violation.empty()) st->violation = "URI \"" + uri + "\": " + why;
    return false;
  }
  if (st->no_files) {
    if (st->violation.empty()) st->violation = "URI \"" + uri + "\": " + detail::kNoBaseFolder;
    return false;
  }
  if (!st->allowed.empty()) {
    std::error_code ec;
    const fs::path real = fs::canonical(abs, ec);
    if (ec) return false;  // missing: reported as such by the caller
    const bool ok = std::any_of(st->allowed.begin(), st->allowed.end(),
                                [&](const fs::path& d) { return path_inside(real, d); });
    if (!ok) {
      if (st->violation.empty())
        st->violation = "URI \"" + uri + "\" resolves to " + real.string() + ", outside the allowed folders";
      return false;
    }
  }
  return true;
}

bool fs_file_exists(const std::string& abs, void* user) {
  auto* st = static_cast<FsState*>(user);
  if (!resource_allowed(st, abs)) return false;
  std::error_code ec;
  return fs::is_regular_file(abs, ec);
}

std::string fs_expand(const std::string& p, void*) { return p; }  // no ~ or $VAR expansion

bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& abs, void* user) {
  auto* st = static_cast<FsState*>(user);
  if (!resource_allowed(st, abs)) {
    if (err) *err = "refused";
    return false;
  }
  std::ifstream f(abs, std::ios::binary);
  if (!f) {
    if (err) *err = "cannot open";
    return false;
  }
  f.seekg(0, std::ios::end);
  const std::streamoff n = f.tellg();
  f.seekg(0, std::ios::beg);
  if (n < 0) {
    if (err) *err = "cannot read";
    return false;
  }
  // Guard: a URI may name any file of the folder, however large: refused
  // before its bytes are allocated.
  if (uint64_t(n) > uint64_t(st->max_bytes)) {
    if (st->violation.empty())
      st->violation = "URI \"" + abs.substr(st->base_prefix.size()) + "\": the file holds " + std::to_string(n) +
                      " bytes, more than the limit of " + std::to_string(st->max_bytes) + " bytes";
    if (err) *err = "too large";
    return false;
  }
  out->resize(size_t(n));
  if (n > 0 && !f.read(reinterpret_cast<char*>(out->data()), n)) {
    if (err) *err = "read error";
    return false;
  }
  return true;
}

bool fs_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err = "odraz never writes through tinygltf";
  return false;
}

// Images: tinygltf hands us the encoded bytes of images given by URI (file or
// data:) and we keep them undecoded; images stored in a buffer view are left
// alone (tinygltf does not check the view against its buffer) and read later
// from a checked byte range. Only images a material of the scene uses are
// decoded (gltf_materials.cpp).
bool keep_encoded_image(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                        const unsigned char* bytes, int size, void*) {
  if (image->bufferView >= 0) return true;
  if (bytes && size > 0) image->image.assign(bytes, bytes + size);
  image->as_is = true;
  return true;
}

// Long base64 payloads of data: URIs cut to "data:<type>;base64,...", by a
// linear scan. Guard: not std::regex, whose libstdc++ matcher recurses once
// per character and overflowed the stack on a 4 MB URI (found by a test of
// docs/robustness.md).
std::string shorten_data_uris(const std::string& s) {
  auto is_b64 = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '+' || c == '/' || c == '=';
  };
  std::string out;
  size_t i = 0;
  while (i < s.size()) {
    const size_t d = s.find("data:", i);
    if (d == std::string::npos) break;
    const size_t b = s.find(";base64,", d);
    // The media type between: short, no separators.
    const bool is_uri = b != std::string::npos && b - d <= 64 &&
                        s.find_first_of(" \t\n,;", d + 5) >= b;
    if (!is_uri) {
      out.append(s, i, d + 5 - i);
      i = d + 5;
      continue;
    }
    size_t e = b + 8;
    while (e < s.size() && is_b64(s[e])) ++e;
    out.append(s, i, b + 8 - i);
    if (e - (b + 8) >= 12) out += "...";
    else out.append(s, b + 8, e - (b + 8));
    i = e;
  }
  out.append(s, std::min(i, s.size()), std::string::npos);
  return out;
}

// tinygltf's messages, made readable: one line, long data: URIs shortened,
// each line at most 400 characters (which also bounds the regexes' work).
std::string tidy_tinygltf_message(const std::string& raw) {
  static const std::regex decode_fail(R"(Failed to decode 'uri' : (\S+) in Buffer)");
  static const std::regex not_found(R"(File not found : (.*))");
  static const std::regex image_uri(R"(Failed to decode 'uri' for image\[(\d+)\] name = \[.*\])");
  static const std::regex mismatch(R"(File size mismatch : (.*), requestedBytes (\d+), but got (\d+))");
  static const std::regex image_view(R"re(image\[(\d+)\] bufferView "(\d+)" not found in the scene\.?)re");
  static const std::regex both(R"(Only one of `bufferView` or `uri` should be defined, but both are defined for image\[(\d+)\].*)");
  static const std::regex indices_view(R"(accessor\[(\d+)\] invalid bufferView)");
  static const std::regex indices_oob(R"(primitive indices accessor out of bounds)");
  std::string out;
  std::vector<std::string> seen;
  std::istringstream in(shorten_data_uris(raw));
  for (std::string line; std::getline(in, line);) {
    if (line.size() > 400) line = line.substr(0, 400) + "...";
    line = std::regex_replace(line, decode_fail,
                              "a buffer's data: URI $1 is not valid base64 or its decoded size differs from its "
                              "byteLength");
    line = std::regex_replace(line, image_uri,
                              "image $1: its data: URI is not base64 of a media type tinygltf reads (image/png, "
                              "image/jpeg, image/bmp, image/gif)");
    line = std::regex_replace(line, not_found, "buffer file \"$1\" not found beside the glTF file");
    line = std::regex_replace(line, mismatch, "buffer file $1 holds $3 bytes but the buffer declares byteLength $2");
    line = std::regex_replace(line, image_view, "image $1: buffer view $2 does not exist");
    line = std::regex_replace(line, both, "image $1: it has both a \"uri\" and a \"bufferView\" (glTF allows one of them)");
    line = std::regex_replace(line, indices_view,
                              "accessor $1 (the indices of a primitive): it has no buffer view, or one that does not "
                              "exist (indices must be stored in one)");
    line = std::regex_replace(line, indices_oob, "a primitive's indices accessor does not exist");
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
    if (line.empty()) continue;
    // Each sentence once: tinygltf may report one problem in several places.
    if (std::find(seen.begin(), seen.end(), line) != seen.end()) continue;
    seen.push_back(line);
    if (!out.empty()) out += "; ";
    out += line;
  }
  return out.empty() ? std::string("unknown error") : out;
}

std::string percent_decode(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out += char(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

// `noun`: "the file", or "the scene data" for a scene in memory.
void check_main_size(const std::string& path, const std::string& noun, uint64_t n, size_t max_bytes) {
  if (n == 0) throw InputError(path + ": " + noun + " is empty");
  // tinygltf takes the size as an unsigned int (and GLB is limited to 4 GiB).
  if (n >= uint64_t(std::numeric_limits<unsigned int>::max()))
    throw InputError(path + ": " + noun + " is larger than 4 GiB, which glTF/GLB cannot be");
  // Guard: the same limit as for the files its URIs name, before allocating.
  if (n > uint64_t(max_bytes))
    throw InputError(path + ": " + noun + " holds " + std::to_string(n) + " bytes, more than the limit of " +
                     std::to_string(max_bytes) + " bytes");
}

std::vector<unsigned char> read_main_file(const std::string& path, size_t max_bytes) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path + ": no such file");
  if (!fs::is_regular_file(path, ec)) throw InputError(path + ": not a regular file");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open the file for reading");
  f.seekg(0, std::ios::end);
  const std::streamoff n = f.tellg();
  f.seekg(0, std::ios::beg);
  if (n < 0) throw InputError(path + ": cannot read the file");
  check_main_size(path, "the file", uint64_t(n), max_bytes);
  std::vector<unsigned char> data(static_cast<size_t>(n));
  if (!f.read(reinterpret_cast<char*>(data.data()), n)) throw InputError(path + ": read error");
  return data;
}

// Guard: tinygltf converts JSON to its values recursively, so a deeply
// nested document ([[[[...]]]] in "extras") would exhaust the stack. glTF
// needs a handful of levels; more than kMaxJsonDepth is refused before
// parsing. Brackets inside strings do not count.
constexpr int kMaxJsonDepth = 128;

int json_depth(const unsigned char* p, size_t n) {
  int depth = 0, max_depth = 0;
  bool in_string = false, escaped = false;
  for (size_t i = 0; i < n; ++i) {
    const unsigned char c = p[i];
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '{' || c == '[') {
      max_depth = std::max(max_depth, ++depth);
    } else if (c == '}' || c == ']') {
      --depth;
    }
  }
  return max_depth;
}

// Why a required extension odraz lacks cannot be read and what to do, after
// "is required by the file but": the decoders of compressed data are not
// built in (re-export without the compression), others are just unsupported.
std::string unsupported_advice(const std::string& e) {
  // Built without their library (a CMake option OFF), these name it.
  if (e == "KHR_draco_mesh_compression")
    return "this odraz was built without Draco (ODRAZ_WITH_DRACO, libdraco-dev): rebuild with it, or re-export "
           "without mesh compression (Blender: glTF export, Data > Compression off)";
  if (e == "EXT_meshopt_compression")
    return "this odraz was built without meshoptimizer (ODRAZ_WITH_MESHOPT, libmeshoptimizer-dev): rebuild with it, "
           "or re-export without it (gltfpack without -c)";
  if (e == "EXT_texture_webp")
    return "this odraz was built without libwebp (ODRAZ_WITH_WEBP, libwebp-dev): rebuild with it, or convert the "
           "textures (`gltf-transform png IN OUT`)";
  // Debian 12 packages no KTX2/Basis Universal transcoder.
  if (e == "KHR_texture_basisu")
    return "odraz cannot decode KTX2/Basis Universal textures (Debian has no transcoder): re-export with PNG/JPEG "
           "ones, or unpack them with `basisu -unpack FILE.ktx2`";
  return "odraz does not support it (`odraz info --extensions` lists those it does)";
}

void check_required_extensions(const LoadContext& ctx, const tinygltf::Model& m) {
  for (const std::string& e : m.extensionsRequired) {
    if (e.rfind("ODRAZ_", 0) == 0)
      ctx.fail("extensionsRequired",
               "the project extension \"" + e +
                   "\" must not be required (it is optional by design, so other viewers still show the "
                   "core glTF material); move it to extensionsUsed only");
    if (!is_supported(e))
      ctx.fail("extensionsRequired", "extension \"" + e + "\" is required by the file, but " + unsupported_advice(e));
  }
}

// KHR_materials_variants on the root: {"variants": [{"name": "..."}, ...]};
// sets Scene::variants and, for `wanted` (a name; empty: none), the index
// the primitives' mappings are looked up with (gltf_geometry.cpp).
void read_variants(LoadContext& ctx, const tinygltf::Model& m, const std::string& wanted) {
  const std::string elem = "the root object's extension KHR_materials_variants";
  if (auto it = m.extensions.find("KHR_materials_variants"); it != m.extensions.end()) {
    const tinygltf::Value& v = it->second;
    if (!v.IsObject() || !v.Has("variants") || !v.Get("variants").IsArray())
      ctx.fail(elem, "needs \"variants\": a non-empty array of {\"name\": ...}");
    const tinygltf::Value& a = v.Get("variants");
    for (size_t i = 0; i < a.ArrayLen(); ++i) {
      const tinygltf::Value& e = a.Get(int(i));
      if (!e.IsObject() || !e.Has("name") || !e.Get("name").IsString())
        ctx.fail(elem, "variant " + std::to_string(i) + " needs a string \"name\"");
      ctx.scene->variants.push_back(e.Get("name").Get<std::string>());
    }
  }
  if (wanted.empty()) return;
  const auto& names = ctx.scene->variants;
  const auto found = std::find(names.begin(), names.end(), wanted);
  if (found == names.end()) {
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "" : ", ") + ("\"" + n + "\"");
    throw InputError(ctx.path + ": --variant \"" + wanted + "\": " +
                     (names.empty() ? std::string("the file defines no KHR_materials_variants")
                                    : "no such variant (the file has " + list + ")"));
  }
  ctx.variant = int(found - names.begin());
  ctx.scene->variant = ctx.variant;
}

// ============================================================================
// Every index in the file resolves (docs/robustness.md)
// ============================================================================
// The validator calls an index that names nothing UNRESOLVED_REFERENCE (an
// error): such a file is refused even where the render would not follow the
// index (an unused mesh, an animation, a skin), so a broken file never
// renders "fine" by accident. Buffer views must lie inside their buffers, and
// accessors inside their buffer views (ACCESSOR_TOTAL_OFFSET_OUT_OF_BOUNDS,
// BUFFER_VIEW_TOO_LONG); the node graph must be a forest (NODE_LOOP,
// NODE_PARENT_OVERRIDE), reachable from a scene or not.
void check_references(const LoadContext& ctx, const tinygltf::Model& m) {
  auto check = [&](int index, size_t count, const char* kind, const std::string& elem, bool optional = true) {
    if ((optional && index == -1) || (index >= 0 && size_t(index) < count)) return;
    ctx.fail(elem, std::string(kind) + " " + std::to_string(index) + " does not exist (the file has " +
                       std::to_string(count) + ")");
  };
  for (size_t i = 0; i < m.bufferViews.size(); ++i) {
    const auto& v = m.bufferViews[i];
    const std::string e = element_name("buffer view", int(i), v.name);
    check(v.buffer, m.buffers.size(), "buffer", e, false);
    if (v.byteStride != 0 && (v.byteStride < 4 || v.byteStride > 252 || v.byteStride > v.byteLength))
      ctx.fail(e, "byteStride " + std::to_string(v.byteStride) + " is outside [4, min(252, byteLength " +
                      std::to_string(v.byteLength) + ")]");
    const size_t size = m.buffers[size_t(v.buffer)].data.size();
    if (v.byteOffset > size || v.byteLength > size - v.byteOffset)
      ctx.fail(e, "byteOffset " + std::to_string(v.byteOffset) + " + byteLength " + std::to_string(v.byteLength) +
                      " exceeds buffer " + std::to_string(v.buffer) + " (" + std::to_string(size) + " bytes)");
  }
  for (size_t i = 0; i < m.accessors.size(); ++i) {
    const auto& a = m.accessors[i];
    const std::string e = element_name("accessor", int(i), a.name);
    check(a.bufferView, m.bufferViews.size(), "buffer view", e);
    if (a.sparse.isSparse) {
      check(a.sparse.indices.bufferView, m.bufferViews.size(), "buffer view (sparse.indices)", e, false);
      check(a.sparse.values.bufferView, m.bufferViews.size(), "buffer view (sparse.values)", e, false);
    }
    const int csize = tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType));
    const int ncomp = tinygltf::GetNumComponentsInType(uint32_t(a.type));
    if (a.bufferView < 0 || csize <= 0 || ncomp <= 0 || a.count == 0) continue;  // the attribute readers say more
    const auto& v = m.bufferViews[size_t(a.bufferView)];
    const size_t elem = size_t(csize) * size_t(ncomp);
    const size_t stride = v.byteStride ? v.byteStride : elem;
    // Guard: count < 2^32 and stride small keep this exact in 64 bits.
    if (a.count > 0xFFFFFFFFull || stride > 4096 || a.byteOffset > v.byteLength ||
        (a.count - 1) * stride + elem > v.byteLength - a.byteOffset)
      ctx.fail(e, "byteOffset " + std::to_string(a.byteOffset) + " + count " + std::to_string(a.count) + " x stride " +
                      std::to_string(stride) + " overflows buffer view " + std::to_string(a.bufferView) + " (" +
                      std::to_string(v.byteLength) + " bytes)");
  }
  for (size_t i = 0; i < m.images.size(); ++i)
    check(m.images[i].bufferView, m.bufferViews.size(), "buffer view", element_name("image", int(i), m.images[i].name));
  for (size_t i = 0; i < m.textures.size(); ++i) {
    const std::string e = element_name("texture", int(i), m.textures[i].name);
    check(m.textures[i].source, m.images.size(), "image", e);
    check(m.textures[i].sampler, m.samplers.size(), "sampler", e);
  }
  for (size_t i = 0; i < m.materials.size(); ++i) {
    const auto& mt = m.materials[i];
    const std::string e = element_name("material", int(i), mt.name);
    for (int t : {mt.pbrMetallicRoughness.baseColorTexture.index, mt.pbrMetallicRoughness.metallicRoughnessTexture.index,
                  mt.normalTexture.index, mt.occlusionTexture.index, mt.emissiveTexture.index})
      check(t, m.textures.size(), "texture", e);
  }
  for (size_t i = 0; i < m.meshes.size(); ++i) {
    const auto& mesh = m.meshes[i];
    for (size_t k = 0; k < mesh.primitives.size(); ++k) {
      const auto& p = mesh.primitives[k];
      const std::string e = element_name("mesh", int(i), mesh.name) + " primitive " + std::to_string(k);
      for (const auto& [name, acc] : p.attributes) check(acc, m.accessors.size(), ("accessor (" + name + ")").c_str(), e, false);
      for (const auto& target : p.targets)
        for (const auto& [name, acc] : target) check(acc, m.accessors.size(), ("accessor (morph " + name + ")").c_str(), e, false);
      check(p.indices, m.accessors.size(), "accessor (indices)", e);
      if (p.indices >= 0)
        detail::check_index_view_stride(ctx, m.accessors[size_t(p.indices)],
                                        element_name("accessor", p.indices, m.accessors[size_t(p.indices)].name) +
                                            " (indices of " + e + ")");
      check(p.material, m.materials.size(), "material", e);
    }
  }
  std::vector<int> parent(m.nodes.size(), -1);
  for (size_t i = 0; i < m.nodes.size(); ++i) {
    const auto& n = m.nodes[i];
    const std::string e = element_name("node", int(i), n.name);
    check(n.mesh, m.meshes.size(), "mesh", e);
    check(n.camera, m.cameras.size(), "camera", e);
    check(n.skin, m.skins.size(), "skin", e);
    for (int c : n.children) {
      check(c, m.nodes.size(), "child node", e, false);
      if (parent[size_t(c)] >= 0)
        ctx.fail(element_name("node", c, m.nodes[size_t(c)].name),
                 "has two parents (nodes " + std::to_string(parent[size_t(c)]) + " and " + std::to_string(i) + ")");
      parent[size_t(c)] = int(i);
    }
  }
  // One parent each: a cycle is a chain of parents that comes back. Guard:
  // each walk stops after kMaxNodeDepth steps (the traversal's own depth
  // limit), so a long chain costs O(256 n), not O(n^2).
  for (size_t i = 0; i < m.nodes.size(); ++i) {
    int steps = 0;
    for (int p = parent[i]; p >= 0; p = parent[size_t(p)]) {
      if (size_t(p) == i)
        ctx.fail(element_name("node", int(i), m.nodes[i].name), "is its own ancestor (the node hierarchy has a cycle)");
      if (++steps > kMaxNodeDepth)
        ctx.fail(element_name("node", int(i), m.nodes[i].name),
                 "the node hierarchy is deeper than " + std::to_string(kMaxNodeDepth) + " levels");
    }
  }
  for (size_t i = 0; i < m.scenes.size(); ++i)
    for (int r : m.scenes[i].nodes) check(r, m.nodes.size(), "node", element_name("scene", int(i), m.scenes[i].name), false);
  for (size_t i = 0; i < m.skins.size(); ++i) {
    const auto& sk = m.skins[i];
    const std::string e = element_name("skin", int(i), sk.name);
    check(sk.inverseBindMatrices, m.accessors.size(), "accessor (inverseBindMatrices)", e);
    check(sk.skeleton, m.nodes.size(), "node (skeleton)", e);
    for (int j : sk.joints) check(j, m.nodes.size(), "node (joint)", e, false);
  }
  for (size_t i = 0; i < m.animations.size(); ++i) {
    const auto& an = m.animations[i];
    const std::string e = element_name("animation", int(i), an.name);
    for (const auto& sm : an.samplers) {
      check(sm.input, m.accessors.size(), "accessor (sampler input)", e, false);
      check(sm.output, m.accessors.size(), "accessor (sampler output)", e, false);
    }
    for (const auto& ch : an.channels) {
      check(ch.sampler, an.samplers.size(), "sampler", e, false);
      check(ch.target_node, m.nodes.size(), "node (channel target)", e);
    }
  }
}

// ============================================================================
// Transforms
// ============================================================================
bool is_finite(const Mat4& m) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(m[c][r])) return false;
  return true;
}

Mat4 local_transform(const LoadContext& ctx, const tinygltf::Node& n, const std::string& elem) {
  auto check_size = [&](const std::vector<double>& v, size_t want, const char* what) {
    if (!v.empty() && v.size() != want)
      ctx.fail(elem, std::string(what) + " must have " + std::to_string(want) + " numbers (got " +
                         std::to_string(v.size()) + ")");
  };
  check_size(n.matrix, 16, "matrix");
  check_size(n.translation, 3, "translation");
  check_size(n.rotation, 4, "rotation");
  check_size(n.scale, 3, "scale");
  if (!n.matrix.empty()) {
    // glTF matrices are column-major, as glm's.
    Mat4 m(1.0f);
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m[c][r] = float(n.matrix[size_t(c * 4 + r)]);
    return m;
  }
  // TRS: M = T * R * S.
  Mat4 m(1.0f);
  if (!n.translation.empty())
    m = glm::translate(m, Vec3(float(n.translation[0]), float(n.translation[1]), float(n.translation[2])));
  if (!n.rotation.empty()) {
    // glTF stores (x, y, z, w); glm::quat's constructor takes (w, x, y, z).
    glm::dquat q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
    const double len = glm::length(q);
    // Guard: a zero quaternion has no rotation to normalise to.
    if (!(len > 1e-12) || !std::isfinite(len)) ctx.fail(elem, "rotation quaternion has zero or non-finite length");
    q /= len;  // exporters write slightly non-unit quaternions
    m = m * Mat4(glm::mat4_cast(glm::quat(float(q.w), float(q.x), float(q.y), float(q.z))));
  }
  if (!n.scale.empty()) m = glm::scale(m, Vec3(float(n.scale[0]), float(n.scale[1]), float(n.scale[2])));
  return m;
}

// A camera frame from a node's world matrix: rotation only (scale and shear
// removed by Gram-Schmidt, keeping the viewing direction -z and then +y).
Mat4 rigid_frame(const LoadContext& ctx, const Mat4& world, const std::string& elem) {
  const Vec3 zc = Vec3(world[2]);
  const Vec3 yc = Vec3(world[1]);
  const float lz = glm::length(zc);
  if (!(lz > 0.0f)) ctx.fail(elem, "the camera's node transform is degenerate (zero scale)");
  const Vec3 z = zc / lz;
  const Vec3 y_ortho = yc - glm::dot(yc, z) * z;
  const float ly = glm::length(y_ortho);
  if (!(ly > 0.0f)) ctx.fail(elem, "the camera's node transform is degenerate (zero scale)");
  const Vec3 y = y_ortho / ly;
  const Vec3 x = glm::cross(y, z);
  Mat4 m(1.0f);
  m[0] = Vec4(x, 0.0f);
  m[1] = Vec4(y, 0.0f);
  m[2] = Vec4(z, 0.0f);
  m[3] = Vec4(Vec3(world[3]), 1.0f);
  return m;
}

// ============================================================================
// Cameras and lights
// ============================================================================
Camera convert_camera(const LoadContext& ctx, int index, const tinygltf::Node& node, const std::string& node_elem,
                      const Mat4& world) {
  const auto& cams = ctx.model->cameras;
  if (index < 0 || size_t(index) >= cams.size())
    ctx.fail(node_elem, "camera index " + std::to_string(index) + " does not exist (the file has " +
                            std::to_string(cams.size()) + " cameras)");
  const tinygltf::Camera& c = cams[size_t(index)];
  const std::string elem = element_name("camera", index, c.name);
  Camera out;
  out.name = !c.name.empty() ? c.name : !node.name.empty() ? node.name : "camera " + std::to_string(index);
  auto bad = [&](const char* what, double v) {
    std::ostringstream os;
    os << what << " = " << v;
    return os.str();
  };
  if (c.type == "perspective") {
    const auto& p = c.perspective;
    out.type = Camera::Type::Perspective;
    if (!(p.yfov > 0.0) || !(p.yfov < double(kPi)) || !std::isfinite(p.yfov))
      ctx.fail(elem, bad("perspective.yfov", p.yfov) + " must lie in (0, pi) radians");
    if (!(p.znear > 0.0) || !std::isfinite(p.znear))
      ctx.fail(elem, bad("perspective.znear", p.znear) + " must be > 0");
    if (p.aspectRatio != 0.0) {
      if (!(p.aspectRatio > 0.0) || !std::isfinite(p.aspectRatio))
        ctx.fail(elem, bad("perspective.aspectRatio", p.aspectRatio) + " must be > 0");
      out.aspect = float(p.aspectRatio);
    }
    if (p.zfar != 0.0 && !(p.zfar > p.znear)) ctx.fail(elem, bad("perspective.zfar", p.zfar) + " must exceed znear");
    out.yfov = float(p.yfov);
    out.znear = float(p.znear);
  } else if (c.type == "orthographic") {
    const auto& o = c.orthographic;
    out.type = Camera::Type::Orthographic;
    // The spec forbids zero magnifications (the projection would be singular)
    // and advises against negative ones; we refuse both.
    if (!(o.xmag > 0.0) || !std::isfinite(o.xmag)) ctx.fail(elem, bad("orthographic.xmag", o.xmag) + " must be > 0");
    if (!(o.ymag > 0.0) || !std::isfinite(o.ymag)) ctx.fail(elem, bad("orthographic.ymag", o.ymag) + " must be > 0");
    if (!(o.znear >= 0.0) || !std::isfinite(o.znear))
      ctx.fail(elem, bad("orthographic.znear", o.znear) + " must be >= 0");
    if (!(o.zfar > o.znear)) ctx.fail(elem, bad("orthographic.zfar", o.zfar) + " must exceed znear");
    out.xmag = float(o.xmag);
    out.ymag = float(o.ymag);
    out.znear = float(o.znear);
    out.aspect = float(o.xmag / o.ymag);
  } else {
    ctx.fail(elem, "type \"" + c.type + "\" is neither \"perspective\" nor \"orthographic\"");
  }
  out.camera_to_world = rigid_frame(ctx, world, node_elem);
  return out;
}

PunctualLight convert_light(const LoadContext& ctx, int index, const std::string& node_elem, const Mat4& world) {
  const auto& lights = ctx.model->lights;
  if (index < 0 || size_t(index) >= lights.size())
    ctx.fail(node_elem, "KHR_lights_punctual light " + std::to_string(index) + " does not exist (the file has " +
                            std::to_string(lights.size()) + " lights)");
  const tinygltf::Light& l = lights[size_t(index)];
  const std::string elem = "KHR_lights_punctual " + element_name("light", index, l.name);
  PunctualLight out;
  out.name = !l.name.empty() ? l.name : "light " + std::to_string(index);
  if (l.type == "point") out.type = PunctualLight::Type::Point;
  else if (l.type == "spot") out.type = PunctualLight::Type::Spot;
  else if (l.type == "directional") out.type = PunctualLight::Type::Directional;
  else ctx.fail(elem, "type \"" + l.type + "\" is not point, spot or directional");
  if (!l.color.empty()) {
    if (l.color.size() != 3) ctx.fail(elem, "color must have 3 numbers");
    for (int i = 0; i < 3; ++i) {
      if (!(l.color[size_t(i)] >= 0.0) || !std::isfinite(l.color[size_t(i)]))
        ctx.fail(elem, "color components must be finite and >= 0");
      out.color[i] = float(l.color[size_t(i)]);
    }
  }
  if (!(l.intensity >= 0.0) || !std::isfinite(l.intensity)) ctx.fail(elem, "intensity must be finite and >= 0");
  // Light units (docs/scene-format.md): KHR_lights_punctual gives candela
  // (point, spot) and lux (directional). Blender's importer ("Standard"
  // mode) makes a point or spot light of P = 4 pi cd / 683 W, whose radiant
  // intensity is P / (4 pi) W/sr, and a sun of S = lx / 683 W/m^2: both are
  //   radiometric = photometric / 683   (spots not normalised by the cone).
  // Raw keeps the number as W/sr or W/m^2.
  const double radiometric = ctx.light_units == LightUnits::Photometric ? l.intensity / kWattsToLumens : l.intensity;
  // Guard: a finite double beyond float's range would become +inf.
  if (!(radiometric <= double(std::numeric_limits<float>::max()))) {
    char num[32];
    std::snprintf(num, sizeof num, "%g", l.intensity);
    ctx.fail(elem, std::string("intensity ") + num + " is beyond the float range (" +
                       to_string(ctx.light_units) + " units)");
  }
  out.intensity = float(radiometric);
  if (!(l.range >= 0.0) || !std::isfinite(l.range)) ctx.fail(elem, "range must be > 0 (or absent for infinite)");
  out.range = float(l.range);
  if (out.type == PunctualLight::Type::Spot) {
    const double inner = l.spot.innerConeAngle, outer = l.spot.outerConeAngle;
    if (!(inner >= 0.0) || !(outer > inner) || !(outer <= double(kPiOver2) + 1e-6))
      ctx.fail(elem, "spot cone angles must satisfy 0 <= innerConeAngle < outerConeAngle <= pi/2");
    out.inner_cone = float(inner);
    out.outer_cone = float(std::min(outer, double(kPiOver2)));
  }
  // Lights sit at the node's origin and point down its local -z.
  out.position = Vec3(world * Vec4(0.0f, 0.0f, 0.0f, 1.0f));
  const Vec3 d = Vec3(world * Vec4(0.0f, 0.0f, -1.0f, 0.0f));
  if (!(glm::length(d) > 0.0f)) ctx.fail(node_elem, "the light's node transform is degenerate (zero scale)");
  out.direction = glm::normalize(d);
  return out;
}

// ============================================================================
// The node hierarchy
// ============================================================================
struct Traversal {
  LoadContext& ctx;
  std::vector<char> state;  // 0 = not seen, 1 = on the current path, 2 = done

  void visit(int node, const Mat4& parent, int depth, const std::string& referrer) {
    const auto& nodes = ctx.model->nodes;
    if (node < 0 || size_t(node) >= nodes.size())
      ctx.fail(referrer, "node index " + std::to_string(node) + " does not exist (the file has " +
                             std::to_string(nodes.size()) + " nodes)");
    const tinygltf::Node& n = nodes[size_t(node)];
    const std::string elem = element_name("node", node, n.name);
    if (state[size_t(node)] == 1)
      ctx.fail(elem, "is its own ancestor (the node hierarchy has a cycle, reached from " + referrer + ")");
    // Guard: glTF nodes form disjoint trees; a node reached twice would be
    // instanced twice, and shared children at every level multiply
    // exponentially with depth.
    if (state[size_t(node)] == 2)
      ctx.fail(elem, "is reached twice (from " + referrer +
                         "): a node may have only one parent and be listed once in the scene");
    if (depth >= kMaxNodeDepth)
      ctx.fail(elem, "the node hierarchy is deeper than " + std::to_string(kMaxNodeDepth) + " levels");
    state[size_t(node)] = 1;

    const Mat4 world = parent * local_transform(ctx, n, elem);
    if (!is_finite(world)) ctx.fail(elem, "the world transform is not finite (overflow in matrix or TRS values)");

    if (n.mesh >= 0) {
      if (size_t(n.mesh) >= ctx.model->meshes.size())
        ctx.fail(elem, "mesh index " + std::to_string(n.mesh) + " does not exist (the file has " +
                           std::to_string(ctx.model->meshes.size()) + " meshes)");
      if (n.skin >= 0)
        ctx.warn("skins are ignored: skinned meshes are drawn in their bind pose at their node's transform");
      if (!n.weights.empty() || !ctx.model->meshes[size_t(n.mesh)].weights.empty())
        ctx.warn("morph target weights are ignored: meshes are drawn in their base shape");
      const int mesh = detail::convert_mesh(ctx, n.mesh);
      const std::string name = !n.name.empty() ? n.name : "node " + std::to_string(node);
      if (ctx.scene->meshes[size_t(mesh)].primitives.empty()) {
        ctx.warn(elem + ": its mesh has no triangles and is not placed");
      } else if (auto gi = n.extensions.find("EXT_mesh_gpu_instancing"); gi != n.extensions.end()) {
        gpu_instances(gi->second, mesh, world, name, elem);
      } else {
        check_instances(1, elem);
        Instance inst;
        inst.mesh = mesh;
        inst.object_to_world = world;
        inst.node_name = name;
        ctx.scene->instances.push_back(std::move(inst));
      }
    }
    if (n.camera >= 0) ctx.scene->cameras.push_back(convert_camera(ctx, n.camera, n, elem, world));
    if (auto it = n.extensions.find("KHR_lights_punctual"); it != n.extensions.end()) {
      const tinygltf::Value& v = it->second;
      if (!v.IsObject() || !v.Has("light") || !v.Get("light").IsInt())
        ctx.fail(elem, "KHR_lights_punctual must be an object with an integer \"light\"");
      ctx.scene->lights.push_back(convert_light(ctx, v.Get("light").GetNumberAsInt(), elem, world));
    }
    for (int child : n.children) visit(child, world, depth + 1, elem);
    state[size_t(node)] = 2;
  }

  // Guard: instances are cheap but not free (a matrix and a name each).
  void check_instances(size_t more, const std::string& elem) {
    const size_t have = ctx.scene->instances.size(), limit = ctx.limits.instances;
    if (have > limit || more > limit - have)
      ctx.fail(elem, "placing " + std::to_string(more) + " more instances exceeds the limit of " +
                         std::to_string(limit) + " instances in a scene");
  }

  // EXT_mesh_gpu_instancing: the node's mesh placed once per element of its
  // TRANSLATION / ROTATION / SCALE accessors, each instance at
  // world * T * R * S (the extension's definition).
  void gpu_instances(const tinygltf::Value& ext, int mesh, const Mat4& world, const std::string& name,
                     const std::string& elem) {
    const std::string e = elem + " EXT_mesh_gpu_instancing";
    if (!ext.IsObject() || !ext.Has("attributes") || !ext.Get("attributes").IsObject())
      ctx.fail(e, "needs an \"attributes\" object");
    const tinygltf::Value& attrs = ext.Get("attributes");
    detail::FloatArray t, r, s;
    size_t count = size_t(-1);
    auto read = [&](const char* key, int comps, detail::FloatArray* out) {
      if (!attrs.Has(key)) return;
      if (!attrs.Get(key).IsInt()) ctx.fail(e, std::string(key) + " must be an accessor index");
      *out = detail::read_float_accessor(ctx, attrs.Get(key).GetNumberAsInt(), std::string(key) + " of " + e);
      if (out->components != comps)
        ctx.fail(e, std::string(key) + " must be a " + (comps == 3 ? "VEC3" : "VEC4") + " accessor");
      if (count != size_t(-1) && out->count != count) ctx.fail(e, "the attributes have different counts");
      count = out->count;
    };
    read("TRANSLATION", 3, &t);
    read("ROTATION", 4, &r);
    read("SCALE", 3, &s);
    if (count == size_t(-1) || count == 0) {
      ctx.warn(e + ": no instance attributes; the mesh is not placed");
      return;
    }
    check_instances(count, e);
    for (size_t i = 0; i < count; ++i) {
      Mat4 m(1.0f);
      if (t.count) m = glm::translate(m, Vec3(t.values[3 * i], t.values[3 * i + 1], t.values[3 * i + 2]));
      if (r.count) {
        glm::quat q(r.values[4 * i + 3], r.values[4 * i], r.values[4 * i + 1], r.values[4 * i + 2]);
        const float len = glm::length(q);
        // Guard: a zero quaternion has no rotation to normalise to.
        if (!(len > 1e-12f)) ctx.fail(e, "ROTATION " + std::to_string(i) + " has zero length");
        m = m * glm::mat4_cast(q / len);
      }
      if (s.count) m = glm::scale(m, Vec3(s.values[3 * i], s.values[3 * i + 1], s.values[3 * i + 2]));
      Instance inst;
      inst.mesh = mesh;
      inst.object_to_world = world * m;
      if (!is_finite(inst.object_to_world)) ctx.fail(e, "instance " + std::to_string(i) + " has a non-finite transform");
      inst.node_name = name + "#" + std::to_string(i);
      ctx.scene->instances.push_back(std::move(inst));
    }
  }
};

// ============================================================================
// ODRAZ_environment
// ============================================================================
void convert_environment(LoadContext& ctx, const tinygltf::Value& v, const std::string& where) {
  const std::string elem = where + " extension ODRAZ_environment";
  if (!v.IsObject()) ctx.fail(elem, "must be an object");
  for (const std::string& key : v.Keys())
    if (key != "radiance" && key != "map" && key != "scale" && key != "rotation" && key != "extras")
      ctx.fail(elem, "unknown property \"" + key + "\" (known: radiance, map, scale, rotation)");
  detail::ValueReader rd{ctx, elem};
  Environment env;
  const bool has_map = v.Has("map"), has_radiance = v.Has("radiance");
  if (has_map && has_radiance) ctx.fail(elem, "give either \"radiance\" or \"map\", not both");
  if (!has_map && !has_radiance) ctx.fail(elem, "needs \"radiance\": [r, g, b] or \"map\": \"file.exr\"");
  env.scale = float(rd.number(v, "scale", 1.0, "scale", 0.0));
  env.rotation_deg = float(rd.number(v, "rotation", 0.0, "rotation (degrees)"));
  if (has_radiance) {
    if (v.Has("rotation")) ctx.fail(elem, "\"rotation\" applies to a map only");
    const auto r = rd.numbers(v, "radiance", {}, 3, "radiance", 0.0);
    env.type = Environment::Type::Uniform;
    env.radiance = Spectrum(float(r[0]), float(r[1]), float(r[2])) * env.scale;
    env.scale = 1.0f;
  } else {
    env.type = Environment::Type::Map;
    env.map_path = detail::resolve_data_file(ctx, elem, "map", rd.string(v, "map", "", "map"));
  }
  ctx.scene->environment = env;
}

}  // namespace

std::string detail::resolve_data_file(LoadContext& ctx, const std::string& elem, const std::string& what,
                                      const std::string& uri) {
  const std::string decoded = percent_decode(uri);
  if (uri.empty()) ctx.fail(elem, what + " is empty");
  if (const std::string why = detail::uri_violation(decoded); !why.empty())
    ctx.fail(elem, what + " \"" + uri + "\": " + why);
  if (ctx.base_dir.empty()) ctx.fail(elem, what + " \"" + uri + "\": " + detail::kNoBaseFolder);
  const fs::path p = fs::path(ctx.base_dir) / decoded;
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) ctx.fail(elem, what + " \"" + uri + "\": no such file (" + p.string() + ")");
  if (!ctx.allowed_dirs.empty()) {
    const fs::path real = fs::canonical(p, ec);
    if (ec || !std::any_of(ctx.allowed_dirs.begin(), ctx.allowed_dirs.end(),
                           [&](const std::string& d) { return path_inside(real, fs::path(d)); }))
      ctx.fail(elem, what + " \"" + uri + "\" resolves outside the allowed folders");
  }
  return p.lexically_normal().string();
}

namespace {

// The main file's bytes, whence they came and how to resolve its URIs.
struct Source {
  std::string path;              // the file as the user named it, or the in-memory scene's name (messages)
  const unsigned char* data = nullptr;
  size_t size = 0;
  std::string base;              // absolute folder that relative URIs resolve against; empty: none (no files)
  bool glb_extension = false;    // the file name ends in .glb
};

Scene load_impl(const Source& src, const LoadOptions& opt) {
  const std::string& path = src.path;
  FsState fst;
  const std::string& base = src.base;
  fst.no_files = base.empty();
  fst.base_prefix = base.empty() ? std::string() : (base.back() == '/') ? base : base + "/";
  std::vector<fs::path> allowed;
  if (!opt.allowed_dirs.empty() && !base.empty()) {
    std::error_code ec;
    const fs::path own = fs::canonical(base, ec);
    if (!ec) allowed.push_back(own);
    for (const std::string& d : opt.allowed_dirs) {
      const fs::path c = fs::canonical(d, ec);
      if (ec) throw InputError(d + ": allowed folder does not exist");
      allowed.push_back(c);
    }
  }
  fst.allowed = allowed;
  fst.max_bytes = opt.limits.resource_bytes;

  tinygltf::TinyGLTF loader;
  tinygltf::FsCallbacks cb{};
  cb.FileExists = &fs_file_exists;
  cb.ExpandFilePath = &fs_expand;
  cb.ReadWholeFile = &fs_read;
  cb.WriteWholeFile = &fs_write;
  cb.user_data = &fst;
  loader.SetFsCallbacks(cb);
  loader.SetImageLoader(&keep_encoded_image, nullptr);
  // The original JSON of extensions, for ODRAZ_materials_bsdf (json_lite).
  loader.SetStoreOriginalJSONForExtrasAndExtensions(true);

  const unsigned char* bytes = src.data;
  const size_t nbytes = src.size;
  const bool magic_glb = nbytes >= 4 && bytes[0] == 'g' && bytes[1] == 'l' && bytes[2] == 'T' && bytes[3] == 'F';
  const bool glb = magic_glb || src.glb_extension;

  // The JSON text: the whole file, or a .glb's JSON chunk (the container
  // checked first, so that its faults are named in plain words).
  const unsigned char* json = bytes;
  size_t json_size = nbytes;
  std::vector<unsigned char> canonical;  // a .glb without its ignorable unknown chunk
  const unsigned char* tiny_bytes = bytes;
  size_t tiny_size = nbytes;
  if (glb) {
    const detail::GlbLayout gl = detail::check_glb(bytes, nbytes, magic_glb);
    if (!gl.problem.empty()) throw InputError(path + ": not a valid glTF binary (.glb): " + gl.problem);
    json = gl.json.data;
    json_size = gl.json.size;
    if (gl.unknown_second && !gl.bin.data) {
      // Unknown chunk types are to be ignored (glTF 2.0); tinygltf 2.7
      // refuses one after the JSON chunk, so it is given header + JSON only.
      const uint32_t total = uint32_t(20 + json_size);
      canonical.assign(bytes, bytes + 20 + json_size);
      std::memcpy(canonical.data() + 8, &total, 4);
      tiny_bytes = canonical.data();
      tiny_size = canonical.size();
    }
  }
  {
    if (json_depth(json, json_size) > kMaxJsonDepth)
      throw InputError(path + ": the JSON is nested deeper than " + std::to_string(kMaxJsonDepth) +
                       " levels (glTF needs only a few)");
  }

  // Compressed files tinygltf would refuse as they are (meshopt placeholder
  // buffers, Draco indices without a buffer view): it is given edited JSON
  // (a .glb rebuilt around it; the BIN chunk unchanged).
  std::vector<int> placeholders;
#if ODRAZ_WITH_MESHOPT || ODRAZ_WITH_DRACO
  std::string patched_json;
  std::vector<unsigned char> patched;
  {
    const std::string text(reinterpret_cast<const char*>(json), json_size);
    patched_json = detail::patch_compressed_json(text, glb, &placeholders);
    if (!patched_json.empty()) {
      if (glb) {
        while (patched_json.size() % 4) patched_json += ' ';
        const detail::GlbLayout gl = detail::check_glb(tiny_bytes, tiny_size, magic_glb);
        const size_t bin_chunk = gl.bin.data ? 8 + gl.bin.size : 0;
        const uint32_t total = uint32_t(12 + 8 + patched_json.size() + bin_chunk);
        const uint32_t jlen = uint32_t(patched_json.size());
        patched.assign(tiny_bytes, tiny_bytes + 12);
        std::memcpy(patched.data() + 8, &total, 4);
        patched.resize(20);
        std::memcpy(patched.data() + 12, &jlen, 4);
        std::memcpy(patched.data() + 16, "JSON", 4);
        patched.insert(patched.end(), patched_json.begin(), patched_json.end());
        if (gl.bin.data) patched.insert(patched.end(), gl.bin.data - 8, gl.bin.data + gl.bin.size);
        tiny_bytes = patched.data();
        tiny_size = patched.size();
      } else {
        tiny_bytes = reinterpret_cast<const unsigned char*>(patched_json.data());
        tiny_size = patched_json.size();
      }
    }
  }
#endif

  tinygltf::Model model;
  std::string err, warn;
  bool ok = false;
  if (glb) {
    ok = loader.LoadBinaryFromMemory(&model, &err, &warn, tiny_bytes, static_cast<unsigned int>(tiny_size), base,
                                     tinygltf::REQUIRE_VERSION);
  } else {
    ok = loader.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(tiny_bytes),
                                    static_cast<unsigned int>(tiny_size), base, tinygltf::REQUIRE_VERSION);
  }

  Scene scene;
  scene.source_path = path;
  LoadContext ctx;
  ctx.path = path;
  ctx.base_dir = base;
  ctx.model = &model;
  ctx.scene = &scene;
  for (const fs::path& d : allowed) ctx.allowed_dirs.push_back(d.string());
  ctx.limits = opt.limits;
  ctx.light_units = opt.light_units;

  if (!ok) {
    // The most useful explanation first: an unsupported required extension
    // (often the reason the rest does not parse), then a refused URI.
    check_required_extensions(ctx, model);
    // Malformed JSON, then what the schema requires (tinygltf's own words
    // are often "unknown error" or "JSON string too short."), then URIs.
    const std::string text(reinterpret_cast<const char*>(json), json_size);
    if (err.find("[json.exception.") != std::string::npos)
      throw InputError(path + ": " + detail::tidy_json_exception(err, text));
    if (const std::string why = detail::diagnose_json(text, glb); !why.empty()) throw InputError(path + ": " + why);
    if (!fst.violation.empty()) throw InputError(path + ": " + fst.violation);
    if (!fst.bad_data_uri.empty()) throw InputError(path + ": " + fst.bad_data_uri);
    throw InputError(path + ": not a valid glTF " + std::string(glb ? "binary (.glb)" : "file") + ": " +
                     tidy_tinygltf_message(err));
  }
  check_required_extensions(ctx, model);

  // The URI rules, checked on the strings as written (the callbacks above
  // already refused to read such files; this names the element).
  for (size_t i = 0; i < model.buffers.size(); ++i) {
    const std::string& uri = model.buffers[i].uri;
    if (uri.empty() || starts_with_data_scheme(uri)) continue;  // embedded data never names a file
    if (const std::string why = detail::uri_violation(percent_decode(uri)); !why.empty())
      ctx.fail(element_name("buffer", int(i), model.buffers[i].name), "URI \"" + uri + "\": " + why);
  }
  for (size_t i = 0; i < model.images.size(); ++i) {
    const std::string& uri = model.images[i].uri;
    if (uri.empty() || starts_with_data_scheme(uri)) continue;
    if (const std::string why = detail::uri_violation(percent_decode(uri)); !why.empty())
      ctx.fail(element_name("image", int(i), model.images[i].name), "URI \"" + uri + "\": " + why);
  }
  if (!fst.violation.empty()) throw InputError(path + ": " + fst.violation);

  // Compressed data decoded into plain buffers before anything reads them:
  // meshopt first (it works on buffer views, Draco data could lie in one).
#if ODRAZ_WITH_MESHOPT
  detail::decode_meshopt(ctx, model, placeholders);
#endif
#if ODRAZ_WITH_DRACO
  detail::decode_draco(ctx, model);
#endif

  read_variants(ctx, model, opt.variant);
  for (const std::string& e : model.extensionsUsed)
    if (!is_supported(e) && e != kOwnMaterialExt && e != kOwnEnvExt)
      ctx.warn("extension " + e + " is not supported and is ignored");
  if (!model.animations.empty()) ctx.warn("animations are ignored (the scene is rendered at rest)");

  // ---- which scene ----------------------------------------------------------
  std::vector<int> roots;
  const tinygltf::Scene* gscene = nullptr;
  if (opt.scene_index >= 0) {
    if (size_t(opt.scene_index) >= model.scenes.size())
      throw InputError(path + ": scene " + std::to_string(opt.scene_index) + " does not exist (the file has " +
                       std::to_string(model.scenes.size()) + " scenes)");
    scene.scene_index = opt.scene_index;
  } else if (model.defaultScene >= 0) {
    if (size_t(model.defaultScene) >= model.scenes.size())
      ctx.fail("scene", "the default scene " + std::to_string(model.defaultScene) + " does not exist (the file has " +
                            std::to_string(model.scenes.size()) + " scenes)");
    scene.scene_index = model.defaultScene;
  } else {
    scene.scene_index = 0;
  }
  if (!model.scenes.empty()) {
    gscene = &model.scenes[size_t(scene.scene_index)];
    roots = gscene->nodes;
    scene.name = gscene->name;
  } else {
    // No scenes: every node that is nobody's child is a root.
    std::vector<char> is_child(model.nodes.size(), 0);
    for (const auto& n : model.nodes)
      for (int c : n.children)
        if (c >= 0 && size_t(c) < is_child.size()) is_child[size_t(c)] = 1;
    for (size_t i = 0; i < model.nodes.size(); ++i)
      if (!is_child[i]) roots.push_back(int(i));
    if (!roots.empty()) ctx.warn("the file defines no scene: all root nodes are rendered");
  }

  // Guard: the number of primitives bounds the work per mesh and the
  // scene's size; checked before any is converted.
  size_t primitives = 0;
  for (const auto& m : model.meshes) primitives += m.primitives.size();
  if (primitives > opt.limits.primitives)
    ctx.fail("meshes", std::to_string(primitives) + " primitives exceed the limit of " +
                           std::to_string(opt.limits.primitives));

  Traversal t{ctx, std::vector<char>(model.nodes.size(), 0)};
  const std::string scene_elem = element_name("scene", scene.scene_index, scene.name);
  for (int r : roots) t.visit(r, Mat4(1.0f), 0, scene_elem);

  // ---- environment: on the scene object, else on the root -------------------
  if (gscene) {
    if (auto it = gscene->extensions.find(kOwnEnvExt); it != gscene->extensions.end())
      convert_environment(ctx, it->second, scene_elem);
  }
  if (scene.environment.type == Environment::Type::None) {
    if (auto it = model.extensions.find(kOwnEnvExt); it != model.extensions.end())
      convert_environment(ctx, it->second, "the root object's");
  }
  if (scene.instances.empty())
    ctx.warn("the scene places no meshes: the image shows only the environment (if any)");
  // Last, so that what the scene uses is reported by the code reading it,
  // with its own message; this finds the rest.
  check_references(ctx, model);
  return scene;
}

// Load errors other than InputError and RuntimeError, named after `path`.
template <class F>
Scene guarded(const std::string& path, F&& load) {
  try {
    return load();
  } catch (const InputError&) {
    throw;
  } catch (const RuntimeError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw RuntimeError(path + ": out of memory while loading");
  } catch (const std::exception& e) {
    // e.g. a JSON type error thrown from inside tinygltf.
    throw InputError(path + ": not a valid glTF file: " + std::string(e.what()));
  }
}

}  // namespace


Scene load_gltf(const std::string& path, const LoadOptions& opt) {
  return guarded(path, [&] {
    const std::vector<unsigned char> bytes = read_main_file(path, opt.limits.resource_bytes);
    const fs::path abs_file = fs::absolute(path).lexically_normal();
    std::string ext = abs_file.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    Source src{path, bytes.data(), bytes.size(), abs_file.parent_path().string(), ext == ".glb"};
    return load_impl(src, opt);
  });
}

Scene load_gltf_from_memory(const void* data, size_t size, const std::string& base_dir, const LoadOptions& opt,
                            const std::string& name) {
  return guarded(name, [&] {
    if (!data) size = 0;
    check_main_size(name, "the scene data", size, opt.limits.resource_bytes);
    std::string base;
    if (!base_dir.empty()) {
      std::error_code ec;
      if (!fs::is_directory(base_dir, ec))
        throw InputError(name + ": the base folder \"" + base_dir + "\" does not exist or is not a folder");
      base = fs::absolute(base_dir).lexically_normal().string();
      // "a/b/" normalises to "a/b/": no trailing separator, as for a file's parent_path().
      while (base.size() > 1 && base.back() == '/') base.pop_back();
    }
    Source src{name, static_cast<const unsigned char*>(data), size, base, false};
    return load_impl(src, opt);
  });
}

}  // namespace odraz::scene
