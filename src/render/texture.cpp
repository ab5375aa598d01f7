// render/texture.cpp: see texture.h.
#include "render/texture.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "odraz/spectrum.h"

namespace odraz::render {
namespace {

// Texel coordinate of a continuous coordinate x in [texel units] under a wrap mode.
int wrap_index(int i, int n, scene::Wrap mode) {
  switch (mode) {
    case scene::Wrap::ClampToEdge: return std::clamp(i, 0, n - 1);
    case scene::Wrap::MirroredRepeat: {
      // Period 2n: 0..n-1 forwards, then n-1..0 backwards.
      const int p = 2 * n;
      int m = i % p;
      if (m < 0) m += p;
      return m < n ? m : p - 1 - m;
    }
    case scene::Wrap::Repeat:
    default: {
      int m = i % n;
      return m < 0 ? m + n : m;
    }
  }
}

// Guard: huge or non-finite uv would overflow the int conversion; reduce the
// coordinate modulo the wrap period first (clamp for clamp-to-edge).
float reduce(float x, int n, scene::Wrap mode) {
  if (!std::isfinite(x)) return 0.0f;
  const float period = mode == scene::Wrap::MirroredRepeat ? 2.0f * float(n) : float(n);
  if (mode == scene::Wrap::ClampToEdge) return std::clamp(x, -1.0f, float(n) + 1.0f);
  if (std::abs(x) > 1e6f) x = std::fmod(x, period);
  return x;
}

}  // namespace

Textures::Textures(const scene::Scene& scene) {
  const size_t n = scene.images.size();
  raw_.resize(n);
  decoded_.resize(n);
  decoded_storage_.resize(n);
  std::vector<bool> colour(n, false);
  auto mark = [&](const scene::TextureRef& r) {
    if (r.valid() && size_t(r.image) < n) colour[size_t(r.image)] = true;
  };
  for (const scene::Material& m : scene.materials) {
    for (const scene::TextureRef* r : m.srgb_textures()) mark(*r);
  }
  auto mean_lum = [](const float* t, int w, int h, int c) {
    if (w <= 0 || h <= 0 || c <= 0) return 1.0f;
    double s = 0.0;
    const size_t count = size_t(w) * size_t(h);
    for (size_t i = 0; i < count; ++i) {
      const float* p = t + i * size_t(c);
      const Spectrum rgb = c >= 3 ? Spectrum(p[0], p[1], p[2]) : Spectrum(p[0]);
      s += luminance(rgb);
    }
    return float(s / double(count));
  };
  for (size_t i = 0; i < n; ++i) {
    const scene::Image& im = scene.images[i];
    const bool ok = im.width > 0 && im.height > 0 && im.channels >= 1 && im.channels <= 4 &&
                    im.texels.size() >= size_t(im.width) * size_t(im.height) * size_t(im.channels);
    if (!ok) continue;  // Guard: a malformed image behaves as "no texture"
    raw_[i] = {im.width, im.height, im.channels, im.texels.data(), 1.0f, {}};
    raw_[i].mean_lum = mean_lum(im.texels.data(), im.width, im.height, im.channels);
    if (!colour[i]) continue;
    std::vector<float>& d = decoded_storage_[i];
    d = im.texels;
    // Alpha (channel 4 of RGBA, channel 2 of grey + alpha) stays linear.
    const int colour_channels = im.channels == 2 || im.channels == 4 ? im.channels - 1 : im.channels;
    for (size_t p = 0; p < d.size(); p += size_t(im.channels))
      for (int c = 0; c < colour_channels; ++c) d[p + size_t(c)] = srgb_to_linear(std::clamp(d[p + size_t(c)], 0.0f, 1.0f));
    decoded_[i] = {im.width, im.height, im.channels, d.data(), 1.0f, {}};
    decoded_[i].mean_lum = mean_lum(d.data(), im.width, im.height, im.channels);
  }
  // One pyramid per image, for the plane its lookups read: the decoded one
  // of a colour image, else the stored values.
  mip_storage_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    Plane& p = decoded_[i].texels ? decoded_[i] : raw_[i];
    if (p.texels) build_pyramid(p, mip_storage_[i]);
  }
}

void Textures::build_pyramid(Plane& p, std::vector<std::vector<float>>& storage) {
  const size_t c = size_t(p.channels);
  p.levels.push_back({p.width, p.height, p.texels});
  storage.clear();
  // Levels until 1 x 1; each a 2 x 2 box average of the one above (an odd
  // last column or row is clamped into its neighbour's texel).
  while (p.levels.back().width > 1 || p.levels.back().height > 1) {
    const Level src = p.levels.back();
    const int w = std::max(1, src.width / 2), h = std::max(1, src.height / 2);
    std::vector<float> dst(size_t(w) * size_t(h) * c);
    for (int y = 0; y < h; ++y) {
      const int ya = std::min(2 * y, src.height - 1), yb = std::min(2 * y + 1, src.height - 1);
      for (int x = 0; x < w; ++x) {
        const int xa = std::min(2 * x, src.width - 1), xb = std::min(2 * x + 1, src.width - 1);
        for (size_t k = 0; k < c; ++k) {
          auto at = [&](int xx, int yy) { return src.texels[(size_t(yy) * size_t(src.width) + size_t(xx)) * c + k]; };
          dst[(size_t(y) * size_t(w) + size_t(x)) * c + k] = 0.25f * (at(xa, ya) + at(xb, ya) + at(xa, yb) + at(xb, yb));
        }
      }
    }
    storage.push_back(std::move(dst));
    p.levels.push_back({w, h, storage.back().data()});
  }
}

const Textures::Plane* Textures::plane(int image, bool srgb) const {
  if (image < 0 || size_t(image) >= raw_.size()) return nullptr;
  const Plane* p = srgb && decoded_[size_t(image)].texels ? &decoded_[size_t(image)] : &raw_[size_t(image)];
  return p->texels ? p : nullptr;
}

Vec2 Textures::transformed_uv(const scene::TextureRef& ref, const Vec2 uv[2]) {
  const Vec2 t = uv[std::clamp(ref.texcoord, 0, 1)];
  const glm::vec3 r = ref.transform * glm::vec3(t.x, t.y, 1.0f);
  return {r.x, r.y};
}

float Textures::mean_luminance(const scene::TextureRef& ref, bool srgb) const {
  const Plane* p = ref.valid() ? plane(ref.image, srgb) : nullptr;
  return p ? p->mean_lum : 1.0f;
}

namespace {

// One level read at texture coordinates st (level 0's [0, 1] units) with a
// texel filter and the reference's wrap modes.
glm::vec4 sample_level(const float* texels, int w, int h, int c, Vec2 st, scene::Filter filter,
                       const scene::TextureRef& ref) {
  auto texel = [&](int x, int y) {
    const float* t = texels + (size_t(y) * size_t(w) + size_t(x)) * size_t(c);
    switch (c) {
      case 1: return glm::vec4(t[0], t[0], t[0], 1.0f);
      case 2: return glm::vec4(t[0], t[0], t[0], t[1]);
      case 3: return glm::vec4(t[0], t[1], t[2], 1.0f);
      default: return glm::vec4(t[0], t[1], t[2], t[3]);
    }
  };
  const float x = reduce(st.x * float(w), w, ref.wrap_s);
  const float y = reduce(st.y * float(h), h, ref.wrap_t);
  if (filter == scene::Filter::Nearest) {
    const int ix = wrap_index(int(std::floor(x)), w, ref.wrap_s);
    const int iy = wrap_index(int(std::floor(y)), h, ref.wrap_t);
    return texel(ix, iy);
  }
  // Bilinear between the four nearest texel centres.
  const float fx = x - 0.5f, fy = y - 0.5f;
  const float x0f = std::floor(fx), y0f = std::floor(fy);
  const float tx = fx - x0f, ty = fy - y0f;
  const int x0 = int(x0f), y0 = int(y0f);
  const int xa = wrap_index(x0, w, ref.wrap_s), xb = wrap_index(x0 + 1, w, ref.wrap_s);
  const int ya = wrap_index(y0, h, ref.wrap_t), yb = wrap_index(y0 + 1, h, ref.wrap_t);
  return (1.0f - ty) * ((1.0f - tx) * texel(xa, ya) + tx * texel(xb, ya)) +
         ty * ((1.0f - tx) * texel(xa, yb) + tx * texel(xb, yb));
}

}  // namespace

glm::vec4 Textures::lookup(const scene::TextureRef& ref, const Vec2 uv[2], bool srgb) const {
  const Plane* p = ref.valid() ? plane(ref.image, srgb) : nullptr;
  if (!p) return glm::vec4(1.0f);
  return sample_level(p->texels, p->width, p->height, p->channels, transformed_uv(ref, uv), ref.filter, ref);
}

int Textures::levels(const scene::TextureRef& ref, bool srgb) const {
  const Plane* p = ref.valid() ? plane(ref.image, srgb) : nullptr;
  return p ? std::max(1, int(p->levels.size())) : 1;
}

float Textures::level_of_detail(const scene::TextureRef& ref, const geometry::SurfacePoint& sp, bool srgb) const {
  const Plane* p = ref.valid() ? plane(ref.image, srgb) : nullptr;
  if (!p || !(sp.footprint > 0.0f) || !std::isfinite(sp.footprint)) return -std::numeric_limits<float>::infinity();
  const int k = std::clamp(ref.texcoord, 0, 1);
  const Vec3 gu = sp.grad_uv[k][0], gv = sp.grad_uv[k][1];
  // Rows of d(texel x, texel y)/dp: the transform's linear part (glm is
  // column-major: r.x = T[0][0] u + T[1][0] v + T[2][0]) times the gradients.
  const glm::mat3& T = ref.transform;
  const Vec3 a = float(p->width) * (T[0][0] * gu + T[1][0] * gv);
  const Vec3 b = float(p->height) * (T[0][1] * gu + T[1][1] * gv);
  const float s2 = 0.5f * (glm::dot(a, a) + glm::dot(b, b));
  const float texels = sp.footprint * std::sqrt(s2);
  // Guard: zero gradients (no uv, a degenerate triangle) or an overflow read level 0.
  if (!(texels > 0.0f) || !std::isfinite(texels)) return -std::numeric_limits<float>::infinity();
  return std::log2(texels);
}

glm::vec4 Textures::lookup(const scene::TextureRef& ref, const geometry::SurfacePoint& sp, bool srgb) const {
  const Plane* p = ref.valid() ? plane(ref.image, srgb) : nullptr;
  if (!p) return glm::vec4(1.0f);
  const Vec2 st = transformed_uv(ref, sp.uv);
  const float lod = level_of_detail(ref, sp, srgb);
  const int top = int(p->levels.size()) - 1;
  if (!(lod > 0.0f) || top <= 0 || ref.mip_filter == scene::MipFilter::None) {
    // Magnification (or a sampler without mipmaps, or no pyramid): level 0.
    return sample_level(p->texels, p->width, p->height, p->channels, st, lod > 0.0f ? ref.min_filter : ref.filter, ref);
  }
  auto at = [&](int l) {
    const Level& L = p->levels[size_t(std::clamp(l, 0, top))];
    return sample_level(L.texels, L.width, L.height, p->channels, st, ref.min_filter, ref);
  };
  if (ref.mip_filter == scene::MipFilter::Nearest) return at(int(std::lround(std::min(lod, float(top)))));
  if (lod >= float(top)) return at(top);
  const int l0 = int(std::floor(lod));
  const float t = lod - float(l0);
  return (1.0f - t) * at(l0) + t * at(l0 + 1);
}

}  // namespace odraz::render
