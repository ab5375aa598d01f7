// Tests of odraz::RoughDielectric (odraz/lobes/rough_dielectric.h).
#include <odraz/lobes/rough_dielectric.h>
#include <odraz/lobes/torrance_sparrow.h>

#include "bsdf/lobe_checks.h"

#include <cstdio>
#include <vector>

using namespace odraz;

namespace {

RoughDielectric make_rd(MicrofacetDistribution d, float eta, MaskingKind k = MaskingKind::SmithHeightCorrelated,
                        MicrofacetSampling s = MicrofacetSampling::VisibleNormals) {
  RoughDielectric rd;
  rd.distribution = d;
  rd.eta = eta;
  rd.masking = k;
  rd.sampling = s;
  return rd;
}

std::string describe(const RoughDielectric& rd) {
  return std::string(to_string(rd.distribution.type)) + " ax=" + std::to_string(rd.distribution.alpha_x) +
         " ay=" + std::to_string(rd.distribution.alpha_y) + " eta=" + std::to_string(rd.eta) + " " +
         to_string(rd.masking) + " " + to_string(rd.sampling);
}

Vec3 flip_z(Vec3 w) { return {w.x, w.y, -w.z}; }

// Unpolarised dielectric Fresnel in double, written from the Snell pair
// (cos_i on the side with index n_i, n_t on the other).
double fresnel_ref(double cos_i, double n_i, double n_t) {
  cos_i = std::abs(cos_i);
  const double s2t = (n_i / n_t) * (n_i / n_t) * (1.0 - cos_i * cos_i);
  if (s2t >= 1.0) return 1.0;
  const double cos_t = std::sqrt(1.0 - s2t);
  const double rs = (n_i * cos_i - n_t * cos_t) / (n_i * cos_i + n_t * cos_t);
  const double rp = (n_t * cos_i - n_i * cos_t) / (n_t * cos_i + n_i * cos_t);
  return 0.5 * (rs * rs + rp * rp);
}

// Walter et al. (2007), eqs. 20-21, isotropic GGX, separable Smith G, in
// their notation: i = wi (light), o = wo (viewer), radiance transport.
// The inputs are normalised in double, and for refraction F is taken from
// the direction in the rarer medium (the same number as from the denser side
// for a refraction pair, but from the denser side it is ill-conditioned near
// the critical angle: d cos_t / d cos_i ~ 1 / cos_t, so float-rounded
// |w| = 1 +- 6e-8 would move it by ~1e-3).
double walter_reference(double alpha, double eta, DVec3 o, DVec3 i) {
  o = glm::normalize(o);
  i = glm::normalize(i);
  const double n_o = o.z > 0 ? 1.0 : eta, n_i = i.z > 0 ? 1.0 : eta;
  const bool reflect = o.z * i.z > 0;
  DVec3 h = reflect ? glm::normalize(i + o) * (i.z > 0 ? 1.0 : -1.0) : -glm::normalize(n_i * i + n_o * o);
  if (h.z < 0) h = -h;
  const double a2 = alpha * alpha, c = h.z;
  const double d = a2 / (M_PI * std::pow(c * c * (a2 - 1.0) + 1.0, 2.0));
  auto g1 = [&](DVec3 v) {
    if (glm::dot(v, h) / v.z <= 0) return 0.0;
    const double t2 = (1.0 - v.z * v.z) / (v.z * v.z);
    return 2.0 / (1.0 + std::sqrt(1.0 + a2 * t2));
  };
  const double g = g1(i) * g1(o);
  const bool from_i = reflect || n_i <= n_o;
  const double f = from_i ? fresnel_ref(glm::dot(i, h), n_i, i.z > 0 ? eta : 1.0)
                          : fresnel_ref(glm::dot(o, h), n_o, o.z > 0 ? eta : 1.0);
  if (reflect) return f * g * d / (4.0 * std::abs(i.z) * std::abs(o.z));
  const double ih = glm::dot(i, h), oh = glm::dot(o, h);
  return std::abs(ih) * std::abs(oh) / (std::abs(i.z) * std::abs(o.z)) * n_o * n_o * (1.0 - f) * g * d /
         sqr(n_i * ih + n_o * oh);
}

void expect_chi2_fine(const RoughDielectric& rd, Vec3 wo, int tests, int integration_steps = 32) {
  check::ChiSquareOptions opt;
  opt.samples = 200000;
  opt.integration_steps = integration_steps;
  opt.tests = tests;
  const check::ChiSquareResult r = check::chi_square(rd, wo, opt);
  EXPECT_TRUE(r.pass) << describe(rd) << " wo=(" << wo.x << "," << wo.y << "," << wo.z << "): " << r.message
                      << " p=" << r.p_value << " alpha=" << r.alpha << " chi2=" << r.statistic << " dof=" << r.dof;
  EXPECT_LE(r.max_weight_error, 1e-3) << describe(rd) << " weight != f cos / pdf";
  EXPECT_LE(r.max_pdf_error, 1e-3) << describe(rd) << " sample.pdf != pdf(wo, wi)";
  EXPECT_LE(r.pdf_integral, 1.0 + 2e-3) << describe(rd);
  // The pdf integrates to the fraction of samples that are valid (the rest
  // reflect below the horizon or refract to the wrong side): binomial sigma
  // <= 1.2e-3 / sqrt(2) at 2e5 samples, plus the bins' Simpson error.
  EXPECT_NEAR(r.pdf_integral, r.sampled_fraction, 2e-3) << describe(rd) << " wo.z=" << wo.z;
}

// Critical angle seen from inside for eta > 1 (or from outside for eta < 1).
float critical_theta(float eta) { return std::asin(std::min(eta, 1.0f / eta)); }

}  // namespace

// Against the paper's formulas, both sides, reflection and transmission:
// float evaluation to 2e-4 relative (the Fresnel term's conditioning near the
// critical angle is why this is not 1e-5; such pairs are rare at 2000 draws).
TEST(RoughDielectric, MatchesWalterFormulas) {
  Pcg32 rng(31);
  for (float eta : {1.5f, 1.0f / 1.5f, 2.4f})
    for (float alpha : {0.1f, 0.5f}) {
      const auto rd = make_rd(MicrofacetDistribution::ggx(alpha), eta, MaskingKind::SmithSeparable);
      int compared = 0;
      for (int i = 0; i < 2000; ++i) {
        const Vec3 wo = sample_uniform_sphere(rng.next_vec2()), wi = sample_uniform_sphere(rng.next_vec2());
        const double ref = walter_reference(alpha, eta, DVec3(wo), DVec3(wi));
        const double got = rd.eval(wo, wi, TransportMode::Radiance).r;
        if (ref < 1e-12 && got < 1e-12) continue;
        ++compared;
        EXPECT_NEAR(got / ref, 1.0, 2e-4) << describe(rd) << " wo.z=" << wo.z << " wi.z=" << wi.z;
      }
      EXPECT_GT(compared, 300);
    }
}

// Importance transport uses the adjoint BSDF: f_imp(wo, wi) = f_rad(wi, wo),
// so transmission differs from radiance by (eta_i / eta_o)^2 and reflection
// not at all. Sample weights carry the same factor, and sample.eta is the
// relative IOR eta_i / eta_o along the sampled direction.
TEST(RoughDielectric, RadianceAndImportanceModes) {
  Pcg32 rng(32);
  const auto rd = make_rd(MicrofacetDistribution::ggx(0.3f), 1.5f);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 wo = sample_uniform_sphere(rng.next_vec2()), wi = sample_uniform_sphere(rng.next_vec2());
    const float fr = rd.eval(wo, wi, TransportMode::Radiance).r, fi = rd.eval(wo, wi, TransportMode::Importance).r;
    const float adj = rd.eval(wi, wo, TransportMode::Radiance).r;
    EXPECT_NEAR(fi, adj, 1e-5f * std::max(fi, 1e-20f));
    const float eo = wo.z > 0 ? 1.0f : 1.5f, ei = wi.z > 0 ? 1.0f : 1.5f;
    EXPECT_NEAR(fr, fi * sqr(eo / ei), 1e-5f * std::max(fr, 1e-20f));
    const float uc = rng.next_float();
    const Vec2 u = rng.next_vec2();
    const BsdfSample sr = rd.sample(wo, uc, u, TransportMode::Radiance), si = rd.sample(wo, uc, u, TransportMode::Importance);
    ASSERT_EQ(sr.valid(), si.valid());
    if (!sr.valid()) continue;
    EXPECT_EQ(sr.wi, si.wi);
    if (sr.is_transmission()) {
      EXPECT_NEAR(sr.eta, (wo.z > 0 ? 1.5f : 1.0f / 1.5f), 1e-6f);
      EXPECT_NEAR(sr.weight.r, si.weight.r / sqr(sr.eta), 1e-5f * si.weight.r);
    } else {
      EXPECT_EQ(sr.eta, 1.0f);
      EXPECT_EQ(sr.weight, si.weight);
    }
  }
}

// Generalised reciprocity f(a, b) / eta_a^2 = f(b, a) / eta_b^2 (Veach 1997;
// eta_w is the index on w's side), to 1e-5 relative: the lobe evaluates the
// symmetric part Y once from a swap-invariant half vector and Fresnel angle,
// so only ~3 roundings differ.
TEST(RoughDielectric, GeneralisedReciprocity) {
  std::vector<RoughDielectric> lobes;
  for (MicrofacetType t : {MicrofacetType::GGX, MicrofacetType::Beckmann})
    for (float eta : {1.5f, 1.0f / 1.5f, 1.33f})
      for (auto [ax, ay] : {std::pair{0.1f, 0.1f}, std::pair{0.5f, 0.5f}, std::pair{0.1f, 0.4f}})
        lobes.push_back(make_rd({t, ax, ay}, eta));
  lobes.push_back(make_rd(MicrofacetDistribution::ggx(0.3f), 1.5f, MaskingKind::SmithSeparable));
  lobes.push_back(make_rd(MicrofacetDistribution::beckmann(0.3f), 1.5f, MaskingKind::SmithSeparable,
                          MicrofacetSampling::FullDistribution));
  for (const auto& rd : lobes) {
    const check::ReciprocityResult r = check::reciprocity(rd, 20000, 11, rd.eta);
    EXPECT_LE(r.max_rel_error, 1e-5) << describe(rd) << " worst wo.z=" << r.worst_wo.z << " wi.z=" << r.worst_wi.z;
    EXPECT_GT(r.pairs, 10000) << describe(rd);
  }
}

// Energy in importance transport, where a lossless interface scatters 1:
// a(wo) <= 1 + 4 sigma (5e4 samples per angle; weights are <= 1 with visible
// normals, so sigma <= 2.3e-3) on the theta grid from both sides, for eta 1.5
// and 1/1.5. Single scattering loses the energy of light that would scatter
// again among the facets; the numbers are printed for the docs.
TEST(RoughDielectric, EnergyBothSides) {
  const std::vector<float> thetas = check::default_theta_grid_deg();
  std::printf("albedo a(wo) in importance mode (5e4 samples), wo above | below\n");
  for (MicrofacetType t : {MicrofacetType::GGX, MicrofacetType::Beckmann})
    for (float eta : {1.5f, 1.0f / 1.5f})
      for (float alpha : {0.1f, 0.3f, 0.5f, 1.0f}) {
        if (t == MicrofacetType::Beckmann && alpha != 0.3f) continue;
        const auto rd = make_rd({t, alpha, alpha}, eta);
        for (float side : {1.0f, -1.0f}) {
          std::printf("%-8s eta=%.3f alpha=%.2f %s", to_string(t), eta, alpha, side > 0 ? "above" : "below");
          for (float th : thetas) {
            Vec3 wo = check::direction_at_theta_deg(th, 0.4f);
            wo.z *= side;
            const AlbedoEstimate a = estimate_albedo(rd, wo, 50000, 7, TransportMode::Importance);
            std::printf(" %4.1f:%.4f", th, a.mean.r);
            EXPECT_LE(a.mean.r, 1.0f + 4.0f * a.std_error.r + 1e-6f) << describe(rd) << " theta=" << th << " side=" << side;
            EXPECT_GE(a.mean.r, 0.0f);
          }
          std::printf("\n");
        }
      }
}

// Near-smooth glass loses almost nothing: at alpha = 0.02 and theta <= 60
// degrees (away from grazing masking), a(wo) > 0.99 from both sides in
// importance mode, and in radiance mode it matches the smooth interface's
// R + T / eta'^2 to 1e-2. This catches a wrong refraction Jacobian.
TEST(RoughDielectric, NearlySmoothIsNearlyLossless) {
  for (float eta : {1.5f, 1.0f / 1.5f}) {
    const auto rd = make_rd(MicrofacetDistribution::ggx(0.02f), eta);
    const auto smooth = make_rd(MicrofacetDistribution::ggx(0.0f), eta);
    for (float th : {0.0f, 30.0f, 60.0f})
      for (float side : {1.0f, -1.0f}) {
        Vec3 wo = check::direction_at_theta_deg(th, 0.2f);
        wo.z *= side;
        const AlbedoEstimate a = estimate_albedo(rd, wo, 20000, 9, TransportMode::Importance);
        EXPECT_GT(a.mean.r, 0.99f) << describe(rd) << " theta=" << th << " side=" << side;
        const AlbedoEstimate ar = estimate_albedo(rd, wo, 20000, 9, TransportMode::Radiance);
        const AlbedoEstimate as = estimate_albedo(smooth, wo, 20000, 9, TransportMode::Radiance);
        EXPECT_NEAR(ar.mean.r, as.mean.r, 1e-2f) << describe(rd) << " theta=" << th << " side=" << side;
      }
  }
}

// Chi-square of sample() against pdf() over the whole sphere (reflection and
// transmission), alpha 0.1 to 0.5, eta 1.5 and 1/1.5 from both sides, near
// and beyond the critical angle, grazing, Beckmann, full-distribution
// sampling, anisotropy and separable masking; Sidak over all of them.
TEST(RoughDielectric, ChiSquare) {
  const float tc = critical_theta(1.5f) * 180.0f / kPi;  // 41.8 degrees
  auto dir = [](float theta_deg, float side, float phi = 0.6f) {
    Vec3 w = check::direction_at_theta_deg(theta_deg, phi);
    w.z *= side;
    return w;
  };
  std::vector<std::pair<RoughDielectric, Vec3>> cases;
  for (float alpha : {0.1f, 0.3f, 0.5f}) cases.push_back({make_rd(MicrofacetDistribution::ggx(alpha), 1.5f), dir(30, 1)});
  const auto g3 = make_rd(MicrofacetDistribution::ggx(0.3f), 1.5f);
  cases.push_back({g3, dir(0, 1)});
  cases.push_back({g3, dir(80, 1)});
  cases.push_back({g3, dir(30, -1)});
  cases.push_back({g3, dir(tc, -1)});
  cases.push_back({g3, dir(60, -1)});
  const auto inv = make_rd(MicrofacetDistribution::ggx(0.3f), 1.0f / 1.5f);
  cases.push_back({inv, dir(30, 1)});
  cases.push_back({inv, dir(tc + 0.5f, 1)});
  cases.push_back({inv, dir(45, -1)});
  cases.push_back({make_rd(MicrofacetDistribution::ggx(0.1f), 1.0f / 1.5f), dir(20, -1)});
  cases.push_back({make_rd(MicrofacetDistribution::beckmann(0.3f), 1.5f), dir(45, 1)});
  cases.push_back({make_rd(MicrofacetDistribution::beckmann(0.3f), 1.5f), dir(20, -1)});
  cases.push_back({make_rd(MicrofacetDistribution::ggx(0.3f), 1.5f, MaskingKind::SmithHeightCorrelated,
                           MicrofacetSampling::FullDistribution),
                   dir(45, 1)});
  cases.push_back({make_rd(MicrofacetDistribution::beckmann(0.3f), 1.5f, MaskingKind::SmithSeparable,
                           MicrofacetSampling::FullDistribution),
                   dir(30, -1)});
  cases.push_back({make_rd(MicrofacetDistribution::ggx(0.15f, 0.45f), 1.5f), dir(45, 1, 1.0f)});
  cases.push_back({make_rd(MicrofacetDistribution::ggx(0.3f), 1.5f, MaskingKind::SmithSeparable), dir(45, 1)});
  // At normal incidence the refraction lobe (~alpha (eta - 1) / eta wide)
  // sits at the pole, where bins uniform in cos theta are coarse in theta: 64
  // Simpson steps there (32 over-integrate it by 0.9%).
  for (const auto& [rd, wo] : cases) expect_chi2_fine(rd, wo, int(cases.size()), std::abs(wo.z) > 0.99f ? 64 : 32);
}

// The chi-square's default integration (8 Simpson steps per bin, as `odraz
// bsdf --check` runs it) resolves a narrow refraction lobe at the pole: the
// polar rings integrate in t = sqrt(1 - |cos theta|), and bins refine until
// two rules agree. Before that, alpha 0.1 at normal incidence integrated the
// pdf to several times 1 and the check failed. The pdf integrates to 1 over
// the sphere as far as sample() returns directions (sampled_fraction; tolerance 2e-3).
TEST(RoughDielectric, ChiSquareDefaultIntegrationResolvesTheRefractionPeakAtThePole) {
  for (float alpha : {0.05f, 0.1f, 0.3f}) {
    const auto rd = make_rd(MicrofacetDistribution::ggx(alpha), 1.5f);
    check::ChiSquareOptions opt;
    opt.samples = 200000;
    opt.tests = 3;
    const auto r = check::chi_square(rd, check::direction_at_theta_deg(0.0f, 0.3f), opt);
    EXPECT_NEAR(r.pdf_integral, r.sampled_fraction, 2e-3) << "alpha " << alpha;
    EXPECT_TRUE(r.pass) << "alpha " << alpha << ": p = " << r.p_value << " " << r.message;
  }
}

// |eta - 1| < 1e-5 is an invisible interface: a pass-through delta with
// weight 1 in both modes and sample.eta = 1.
TEST(RoughDielectric, IndexMatchedIsPassThrough) {
  for (float eta : {1.0f, 1.0f + 1e-6f, 1.0f - 1e-6f})
    for (float alpha : {0.0f, 0.3f}) {
      const auto rd = make_rd(MicrofacetDistribution::ggx(alpha), eta);
      EXPECT_EQ(rd.flags(), BsdfFlags::SpecularTransmission);
      for (Vec3 wo : {check::direction_at_theta_deg(40.0f, 1.0f), flip_z(check::direction_at_theta_deg(89.0f))})
        for (TransportMode mode : {TransportMode::Radiance, TransportMode::Importance}) {
          const BsdfSample s = rd.sample(wo, 0.3f, {0.2f, 0.9f}, mode);
          ASSERT_TRUE(s.valid());
          EXPECT_TRUE(s.is_delta() && s.is_transmission());
          EXPECT_EQ(s.wi, -wo);
          EXPECT_NEAR(s.weight.r, 1.0f, 1e-6f);
          EXPECT_EQ(s.eta, 1.0f);
          EXPECT_EQ(rd.eval(wo, -wo, mode), Spectrum(0.0f));
          EXPECT_EQ(rd.pdf(wo, -wo, mode), 0.0f);
        }
    }
  EXPECT_EQ(make_rd(MicrofacetDistribution::ggx(0.3f), 1.0f + 2e-5f).flags(),
            BsdfFlags::GlossyReflection | BsdfFlags::GlossyTransmission);
}

// alpha = 0 (and roughness 1e-4): smooth glass. Reflection is chosen with
// probability F, refraction follows Snell's law; importance weights are 1,
// radiance weights of refraction 1 / eta'^2, and total internal reflection
// beyond the critical angle.
TEST(RoughDielectric, SmoothLimit) {
  for (float alpha : {0.0f, 1e-8f}) {
    const auto rd = make_rd(MicrofacetDistribution::ggx(alpha), 1.5f);
    EXPECT_EQ(rd.flags(), BsdfFlags::SpecularReflection | BsdfFlags::SpecularTransmission);
    const Vec3 wo = check::direction_at_theta_deg(50.0f, 0.3f);
    const float f = fresnel_dielectric(wo.z, 1.5f);
    const BsdfSample r = rd.sample(wo, 0.5f * f, {0.5f, 0.5f}, TransportMode::Importance);
    ASSERT_TRUE(r.valid() && r.is_reflection() && r.is_delta());
    EXPECT_NEAR(r.pdf, f, 1e-6f);
    EXPECT_NEAR(r.weight.r, 1.0f, 1e-5f);
    const BsdfSample t = rd.sample(wo, 0.5f + 0.5f * f, {0.5f, 0.5f}, TransportMode::Radiance);
    ASSERT_TRUE(t.valid() && t.is_transmission() && t.is_delta());
    EXPECT_NEAR(t.pdf, 1.0f - f, 1e-6f);
    EXPECT_NEAR(t.weight.r, 1.0f / (1.5f * 1.5f), 1e-5f);
    EXPECT_NEAR(t.eta, 1.5f, 1e-6f);
    EXPECT_NEAR(std::sqrt(1.0f - t.wi.z * t.wi.z), std::sin(50.0f * kPi / 180.0f) / 1.5f, 1e-5f) << "Snell";
    EXPECT_LT(t.wi.z, 0.0f);
    // Beyond the critical angle from inside: always reflected.
    const Vec3 inside = flip_z(check::direction_at_theta_deg(45.0f));
    for (float uc : {0.0f, 0.5f, kOneMinusEpsilon}) {
      const BsdfSample s = rd.sample(inside, uc, {0.5f, 0.5f});
      ASSERT_TRUE(s.valid() && s.is_reflection());
      EXPECT_NEAR(s.weight.r, 1.0f, 1e-6f);
    }
  }
}

// The reflection half equals the Torrance-Sparrow lobe with the same
// distribution and a dielectric Fresnel term (from outside).
TEST(RoughDielectric, ReflectionMatchesTorranceSparrow) {
  Pcg32 rng(33);
  for (MaskingKind k : {MaskingKind::SmithSeparable, MaskingKind::SmithHeightCorrelated}) {
    const auto rd = make_rd(MicrofacetDistribution::beckmann(0.2f, 0.5f), 1.5f, k);
    TorranceSparrow ts;
    ts.distribution = rd.distribution;
    ts.fresnel = Fresnel::dielectric(1.5f);
    ts.masking = k;
    for (int i = 0; i < 2000; ++i) {
      const Vec3 wo = sample_uniform_hemisphere(rng.next_vec2()), wi = sample_uniform_hemisphere(rng.next_vec2());
      const float a = rd.eval(wo, wi).r, b = ts.eval(wo, wi).r;
      EXPECT_NEAR(a, b, 1e-6f * std::max(a, b)) << to_string(k);
    }
  }
}

// Finite everywhere: eta = 1, 1 +- 1e-6, just past the index-matched
// threshold (1 + 2e-5, where the refraction lobe is ~2e-5 alpha wide), the
// usual glass values, extreme and invalid etas; alpha 0, 1e-8, 1e-4, 1 and
// 100:1; V-cavity (falls back to height-correlated); near the critical angle.
TEST(RoughDielectric, HardCasesFinite) {
  const float etas[] = {1.0f, 1.0f + 1e-6f, 1.0f - 1e-6f, 1.0f + 2e-5f, 1.5f, 1.0f / 1.5f, 1e3f, 1e-3f,
                        0.0f, -1.0f, std::nanf(""), std::numeric_limits<float>::infinity()};
  int n = 0;
  for (float eta : etas)
    for (auto [ax, ay] : {std::pair{0.0f, 0.0f}, std::pair{1e-8f, 1e-8f}, std::pair{1e-4f, 1e-4f}, std::pair{0.3f, 0.3f},
                          std::pair{1.0f, 1.0f}, std::pair{1.0f, 0.01f}}) {
      const MicrofacetType t = n % 2 ? MicrofacetType::Beckmann : MicrofacetType::GGX;
      const MaskingKind k = n % 3 == 0 ? MaskingKind::SmithSeparable
                                       : (n % 3 == 1 ? MaskingKind::SmithHeightCorrelated : MaskingKind::VCavity);
      const MicrofacetSampling s = (n / 2) % 2 ? MicrofacetSampling::FullDistribution : MicrofacetSampling::VisibleNormals;
      ++n;
      const auto rd = make_rd({t, ax, ay}, eta, k, s);
      lobetest::expect_finite_everywhere(rd, describe(rd));
    }
  // Around the critical angle from inside, where F jumps to 1 and the
  // refracted direction grazes.
  const auto rd = make_rd(MicrofacetDistribution::ggx(0.05f), 1.5f);
  const float tc = critical_theta(1.5f);
  Pcg32 rng(34);
  for (float d : {-1e-3f, -1e-5f, 0.0f, 1e-5f, 1e-3f}) {
    const Vec3 wo(std::sin(tc + d), 0.0f, -std::cos(tc + d));
    const AlbedoEstimate a = estimate_albedo(rd, wo, 20000, 5, TransportMode::Importance);
    EXPECT_LE(a.mean.r, 1.0f + 4.0f * a.std_error.r + 1e-6f) << "d=" << d;
    EXPECT_GT(a.mean.r, 0.9f) << "d=" << d;
    for (int i = 0; i < 1000; ++i) {
      const BsdfSample s = rd.sample(wo, rng.next_float(), rng.next_vec2());
      if (!s.valid()) continue;
      ASSERT_TRUE(is_valid_radiance(s.weight));
      ASSERT_TRUE(std::isfinite(rd.pdf(wo, s.wi)) && is_valid_radiance(rd.eval(wo, s.wi)));
    }
  }
}

TEST(RoughDielectric, CheckMessages) {
  RoughDielectric rd;
  EXPECT_EQ(rd.check(), "");
  EXPECT_EQ(RoughDielectric::name, "rough-dielectric");
  rd.eta = 0.0f;
  EXPECT_NE(rd.check().find("eta"), std::string::npos);
  rd.eta = 1.5f;
  rd.masking = MaskingKind::VCavity;
  EXPECT_NE(rd.check().find("v-cavity"), std::string::npos);
  rd.masking = MaskingKind::SmithSeparable;
  rd.distribution.alpha_y = std::nanf("");
  EXPECT_NE(rd.check().find("alpha_y"), std::string::npos);
}
