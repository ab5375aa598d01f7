// Tests of render/lights.h: light selection, area-light sampling densities,
// punctual lights, and the environment map's orientation and importance
// sampling. Monte Carlo tolerances are 5 standard errors of the estimate
// (computed from the samples), so a correct implementation fails with
// probability < 1e-6 per check.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <cstdio>
#include <filesystem>
#include <string>

#include <unistd.h>

#include "common/error.h"
#include "image/image_io.h"
#include "odraz/rng.h"
#include "odraz/sampling.h"
#include "render/lights.h"
#include "render/procedural.h"

using namespace odraz;
using namespace odraz::render;

namespace {

struct Mean {
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  void add(double x) {
    sum += x;
    sum2 += x * x;
    ++n;
  }
  double mean() const { return sum / n; }
  double sigma() const { return std::sqrt(std::max(sum2 / n - mean() * mean(), 0.0) / n); }
};

// Ray / triangle (Moller-Trumbore); t > 0 on a hit.
bool hit_triangle(Vec3 o, Vec3 d, Vec3 p0, Vec3 p1, Vec3 p2, float* t) {
  const Vec3 e1 = p1 - p0, e2 = p2 - p0, pv = glm::cross(d, e2);
  const float det = glm::dot(e1, pv);
  if (std::abs(det) < 1e-12f) return false;
  const Vec3 tv = o - p0;
  const float u = glm::dot(tv, pv) / det;
  if (u < 0.0f || u > 1.0f) return false;
  const Vec3 qv = glm::cross(tv, e1);
  const float v = glm::dot(d, qv) / det;
  if (v < 0.0f || u + v > 1.0f) return false;
  *t = glm::dot(e2, qv) / det;
  return *t > 0.0f;
}

struct World {
  scene::Scene scene;
  std::unique_ptr<Textures> tex;
  std::unique_ptr<Materials> mats;
  std::unique_ptr<Lights> lights;
  void build() {
    tex = std::make_unique<Textures>(scene);
    mats = std::make_unique<Materials>(scene, *tex);
    scene::Bounds b;
    b.extend(Vec3(-1.0f));
    b.extend(Vec3(1.0f));
    lights = std::make_unique<Lights>(scene, *mats, b);
  }
};

std::string temp_dir() {
  const auto d = std::filesystem::temp_directory_path() / ("odraz_test_lights_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d.string();
}

}  // namespace

TEST(Lights, SelectionByPower) {
  World w;
  scene::Material m = procedural::lambert_material(Spectrum(0.5f));
  m.emissive = Spectrum(2.0f);
  const int mat = procedural::add_material(w.scene, m);
  // A 1 x 1 quad (two triangles of area 1/2) and a point light.
  procedural::add_mesh(w.scene, procedural::quad({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, mat));
  scene::PunctualLight pl;
  pl.intensity = 3.0f;
  w.scene.lights.push_back(pl);
  w.build();
  ASSERT_EQ(w.lights->count(), 3u);
  // Powers: pi A L = pi * 0.5 * 2 each triangle; 4 pi I = 12 pi for the point.
  const double total = kPi * 2.0 + 12.0 * kPi;
  EXPECT_NEAR(w.lights->selection_pmf(0), kPi / total, 1e-6);
  EXPECT_NEAR(w.lights->selection_pmf(2), 12.0 * kPi / total, 1e-6);
  geometry::Hit h;
  h.instance = 0;
  h.primitive = 0;
  h.triangle = 1;
  EXPECT_EQ(w.lights->area_light(h), 1);
}

// For a point facing a triangle light, the solid-angle density of sample()
// integrates to 1 over the directions that see the triangle:
//   integral p(w) dw = E_uniform-sphere[4 pi p(w) 1(w hits)] = 1.
// The density reported by sample() equals area_pdf at the sampled point,
// and the radiance is the emission.
TEST(Lights, AreaPdfIntegratesToOne) {
  World w;
  scene::Material m = procedural::lambert_material(Spectrum(0.5f));
  m.emissive = Spectrum(1.0f, 2.0f, 3.0f);
  const int mat = procedural::add_material(w.scene, m);
  scene::Primitive tri;
  tri.material = mat;
  tri.positions = {{-0.5f, 1.0f, -0.3f}, {0.7f, 1.2f, 0.1f}, {0.0f, 0.9f, 0.8f}};
  tri.indices = {0, 1, 2};  // facing down (-y), towards the reference point
  procedural::add_mesh(w.scene, tri);
  w.build();
  const Vec3 p(0.1f, 0.0f, 0.2f);
  Pcg32 rng(7);
  Mean integral;
  for (int i = 0; i < 400000; ++i) {
    const Vec3 d = sample_uniform_sphere(rng.next_vec2());
    float t;
    double v = 0.0;
    if (hit_triangle(p, d, tri.positions[0], tri.positions[1], tri.positions[2], &t))
      v = 4.0 * kPi * w.lights->area_pdf_unselected(0, p, p + t * d, Vec3(0.0f));
    integral.add(v);
  }
  EXPECT_NEAR(integral.mean(), 1.0, 5.0 * integral.sigma()) << "sigma " << integral.sigma();
  EXPECT_LT(integral.sigma(), 0.02);

  for (int i = 0; i < 1000; ++i) {
    const LightSample ls = w.lights->sample(p, rng.next_float(), rng.next_vec2());
    ASSERT_TRUE(ls.valid());
    float t;
    ASSERT_TRUE(hit_triangle(p, ls.wi, tri.positions[0], tri.positions[1], tri.positions[2], &t));
    EXPECT_NEAR(t, ls.distance, 1e-4f * ls.distance);
    const float pa = w.lights->area_pdf_unselected(0, p, p + ls.distance * ls.wi, Vec3(0.0f));
    EXPECT_NEAR(ls.pdf, pa, 1e-3f * pa);
    EXPECT_EQ(ls.radiance, Spectrum(1.0f, 2.0f, 3.0f));
  }
  // The back of a single-sided emitter gets no samples.
  const LightSample back = w.lights->sample(Vec3(0.1f, 3.0f, 0.2f), 0.5f, Vec2(0.3f, 0.3f));
  EXPECT_FALSE(back.valid());
}

// Next-event estimation of the irradiance from a square light agrees with
// an independent estimator (uniform directions over the hemisphere).
TEST(Lights, AreaIrradianceMatchesUniformSampling) {
  World w;
  scene::Material m = procedural::lambert_material(Spectrum(0.5f));
  m.emissive = Spectrum(1.0f);
  const int mat = procedural::add_material(w.scene, m);
  // 1 x 1 square at height 1 facing down.
  procedural::add_mesh(w.scene, procedural::quad({-0.5f, 1.0f, -0.5f}, {1, 0, 0}, {0, 0, 1}, mat));
  w.build();
  const Vec3 p(0.2f, 0.0f, 0.1f), n(0, 1, 0);
  Pcg32 rng(11);
  Mean nee, uni;
  const auto& q = w.scene.meshes[0].primitives[0];
  for (int i = 0; i < 200000; ++i) {
    const LightSample ls = w.lights->sample(p, rng.next_float(), rng.next_vec2());
    nee.add(ls.valid() ? double(ls.radiance.r) * std::max(0.0f, glm::dot(ls.wi, n)) / ls.pdf : 0.0);
    Vec3 d = sample_uniform_hemisphere(rng.next_vec2());
    d = Vec3(d.x, d.z, d.y);  // hemisphere around +y
    float t;
    const bool h = hit_triangle(p, d, q.positions[0], q.positions[1], q.positions[2], &t) ||
                   hit_triangle(p, d, q.positions[0], q.positions[2], q.positions[3], &t);
    uni.add(h ? double(d.y) * 2.0 * kPi : 0.0);
  }
  const double sigma = std::sqrt(sqr(nee.sigma()) + sqr(uni.sigma()));
  EXPECT_NEAR(nee.mean(), uni.mean(), 5.0 * sigma);
  EXPECT_LT(nee.sigma(), uni.sigma() * 0.5) << "light sampling should beat uniform sampling";
}

TEST(Lights, PunctualLights) {
  World w;
  scene::PunctualLight point;
  point.type = scene::PunctualLight::Type::Point;
  point.color = Spectrum(1.0f, 0.5f, 0.25f);
  point.intensity = 8.0f;
  point.position = Vec3(0.0f, 2.0f, 0.0f);
  w.scene.lights.push_back(point);
  w.build();
  const LightSample ls = w.lights->sample(Vec3(0.0f), 0.3f, Vec2(0.5f));
  ASSERT_TRUE(ls.valid());
  EXPECT_TRUE(ls.delta);
  EXPECT_FLOAT_EQ(ls.pdf, 1.0f);
  EXPECT_FLOAT_EQ(ls.distance, 2.0f);
  EXPECT_NEAR(ls.radiance.r, 8.0f / 4.0f, 1e-6f);  // I / r^2
  EXPECT_NEAR(ls.radiance.b, 2.0f / 4.0f, 1e-6f);
  EXPECT_NEAR(ls.wi.y, 1.0f, 1e-6f);

  // Spot pointing down: full inside the inner cone, 0 outside the outer,
  // ((cos - cos_o) / (cos_i - cos_o))^2 between.
  World s;
  scene::PunctualLight spot;
  spot.type = scene::PunctualLight::Type::Spot;
  spot.intensity = 1.0f;
  spot.position = Vec3(0.0f, 1.0f, 0.0f);
  spot.direction = Vec3(0.0f, -1.0f, 0.0f);
  spot.inner_cone = 0.2f;
  spot.outer_cone = 0.6f;
  s.scene.lights.push_back(spot);
  s.build();
  auto at_angle = [&](float a) {
    const Vec3 p(std::tan(a), 0.0f, 0.0f);  // seen from the light at angle a off-axis
    const LightSample l = s.lights->sample(p, 0.5f, Vec2(0.5f));
    return l.radiance.r * sqr(l.distance);  // intensity towards p
  };
  EXPECT_NEAR(at_angle(0.1f), 1.0f, 1e-5f);
  EXPECT_NEAR(at_angle(0.7f), 0.0f, 1e-7f);
  const float t = (std::cos(0.4f) - std::cos(0.6f)) / (std::cos(0.2f) - std::cos(0.6f));
  EXPECT_NEAR(at_angle(0.4f), t * t, 1e-4f);

  // Directional: irradiance E towards -direction.
  World d;
  scene::PunctualLight sun;
  sun.type = scene::PunctualLight::Type::Directional;
  sun.intensity = 5.0f;
  sun.direction = glm::normalize(Vec3(1.0f, -1.0f, 0.0f));
  d.scene.lights.push_back(sun);
  d.build();
  const LightSample ds = d.lights->sample(Vec3(0.0f), 0.5f, Vec2(0.5f));
  ASSERT_TRUE(ds.valid());
  EXPECT_TRUE(std::isinf(ds.distance));
  EXPECT_NEAR(ds.radiance.g, 5.0f, 1e-6f);
  EXPECT_NEAR(glm::dot(ds.wi, -sun.direction), 1.0f, 1e-6f);
}

TEST(Lights, UniformSky) {
  World w;
  procedural::uniform_sky(w.scene, Spectrum(0.5f, 1.0f, 2.0f));
  w.scene.environment.scale = 2.0f;
  w.build();
  ASSERT_TRUE(w.lights->has_environment());
  EXPECT_FALSE(w.lights->has_environment_map());
  const LightSample ls = w.lights->sample(Vec3(0.0f), 0.5f, Vec2(0.2f, 0.7f));
  ASSERT_TRUE(ls.valid());
  EXPECT_NEAR(ls.pdf, kInv4Pi, 1e-7f);
  EXPECT_EQ(ls.radiance, Spectrum(1.0f, 2.0f, 4.0f));
  EXPECT_EQ(w.lights->environment_radiance(Vec3(0, 1, 0)), Spectrum(1.0f, 2.0f, 4.0f));
  EXPECT_NEAR(w.lights->environment_pdf(Vec3(1, 0, 0)), kInv4Pi, 1e-7f);
}

TEST(Lights, EnvironmentOrientation) {
  auto uv = [](Vec3 d) { return EnvironmentMap::direction_to_uv(glm::normalize(d)); };
  EXPECT_NEAR(uv({0, 0, 1}).x, 0.5f, 1e-6f);
  EXPECT_NEAR(uv({0, 0, 1}).y, 0.5f, 1e-6f);
  EXPECT_NEAR(uv({1, 0, 0}).x, 0.25f, 1e-6f);
  EXPECT_NEAR(uv({-1, 0, 0}).x, 0.75f, 1e-6f);
  EXPECT_NEAR(std::fmod(uv({0, 0, -1}).x + 1e-6f, 1.0f), 0.0f, 1e-5f);
  EXPECT_NEAR(uv({0, 1, 0}).y, 0.0f, 1e-6f);
  EXPECT_NEAR(uv({0, -1, 0}).y, 1.0f, 1e-6f);
  Pcg32 rng(3);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 d = sample_uniform_sphere(rng.next_vec2());
    const Vec3 back = EnvironmentMap::uv_to_direction(EnvironmentMap::direction_to_uv(d));
    ASSERT_NEAR(glm::length(back - d), 0.0f, 1e-4f);
  }
  // A 4 x 2 map with one bright texel column at u in [0.25, 0.5): +x side;
  // its centre u = 0.375 looks along phi = 45 degrees (+x +z).
  std::vector<Spectrum> tex(8, Spectrum(0.0f));
  tex[1] = tex[5] = Spectrum(1.0f);
  const EnvironmentMap m(4, 2, tex, 1.0f, 0.0f);
  EXPECT_NEAR(m.radiance(glm::normalize(Vec3(1.0f, 0.1f, 1.0f))).r, 1.0f, 1e-5f);
  EXPECT_EQ(m.radiance(glm::normalize(Vec3(-1.0f, 0.1f, 0.4f))), Spectrum(0.0f));
  // Bilinear between centres: at u = 0.3106 (phi = atan2(1, 0.4)), 0.7424
  // of the way from texel 0's centre (u = 0.125, dark) to texel 1's.
  const float u = 0.5f - std::atan2(1.0f, 0.4f) / (2.0f * kPi);
  EXPECT_NEAR(m.radiance(glm::normalize(Vec3(1.0f, 0.1f, 0.4f))).r, u * 4.0f - 0.5f, 1e-5f);
  // Rotated by 90 degrees about +y, +z goes where +x was: the bright
  // region (around +x +z in the map) moves to around +x -z in the world.
  const EnvironmentMap r(4, 2, tex, 1.0f, 90.0f);
  EXPECT_NEAR(r.radiance(glm::normalize(Vec3(1.0f, 0.1f, -1.0f))).r, 1.0f, 1e-5f);
  EXPECT_EQ(r.radiance(glm::normalize(Vec3(-1.0f, 0.1f, 0.4f))), Spectrum(0.0f));
}

// Importance sampling of an equirectangular map:
//  - the pdf integrates to 1 over the sphere (uniform-sphere MC);
//  - E[L(w) / p(w)] over the map's own samples = the exact integral of L
//    (a sum over texels of L x texel solid angle), with far less variance
//    than uniform sampling;
//  - a chi-square test of the sampled texel counts against the pdf
//    (8 x 4 blocks of texels, 31 dof; 0.001 critical value 61.1).
TEST(Lights, EnvironmentImportanceSampling) {
  const int W = 32, H = 16;
  std::vector<Spectrum> tex(size_t(W * H));
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      tex[size_t(y * W + x)] = Spectrum(0.05f + 0.1f * float((x * 7 + y * 3) % 5)) +
                               ((x == 20 && y == 5) ? Spectrum(200.0f, 100.0f, 50.0f) : Spectrum(0.0f));
  const EnvironmentMap m(W, H, tex, 1.5f, 30.0f);
  // The integral of the (bilinear) radiance over the sphere: the midpoint
  // rule in (u, v) on a 32x finer grid, dw = 2 pi^2 sin(theta) du dv (its
  // error, h^2 times the kinks at texel centres, is far below 5 sigma).
  double exact = 0.0;
  {
    const int F = 32, NU = W * F, NV = H * F;
    const float r = 30.0f * kPi / 180.0f;
    for (int j = 0; j < NV; ++j)
      for (int i = 0; i < NU; ++i) {
        const Vec2 c((i + 0.5f) / NU, (j + 0.5f) / NV);
        const Vec3 dm = EnvironmentMap::uv_to_direction(c);
        const Vec3 dw3(std::cos(r) * dm.x + std::sin(r) * dm.z, dm.y, -std::sin(r) * dm.x + std::cos(r) * dm.z);
        exact += luminance(m.radiance(dw3)) * 2.0 * kPi * kPi * std::sin(kPi * c.y) / (double(NU) * NV);
      }
  }
  Pcg32 rng(21);
  Mean pdf_int, is, uni;
  std::vector<double> hist(32, 0.0), expect(32, 0.0);
  const int N = 200000;
  int empty = 0;
  for (int i = 0; i < N; ++i) {
    const Vec3 d = sample_uniform_sphere(rng.next_vec2());
    pdf_int.add(4.0 * kPi * m.pdf(d));
    uni.add(4.0 * kPi * luminance(m.radiance(d)));
    float p = 0.0f;
    const Vec3 s = m.sample(rng.next_vec2(), &p);
    if (!(p > 0.0f)) {  // exactly at a pole: no density per solid angle, an empty sample
      ++empty;
      is.add(0.0);
      continue;
    }
    ASSERT_NEAR(p, m.pdf(s), 1e-3f * p);
    is.add(luminance(m.radiance(s)) / p);
    // Bin by texel block in the map frame (undo the 30 degree rotation).
    const float r = 30.0f * kPi / 180.0f;
    const Vec3 dm(std::cos(r) * s.x - std::sin(r) * s.z, s.y, std::sin(r) * s.x + std::cos(r) * s.z);
    const Vec2 uv = EnvironmentMap::direction_to_uv(dm);
    hist[size_t(std::min(int(uv.y * 4), 3) * 8 + std::min(int(uv.x * 8), 7))] += 1.0;
  }
  // Expected counts from the pdf: integrate pdf over each block's texels.
  for (int y = 0; y < H; ++y) {
    const double dw = 2.0 * kPi / W * (std::cos(kPi * y / H) - std::cos(kPi * (y + 1) / H));
    for (int x = 0; x < W; ++x) {
      const Vec2 c((x + 0.5f) / W, (y + 0.5f) / H);
      const float r = 30.0f * kPi / 180.0f;
      const Vec3 dm = EnvironmentMap::uv_to_direction(c);
      const Vec3 dw3(std::cos(r) * dm.x + std::sin(r) * dm.z, dm.y, -std::sin(r) * dm.x + std::cos(r) * dm.z);
      // Probability of the texel = p(u, v) / (W H), with p(u, v) = p(w) 2 pi^2 sin(theta).
      (void)dw;
      const double p_uv = double(m.pdf(dw3)) * 2.0 * kPi * kPi * std::sin(kPi * c.y);
      expect[size_t((y / 4) * 8 + x / 4)] += p_uv / double(W * H) * N;
    }
  }
  double chi2 = 0.0;
  for (int b = 0; b < 32; ++b) chi2 += sqr(hist[size_t(b)] - expect[size_t(b)]) / expect[size_t(b)];
  EXPECT_NEAR(pdf_int.mean(), 1.0, 5.0 * pdf_int.sigma());
  EXPECT_NEAR(is.mean(), exact, 5.0 * is.sigma()) << "exact " << exact;
  EXPECT_NEAR(uni.mean(), exact, 5.0 * uni.sigma());
  EXPECT_LT(is.sigma(), 0.2 * uni.sigma());
  EXPECT_LT(chi2, 61.1);
  EXPECT_LT(empty, 10);
}

// An environment EXR read through image::read_image: the orientation
// convention end to end, and a clear error for a missing file.
TEST(Lights, EnvironmentFromFile) {
  const std::string dir = temp_dir();
  const std::string path = dir + "/env.exr";
  image::FloatImage img;
  img.width = 8;
  img.height = 4;
  img.channel_names = {"R", "G", "B"};
  img.pixels.assign(8 * 4 * 3, 0.0f);
  // Column 2 (u in [0.25, 0.375), around +x) red.
  for (int y = 0; y < 4; ++y) img.pixels[size_t((y * 8 + 2) * 3 + 0)] = 4.0f;
  image::write_exr(path, img, {});
  World w;
  w.scene.environment.type = scene::Environment::Type::Map;
  w.scene.environment.map_path = path;
  w.scene.environment.scale = 0.5f;
  w.build();
  ASSERT_TRUE(w.lights->has_environment_map());
  // Texel 2's centre, u = 0.3125: phi = 2 pi (0.5 - 0.3125) = 67.5 degrees.
  EXPECT_NEAR(w.lights->environment_radiance(Vec3(0.9238795f, 0.0f, 0.3826834f)).r, 2.0f, 1e-4f);
  EXPECT_EQ(w.lights->environment_radiance(Vec3(-1.0f, 0.0f, 0.0f)), Spectrum(0.0f));

  World bad;
  bad.scene.environment.type = scene::Environment::Type::Map;
  bad.scene.environment.map_path = dir + "/missing.exr";
  EXPECT_THROW(bad.build(), InputError);

  // A NaN texel: refused, naming the file and the texel. (write_exr
  // replaces NaN, so the file is a hand-written PFM, which OpenImageIO
  // reads: "PF", size, -1 = little-endian, rows bottom to top.)
  const std::string nan_path = dir + "/nan.pfm";
  {
    std::ofstream f(nan_path, std::ios::binary);
    f << "PF\n8 4\n-1.0\n";
    for (int row = 3; row >= 0; --row)
      for (int x = 0; x < 8; ++x)
        for (int c = 0; c < 3; ++c) {
          const float v = row == 1 && x == 5 && c == 1 ? std::numeric_limits<float>::quiet_NaN() : 0.5f;
          f.write(reinterpret_cast<const char*>(&v), sizeof v);
        }
  }
  World with_nan;
  with_nan.scene.environment.type = scene::Environment::Type::Map;
  with_nan.scene.environment.map_path = nan_path;
  try {
    with_nan.build();
    ADD_FAILURE() << "an environment map with a NaN texel was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(nan_path), std::string::npos) << what;
    EXPECT_NE(what.find("pixel (5, 1) channel G is NaN"), std::string::npos) << what;
  }
  std::filesystem::remove_all(dir);
}

// The real OrientationLatLong.exr from the shared assets (skipped when the
// folder is absent): the map is readable and importance-samplable.
TEST(Lights, SharedEnvironmentMaps) {
  const std::string dir = std::string(ODRAZ_SOURCE_DIR) + "/../shared/assets/envmaps";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "shared assets not found at " << dir;
  for (const char* f : {"/openexr-images/OrientationLatLong.exr", "/polyhaven/studio_small_03_1k.hdr"}) {
    const std::string path = dir + f;
    if (!std::filesystem::exists(path)) continue;
    World w;
    w.scene.environment.type = scene::Environment::Type::Map;
    w.scene.environment.map_path = path;
    w.build();
    ASSERT_TRUE(w.lights->has_environment_map()) << path;
    Pcg32 rng(1);
    Mean pdf_int;
    for (int i = 0; i < 100000; ++i) pdf_int.add(4.0 * kPi * w.lights->environment_map().pdf(sample_uniform_sphere(rng.next_vec2())));
    EXPECT_NEAR(pdf_int.mean(), 1.0, 5.0 * pdf_int.sigma()) << path;
  }
}
