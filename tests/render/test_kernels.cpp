// Specialised kernels against the general one: the same expected image.
//
// Every repository scene (scenes/*.gltf, globbed when the test runs, so
// scenes added later are included) and procedural scenes that exercise each
// specialised kernel are rendered twice at the same spp: with --kernel auto
// (the specialised kernel and the analysis' depth bound) and with the general
// kernel, with different seeds and the independent sampler (so the per-pixel
// variance of the mean, s^2 / n, estimates the error of each pixel: Sobol's
// error is smaller than s^2 / n and would shrink z). Per pixel and channel
//   z = (a - b) / sqrt(var_a + var_b).
// If both kernels have the same expectation, z is approximately standard
// normal (a difference of two independent means, each studentised by its own
// variance estimate from n = 32 samples), so over P values:
//   mean(z)   has standard deviation 1 / sqrt(P_eff),
//   mean(z^2) has mean 1 (plus the studentisation's 2/n ~ 0.06 and its
//             heavier tails) and standard deviation sqrt(2 / P_eff),
//   |z| > 4   has probability 6e-5 for a normal z.
// The three channels of a pixel are correlated (same paths), so P_eff = P / 3,
// the conservative end. Bounds: |mean(z)| < 6 / sqrt(P_eff) + 0.05 and
// |mean(z^2) - 1| < 6 sqrt(2 / P_eff) + 0.25 (the constant terms are the
// allowance for skewed radiance: with fireflies a pixel's variance estimate
// grows with its mean, which biases the studentised difference by
// O(skewness / sqrt(n)) when the two kernels' noise differs, e.g. with and
// without next-event estimation); the fraction of |z| > 4 below 0.5 %.
// Pixels where both variances are 0 (every sample the same, e.g. the sky seen
// directly) must agree to float rounding. A 10 % error in a pixel's
// expectation at these noise levels moves z by about 1 (docs/kernels.md),
// far outside the bounds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "common/error.h"
#include "geometry/geometry.h"
#include "render/integrator.h"
#include "render/lights.h"
#include "render/material.h"
#include "render/procedural.h"
#include "render/renderer.h"
#include "render/texture.h"
#include "scene/gltf_loader.h"

using namespace odraz;
using namespace odraz::render;
namespace proc = odraz::render::procedural;

namespace {

constexpr int kSize = 64;
constexpr int kSpp = 32;

RenderSettings settings(KernelMode mode, uint64_t seed) {
  RenderSettings s;
  s.width = kSize;
  s.height = kSize;
  s.spp = kSpp;
  s.seed = seed;
  s.threads = 2;
  s.sampler = SamplerKind::Independent;
  s.aovs = {Aov::Variance};
  s.kernel = mode;
  s.default_light = false;  // the scenes' own lights only, as features_of() sees them (the unlit box stays unlit)
  return s;
}

struct Agreement {
  size_t count = 0;           // z values (pixels x channels with a variance)
  double mean_z = 0.0, mean_z2 = 0.0, frac_big = 0.0;
  size_t exact_mismatch = 0;  // zero-variance values that differ
};

Agreement compare(const image::FloatImage& a, const image::FloatImage& b) {
  Agreement g;
  const size_t nc = size_t(a.channels());  // R, G, B, variance.R/G/B
  double sz = 0.0, sz2 = 0.0;
  size_t big = 0;
  for (size_t p = 0; p < size_t(a.width) * size_t(a.height); ++p) {
    for (size_t c = 0; c < 3; ++c) {
      const double ma = a.pixels[p * nc + c], mb = b.pixels[p * nc + c];
      const double v = double(a.pixels[p * nc + 3 + c]) + double(b.pixels[p * nc + 3 + c]);
      if (!(v > 0.0)) {
        if (std::abs(ma - mb) > 1e-4 * std::max(std::abs(ma), std::abs(mb)) + 1e-6) ++g.exact_mismatch;
        continue;
      }
      const double z = (ma - mb) / std::sqrt(v);
      sz += z;
      sz2 += z * z;
      big += std::abs(z) > 4.0 ? 1 : 0;
      ++g.count;
    }
  }
  if (g.count > 0) {
    g.mean_z = sz / double(g.count);
    g.mean_z2 = sz2 / double(g.count);
    g.frac_big = double(big) / double(g.count);
  }
  return g;
}

// Renders with auto and general; checks the agreement; returns the kernel auto chose.
KernelId expect_same_image(const scene::Scene& sc, const std::string& label) {
  SCOPED_TRACE(label);
  const geometry::Geometry geo(sc);
  const RenderResult a = render::render(sc, geo, settings(KernelMode::Auto, 1));
  const RenderResult b = render::render(sc, geo, settings(KernelMode::General, 2));
  EXPECT_EQ(b.kernel, KernelId::General);
  if (a.kernel == KernelId::General && a.max_depth == b.max_depth) {
    // The same code on both sides (e.g. a dispersive scene, which only the
    // general kernel renders): nothing to compare.
    std::printf("[ kernels  ] %-28s kernel general both times: skipped\n", label.c_str());
    return a.kernel;
  }
  const Agreement g = compare(a.image, b.image);
  const double p_eff = std::max(1.0, double(g.count) / 3.0);
  std::printf("[ kernels  ] %-28s kernel %-14s max depth %2d: %5zu values, mean z %+.4f, mean z^2 %.4f, "
              "|z|>4 %.4f %%\n",
              label.c_str(), to_string(a.kernel), a.max_depth, g.count, g.mean_z, g.mean_z2, 100.0 * g.frac_big);
  EXPECT_EQ(g.exact_mismatch, 0u);
  EXPECT_LT(std::abs(g.mean_z), 6.0 / std::sqrt(p_eff) + 0.05);
  EXPECT_LT(std::abs(g.mean_z2 - 1.0), 6.0 * std::sqrt(2.0 / p_eff) + 0.25);
  EXPECT_LT(g.frac_big, 0.005);
  return a.kernel;
}

// ---- procedural scenes, one or more per specialised kernel ----------------

struct Case {
  std::string name;
  scene::Scene scene;
  KernelId kernel;
  int max_useful_depth;
};

std::vector<Case> procedural_cases() {
  std::vector<Case> c;
  c.push_back({"whiteout stand-in", proc::whiteout_standin(), KernelId::LambertSky, -1});
  c.push_back({"convex sphere under sky", proc::convex_sphere_under_sky(), KernelId::LambertSky, 1});
  c.push_back({"unlit box", proc::unlit_box(), KernelId::LambertSky, 0});
  c.push_back({"cornell box (procedural)", proc::cornell_box(), KernelId::LambertLights, -1});
  c.push_back({"cornell box, point light", proc::cornell_point_light(), KernelId::LambertEnv, -1});
  c.push_back({"convex sphere, sky and bulb", proc::convex_sphere_sky_and_bulb(), KernelId::LambertEnv, 1});
  c.push_back({"glossy under sky", proc::glossy_under_sky(), KernelId::OpaqueEnv, -1});
  c.push_back({"cornell mirror + glossy", proc::cornell_mirror_glossy(), KernelId::Opaque, -1});
  c.push_back({"cornell clear glass", proc::cornell_clear_glass(), KernelId::Transmission, -1});
  c.push_back({"cornell glass", proc::cornell_glass(), KernelId::TransmissionVolume, -1});
  c.push_back({"cornell box, see-through block", proc::cornell_alpha(), KernelId::General, -1});
  return c;
}

SceneFeatures features_of(const scene::Scene& sc) {
  const geometry::Geometry geo(sc);
  const Textures tex(sc);
  const Materials mats(sc, tex);
  const Lights lights(sc, mats, geo.bounds());
  const Vec3 eye(sc.cameras.at(0).camera_to_world[3]);
  return analyze_scene(sc, mats, lights, &eye);
}

}  // namespace

TEST(Kernels, SelectKernelPicksTheSpecialisedKernel) {
  for (const Case& c : procedural_cases()) {
    SCOPED_TRACE(c.name);
    const SceneFeatures f = features_of(c.scene);
    EXPECT_EQ(choose_kernel(IntegratorKind::Path, f), c.kernel) << to_string(choose_kernel(IntegratorKind::Path, f));
    EXPECT_EQ(f.max_useful_depth, c.max_useful_depth);
    for (SamplerKind s : {SamplerKind::Sobol, SamplerKind::Independent}) {
      EXPECT_EQ(select_kernel(s, IntegratorKind::Path, f), kernel_for(c.kernel, s, IntegratorKind::Path));
      EXPECT_EQ(kernel_for(KernelId::General, s, IntegratorKind::Path) == kernel_for(c.kernel, s, IntegratorKind::Path),
                c.kernel == KernelId::General);
    }
    EXPECT_EQ(choose_kernel(IntegratorKind::Path, f, KernelMode::General), KernelId::General);
    EXPECT_EQ(choose_kernel(IntegratorKind::Albedo, f), KernelId::Debug);
  }
}

TEST(Kernels, EffectsReportGivesReasons) {
  const SceneFeatures f = features_of(proc::cornell_box());
  const std::string report = format_effects(f);
  EXPECT_NE(report.find("skipped:   refraction and total internal reflection -- no transmissive material: refraction "
                        "skipped"),
            std::string::npos)
      << report;
  EXPECT_NE(report.find("no dispersion: RGB transport"), std::string::npos) << report;
  EXPECT_NE(report.find("simulated: surface emission"), std::string::npos) << report;
  EXPECT_NE(report.find("skipped:   environment light"), std::string::npos) << report;
  const SceneFeatures g = features_of(proc::cornell_glass());
  EXPECT_TRUE(g.refraction && g.volumes && g.delta_transmission && g.caustics);
  EXPECT_NE(format_effects(g).find("simulated: refraction"), std::string::npos);
  for (const EffectDecision& e : decide_effects(g)) EXPECT_FALSE(e.reason.empty()) << e.effect;
}

TEST(Kernels, ProceduralScenesRenderTheSameImageWithEveryKernel) {
  for (const Case& c : procedural_cases()) EXPECT_EQ(expect_same_image(c.scene, c.name), c.kernel) << c.name;
}

TEST(Kernels, RepositoryScenesRenderTheSameImageWithEveryKernel) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(ODRAZ_SOURCE_DIR) / "scenes";
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".gltf") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty()) << "no scenes/*.gltf in " << dir;
  for (const fs::path& f : files) {
    scene::LoadOptions lo;
    lo.allowed_dirs.push_back(std::string(ODRAZ_SOURCE_DIR) + "/../shared/assets");
    scene::Scene sc;
    try {
      sc = scene::load_gltf(f.string(), lo);
    } catch (const InputError& e) {
      // A scene whose third-party assets are absent (shared/assets) cannot be rendered here.
      if (!fs::exists(fs::path(ODRAZ_SOURCE_DIR) / ".." / "shared" / "assets")) {
        std::printf("[ kernels  ] %s skipped: %s\n", f.filename().c_str(), e.what());
        continue;
      }
      ADD_FAILURE() << f << ": " << e.what();
      continue;
    }
    expect_same_image(sc, f.filename().string());
  }
}
