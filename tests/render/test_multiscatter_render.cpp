// tests/render/test_multiscatter_render.cpp: the white furnace through the
// renderer. A white rough conductor ball (ODRAZ_materials_bsdf
// torrance-sparrow, fresnel none, multiscatter true) under a uniform sky of
// radiance 1: the ball is a convex polyhedron, so every path leaves it after
// one bounce and a pixel's value is the lobe's albedo a(wo) at that facet,
// which the Kulla-Conty compensation makes 1. Without multiscatter the same
// ball is darker (the energy of multiple scattering is lost).
//
// Tolerance: the mean m of a ring of n pixels has the standard error
// s = sqrt(sum sigma_p^2) / n (sigma_p^2 the variance AOV, the variance of
// each pixel's mean); |m - 1| <= 4 s + 1.5e-3 is asserted, 1.5e-3 being the
// albedo tables' node error (odraz/microfacet_albedo.h, the bound the BSDF
// furnace test uses), and the bound is itself asserted below 0.5 %.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "render/procedural.h"
#include "render/render_test_util.h"

namespace {

using namespace odraz;
namespace proc = odraz::render::procedural;

constexpr float kYfov = 0.6f, kDistance = 4.0f;

scene::Scene ball(float alpha, bool multiscatter) {
  scene::Scene s;
  s.source_path = "<procedural multiscatter ball>";
  scene::Material m = proc::lobe_material("torrance-sparrow", {{"alpha", {alpha}}});
  m.lobe_params["fresnel"].text = "none";
  m.lobe_params["multiscatter"].text = multiscatter ? "true" : "false";
  const int mat = proc::add_material(s, m);
  proc::add_mesh(s, proc::sphere({0.0f, 0.0f, 0.0f}, 1.0f, mat, 48, 24), glm::mat4(1.0f), "ball");
  proc::uniform_sky(s, Spectrum(1.0f));
  s.cameras.push_back(proc::look_at({0.0f, 0.0f, kDistance}, {0.0f, 0.0f, 0.0f}, kYfov));
  return s;
}

struct Ring {
  double mean = 0.0, std_error = 0.0;
  int pixels = 0;
};

// The pixels whose camera ray meets the unit ball at a projected radius in
// [lo, hi) of its silhouette (pinhole, square image: the ball's silhouette
// subtends tan(asin(1 / d))); inner rings see the ball near normal incidence,
// the outer ring up to ~72 degrees.
Ring ring(const render_test::Rendered& img, double lo, double hi) {
  const double t_ball = std::tan(std::asin(1.0 / kDistance)), t_half = std::tan(kYfov / 2.0);
  Ring r;
  double sum = 0.0, var = 0.0;
  for (int y = 0; y < img.h(); ++y)
    for (int x = 0; x < img.w(); ++x) {
      const double px = (2.0 * (x + 0.5) / img.w() - 1.0) * t_half, py = (2.0 * (y + 0.5) / img.h() - 1.0) * t_half;
      const double rho = std::sqrt(px * px + py * py) / t_ball;
      if (rho < lo || rho >= hi) continue;
      sum += img.lum(x, y);
      var += img.lum_var(x, y);
      ++r.pixels;
    }
  r.mean = sum / r.pixels;
  r.std_error = std::sqrt(var) / r.pixels;
  return r;
}

TEST(MultiscatterRender, WhiteRoughConductorBallIsWhite) {
  for (float alpha : {0.2f, 0.5f, 1.0f}) {
    // 256 samples per pixel with the compensation (ring standard errors
    // <= 7e-4), 32 without (only the darkening is asserted there).
    const render_test::Rendered with =
        render_test::render_scene(ball(alpha, true), render_test::settings_with_variance(40, 40, 256, 5));
    const render_test::Rendered without =
        render_test::render_scene(ball(alpha, false), render_test::settings_with_variance(40, 40, 32, 6));
    for (auto [lo, hi] : {std::pair{0.0, 0.6}, std::pair{0.6, 0.95}}) {
      const Ring a = ring(with, lo, hi), b = ring(without, lo, hi);
      ASSERT_GT(a.pixels, 50);
      const double bound = 4.0 * a.std_error + 1.5e-3;
      ASSERT_LE(bound, 5e-3) << "too few samples for the 0.5 % statement";
      EXPECT_NEAR(a.mean, 1.0, bound) << "alpha=" << alpha << " ring [" << lo << ", " << hi << ")";
      // Single scattering loses 1 - E(mu_o): at alpha 0.2 about 1.5 % at
      // normal incidence and more towards grazing, 60 % at alpha 1.
      EXPECT_LT(b.mean, 1.0 - std::max(6.0 * b.std_error, 0.01)) << "alpha=" << alpha << " without multiscatter";
      std::printf("alpha %.1f ring [%.2f, %.2f): %d px, multiscatter %.4f +- %.1e, single %.4f +- %.1e\n", alpha, lo,
                  hi, a.pixels, a.mean, a.std_error, b.mean, b.std_error);
    }
  }
}

}  // namespace
