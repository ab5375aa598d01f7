// odraz/lobes/layered.h: a top layer over a base by albedo scaling, the
// layering of the KHR material extensions (KHR_materials_sheen's "albedo-
// scaling technique", after Conty Estevez & Kulla 2017; KHR_materials_
// clearcoat's coat over the material):
//
//   f(wo, wi) = f_top(wo, wi) + s(wo, wi) f_base(wo, wi),
//   s(wo, wi) = min(1 - E_top(|cos_o|), 1 - E_top(|cos_i|)),
//
// E_top the top layer's directional albedo (its weight and colour included:
// clearcoat x E_coat, max3(sheenColor) x E_sheen). s is symmetric, so the
// sum is reciprocal when both layers are; and s <= 1 - E_top(cos_o), so
//   a(wo) <= E_top(wo) + (1 - E_top(wo)) a_base(wo) <= 1
// whenever a_base <= 1 (exactly so where E_top is exact; a tabulated E_top
// adds its table error). The min form is the symmetric one of the sheen
// specification; its 1 - E_top(cos_o) simplification is not reciprocal.
//
// Top is a Lobe with `float layer_albedo(float mu) const` (E_top in [0, 1]
// for mu = |cos theta|); Base is any Lobe. Sampling: the top with
// probability P_top = E_o / (E_o + (1 - E_o) Y(a_base(wo))) (Y = luminance;
// a_base the base's analytic albedo, else 1), else the base;
//   pdf = P_top pdf_top + (1 - P_top) pdf_base   (one-sample MIS, balance).
// A delta sample of either layer carries only its own layer's value.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>

#include "odraz/bsdf.h"

namespace odraz {

// s(wo, wi) from the top layer's albedo at the two cosines. Guard: albedos
// outside [0, 1] or NaN are clamped (NaN reads as 0), so s is in [0, 1].
inline float albedo_scaling(float e_o, float e_i) {
  const float a = e_o > 0.0f ? std::min(e_o, 1.0f) : 0.0f;
  const float b = e_i > 0.0f ? std::min(e_i, 1.0f) : 0.0f;
  return std::min(1.0f - a, 1.0f - b);
}

template <class Top>
concept LayerTop = Lobe<Top> && requires(const Top& t, float mu) {
  { t.layer_albedo(mu) } -> std::same_as<float>;
};

template <LayerTop Top, Lobe Base>
struct Layered {
  Top top;
  Base base;

  // Named after its top; its parameters are the top's and the base's.
  static constexpr std::string_view name = Top::name;
  static constexpr std::string_view summary = Top::summary;
  static Layered from_params(ParamReader& p) { return {Top::from_params(p), Base::from_params(p)}; }

  std::string check() const {
    if (std::string e = top.check(); !e.empty()) return e;
    return base.check();
  }

  BsdfFlags flags() const { return top.flags() | base.flags(); }

  float scaling(Vec3 wo, Vec3 wi) const {
    return albedo_scaling(top.layer_albedo(std::abs(wo.z)), top.layer_albedo(std::abs(wi.z)));
  }

  Spectrum eval(Vec3 wo, Vec3 wi, TransportMode mode = TransportMode::Radiance) const {
    const Spectrum f = top.eval(wo, wi, mode) + scaling(wo, wi) * base.eval(wo, wi, mode);
    return is_valid_radiance(f) ? f : Spectrum(0.0f);
  }

  // P_top for wo. Guard: both layers black gives 0 (the base is sampled).
  float top_probability(Vec3 wo) const {
    if (top.flags() == BsdfFlags::None) return 0.0f;
    if (base.flags() == BsdfFlags::None) return 1.0f;
    const float e = std::clamp(top.layer_albedo(std::abs(wo.z)), 0.0f, 1.0f);
    float b = 1.0f;
    if constexpr (HasAnalyticAlbedo<Base>) b = std::max(luminance(base.albedo(wo)), 0.0f);
    const float total = e + (1.0f - e) * b;
    return total > 0.0f && std::isfinite(total) ? std::clamp(e / total, 0.0f, 1.0f) : 0.0f;
  }

  float pdf(Vec3 wo, Vec3 wi, TransportMode mode = TransportMode::Radiance) const {
    const float p = top_probability(wo);
    const float d = p * top.pdf(wo, wi, mode) + (1.0f - p) * base.pdf(wo, wi, mode);
    return std::isfinite(d) ? d : 0.0f;
  }

  BsdfSample sample(Vec3 wo, float uc, Vec2 u, TransportMode mode = TransportMode::Radiance) const {
    const float p = top_probability(wo);
    const bool pick_top = uc < p;
    // Guard: the remapped uc stays in [0, 1) (p = 0 or 1 never divides by 0).
    const float uc2 = pick_top ? std::min(uc / p, kOneMinusEpsilon)
                               : std::min((uc - p) / std::max(1.0f - p, 1e-30f), kOneMinusEpsilon);
    const BsdfSample s = pick_top ? top.sample(wo, uc2, u, mode) : base.sample(wo, uc2, u, mode);
    if (!s.valid()) return {};
    if (s.is_delta()) {
      const Spectrum f = pick_top ? s.f : scaling(wo, s.wi) * s.f;
      return make_sample(f, s.wi, (pick_top ? p : 1.0f - p) * s.pdf, s.flags, s.eta);
    }
    return make_sample(eval(wo, s.wi, mode), s.wi, pdf(wo, s.wi, mode), s.flags, s.eta);
  }
};

}  // namespace odraz
