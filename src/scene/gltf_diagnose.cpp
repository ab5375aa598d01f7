// scene/gltf_diagnose.cpp: plain-words explanations of the files tinygltf
// refuses with a terse or empty message ("Invalid glTF binary.", "unknown
// error", "JSON string too short.", nlohmann's exception codes): the GLB
// container is checked chunk by chunk (glTF 2.0, "Binary glTF Layout"), and
// the JSON document against the properties the glTF 2.0 schema requires.
#include <cstring>
#include <regex>

#include "scene/gltf_internal.h"
#include "scene/json_lite.h"

namespace odraz::scene::detail {

namespace {

constexpr uint32_t kChunkJson = 0x4E4F534A, kChunkBin = 0x004E4942;

uint32_t u32(const unsigned char* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

std::string chunk_type(uint32_t t) {
  if (t == kChunkJson) return "JSON";
  if (t == kChunkBin) return "BIN";
  char buf[32];
  std::snprintf(buf, sizeof buf, "of unknown type 0x%08X", t);
  return buf;
}

}  // namespace

GlbLayout check_glb(const unsigned char* b, size_t n, bool magic) {
  GlbLayout L;
  auto bad = [&](const std::string& why) {
    L.problem = why;
    return L;
  };
  if (n < 12) return bad("the file holds " + std::to_string(n) + " bytes, fewer than the 12 of a .glb header");
  if (!magic) return bad("the file does not start with the .glb magic \"glTF\" (is it a .gltf JSON file renamed?)");
  const uint32_t version = u32(b + 4), length = u32(b + 8);
  if (version != 2) return bad("the .glb header gives version " + std::to_string(version) + "; glTF 2.0 needs 2");
  if (length > n)
    return bad("the .glb header declares " + std::to_string(length) + " bytes but the file holds only " +
               std::to_string(n) + " (truncated)");
  if (length < 20)
    return bad("the .glb header declares a total length of " + std::to_string(length) +
               " bytes, too small for the header and a JSON chunk");
  size_t off = 12;
  for (int k = 0; off < length; ++k) {
    const std::string at = "chunk " + std::to_string(k) + " (at byte " + std::to_string(off) + ")";
    if (length - off < 8)
      return bad(at + ": its 8-byte header runs past the " + std::to_string(length) + " bytes the .glb declares");
    const uint32_t clen = u32(b + off), ctype = u32(b + off + 4);
    const std::string kind = chunk_type(ctype);
    if (uint64_t(clen) > uint64_t(length - off - 8))
      return bad(at + ", " + kind + ": its " + std::to_string(clen) + " bytes run past the " +
                 std::to_string(length) + " bytes the .glb declares");
    if (k == 0 && ctype != kChunkJson)
      return bad("the first chunk is " + kind + ", not JSON (a .glb starts with its JSON chunk)");
    if (k == 0 && clen == 0) return bad("the JSON chunk is empty (0 bytes)");
    if (k > 0 && ctype == kChunkJson) return bad(at + " is a second JSON chunk (a .glb holds exactly one)");
    if (ctype == kChunkBin) {
      if (k != 1)
        return bad(at + " is a BIN chunk out of place: it must directly follow the JSON chunk, or be a second BIN "
                        "chunk (a .glb holds at most one)");
      L.bin = {b + off + 8, clen};
    }
    if (k == 0) L.json = {b + off + 8, clen};
    if (k == 1 && ctype != kChunkBin) L.unknown_second = true;
    off += 8 + size_t(clen);
  }
  return L;
}

namespace {

using json_lite::Value;

std::string diagnose_object(const Value& v, const std::string& elem, std::initializer_list<const char*> required) {
  if (v.type != Value::Type::Object) return elem + ": is not a JSON object (it is " + v.type_name() + ")";
  for (const char* key : required)
    if (!v.find(key)) return elem + ": the required property \"" + key + "\" is missing";
  return {};
}

// Each element of the top-level array `key` (kind: how messages name one).
template <class F>
std::string each(const Value& root, const char* key, const char* kind, F&& f) {
  const Value* a = root.find(key);
  if (!a) return {};
  if (a->type != Value::Type::Array) return std::string("\"") + key + "\" must be an array (it is " + a->type_name() + ")";
  for (size_t i = 0; i < a->array.size(); ++i) {
    const Value* name = a->array[i].find("name");
    const std::string elem = element_name(kind, int(i), name && name->type == Value::Type::String ? name->string : "");
    if (std::string why = f(a->array[i], elem, i); !why.empty()) return why;
  }
  return {};
}

}  // namespace

std::string diagnose_json(const std::string& text, bool glb) {
  Value root;
  std::string err;
  if (!json_lite::parse(text, &root, &err)) {
    // (json_lite stops at 64 levels, tinygltf at 128: no diagnosis then.)
    if (err.find("nesting too deep") != std::string::npos) return {};
    return "the JSON is malformed: " + err;
  }
  if (root.type != Value::Type::Object) return std::string("the JSON document is ") + root.type_name() + ", not an object";
  const Value* asset = root.find("asset");
  if (!asset) return "the required object \"asset\" (with \"version\": \"2.0\") is missing";
  if (std::string w = diagnose_object(*asset, "asset", {"version"}); !w.empty()) return w;
  using V = const Value&;
  using E = const std::string&;
  std::string w;
  auto first = [&](std::string s) {
    if (w.empty()) w = std::move(s);
  };
  first(each(root, "accessors", "accessor", [](V v, E e, size_t) {
    return diagnose_object(v, e, {"componentType", "count", "type"});
  }));
  first(each(root, "buffers", "buffer", [glb](V v, E e, size_t i) {
    std::string s = diagnose_object(v, e, {"byteLength"});
    if (!s.empty()) return s;
    const Value* uri = v.find("uri");
    if (!(glb && i == 0) && (!uri || (uri->type == Value::Type::String && uri->string.empty())))
      return e + ": it has " + (uri ? "an empty" : "no") +
             " \"uri\", so its bytes are nowhere (only the first buffer of a .glb may omit it, for the BIN chunk)";
    return std::string();
  }));
  first(each(root, "bufferViews", "buffer view", [](V v, E e, size_t) {
    return diagnose_object(v, e, {"buffer", "byteLength"});
  }));
  first(each(root, "meshes", "mesh", [](V v, E e, size_t) {
    std::string s = diagnose_object(v, e, {"primitives"});
    if (!s.empty()) return s;
    const Value* p = v.find("primitives");
    if (p->type != Value::Type::Array) return e + ": \"primitives\" must be an array";
    for (size_t k = 0; k < p->array.size(); ++k)
      if (std::string t = diagnose_object(p->array[k], e + " primitive " + std::to_string(k), {"attributes"}); !t.empty())
        return t;
    return std::string();
  }));
  first(each(root, "skins", "skin", [](V v, E e, size_t) { return diagnose_object(v, e, {"joints"}); }));
  first(each(root, "cameras", "camera", [](V v, E e, size_t) {
    std::string s = diagnose_object(v, e, {"type"});
    if (!s.empty()) return s;
    const Value* t = v.find("type");
    if (t->type != Value::Type::String || (t->string != "perspective" && t->string != "orthographic"))
      return e + ": \"type\" must be \"perspective\" or \"orthographic\"";
    const Value* o = v.find(t->string);
    if (!o) return e + ": the required object \"" + t->string + "\" is missing";
    if (t->string == "perspective") return diagnose_object(*o, e + " perspective", {"yfov", "znear"});
    return diagnose_object(*o, e + " orthographic", {"xmag", "ymag", "zfar", "znear"});
  }));
  first(each(root, "animations", "animation", [](V v, E e, size_t) {
    std::string s = diagnose_object(v, e, {"channels", "samplers"});
    if (!s.empty()) return s;
    for (const char* key : {"channels", "samplers"}) {
      const Value* a = v.find(key);
      if (a->type != Value::Type::Array) return e + ": \"" + key + "\" must be an array";
      for (size_t k = 0; k < a->array.size(); ++k) {
        const bool ch = key[0] == 'c';
        const std::string sub = e + (ch ? " channel " : " sampler ") + std::to_string(k);
        std::string t = ch ? diagnose_object(a->array[k], sub, {"sampler", "target"})
                           : diagnose_object(a->array[k], sub, {"input", "output"});
        if (t.empty() && ch) t = diagnose_object(*a->array[k].find("target"), sub + " target", {"path"});
        if (!t.empty()) return t;
      }
    }
    return std::string();
  }));
  for (const char* key : {"images", "materials", "nodes", "samplers", "scenes", "textures"})
    first(each(root, key, "element", [key](V v, E, size_t i) {
      if (v.type == Value::Type::Object) return std::string();
      return std::string(key) + "[" + std::to_string(i) + "] is not a JSON object (it is " + v.type_name() + ")";
    }));
  if (const Value* ext = root.find("extensions"); ext && ext->type == Value::Type::Object)
    if (const Value* lp = ext->find("KHR_lights_punctual"); lp && lp->type == Value::Type::Object)
      first(each(*lp, "lights", "KHR_lights_punctual light", [](V v, E e, size_t) {
        std::string s = diagnose_object(v, e, {"type"});
        if (!s.empty()) return s;
        const Value* t = v.find("type");
        if (t->type == Value::Type::String && t->string == "spot" && !v.find("spot"))
          return e + ": a spot light needs its \"spot\" object (innerConeAngle, outerConeAngle)";
        return std::string();
      }));
  return w;
}

std::string tidy_json_exception(const std::string& raw, const std::string& text) {
  // nlohmann::json's "[json.exception.<kind>.<id>] <sentence>".
  static const std::regex code(R"(\[json\.exception\.[a-z_]+\.\d+\] )");
  static const std::regex overflow(R"(number overflow parsing '([^']{0,64})')");
  std::smatch m;
  const std::string line = raw.substr(0, std::min<size_t>(raw.find('\n'), 400));
  if (std::regex_search(line, m, overflow)) {
    // Where: the first occurrence of the literal in the text.
    const std::string lit = m[1].str();
    std::string where;
    if (const size_t at = lit.empty() ? std::string::npos : text.find(lit); at != std::string::npos) {
      size_t ln = 1, col = 1;
      for (size_t i = 0; i < at; ++i) {
        if (text[i] == '\n') {
          ++ln;
          col = 1;
        } else {
          ++col;
        }
      }
      where = " at line " + std::to_string(ln) + ", column " + std::to_string(col);
    }
    return "the JSON number " + lit + where + " is too large for a double (at most about 1.8e308)";
  }
  std::string out = std::regex_replace(line, code, "");
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return "the JSON is malformed: " + out;
}

}  // namespace odraz::scene::detail
