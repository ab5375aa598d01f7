// scene/gltf_materials.cpp: glTF materials (core metallic-roughness, the KHR
// material extensions, the project's ODRAZ_materials_bsdf), textures and
// images.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "scene/gltf_internal.h"
#include "scene/json_lite.h"

namespace odraz::scene::detail {

namespace {

// Guard: texels are stored as floats (4 bytes per channel); an image larger
// than this (e.g. a tiny PNG claiming 60000 x 60000) is refused rather than
// exhausting memory.
constexpr size_t kMaxTexels = size_t(8192) * 8192;

// The image formats this build decodes, for messages.
#if ODRAZ_WITH_WEBP
constexpr bool kHaveWebp = true;
constexpr const char* kImageFormats = "odraz reads PNG, JPEG, BMP, GIF, TGA and WebP";
#else
constexpr bool kHaveWebp = false;
constexpr const char* kImageFormats = "odraz reads PNG, JPEG, BMP, GIF, TGA; WebP needs a build with libwebp";
#endif

uint32_t be32(const unsigned char* p) { return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3]; }
uint32_t le32(const unsigned char* p) { return uint32_t(p[3]) << 24 | uint32_t(p[2]) << 16 | uint32_t(p[1]) << 8 | p[0]; }

// The width and height an encoded PNG, JPEG, GIF or BMP declares in its
// header, read without decoding (so a huge image is refused before its
// texels are allocated). False for other formats and unreadable headers
// (the decoder then has the last word).
bool declared_size(const unsigned char* b, size_t n, uint64_t* w, uint64_t* h) {
  // PNG: signature, then the IHDR chunk: width, height (big-endian).
  if (n >= 24 && std::memcmp(b, "\x89PNG\r\n\x1a\n", 8) == 0 && std::memcmp(b + 12, "IHDR", 4) == 0) {
    *w = be32(b + 16);
    *h = be32(b + 20);
    return true;
  }
  // GIF: "GIF87a"/"GIF89a", then the logical screen width, height (16-bit LE).
  if (n >= 10 && std::memcmp(b, "GIF8", 4) == 0) {
    *w = uint64_t(b[6]) | uint64_t(b[7]) << 8;
    *h = uint64_t(b[8]) | uint64_t(b[9]) << 8;
    return true;
  }
  // BMP: "BM", then at offset 18 a BITMAPINFOHEADER's width, height (32-bit
  // LE, height negative for top-down rows).
  if (n >= 26 && b[0] == 'B' && b[1] == 'M') {
    *w = le32(b + 18);
    const int32_t hh = int32_t(le32(b + 22));
    *h = uint64_t(hh < 0 ? -int64_t(hh) : int64_t(hh));
    return true;
  }
  // JPEG: segments after SOI; a start-of-frame marker (C0..CF except the
  // DHT C4, JPG C8, DAC CC) holds precision, height, width (big-endian).
  if (n >= 4 && b[0] == 0xFF && b[1] == 0xD8) {
    size_t i = 2;
    while (i + 9 <= n) {
      if (b[i] != 0xFF) return false;
      const unsigned char m = b[i + 1];
      if (m == 0xFF) {  // fill byte
        ++i;
        continue;
      }
      const size_t len = size_t(b[i + 2]) << 8 | b[i + 3];
      if (m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC) {
        *h = uint64_t(b[i + 5]) << 8 | b[i + 6];
        *w = uint64_t(b[i + 7]) << 8 | b[i + 8];
        return true;
      }
      if (len < 2) return false;
      i += 2 + len;
    }
  }
  return false;
}

std::string image_element(const tinygltf::Image& img, int index) {
  std::string s = element_name("image", index, img.name);
  if (!img.uri.empty()) {
    // data: URIs tinygltf did not decode stay in uri; cut them after the media type.
    std::string u = img.uri;
    if (u.rfind("data:", 0) == 0 && u.size() > 48) u = u.substr(0, std::min<size_t>(u.find(',') + 1, 48)) + "...";
    s += " (URI \"" + u + "\")";
  }
  else if (img.bufferView >= 0) s += " (buffer view " + std::to_string(img.bufferView) + ")";
  return s;
}

int convert_image(LoadContext& ctx, int index, const std::string& referrer) {
  if (auto it = ctx.image_map.find(index); it != ctx.image_map.end()) return it->second;
  const auto& images = ctx.model->images;
  if (index < 0 || size_t(index) >= images.size())
    ctx.fail(referrer, "image " + std::to_string(index) + " does not exist (the file has " +
                           std::to_string(images.size()) + " images)");
  const tinygltf::Image& img = images[size_t(index)];
  const std::string elem = image_element(img, index);

  // The encoded bytes (PNG, JPEG...): kept by the loader for URI images,
  // read from a checked buffer view otherwise.
  const unsigned char* bytes = nullptr;
  size_t size = 0;
  std::vector<unsigned char> data_uri_bytes;  // a data:image/webp URI, decoded here
  if (img.as_is) {
    bytes = img.image.data();
    size = img.image.size();
  } else if (img.bufferView >= 0) {
    const ByteRange r = buffer_view_bytes(ctx, img.bufferView, elem);
    bytes = r.data;
    size = r.size;
#if ODRAZ_WITH_WEBP
  } else if (webp_data_uri(img.uri, &data_uri_bytes)) {
    bytes = data_uri_bytes.data();
    size = data_uri_bytes.size();
#endif
  } else if (img.uri.rfind("data:", 0) == 0) {
    ctx.fail(elem, std::string("a data: URI odraz cannot decode (base64 PNG, JPEG, BMP or GIF") +
                       (kHaveWebp ? ", or WebP" : "") + " only)");
  } else if (!img.uri.empty()) {
    if (ctx.base_dir.empty()) ctx.fail(elem, "URI \"" + img.uri + "\": " + kNoBaseFolder);
    ctx.fail(elem, "the file is missing or unreadable (looked for it beside the glTF file, in " + ctx.base_dir + ")");
  }
  if (!bytes || size == 0) ctx.fail(elem, "holds no data");
  if (size > size_t(std::numeric_limits<int>::max())) ctx.fail(elem, "is larger than 2 GiB");

  // Guard: the size the header declares is checked, and the float texels
  // charged to the load's budget, before anything is decoded.
  const std::string too_large = " texels exceeds the limit of 8192 x 8192";
  uint64_t dw = 0, dh = 0;
#if ODRAZ_WITH_WEBP
  const bool webp = is_webp(bytes, size);
  const bool declared = webp ? webp_size(bytes, size, &dw, &dh) : declared_size(bytes, size, &dw, &dh);
#else
  const bool declared = declared_size(bytes, size, &dw, &dh);
#endif
  if (declared) {
    if (dw > 8192 || dh > 8192 || dw * dh > kMaxTexels)
      ctx.fail(elem, "declares " + std::to_string(dw) + " x " + std::to_string(dh) + too_large);
    ctx.charge(size_t(dw * dh) * 4 * sizeof(float), elem);
  }

  // Decoded by tinygltf's stb_image (PNG, JPEG, BMP, GIF, TGA...), 8 or 16
  // bits per channel, always expanded to RGBA; WebP by libwebp (gltf_webp.cpp).
  tinygltf::Image decoded;
  decoded.name = img.name;
#if ODRAZ_WITH_WEBP
  if (webp) {
    if (!decode_webp(bytes, size, &decoded.width, &decoded.height, &decoded.image))
      ctx.fail(elem, "cannot be decoded: the WebP data is corrupt or truncated");
    decoded.component = 4;
    decoded.bits = 8;
  } else
#endif
  {
    std::string err, warn;
    if (!tinygltf::LoadImageData(&decoded, index, &err, &warn, 0, 0, bytes, int(size), nullptr))
      ctx.fail(elem, "cannot be decoded (" + std::string(kImageFormats) + "; the data is corrupt or another format" +
                         std::string(img.mimeType.empty() ? "" : ", mimeType " + img.mimeType) + ")");
  }
  if (decoded.width <= 0 || decoded.height <= 0 || decoded.component != 4 ||
      (decoded.bits != 8 && decoded.bits != 16))
    ctx.fail(elem, "decoded to an unexpected layout");
  const size_t texels = size_t(decoded.width) * size_t(decoded.height);
  if (texels > kMaxTexels)
    ctx.fail(elem, std::to_string(decoded.width) + " x " + std::to_string(decoded.height) + too_large);
  if (uint64_t(decoded.width) != dw || uint64_t(decoded.height) != dh)
    ctx.charge(texels * 4 * sizeof(float), elem);  // the header was not read (TGA...) or differs
  const size_t bytes_per = size_t(decoded.bits / 8);
  if (decoded.image.size() < texels * 4 * bytes_per) ctx.fail(elem, "decoded to fewer bytes than its size needs");

  auto texel = [&](size_t i) -> float {
    if (bytes_per == 1) return float(decoded.image[i]) / 255.0f;
    uint16_t v;
    std::memcpy(&v, decoded.image.data() + 2 * i, 2);
    return float(v) / 65535.0f;
  };
  bool opaque = true;
  for (size_t t = 0; t < texels && opaque; ++t) opaque = texel(4 * t + 3) == 1.0f;

  Image out;
  out.name = !img.name.empty() ? img.name : !img.uri.empty() ? img.uri : "image " + std::to_string(index);
  out.width = decoded.width;
  out.height = decoded.height;
  out.channels = opaque ? 3 : 4;
  out.texels.resize(texels * size_t(out.channels));
  for (size_t t = 0; t < texels; ++t)
    for (int c = 0; c < out.channels; ++c) out.texels[t * size_t(out.channels) + size_t(c)] = texel(4 * t + size_t(c));

  ctx.scene->images.push_back(std::move(out));
  const int idx = int(ctx.scene->images.size() - 1);
  ctx.image_map[index] = idx;
  return idx;
}

Wrap to_wrap(int w) {
  switch (w) {
    case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE: return Wrap::ClampToEdge;
    case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT: return Wrap::MirroredRepeat;
    default: return Wrap::Repeat;
  }
}

const tinygltf::Value* find_ext(const tinygltf::ExtensionMap& m, const char* name) {
  auto it = m.find(name);
  return it == m.end() ? nullptr : &it->second;
}

// A texture reference from its parts (glTF's textureInfo, whether parsed by
// tinygltf or found inside an extension as a JSON value).
TextureRef make_texture(LoadContext& ctx, const std::string& mat_elem, const std::string& role, int texture,
                        int texcoord, const tinygltf::Value* transform) {
  TextureRef ref;
  const std::string elem = mat_elem + " " + role;
  const auto& textures = ctx.model->textures;
  if (texture < 0 || size_t(texture) >= textures.size())
    ctx.fail(elem, "texture " + std::to_string(texture) + " does not exist (the file has " +
                       std::to_string(textures.size()) + " textures)");
  const tinygltf::Texture& t = textures[size_t(texture)];
  if (texcoord < 0) ctx.fail(elem, "texCoord must be >= 0");

  // KHR_texture_transform: uv' = T(offset) R(rotation) S(scale) uv with, in
  // the column-major notation of the ratified spec,
  //   R = [cos r, -sin r, 0 | sin r, cos r, 0 | 0, 0, 1] (columns),
  // i.e. u' = cos r u + sin r v, v' = -sin r u + cos r v (counter-clockwise
  // rotation of the UVs); "texCoord" there overrides the textureInfo's.
  if (transform) {
    if (!transform->IsObject()) ctx.fail(elem, "KHR_texture_transform must be an object");
    ValueReader rd{ctx, elem};
    const auto off = rd.numbers(*transform, "offset", {0.0, 0.0}, 2, "KHR_texture_transform.offset");
    const double rot = rd.number(*transform, "rotation", 0.0, "KHR_texture_transform.rotation");
    const auto sc = rd.numbers(*transform, "scale", {1.0, 1.0}, 2, "KHR_texture_transform.scale");
    texcoord = int(rd.number(*transform, "texCoord", double(texcoord), "KHR_texture_transform.texCoord", 0, 1e6));
    const float c = float(std::cos(rot)), s = float(std::sin(rot));
    glm::mat3 T(1.0f), R(1.0f), S(1.0f);
    T[2] = glm::vec3(float(off[0]), float(off[1]), 1.0f);
    R[0] = glm::vec3(c, -s, 0.0f);
    R[1] = glm::vec3(s, c, 0.0f);
    S[0][0] = float(sc[0]);
    S[1][1] = float(sc[1]);
    ref.transform = T * R * S;
  }
  if (texcoord > 1) {
    ctx.warn(elem + ": TEXCOORD_" + std::to_string(texcoord) + " is not supported (only sets 0 and 1); the texture "
             "is ignored");
    return TextureRef{};
  }
  ref.texcoord = texcoord;

  // EXT_texture_webp: {"source": image} replaces the core source (which,
  // when present, is the PNG/JPEG fallback for viewers without WebP).
  int source = t.source;
#if ODRAZ_WITH_WEBP
  if (const tinygltf::Value* webp = find_ext(t.extensions, "EXT_texture_webp")) {
    if (!webp->IsObject() || !webp->Has("source") || !webp->Get("source").IsInt())
      ctx.fail(element_name("texture", texture, t.name), "EXT_texture_webp needs \"source\": an image index");
    source = webp->Get("source").GetNumberAsInt();
  }
#endif
  if (source < 0) {
    ctx.warn(elem + ": " + element_name("texture", texture, t.name) +
             " has no image source odraz reads (only an extension's, e.g. KTX2); the texture is ignored");
    return TextureRef{};
  }
  if (t.sampler >= 0) {
    if (size_t(t.sampler) >= ctx.model->samplers.size())
      ctx.fail(element_name("texture", texture, t.name), "sampler " + std::to_string(t.sampler) + " does not exist");
    const tinygltf::Sampler& s = ctx.model->samplers[size_t(t.sampler)];
    ref.wrap_s = to_wrap(s.wrapS);
    ref.wrap_t = to_wrap(s.wrapT);
    ref.filter = s.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST ? Filter::Nearest : Filter::Linear;
    switch (s.minFilter) {
      case TINYGLTF_TEXTURE_FILTER_NEAREST: ref.min_filter = Filter::Nearest, ref.mip_filter = MipFilter::None; break;
      case TINYGLTF_TEXTURE_FILTER_LINEAR: ref.min_filter = Filter::Linear, ref.mip_filter = MipFilter::None; break;
      case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_NEAREST:
        ref.min_filter = Filter::Nearest, ref.mip_filter = MipFilter::Nearest;
        break;
      case TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_NEAREST:
        ref.min_filter = Filter::Linear, ref.mip_filter = MipFilter::Nearest;
        break;
      case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_LINEAR:
        ref.min_filter = Filter::Nearest, ref.mip_filter = MipFilter::Linear;
        break;
      default: ref.min_filter = Filter::Linear, ref.mip_filter = MipFilter::Linear; break;  // and undefined (-1)
    }
  }
  ref.image = convert_image(ctx, source, element_name("texture", texture, t.name));
  return ref;
}

TextureRef texture_from_info(LoadContext& ctx, const std::string& mat_elem, const std::string& role,
                             const tinygltf::TextureInfo& info) {
  if (info.index < 0) return {};
  return make_texture(ctx, mat_elem, role, info.index, info.texCoord, find_ext(info.extensions, "KHR_texture_transform"));
}

// A textureInfo inside an extension: {"index": n, "texCoord": m, "extensions": {...}}.
TextureRef texture_from_value(LoadContext& ctx, const std::string& mat_elem, const std::string& role,
                              const tinygltf::Value& ext) {
  if (!ext.Has(role)) return {};
  const tinygltf::Value& v = ext.Get(role);
  if (!v.IsObject() || !v.Has("index") || !v.Get("index").IsInt())
    ctx.fail(mat_elem, role + " must be an object with an integer \"index\"");
  int texcoord = 0;
  if (v.Has("texCoord")) {
    if (!v.Get("texCoord").IsInt()) ctx.fail(mat_elem, role + ".texCoord must be an integer");
    texcoord = v.Get("texCoord").GetNumberAsInt();
  }
  const tinygltf::Value* tt = nullptr;
  if (v.Has("extensions") && v.Get("extensions").Has("KHR_texture_transform"))
    tt = &v.Get("extensions").Get("KHR_texture_transform");
  return make_texture(ctx, mat_elem, role, v.Get("index").GetNumberAsInt(), texcoord, tt);
}

Spectrum rgb(const std::vector<double>& v) { return Spectrum(float(v[0]), float(v[1]), float(v[2])); }

// ODRAZ_materials_bsdf: {"lobe": "<name>", "<param>": number | [numbers] | "text", ...}.
// Read from the material's original JSON text (json_lite), because tinygltf's
// values silently drop nulls, empty arrays and empty objects, which must be
// refused here rather than vanish.
void read_lobe(LoadContext& ctx, const std::string& elem, const tinygltf::Material& g, Material* m) {
  const std::string e = elem + " ODRAZ_materials_bsdf";
  json_lite::Value exts;
  std::string err;
  if (!json_lite::parse(g.extensions_json_string, &exts, &err)) ctx.fail(elem, "extensions: " + err);
  const json_lite::Value* v = exts.find("ODRAZ_materials_bsdf");
  if (!v) ctx.fail(e, "not found in the material's original JSON");
  if (v->type != json_lite::Value::Type::Object) ctx.fail(e, "must be an object");
  const json_lite::Value* lobe = v->find("lobe");
  if (!lobe || lobe->type != json_lite::Value::Type::String || lobe->string.empty())
    ctx.fail(e, "needs \"lobe\": a non-empty string naming the lobe (e.g. \"lambert\")");
  m->lobe = lobe->string;
  for (const auto& kv : v->object) {
    // Named copies, not a structured binding: lambdas below capture them
    // (clang 14, used by the fuzz build, cannot capture bindings).
    const std::string& key = kv.key;
    const json_lite::Value& p = kv.value;
    if (key == "lobe" || key == "extras" || key == "extensions") continue;
    auto junk = [&](const std::string& got) {
      ctx.fail(e, "parameter \"" + key + "\" must be a number, an array of 1 to 16 numbers or a string (got " + got +
                      ")");
    };
    auto number = [&](const json_lite::Value& x) {
      // Guard: floats hold up to ~3.4e38; anything larger (or an overflowed
      // literal) is refused rather than stored as infinity.
      if (!std::isfinite(x.number) || std::abs(x.number) > double(kFloatMax))
        ctx.fail(e, "parameter \"" + key + "\" is not a finite float");
      return float(x.number);
    };
    LobeParam lp;
    switch (p.type) {
      case json_lite::Value::Type::Number: lp.numbers.push_back(number(p)); break;
      case json_lite::Value::Type::String: lp.text = p.string; break;
      case json_lite::Value::Type::Array:
        if (p.array.empty() || p.array.size() > 16)
          junk("an array of " + std::to_string(p.array.size()) + " elements");
        for (const json_lite::Value& x : p.array) {
          if (x.type != json_lite::Value::Type::Number) junk(std::string("an array holding ") + x.type_name());
          lp.numbers.push_back(number(x));
        }
        break;
      default: junk(p.type_name());
    }
    if (m->lobe_params.count(key)) ctx.fail(e, "parameter \"" + key + "\" is given twice");
    // The measured lobe's data file: a path relative to the glTF file,
    // checked like a buffer URI and stored resolved (absolute).
    if (m->lobe == "measured" && key == "file") {
      if (lp.text.empty()) ctx.fail(e, "parameter \"file\" must be a string: the path of a .binary or .csv file");
      lp.text = resolve_data_file(ctx, e, "file", lp.text);
    }
    m->lobe_params[key] = std::move(lp);
  }
  if (m->lobe == "measured" && !m->lobe_params.count("file"))
    ctx.fail(e, "lobe \"measured\" needs \"file\": the path of a MERL .binary or odraz .csv file");
}

// KHR_materials_pbrSpecularGlossiness onto metallic-roughness, as Khronos'
// conversion does (glTF repository, extensions/2.0/Archived/
// KHR_materials_pbrSpecularGlossiness/examples/convert-between-workflows,
// js/three.pbrUtilities.js): with dielectric F0 = 0.04, perceived brightness
// P(c) = sqrt(0.299 r^2 + 0.587 g^2 + 0.114 b^2) and s_max = max(specular),
//   metallic = 0 if P(specular) < 0.04, else the root in [0, 1] of
//     0.04 m^2 + (P(diffuse) (1 - s_max) / 0.96 + P(specular) - 0.08) m + 0.04 - P(specular) = 0,
//   base = lerp(diffuse (1 - s_max) / 0.96 / max(1 - m, eps),
//               (specular - 0.04 (1 - m)) / max(m, eps), m^2), clamped to [0, 1],
//   alpha = diffuseFactor.a, roughness = 1 - glossiness.
// Textures: diffuseTexture becomes the base colour texture (exact where
// metallic is 0, which holds for every texel when P(specular) < 0.04; else
// the factors' conversion is applied to it, an approximation, warned about);
// specularGlossinessTexture's alpha (glossiness) is baked into a
// metallic-roughness image (G = 1 - glossinessFactor x A, B = 1), exact; its
// RGB (specular colour) is not used (warned about).
struct SpecGloss {
  Spectrum base{1.0f};
  float metallic = 0.0f;
};
SpecGloss spec_gloss_to_metal_rough(Spectrum diffuse, Spectrum specular) {
  constexpr float kF0 = 0.04f, kEps = 1e-6f;
  auto brightness = [](Spectrum c) {
    return std::sqrt(0.299f * c.r * c.r + 0.587f * c.g * c.g + 0.114f * c.b * c.b);
  };
  const float one_minus_s = 1.0f - std::max({specular.r, specular.g, specular.b});
  const float pd = brightness(diffuse), ps = brightness(specular);
  float m = 0.0f;
  if (ps >= kF0) {
    const float a = kF0, b = pd * one_minus_s / (1.0f - kF0) + ps - 2.0f * kF0, c = kF0 - ps;
    // Guard: D >= 0 since c <= 0; max() against rounding.
    const float d = std::max(b * b - 4.0f * a * c, 0.0f);
    m = std::clamp((-b + std::sqrt(d)) / (2.0f * a), 0.0f, 1.0f);
  }
  const Spectrum from_diffuse = diffuse * (one_minus_s / (1.0f - kF0) / std::max(1.0f - m, kEps));
  const Spectrum from_specular = (specular - Spectrum(kF0 * (1.0f - m))) / std::max(m, kEps);
  SpecGloss out;
  out.base = glm::clamp(glm::mix(from_diffuse, from_specular, m * m), Spectrum(0.0f), Spectrum(1.0f));
  out.metallic = m;
  return out;
}

void read_spec_gloss(LoadContext& ctx, const std::string& elem, const tinygltf::Value& v, Material* m) {
  ValueReader rd{ctx, elem};
  const std::string x = "KHR_materials_pbrSpecularGlossiness.";
  const auto diffuse = rd.numbers(v, "diffuseFactor", {1.0, 1.0, 1.0, 1.0}, 4, x + "diffuseFactor", 0.0, 1.0);
  const auto specular = rd.numbers(v, "specularFactor", {1.0, 1.0, 1.0}, 3, x + "specularFactor", 0.0, 1.0);
  const float gloss = float(rd.number(v, "glossinessFactor", 1.0, x + "glossinessFactor", 0.0, 1.0));
  const Spectrum d{float(diffuse[0]), float(diffuse[1]), float(diffuse[2])};
  const SpecGloss mr = spec_gloss_to_metal_rough(d, rgb(specular));
  m->base_color = mr.base;
  m->alpha = float(diffuse[3]);
  m->metallic = mr.metallic;
  m->roughness = 1.0f - gloss;
  m->base_color_texture = texture_from_value(ctx, elem, "diffuseTexture", v);
  m->metallic_roughness_texture = TextureRef{};
  if (m->base_color_texture.valid()) {
    // base = diffuse x k for metallic 0: the factor carries k.
    if (mr.metallic > 0.0f)
      ctx.warn(elem + ": KHR_materials_pbrSpecularGlossiness diffuseTexture with a metallic conversion (" +
               std::to_string(mr.metallic) + ") is approximated (the factors' conversion applied to the texture)");
    const float k = (1.0f - std::max({float(specular[0]), float(specular[1]), float(specular[2])})) / 0.96f;
    if (mr.metallic == 0.0f) m->base_color = glm::clamp(d * k, Spectrum(0.0f), Spectrum(1.0f));
  }
  const TextureRef sg = texture_from_value(ctx, elem, "specularGlossinessTexture", v);
  if (sg.valid()) {
    ctx.warn(elem + ": KHR_materials_pbrSpecularGlossiness specularGlossinessTexture: its glossiness (A) is used, "
                    "its specular colour (RGB) is not");
    // Bake roughness = 1 - glossinessFactor x A into G, metallic into the factor (B = 1).
    const Image& src = ctx.scene->images[size_t(sg.image)];
    Image baked;
    baked.name = src.name + " (roughness from glossiness)";
    baked.width = src.width;
    baked.height = src.height;
    baked.channels = 3;
    const size_t n = size_t(src.width) * size_t(src.height);
    ctx.charge(n * 3 * sizeof(float), elem + " specularGlossinessTexture");
    baked.texels.assign(n * 3, 1.0f);
    for (size_t t = 0; t < n; ++t) {
      const float a = src.channels == 4 ? src.texels[t * 4 + 3] : 1.0f;
      baked.texels[t * 3 + 1] = 1.0f - gloss * a;
    }
    ctx.scene->images.push_back(std::move(baked));
    m->metallic_roughness_texture = sg;
    m->metallic_roughness_texture.image = int(ctx.scene->images.size() - 1);
    m->roughness = 1.0f;
  }
}

}  // namespace

int convert_material(LoadContext& ctx, int index) {
  if (auto it = ctx.material_map.find(index); it != ctx.material_map.end()) return it->second;
  const auto& mats = ctx.model->materials;
  if (index < 0 || size_t(index) >= mats.size())
    ctx.fail("material index " + std::to_string(index),
             "does not exist (the file has " + std::to_string(mats.size()) + " materials)");
  const tinygltf::Material& g = mats[size_t(index)];
  const std::string elem = element_name("material", index, g.name);
  ValueReader rd{ctx, elem};
  Material m;
  m.name = !g.name.empty() ? g.name : "material " + std::to_string(index);

  // ---- core: pbrMetallicRoughness -------------------------------------------
  const auto& pbr = g.pbrMetallicRoughness;
  if (pbr.baseColorFactor.size() != 4) ctx.fail(elem, "pbrMetallicRoughness.baseColorFactor must have 4 numbers");
  for (int i = 0; i < 4; ++i) {
    const double c = pbr.baseColorFactor[size_t(i)];
    if (!(c >= 0.0 && c <= 1.0)) ctx.fail(elem, "pbrMetallicRoughness.baseColorFactor components must lie in [0, 1]");
  }
  m.base_color = Spectrum(float(pbr.baseColorFactor[0]), float(pbr.baseColorFactor[1]), float(pbr.baseColorFactor[2]));
  m.alpha = float(pbr.baseColorFactor[3]);
  if (!(pbr.metallicFactor >= 0.0 && pbr.metallicFactor <= 1.0))
    ctx.fail(elem, "pbrMetallicRoughness.metallicFactor must lie in [0, 1]");
  if (!(pbr.roughnessFactor >= 0.0 && pbr.roughnessFactor <= 1.0))
    ctx.fail(elem, "pbrMetallicRoughness.roughnessFactor must lie in [0, 1]");
  m.metallic = float(pbr.metallicFactor);
  m.roughness = float(pbr.roughnessFactor);
  m.base_color_texture = texture_from_info(ctx, elem, "baseColorTexture", pbr.baseColorTexture);
  m.metallic_roughness_texture = texture_from_info(ctx, elem, "metallicRoughnessTexture", pbr.metallicRoughnessTexture);

  if (g.normalTexture.index >= 0) {
    const auto& n = g.normalTexture;
    m.normal_texture = make_texture(ctx, elem, "normalTexture", n.index, n.texCoord,
                                    find_ext(n.extensions, "KHR_texture_transform"));
    if (!std::isfinite(n.scale)) ctx.fail(elem, "normalTexture.scale must be finite");
    m.normal_texture.scale = float(n.scale);
  }
  if (g.occlusionTexture.index >= 0) {
    const auto& o = g.occlusionTexture;
    m.occlusion_texture = make_texture(ctx, elem, "occlusionTexture", o.index, o.texCoord,
                                       find_ext(o.extensions, "KHR_texture_transform"));
    if (!(o.strength >= 0.0 && o.strength <= 1.0)) ctx.fail(elem, "occlusionTexture.strength must lie in [0, 1]");
    m.occlusion_texture.scale = float(o.strength);
  }
  if (g.emissiveFactor.size() != 3) ctx.fail(elem, "emissiveFactor must have 3 numbers");
  for (int i = 0; i < 3; ++i)
    if (!(g.emissiveFactor[size_t(i)] >= 0.0 && g.emissiveFactor[size_t(i)] <= 1.0))
      ctx.fail(elem, "emissiveFactor components must lie in [0, 1] (use KHR_materials_emissive_strength for more)");
  m.emissive = rgb(g.emissiveFactor);
  m.emissive_texture = texture_from_info(ctx, elem, "emissiveTexture", g.emissiveTexture);
  m.double_sided = g.doubleSided;
  if (g.alphaMode == "OPAQUE") m.alpha_mode = AlphaMode::Opaque;
  else if (g.alphaMode == "MASK") m.alpha_mode = AlphaMode::Mask;
  else if (g.alphaMode == "BLEND") m.alpha_mode = AlphaMode::Blend;
  else ctx.fail(elem, "alphaMode \"" + g.alphaMode + "\" is not OPAQUE, MASK or BLEND");
  if (!(g.alphaCutoff >= 0.0) || !std::isfinite(g.alphaCutoff)) ctx.fail(elem, "alphaCutoff must be >= 0");
  m.alpha_cutoff = float(g.alphaCutoff);

  // ---- extensions ---------------------------------------------------------------
  for (const auto& [name, v] : g.extensions) {
    if (!v.IsObject()) ctx.fail(elem, "extension " + name + " must be an object");
    const std::string x = name + ".";
    if (name == "KHR_materials_emissive_strength") {
      m.emissive *= float(rd.number(v, "emissiveStrength", 1.0, x + "emissiveStrength", 0.0));
    } else if (name == "KHR_materials_ior") {
      m.ior = float(rd.number(v, "ior", 1.5, x + "ior", 1.0));
    } else if (name == "KHR_materials_transmission") {
      m.transmission = float(rd.number(v, "transmissionFactor", 0.0, x + "transmissionFactor", 0.0, 1.0));
      m.transmission_texture = texture_from_value(ctx, elem, "transmissionTexture", v);
    } else if (name == "KHR_materials_volume") {
      m.thickness = float(rd.number(v, "thicknessFactor", 0.0, x + "thicknessFactor", 0.0));
      m.thickness_texture = texture_from_value(ctx, elem, "thicknessTexture", v);
      // Absent attenuationDistance means infinity (no absorption), stored as 0.
      if (v.Has("attenuationDistance")) {
        const double d = rd.number(v, "attenuationDistance", 0.0, x + "attenuationDistance", 0.0);
        if (!(d > 0.0)) ctx.fail(elem, x + "attenuationDistance must be > 0 (omit it for no absorption)");
        m.attenuation_distance = float(d);
      }
      m.attenuation_color = rgb(rd.numbers(v, "attenuationColor", {1.0, 1.0, 1.0}, 3, x + "attenuationColor", 0.0, 1.0));
      m.has_volume = m.thickness > 0.0f;
    } else if (name == "KHR_materials_specular") {
      m.specular = float(rd.number(v, "specularFactor", 1.0, x + "specularFactor", 0.0, 1.0));
      m.specular_texture = texture_from_value(ctx, elem, "specularTexture", v);
      m.specular_color = rgb(rd.numbers(v, "specularColorFactor", {1.0, 1.0, 1.0}, 3, x + "specularColorFactor", 0.0));
      m.specular_color_texture = texture_from_value(ctx, elem, "specularColorTexture", v);
    } else if (name == "KHR_materials_anisotropy") {
      m.anisotropy_strength = float(rd.number(v, "anisotropyStrength", 0.0, x + "anisotropyStrength", 0.0, 1.0));
      m.anisotropy_rotation = float(rd.number(v, "anisotropyRotation", 0.0, x + "anisotropyRotation"));
      m.anisotropy_texture = texture_from_value(ctx, elem, "anisotropyTexture", v);
    } else if (name == "KHR_materials_dispersion") {
      m.dispersion = float(rd.number(v, "dispersion", 0.0, x + "dispersion", 0.0));
    } else if (name == "KHR_materials_clearcoat") {
      m.clearcoat = float(rd.number(v, "clearcoatFactor", 0.0, x + "clearcoatFactor", 0.0, 1.0));
      m.clearcoat_texture = texture_from_value(ctx, elem, "clearcoatTexture", v);
      m.clearcoat_roughness =
          float(rd.number(v, "clearcoatRoughnessFactor", 0.0, x + "clearcoatRoughnessFactor", 0.0, 1.0));
      m.clearcoat_roughness_texture = texture_from_value(ctx, elem, "clearcoatRoughnessTexture", v);
      m.clearcoat_normal_texture = texture_from_value(ctx, elem, "clearcoatNormalTexture", v);
      if (m.clearcoat_normal_texture.valid())
        m.clearcoat_normal_texture.scale = float(
            rd.number(v.Get("clearcoatNormalTexture"), "scale", 1.0, x + "clearcoatNormalTexture.scale"));
    } else if (name == "KHR_materials_sheen") {
      m.sheen_color = rgb(rd.numbers(v, "sheenColorFactor", {0.0, 0.0, 0.0}, 3, x + "sheenColorFactor", 0.0, 1.0));
      m.sheen_color_texture = texture_from_value(ctx, elem, "sheenColorTexture", v);
      m.sheen_roughness = float(rd.number(v, "sheenRoughnessFactor", 0.0, x + "sheenRoughnessFactor", 0.0, 1.0));
      m.sheen_roughness_texture = texture_from_value(ctx, elem, "sheenRoughnessTexture", v);
    } else if (name == "KHR_materials_diffuse_transmission") {
      m.diffuse_transmission =
          float(rd.number(v, "diffuseTransmissionFactor", 0.0, x + "diffuseTransmissionFactor", 0.0, 1.0));
      m.diffuse_transmission_texture = texture_from_value(ctx, elem, "diffuseTransmissionTexture", v);
      m.diffuse_transmission_color = rgb(rd.numbers(v, "diffuseTransmissionColorFactor", {1.0, 1.0, 1.0}, 3,
                                                    x + "diffuseTransmissionColorFactor", 0.0, 1.0));
      m.diffuse_transmission_color_texture = texture_from_value(ctx, elem, "diffuseTransmissionColorTexture", v);
    } else if (name == "KHR_materials_iridescence") {
      m.iridescence = float(rd.number(v, "iridescenceFactor", 0.0, x + "iridescenceFactor", 0.0, 1.0));
      m.iridescence_texture = texture_from_value(ctx, elem, "iridescenceTexture", v);
      m.iridescence_ior = float(rd.number(v, "iridescenceIor", 1.3, x + "iridescenceIor", 1.0, 1e3));
      m.iridescence_thickness_min =
          float(rd.number(v, "iridescenceThicknessMinimum", 100.0, x + "iridescenceThicknessMinimum", 0.0, 1e5));
      m.iridescence_thickness_max =
          float(rd.number(v, "iridescenceThicknessMaximum", 400.0, x + "iridescenceThicknessMaximum", 0.0, 1e5));
      m.iridescence_thickness_texture = texture_from_value(ctx, elem, "iridescenceThicknessTexture", v);
    } else if (name == "KHR_materials_pbrSpecularGlossiness") {
      read_spec_gloss(ctx, elem, v, &m);
    } else if (name == "KHR_materials_unlit") {
      m.unlit = true;
    } else if (name == "ODRAZ_materials_bsdf") {
      read_lobe(ctx, elem, g, &m);
    } else {
      continue;  // unsupported optional extensions: warned about once per file
    }
    m.extensions.push_back(name);
  }

  ctx.scene->materials.push_back(std::move(m));
  const int out = int(ctx.scene->materials.size() - 1);
  ctx.material_map[index] = out;
  return out;
}

}  // namespace odraz::scene::detail
