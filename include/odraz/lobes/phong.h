// odraz/lobes/phong.h: the original Phong (1975) reflection model written as
// a BRDF. Kept as a counter-example: it is neither reciprocal nor energy
// conserving, and flags itself BsdfFlags::NonPhysical.
//
// Phong's shading rule, per light of direction wi (towards the light) seen
// from wo (towards the viewer), is  L = (kd cos(theta_i) + ks cos^n(alpha)) E,
// alpha the angle between the viewer and the mirror image of the light. As a
// BRDF (L = f E cos(theta_i)) that is
//
//   f(wo, wi) = kd + ks cos^n(alpha) / cos(theta_i),   cos(theta_i) = |wi.z|
//   cos(alpha) = dot(wi, mirror(wo)) = wo.z wi.z - (wo.x wi.x + wo.y wi.y)
//
// "Incident" is wi, the light direction: the division by ITS cosine is what
// breaks reciprocity (f(wo, wi) / f(wi, wo) = cos(theta_o) / cos(theta_i) for
// the specular part). kd and ks are the coefficients of the original shading
// equation, so the diffuse albedo is pi kd (kd = 1/pi is a white Lambertian).
//
// Transport mode: in TransportMode::Radiance (camera paths) wi is the light
// side, as above. In TransportMode::Importance (light paths) the renderer's wo
// is the light side, and a non-reciprocal lobe must be evaluated as its
// adjoint f*(wo, wi) = f(wi, wo): the specular term then divides by
// cos(theta_o). Estimating the albedo in importance mode (odraz/albedo.h) thus
// measures the energy reflected for light arriving from wo, which grows like
// 1 / cos(theta_o) at grazing: the model's energy gain.
//
// Guard: the 1/cos is evaluated as 1 / max(cos, kMinCos) with kMinCos = 1e-4
// (theta = 89.9943 deg), so f stays finite (<= ks 1e4) at the horizon. This
// caps the model's grazing blow-up, it does not remove it.
//
// Sampling: with probability P_s = w_s / (w_s + w_d), w_s = avg(ks) 2 pi / (n+1)
// and w_d = avg(kd) pi (the two terms' radiance-mode albedos at normal
// incidence), the cosine-power lobe about mirror(wo) (pdf (n+1)/(2 pi) cos^n,
// rejected below the horizon); otherwise the cosine-weighted hemisphere.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "odraz/lobe_params.h"
#include "odraz/lobes/modified_phong.h"  // odraz::cosine_power

namespace odraz {

struct Phong {
  static constexpr std::string_view name = "phong";
  static constexpr float kMinCos = 1e-4f;  // clamp of the 1/cos(theta) factor

  Spectrum kd{0.5f / kPi};  // diffuse coefficient (BRDF value; albedo pi kd)
  Spectrum ks{0.3f};        // specular coefficient of the shading equation
  float n = 20.0f;          // Phong exponent, >= 0

  static constexpr std::string_view summary = "the original Phong model (non-physical: neither reciprocal nor energy-conserving)";
  static Phong from_params(ParamReader& p) {
    Phong ph;
    ph.kd = p.get(param::Colour{"kd", 0.5f / kPi, 0.0f, 1e3f, "diffuse coefficient (BRDF value; albedo pi kd)"});
    ph.ks = p.get(param::Colour{"ks", 0.3f, 0.0f, 1e3f, "specular coefficient"});
    ph.n = p.get(param::Number{"n", 20.0f, 0.0f, 1e7f, "Phong exponent"});
    return ph;
  }

  // Ranges only: the model has no energy bound to enforce (see above).
  static std::optional<std::string> validate(Spectrum kd, Spectrum ks, float n) {
    for (int c = 0; c < 3; ++c)
      if (!(kd[c] >= 0.0f) || !(ks[c] >= 0.0f) || !std::isfinite(kd[c]) || !std::isfinite(ks[c]))
        return problem(name, "kd and ks must be finite and >= 0 in every channel");
    if (!(n >= 0.0f) || !std::isfinite(n)) return problem(name, "exponent n = %g must be finite and >= 0", double(n));
    return std::nullopt;
  }
  std::string check() const { return validate(kd, ks, n).value_or(std::string()); }

  BsdfFlags flags() const {
    BsdfFlags f = BsdfFlags::None;
    if (!is_black(kd)) f |= BsdfFlags::DiffuseReflection;
    if (!is_black(ks)) f |= BsdfFlags::GlossyReflection;
    return f == BsdfFlags::None ? f : f | BsdfFlags::NonPhysical;
  }

  Spectrum eval(Vec3 wo, Vec3 wi, TransportMode mode = TransportMode::Radiance) const {
    if (!same_hemisphere(wo, wi)) return Spectrum(0.0f);
    const float e = cosine_power::sanitize_exponent(n);
    // The light side: wi for camera paths, wo (adjoint) for light paths.
    const float cos_light = std::abs(mode == TransportMode::Radiance ? wi.z : wo.z);
    // Guard: 1/cos clamped at kMinCos (see the header comment).
    const float spec = pow_clamped(ModifiedPhong::cos_alpha(wo, wi), e) / std::max(cos_light, kMinCos);
    return kd + ks * spec;
  }

  float specular_probability() const {
    const float e = cosine_power::sanitize_exponent(n);
    const float wd = std::max(average(kd), 0.0f) * kPi;
    const float ws = std::max(average(ks), 0.0f) * (2.0f * kPi / (e + 1.0f));
    // Guard: 0 when both terms are black.
    return wd + ws > 0.0f ? ws / (wd + ws) : 0.0f;
  }

  // Guard: wo in the tangent plane, or a black lobe, gives the empty sample.
  BsdfSample sample(Vec3 wo, float uc, Vec2 u, TransportMode mode = TransportMode::Radiance) const {
    if (wo.z == 0.0f || (is_black(kd) && is_black(ks))) return {};
    bool glossy = false;
    const Vec3 wi = cosine_power::sample_mirror_lobe_or_diffuse(wo, uc, u, specular_probability(), n, &glossy);
    // Guard: lobe directions below the horizon are rejected (empty sample).
    if (!same_hemisphere(wo, wi)) return {};
    const BsdfFlags component = glossy ? BsdfFlags::GlossyReflection : BsdfFlags::DiffuseReflection;
    return make_sample(eval(wo, wi, mode), wi, pdf(wo, wi, mode), component | BsdfFlags::NonPhysical);
  }

  float pdf(Vec3 wo, Vec3 wi, TransportMode = TransportMode::Radiance) const {
    if (!same_hemisphere(wo, wi)) return 0.0f;
    return cosine_power::mixture_pdf(ModifiedPhong::cos_alpha(wo, wi), std::abs(wi.z), specular_probability(), n);
  }
};

static_assert(Lobe<Phong>);

}  // namespace odraz
