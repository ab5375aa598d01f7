// render/texture.h: texture lookups for materials and emitters.
//
// A lookup: uv from the TextureRef's TEXCOORD set, then KHR_texture_transform
// (uv' = M (u, v, 1)), then the wrap modes (repeat, clamp-to-edge, mirrored
// repeat) and bilinear (or nearest) filtering with texel centres at
// ((i + 0.5) / w, (j + 0.5) / h); glTF's uv (0, 0) is the top-left corner of
// the image, whose first row is the top one, so row j = v h.
// Colour roles (scene::Material::srgb_textures()) are sRGB-encoded in
// glTF: their images are decoded to linear once, when the Textures object is
// built, and filtering happens on linear values (alpha stays linear).
//
// Minification: each image used by a material gets a mip pyramid (level l+1
// the 2 x 2 box average of level l, width and height halved and rounded down,
// at least 1; an odd last row or column is averaged into its neighbour's
// texel by clamping). A lookup at a shading point reads the level of its
// footprint: the ray cone's width at the point (SurfacePoint::footprint) in
// texels of level 0, lod = log2(footprint * s), where s is the root mean
// square of the texel-space lengths of the two gradient rows of
// (u, v) -> texels (the transform's linear part times the uv gradients along
// the triangle, SurfacePoint::grad_uv). lod <= 0 magnifies (the sampler's
// magFilter on level 0); above, the sampler's minFilter: trilinear
// (LINEAR_MIPMAP_LINEAR, also when minFilter is missing), the nearest level
// (*_MIPMAP_NEAREST) or level 0 alone (NEAREST, LINEAR).
#pragma once

#include <vector>

#include "geometry/geometry.h"
#include "odraz/math.h"
#include "scene/scene.h"

namespace odraz::render {

class Textures {
 public:
  Textures() = default;
  // Keeps pointers into `scene` (which must outlive it) and into its own
  // decoded copies: movable, not copyable.
  explicit Textures(const scene::Scene& scene);
  Textures(const Textures&) = delete;
  Textures& operator=(const Textures&) = delete;
  Textures(Textures&&) = default;
  Textures& operator=(Textures&&) = default;

  // RGBA at the surface point's texture coordinates uv[0], uv[1]. One channel
  // is grey (g, g, g, 1), two are grey + alpha, three RGB with alpha 1.
  // Guard: an invalid reference or empty image gives (1, 1, 1, 1), the neutral
  // value of a factor-times-texture product.
  glm::vec4 lookup(const scene::TextureRef& ref, const Vec2 uv[2], bool srgb) const;
  // The same at a shading point, filtered over its footprint (see above);
  // with footprint 0 or zero uv gradients it equals lookup(ref, sp.uv, srgb).
  glm::vec4 lookup(const scene::TextureRef& ref, const geometry::SurfacePoint& sp, bool srgb) const;

  // The level of detail lookup(ref, sp, srgb) reads (exposed for tests):
  // log2 of the footprint in texels of level 0; -inf without a footprint.
  float level_of_detail(const scene::TextureRef& ref, const geometry::SurfacePoint& sp, bool srgb) const;
  // Number of levels of the pyramid lookup(ref, sp, srgb) reads (1: none).
  int levels(const scene::TextureRef& ref, bool srgb) const;

  // Mean of the first three channels' luminance over the whole image (for
  // light power estimates); 1 for an invalid reference.
  float mean_luminance(const scene::TextureRef& ref, bool srgb) const;

  // The uv after the texture transform (exposed for tests).
  static Vec2 transformed_uv(const scene::TextureRef& ref, const Vec2 uv[2]);

 private:
  struct Level {
    int width = 0, height = 0;
    const float* texels = nullptr;
  };
  struct Plane {
    int width = 0, height = 0, channels = 0;
    const float* texels = nullptr;  // into scene::Image::texels or linear_ below
    float mean_lum = 1.0f;
    std::vector<Level> levels;  // levels[0] is the image itself; empty: not built
  };
  const Plane* plane(int image, bool srgb) const;
  static void build_pyramid(Plane& p, std::vector<std::vector<float>>& storage);

  std::vector<Plane> raw_, decoded_;                // per scene image
  std::vector<std::vector<float>> decoded_storage_;  // sRGB-decoded copies (colour roles only)
  std::vector<std::vector<std::vector<float>>> mip_storage_;  // per scene image: levels 1.. of its pyramid
};

}  // namespace odraz::render
