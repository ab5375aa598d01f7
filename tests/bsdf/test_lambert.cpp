#include <odraz/lobes/lambert.h>
#include <odraz/rng.h>
#include <odraz/sampling.h>

#include <algorithm>
#include <cmath>

#include "bsdf/lobe_checks.h"

using namespace odraz;

TEST(Lambert, ValueIsRhoOverPi) {
  const Lambert l{Spectrum(0.3f, 0.6f, 0.9f)};
  const Spectrum f = l.eval({0, 0, 1}, glm::normalize(Vec3(1, 0, 1)));
  EXPECT_FLOAT_EQ(f.g, 0.6f / kPi);
  EXPECT_EQ(l.eval({0, 0, 1}, {0, 0, -1}).r, 0.0f) << "no transmission";
}

// MC albedo with 1e5 samples: every weight equals rho exactly, so the
// estimate equals rho to float rounding (1e-5).
TEST(Lambert, AlbedoEqualsRho) {
  const Lambert l{Spectrum(0.8f)};
  for (float t : check::default_theta_grid_deg()) {
    const AlbedoEstimate a = estimate_albedo(l, check::direction_at_theta_deg(t), 100000);
    EXPECT_NEAR(a.mean.r, 0.8f, 1e-5f) << "theta=" << t;
  }
  EXPECT_EQ(directional_albedo(l, {0, 0, 1}).r, 0.8f);
}

TEST(Lambert, Reciprocity) { lobetest::expect_reciprocal(Lambert{Spectrum(0.7f)}); }
TEST(Lambert, Energy) { lobetest::expect_energy_conserving(Lambert{Spectrum(1.0f)}); }

TEST(Lambert, ChiSquare) {
  const Lambert l{Spectrum(0.5f)};
  const Vec3 wos[] = {{0, 0, 1}, glm::normalize(Vec3(1, 0, 0.2f)), glm::normalize(Vec3(0.3f, 0.4f, -0.5f))};
  for (Vec3 wo : wos) lobetest::expect_chi2(l, wo, 3 * 3);
  for (SamplingStrategy s : {SamplingStrategy::Cosine, SamplingStrategy::Uniform})
    for (Vec3 wo : wos) lobetest::expect_chi2(l, wo, 3 * 3, 200000, s);
}

TEST(Lambert, HardCases) {
  lobetest::expect_finite_everywhere(Lambert{Spectrum(0.5f)}, "lambert");
  lobetest::expect_finite_everywhere(Lambert{Spectrum(0.0f)}, "lambert rho=0");
}

// The concentric map's sine and cosine come from polynomials on [-pi/4, pi/4]
// (odraz/sampling.h, cos_sin_quarter); their truncation error there is below
// 1.8e-9, so against double-precision trig the error is float rounding only:
// asserted below 3e-7 (about 4 ulp of values up to 1) on 100001 angles, and
// the map itself against the textbook formula evaluated in double.
TEST(Lambert, ConcentricMapTrigMatchesLibm) {
  double worst = 0.0;
  for (int i = 0; i <= 100000; ++i) {
    const float a = float(-kPiOver4 + kPiOver2 * double(i) / 100000.0);
    const Vec2 cs = cos_sin_quarter(a);
    worst = std::max({worst, std::abs(double(cs.x) - std::cos(double(a))), std::abs(double(cs.y) - std::sin(double(a)))});
  }
  EXPECT_LT(worst, 3e-7);
  Pcg32 rng(7, 1);
  double worst_map = 0.0;
  for (int i = 0; i < 100000; ++i) {
    const Vec2 u = rng.next_vec2();
    const Vec2 d = sample_uniform_disk_concentric(u);
    const double ox = 2.0 * u.x - 1.0, oy = 2.0 * u.y - 1.0;
    double r, theta;
    if (std::abs(ox) > std::abs(oy)) r = ox, theta = kPiOver4 * (oy / ox);
    else r = oy, theta = kPiOver2 - kPiOver4 * (ox / oy);
    worst_map = std::max({worst_map, std::abs(d.x - r * std::cos(theta)), std::abs(d.y - r * std::sin(theta))});
  }
  EXPECT_LT(worst_map, 1e-6);
}
