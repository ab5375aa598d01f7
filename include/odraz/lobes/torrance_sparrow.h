// odraz/lobes/torrance_sparrow.h: the microfacet reflection lobe of
// Torrance & Sparrow (1967) in the form of Cook & Torrance (1982) and
// Walter et al. (2007); also known as "cook-torrance".
//
//   f(wo, wi) = tint F(wo.h) G(wo, wi, h) D(h) / (4 |cos theta_o| |cos theta_i|),
//   h = normalize(wo + wi),  reflection only (wo, wi on the same side;
//   mirror symmetric below the surface).
//   pdf(wo, wi) = p_m(h) / (4 |wo.h|)   (Jacobian of the reflection h -> wi)
//   p_m = D(m) cos(theta_m)      (full distribution)
//       = G1(wo) |wo.m| D(m) / |cos theta_o|  (visible normals: pdf = G1(wo) D(h) / (4 |cos theta_o|))
//
// For a smooth surface (both alphas below kSmoothAlpha) the lobe is the mirror
// delta: f = tint F(cos theta_o) delta(wi - mirror(wo)) / |cos theta_i|.
//
// multiscatter (Kulla & Conty 2017, odraz/microfacet_albedo.h): adds the
// energy of light that scatters more than once among the facets,
//   f += tint F_ms (1 - E(mu_o)) (1 - E(mu_i)) / (pi (1 - E_avg)),
//   F_ms = F_avg^2 E_avg / (1 - F_avg (1 - E_avg)),  F_avg = 2 integral F mu dmu,
// with E, E_avg the tabulated F = 1 albedos of this distribution and masking
// at alpha = sqrt(ax ay). With F = 1 the albedo is then 1 up to the table's
// error. Sampled as a mixture: the compensation lobe's share of the white
// albedo, p_ms = 1 - E(mu_o), by cosine sampling, the rest as above;
//   pdf = (1 - p_ms) pdf_ss + p_ms |cos theta_i| / pi.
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

struct TorranceSparrow {
  static constexpr std::string_view name = "torrance-sparrow";
  static constexpr std::string_view alias = "cook-torrance";

  MicrofacetDistribution distribution = MicrofacetDistribution::ggx(0.25f);
  Fresnel fresnel = Fresnel::one();  // None, Dielectric, Conductor or Schlick
  Spectrum tint{1.0f};               // specular colour, per channel in [0, 1]
  MaskingKind masking = MaskingKind::SmithHeightCorrelated;
  MicrofacetSampling sampling = MicrofacetSampling::VisibleNormals;
  bool multiscatter = false;  // Kulla-Conty energy compensation (see above)

  static constexpr std::string_view summary = "the microfacet reflection model (Cook-Torrance 1982, Walter et al. 2007)";
  static TorranceSparrow from_params(ParamReader& p) {
    TorranceSparrow ts;
    ts.distribution = lobe_params::distribution(p, 0.25f);
    ts.fresnel = lobe_params::fresnel(p, "dielectric");
    ts.tint = p.get(param::Colour{"tint", 1.0f, 0.0f, 1.0f, "specular colour"});
    ts.masking = lobe_params::masking(p, true);
    ts.sampling = lobe_params::sampling(p);
    ts.multiscatter = p.get(param::Switch{"multiscatter", false, "Kulla-Conty multiple-scattering energy"});
    return ts;
  }

  // Empty when valid, else a message naming the parameter.
  std::string check() const {
    return first_problem(distribution.check(name), check_unit(name, "tint", tint), fresnel.check(name));
  }

  bool smooth() const { return distribution.effectively_smooth(); }

  BsdfFlags flags() const {
    if (is_black(tint)) return BsdfFlags::None;
    return smooth() ? BsdfFlags::SpecularReflection : BsdfFlags::GlossyReflection;
  }

  Spectrum eval(Vec3 wo, Vec3 wi, TransportMode = TransportMode::Radiance) const {
    if (smooth() || !same_hemisphere(wo, wi)) return Spectrum(0.0f);
    // Mirror symmetry: evaluate both directions in the upper hemisphere.
    mirror_to_upper_side(wo, wi);  // two-sided (math.h)
    const Spectrum f = single_scatter_eval(wo, wi);
    return multiscatter ? f + multiscatter_eval(wo.z, wi.z) : f;
  }

  float pdf(Vec3 wo, Vec3 wi, TransportMode = TransportMode::Radiance) const {
    if (smooth() || !same_hemisphere(wo, wi)) return 0.0f;
    mirror_to_upper_side(wo, wi);  // two-sided (math.h)
    const float p = single_scatter_pdf(wo, wi);
    if (!multiscatter) return p;
    const float p_ms = multiscatter_probability(wo.z);
    return (1.0f - p_ms) * p + p_ms * cosine_hemisphere_pdf(wi.z);
  }

  // The single-scattering lobe f_ss for wo, wi in the upper hemisphere.
  Spectrum single_scatter_eval(Vec3 wo, Vec3 wi) const {
    // Guard: wo + wi = 0 cannot happen for two upper directions, but a
    // denormal pair can round to a zero sum.
    const Vec3 sum = wo + wi;
    if (!(glm::dot(sum, sum) > 0.0f)) return Spectrum(0.0f);
    const Vec3 h = glm::normalize(sum);
    const float d = distribution.D(h);
    if (d == 0.0f) return Spectrum(0.0f);
    const float g = distribution.G(wo, wi, h, masking);
    // Symmetric in wo and wi bit for bit: wo.h = wi.h in exact arithmetic,
    // and a + b == b + a in floating point.
    const float cos_h = 0.5f * (glm::dot(wo, h) + glm::dot(wi, h));
    const Spectrum f = tint * fresnel.eval(cos_h) * (g * d / (4.0f * wo.z * wi.z));
    // Guard: cos theta ~ 1e-20 on both sides may overflow the quotient.
    return is_valid_radiance(f) ? f : Spectrum(0.0f);
  }

  // The density of the single-scattering sampler, wo and wi upper.
  float single_scatter_pdf(Vec3 wo, Vec3 wi) const {
    const Vec3 sum = wo + wi;
    if (!(glm::dot(sum, sum) > 0.0f)) return 0.0f;  // Guard: as in single_scatter_eval
    const Vec3 h = glm::normalize(sum);
    float p;
    if (sampling == MicrofacetSampling::VisibleNormals) {
      // G1(wo) |wo.h| D(h) / cos_o / (4 |wo.h|) = D(h) / (4 A(wo)), A = cos_o (1 + Lambda(wo)).
      const float a = distribution.projected_area(wo);
      if (!(a > 0.0f)) return 0.0f;  // Guard: wo = 0 vector
      p = distribution.D(h) / (4.0f * a);
    } else {
      const float c = glm::dot(wo, h);
      if (!(c > 0.0f)) return 0.0f;  // Guard: tangent plane
      p = distribution.D(h) * h.z / (4.0f * c);
    }
    return std::isfinite(p) ? p : 0.0f;
  }

  // The compensation lobe alone (zero unless multiscatter), for the
  // upper-hemisphere cosines mu_o, mu_i. Symmetric in them bit for bit.
  Spectrum multiscatter_eval(float mu_o, float mu_i) const {
    if (!multiscatter || smooth()) return Spectrum(0.0f);
    const MicrofacetAlbedoTable& t = MicrofacetAlbedoTable::get(distribution.type, masking);
    const float alpha = effective_alpha();
    const float w = t.f_ms(mu_o, mu_i, alpha);
    if (!(w > 0.0f)) return Spectrum(0.0f);
    const Spectrum f = tint * multiscatter_fresnel(fresnel_average(fresnel), t.E_avg(alpha)) * w;
    return is_valid_radiance(f) ? f : Spectrum(0.0f);
  }

  // The roughness the (isotropic) albedo tables are read at: sqrt(ax ay).
  float effective_alpha() const { return std::sqrt(distribution.ax() * distribution.ay()); }

  // The probability sample() picks the compensation lobe: 1 - E(mu_o), the
  // share of the white albedo it carries (0 without multiscatter).
  float multiscatter_probability(float mu_o) const {
    if (!multiscatter || smooth()) return 0.0f;
    const float e = MicrofacetAlbedoTable::get(distribution.type, masking).E(mu_o, effective_alpha());
    return std::clamp(1.0f - e, 0.0f, 1.0f);
  }

  BsdfSample sample(Vec3 wo, float uc, Vec2 u, TransportMode mode = TransportMode::Radiance) const {
    // Guard: wo in the tangent plane has no hemisphere.
    if (wo.z == 0.0f || is_black(tint)) return {};
    const bool below = wo.z < 0.0f;
    Vec3 w = wo;
    if (below) w.z = -w.z;
    if (smooth()) {
      // Mirror delta: weight = tint F(cos theta_o).
      const Vec3 wi(-wo.x, -wo.y, wo.z);
      const Spectrum f = tint * fresnel.eval(w.z) / std::abs(wi.z);
      return make_sample(f, wi, 1.0f, BsdfFlags::SpecularReflection);
    }
    if (multiscatter && uc < multiscatter_probability(w.z)) {
      // The compensation lobe: cosine-weighted about the normal, on wo's side.
      Vec3 wi = sample_cosine_hemisphere(u);
      if (!(wi.z > 0.0f)) return {};  // Guard: a tangent direction has no density
      if (below) wi.z = -wi.z;
      return make_sample(eval(wo, wi, mode), wi, pdf(wo, wi, mode), BsdfFlags::GlossyReflection);
    }
    const Vec3 m = distribution.sample_m(w, u, sampling);
    // Guard: the sampled facet must face w, else the reflection is meaningless.
    if (!(glm::dot(w, m) > 0.0f)) return {};
    Vec3 wi = reflect(w, m);
    if (!(wi.z > 0.0f)) return {};  // reflected below the horizon: no contribution
    if (below) wi.z = -wi.z;
    // f and pdf from the same formulas as eval() and pdf() (h recomputed from
    // wo + wi), so weight, eval and pdf agree to rounding.
    return make_sample(eval(wo, wi, mode), wi, pdf(wo, wi, mode), BsdfFlags::GlossyReflection);
  }
};

static_assert(Lobe<TorranceSparrow>);

}  // namespace odraz
