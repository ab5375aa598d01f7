// KHR_materials_clearcoat, _sheen and _diffuse_transmission in the renderer:
// the loader reads them, Materials::bsdf layers them (albedo scaling), the
// scene analysis classifies them, and a thin backlit leaf renders as the
// extension says.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "render/gltf_test_util.h"
#include "odraz/albedo.h"
#include "odraz/fresnel.h"
#include "odraz/rng.h"
#include "render/integrator.h"
#include "render/lights.h"
#include "render/material.h"
#include "render/procedural.h"
#include "render/texture.h"
#include "render/render_test_util.h"
#include "scene/describe.h"
#include "scene/gltf_loader.h"

using namespace odraz;
using namespace odraz::render;

namespace {

using render_test::dir_theta;
using render_test::point;

struct Estimate {
  Spectrum mean{0.0f}, sigma{0.0f};  // sigma: standard error of the mean
  Spectrum transmitted{0.0f};        // the part carried by samples through the surface
};

// The BSDF's directional albedo by sampling (mean of the sample weights).
Estimate albedo(const Bsdf& b, Vec3 wo, int n, uint64_t seed = 3) {
  Pcg32 rng(seed);
  DVec3 s(0.0), s2(0.0), t(0.0);
  for (int i = 0; i < n; ++i) {
    const BsdfSample bs = b.sample(wo, rng.next_float(), rng.next_vec2());
    if (!bs.valid()) continue;
    const DVec3 w(bs.weight);
    s += w;
    s2 += w * w;
    if (bs.is_transmission()) t += w;
  }
  Estimate e;
  const DVec3 m = s / double(n);
  e.mean = Spectrum(m);
  e.sigma = Spectrum(glm::sqrt(glm::max(s2 / double(n) - m * m, DVec3(0.0)) / double(n)));
  e.transmitted = Spectrum(t / double(n));
  return e;
}

// A glTF core dielectric without its own specular layer (specular 0).
scene::Material base(Spectrum rho) { return procedural::lambert_material(rho); }

}  // namespace

// A smooth clear coat of IOR 1.5 over a black base reflects the dielectric
// Fresnel curve: every sample is the coat's delta (weight F(cos) exactly), so
// the estimate equals F(cos_o; 1.5) to float rounding at every angle.
TEST(ClearcoatRender, SmoothCoatOverBlackIsTheFresnelCurve) {
  scene::Scene s;
  scene::Material m = base(Spectrum(0.0f));
  m.clearcoat = 1.0f;
  m.clearcoat_roughness = 0.0f;
  s.materials.push_back(m);
  const Textures tex(s);
  const Materials mats(s, tex);
  EXPECT_TRUE(mats.info(0).has_delta);
  EXPECT_TRUE(mats.info(0).delta_reflection);
  EXPECT_FALSE(mats.info(0).lambert);
  for (float t : {0.0f, 30.0f, 60.0f, 80.0f, 89.0f}) {
    const Vec3 wo = dir_theta(t);
    Bsdf b;
    mats.bsdf({}, point(0), wo, &b);
    const Estimate e = albedo(b, wo, 2000);
    EXPECT_NEAR(e.mean.r, fresnel_dielectric(wo.z, 1.5f), 2e-6f) << "theta " << t;
  }
}

// White furnace of the whole glTF stack: clearcoat (rough and smooth) over
// sheen over a white dielectric base with its own specular layer, and with
// a white metal. a(wo) <= 1 + 4 sigma + 2e-3 (sigma from 2e4 samples; 2e-3
// the tables' error: the GGX table of the base's 1 - E_spec weight, ~1e-3,
// and the sheen's, < 1e-3), at angles to 85 degrees. The symmetric scaling
// min(1 - E(wo), 1 - E(wi)) loses what the min removes where E(wi) > E(wo)
// (grazing wi under a sheen): measured a(0) = 0.84 to 0.86 for this stack,
// asserted >= 0.8 (it does not collapse).
TEST(ClearcoatRender, FurnaceOfTheLayeredStackStaysBelowOne) {
  for (float coat_r : {0.0f, 0.4f}) {
    for (float metallic : {0.0f, 1.0f}) {
      scene::Scene s;
      scene::Material m;
      m.base_color = Spectrum(1.0f);
      m.metallic = metallic;
      m.roughness = 0.5f;
      m.clearcoat = 1.0f;
      m.clearcoat_roughness = coat_r;
      m.sheen_color = Spectrum(1.0f);
      m.sheen_roughness = 0.4f;
      s.materials.push_back(m);
      const Textures tex(s);
      const Materials mats(s, tex);
      for (float t : {0.0f, 60.0f, 85.0f}) {
        const Vec3 wo = dir_theta(t);
        Bsdf b;
        mats.bsdf({}, point(0), wo, &b);
        EXPECT_EQ(b.layer_count(), 2);
        const Estimate e = albedo(b, wo, 20000, 5);
        for (int c = 0; c < 3; ++c)
          EXPECT_LE(e.mean[c], 1.0f + 4.0f * e.sigma[c] + 2e-3f) << "coat r " << coat_r << " metal " << metallic
                                                                  << " theta " << t;
        if (t == 0.0f) EXPECT_GT(e.mean.g, 0.8f) << "coat r " << coat_r << " metal " << metallic;
      }
    }
  }
}

// The layering is the library's: the renderer's coat over a white Lambert
// has the albedo of the library lobe clearcoat (rho 1), within the two
// estimates' combined 4 sigma (2e4 samples each).
TEST(ClearcoatRender, MatchesTheLibraryLayer) {
  scene::Scene s;
  scene::Material m = base(Spectrum(1.0f));
  m.clearcoat = 0.8f;
  m.clearcoat_roughness = 0.3f;
  s.materials.push_back(m);
  const Textures tex(s);
  const Materials mats(s, tex);
  ClearcoatOverLambert lib;
  lib.top.factor = 0.8f;
  lib.top.roughness = 0.3f;
  lib.base.rho = Spectrum(1.0f);
  for (float t : {10.0f, 60.0f}) {
    const Vec3 wo = dir_theta(t, 0.0f);
    Bsdf b;
    mats.bsdf({}, point(0), wo, &b);
    const Estimate e = albedo(b, wo, 20000, 7);
    const AlbedoEstimate l = estimate_albedo(lib, wo, 20000, 8);
    EXPECT_NEAR(e.mean.r, l.mean.r, 4.0f * std::hypot(e.sigma.r, l.std_error.r)) << t;
    // and pointwise: eval equals the library lobe's (the same formula)
    const Vec3 wi = glm::normalize(Vec3(-0.3f, 0.2f, 0.9f));
    Bsdf bb;
    mats.bsdf({}, point(0), wo, &bb);
    EXPECT_NEAR(bb.eval(wo, wi).r, lib.eval(wo, wi).r, 1e-5f * lib.eval(wo, wi).r + 1e-7f);
  }
}

// clearcoatNormalTexture: the coat reflects about its own normal. A 1 x 1
// normal map (0.8, 0.5, 1) tilts the coat to n_c = normalize(0.6, 0, 1) in the
// tangent frame (T = +x); at wo = n_c the smooth coat's delta returns along
// n_c with weight F(1) = 0.04.
TEST(ClearcoatRender, OwnNormalMap) {
  scene::Scene s;
  scene::Image im;
  im.width = im.height = 1;
  im.channels = 3;
  im.texels = {0.8f, 0.5f, 1.0f};
  s.images.push_back(im);
  scene::Material m = base(Spectrum(0.0f));
  m.clearcoat = 1.0f;
  m.clearcoat_normal_texture.image = 0;
  m.clearcoat_normal_texture.scale = 1.0f;
  s.materials.push_back(m);
  const Textures tex(s);
  const Materials mats(s, tex);
  EXPECT_TRUE(mats.info(0).needs_tangent);
  geometry::SurfacePoint sp = point(0);
  sp.tangent = glm::vec4(1, 0, 0, 1);
  const Vec3 nc = glm::normalize(Vec3(0.6f, 0.0f, 1.0f));
  Bsdf b;
  mats.bsdf({}, sp, nc, &b);
  ASSERT_EQ(b.count(), 1);
  const BsdfSample smp = b.sample(nc, 0.5f, {0.5f, 0.5f});
  ASSERT_TRUE(smp.valid());
  EXPECT_NEAR(glm::dot(smp.wi, nc), 1.0f, 1e-5f);
  EXPECT_NEAR(smp.weight.r, fresnel_dielectric(1.0f, 1.5f), 1e-5f);
}

// Sheen: a white sheen over a white base in a furnace keeps a(wo) <= 1 +
// 4 sigma + 1e-3 (the sheen table's error; 4e4 samples); the sheen colour
// shows: a red sheen over black reflects red only.
TEST(SheenRender, FurnaceAndColour) {
  scene::Scene s;
  scene::Material m = base(Spectrum(1.0f));
  m.sheen_color = Spectrum(1.0f);
  m.sheen_roughness = 0.3f;
  s.materials.push_back(m);
  scene::Material red = base(Spectrum(0.0f));
  red.sheen_color = Spectrum(1.0f, 0.0f, 0.0f);
  red.sheen_roughness = 0.5f;
  s.materials.push_back(red);
  const Textures tex(s);
  const Materials mats(s, tex);
  EXPECT_TRUE(mats.info(0).glossy);
  EXPECT_FALSE(mats.info(0).lambert);
  for (float t : {0.0f, 50.0f, 80.0f, 89.0f}) {
    const Vec3 wo = dir_theta(t);
    Bsdf b;
    mats.bsdf({}, point(0), wo, &b);
    const Estimate e = albedo(b, wo, 40000, 11);
    EXPECT_LE(e.mean.r, 1.0f + 4.0f * e.sigma.r + 1e-3f) << t;
    Bsdf r;
    mats.bsdf({}, point(1), wo, &r);
    const Estimate er = albedo(r, wo, 4000, 12);
    EXPECT_GT(er.mean.r, 0.01f);
    EXPECT_EQ(er.mean.g, 0.0f);
    EXPECT_EQ(er.mean.b, 0.0f);
  }
}

// Diffuse transmission at the BSDF: base colour 0.5, factor 0.4, colour
// (0.9, 0.6, 0.3), no specular layer: a(wo) = 0.6 x 0.5 + 0.4 x colour and
// the transmitted part 0.4 x colour, within 5 sigma of 2e4 samples (each
// weight is constant on its side, so only the side choice is random).
TEST(DiffuseTransmissionRender, SplitAndClassification) {
  scene::Scene s;
  scene::Material m = base(Spectrum(0.5f));
  m.diffuse_transmission = 0.4f;
  m.diffuse_transmission_color = Spectrum(0.9f, 0.6f, 0.3f);
  s.materials.push_back(m);
  const Textures tex(s);
  const Materials mats(s, tex);
  const MaterialInfo& in = mats.info(0);
  EXPECT_TRUE(in.transmissive);
  EXPECT_TRUE(in.diffuse);
  EXPECT_FALSE(in.refraction);
  EXPECT_FALSE(in.lambert);
  for (Vec3 wo : {dir_theta(30.0f), -dir_theta(50.0f)}) {  // from the front and from the back
    Bsdf b;
    mats.bsdf({}, point(0), wo, &b);
    const Estimate e = albedo(b, wo, 20000, 13);
    for (int c = 0; c < 3; ++c) {
      const float t = 0.4f * m.diffuse_transmission_color[c];
      EXPECT_NEAR(e.mean[c], 0.3f + t, 5.0f * e.sigma[c] + 1e-6f) << c;
      EXPECT_NEAR(e.transmitted[c], t, 0.05f * t) << c;  // 5 sigma of the side's binomial count (p ~ 0.5, n 2e4)
    }
  }
}

// A thin leaf lit from behind: a quad of black base colour with diffuse
// transmission 0.5 and colour (0.8, 0.4, 0.2) under a uniform white sky.
// Nothing is reflected (black base, no specular), so every pixel is the
// light that passed from behind: t x colour x L_sky = (0.4, 0.2, 0.1),
// within 4 sigma (the variance AOV) + 1e-4. Without the extension the leaf
// is black.
TEST(DiffuseTransmissionRender, ThinLeafLitFromBehind) {
  for (bool on : {true, false}) {
    scene::Scene s;
    scene::Material leaf = base(Spectrum(0.0f));
    leaf.diffuse_transmission = on ? 0.5f : 0.0f;
    leaf.diffuse_transmission_color = Spectrum(0.8f, 0.4f, 0.2f);
    const int mat = procedural::add_material(s, leaf);
    procedural::add_mesh(s, procedural::quad({-1, -1, 0}, {2, 0, 0}, {0, 2, 0}, mat));
    procedural::uniform_sky(s, Spectrum(1.0f));
    s.cameras.push_back(procedural::look_at({0, 0, 2}, {0, 0, 0}, 0.3f));
    const render_test::Rendered r = render_test::render_scene(s, render_test::settings_with_variance(8, 8, 16, 3));
    const Spectrum expect = on ? Spectrum(0.4f, 0.2f, 0.1f) : Spectrum(0.0f);
    for (int y = 0; y < r.h(); ++y)
      for (int x = 0; x < r.w(); ++x)
        for (int c = 0; c < 3; ++c)
          ASSERT_NEAR(r.value(x, y, c), expect[c], 4.0f * r.sigma(x, y, c) + 1e-4f) << x << "," << y << " c" << c;
  }
}

// The loader: the three extensions with their factors and textures, no
// "unsupported extension" warning, accepted when required; `odraz info`'s
// lobe description names the layers.
TEST(LayersLoader, ReadsTheExtensions) {
  gltf_test::TempDir dir;
  gltf_test::Doc d;
  const int pos = d.floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3");
  const int uv = d.floats({0, 0, 1, 0, 0, 1}, "VEC2");
  d.add(d.meshes, "{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(pos) + ",\"TEXCOORD_0\":" +
                      std::to_string(uv) + "},\"material\":0}]}");
  d.add(d.nodes, "{\"mesh\":0}");
  gltf_test::write_file(dir.path / "t.png", gltf_test::png(1, 1, 4, {255, 128, 64, 200}));
  d.add(d.images, "{\"uri\":\"t.png\"}");
  d.add(d.textures, "{\"source\":0}");
  d.add(d.materials, R"({"name":"layers","pbrMetallicRoughness":{"metallicFactor":0},"extensions":{
      "KHR_materials_clearcoat":{"clearcoatFactor":0.8,"clearcoatTexture":{"index":0},
        "clearcoatRoughnessFactor":0.3,"clearcoatRoughnessTexture":{"index":0},
        "clearcoatNormalTexture":{"index":0,"scale":0.5}},
      "KHR_materials_sheen":{"sheenColorFactor":[0.9,0.5,0.1],"sheenColorTexture":{"index":0},
        "sheenRoughnessFactor":0.6,"sheenRoughnessTexture":{"index":0}},
      "KHR_materials_diffuse_transmission":{"diffuseTransmissionFactor":0.25,"diffuseTransmissionTexture":{"index":0},
        "diffuseTransmissionColorFactor":[0.2,0.4,0.6],"diffuseTransmissionColorTexture":{"index":0}}}})");
  d.extensions_used = {"KHR_materials_clearcoat", "KHR_materials_sheen", "KHR_materials_diffuse_transmission"};
  d.extensions_required = d.extensions_used;
  gltf_test::write_file(dir.path / "t.gltf", d.json());
  const scene::Scene sc = scene::load_gltf(dir.file("t.gltf"));
  EXPECT_TRUE(sc.warnings.empty()) << sc.warnings.front();
  const scene::Material& m = sc.materials.at(0);
  EXPECT_FLOAT_EQ(m.clearcoat, 0.8f);
  EXPECT_FLOAT_EQ(m.clearcoat_roughness, 0.3f);
  EXPECT_TRUE(m.clearcoat_texture.valid() && m.clearcoat_roughness_texture.valid());
  EXPECT_TRUE(m.clearcoat_normal_texture.valid());
  EXPECT_FLOAT_EQ(m.clearcoat_normal_texture.scale, 0.5f);
  EXPECT_EQ(m.sheen_color, Spectrum(0.9f, 0.5f, 0.1f));
  EXPECT_FLOAT_EQ(m.sheen_roughness, 0.6f);
  EXPECT_TRUE(m.sheen_color_texture.valid() && m.sheen_roughness_texture.valid());
  EXPECT_FLOAT_EQ(m.diffuse_transmission, 0.25f);
  EXPECT_EQ(m.diffuse_transmission_color, Spectrum(0.2f, 0.4f, 0.6f));
  EXPECT_TRUE(m.diffuse_transmission_texture.valid() && m.diffuse_transmission_color_texture.valid());
  EXPECT_EQ(m.extensions.size(), 3u);
  const std::string lobes = describe_lobes(m);
  for (const char* w : {"clearcoat", "sheen", "diffuse-transmission", "own normal map"})
    EXPECT_NE(lobes.find(w), std::string::npos) << w << " in " << lobes;
  // Out-of-range factors are refused, naming the field.
  std::string bad = d.json();
  const auto at = bad.find("\"clearcoatFactor\":0.8");
  ASSERT_NE(at, std::string::npos);
  bad.replace(at, 21, "\"clearcoatFactor\":1.8");
  gltf_test::write_file(dir.path / "bad.gltf", bad);
  try {
    (void)scene::load_gltf(dir.file("bad.gltf"));
    ADD_FAILURE() << "clearcoatFactor 1.8 accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("clearcoatFactor"), std::string::npos) << e.what();
  }
}
