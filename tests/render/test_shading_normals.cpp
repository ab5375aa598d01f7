// Tests of render/shading_normals.h: the orientation of a hit's normals and
// the bending that keeps wo's mirror reflection above the surface.
#include <gtest/gtest.h>

#include <cmath>

#include "odraz/rng.h"
#include "odraz/sampling.h"
#include "render/material.h"
#include "render/procedural.h"
#include "render/shading_normals.h"
#include "render/texture.h"

using namespace odraz;
using namespace odraz::render;

namespace {

Vec3 reflect_about(Vec3 wo, Vec3 n) { return 2.0f * glm::dot(n, wo) * n - wo; }

}  // namespace

// Over 1e5 random (n, g, wo) with wo above g and n in g's hemisphere: the
// result is unit and finite, lies in the plane of n and g, between them,
// keeps r . g >= t = min(0.9 wo . g, 0.01) (to float rounding, 1e-4), is n
// itself when n already does, and otherwise is the closest such normal: its
// reflection sits on the bound (|r . g - t| < 1e-3).
TEST(ShadingNormals, BendingKeepsTheReflectionUpAndIsMinimal) {
  Pcg32 rng(5);
  const Vec3 g(0.0f, 0.0f, 1.0f);
  int bent = 0;
  for (int i = 0; i < 100000; ++i) {
    Vec3 wo = sample_uniform_hemisphere(rng.next_vec2());
    if (i % 4 == 0) wo = glm::normalize(Vec3(wo.x, wo.y, 0.02f * wo.z));  // grazing views
    Vec3 n = sample_uniform_hemisphere(rng.next_vec2());
    const float t = std::min(0.9f * wo.z, 0.01f);
    const Vec3 b = bend_shading_normal(n, g, wo);
    ASSERT_TRUE(std::isfinite(b.x) && std::isfinite(b.y) && std::isfinite(b.z));
    ASSERT_NEAR(glm::length(b), 1.0f, 1e-5f);
    ASSERT_GE(glm::dot(reflect_about(wo, b), g), t - 1e-4f) << i;
    ASSERT_GT(glm::dot(b, wo), 0.0f) << i;
    ASSERT_NEAR(glm::dot(glm::cross(n, g), b), 0.0f, 1e-4f) << i;  // in the plane of n and g
    ASSERT_GE(glm::dot(b, g), glm::dot(n, g) - 1e-5f) << i;       // towards g, never past it
    if (glm::dot(reflect_about(wo, n), g) >= t) {
      ASSERT_EQ(b, n);
    } else {
      ++bent;
      ASSERT_NEAR(glm::dot(reflect_about(wo, b), g), t, 1e-3f) << i;
    }
  }
  EXPECT_GT(bent, 10000);  // the grazing quarter bends often
  // Guards: wo in the plane (or below) gives g; n = g stays.
  EXPECT_EQ(bend_shading_normal(glm::normalize(Vec3(1, 0, 1)), g, Vec3(1, 0, 0)), g);
  EXPECT_EQ(bend_shading_normal(g, g, glm::normalize(Vec3(1, 0, 0.001f))), g);
}

// A smooth white metal whose shading normal leans 5 degrees away from the
// viewer, seen 80 degrees from the geometric normal: the viewer is above the
// shading normal (n . wo = cos 85 deg > 0), but the mirror reflection about
// it is below the surface, where the light-leak rule kills it (the old rule,
// which only replaced normals that put wo on the wrong side, rendered this
// black: albedo 0). Bent, it reflects everything (a white conductor: F = 1
// at every angle under Schlick with F0 = 1): albedo > 0.95, all 1000 samples
// valid, and the reflection above the surface. Also a 60 degree lean (wo
// below the shading normal), where the normal is bent as well.
TEST(ShadingNormals, SteepNormalMapKeepsAGrazingMirrorBright) {
  scene::Scene s;
  s.materials.push_back(procedural::metal(Spectrum(1.0f), 0.0f));
  const Textures tex(s);
  const Materials mats(s, tex);
  geometry::SurfacePoint sp;
  sp.geometric_normal = Vec3(0.0f, 0.0f, 1.0f);
  sp.material = 0;
  for (float lean_deg : {5.0f, 60.0f}) {
  const float lean = lean_deg * kPi / 180.0f, view = 80.0f * kPi / 180.0f;
  sp.shading_normal = Vec3(-std::sin(lean), 0.0f, std::cos(lean));
  const Vec3 wo(std::sin(view), 0.0f, std::cos(view));
  ASSERT_LT(glm::dot(reflect_about(wo, sp.shading_normal), sp.geometric_normal), 0.0f);  // the unbent case
  if (lean_deg == 5.0f) ASSERT_GT(glm::dot(wo, sp.shading_normal), 0.0f);
  Bsdf b;
  mats.bsdf(geometry::Hit{}, sp, wo, &b);
  Pcg32 rng(9);
  double sum = 0.0;
  int valid = 0;
  for (int i = 0; i < 1000; ++i) {
    const BsdfSample bs = b.sample(wo, rng.next_float(), rng.next_vec2());
    if (!bs.valid()) continue;
    ++valid;
    EXPECT_GT(glm::dot(bs.wi, sp.geometric_normal), 0.0f);
    sum += bs.weight.g;
  }
  EXPECT_EQ(valid, 1000) << lean_deg;
  EXPECT_GT(sum / 1000.0, 0.95) << lean_deg;
  }
}
