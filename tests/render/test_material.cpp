// Tests of render/texture.h and render/material.h: texture lookups, the glTF
// material mapping (energy, components, orientation, normal maps, tangents,
// anisotropy, transmission), ODRAZ_materials_bsdf and emission.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "common/error.h"
#include "odraz/albedo.h"
#include "odraz/lobe_factory.h"
#include "odraz/rng.h"
#include "render/material.h"
#include "render/procedural.h"
#include "render/texture.h"
#include "bsdf/lobe_checks.h"

using namespace odraz;
using namespace odraz::render;

namespace {

// A surface point at the origin facing +z, uv (0.25, 0.25).
geometry::SurfacePoint point(int material, Vec3 n = Vec3(0, 0, 1)) {
  geometry::SurfacePoint sp;
  sp.position = Vec3(0.0f);
  sp.geometric_normal = n;
  sp.shading_normal = n;
  sp.uv[0] = sp.uv[1] = Vec2(0.25f, 0.25f);
  sp.area = 1.0f;
  sp.material = material;
  return sp;
}

geometry::Hit no_hit() { return {}; }

Vec3 dir_theta(float deg, float phi = 0.3f) {
  const float t = deg * kPi / 180.0f;
  return {std::sin(t) * std::cos(phi), std::sin(t) * std::sin(phi), std::cos(t)};
}

struct Estimate {
  Spectrum mean{0.0f}, sigma{0.0f};  // sigma: standard error of the mean
};

// Directional albedo of a BSDF by sampling: the mean of the sample weights
// (importance units: refraction's 1/eta^2 undone).
Estimate albedo(const Bsdf& b, Vec3 wo, int n, uint64_t seed = 3) {
  Pcg32 rng(seed);
  DVec3 s(0.0), s2(0.0);
  for (int i = 0; i < n; ++i) {
    const float uc = rng.next_float();
    const Vec2 u = rng.next_vec2();
    const BsdfSample bs = b.sample(wo, uc, u);
    if (!bs.valid()) continue;
    const DVec3 w = DVec3(bs.weight) * double(bs.is_transmission() ? sqr(bs.eta) : 1.0f);
    s += w;
    s2 += w * w;
  }
  Estimate e;
  const DVec3 m = s / double(n);
  e.mean = Spectrum(m);
  e.sigma = Spectrum(glm::sqrt(glm::max(s2 / double(n) - m * m, DVec3(0.0)) / double(n)));
  return e;
}

scene::Image image(int w, int h, int c, std::vector<float> texels) {
  scene::Image im;
  im.width = w;
  im.height = h;
  im.channels = c;
  im.texels = std::move(texels);
  return im;
}

}  // namespace

// ---------------------------------------------------------------------------
// Textures

TEST(Texture, BilinearWrapTransformAndSrgb) {
  scene::Scene s;
  // 2 x 2 grey image, top row (0, 1), bottom row (0.5, 0.25).
  s.images.push_back(image(2, 2, 1, {0.0f, 1.0f, 0.5f, 0.25f}));
  scene::Material m;
  m.base_color_texture.image = 0;  // used as colour: an sRGB copy is made
  s.materials.push_back(m);
  const Textures tex(s);
  scene::TextureRef r;
  r.image = 0;
  auto at = [&](float u, float v, bool srgb = false) {
    const Vec2 uv[2] = {Vec2(u, v), Vec2(u, v)};
    return tex.lookup(r, uv, srgb).r;
  };
  // Texel centres are exact.
  EXPECT_FLOAT_EQ(at(0.25f, 0.25f), 0.0f);
  EXPECT_FLOAT_EQ(at(0.75f, 0.25f), 1.0f);
  EXPECT_FLOAT_EQ(at(0.25f, 0.75f), 0.5f);
  // Repeat: the image centre averages the four texels, and so does (1.5, 1.5).
  EXPECT_NEAR(at(0.5f, 0.5f), 0.4375f, 1e-6f);
  EXPECT_NEAR(at(1.5f, -0.5f), 0.4375f, 1e-6f);
  EXPECT_NEAR(at(1.25f, 0.25f), 0.0f, 1e-6f);
  // Clamp to edge: far left reads the left column.
  r.wrap_s = scene::Wrap::ClampToEdge;
  EXPECT_NEAR(at(-3.0f, 0.25f), 0.0f, 1e-6f);
  EXPECT_NEAR(at(7.0f, 0.25f), 1.0f, 1e-6f);
  // Mirrored repeat: u = 1.25 mirrors to 0.75.
  r.wrap_s = scene::Wrap::MirroredRepeat;
  EXPECT_NEAR(at(1.25f, 0.25f), 1.0f, 1e-6f);
  EXPECT_NEAR(at(-0.25f, 0.25f), 0.0f, 1e-6f);
  r.wrap_s = scene::Wrap::Repeat;
  // Nearest.
  r.filter = scene::Filter::Nearest;
  EXPECT_FLOAT_EQ(at(0.49f, 0.49f), 0.0f);
  EXPECT_FLOAT_EQ(at(0.51f, 0.49f), 1.0f);
  // KHR_texture_transform: scale 2 maps uv 0.125 to 0.25.
  r.filter = scene::Filter::Linear;
  r.transform = glm::mat3(2.0f, 0.0f, 0.0f, 0.0f, 2.0f, 0.0f, 0.0f, 0.0f, 1.0f);
  EXPECT_NEAR(at(0.375f, 0.125f), 1.0f, 1e-6f);
  r.transform = glm::mat3(1.0f);
  // sRGB decoding happens before filtering: 0.5 -> 0.21404.
  EXPECT_NEAR(at(0.25f, 0.75f, true), 0.21404f, 1e-4f);
  // An invalid reference is neutral.
  scene::TextureRef none;
  const Vec2 uv[2] = {Vec2(0.0f), Vec2(0.0f)};
  EXPECT_EQ(tex.lookup(none, uv, false), glm::vec4(1.0f));
}

// ---------------------------------------------------------------------------
// The glTF core mapping

TEST(Material, SpecularZeroIsExactlyLambert) {
  scene::Scene s;
  s.materials.push_back(procedural::lambert_material(Spectrum(0.2f, 0.4f, 0.6f)));
  const Textures tex(s);
  const Materials mats(s, tex);
  Bsdf b;
  mats.bsdf(no_hit(), point(0), Vec3(0, 0, 1), &b);
  ASSERT_EQ(b.count(), 1);
  ASSERT_TRUE(std::holds_alternative<Lambert>(b.component(0)));
  const Spectrum f = b.eval(dir_theta(30), dir_theta(60, 2.0f));
  EXPECT_NEAR(f.g, 0.4f / kPi, 1e-6f);
}

// The dielectric layering conserves energy exactly (up to the albedo table's
// error): a white dielectric's albedo is 1 at every angle and roughness, and
// a grey one's is E_spec + (1 - E_spec) rho <= 1. Estimates from 40000
// samples, tolerance 4 standard errors + 4e-3 (table interpolation).
TEST(Material, DielectricLayeringConservesEnergy) {
  for (float rough : {0.0f, 0.15f, 0.5f, 1.0f}) {
    scene::Scene s;
    scene::Material m;
    m.metallic = 0.0f;
    m.roughness = rough;
    m.base_color = Spectrum(1.0f);
    s.materials.push_back(m);
    m.base_color = Spectrum(0.5f);
    s.materials.push_back(m);
    const Textures tex(s);
    const Materials mats(s, tex);
    for (float theta : {0.0f, 45.0f, 75.0f, 88.0f}) {
      const Vec3 wo = dir_theta(theta);
      Bsdf white, grey;
      mats.bsdf(no_hit(), point(0), wo, &white);
      mats.bsdf(no_hit(), point(1), wo, &grey);
      const Estimate a = albedo(white, wo, 40000);
      EXPECT_NEAR(a.mean.g, 1.0f, 4.0f * a.sigma.g + 4e-3f) << "roughness " << rough << " theta " << theta;
      const Estimate g = albedo(grey, wo, 40000);
      EXPECT_LE(g.mean.g, 1.0f + 4.0f * g.sigma.g + 4e-3f);
      EXPECT_GT(g.mean.g, 0.5f) << "the specular layer adds to the diffuse 0.5";
    }
  }
}

// Sample weights agree with eval |cos| / pdf and sample.pdf with pdf() for
// the non-delta mixture (rough dielectric over Lambert, plus a metal share).
TEST(Material, SampleEvalPdfConsistent) {
  scene::Scene s;
  scene::Material m;
  m.metallic = 0.3f;
  m.roughness = 0.4f;
  m.base_color = Spectrum(0.8f, 0.5f, 0.2f);
  s.materials.push_back(m);
  const Textures tex(s);
  const Materials mats(s, tex);
  const Vec3 wo = glm::normalize(Vec3(0.3f, -0.2f, 0.8f));
  Bsdf b;
  mats.bsdf(no_hit(), point(0), wo, &b);
  ASSERT_EQ(b.count(), 2);  // one merged specular lobe + Lambert
  Pcg32 rng(17);
  int valid = 0;
  for (int i = 0; i < 5000; ++i) {
    const BsdfSample bs = b.sample(wo, rng.next_float(), rng.next_vec2());
    if (!bs.valid()) continue;
    ++valid;
    const Spectrum f = b.eval(wo, bs.wi);
    const float pdf = b.pdf(wo, bs.wi);
    ASSERT_NEAR(pdf, bs.pdf, 1e-3f * bs.pdf);
    for (int c = 0; c < 3; ++c) {
      ASSERT_NEAR(f[c], bs.f[c], 1e-3f * bs.f[c] + 1e-7f);
      ASSERT_NEAR(bs.weight[c], f[c] * std::abs(bs.wi.z) / pdf, 1e-3f * bs.weight[c] + 1e-7f);
    }
  }
  EXPECT_GT(valid, 4500);
}

// The albedo table against direct Monte Carlo of the library lobe.
TEST(Material, GgxAlbedoTableMatchesLobe) {
  const GgxAlbedoTable& t = GgxAlbedoTable::get();
  for (float r : {0.1f, 0.45f, 0.8f}) {
    for (float mu : {0.2f, 0.6f, 1.0f}) {
      TorranceSparrow ts;
      ts.distribution = MicrofacetDistribution::ggx(r * r);
      const Vec3 wo(std::sqrt(1.0f - mu * mu), 0.0f, mu);
      const AlbedoEstimate e = estimate_albedo(ts, wo, 100000, 5);
      // Tolerance: 4 standard errors + the interpolation error of a 32 x 32 table.
      EXPECT_NEAR(t.e1(mu, r * r), e.mean.r, 4.0f * e.std_error.r + 3e-3f) << "r " << r << " mu " << mu;
    }
  }
}

TEST(Material, SmoothMetalIsAMirror) {
  scene::Scene s;
  scene::Material m;
  m.metallic = 1.0f;
  m.roughness = 0.0f;
  m.base_color = Spectrum(1.0f);
  s.materials.push_back(m);
  const Textures tex(s);
  const Materials mats(s, tex);
  const Vec3 wo = dir_theta(40.0f);
  Bsdf b;
  mats.bsdf(no_hit(), point(0), wo, &b);
  const BsdfSample bs = b.sample(wo, 0.5f, Vec2(0.3f, 0.6f));
  ASSERT_TRUE(bs.valid());
  EXPECT_TRUE(bs.is_delta());
  EXPECT_NEAR(bs.weight.r, 1.0f, 1e-6f);
  EXPECT_NEAR(glm::length(bs.wi - Vec3(-wo.x, -wo.y, wo.z)), 0.0f, 1e-6f);
}

TEST(Material, TransmissionVariants) {
  scene::Scene s;
  scene::Material thin;
  thin.metallic = 0.0f;
  thin.roughness = 0.3f;
  thin.transmission = 1.0f;
  s.materials.push_back(thin);  // 0: thin-walled
  scene::Material solid = thin;
  solid.has_volume = true;
  solid.roughness = 0.0f;
  solid.ior = 1.33f;
  s.materials.push_back(solid);  // 1: smooth solid
  solid.roughness = 0.5f;
  s.materials.push_back(solid);  // 2: rough solid
  const Textures tex(s);
  const Materials mats(s, tex);
  const Vec3 wo = dir_theta(30.0f);

  Bsdf b;
  mats.bsdf(no_hit(), point(0), wo, &b);
  bool found = false;
  for (int k = 0; k < b.count(); ++k) found = found || std::holds_alternative<ThinRoughTransmission>(b.component(k));
  EXPECT_TRUE(found) << "rough thin-walled transmission is blurred by its roughness";
  EXPECT_TRUE(mats.info(0).transmissive);
  EXPECT_FALSE(mats.info(0).has_volume);

  mats.bsdf(no_hit(), point(1), wo, &b);
  ASSERT_EQ(b.count(), 1);
  ASSERT_TRUE(std::holds_alternative<Dielectric>(b.component(0)));
  EXPECT_FLOAT_EQ(std::get<Dielectric>(b.component(0)).eta, 1.33f);
  // A lossless smooth solid: albedo 1 (importance units).
  const Estimate a = albedo(b, wo, 20000);
  EXPECT_NEAR(a.mean.r, 1.0f, 1e-5f);

  mats.bsdf(no_hit(), point(2), wo, &b);
  ASSERT_EQ(b.count(), 1);
  EXPECT_TRUE(std::holds_alternative<TintedRoughDielectric>(b.component(0)));
  // Transmission samples go to the other side of the surface.
  Pcg32 rng(1);
  int through = 0;
  for (int i = 0; i < 1000; ++i) {
    const BsdfSample bs = b.sample(wo, rng.next_float(), rng.next_vec2());
    if (bs.valid() && bs.is_transmission()) {
      ++through;
      EXPECT_LT(bs.wi.z, 0.0f);
    }
  }
  EXPECT_GT(through, 800);
}

TEST(Material, VolumeAbsorptionCoefficient) {
  scene::Scene s;
  scene::Material m;
  m.transmission = 1.0f;
  m.has_volume = true;
  m.attenuation_color = Spectrum(0.5f, 0.25f, 1.0f);
  m.attenuation_distance = 2.0f;
  s.materials.push_back(m);
  const Textures tex(s);
  const Materials mats(s, tex);
  // sigma = -ln(c) / d.
  EXPECT_NEAR(mats.info(0).sigma_a.r, std::log(2.0f) / 2.0f, 1e-6f);
  EXPECT_NEAR(mats.info(0).sigma_a.g, std::log(4.0f) / 2.0f, 1e-6f);
  EXPECT_NEAR(mats.info(0).sigma_a.b, 0.0f, 1e-7f);
}

// ---------------------------------------------------------------------------
// Orientation and the light-leak rule

TEST(Material, TwoSidedFlipAndLeakRule) {
  scene::Scene s;
  s.materials.push_back(procedural::lambert_material(Spectrum(0.5f)));
  const Textures tex(s);
  const Materials mats(s, tex);
  // Seen from the back, an opaque surface shades with flipped normals.
  Bsdf b;
  mats.bsdf(no_hit(), point(0), Vec3(0, 0, -1), &b);
  EXPECT_NEAR(b.frame.n.z, -1.0f, 1e-6f);
  EXPECT_NEAR(b.ng.z, -1.0f, 1e-6f);
  EXPECT_GT(b.eval(Vec3(0, 0, -1), glm::normalize(Vec3(1, 0, -1))).r, 0.0f);
  // A shading normal tilted away from the geometric one: directions below
  // the geometric plane but above the shading plane get nothing.
  geometry::SurfacePoint sp = point(0);
  sp.shading_normal = glm::normalize(Vec3(0.5f, 0.0f, 1.0f));
  mats.bsdf(no_hit(), sp, Vec3(0, 0, 1), &b);
  const Vec3 leak = glm::normalize(Vec3(1.0f, 0.0f, -0.1f));  // above the shading plane, below ng's
  ASSERT_GT(glm::dot(leak, b.frame.n), 0.0f);
  EXPECT_EQ(b.eval(Vec3(0, 0, 1), leak), Spectrum(0.0f));
  EXPECT_EQ(b.pdf(Vec3(0, 0, 1), leak), 0.0f);
  Pcg32 rng(2);
  for (int i = 0; i < 2000; ++i) {
    const BsdfSample bs = b.sample(Vec3(0, 0, 1), rng.next_float(), rng.next_vec2());
    if (bs.valid()) {
      ASSERT_GT(bs.wi.z, 0.0f) << "a reflection below the geometric surface";
    }
  }
  // A viewer on the far side of the shading normal but the near side of the
  // geometric one: the shading normal is bent towards the geometric one
  // (render/shading_normals.h) until the viewer's mirror reflection is above
  // the surface by min(0.9 wo.z, 0.01), and no further.
  const Vec3 wo_grazing = glm::normalize(Vec3(-1.0f, 0.0f, 0.2f));
  ASSERT_LT(glm::dot(wo_grazing, sp.shading_normal), 0.0f);
  mats.bsdf(no_hit(), sp, wo_grazing, &b);
  const Vec3 r = 2.0f * glm::dot(b.frame.n, wo_grazing) * b.frame.n - wo_grazing;
  EXPECT_NEAR(r.z, std::min(0.9f * wo_grazing.z, 0.01f), 1e-4f);
  EXPECT_GT(glm::dot(b.frame.n, wo_grazing), 0.0f);
  EXPECT_GT(b.frame.n.z, sp.shading_normal.z);
  EXPECT_NEAR(b.frame.n.y, 0.0f, 1e-6f);  // in the plane of ns and ng
}

// ---------------------------------------------------------------------------
// Tangents, normal maps, anisotropy

TEST(Material, GeneratedTangentAndNormalMap) {
  scene::Scene s;
  // Normal map texels (tangent space, encoded 0.5 + 0.5 n): +Y of the map.
  s.images.push_back(image(1, 1, 3, {0.5f, 1.0f, 0.5f}));
  scene::Material m = procedural::lambert_material(Spectrum(0.5f));
  m.normal_texture.image = 0;
  s.materials.push_back(m);
  // A quad in the xy plane facing +z with u along +x and v along +y.
  procedural::add_mesh(s, procedural::quad({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 0));
  const Textures tex(s);
  const Materials mats(s, tex);
  geometry::Hit hit;
  hit.instance = 0;
  hit.primitive = 0;
  hit.triangle = 0;
  geometry::SurfacePoint sp = point(0);
  const glm::vec4 t = mats.tangent(hit, sp, 0);
  EXPECT_NEAR(t.x, 1.0f, 1e-6f);
  EXPECT_NEAR(t.y, 0.0f, 1e-6f);
  // v increases along +y here, so "up" in the image (decreasing v) is -y:
  // B = w cross(N, T) = w (+y) must be -y.
  EXPECT_EQ(t.w, -1.0f);
  // n_ts = (0, 1, 0): the shading normal tilts fully to B = -y, then is
  // bent back towards +z (render/shading_normals.h) until the mirror
  // reflection of this viewer on that side (45 degrees) is above the surface:
  // phi = (45 + acos 0.01) / 2 = 67.2 degrees from +z, towards -y.
  Bsdf b;
  const Vec3 wo = glm::normalize(Vec3(0.0f, -1.0f, 1.0f));
  mats.bsdf(hit, sp, wo, &b);
  const float phi = 0.5f * (kPi / 4.0f + std::acos(0.01f));
  EXPECT_NEAR(b.frame.n.y, -std::sin(phi), 1e-4f);
  EXPECT_NEAR(b.frame.n.z, std::cos(phi), 1e-4f);
  EXPECT_NEAR(b.frame.n.x, 0.0f, 1e-5f);
  // A flat texel (0.5, 0.5, 1) leaves the normal alone.
  s.images[0].texels = {0.5f, 0.5f, 1.0f};
  const Textures tex2(s);
  const Materials mats2(s, tex2);
  mats2.bsdf(hit, sp, wo, &b);
  EXPECT_NEAR(b.frame.n.z, 1.0f, 1e-5f);
}

TEST(Material, AnisotropyRotatesTheFrame) {
  scene::Scene s;
  scene::Material m;
  m.metallic = 1.0f;
  m.roughness = 0.3f;
  m.anisotropy_strength = 1.0f;
  m.anisotropy_rotation = kPiOver2;  // along the bitangent
  s.materials.push_back(m);
  procedural::add_mesh(s, procedural::quad({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 0));
  const Textures tex(s);
  const Materials mats(s, tex);
  geometry::Hit hit;
  hit.instance = 0;
  Bsdf b;
  mats.bsdf(hit, point(0), Vec3(0, 0, 1), &b);
  ASSERT_GE(b.count(), 1);
  const auto* ts = std::get_if<TorranceSparrow>(&b.component(0));
  ASSERT_NE(ts, nullptr);
  EXPECT_NEAR(ts->distribution.alpha_x, 1.0f, 1e-6f);  // mix(alpha, 1, 1^2)
  EXPECT_NEAR(ts->distribution.alpha_y, 0.09f, 1e-6f);
  // Tangent +x, handedness -1 (B = -y): rotated by 90 degrees the
  // anisotropy direction is B = -y.
  EXPECT_NEAR(std::abs(b.frame.s.y), 1.0f, 1e-5f);
}

// ---------------------------------------------------------------------------
// ODRAZ_materials_bsdf

TEST(Material, OdrazLobes) {
  scene::Scene s;
  s.source_path = "scene.gltf";
  s.materials.push_back(procedural::lobe_material("lambert", {{"rho", {0.3f}}}));
  s.materials.push_back(procedural::lobe_material("mirror", {}));
  s.materials.push_back(procedural::lobe_material("dielectric", {{"eta", {1.5f}}}));
  s.materials.push_back(procedural::lobe_material("ward", {{"rho_d", {0.3f}}, {"rho_s", {0.2f}}, {"alpha_x", {0.1f}},
                                                           {"alpha_y", {0.3f}}}));
  const Textures tex(s);
  const Materials mats(s, tex);
  Bsdf b;
  mats.bsdf(no_hit(), point(0), Vec3(0, 0, 1), &b);
  ASSERT_EQ(b.count(), 1);
  EXPECT_TRUE(std::holds_alternative<Lambert>(b.component(0)));
  EXPECT_NEAR(b.eval(Vec3(0, 0, 1), dir_theta(20)).r, 0.3f / kPi, 1e-6f);
  mats.bsdf(no_hit(), point(1), Vec3(0, 0, 1), &b);
  EXPECT_TRUE(std::holds_alternative<Mirror>(b.component(0)));
  EXPECT_TRUE(mats.info(1).has_delta);
  EXPECT_TRUE(mats.info(2).transmissive);
  mats.bsdf(no_hit(), point(3), Vec3(0, 0, 1), &b);
  EXPECT_TRUE(std::holds_alternative<Ward>(b.component(0)));

  auto expect_error = [](scene::Material m, const std::string& needle) {
    scene::Scene s2;
    s2.source_path = "bad.gltf";
    m.name = "thing";
    s2.materials.push_back(m);
    const Textures t2(s2);
    try {
      const Materials m2(s2, t2);
      ADD_FAILURE() << "no error for " << needle;
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("bad.gltf"), std::string::npos) << msg;
      EXPECT_NE(msg.find("'thing'"), std::string::npos) << msg;
      EXPECT_NE(msg.find(needle), std::string::npos) << msg;
    }
  };
  expect_error(procedural::lobe_material("no-such-lobe", {}), "no-such-lobe");
  expect_error(procedural::lobe_material("lambert", {{"rho", {-0.5f}}}), "rho");
  expect_error(procedural::lobe_material("lambert", {{"rho", {std::nanf("")}}}), "rho");
  expect_error(procedural::lobe_material("modified-phong", {{"rho_d", {0.7f}}, {"rho_s", {0.5f}}}), "rho_d + rho_s");
  expect_error(procedural::lobe_material("lambert", {{"albedo", {0.5f}}}), "albedo");
}

// A fitted material (a microfacet lobe plus its "diffuse" Lambert term, as
// `odraz fit` writes it) is the same BSDF under both microfacet sampling
// strategies (the study's knob): same components, same f, and the
// sample-weight expectation of f cos / pdf (its albedo) agrees. Tolerance:
// 2^16 samples of weights bounded by ~1.5 give a standard error below 3e-3
// per estimate; 5 sigma of the difference of two is 0.02.
TEST(Material, FittedDiffuseTermUnderEverySamplingStrategy) {
  scene::Scene s;
  s.source_path = "scene.gltf";
  s.materials.push_back(procedural::lobe_material("torrance-sparrow", {{"alpha", {0.3f}}, {"diffuse", {0.4f}}}));
  const Textures tex(s);
  std::vector<double> albedo;
  for (MicrofacetSampling sampling : {MicrofacetSampling::VisibleNormals, MicrofacetSampling::FullDistribution}) {
    MaterialOptions opt;
    opt.sampling = sampling;
    const Materials mats(s, tex, opt);
    Bsdf b;
    mats.bsdf(no_hit(), point(0), Vec3(0, 0, 1), &b);
    EXPECT_EQ(b.count(), 2) << "the diffuse term is kept";
    const Vec3 wo = dir_theta(40.0f);
    EXPECT_NEAR(b.eval(wo, dir_theta(20.0f, 2.0f)).r, 0.4f / kPi + std::visit([&](const auto& l) {
      return l.eval(wo, dir_theta(20.0f, 2.0f)).r; }, make_lobe("torrance-sparrow", {{"alpha", parse_param_value("0.3")}})),
                1e-5f);
    Pcg32 rng(7);
    double sum = 0.0;
    const int n = 1 << 16;
    for (int i = 0; i < n; ++i) {
      const BsdfSample smp = b.sample(wo, rng.next_float(), rng.next_vec2());
      if (smp.valid()) sum += double(smp.f.r) * std::abs(smp.wi.z) / smp.pdf;
    }
    albedo.push_back(sum / n);
  }
  EXPECT_NEAR(albedo[0], albedo[1], 0.02);
  EXPECT_GT(albedo[1], 0.4 * 0.9) << "the Lambert term's albedo 0.4 is part of it";
}

// Every lobe of the registry (odraz/lobe_factory.h) renders when a scene
// names it, with its defaults, and its BSDF is the library lobe's: f cos
// agrees to float rounding (1e-5 relative) on a few direction pairs.
TEST(Material, EveryRegisteredLobeRenders) {
  scene::Scene s;
  s.source_path = "scene.gltf";
  for (const std::string& n : lobe_names()) s.materials.push_back(procedural::lobe_material(n, {}));
  const Textures tex(s);
  const Materials mats(s, tex);
  for (size_t i = 0; i < s.materials.size(); ++i) {
    SCOPED_TRACE(lobe_names()[i]);
    const AnyLobe lobe = make_lobe(lobe_names()[i], {});
    Bsdf b;
    mats.bsdf(no_hit(), point(int(i)), Vec3(0, 0, 1), &b);
    ASSERT_GE(b.count(), 1);
    for (float to : {0.0f, 35.0f, 70.0f})
      for (float ti : {10.0f, 50.0f}) {
        const Vec3 wo = dir_theta(to), wi = dir_theta(ti, 2.0f);
        const Spectrum want = std::visit([&](const auto& l) { return l.eval(wo, wi); }, lobe);
        const Spectrum got = b.eval(wo, wi);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], 1e-5f * std::max(1.0f, want[c])) << to << " " << ti;
      }
  }
}

// ---------------------------------------------------------------------------
// Emission

TEST(Material, EmissionFrontFaceUnlessDoubleSided) {
  scene::Scene s;
  s.images.push_back(image(1, 1, 3, {0.5f, 0.5f, 0.5f}));
  scene::Material m = procedural::lambert_material(Spectrum(0.5f));
  m.emissive = Spectrum(2.0f, 4.0f, 6.0f);
  s.materials.push_back(m);
  m.double_sided = true;
  m.emissive_texture.image = 0;
  s.materials.push_back(m);
  const Textures tex(s);
  const Materials mats(s, tex);
  EXPECT_EQ(mats.emitted(point(0), Vec3(0, 0, 1)), Spectrum(2.0f, 4.0f, 6.0f));
  EXPECT_EQ(mats.emitted(point(0), Vec3(0, 0, -1)), Spectrum(0.0f));
  // Double-sided, times the sRGB-decoded texture (0.5 -> 0.214).
  const Spectrum back = mats.emitted(point(1), Vec3(0, 0, -1));
  EXPECT_NEAR(back.g, 4.0f * srgb_to_linear(0.5f), 1e-5f);
  EXPECT_TRUE(mats.info(0).emissive);
}

// Thin-walled transmission: roughness 0 passes straight through (a delta
// along -wo), roughness > 0 is the GGX lobe mirrored through the surface.
TEST(Material, ThinWalledTransmissionBlurredByRoughness) {
  scene::Scene s;
  scene::Material thin;
  thin.metallic = 0.0f;
  thin.roughness = 0.0f;
  thin.transmission = 1.0f;
  s.materials.push_back(thin);  // 0: smooth sheet
  thin.roughness = 0.5f;
  s.materials.push_back(thin);  // 1: rough sheet
  const Textures tex(s);
  const Materials mats(s, tex);
  Bsdf b;
  mats.bsdf(no_hit(), point(0), dir_theta(30.0f), &b);
  bool pass = false;
  for (int k = 0; k < b.count(); ++k) pass = pass || std::holds_alternative<PassThrough>(b.component(k));
  EXPECT_TRUE(pass) << "a smooth thin wall passes light straight through";

  ThinRoughTransmission t;
  t.lobe.distribution = MicrofacetDistribution::ggx(0.25f);
  t.transmittance = Spectrum(0.9f, 0.8f, 0.7f);
  // Its sampler draws its pdf (chi-square, 2e5 samples per direction, the
  // same test as the library lobes), it is reciprocal and loses energy.
  for (float deg : {0.0f, 40.0f, 80.0f}) lobetest::expect_chi2(t, dir_theta(deg), 3);
  lobetest::expect_reciprocal(t);
  lobetest::expect_energy_conserving(t);
  lobetest::expect_finite_everywhere(t, "thin-rough-transmission");
  // The lobe peaks straight through (at -wo) and never reflects.
  const Vec3 wo = dir_theta(35.0f);
  EXPECT_GT(t.eval(wo, -wo).x, t.eval(wo, -dir_theta(50.0f)).x);
  EXPECT_EQ(t.eval(wo, Vec3(-wo.x, -wo.y, wo.z)).x, 0.0f);
  const BsdfSample bs = t.sample(wo, 0.5f, Vec2(0.3f, 0.6f));
  ASSERT_TRUE(bs.valid());
  EXPECT_LT(bs.wi.z, 0.0f);
  EXPECT_TRUE(bs.is_transmission());
}
