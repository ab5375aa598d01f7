// Tests of odraz::TorranceSparrow (odraz/lobes/torrance_sparrow.h).
#include <odraz/lobes/torrance_sparrow.h>

#include "bsdf/lobe_checks.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

using namespace odraz;

namespace {

TorranceSparrow make_ts(MicrofacetDistribution d, MaskingKind k = MaskingKind::SmithHeightCorrelated,
                        MicrofacetSampling s = MicrofacetSampling::VisibleNormals, Fresnel f = Fresnel::one()) {
  TorranceSparrow ts;
  ts.distribution = d;
  ts.masking = k;
  ts.sampling = s;
  ts.fresnel = f;
  return ts;
}

std::string describe(const TorranceSparrow& ts) {
  return std::string(to_string(ts.distribution.type)) + " ax=" + std::to_string(ts.distribution.alpha_x) +
         " ay=" + std::to_string(ts.distribution.alpha_y) + " " + to_string(ts.masking) + " " + to_string(ts.sampling);
}

Vec3 flip_z(Vec3 w) { return {w.x, w.y, -w.z}; }

// Independent double-precision evaluation of the isotropic lobe from the
// textbook forms (theta-based D, Lambda via erf rather than erfc).
double reference_f(MicrofacetType type, double alpha, MaskingKind k, double f0, DVec3 wo, DVec3 wi) {
  const DVec3 h = glm::normalize(wo + wi);
  const double ch = h.z, t2h = (1.0 - ch * ch) / (ch * ch), a2 = alpha * alpha;
  const double d = type == MicrofacetType::GGX ? a2 / (M_PI * std::pow(ch * ch * (a2 - 1.0) + 1.0, 2.0))
                                               : std::exp(-t2h / a2) / (M_PI * a2 * std::pow(ch, 4.0));
  auto lambda = [&](DVec3 w) {
    const double t = std::sqrt(1.0 - w.z * w.z) / w.z;
    if (type == MicrofacetType::GGX) return (-1.0 + std::sqrt(1.0 + a2 * t * t)) / 2.0;
    const double a = 1.0 / (alpha * t);
    return 0.5 * (std::erf(a) - 1.0) + std::exp(-a * a) / (2.0 * a * std::sqrt(M_PI));
  };
  double g;
  if (k == MaskingKind::SmithSeparable) g = 1.0 / ((1.0 + lambda(wo)) * (1.0 + lambda(wi)));
  else if (k == MaskingKind::SmithHeightCorrelated) g = 1.0 / (1.0 + lambda(wo) + lambda(wi));
  else g = std::min({1.0, 2.0 * h.z * wo.z / glm::dot(wo, h), 2.0 * h.z * wi.z / glm::dot(wi, h)});
  const double fr = f0 + (1.0 - f0) * std::pow(1.0 - glm::dot(wo, h), 5.0);
  return fr * g * d / (4.0 * wo.z * wi.z);
}

// Chi-square with finer pdf integration than the shared default (32 x 32
// Simpson steps per bin: the reflection lobe at alpha 0.15 is ~0.3 rad wide,
// a few bins across), judged at 0.01 Sidak-corrected over `tests`.
void expect_chi2_fine(const TorranceSparrow& ts, Vec3 wo, int tests, int integration_steps = 32) {
  check::ChiSquareOptions opt;
  opt.samples = 200000;
  opt.integration_steps = integration_steps;
  opt.tests = tests;
  const check::ChiSquareResult r = check::chi_square(ts, wo, opt);
  EXPECT_TRUE(r.pass) << describe(ts) << " wo=(" << wo.x << "," << wo.y << "," << wo.z << "): " << r.message
                      << " p=" << r.p_value << " alpha=" << r.alpha << " chi2=" << r.statistic << " dof=" << r.dof;
  EXPECT_LE(r.max_weight_error, 1e-3) << describe(ts) << " weight != f cos / pdf";
  EXPECT_LE(r.max_pdf_error, 1e-3) << describe(ts) << " sample.pdf != pdf(wo, wi)";
  EXPECT_LE(r.pdf_integral, 1.0 + 2e-3) << describe(ts);
  // The pdf integrates to the fraction of samples that are valid (the rest
  // reflect below the horizon or refract to the wrong side): binomial sigma
  // <= 1.2e-3 / sqrt(2) at 2e5 samples, plus the bins' Simpson error.
  EXPECT_NEAR(r.pdf_integral, r.sampled_fraction, 2e-3) << describe(ts) << " wo.z=" << wo.z;
}

}  // namespace

TEST(TorranceSparrow, MatchesReferenceFormula) {
  Pcg32 rng(21);
  for (MicrofacetType t : {MicrofacetType::GGX, MicrofacetType::Beckmann})
    for (float alpha : {0.05f, 0.3f, 1.0f})
      for (MaskingKind k : {MaskingKind::VCavity, MaskingKind::SmithSeparable, MaskingKind::SmithHeightCorrelated}) {
        const auto ts = make_ts({t, alpha, alpha}, k, MicrofacetSampling::VisibleNormals,
                                Fresnel::schlick(Spectrum(0.04f)));
        for (int i = 0; i < 200; ++i) {
          const Vec3 wo = sample_uniform_hemisphere(rng.next_vec2()), wi = sample_uniform_hemisphere(rng.next_vec2());
          const double ref = reference_f(t, alpha, k, 0.04, DVec3(wo), DVec3(wi));
          const double got = ts.eval(wo, wi).g;
          if (ref < 1e-20) continue;
          // float evaluation: ~10 roundings of 6e-8, plus cos_h's conditioning near grazing.
          EXPECT_NEAR(got / ref, 1.0, 2e-4) << describe(ts) << " wo.z=" << wo.z << " wi.z=" << wi.z;
        }
      }
}

// Reciprocity: f(wo, wi) = f(wi, wo). Evaluated symmetrically, it holds bit
// for bit, which is asserted in addition to the shared 1e-5 relative check.
TEST(TorranceSparrow, Reciprocity) {
  std::vector<TorranceSparrow> lobes;
  for (MicrofacetType t : {MicrofacetType::GGX, MicrofacetType::Beckmann})
    for (auto [ax, ay] : {std::pair{0.3f, 0.3f}, std::pair{0.05f, 0.6f}})
      for (MaskingKind k : {MaskingKind::VCavity, MaskingKind::SmithSeparable, MaskingKind::SmithHeightCorrelated})
        lobes.push_back(make_ts({t, ax, ay}, k, MicrofacetSampling::VisibleNormals,
                                Fresnel::conductor(Spectrum(0.2f, 0.9f, 1.1f), Spectrum(3.9f, 2.4f, 2.2f))));
  lobes.back().fresnel = Fresnel::dielectric(1.5f);
  for (const auto& ts : lobes) {
    lobetest::expect_reciprocal(ts);
    Pcg32 rng(22);
    int asymmetric = 0;
    for (int i = 0; i < 20000; ++i) {
      const Vec3 a = sample_uniform_sphere(rng.next_vec2());
      Vec3 b = sample_uniform_sphere(rng.next_vec2());
      if (!same_hemisphere(a, b)) b.z = -b.z;
      const Spectrum fab = ts.eval(a, b), fba = ts.eval(b, a);
      asymmetric += (fab != fba);
    }
    EXPECT_EQ(asymmetric, 0) << describe(ts) << ": not bitwise reciprocal";
  }
}

TEST(TorranceSparrow, MirrorSymmetricBelowTheSurface) {
  Pcg32 rng(23);
  const auto ts = make_ts(MicrofacetDistribution::ggx(0.2f, 0.5f), MaskingKind::SmithSeparable);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 wo = sample_uniform_hemisphere(rng.next_vec2()), wi = sample_uniform_hemisphere(rng.next_vec2());
    EXPECT_EQ(ts.eval(wo, wi), ts.eval(flip_z(wo), flip_z(wi)));
    EXPECT_EQ(ts.pdf(wo, wi), ts.pdf(flip_z(wo), flip_z(wi)));
    EXPECT_EQ(ts.eval(wo, flip_z(wi)), Spectrum(0.0f)) << "no transmission";
    EXPECT_EQ(ts.pdf(wo, flip_z(wi)), 0.0f);
    const Vec2 u = rng.next_vec2();
    const BsdfSample up = ts.sample(wo, 0.5f, u), down = ts.sample(flip_z(wo), 0.5f, u);
    EXPECT_EQ(up.valid(), down.valid());
    if (up.valid()) {
      EXPECT_EQ(up.wi, flip_z(down.wi));
      EXPECT_EQ(up.weight, down.weight);
    }
  }
}

// Energy with F = 1, tint = 1 (a perfect conductor): a(wo) <= 1 + 4 sigma
// (the shared rule; 5e4 samples per angle for GGX, 2.5e4 for Beckmann, up to
// 89.9 degrees) for GGX with all
// three masking terms and Beckmann with the Smith terms. Single scattering
// loses the energy of multiply scattered light; at alpha >= 0.5 and theta <=
// 75 degrees the loss (>= 0.05) exceeds 5 sigma (sigma <= 3e-3), so a(wo) < 1 - 5 sigma
// is asserted there. The numbers are printed for docs/lobes/torrance-sparrow.md.
TEST(TorranceSparrow, EnergyWithPerfectConductor) {
  const std::vector<float> alphas = {0.01f, 0.05f, 0.1f, 0.3f, 0.5f, 0.7f, 1.0f};
  const std::vector<float> thetas = check::default_theta_grid_deg();
  std::printf("albedo a(wo) with F = 1 (visible-normal sampling, 5e4 samples GGX, 2.5e4 Beckmann; sigma <= 3e-3)\n");
  for (MicrofacetType t : {MicrofacetType::GGX, MicrofacetType::Beckmann}) {
    for (MaskingKind k : {MaskingKind::SmithHeightCorrelated, MaskingKind::SmithSeparable, MaskingKind::VCavity}) {
      if (t == MicrofacetType::Beckmann && k == MaskingKind::VCavity) continue;
      for (float alpha : alphas) {
        // Beckmann's numerically inverted sampler is ~5x slower: a subset there.
        if (t == MicrofacetType::Beckmann && alpha != 0.1f && alpha != 0.5f && alpha != 1.0f) continue;
        const auto ts = make_ts({t, alpha, alpha}, k);
        const int samples = t == MicrofacetType::GGX ? 50000 : 25000;
        const auto pts = check::energy(ts, thetas, samples);
        std::printf("%-8s %-24s alpha=%-5.2f", to_string(t), to_string(k), alpha);
        for (const auto& p : pts) {
          std::printf(" %5.1f:%.4f", p.theta_deg, p.albedo.r);
          // The shared rule (lobetest::expect_energy_conserving): a <= 1 + 4 sigma.
          EXPECT_LE(p.albedo.r, 1.0f + 4.0f * p.std_error.r + 1e-6f) << describe(ts) << " theta=" << p.theta_deg;
          if (alpha >= 0.5f && p.theta_deg <= 75.0f) {
            EXPECT_LT(p.albedo.r, 1.0f - 5.0f * p.std_error.r) << describe(ts) << " theta=" << p.theta_deg;
          }
        }
        std::printf("\n");
      }
    }
  }
}

// Blender Cycles' precomputed GGX albedo table (F = 1, 32 x 32 in
// (mu, roughness), alpha = r^2), when the shared asset exists. Each entry is
// compared with a 1e4-sample estimate: z = (mine - table) / sqrt(sigma^2 + eps^2)
// with sigma the estimate's standard error and eps = 1e-4 the table's own
// error (at low roughness it sits ~1e-4 below the analytic 1 - O(alpha^2)
// limit; its 6 printed decimals add 5e-7). For the right masking term z is
// standard normal: the mean of z^2 over 1024 entries is 1 +- 0.044, so < 1.5
// is asserted, and every |z| < 5 (a false failure among 1024 entries has
// probability ~6e-4). Measured: height-correlated Smith matches (Cycles uses
// G = 1 / (1 + Lambda_o + Lambda_i)); separable G1 G1 is off by up to 0.39 and
// is asserted to be rejected (mean z^2 > 10) on every fourth entry.
TEST(TorranceSparrow, MatchesCyclesAlbedoTable) {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("ODRAZ_ALBEDO_TABLE")) candidates.push_back(env);
  candidates.push_back(std::string(ODRAZ_SOURCE_DIR) + "/../shared/assets/albedo/table_ggx_E_32x32.csv");
  candidates.push_back(std::string(ODRAZ_SOURCE_DIR) + "/shared/assets/albedo/table_ggx_E_32x32.csv");
  std::ifstream in;
  for (const auto& c : candidates) {
    in.open(c);
    if (in.is_open()) break;
    in.clear();
  }
  if (!in.is_open()) GTEST_SKIP() << "table_ggx_E_32x32.csv not found (set ODRAZ_ALBEDO_TABLE)";
  std::string line;
  std::getline(in, line);  // the layout description
  ASSERT_NE(line.find("mu"), std::string::npos) << "unexpected header: " << line;
  std::vector<std::vector<double>> table;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(std::stod(cell));
    if (!row.empty()) table.push_back(row);
  }
  ASSERT_EQ(table.size(), 32u);
  for (const auto& row : table) ASSERT_EQ(row.size(), 32u);

  auto compare = [&](MaskingKind k, int stride, double* mean_z2, double* max_abs_z) {
    double sum = 0.0;
    int n = 0;
    *max_abs_z = 0.0;
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) {
        if ((y * 32 + x) % stride) continue;
        // Row y: mu = clamp(y / 31, 1e-4, 1); column x: r = clamp(x / 31, 1e-4, 1), alpha = r^2.
        const float mu = std::clamp(y / 31.0f, 1e-4f, 1.0f), r = std::clamp(x / 31.0f, 1e-4f, 1.0f);
        const auto ts = make_ts(MicrofacetDistribution::ggx(roughness_to_alpha(r)), k);
        const Vec3 wo(std::sqrt(1.0f - mu * mu), 0.0f, mu);
        const AlbedoEstimate e = estimate_albedo(ts, wo, 10000, 1000 + y * 32 + x);
        const double z = (e.mean.r - table[y][x]) / std::sqrt(sqr(double(e.std_error.r)) + 1e-8);
        sum += z * z;
        ++n;
        *max_abs_z = std::max(*max_abs_z, std::abs(z));
      }
    *mean_z2 = sum / n;
  };
  double mean_z2, max_z;
  compare(MaskingKind::SmithHeightCorrelated, 1, &mean_z2, &max_z);
  std::printf("Cycles table vs height-correlated: mean z^2 = %.3f, max |z| = %.2f\n", mean_z2, max_z);
  EXPECT_LT(mean_z2, 1.5);
  EXPECT_LT(max_z, 5.0);
  compare(MaskingKind::SmithSeparable, 4, &mean_z2, &max_z);
  std::printf("Cycles table vs separable:         mean z^2 = %.1f, max |z| = %.1f\n", mean_z2, max_z);
  EXPECT_GT(mean_z2, 10.0) << "the table no longer tells the masking terms apart";
}

// Chi-square of sample() against pdf(): GGX and Beckmann x visible normals
// and full distribution x isotropic 0.3 and anisotropic (0.15, 0.45), at
// normal, 45 degrees and grazing 80 degrees (plus one below the surface), Sidak
// over all 26. The V-cavity lobe shares the samplers (the masking term only
// changes f), so one configuration covers its weights.
TEST(TorranceSparrow, ChiSquare) {
  std::vector<std::pair<TorranceSparrow, Vec3>> cases;
  const Vec3 wos[] = {Vec3(0, 0, 1), check::direction_at_theta_deg(45.0f, 0.6f),
                      check::direction_at_theta_deg(80.0f, 1.1f)};
  for (MicrofacetType t : {MicrofacetType::GGX, MicrofacetType::Beckmann})
    for (MicrofacetSampling s : {MicrofacetSampling::VisibleNormals, MicrofacetSampling::FullDistribution})
      for (auto [ax, ay] : {std::pair{0.3f, 0.3f}, std::pair{0.15f, 0.45f}})
        for (Vec3 wo : wos) cases.push_back({make_ts({t, ax, ay}, MaskingKind::SmithHeightCorrelated, s), wo});
  cases.push_back({make_ts(MicrofacetDistribution::ggx(0.3f), MaskingKind::VCavity), wos[1]});
  cases.push_back({make_ts(MicrofacetDistribution::beckmann(0.2f, 0.4f), MaskingKind::SmithSeparable,
                           MicrofacetSampling::VisibleNormals, Fresnel::dielectric(1.5f)),
                   flip_z(wos[1])});
  for (const auto& [ts, wo] : cases) expect_chi2_fine(ts, wo, int(cases.size()));
}

// With visible-normal sampling and F = 1 the weight is G / G1(wo) <= 1 for
// the Smith terms (G1(wi) separable, (1 + Lo) / (1 + Lo + Li) correlated),
// which is what makes VNDF sampling low-variance.
TEST(TorranceSparrow, VisibleNormalWeightsAreAtMostOne) {
  Pcg32 rng(24);
  for (MicrofacetType t : {MicrofacetType::GGX, MicrofacetType::Beckmann})
    for (MaskingKind k : {MaskingKind::SmithSeparable, MaskingKind::SmithHeightCorrelated}) {
      const auto ts = make_ts({t, 0.6f, 0.2f}, k);
      for (int i = 0; i < 20000; ++i) {
        const Vec3 wo = sample_uniform_hemisphere(rng.next_vec2());
        const BsdfSample s = ts.sample(wo, rng.next_float(), rng.next_vec2());
        if (!s.valid()) continue;
        ASSERT_LE(s.weight.r, 1.0f + 1e-4f) << describe(ts);
        if (k == MaskingKind::SmithSeparable) {
          ASSERT_NEAR(s.weight.r, ts.distribution.G1(s.wi), 1e-3f) << describe(ts);
        }
      }
    }
}

// Roughness 0 and 1e-4 (alpha 0 and 1e-8) are a mirror delta; alpha 1e-4 is
// the sharpest glossy lobe, and its albedo matches the delta's to 1e-3.
TEST(TorranceSparrow, SmoothLimit) {
  const Fresnel gold = Fresnel::conductor(Spectrum(0.18f, 0.42f, 1.37f), Spectrum(3.42f, 2.35f, 1.77f));
  for (float r : {0.0f, 1e-4f}) {
    const auto ts = make_ts(MicrofacetDistribution::ggx(roughness_to_alpha(r)), MaskingKind::SmithHeightCorrelated,
                            MicrofacetSampling::VisibleNormals, gold);
    EXPECT_EQ(ts.flags(), BsdfFlags::SpecularReflection);
    const Vec3 wo = check::direction_at_theta_deg(60.0f, 0.3f);
    const BsdfSample s = ts.sample(wo, 0.5f, {0.3f, 0.7f});
    ASSERT_TRUE(s.valid());
    EXPECT_TRUE(s.is_delta());
    EXPECT_NEAR(s.wi.x, -wo.x, 1e-6f);
    EXPECT_NEAR(s.wi.z, wo.z, 1e-6f);
    const Spectrum f = gold.eval(wo.z);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(s.weight[c], f[c], 1e-5f);
    EXPECT_EQ(ts.eval(wo, s.wi), Spectrum(0.0f));
    EXPECT_EQ(ts.pdf(wo, s.wi), 0.0f);
  }
  const auto sharp = make_ts(MicrofacetDistribution::ggx(1e-4f), MaskingKind::SmithHeightCorrelated,
                             MicrofacetSampling::VisibleNormals, gold);
  EXPECT_EQ(sharp.flags(), BsdfFlags::GlossyReflection);
  for (float theta : {0.0f, 60.0f, 85.0f}) {
    const Vec3 wo = check::direction_at_theta_deg(theta);
    const AlbedoEstimate a = estimate_albedo(sharp, wo, 20000);
    const Spectrum f = gold.eval(wo.z);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(a.mean[c], f[c], 1e-3f) << "theta=" << theta;
  }
}

// eval, pdf and sample finite on the hard directions for roughness 0, 1e-4,
// alpha 1e-4, 1, kMaxAlpha, anisotropy 100:1 (both ways and at the alpha
// floor), with every masking term, sampler and Fresnel kind.
TEST(TorranceSparrow, HardCasesFinite) {
  const Fresnel fresnels[] = {Fresnel::one(), Fresnel::dielectric(1.5f),
                              Fresnel::conductor(Spectrum(0.2f), Spectrum(3.0f)), Fresnel::schlick(Spectrum(0.9f))};
  int n = 0;
  for (MicrofacetType t : {MicrofacetType::GGX, MicrofacetType::Beckmann})
    for (auto [ax, ay] : {std::pair{0.0f, 0.0f}, std::pair{1e-8f, 1e-8f}, std::pair{1e-4f, 1e-4f}, std::pair{1.0f, 1.0f},
                          std::pair{1.0f, 0.01f}, std::pair{0.01f, 1.0f}, std::pair{0.01f, 1e-4f},
                          std::pair{kMaxAlpha, kMaxAlpha}})
      for (MaskingKind k : {MaskingKind::VCavity, MaskingKind::SmithSeparable, MaskingKind::SmithHeightCorrelated})
        for (MicrofacetSampling s : {MicrofacetSampling::VisibleNormals, MicrofacetSampling::FullDistribution}) {
          const auto ts = make_ts({t, ax, ay}, k, s, fresnels[n++ % 4]);
          lobetest::expect_finite_everywhere(ts, describe(ts));
        }
  const auto black = [] {
    TorranceSparrow ts;
    ts.tint = Spectrum(0.0f);
    return ts;
  }();
  EXPECT_EQ(black.flags(), BsdfFlags::None);
  lobetest::expect_finite_everywhere(black, "tint 0");
}

TEST(TorranceSparrow, CheckMessages) {
  TorranceSparrow ts;
  EXPECT_EQ(ts.check(), "");
  EXPECT_EQ(TorranceSparrow::name, "torrance-sparrow");
  EXPECT_EQ(TorranceSparrow::alias, "cook-torrance");
  ts.tint = Spectrum(1.2f, 0.5f, 0.5f);
  EXPECT_NE(ts.check().find("tint"), std::string::npos);
  ts.tint = Spectrum(1.0f);
  ts.distribution.alpha_x = -1.0f;
  EXPECT_NE(ts.check().find("alpha_x"), std::string::npos);
  ts.distribution.alpha_x = 0.3f;
  ts.fresnel = Fresnel::dielectric(0.0f);
  EXPECT_NE(ts.check().find("eta"), std::string::npos);
  ts.fresnel = Fresnel::schlick(Spectrum(1.5f));
  EXPECT_NE(ts.check().find("f0"), std::string::npos);
  ts.fresnel = Fresnel::conductor(Spectrum(1.0f), Spectrum(-1.0f));
  EXPECT_NE(ts.check().find("k"), std::string::npos);
}
