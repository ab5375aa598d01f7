// odraz/lobes/rough_dielectric.h: rough glass, the microfacet reflection +
// refraction BSDF of Walter et al. (2007).
//
// eta = eta_inside / eta_outside, "outside" being z > 0. For a pair (wo, wi)
// let eta_o, eta_i be the indices on their sides (1 above, eta below).
//   reflection   (same side):  h = normalize(wo + wi)
//     f_r = F(wo.h) G(wo, wi, h) D(h) / (4 |cos_o| |cos_i|)
//   transmission (opposite sides): h = +-normalize(eta_o wo + eta_i wi), flipped to h.z > 0
//     Y   = (1 - F) G D |wo.h| |wi.h| / (|cos_o| |cos_i| (eta_o (wo.h) + eta_i (wi.h))^2)
//     f_t = eta_o^2 Y  (Radiance: the (eta_o / eta_i)^2 radiance compression included)
//     f_t = eta_i^2 Y  (Importance)
//   Y is symmetric in (wo, eta_o) <-> (wi, eta_i), which is the generalised
//   reciprocity f(a, b) / eta_a^2 = f(b, a) / eta_b^2 (Veach 1997).
//   F is the exact dielectric Fresnel at the microfacet (odraz/fresnel.h).
//
// Sampling: a normal m from the distribution (visible or full), then
// reflection with probability F(wo.m), refraction otherwise:
//   pdf_r = p_m(h) F / (4 |wo.h|)
//   pdf_t = p_m(h) (1 - F) eta_i^2 |wi.h| / (eta_o (wo.h) + eta_i (wi.h))^2
//
// Limits handled as deltas (flag Specular):
//   |eta - 1| < kIndexMatchedTolerance: the interface is invisible, wi = -wo
//     with weight 1 (the transmission lobe's width scales with |eta - 1| and
//     is a delta in the limit; F = 0 at eta = 1).
//   both alphas < kSmoothAlpha: a smooth dielectric (mirror + Snell refraction).
//
// multiscatter (Kulla & Conty 2017; odraz/microfacet_albedo.h): the energy
// single scattering loses, 1 - E_s(mu) on side s (E_out with eta, E_in with
// 1/eta: R + T albedos in importance transport), is added back by
//   reflection on side s:  f = A_s (1 - E_s(mu_o)) (1 - E_s(mu_i))
//   transmission:          Y = B (1 - E_side(wo)(mu_o)) (1 - E_side(wi)(mu_i)),
//                          f = eta_o^2 Y (Radiance) or eta_i^2 Y (Importance), as f_t above,
//   A_out = (1 - x_out) / (pi (1 - Eavg_out)),  A_in = (1 - x_in) / (pi (1 - Eavg_in)),
//   B = x_out / (eta^2 pi (1 - Eavg_in)),  x_in = x_out (1 - Eavg_out) / (eta^2 (1 - Eavg_in)),
// x_s being the share of side s's compensation energy that crosses the
// interface: x_out = 1 - F_avg(eta) (the transmittance of the smooth
// interface to cosine-distributed light), capped so that x_in <= 1. Then each
// side's compensated albedo is E_s + (1 - E_s) ((1 - x_s) + x_s) = 1 exactly
// for the tables' E, and Y is symmetric (generalised reciprocity). Sampled
// with probability p_ms = 1 - E_side(wo)(mu_o): cosine-distributed, through
// the interface with probability x_side(wo);
//   pdf = (1 - p_ms) pdf_ss + p_ms (x or 1 - x) |cos theta_i| / pi.
#pragma once

#include <string>
#include <string_view>

#include "odraz/lobe_params.h"
#include "odraz/bsdf.h"
#include "odraz/fresnel.h"
#include "odraz/microfacet.h"
#include "odraz/microfacet_albedo.h"
#include "odraz/sampling.h"

namespace odraz {

struct RoughDielectric {
  static constexpr std::string_view name = "rough-dielectric";
  static constexpr float kIndexMatchedTolerance = 1e-5f;

  MicrofacetDistribution distribution = MicrofacetDistribution::ggx(0.1f);
  float eta = 1.5f;  // eta_inside / eta_outside
  MaskingKind masking = MaskingKind::SmithHeightCorrelated;  // SmithSeparable or SmithHeightCorrelated
  MicrofacetSampling sampling = MicrofacetSampling::VisibleNormals;
  bool multiscatter = false;  // Kulla-Conty energy compensation (see above)

  static constexpr std::string_view summary = "a rough dielectric interface (Walter et al. 2007): microfacet reflection and refraction";
  static RoughDielectric from_params(ParamReader& p) {
    RoughDielectric rd;
    rd.distribution = lobe_params::distribution(p, 0.1f);
    rd.eta = p.get(param::Number{"eta", 1.5f, 1e-3f, 1e3f, "relative IOR, inside over outside"});
    rd.masking = lobe_params::masking(p, false);
    rd.sampling = lobe_params::sampling(p);
    rd.multiscatter = p.get(param::Switch{"multiscatter", false, "Kulla-Conty multiple-scattering energy"});
    return rd;
  }

  std::string check() const {
    if (masking == MaskingKind::VCavity)
      return problem(name, "v-cavity masking is defined for reflection only; use smith-correlated or smith-separable");
    return first_problem(distribution.check(name), check_positive(name, "eta", eta));
  }

  // Guard: eta <= 0 or non-finite is treated as index matched, like fresnel.h.
  bool index_matched() const {
    return !(eta > 0.0f) || !std::isfinite(eta) || !(std::abs(eta - 1.0f) >= kIndexMatchedTolerance);
  }
  bool smooth() const { return distribution.effectively_smooth(); }
  // Guard: V-cavity (invalid here, see check()) falls back to height-correlated Smith.
  MaskingKind masking_used() const {
    return masking == MaskingKind::VCavity ? MaskingKind::SmithHeightCorrelated : masking;
  }

  BsdfFlags flags() const {
    if (index_matched()) return BsdfFlags::SpecularTransmission;
    if (smooth()) return BsdfFlags::SpecularReflection | BsdfFlags::SpecularTransmission;
    return BsdfFlags::GlossyReflection | BsdfFlags::GlossyTransmission;
  }

  Spectrum eval(Vec3 wo, Vec3 wi, TransportMode mode = TransportMode::Radiance) const {
    const Spectrum f = single_scatter_eval(wo, wi, mode);
    if (!multiscatter) return f;
    const Compensation k = compensation();
    return k.valid ? f + Spectrum(multiscatter_eval(k, wo, wi, mode)) : f;
  }

  float pdf(Vec3 wo, Vec3 wi, TransportMode mode = TransportMode::Radiance) const {
    const float p = single_scatter_pdf(wo, wi, mode);
    if (!multiscatter) return p;
    const Compensation k = compensation();
    if (!k.valid || wo.z == 0.0f || wi.z == 0.0f) return p;
    const float p_ms = k.probability(wo.z);
    const float x = k.crossing(wo.z);
    return (1.0f - p_ms) * p + p_ms * (wo.z * wi.z < 0.0f ? x : 1.0f - x) * std::abs(wi.z) * kInvPi;
  }

  // The compensation's constants for this lobe (valid = false without
  // multiscatter, for the delta limits, and where a side loses less than
  // 1e-6 of its energy on average: then nothing is added).
  struct Compensation {
    bool valid = false;
    const AlbedoTable* out = nullptr;  // E_out (wo above, eta)
    const AlbedoTable* in = nullptr;   // E_in (wo below, 1 / eta)
    float alpha = 0.0f, a_out = 0.0f, a_in = 0.0f, b = 0.0f, x_out = 0.0f, x_in = 0.0f;
    float loss(float cos_theta) const {  // 1 - E_side(mu)
      const AlbedoTable& t = cos_theta > 0.0f ? *out : *in;
      return std::max(0.0f, 1.0f - t.E(std::abs(cos_theta), alpha));
    }
    float probability(float cos_o) const { return std::clamp(loss(cos_o), 0.0f, 1.0f); }
    float crossing(float cos_o) const { return cos_o > 0.0f ? x_out : x_in; }
  };
  Compensation compensation() const {
    Compensation k;
    if (!multiscatter || index_matched() || smooth()) return k;
    const DielectricAlbedoTables& t = DielectricAlbedoTables::get(distribution.type, masking_used(), eta);
    k.out = &t.outside;
    k.in = &t.inside;
    k.alpha = std::sqrt(distribution.ax() * distribution.ay());  // the tables are isotropic
    const float lo = 1.0f - t.outside.E_avg(k.alpha), li = 1.0f - t.inside.E_avg(k.alpha);
    if (!(lo > 1e-6f) || !(li > 1e-6f)) return k;
    const float e2 = eta * eta;
    // x_out = 1 - F_avg(eta), capped so that x_in = x_out lo / (eta^2 li) <= 1.
    const float cap = std::min(1.0f, e2 * li / lo);
    k.x_out = std::clamp(1.0f - t.fresnel_average_outside, 0.0f, cap);
    k.x_in = std::clamp(k.x_out * lo / (e2 * li), 0.0f, 1.0f);
    k.a_out = (1.0f - k.x_out) / (kPi * lo);
    k.a_in = (1.0f - k.x_in) / (kPi * li);
    k.b = k.x_out / (e2 * kPi * li);
    k.valid = std::isfinite(k.a_out) && std::isfinite(k.a_in) && std::isfinite(k.b);
    return k;
  }

  // The compensation lobe alone. Symmetric: the reflection part bit for bit,
  // Y for transmission (f / eta_o^2 in radiance transport) to rounding.
  float multiscatter_eval(const Compensation& k, Vec3 wo, Vec3 wi, TransportMode mode) const {
    if (!k.valid || wo.z == 0.0f || wi.z == 0.0f) return 0.0f;
    const float lo = k.loss(wo.z), li = k.loss(wi.z);
    float f;
    if (wo.z * wi.z > 0.0f) {
      f = (wo.z > 0.0f ? k.a_out : k.a_in) * (lo * li);
    } else {
      const float eta_o = wo.z > 0.0f ? 1.0f : eta, eta_i = wi.z > 0.0f ? 1.0f : eta;
      f = k.b * (lo * li) * sqr(mode == TransportMode::Radiance ? eta_o : eta_i);
    }
    return std::isfinite(f) && f > 0.0f ? f : 0.0f;
  }

  // The single-scattering BSDF (Walter et al. 2007), all of the lobe without multiscatter.
  Spectrum single_scatter_eval(Vec3 wo, Vec3 wi, TransportMode mode = TransportMode::Radiance) const {
    Geometry g;
    if (!setup(wo, wi, &g)) return Spectrum(0.0f);
    const float d = distribution.D(g.m);
    if (d == 0.0f) return Spectrum(0.0f);
    const float gm = distribution.G(wo, wi, g.m, masking_used());
    float f;
    if (g.reflection) {
      // f_r = F G D / (4 |cos_o cos_i|)
      f = g.fresnel * gm * d / (4.0f * std::abs(wo.z * wi.z));
    } else {
      const float y = (1.0f - g.fresnel) * gm * d * std::abs(g.dot_o * g.dot_i) /
                      (std::abs(wo.z * wi.z) * sqr(g.eta_o * g.dot_o + g.eta_i * g.dot_i));
      f = y * sqr(mode == TransportMode::Radiance ? g.eta_o : g.eta_i);
    }
    // Guard: cos theta ~ 1e-20 on both sides can overflow the quotient.
    return std::isfinite(f) && f > 0.0f ? Spectrum(f) : Spectrum(0.0f);
  }

  float single_scatter_pdf(Vec3 wo, Vec3 wi, TransportMode = TransportMode::Radiance) const {
    Geometry g;
    if (!setup(wo, wi, &g)) return 0.0f;
    const float pm = distribution.pdf_m(wo, g.m, sampling);
    if (!(pm > 0.0f)) return 0.0f;
    // The probability sample() gave this branch is F(wo.m); g.fresnel is the
    // same number, computed where it is well conditioned.
    float p;
    if (g.reflection) {
      p = pm * g.fresnel / (4.0f * std::abs(g.dot_o));
    } else {
      // dm/dwi = eta_i^2 |wi.m| / (eta_o (wo.m) + eta_i (wi.m))^2 (Walter et al. 2007, eq. 17)
      p = pm * (1.0f - g.fresnel) * sqr(g.eta_i) * std::abs(g.dot_i) / sqr(g.eta_o * g.dot_o + g.eta_i * g.dot_i);
    }
    return std::isfinite(p) ? p : 0.0f;
  }

  BsdfSample sample(Vec3 wo, float uc, Vec2 u, TransportMode mode = TransportMode::Radiance) const {
    if (wo.z == 0.0f) return {};  // Guard: tangent plane
    if (index_matched()) {
      // Pass-through delta, weight 1 (F = 0 and no radiance compression at eta = 1).
      const Vec3 wi = -wo;
      return make_sample(Spectrum(1.0f / std::abs(wi.z)), wi, 1.0f, BsdfFlags::SpecularTransmission, 1.0f);
    }
    if (smooth()) {
      // Smooth dielectric: mirror with probability F(cos_o), Snell refraction otherwise.
      const float r = fresnel_dielectric(wo.z, eta);
      if (uc < r) {
        const Vec3 wi(-wo.x, -wo.y, wo.z);
        return make_sample(Spectrum(r / std::abs(wi.z)), wi, r, BsdfFlags::SpecularReflection);
      }
      Vec3 wi;
      float etap = 1.0f;
      if (!refract(wo, Vec3(0.0f, 0.0f, 1.0f), eta, &etap, &wi)) return {};
      // Guard: at extreme eta (1e3) refract() cancels two terms of size eta and
      // returns |wi| = 1 +- 1e-2; renormalise.
      wi = safe_normalize(wi, -wo);
      float ft = (1.0f - r) / std::abs(wi.z);
      if (mode == TransportMode::Radiance) ft /= sqr(etap);
      return make_sample(Spectrum(ft), wi, 1.0f - r, BsdfFlags::SpecularTransmission, etap);
    }
    if (multiscatter) {
      const Compensation k = compensation();
      const float p_ms = k.valid ? k.probability(wo.z) : 0.0f;
      if (uc < p_ms) {
        // The compensation lobe: cosine-distributed, through the interface
        // with probability x (uc re-used for that choice).
        const bool cross = uc / p_ms < k.crossing(wo.z);
        Vec3 wi = sample_cosine_hemisphere(u);
        if (!(wi.z > 0.0f)) return {};  // Guard: a tangent direction has no density
        if ((wo.z > 0.0f) == cross) wi.z = -wi.z;
        return make_sample(eval(wo, wi, mode), wi, pdf(wo, wi, mode),
                           cross ? BsdfFlags::GlossyTransmission : BsdfFlags::GlossyReflection,
                           cross ? (wo.z > 0.0f ? eta : 1.0f / eta) : 1.0f);
      }
      // Guard: p_ms < 1 here (uc < 1); the rescaled uc stays below 1.
      if (p_ms > 0.0f) uc = std::min((uc - p_ms) / (1.0f - p_ms), kOneMinusEpsilon);
    }
    const Vec3 m = distribution.sample_m(wo, u, sampling);
    const float dot_o = glm::dot(wo, m);
    if (!(dot_o * wo.z > 0.0f)) return {};  // Guard: a back-facing facet (full-distribution sampling)
    const float r = fresnel_dielectric(dot_o, eta);
    Vec3 wi;
    BsdfFlags flags;
    float etap = 1.0f;
    if (uc < r) {
      wi = reflect(wo, m);
      if (!same_hemisphere(wo, wi)) return {};
      flags = BsdfFlags::GlossyReflection;
    } else {
      if (!refract(wo, m, eta, &etap, &wi)) return {};
      if (!(wo.z * wi.z < 0.0f)) return {};  // refracted to wo's own side: no contribution
      flags = BsdfFlags::GlossyTransmission;
    }
    wi = safe_normalize(wi, -wo);  // Guard: as in the smooth branch
    // f and pdf from the same formulas as eval() and pdf().
    return make_sample(eval(wo, wi, mode), wi, pdf(wo, wi, mode), flags, etap);
  }

 private:
  struct Geometry {
    Vec3 m{0.0f};
    float dot_o = 0.0f, dot_i = 0.0f, eta_o = 1.0f, eta_i = 1.0f;
    float fresnel = 1.0f;  // F at m, symmetric under swapping wo and wi
    bool reflection = true;
  };

  // The (generalised) half vector and the side conditions shared by eval and
  // pdf. False when the pair gets no contribution.
  bool setup(Vec3 wo, Vec3 wi, Geometry* g) const {
    if (index_matched() || smooth()) return false;  // delta lobes: eval = pdf = 0
    if (wo.z == 0.0f || wi.z == 0.0f) return false;  // Guard: tangent plane
    g->reflection = wo.z * wi.z > 0.0f;
    g->eta_o = wo.z > 0.0f ? 1.0f : eta;
    g->eta_i = wi.z > 0.0f ? 1.0f : eta;
    // eta_o wo + eta_i wi is symmetric under the swap (a + b == b + a).
    Vec3 h = g->reflection ? wo + wi : g->eta_o * wo + g->eta_i * wi;
    if (h.z < 0.0f) h = -h;
    // Guard: a zero or horizontal half vector (wi = -wo is excluded since eta != 1).
    if (!(h.z > 0.0f) || !std::isfinite(glm::dot(h, h))) return false;
    g->m = glm::normalize(h);
    g->dot_o = glm::dot(wo, g->m);
    g->dot_i = glm::dot(wi, g->m);
    // Each direction must see the front of m from its own side (Walter et al. 2007).
    if (!(g->dot_o * wo.z > 0.0f) || !(g->dot_i * wi.z > 0.0f)) return false;
    if (g->reflection) {
      // F at (wo.m + wi.m) / 2 (equal in exact arithmetic), so the value is
      // the same bit for bit when wo and wi are swapped.
      g->fresnel = fresnel_dielectric(0.5f * (g->dot_o + g->dot_i), eta);
    } else {
      // F is the same seen from either side of a refraction pair, but from the
      // denser side it is ill-conditioned near the critical angle (d cos_t /
      // d cos_i ~ 1 / cos_t): take it from the direction in the rarer medium,
      // a choice that is itself invariant under the swap.
      g->fresnel = fresnel_dielectric(g->eta_o <= g->eta_i ? g->dot_o : g->dot_i, eta);
    }
    return true;
  }
};

static_assert(Lobe<RoughDielectric>);

}  // namespace odraz
