// The white furnace sweeps of the Kulla-Conty compensation (odraz/microfacet_albedo.h), shared by
// the default tests (test_multiscatter.cpp: a few roughnesses and angles) and the full grids
// (heavy_multiscatter.cpp, label "heavy": every roughness and angle quoted in docs/bsdf.md).
#pragma once

#include <odraz/lobes/rough_dielectric.h>
#include <odraz/lobes/torrance_sparrow.h>
#include <odraz/microfacet_albedo.h>

#include "bsdf/lobe_checks.h"

#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace furnace_test {

using namespace odraz;

inline TorranceSparrow make_ms(MicrofacetDistribution d, Fresnel f = Fresnel::one(),
                        MaskingKind k = MaskingKind::SmithHeightCorrelated,
                        MicrofacetSampling s = MicrofacetSampling::VisibleNormals) {
  TorranceSparrow ts;
  ts.distribution = d;
  ts.fresnel = f;
  ts.masking = k;
  ts.sampling = s;
  ts.multiscatter = true;
  return ts;
}

inline std::string describe(const TorranceSparrow& ts) {
  return std::string(to_string(ts.distribution.type)) + " ax=" + std::to_string(ts.distribution.alpha_x) +
         " ay=" + std::to_string(ts.distribution.alpha_y) + " " + to_string(ts.masking) + " " +
         to_string(ts.sampling);
}

// The node error of the tables: their 512-point lattice estimates differ
// from 65536-point ones by at most 1.4e-3 (measured over every third node,
// GGX and Beckmann, microfacet_albedo.h); the compensated white albedo is
// 1 + (E_true - E_table)(wo), so this is also its systematic error.
constexpr double kTableError = 1.5e-3;

// An albedo estimate whose bound 4 sigma + table_error is at most 0.5 %:
// 1e5 samples, doubled (fresh seed) until the bound holds or 3.2e6 samples
// are spent (the sample count depends on sigma only, never on the mean).
inline AlbedoEstimate estimate_to_half_percent(const auto& lobe, Vec3 wo, double table_error, uint64_t seed,
                                        double* bound) {
  AlbedoEstimate a;
  for (int n = 100000;; n *= 2) {
    a = estimate_albedo(lobe, wo, n, seed + uint64_t(n));
    *bound = 4.0 * a.std_error.r + table_error;
    if (*bound <= 5e-3 || n >= 3200000) return a;
  }
}

// White furnace of the reflection lobe: F = 1 (Fresnel none, and a white
// Schlick conductor, F0 = 1) with multiscatter has albedo 1 at each roughness
// of alphas and each theta_o of thetas. Each point is an estimate with enough
// samples (estimate_to_half_percent: 1e5 to 8e5 here) that |a - 1| <= 4 sigma
// + kTableError, which is asserted (a false failure has probability < 1e-4
// per point), and that bound is itself below 0.5 %, so the test states "1.000
// to 0.5 %". Without multiscatter the same lobes are darker by more than 5
// sigma at alpha >= 0.5 (asserted: the compensation is what makes them
// white). Figures printed for docs/bsdf.md.
inline void conductor_white_furnace(const std::vector<float>& alphas, const std::vector<float>& thetas) {
  struct Case {
    MicrofacetType type;
    MaskingKind masking;
    Fresnel fresnel;
  };
  const std::vector<Case> cases = {
      {MicrofacetType::GGX, MaskingKind::SmithHeightCorrelated, Fresnel::one()},
      {MicrofacetType::GGX, MaskingKind::SmithHeightCorrelated, Fresnel::schlick(Spectrum(1.0f))},
      {MicrofacetType::GGX, MaskingKind::SmithSeparable, Fresnel::one()},
      {MicrofacetType::Beckmann, MaskingKind::SmithHeightCorrelated, Fresnel::one()},
  };
  std::printf("albedo a(wo) with F = 1: single / compensated\n");
  for (const Case& c : cases) {
    for (float alpha : alphas) {
      // All roughnesses for the default lobe (GGX, correlated, F = 1), alpha
      // 0.5 and 1 for the others (test time; Beckmann's numerically inverted
      // sampler is ~5x slower). Beckmann at alpha 0.1 is left out: there
      // 1 - E_avg ~ 1e-3 and the rare cosine samples of its compensation lobe
      // weigh ~50 (sigma 1.3e-3 at 4e5 samples, too noisy for 0.5 %).
      const bool full = c.type == MicrofacetType::GGX && c.masking == MaskingKind::SmithHeightCorrelated &&
                        c.fresnel.kind == FresnelKind::None;
      if (!full && alpha != 0.5f && alpha != 1.0f) continue;
      if (c.fresnel.kind == FresnelKind::Schlick && alpha != 1.0f) continue;
      TorranceSparrow ms = make_ms({c.type, alpha, alpha}, c.fresnel, c.masking);
      TorranceSparrow ss = ms;
      ss.multiscatter = false;
      std::printf("%-8s %-16s %-7s alpha=%-4.2f", to_string(c.type), to_string(c.masking),
                  c.fresnel.kind == FresnelKind::None ? "none" : "schlick", alpha);
      for (float t : thetas) {
        const Vec3 wo = check::direction_at_theta_deg(t, 0.4f);
        double bound;
        const AlbedoEstimate a = estimate_to_half_percent(ms, wo, kTableError, 31, &bound);
        ASSERT_LE(bound, 5e-3) << "too few samples for the 0.5 % statement";
        EXPECT_NEAR(a.mean.r, 1.0, bound) << describe(ms) << " theta=" << t;
        const AlbedoEstimate s = estimate_albedo(ss, wo, alpha >= 0.5f ? 50000 : 1000, 32);
        if (alpha >= 0.5f) {
          EXPECT_LT(s.mean.r, 1.0f - 5.0f * s.std_error.r) << describe(ss) << " theta=" << t;
        }
        std::printf(" %2.0f:%.3f/%.4f", t, s.mean.r, a.mean.r);
      }
      std::printf("\n");
    }
  }
}

inline RoughDielectric make_rd(float alpha, float eta, MaskingKind k = MaskingKind::SmithHeightCorrelated,
                        MicrofacetSampling s = MicrofacetSampling::VisibleNormals) {
  RoughDielectric rd;
  rd.distribution = MicrofacetDistribution::ggx(alpha);
  rd.eta = eta;
  rd.masking = k;
  rd.sampling = s;
  rd.multiscatter = true;
  return rd;
}

// What a lossless interface conserves: from either side, reflection plus
// transmission in importance transport (odraz/albedo.h's default) is 1. With
// multiscatter that holds at every roughness: each point an estimate with
// enough samples (estimate_to_half_percent), |a - 1| <= 4 sigma +
// kDielectricTableError with the bound itself asserted below 0.5 %; outside
// and inside (wo below the surface, where total internal reflection is part
// of the single-scattering lobe). Without multiscatter the lobe loses energy
// (asserted at alpha >= 0.7 from inside, by > 5 sigma).
// kDielectricTableError: the node error of the R + T tables against
// 32768-point estimates (measured 2.1e-3 over every third node, eta 1.5 and
// 1/1.5; microfacet_albedo.h).
constexpr double kDielectricTableError = 2.5e-3;
inline void dielectric_white_furnace(const std::vector<std::pair<float, std::vector<float>>>& etas_alphas,
                                     const std::vector<float>& thetas) {
  std::printf("rough dielectric R + T (importance), single / compensated\n");
  for (const auto& [eta, alphas] : etas_alphas)
    for (float alpha : alphas) {
      const RoughDielectric ms = make_rd(alpha, eta);
      RoughDielectric ss = ms;
      ss.multiscatter = false;
      std::printf("eta %.2f alpha %.2f", eta, alpha);
      for (float side : {1.0f, -1.0f})
        for (float t : thetas) {
          Vec3 wo = check::direction_at_theta_deg(t, 0.3f);
          wo.z *= side;
          double bound;
          const AlbedoEstimate a = estimate_to_half_percent(ms, wo, kDielectricTableError, 61, &bound);
          ASSERT_LE(bound, 5e-3) << "too few samples for the 0.5 % statement";
          EXPECT_NEAR(a.mean.r, 1.0, bound) << "eta=" << eta << " alpha=" << alpha << " wo.z=" << wo.z;
          const AlbedoEstimate b = estimate_albedo(ss, wo, 100000, 62);
          if (alpha >= 0.7f && side < 0.0f) {
            EXPECT_LT(b.mean.r, 1.0f - 5.0f * b.std_error.r) << "alpha=" << alpha;
          }
          std::printf(" %s%.0f:%.3f/%.4f", side > 0.0f ? "+" : "-", t, b.mean.r, a.mean.r);
        }
      std::printf("\n");
    }
}

}  // namespace furnace_test
