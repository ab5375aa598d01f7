// odraz/lobes/dielectric.h: a smooth dielectric interface (glass, water):
// delta reflection plus delta refraction.
//
//   eta = eta_inside / eta_outside, the outside being z > 0.
//   F = fresnel_dielectric(cos theta_o, eta)  (exact, unpolarised; 1 under TIR)
//   reflection: wi = (-wo.x, -wo.y, wo.z), coefficient F * tint_r
//   refraction (Snell, eta_o sin theta_o = eta_i sin theta_i): wi on the other
//     side, coefficient (1 - F) * tint_t / etap^2 in radiance transport and
//     (1 - F) * tint_t in importance transport, where etap = eta(wi side) /
//     eta(wo side) is the relative IOR along the refraction (sample.eta).
//   sampling: reflection with probability F, refraction with 1 - F (uc), so
//     the weight is tint_r, or tint_t (/ etap^2 in radiance mode).
//   a(wo) = F tint_r + (1 - F) tint_t (importance transport: 1 when lossless).
// Index-matched interfaces (|eta - 1| <= kIndexMatchTolerance) pass light
// straight through: wi = -wo, F = 0, weight tint_t.
#pragma once

#include <cmath>
#include <string>
#include <string_view>

#include "odraz/lobe_params.h"
#include "odraz/bsdf.h"
#include "odraz/fresnel.h"
#include "odraz/lobes/mirror.h"

namespace odraz {

struct Dielectric {
  static constexpr std::string_view name = "dielectric";

  // |eta - 1| at or below this counts as index-matched. 2e-6 (about 17 float
  // ulps of 1) so that both float(1 + 1e-6) and float(1 - 1e-6) = 1 - 1.013e-6
  // are matched. Such an interface reflects F(0) = ((eta-1)/(eta+1))^2 <= 1e-12,
  // bends rays by about |eta - 1| tan(theta) (< 1e-4 rad up to 88.8 degrees)
  // and reflects strongly only within 0.12 degrees of grazing (where its
  // critical angle lies), so treating it as absent changes almost nothing.
  static constexpr float kIndexMatchTolerance = 2e-6f;

  float eta = 1.5f;         // eta_inside / eta_outside
  Spectrum tint_r{1.0f};    // reflection tint, per channel in [0, 1]
  Spectrum tint_t{1.0f};    // transmission tint, per channel in [0, 1]

  static constexpr std::string_view summary = "a smooth dielectric interface: Fresnel reflection and Snell refraction";
  static Dielectric from_params(ParamReader& p) {
    Dielectric d;
    d.eta = p.get(param::Number{"eta", 1.5f, 1e-3f, 1e3f, "relative IOR, inside over outside"});
    d.tint_r = p.get(param::Colour{"tint_r", 1.0f, 0.0f, 1.0f, "reflection tint"});
    d.tint_t = p.get(param::Colour{"tint_t", 1.0f, 0.0f, 1.0f, "transmission tint"});
    return d;
  }

  // Empty when valid, else a message naming the bad parameter.
  std::string check() const {
    return first_problem(check_positive(name, "eta", eta), check_unit(name, "tint_r", tint_r),
                         check_unit(name, "tint_t", tint_t));
  }

  // Guard: a non-positive or non-finite eta (invalid, see check()) behaves as
  // index-matched, like fresnel_dielectric does.
  static bool index_matched(float eta) {
    return !(eta > 0.0f) || !std::isfinite(eta) || std::abs(eta - 1.0f) <= kIndexMatchTolerance;
  }
  bool index_matched() const { return index_matched(eta); }

  // Critical angle (radians) for total internal reflection, seen from the
  // denser side: sin theta_c = 1 / max(eta, 1/eta). pi/2 when index-matched
  // (no TIR). critical_cos = cos theta_c.
  static float critical_angle(float eta) {
    if (index_matched(eta)) return kPiOver2;
    return std::asin(std::min(eta, 1.0f / eta));
  }
  static float critical_cos(float eta) {
    if (index_matched(eta)) return 0.0f;
    const float s = std::min(eta, 1.0f / eta);
    return safe_sqrt(1.0f - s * s);
  }

  // F for light leaving along wo (cos_o = wo.z, either side). 0 when
  // index-matched.
  float reflectance(float cos_o) const { return index_matched() ? 0.0f : fresnel_dielectric(cos_o, eta); }

  BsdfFlags flags() const {
    BsdfFlags f = BsdfFlags::None;
    if (!index_matched() && !is_black(tint_r)) f |= BsdfFlags::SpecularReflection;
    if (!is_black(tint_t)) f |= BsdfFlags::SpecularTransmission;
    return f;
  }

  Spectrum eval(Vec3, Vec3, TransportMode = TransportMode::Radiance) const { return Spectrum(0.0f); }
  float pdf(Vec3, Vec3, TransportMode = TransportMode::Radiance) const { return 0.0f; }

  // Guard: a degenerate wo or one in the tangent plane (cos = 0) gives the
  // empty sample; so does a refracted direction whose cosine is so small that
  // coefficient / |cos| overflows (make_sample). Guard: uc outside [0, 1)
  // picks a component whose probability may be 0; that sample is empty.
  BsdfSample sample(Vec3 wo, float uc, Vec2, TransportMode mode = TransportMode::Radiance) const {
    Vec3 w;
    if (!detail::unit_direction(wo, &w) || w.z == 0.0f) return {};
    if (index_matched()) {
      const Vec3 wi = -w;
      return make_sample(tint_t / std::abs(wi.z), wi, 1.0f, BsdfFlags::SpecularTransmission, 1.0f);
    }
    const float F = fresnel_dielectric(w.z, eta);
    const float T = 1.0f - F;
    if (uc < F) {
      const Vec3 wi = detail::reflect_local(w);
      return make_sample(F * tint_r / std::abs(wi.z), wi, F, BsdfFlags::SpecularReflection);
    }
    if (!(T > 0.0f)) return {};
    // wt = -wo / etap + (cos_o / etap - cos_t) n, with n and etap flipped when
    // wo is inside (odraz::refract).
    float etap = 1.0f;
    Vec3 wi;
    // Guard: refract() and fresnel_dielectric() test TIR with the same
    // arithmetic; should they ever disagree, the sample is empty.
    if (!refract(w, Vec3(0.0f, 0.0f, 1.0f), eta, &etap, &wi)) return {};
    Spectrum ft = T * tint_t / std::abs(wi.z);
    if (mode == TransportMode::Radiance) ft /= etap * etap;
    return make_sample(ft, wi, T, BsdfFlags::SpecularTransmission, etap);
  }

  // Directional albedo in importance transport (the energy measure,
  // odraz/albedo.h): F tint_r + (1 - F) tint_t, = 1 for the lossless default.
  // Guard: a degenerate wo gives 0.
  Spectrum albedo(Vec3 wo) const {
    Vec3 w;
    if (!detail::unit_direction(wo, &w)) return Spectrum(0.0f);
    if (index_matched()) return tint_t;
    const float F = fresnel_dielectric(w.z, eta);
    return F * tint_r + (1.0f - F) * tint_t;
  }
};

static_assert(Lobe<Dielectric>);
static_assert(HasAnalyticAlbedo<Dielectric>);

}  // namespace odraz
