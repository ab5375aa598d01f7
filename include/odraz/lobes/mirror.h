// odraz/lobes/mirror.h: the ideal specular reflector (a delta BRDF).
//
//   w_r = 2 (wo . n) n - wo = (-wo.x, -wo.y, wo.z)      (local frame)
//   f(wo, wi) = R(theta_o) delta(wi - w_r) / |cos theta_i|
//   R(theta)  = fresnel.eval(|cos theta|) * reflectance  (per channel)
//   a(wo)     = R(theta_o)
//   eval = pdf = 0 (a delta); sample: wi = w_r, pdf = 1, f = R / |cos|,
//   weight = R.
// Fresnel::one() with reflectance = rho is the constant-R mirror (the
// default is a perfect mirror, R = 1).
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "odraz/lobe_params.h"
#include "odraz/bsdf.h"
#include "odraz/fresnel.h"

namespace odraz {

namespace detail {

// Unit vector along w. A w that is unit to within rounding (|w|^2 within
// 1e-4 of 1) is passed through bit for bit, so that mirror directions are
// exact. Guard: otherwise w may be denormal (|w|^2 underflows to 0), far from
// unit, zero or non-finite; it is rescaled by its largest component before
// normalising, and false is returned for a zero or non-finite w.
inline bool unit_direction(Vec3 w, Vec3* out) {
  const float l2 = glm::dot(w, w);
  if (std::abs(l2 - 1.0f) <= 1e-4f) {
    *out = w;
    return true;
  }
  const float m = std::max({std::abs(w.x), std::abs(w.y), std::abs(w.z)});
  if (!(m > 0.0f) || !std::isfinite(m)) return false;
  const Vec3 v = w / m;
  *out = v / std::sqrt(glm::dot(v, v));
  return true;
}

// Mirror direction of a unit wo about the local normal z.
inline Vec3 reflect_local(Vec3 wo) { return {-wo.x, -wo.y, wo.z}; }

}  // namespace detail

struct Mirror {
  static constexpr std::string_view name = "mirror";

  Fresnel fresnel = Fresnel::one();  // angular reflectance
  Spectrum reflectance{1.0f};        // multiplied in, per channel in [0, 1]

  static constexpr std::string_view summary = "the ideal specular reflector, weighted by a Fresnel term";
  static Mirror from_params(ParamReader& p) {
    Mirror m;
    m.fresnel = lobe_params::fresnel(p, "none");
    m.reflectance = p.get(param::Colour{"reflectance", 1.0f, 0.0f, 1.0f, "multiplied in"});
    return m;
  }

  // The constant-R mirror.
  static Mirror constant(Spectrum r) { return {Fresnel::one(), r}; }

  // Empty when valid, else a message naming the bad parameter.
  std::string check() const {
    return first_problem(check_unit(name, "reflectance", reflectance), fresnel.check(name));
  }

  BsdfFlags flags() const { return is_black(reflectance) ? BsdfFlags::None : BsdfFlags::SpecularReflection; }

  // R(theta) = F(|cos theta|) * reflectance. |cos| keeps the lobe symmetric
  // under flipping both directions below the surface (so a dielectric
  // Fresnel is always seen from the z > 0 side: eta is eta_t / eta_i from
  // the outside). Guard: negative channels (invalid parameters) clamp to 0.
  Spectrum reflectance_at(float cos_o) const {
    return glm::max(fresnel.eval(std::abs(cos_o)) * reflectance, Spectrum(0.0f));
  }

  Spectrum eval(Vec3, Vec3, TransportMode = TransportMode::Radiance) const { return Spectrum(0.0f); }
  float pdf(Vec3, Vec3, TransportMode = TransportMode::Radiance) const { return 0.0f; }

  // Guard: wo in the tangent plane (cos = 0) or degenerate gives the empty
  // sample; so does a cos so small that R / |cos| overflows (make_sample).
  BsdfSample sample(Vec3 wo, float, Vec2, TransportMode = TransportMode::Radiance) const {
    Vec3 w;
    if (!detail::unit_direction(wo, &w) || w.z == 0.0f || is_black(reflectance)) return {};
    const Vec3 wi = detail::reflect_local(w);
    return make_sample(reflectance_at(w.z) / std::abs(wi.z), wi, 1.0f, BsdfFlags::SpecularReflection);
  }

  // Guard: a degenerate wo gives 0.
  Spectrum albedo(Vec3 wo) const {
    Vec3 w;
    if (!detail::unit_direction(wo, &w)) return Spectrum(0.0f);
    return reflectance_at(w.z);
  }
};

static_assert(Lobe<Mirror>);
static_assert(HasAnalyticAlbedo<Mirror>);

}  // namespace odraz
