// scene/gltf_webp.cpp: EXT_texture_webp images, decoded with libwebp
// (Debian: libwebp-dev). glTF images reach the loader as encoded bytes
// (gltf_materials.cpp decodes the core formats with tinygltf's stb_image);
// WebP ones, told apart by their RIFF "WEBP" header, come here instead.
// Compiled only with ODRAZ_WITH_WEBP (its library found; CMakeLists.txt).
#if ODRAZ_WITH_WEBP
#include <cstring>
#include <string>
#include <vector>

#include <webp/decode.h>

#include "scene/gltf_internal.h"

namespace odraz::scene::detail {

bool is_webp(const unsigned char* b, size_t n) {
  // RIFF container: "RIFF", 32-bit size, "WEBP" (RFC 9649, section 2.4).
  return n >= 12 && std::memcmp(b, "RIFF", 4) == 0 && std::memcmp(b + 8, "WEBP", 4) == 0;
}

bool webp_size(const unsigned char* b, size_t n, uint64_t* w, uint64_t* h) {
  int iw = 0, ih = 0;
  if (!WebPGetInfo(b, n, &iw, &ih)) return false;
  *w = uint64_t(iw);
  *h = uint64_t(ih);
  return true;
}

bool decode_webp(const unsigned char* b, size_t n, int* w, int* h, std::vector<unsigned char>* rgba) {
  // RGBA8 whatever the stream holds (lossy VP8 has no alpha: A = 255).
  uint8_t* p = WebPDecodeRGBA(b, n, w, h);
  if (!p) return false;
  rgba->assign(p, p + size_t(*w) * size_t(*h) * 4);
  WebPFree(p);
  return true;
}

bool webp_data_uri(const std::string& uri, std::vector<unsigned char>* out) {
  // RFC 2397 data: URI, base64 (RFC 4648 alphabet, '=' padding).
  static const std::string head = "data:image/webp;base64,";
  if (uri.compare(0, head.size(), head) != 0) return false;
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  out->clear();
  uint32_t acc = 0;
  int bits = 0;
  size_t i = head.size();
  for (; i < uri.size() && uri[i] != '='; ++i) {
    const int v = value(uri[i]);
    if (v < 0) return false;
    acc = (acc << 6) | uint32_t(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out->push_back(static_cast<unsigned char>((acc >> bits) & 0xFF));
    }
  }
  for (; i < uri.size(); ++i)
    if (uri[i] != '=') return false;
  return !out->empty();
}

}  // namespace odraz::scene::detail

#endif  // ODRAZ_WITH_WEBP
