// KHR_materials_iridescence in the renderer (the loader, Materials::bsdf,
// the scene analysis, RGB and spectral renders against the Airy formula, a
// Khronos sample model) and KHR_materials_clearcoat's dimming of the
// emission below the coat.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "render/gltf_test_util.h"
#include "odraz/check.h"
#include "odraz/fresnel.h"
#include "odraz/rng.h"
#include "odraz/spectral.h"
#include "render/integrator.h"
#include "render/lights.h"
#include "render/material.h"
#include "render/procedural.h"
#include "render/render_test_util.h"
#include "render/texture.h"
#include "scene/gltf_loader.h"

using namespace odraz;
using namespace odraz::render;

namespace {

using render_test::dir_theta;
using render_test::point;

// The film's RGB reflectance at normal incidence, computed here
// independently of odraz/thin_film.h: the textbook Airy formula of a
// non-absorbing film (Born & Wolf 1999, section 1.6.4), 1 nm steps over the
// sensor's range, weighted by the renderer's sensor and normalised per
// channel (so that a flat spectrum gives itself, as the renderer's white).
Spectrum airy_rgb_normal(double n2, double n3, double d) {
  const double r12 = (1.0 - n2) / (1.0 + n2), r23 = (n2 - n3) / (n2 + n3);
  DVec3 num(0.0), den(0.0);
  for (int l = 360; l <= 830; ++l) {
    const double c = std::cos(4.0 * M_PI * n2 * d / l);
    const double R = (r12 * r12 + r23 * r23 + 2 * r12 * r23 * c) / (1 + r12 * r12 * r23 * r23 + 2 * r12 * r23 * c);
    const DVec3 w(sensor_rgb(float(l)));
    num += w * R;
    den += w;
  }
  return Spectrum(num / den);
}

// A smooth black dielectric (ior 1.5) under a soap-like film: only its
// specular delta reflects.
scene::Material soap_film(float thickness) {
  scene::Material m;
  m.base_color = Spectrum(0.0f);
  m.metallic = 0.0f;
  m.roughness = 0.0f;
  m.ior = 1.5f;
  m.iridescence = 1.0f;
  m.iridescence_ior = 1.33f;
  m.iridescence_thickness_max = thickness;
  return m;
}

}  // namespace

// iridescenceFactor 0 is the plain material, and a film of thickness 0 is
// the bare Fresnel (the exact-Fresnel option makes the plain lobe the exact
// dielectric one, which the film at d = 0 reproduces): eval agrees to float
// rounding (1e-5 relative) on a grid of directions.
TEST(IridescenceRender, NoFilmIsThePlainMaterial) {
  scene::Scene s;
  // A black base: the layer below is weighted by the Schlick albedo table
  // (approximate for a film: see FurnaceStaysBelowOne), the specular lobes
  // are compared here.
  scene::Material plain;
  plain.base_color = Spectrum(0.0f);
  plain.metallic = 0.0f;
  plain.roughness = 0.4f;
  s.materials.push_back(plain);
  scene::Material off = plain;
  off.iridescence = 0.0f;
  off.iridescence_thickness_max = 300.0f;
  s.materials.push_back(off);
  scene::Material thin = plain;
  thin.iridescence = 1.0f;
  thin.iridescence_thickness_max = 0.0f;
  s.materials.push_back(thin);
  const Textures tex(s);
  MaterialOptions opt;
  opt.exact_fresnel = true;
  const Materials mats(s, tex, opt);
  EXPECT_FALSE(mats.info(1).iridescent);
  EXPECT_TRUE(mats.info(2).iridescent);
  for (float to : {5.0f, 40.0f, 75.0f})
    for (float ti : {10.0f, 45.0f, 80.0f}) {
      const Vec3 wo = dir_theta(to), wi = dir_theta(ti, 2.0f);
      Bsdf b0, b1, b2;
      mats.bsdf({}, point(0), wo, &b0);
      mats.bsdf({}, point(1), wo, &b1);
      mats.bsdf({}, point(2), wo, &b2);
      const Spectrum f0 = b0.eval(wo, wi), f1 = b1.eval(wo, wi), f2 = b2.eval(wo, wi);
      for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(f1[c], f0[c]);
        EXPECT_NEAR(f2[c], f0[c], 1e-5f * f0[c] + 1e-7f) << to << " " << ti << " c" << c;
      }
    }
}

// The smooth film's delta reflection at wo: the film's RGB reflectance,
// to 2e-3 of the independent 1 nm quadrature at normal incidence; a thicker
// film elsewhere in the colour cycle differs from it (the film matters).
TEST(IridescenceRender, SmoothFilmBsdfIsTheAiryReflectance) {
  scene::Scene s;
  s.materials.push_back(soap_film(300.0f));
  s.materials.push_back(soap_film(450.0f));
  const Textures tex(s);
  const Materials mats(s, tex);
  EXPECT_TRUE(mats.info(0).iridescent);
  EXPECT_TRUE(mats.info(0).delta_reflection);
  const Vec3 wo(0, 0, 1);
  Bsdf b;
  mats.bsdf({}, point(0), wo, &b);
  const BsdfSample smp = b.sample(wo, 0.01f, {0.5f, 0.5f});
  ASSERT_TRUE(smp.valid());
  ASSERT_TRUE(smp.is_delta());
  const Spectrum expect = airy_rgb_normal(1.33, 1.5, 300.0);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(smp.weight[c] * smp.pdf, expect[c], 2e-3f) << c;
  Bsdf b2;
  mats.bsdf({}, point(1), wo, &b2);
  const BsdfSample s2 = b2.sample(wo, 0.01f, {0.5f, 0.5f});
  EXPECT_GT(glm::length(s2.weight * s2.pdf - smp.weight * smp.pdf), 0.005f);
}

// The render: the black, smooth, iridescent plane seen at normal incidence
// (field of view 0.02 rad: cos theta >= 0.99995 at the corners) under a
// uniform white sky of radiance 1 shows the film's reflectance, each pixel
// within 4 sigma (the variance AOV) + 2e-3 (the quadrature, as above) of
// the Airy value. RGB transport, and spectral transport (hero wavelength,
// film evaluated at it; 64 spp: sigma ~3e-3), whose estimate has the same
// expectation.
TEST(IridescenceRender, SoapFilmUnderUniformSky) {
  for (bool spectral : {false, true}) {
    scene::Scene s;
    const int mat = procedural::add_material(s, soap_film(300.0f));
    procedural::add_mesh(s, procedural::quad({-1, -1, 0}, {2, 0, 0}, {0, 2, 0}, mat));
    procedural::uniform_sky(s, Spectrum(1.0f));
    s.cameras.push_back(procedural::look_at({0, 0, 2}, {0, 0, 0}, 0.02f));
    RenderSettings st = render_test::settings_with_variance(4, 4, spectral ? 64 : 4, 5);
    st.spectral = spectral;
    st.clip_to_gamut = false;
    const render_test::Rendered r = render_test::render_scene(s, st);
    const Spectrum expect = airy_rgb_normal(1.33, 1.5, 300.0);
    Spectrum mean(0.0f);
    for (int y = 0; y < r.h(); ++y)
      for (int x = 0; x < r.w(); ++x)
        for (int c = 0; c < 3; ++c) {
          ASSERT_NEAR(r.value(x, y, c), expect[c], 4.0f * r.sigma(x, y, c) + 2e-3f)
              << (spectral ? "spectral " : "rgb ") << x << "," << y << " c" << c;
          mean[c] += r.value(x, y, c) / float(r.w() * r.h());
        }
    std::printf("[ film ] %s: mean (%.4f, %.4f, %.4f), Airy (%.4f, %.4f, %.4f)\n", spectral ? "spectral" : "rgb",
                mean.r, mean.g, mean.b, expect.r, expect.g, expect.b);
  }
}

// Energy: a white furnace of an iridescent white dielectric and metal,
// rough and smooth, stays <= 1 + 4 sigma + 3e-3 (sigma from 2e4 samples;
// 3e-3: the GGX table's error and the 21-point estimate of the film lobe's
// albedo in the layer weight, docs/scene-format.md; with 8 points the
// rough 0.3 case at 80 degrees reached 1.011 and failed).
TEST(IridescenceRender, FurnaceStaysBelowOne) {
  for (float metallic : {0.0f, 1.0f})
    for (float rough : {0.0f, 0.3f, 0.7f}) {
      scene::Scene s;
      scene::Material m;
      m.base_color = Spectrum(1.0f);
      m.metallic = metallic;
      m.roughness = rough;
      m.iridescence = 1.0f;
      m.iridescence_ior = 1.8f;
      m.iridescence_thickness_max = 350.0f;
      s.materials.push_back(m);
      const Textures tex(s);
      const Materials mats(s, tex);
      for (float t : {0.0f, 50.0f, 80.0f}) {
        const Vec3 wo = dir_theta(t);
        Bsdf b;
        mats.bsdf({}, point(0), wo, &b);
        Pcg32 rng(9);
        DVec3 sum(0.0), sum2(0.0);
        const int n = 20000;
        for (int i = 0; i < n; ++i) {
          const BsdfSample bs = b.sample(wo, rng.next_float(), rng.next_vec2());
          if (!bs.valid()) continue;
          sum += DVec3(bs.weight);
          sum2 += DVec3(bs.weight) * DVec3(bs.weight);
        }
        const DVec3 mean = sum / double(n);
        const DVec3 sigma = glm::sqrt(glm::max(sum2 / double(n) - mean * mean, DVec3(0.0)) / double(n));
        for (int c = 0; c < 3; ++c)
          EXPECT_LE(mean[c], 1.0 + 4.0 * sigma[c] + 3e-3) << "metal " << metallic << " rough " << rough << " t " << t;
      }
    }
}

// The loader: factors, ior, thickness range and both textures (linear: not
// in srgb_textures), no "unsupported extension" warning, accepted when
// required; the mapping follows the textures (texture R scales the factor,
// G picks the thickness); `odraz info`'s description names the film;
// out-of-range values are refused naming the field.
TEST(IridescenceLoader, ReadsTheExtension) {
  gltf_test::TempDir dir;
  gltf_test::Doc d;
  const int pos = d.floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3");
  const int uv = d.floats({0, 0, 1, 0, 0, 1}, "VEC2");
  d.add(d.meshes, "{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(pos) + ",\"TEXCOORD_0\":" +
                      std::to_string(uv) + "},\"material\":0}]}");
  d.add(d.nodes, "{\"mesh\":0}");
  gltf_test::write_file(dir.path / "t.png", gltf_test::png(1, 1, 4, {255, 0, 64, 255}));
  d.add(d.images, "{\"uri\":\"t.png\"}");
  d.add(d.textures, "{\"source\":0}");
  d.add(d.materials, R"({"name":"film","pbrMetallicRoughness":{"metallicFactor":0,"roughnessFactor":0},"extensions":{
      "KHR_materials_iridescence":{"iridescenceFactor":0.7,"iridescenceTexture":{"index":0},
        "iridescenceIor":1.45,"iridescenceThicknessMinimum":120,"iridescenceThicknessMaximum":520,
        "iridescenceThicknessTexture":{"index":0}}}})");
  d.extensions_used = {"KHR_materials_iridescence"};
  d.extensions_required = d.extensions_used;
  gltf_test::write_file(dir.path / "t.gltf", d.json());
  const scene::Scene sc = scene::load_gltf(dir.file("t.gltf"));
  EXPECT_TRUE(sc.warnings.empty()) << sc.warnings.front();
  const scene::Material& m = sc.materials.at(0);
  EXPECT_FLOAT_EQ(m.iridescence, 0.7f);
  EXPECT_FLOAT_EQ(m.iridescence_ior, 1.45f);
  EXPECT_FLOAT_EQ(m.iridescence_thickness_min, 120.0f);
  EXPECT_FLOAT_EQ(m.iridescence_thickness_max, 520.0f);
  EXPECT_TRUE(m.iridescence_texture.valid() && m.iridescence_thickness_texture.valid());
  for (const scene::TextureRef* t : m.srgb_textures()) {
    EXPECT_NE(t, &m.iridescence_texture);
    EXPECT_NE(t, &m.iridescence_thickness_texture);
  }
  EXPECT_EQ(m.extensions, std::vector<std::string>{"KHR_materials_iridescence"});
  const std::string lobes = describe_lobes(m);
  EXPECT_NE(lobes.find("thin-film"), std::string::npos) << lobes;
  EXPECT_NE(lobes.find("120-520 nm"), std::string::npos) << lobes;
  // Texture R = 1 keeps w = 0.7; G = 0 picks the minimum, 120 nm: the delta
  // weight at normal incidence is 0.3 Schlick(0.04) + 0.7 F_film(120 nm).
  const Textures tex(sc);
  const Materials mats(sc, tex);
  EXPECT_TRUE(mats.info(0).iridescent);
  EXPECT_TRUE(mats.info(0).textured);
  Bsdf b;
  mats.bsdf({}, point(0), Vec3(0, 0, 1), &b);
  const BsdfSample smp = b.sample(Vec3(0, 0, 1), 0.01f, {0.5f, 0.5f});
  ASSERT_TRUE(smp.valid());
  const float f0 = sqr(0.5f / 2.5f);
  const Spectrum film = airy_rgb_normal(1.45, 1.5, 120.0);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(smp.weight[c] * smp.pdf, 0.3f * f0 + 0.7f * film[c], 2e-3f) << c;
  // Out of range: refused, naming the field.
  std::string bad = d.json();
  const auto at = bad.find("\"iridescenceFactor\":0.7");
  ASSERT_NE(at, std::string::npos);
  bad.replace(at, 23, "\"iridescenceFactor\":1.7");
  gltf_test::write_file(dir.path / "bad.gltf", bad);
  try {
    (void)scene::load_gltf(dir.file("bad.gltf"));
    ADD_FAILURE() << "iridescenceFactor 1.7 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("iridescenceFactor"), std::string::npos) << e.what();
  }
}

// Khronos' IridescentDishWithOlives (../shared/assets/gltf) loads without an
// "unsupported extension" warning, classifies its films and renders 8 x 8
// at 2 spp to finite, non-negative values. Skips when the folder is absent.
TEST(IridescenceLoader, KhronosSampleModel) {
  const std::filesystem::path p = std::filesystem::path(ODRAZ_SOURCE_DIR) / ".." / "shared" / "assets" / "gltf" /
                                  "IridescentDishWithOlives" / "glTF" / "IridescentDishWithOlives.gltf";
  if (!std::filesystem::exists(p)) GTEST_SKIP() << p << " is absent";
  const scene::Scene s = scene::load_gltf(p.string());
  for (const std::string& w : s.warnings) EXPECT_EQ(w.find("KHR_materials_iridescence"), std::string::npos) << w;
  int films = 0;
  for (const scene::Material& m : s.materials) films += m.iridescence > 0.0f;
  EXPECT_GT(films, 0);
  RenderSettings st = render_test::settings_with_variance(8, 8, 2, 1);
  st.max_depth = 3;
  const render_test::Rendered r = render_test::render_scene(s, st);
  EXPECT_TRUE(r.r.features.iridescence);
  EXPECT_NE(format_effects(r.r.features).find("simulated: thin-film iridescence"), std::string::npos);
  for (int y = 0; y < r.h(); ++y)
    for (int x = 0; x < r.w(); ++x)
      for (int c = 0; c < 3; ++c) ASSERT_TRUE(std::isfinite(r.value(x, y, c)) && r.value(x, y, c) >= 0.0f);
}

// KHR_materials_clearcoat dims the emission below it by 1 - c F_coat(cos):
// at the BSDF level for several angles and coat factors, and the light
// sampler's radiance at a point equals emitted() there (MIS weighs the two).
TEST(ClearcoatEmission, DimmedByTheCoatFresnel) {
  scene::Scene s;
  scene::Material m = procedural::lambert_material(Spectrum(0.0f));
  m.emissive = Spectrum(2.0f, 1.0f, 0.5f);
  m.clearcoat = 0.6f;
  const int mat = procedural::add_material(s, m);
  scene::Material bare = m;
  bare.clearcoat = 0.0f;
  const int mat_bare = procedural::add_material(s, bare);
  procedural::add_mesh(s, procedural::quad({-1, -1, 0}, {2, 0, 0}, {0, 2, 0}, mat));
  const Textures tex(s);
  const Materials mats(s, tex);
  EXPECT_TRUE(mats.info(mat).coated_emission);
  EXPECT_FALSE(mats.info(mat_bare).coated_emission);
  for (float t : {0.0f, 45.0f, 80.0f}) {
    const Vec3 wo = dir_theta(t);
    const Spectrum le = mats.emitted(point(mat), wo);
    const float k = 1.0f - 0.6f * fresnel_dielectric(wo.z, 1.5f);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(le[c], m.emissive[c] * k, 1e-6f) << t;
    EXPECT_EQ(mats.emitted(point(mat_bare), wo), bare.emissive);
  }
  const geometry::Geometry geo(s);
  const Lights lights(s, mats, geo.bounds());
  const Vec3 p(0.2f, -0.1f, 1.5f);
  Pcg32 rng(4);
  int checked = 0;
  for (int i = 0; i < 32; ++i) {
    const LightSample ls = lights.sample(p, rng.next_float(), rng.next_vec2());
    if (!(ls.pdf > 0.0f)) continue;
    const float cos_l = std::abs(ls.wi.z);
    const float k = 1.0f - 0.6f * fresnel_dielectric(cos_l, 1.5f);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(ls.radiance[c], m.emissive[c] * k, 1e-5f);
    ++checked;
  }
  EXPECT_GT(checked, 16);
}

// The render: an emissive, coated (factor 1, IOR 1.5), black plane seen at
// normal incidence in an otherwise dark scene emits E x (1 - 0.04); each
// pixel within 1e-4 (the only randomness is the pixel position; cos theta
// >= 0.99995 at the corners changes F by < 1e-7).
TEST(ClearcoatEmission, CoatedEmitterRender) {
  scene::Scene s;
  scene::Material m = procedural::lambert_material(Spectrum(0.0f));
  m.emissive = Spectrum(3.0f, 2.0f, 1.0f);
  m.clearcoat = 1.0f;
  const int mat = procedural::add_material(s, m);
  procedural::add_mesh(s, procedural::quad({-1, -1, 0}, {2, 0, 0}, {0, 2, 0}, mat));
  s.cameras.push_back(procedural::look_at({0, 0, 2}, {0, 0, 0}, 0.02f));
  const render_test::Rendered r = render_test::render_scene(s, render_test::settings_with_variance(4, 4, 4, 2));
  for (int y = 0; y < r.h(); ++y)
    for (int x = 0; x < r.w(); ++x)
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(r.value(x, y, c), m.emissive[c] * 0.96f, 1e-4f) << x << "," << y;
}

// A transmissive solid (KHR_materials_volume) under a film: the interface
// reflects F' = F_film and transmits 1 - F' (lossless film): smooth, at
// normal incidence from outside, the reflected delta's weight x probability
// is the Airy value (2e-3, the quadrature) and reflection + transmission
// weights sum to 1 (no tint) to 1e-5; rough, the BSDF's albedo seen from
// outside and inside stays <= 1 + 4 sigma + 1e-3 (2e4 samples) and the
// lobe is reciprocal in the generalised sense (check.h, eta^2, 1e-4).
TEST(IridescenceRender, FilmOnATransmissiveSolid) {
  scene::Scene s;
  scene::Material glass = soap_film(300.0f);
  glass.base_color = Spectrum(1.0f);
  glass.transmission = 1.0f;
  glass.has_volume = true;
  glass.thickness = 1.0f;
  glass.specular = 1.0f;
  s.materials.push_back(glass);
  scene::Material rough = glass;
  rough.roughness = 0.4f;
  s.materials.push_back(rough);
  const Textures tex(s);
  const Materials mats(s, tex);
  EXPECT_TRUE(mats.info(0).iridescent);
  EXPECT_TRUE(mats.info(1).iridescent);
  EXPECT_NE(describe_lobes(rough).find("rough-dielectric (GGX, ior, solid, Beer-Lambert inside, under the same thin film)"),
            std::string::npos)
      << describe_lobes(rough);
  const Vec3 wo(0, 0, 1);
  Bsdf b;
  mats.bsdf({}, point(0), wo, &b);
  Spectrum refl(0.0f), trans(0.0f);
  for (float uc : {0.001f, 0.999f}) {
    const BsdfSample smp = b.sample(wo, uc, {0.5f, 0.5f});
    ASSERT_TRUE(smp.valid());
    // weight x probability = the delta's energy (transmission: x eta^2, the
    // radiance compression undone).
    const Spectrum contrib = smp.weight * smp.pdf * (smp.is_transmission() ? sqr(smp.eta) : 1.0f);
    (smp.is_reflection() ? refl : trans) += contrib;
  }
  const Spectrum expect = airy_rgb_normal(1.33, 1.5, 300.0);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(refl[c], expect[c], 2e-3f) << c;
    EXPECT_NEAR(refl[c] + trans[c], 1.0f, 1e-5f) << c;
  }
  for (Vec3 w : {dir_theta(30.0f), -dir_theta(40.0f), dir_theta(75.0f)}) {
    Bsdf r;
    mats.bsdf({}, point(1), w, &r);
    Pcg32 rng(21);
    DVec3 sum(0.0), sum2(0.0);
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
      const BsdfSample bs = r.sample(w, rng.next_float(), rng.next_vec2());
      if (!bs.valid()) continue;
      DVec3 v(bs.weight);
      if (bs.is_transmission()) v *= double(sqr(bs.eta));  // radiance compression undone: energy
      sum += v;
      sum2 += v * v;
    }
    const DVec3 mean = sum / double(n);
    const DVec3 sigma = glm::sqrt(glm::max(sum2 / double(n) - mean * mean, DVec3(0.0)) / double(n));
    for (int c = 0; c < 3; ++c) EXPECT_LE(mean[c], 1.0 + 4.0 * sigma[c] + 1e-3) << "w.z " << w.z << " c" << c;
  }
  TintedRoughDielectric lobe;
  lobe.lobe.distribution = MicrofacetDistribution::ggx(0.16f);
  lobe.lobe.eta = 1.5f;
  lobe.filmed = true;
  lobe.film = InterfaceFilm::make(300.0f, 1.33f, 1.5f, 1.0f, 0.0f);
  const check::ReciprocityResult rr = check::reciprocity(lobe, 4000, 3, 1.5f);
  EXPECT_LE(rr.max_rel_error, 1e-4);
}
