// The layered lobes of the KHR material extensions: clearcoat, sheen (over a
// Lambert base by albedo scaling, odraz/lobes/layered.h) and
// diffuse-transmission.
#include <odraz/lobe_factory.h>

#include <algorithm>

#include "bsdf/lobe_checks.h"

using namespace odraz;

namespace {

ClearcoatOverLambert coat(float factor, float roughness, float rho) {
  ClearcoatOverLambert l;
  l.top.factor = factor;
  l.top.roughness = roughness;
  l.base.rho = Spectrum(rho);
  return l;
}

SheenOverLambert sheen(Spectrum color, float roughness, float rho) {
  SheenOverLambert l;
  l.top.color = color;
  l.top.roughness = roughness;
  l.base.rho = Spectrum(rho);
  return l;
}

}  // namespace

// A smooth coat of IOR 1.5 over a black base reflects exactly the dielectric
// Fresnel curve: the albedo estimate (all delta samples, zero variance)
// equals fresnel_dielectric(cos, 1.5) to float rounding at every angle.
TEST(Clearcoat, SmoothCoatOverBlackIsTheFresnelCurve) {
  const ClearcoatOverLambert l = coat(1.0f, 0.0f, 0.0f);
  for (float t : check::default_theta_grid_deg()) {
    const Vec3 wo = check::direction_at_theta_deg(t);
    const AlbedoEstimate a = estimate_albedo(l, wo, 1000);
    EXPECT_NEAR(a.mean.r, fresnel_dielectric(wo.z, 1.5f), 1e-5f) << "theta " << t;
    EXPECT_NEAR(l.top.layer_albedo(wo.z), fresnel_dielectric(wo.z, 1.5f), 1e-6f);
  }
  // The factor scales it: c F.
  const ClearcoatOverLambert half = coat(0.5f, 0.0f, 0.0f);
  const Vec3 wo = check::direction_at_theta_deg(60.0f);
  EXPECT_NEAR(estimate_albedo(half, wo, 100).mean.r, 0.5f * fresnel_dielectric(wo.z, 1.5f), 1e-5f);
}

// A slightly rough coat (roughness 0.05, alpha 0.0025) over black keeps the
// Fresnel curve up to the masking loss at grazing: the albedo from 1e5
// samples is within 4 standard errors + 2e-3 (the lobe's shadowing at
// alpha 0.0025 below 75 degrees) of F(cos) for theta <= 75 degrees.
TEST(Clearcoat, RoughCoatOverBlackFollowsFresnel) {
  const ClearcoatOverLambert l = coat(1.0f, 0.05f, 0.0f);
  for (float t : {0.0f, 30.0f, 45.0f, 60.0f, 75.0f}) {
    const Vec3 wo = check::direction_at_theta_deg(t);
    const AlbedoEstimate a = estimate_albedo(l, wo, 100000, 5);
    EXPECT_NEAR(a.mean.r, fresnel_dielectric(wo.z, 1.5f), 4.0f * a.std_error.r + 2e-3f) << "theta " << t;
  }
}

// The coat's table against a fresh estimate at 32768 lattice points (every
// fourth node), and the header's node-error claim of 4e-4.
TEST(Clearcoat, AlbedoTableAccuracy) {
  const ClearcoatAlbedoTable& t = ClearcoatAlbedoTable::get(1.5f);
  double worst = 0.0;
  for (int i = 0; i < AlbedoTable::kMu; i += 4)
    for (int j = 1; j < AlbedoTable::kRough; j += 4) {
      const double ref = ClearcoatAlbedoTable::estimate(AlbedoTable::node_mu(i), sqr(AlbedoTable::node_r(j)), 1.5f,
                                                        32768);
      worst = std::max(worst, std::abs(ref - t.node_E(i, j)));
    }
  EXPECT_LE(worst, 4e-4);
}

// White furnace: a white coat over a white base never exceeds 1 (energy
// check, 5e4 samples, bound 1 + 4 s.e.), for smooth and rough coats; and
// with a white base the albedo scaling keeps at least 0.9 at normal
// incidence (it does not simply darken).
TEST(Clearcoat, FurnaceWithWhiteBase) {
  for (float r : {0.0f, 0.3f, 1.0f}) {
    const ClearcoatOverLambert l = coat(1.0f, r, 1.0f);
    lobetest::expect_energy_conserving(l, 50000);
    EXPECT_GT(estimate_albedo(l, Vec3(0, 0, 1), 20000).mean.r, 0.9f) << r;
  }
}

// Reciprocity (bit for bit: the scaling is a symmetric min), chi-square of
// the sampler and the weight/pdf consistency, finite on hard directions.
// (Roughness >= 0.15, alpha >= 0.0225: narrower peaks at normal incidence
// fall within one bin of the 20 x 40 chi-square grid, which cannot test them.)
TEST(Clearcoat, ReciprocityChiSquareHardCases) {
  const ClearcoatOverLambert set[] = {coat(1.0f, 0.3f, 0.5f), coat(0.7f, 0.15f, 0.8f), coat(1.0f, 1.0f, 0.2f)};
  for (const auto& l : set) {
    lobetest::expect_reciprocal(l);
    for (float t : {0.0f, 45.0f, 80.0f}) lobetest::expect_chi2(l, check::direction_at_theta_deg(t, 0.3f), 9, 100000);
    lobetest::expect_finite_everywhere(l, "clearcoat");
  }
  lobetest::expect_finite_everywhere(coat(1.0f, 0.0f, 0.5f), "clearcoat smooth");
  lobetest::expect_finite_everywhere(coat(std::nanf(""), std::nanf(""), 0.5f), "clearcoat nan");
}

TEST(Clearcoat, Factory) {
  const AnyLobe a = make_lobe("clearcoat", {{"factor", parse_param_value("0.5")}, {"roughness", parse_param_value("0")},
                                            {"rho", parse_param_value("0.2")}});
  const auto& c = std::get<ClearcoatOverLambert>(a);
  EXPECT_EQ(c.top.factor, 0.5f);
  EXPECT_EQ(c.base.rho, Spectrum(0.2f));
  EXPECT_EQ(lobe_eta(a), 1.0f);
  EXPECT_THROW(make_lobe("clearcoat", {{"factor", parse_param_value("1.5")}}), ParamError);
  EXPECT_THROW(make_lobe("clearcoat", {{"roughness", parse_param_value("-1")}}), ParamError);
  EXPECT_NE(Clearcoat{2.0f}.check().find("factor"), std::string::npos);
}

// Sheen: white sheen over a white base in a furnace keeps energy <= 1 at
// every roughness (5e4 samples, bound 1 + 4 s.e.; what remains above 1 is
// the table's error, <= 1e-3 at 89.9 degrees); the sheen alone too.
TEST(Sheen, FurnaceWithWhiteBase) {
  for (float r : {0.0f, 0.3f, 1.0f}) lobetest::expect_energy_conserving(sheen(Spectrum(1.0f), r, 1.0f), 50000);
  lobetest::expect_energy_conserving(sheen(Spectrum(1.0f), 0.5f, 0.0f), 50000);
}

// The layer albedo E_sheen(mu) agrees with the sheen's own estimated albedo
// (2e5 samples: 4 standard errors + 2e-3 for the bilinear table between
// nodes), and the table nodes with a 32768-point estimate to 2e-4.
TEST(Sheen, AlbedoTable) {
  for (float r : {0.1f, 0.35f, 0.8f})
    for (float t : {0.0f, 40.0f, 70.0f, 85.0f}) {
      Sheen s;
      s.roughness = r;
      const Vec3 wo = check::direction_at_theta_deg(t);
      const AlbedoEstimate a = estimate_albedo(s, wo, 200000, 9);
      EXPECT_NEAR(s.layer_albedo(wo.z), a.mean.r, 4.0f * a.std_error.r + 2e-3f) << "r " << r << " theta " << t;
    }
  const SheenAlbedoTable& t = SheenAlbedoTable::get();
  double worst = 0.0;
  for (int i = 0; i < SheenAlbedoTable::kMu; i += 4)
    for (int j = 3; j < SheenAlbedoTable::kRough; j += 4) {
      const double ref = SheenAlbedoTable::estimate(SheenAlbedoTable::node_mu(i), SheenAlbedoTable::node_r(j), 32768);
      worst = std::max(worst, std::abs(ref - t.node_E(i, j)));
    }
  EXPECT_LE(worst, 2e-4);
  // Colour: max3 scales it.
  Sheen c;
  c.color = Spectrum(0.2f, 0.6f, 0.4f);
  Sheen w;
  EXPECT_NEAR(c.layer_albedo(0.5f), 0.6f * w.layer_albedo(0.5f), 1e-6f);
}

// The published shape of the Charlie distribution: D integrates to 1 against
// cos theta_h over the hemisphere (Simpson in theta on 2000 intervals; the
// normalisation (2 + 1/r) / (2 pi) is exact), and Lambda is continuous at
// cos = 1/2 where its two branches meet.
TEST(Sheen, DistributionNormalisedLambdaContinuous) {
  for (float r : {0.07f, 0.3f, 1.0f}) {
    const int m = 2000;
    double acc = 0.0;
    for (int i = 0; i <= m; ++i) {
      const double th = 0.5 * M_PI * i / m, w = (i == 0 || i == m) ? 1.0 : (i % 2 ? 4.0 : 2.0);
      acc += w * Sheen::distribution(float(sqr(std::sin(th))), r) * std::cos(th) * std::sin(th);
    }
    EXPECT_NEAR(2.0 * M_PI * acc * (0.5 * M_PI / m) / 3.0, 1.0, 1e-3) << r;
    EXPECT_NEAR(Sheen::lambda(0.5f - 1e-6f, r), Sheen::lambda(0.5f + 1e-6f, r), 1e-4f * Sheen::lambda(0.5f, r));
  }
}

TEST(Sheen, ReciprocityChiSquareHardCases) {
  const SheenOverLambert set[] = {sheen(Spectrum(1.0f), 0.5f, 0.5f), sheen(Spectrum(0.9f, 0.3f, 0.1f), 0.1f, 0.7f),
                                  sheen(Spectrum(1.0f), 1.0f, 0.0f)};
  for (const auto& l : set) {
    lobetest::expect_reciprocal(l);
    for (float t : {0.0f, 45.0f, 80.0f}) lobetest::expect_chi2(l, check::direction_at_theta_deg(t, 0.3f), 9, 100000);
    lobetest::expect_finite_everywhere(l, "sheen");
  }
  lobetest::expect_finite_everywhere(sheen(Spectrum(1.0f), 0.0f, 0.5f), "sheen r 0");
  lobetest::expect_finite_everywhere(sheen(Spectrum(1.0f), std::nanf(""), 0.5f), "sheen nan");
  EXPECT_THROW(make_lobe("sheen", {{"roughness", parse_param_value("2")}}), ParamError);
  EXPECT_THROW(make_lobe("sheen", {{"color", parse_param_value("1.5")}}), ParamError);
}

// Diffuse transmission: the albedo is (1 - t) rho_r + t rho_t exactly (all
// weights are exact: cosine sampling of a constant), transmitted and
// reflected parts split as the mix says; reciprocal, chi-square.
TEST(DiffuseTransmission, EnergySplitAndChecks) {
  DiffuseTransmission d;
  d.rho_r = Spectrum(0.8f, 0.5f, 0.2f);
  d.rho_t = Spectrum(0.3f, 0.9f, 0.6f);
  d.transmission = 0.4f;
  const Vec3 wo = check::direction_at_theta_deg(30.0f);
  Pcg32 rng(3);
  DVec3 refl(0.0), trans(0.0);
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const BsdfSample s = d.sample(wo, rng.next_float(), rng.next_vec2());
    ASSERT_TRUE(s.valid());
    (s.wi.z > 0.0f ? refl : trans) += DVec3(s.weight);
  }
  // Each sample's weight is exact (a constant part over its own cosine pdf
  // share), so the sums differ from the expectation only by the binomial
  // count of the choice: 5 sigma of sqrt(n p (1 - p)) counts.
  const float pt = d.transmit_probability();
  const double tol = 5.0 * std::sqrt(n * pt * (1.0 - pt)) / n;
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(refl[c] / n, 0.6 * d.rho_r[c], tol * 0.6 * d.rho_r[c] / (1.0 - pt) + 1e-6);
    EXPECT_NEAR(trans[c] / n, 0.4 * d.rho_t[c], tol * 0.4 * d.rho_t[c] / pt + 1e-6);
    EXPECT_NEAR((refl[c] + trans[c]) / n, d.albedo(wo)[c], tol + 1e-6);
  }
  lobetest::expect_energy_conserving(d);
  lobetest::expect_reciprocal(d);
  for (float t : {0.0f, 60.0f}) {
    lobetest::expect_chi2(d, check::direction_at_theta_deg(t, 0.3f), 4, 100000);
    lobetest::expect_chi2(d, -check::direction_at_theta_deg(t, 0.3f), 4, 100000);
  }
  lobetest::expect_finite_everywhere(d, "diffuse-transmission");
  EXPECT_THROW(make_lobe("diffuse-transmission", {{"transmission", parse_param_value("1.1")}}), ParamError);
  const auto names = lobe_names();
  for (const char* nm : {"clearcoat", "sheen", "diffuse-transmission"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), nm), names.end()) << nm;
    EXPECT_NE(lobe_help().find(nm), std::string::npos) << nm;
  }
}
