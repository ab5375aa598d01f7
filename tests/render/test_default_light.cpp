// tests/render/test_default_light.cpp: no silent black. A scene without any
// light (no emitter, no punctual light, no environment) is lit by the
// default white sky of radiance 1 (RenderSettings::default_light, on by
// default) and RenderResult::default_light_used says so; with
// default_light = false it renders exactly black.
//
// The furnace: a convex (flat-faceted, so shading and geometric normals
// agree) Lambert ball of albedo 1 under a uniform sky of 1 reflects
// L = rho x L_sky = 1 in every direction, and the background shows the sky,
// 1: every pixel's expectation is 1. The tolerance is 5 sigma of each
// pixel's reported standard error (the variance AOV, 64 samples; cosine
// sampling makes every sample exactly rho L here) plus 1e-5 for float
// rounding.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "geometry/geometry.h"
#include "render/integrator.h"
#include "render/lights.h"
#include "render/material.h"
#include "render/procedural.h"
#include "render/renderer.h"
#include "render/texture.h"

namespace {

using namespace odraz;
using namespace odraz::render;
namespace proc = odraz::render::procedural;

// A white (albedo 1) faceted Lambert ball and a camera: no light of any kind.
scene::Scene white_ball() {
  scene::Scene s;
  s.source_path = "<white ball, no light>";
  const int m = proc::add_material(s, proc::lambert_material(Spectrum(1.0f)));
  proc::add_mesh(s, proc::sphere({0.0f, 0.0f, 0.0f}, 1.0f, m, 32, 16, false), glm::mat4(1.0f), "ball");
  s.cameras.push_back(proc::look_at({0.0f, 0.5f, 3.2f}, {0.0f, 0.0f, 0.0f}, 0.8f));
  return s;
}

RenderSettings settings(bool default_light) {
  RenderSettings s;
  s.width = s.height = 16;
  s.spp = 64;
  s.seed = 11;
  s.threads = 2;
  s.aovs = {Aov::Variance};
  s.default_light = default_light;
  return s;
}

// Counts pixels (x channels) farther from `expect` than the tolerance.
int count_off(const image::FloatImage& img, float expect, bool exact) {
  const int nc = img.channels();
  int bad = 0;
  double sum = 0.0, worst = 0.0;
  for (int p = 0; p < img.width * img.height; ++p)
    for (int c = 0; c < 3; ++c) {
      const double v = img.pixels[size_t(p) * size_t(nc) + size_t(c)];
      sum += v;
      worst = std::max(worst, std::abs(v - expect));
    }
  std::printf("[ default light ] expected %g: mean %.7f, max |error| %.3g over %d values\n", double(expect),
              sum / (3.0 * img.width * img.height), worst, 3 * img.width * img.height);
  for (int p = 0; p < img.width * img.height; ++p)
    for (int c = 0; c < 3; ++c) {
      const float v = img.pixels[size_t(p) * size_t(nc) + size_t(c)];
      const float sigma = std::sqrt(img.pixels[size_t(p) * size_t(nc) + size_t(nc - 3 + c)]);
      const float tol = exact ? 0.0f : 5.0f * sigma + 1e-5f;
      if (!(std::abs(v - expect) <= tol) && bad++ < 5)
        ADD_FAILURE() << "pixel " << p << " channel " << c << " = " << v << ", expected " << expect << " +- " << tol;
    }
  return bad;
}

TEST(DefaultLight, UnlitWhiteBallIsAFurnaceUnderTheDefaultSky) {
  const scene::Scene sc = white_ball();
  const geometry::Geometry geo(sc);
  const RenderResult r = render::render(sc, geo, settings(true));
  EXPECT_TRUE(r.default_light_used);
  // The analysis sees the default sky as an environment, so the uniform-sky
  // Lambert kernel runs with the convex body's depth bound.
  EXPECT_TRUE(r.features.env);
  EXPECT_TRUE(r.features.default_light);
  EXPECT_FALSE(r.features.env_map);
  EXPECT_TRUE(r.features.lit);
  EXPECT_EQ(r.kernel, KernelId::LambertSky);
  EXPECT_EQ(r.max_depth, 1);
  EXPECT_NE(format_effects(r.features).find("the default white sky"), std::string::npos) << format_effects(r.features);
  EXPECT_EQ(count_off(r.image, 1.0f, false), 0);
}

TEST(DefaultLight, OffTheSceneStaysBlack) {
  const scene::Scene sc = white_ball();
  const geometry::Geometry geo(sc);
  const RenderResult r = render::render(sc, geo, settings(false));
  EXPECT_FALSE(r.default_light_used);
  EXPECT_FALSE(r.features.env);
  EXPECT_FALSE(r.features.default_light);
  EXPECT_FALSE(r.features.lit);
  EXPECT_EQ(count_off(r.image, 0.0f, true), 0);
}

// Any light of the scene's own keeps the default away: its own sky (0.25,
// the image is 0.25), or a punctual light even of intensity 0 (the author's
// choice: black, no default).
TEST(DefaultLight, AnyLightOfTheScenesOwnWins) {
  {
    scene::Scene sc = white_ball();
    proc::uniform_sky(sc, Spectrum(0.25f));
    const geometry::Geometry geo(sc);
    const RenderResult r = render::render(sc, geo, settings(true));
    EXPECT_FALSE(r.default_light_used);
    EXPECT_FALSE(r.features.default_light);
    EXPECT_EQ(count_off(r.image, 0.25f, false), 0);
  }
  {
    scene::Scene sc = white_ball();
    scene::PunctualLight off;
    off.intensity = 0.0f;
    off.position = Vec3(0.0f, 3.0f, 0.0f);
    sc.lights.push_back(off);
    const geometry::Geometry geo(sc);
    const RenderResult r = render::render(sc, geo, settings(true));
    EXPECT_FALSE(r.default_light_used);
    EXPECT_EQ(count_off(r.image, 0.0f, true), 0);
  }
}

// The Lights constructor's flag directly (what `odraz info` analyses).
TEST(DefaultLight, LightsReportTheDefault) {
  const scene::Scene sc = white_ball();
  const geometry::Geometry geo(sc);
  const Textures tex(sc);
  const Materials mats(sc, tex);
  const Lights with(sc, mats, geo.bounds(), true), without(sc, mats, geo.bounds(), false);
  EXPECT_TRUE(with.default_light_used());
  EXPECT_TRUE(with.has_environment());
  EXPECT_EQ(with.count(), 1u);
  EXPECT_FALSE(without.default_light_used());
  EXPECT_EQ(without.count(), 0u);
  const scene::Environment e = default_environment();
  EXPECT_EQ(e.type, scene::Environment::Type::Uniform);
  EXPECT_EQ(e.radiance, Spectrum(1.0f));
  EXPECT_EQ(e.scale, 1.0f);
}

}  // namespace
