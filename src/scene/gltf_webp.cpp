// scene/gltf_webp.cpp: EXT_texture_webp images, decoded with libwebp
// (Debian: libwebp-dev). glTF images reach the loader as encoded bytes
// (gltf_materials.cpp decodes the core formats with tinygltf's stb_image);
// WebP ones, told apart by their RIFF "WEBP" header, come here instead.
// Compiled only with ODRAZ_WITH_WEBP (its library found; CMakeLists.txt).
#if ODRAZ_WITH_WEBP
#include <cstring>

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

}  // namespace odraz::scene::detail

#endif  // ODRAZ_WITH_WEBP
