// odraz/lobes/lambert.h: the ideal diffuse (Lambertian) reflector.
//
//   f(wo, wi) = rho / pi            for wo, wi in the same hemisphere
//   a(wo)     = rho                 (directional albedo, any wo)
//   sampling: cosine-weighted hemisphere, pdf = |cos theta_i| / pi, so every
//   sample's weight is exactly rho.
#pragma once

#include <string>

#include "odraz/lobe_params.h"
#include "odraz/bsdf.h"
#include "odraz/sampling.h"

namespace odraz {

struct Lambert {
  Spectrum rho{0.5f};  // albedo in [0, 1] per channel

  static constexpr std::string_view name = "lambert";
  static constexpr std::string_view summary = "the ideal diffuse reflector, f = rho / pi";
  static Lambert from_params(ParamReader& p) {
    return {lobe_params::albedo(p, {"rho", 0.5f, 0.0f, 1.0f, "albedo"})};
  }

  // Empty when valid, else a message naming the bad parameter.
  std::string check() const {
    return check_unit(name, "rho", rho);
  }

  BsdfFlags flags() const {
    return is_black(rho) ? BsdfFlags::None : BsdfFlags::DiffuseReflection;
  }

  Spectrum eval(Vec3 wo, Vec3 wi, TransportMode = TransportMode::Radiance) const {
    if (!same_hemisphere(wo, wi)) return Spectrum(0.0f);
    return rho * kInvPi;
  }

  // Guard: wo exactly in the tangent plane (cos = 0) gives the empty sample.
  BsdfSample sample(Vec3 wo, float, Vec2 u, TransportMode = TransportMode::Radiance) const {
    if (wo.z == 0.0f || is_black(rho)) return {};
    Vec3 wi = sample_cosine_hemisphere(u);
    if (wo.z < 0.0f) wi.z = -wi.z;
    return make_sample(rho * kInvPi, wi, cosine_hemisphere_pdf(std::abs(wi.z)), BsdfFlags::DiffuseReflection);
  }

  float pdf(Vec3 wo, Vec3 wi, TransportMode = TransportMode::Radiance) const {
    if (!same_hemisphere(wo, wi)) return 0.0f;
    return cosine_hemisphere_pdf(std::abs(wi.z));
  }

  Spectrum albedo(Vec3) const { return rho; }
};

}  // namespace odraz
