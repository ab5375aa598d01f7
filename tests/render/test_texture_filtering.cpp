// Tests of texture filtering (render/texture.h: mip pyramids, the level of
// detail from a shading point's footprint and uv gradients, the sampler's
// minFilter; geometry.h: SurfacePoint::grad_uv; integrator.h: the pixel cone
// carried along the path) and of its effect on a render: at equal samples a
// filtered render of a far checkerboard is closer to the converged
// (box-filtered pixel) reference than a point-sampled one.
#include <gtest/gtest.h>

#include <cmath>
#include <variant>
#include <vector>

#include "render/camera.h"
#include "render/procedural.h"
#include "render/render_test_util.h"
#include "render/texture.h"

using namespace odraz;
using namespace odraz::render;

namespace {

// A scene holding one grey image w x h (values v(x, y)), referenced by
// material 0's base colour when `colour` (a colour role: its lookups are
// sRGB-decoded, srgb = true), else by its metallic-roughness texture (read as
// stored, srgb = false); ref(s) is that reference.
template <class V>
scene::Scene one_image(int w, int h, V&& v, bool colour = false) {
  scene::Scene s;
  scene::Image im;
  im.width = w, im.height = h, im.channels = 1;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) im.texels.push_back(v(x, y));
  s.images.push_back(im);
  scene::Material m = procedural::lambert_material(Spectrum(1.0f));
  (colour ? m.base_color_texture : m.metallic_roughness_texture).image = 0;
  s.materials.push_back(m);
  return s;
}

const scene::TextureRef& ref_of(const scene::Scene& s) { return s.materials[0].metallic_roughness_texture; }

// A shading point with uv, gradients |grad u| = |grad v| = 1 / world unit
// along x and z (TEXCOORD_0 and _1 alike) and a footprint.
geometry::SurfacePoint point(Vec2 uv, float footprint) {
  geometry::SurfacePoint sp;
  sp.uv[0] = sp.uv[1] = uv;
  sp.grad_uv[0][0] = sp.grad_uv[1][0] = Vec3(1.0f, 0.0f, 0.0f);
  sp.grad_uv[0][1] = sp.grad_uv[1][1] = Vec3(0.0f, 0.0f, 1.0f);
  sp.footprint = footprint;
  sp.material = 0;
  return sp;
}

float checker(int x, int y) { return float((x + y) % 2); }

}  // namespace

// The pyramid of a 8 x 4 image: 8x4, 4x2, 2x1, 1x1; the top level is the
// image's mean (box averages of box averages of a power-of-two image).
TEST(TextureFiltering, PyramidLevelsAreBoxAverages) {
  const scene::Scene s = one_image(8, 4, [](int x, int y) { return float(x + 8 * y) / 31.0f; });
  const Textures tex(s);
  const scene::TextureRef& ref = ref_of(s);
  EXPECT_EQ(tex.levels(ref, false), 4);
  // A footprint far beyond the image reads the 1 x 1 level: the mean, 0.5.
  const glm::vec4 top = tex.lookup(ref, point(Vec2(0.3f, 0.6f), 1e3f), false);
  EXPECT_NEAR(top.r, 0.5f, 1e-6f);
  EXPECT_EQ(top.a, 1.0f);
  // A checkerboard of 1-texel squares is uniform 0.5 from level 1 on.
  const scene::Scene c = one_image(16, 16, checker);
  const Textures ct(c);
  for (float fp : {2.0f / 16.0f, 4.0f / 16.0f, 1.0f})
    for (Vec2 uv : {Vec2(0.1f, 0.2f), Vec2(0.77f, 0.31f)})
      EXPECT_NEAR(ct.lookup(ref_of(c), point(uv, fp), false).r, 0.5f, 1e-6f) << fp;
}

// lod = log2(footprint x texels per world unit), with the texture
// transform's scale and the TEXCOORD set's gradients.
TEST(TextureFiltering, LevelOfDetailFollowsFootprintGradientsAndTransform) {
  scene::Scene s = one_image(64, 64, checker);
  const Textures tex(s);
  scene::TextureRef ref = ref_of(s);
  EXPECT_NEAR(tex.level_of_detail(ref, point(Vec2(0.5f), 1.0f / 64.0f), false), 0.0f, 1e-5f);
  EXPECT_NEAR(tex.level_of_detail(ref, point(Vec2(0.5f), 8.0f / 64.0f), false), 3.0f, 1e-5f);
  ref.transform = glm::mat3(4.0f, 0.0f, 0.0f, 0.0f, 4.0f, 0.0f, 0.0f, 0.0f, 1.0f);  // uv x 4
  EXPECT_NEAR(tex.level_of_detail(ref, point(Vec2(0.5f), 8.0f / 64.0f), false), 5.0f, 1e-5f);
  // Anisotropic gradients: the root mean square of the two rows.
  ref.transform = glm::mat3(1.0f);
  geometry::SurfacePoint sp = point(Vec2(0.5f), 1.0f / 64.0f);
  sp.grad_uv[0][1] = Vec3(0.0f, 0.0f, 7.0f);  // |grad v| = 7: sqrt((1 + 49) / 2) = 5
  EXPECT_NEAR(tex.level_of_detail(ref, sp, false), std::log2(5.0f), 1e-5f);
  ref.texcoord = 1;  // TEXCOORD_1's gradients (unchanged there: 1)
  EXPECT_NEAR(tex.level_of_detail(ref, sp, false), 0.0f, 1e-5f);
  // No footprint, or zero gradients: no level (lookups read level 0).
  EXPECT_TRUE(std::isinf(tex.level_of_detail(ref, point(Vec2(0.5f), 0.0f), false)));
  geometry::SurfacePoint flat = point(Vec2(0.5f), 1.0f);
  flat.grad_uv[1][0] = flat.grad_uv[1][1] = Vec3(0.0f);
  EXPECT_TRUE(std::isinf(tex.level_of_detail(ref, flat, false)));
}

// Trilinear blends the two levels around lod; MIPMAP_NEAREST takes the
// nearest level; NEAREST / LINEAR minFilters (no mipmaps) read level 0; a
// point with no footprint reads level 0 with the magFilter, exactly the
// plain uv lookup.
TEST(TextureFiltering, MinFilterModes) {
  // Column x has value x / 7 on an 8 x 8 image: level 1 averages column
  // pairs (means (2k + 0.5) / 7), level 2 quadruples ((4k + 1.5) / 7).
  const scene::Scene s = one_image(8, 8, [](int x, int) { return float(x) / 7.0f; });
  const Textures tex(s);
  scene::TextureRef ref = ref_of(s);
  const Vec2 uv(0.3f, 0.5f);
  auto level_value = [&](int level) {
    // Bilinear along x on the level's columns (constant in y).
    const int n = 8 >> level;
    const float fx = uv.x * float(n) - 0.5f;
    const int x0 = std::clamp(int(std::floor(fx)), 0, n - 1), x1 = std::min(x0 + 1, n - 1);
    const float t = fx - std::floor(fx);
    const int w = 1 << level;
    auto col = [&](int k) { return (float(w * k) + 0.5f * float(w - 1)) / 7.0f; };
    return (1.0f - t) * col(x0) + t * col(x1);
  };
  const float fp_lod15 = std::exp2(1.5f) / 8.0f;  // lod 1.5 on an 8-texel image
  EXPECT_NEAR(tex.lookup(ref, point(uv, fp_lod15), false).r, 0.5f * (level_value(1) + level_value(2)), 1e-5f);
  ref.mip_filter = scene::MipFilter::Nearest;
  EXPECT_NEAR(tex.lookup(ref, point(uv, fp_lod15), false).r, level_value(2), 1e-5f);  // round(1.5) = 2
  EXPECT_NEAR(tex.lookup(ref, point(uv, std::exp2(1.2f) / 8.0f), false).r, level_value(1), 1e-5f);
  ref.mip_filter = scene::MipFilter::None;
  EXPECT_NEAR(tex.lookup(ref, point(uv, fp_lod15), false).r, level_value(0), 1e-5f);
  ref.min_filter = scene::Filter::Nearest;
  EXPECT_NEAR(tex.lookup(ref, point(uv, fp_lod15), false).r, 2.0f / 7.0f, 1e-6f);  // texel 2 of 8 at u = 0.3
  const Vec2 uvs[2] = {uv, uv};
  EXPECT_EQ(tex.lookup(ref, point(uv, 0.0f), false), tex.lookup(ref, uvs, false));
}

// The uv gradients of a triangle: a 2 x 4 quad (x, z) with uv 0..1 has
// |grad u| = 1/2 along x and |grad v| = 1/4 along z; none without uv.
TEST(TextureFiltering, SurfacePointGradients) {
  scene::Scene s;
  procedural::add_mesh(s, procedural::quad(Vec3(0.0f), Vec3(2.0f, 0.0f, 0.0f), Vec3(0.0f, 0.0f, 4.0f), -1));
  scene::Primitive bare = procedural::quad(Vec3(0.0f, -1.0f, 0.0f), Vec3(2.0f, 0.0f, 0.0f), Vec3(0.0f, 0.0f, 4.0f), -1);
  bare.texcoords[0].clear();
  procedural::add_mesh(s, bare);
  const geometry::Geometry g(s);
  for (float y : {1.0f, -0.5f}) {
    geometry::Ray r;
    r.origin = Vec3(0.7f, y, 1.3f);
    r.direction = Vec3(0.0f, -1.0f, 0.0f);
    geometry::Hit h;
    ASSERT_TRUE(g.intersect(r, &h));
    const geometry::SurfacePoint sp = g.surface_point(r, h);
    if (y > 0.0f) {
      EXPECT_NEAR(glm::length(sp.grad_uv[0][0] - Vec3(0.5f, 0.0f, 0.0f)), 0.0f, 1e-6f);
      EXPECT_NEAR(glm::length(sp.grad_uv[0][1] - Vec3(0.0f, 0.0f, 0.25f)), 0.0f, 1e-6f);
      EXPECT_EQ(sp.grad_uv[1][0], Vec3(0.0f));  // no TEXCOORD_1
    } else {
      EXPECT_EQ(sp.grad_uv[0][0], Vec3(0.0f));
      EXPECT_EQ(sp.grad_uv[0][1], Vec3(0.0f));
    }
  }
}

// The camera's pixel cone: a pixel's angle for a pinhole, its width for an
// orthographic camera.
TEST(TextureFiltering, PixelCone) {
  scene::Camera c = procedural::look_at(Vec3(0.0f), Vec3(0.0f, 0.0f, -1.0f), 0.8f);
  const PixelCone p = CameraModel(c, 64, 32).pixel_cone();
  EXPECT_EQ(p.width0, 0.0f);
  EXPECT_NEAR(p.spread, 2.0f * std::tan(0.4f) / 32.0f, 1e-7f);
  c.type = scene::Camera::Type::Orthographic;
  c.ymag = 2.0f;
  const PixelCone o = CameraModel(c, 64, 32).pixel_cone();
  EXPECT_NEAR(o.width0, 4.0f / 32.0f, 1e-7f);
  EXPECT_EQ(o.spread, 0.0f);
}

// A checkerboard of 1-texel squares (0 and 1) on a ground plane seen at a
// grazing angle under a uniform white sky: each pixel's value is the mean
// albedo over its footprint (0.5 in the distance, where the squares are far
// smaller than a pixel; near the camera they span several pixels and no
// filter applies). Reference: 1024 spp point-sampled (per-pixel standard
// error <= 0.5 / sqrt(1024) = 0.016). Asserted, at 4 spp and equal seeds:
//  - the filtered render's RMS error against the reference is below 0.85 of
//    the point-sampled one's (measured 0.77: 0.042 against 0.055; in the
//    distance the filtered error is half; the RMSEs over the ~1100 ground
//    pixels have ~2 % relative noise);
//  - the blur filtering adds is small: at 1024 spp, same seed as the
//    reference, the two differ by RMS 0.009 (asserted < 0.02), only where
//    lod > 0;
//  - filtering keeps the mean (box pyramids of a 0/1 checker are 0.5): the
//    image means agree to 0.005.
TEST(TextureFiltering, FarCheckerboardConvergesWithLowerErrorAtEqualSamples) {
  scene::Scene s = one_image(8, 8, checker, true);
  scene::Primitive ground =
      procedural::quad(Vec3(-50.0f, 0.0f, 50.0f), Vec3(100.0f, 0.0f, 0.0f), Vec3(0.0f, 0.0f, -100.0f), 0);
  for (Vec2& uv : ground.texcoords[0]) uv *= 64.0f;  // 512 texels across 100 units
  procedural::add_mesh(s, ground);
  procedural::uniform_sky(s, Spectrum(1.0f));
  s.cameras.push_back(procedural::look_at(Vec3(0.0f, 0.5f, 0.0f), Vec3(0.0f, 0.0f, -10.0f), 0.8f));
  auto render_with = [&](int spp, bool filtering, uint64_t seed) {
    RenderSettings rs = render_test::settings_with_variance(64, 32, spp, seed);
    rs.texture_filtering = filtering;
    return render_test::render_scene(s, rs);
  };
  const render_test::Rendered ref = render_with(1024, false, 7);
  const render_test::Rendered converged = render_with(1024, true, 7);
  const render_test::Rendered point_sampled = render_with(4, false, 11);
  const render_test::Rendered filtered = render_with(4, true, 11);
  RenderSettings rs;
  EXPECT_EQ(std::get<int>(exr_attributes("s", rs, filtered.r).at("odraz:textureFiltering")), 1);
  rs.texture_filtering = false;
  EXPECT_EQ(std::get<int>(exr_attributes("s", rs, filtered.r).at("odraz:textureFiltering")), 0);
  double e_point = 0.0, e_filt = 0.0, blur = 0.0, m_ref = 0.0, m_filt = 0.0;
  int n = 0;
  for (int y = 0; y < ref.h(); ++y)
    for (int x = 0; x < ref.w(); ++x) {
      const double r = ref.lum(x, y);
      e_point += std::pow(point_sampled.lum(x, y) - r, 2.0);
      e_filt += std::pow(filtered.lum(x, y) - r, 2.0);
      blur += std::pow(converged.lum(x, y) - r, 2.0);
      m_ref += r;
      m_filt += filtered.lum(x, y);
      ++n;
    }
  e_point = std::sqrt(e_point / n), e_filt = std::sqrt(e_filt / n), blur = std::sqrt(blur / n);
  std::printf("RMSE at 4 spp against 1024 spp: point-sampled %.4f, filtered %.4f; blur at 1024 spp %.4f\n", e_point,
              e_filt, blur);
  EXPECT_LT(e_filt, 0.85 * e_point);
  EXPECT_LT(blur, 0.02);
  EXPECT_NEAR(m_filt / n, m_ref / n, 0.005);
}
