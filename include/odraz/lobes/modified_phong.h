// odraz/lobes/modified_phong.h: the modified (normalised) Phong reflector of
// Lafortune & Willems (1994), "Using the modified Phong reflectance model for
// physically based rendering".
//
//   f(wo, wi) = rho_d / pi + rho_s (n + 2) / (2 pi) cos^n(alpha)
//   cos(alpha) = dot(wi, mirror(wo)) = wo.z wi.z - (wo.x wi.x + wo.y wi.y)
//
// alpha is the angle between wi and the mirror direction of wo (equivalently
// between wo and the mirror of wi). rho_d + rho_s <= 1 per channel makes it
// energy conserving: the albedo is exactly rho_d + rho_s at normal incidence
// and smaller elsewhere (the lobe is clipped by the horizon and weighted by a
// smaller cosine). It is reciprocal: the expression above is symmetric in wo
// and wi operation by operation, so f(wo, wi) == f(wi, wo) bit for bit.
//
// Sampling: with probability P_s = avg(rho_s) / (avg(rho_d) + avg(rho_s)) a
// cosine-power lobe about mirror(wo), pdf (n + 1) / (2 pi) cos^n(alpha)
// (directions that land below the horizon are rejected: the pdf is that
// density restricted to wo's hemisphere, integrating to less than 1);
// otherwise the cosine-weighted hemisphere.
//
// This header also holds the cosine-power lobe warp shared with the original
// Phong and Lafortune lobes (odraz::cosine_power).
#pragma once

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>

#include "odraz/lobe_params.h"
#include "odraz/bsdf.h"
#include "odraz/frame.h"
#include "odraz/sampling.h"

namespace odraz {

// ---- the cosine-power lobe about an axis -------------------------------------
namespace cosine_power {

// Guard: exponents are taken in [0, kMaxExponent]; NaN or negative counts as
// 0. Beyond 1e9 the lobe is narrower than float directions can resolve.
inline constexpr float kMaxExponent = 1e9f;
inline float sanitize_exponent(float n) { return n > 0.0f ? std::min(n, kMaxExponent) : 0.0f; }

// Density (n + 1) / (2 pi) cos^n(beta) on the cap cos(beta) > 0, per unit
// solid angle. At n = 1e6 and beta = 0 the value is 1.6e5: finite.
inline float pdf(float cos_beta, float n) { return (n + 1.0f) * kInv2Pi * pow_clamped(cos_beta, n); }

// Direction about +z with the density above: cos(beta) = (1 - u)^(1/(n+1)).
// Computed through logarithms so that huge n keeps its tiny sin(beta):
//   l = log(1 - u.x),  cos = exp(l / (n+1)),  sin^2 = -expm1(2 l / (n+1)).
// Guard: u.x < 1 (Pcg32 and samplers never give 1), so l is finite; u.x = 0
// maps to the axis itself.
inline Vec3 sample_local(Vec2 u, float n) {
  const float l = std::log1p(-std::min(u.x, kOneMinusEpsilon)) / (n + 1.0f);
  const float cos_b = std::exp(l);
  const float sin_b = safe_sqrt(-std::expm1(2.0f * l));
  const float phi = 2.0f * kPi * u.y;
  return {sin_b * std::cos(phi), sin_b * std::sin(phi), cos_b};
}

// The same about a unit axis.
inline Vec3 sample(Vec3 axis, Vec2 u, float n) {
  return safe_normalize(Frame::from_normal(axis).to_world(sample_local(u, n)), axis);
}

// Exact directional albedo of the normalised lobe (n + 2) / (2 pi) cos^n
// about a unit axis whose z component is cos_axis (negative: the axis points
// below the horizon), clipped by the horizon:
//   a = (n + 2) / (2 pi) * integral over z > 0 of cos^n(beta) cos(theta_i)
// In lobe coordinates (x = cos beta, azimuth p about the axis), with
// c = cos_axis and s = sin of the axis' polar angle, cos(theta_i) =
// c x + s sqrt(1 - x^2) cos p, and the ring integral over p of its positive
// part is G(x) = 2 pi c x when the ring lies wholly above the horizon
// (c > 0, x >= s), 0 when wholly below (c < 0, x >= s), else
// 2 p0 c x + 2 s sqrt(1 - x^2) sin p0 with cos p0 = -x c / (s sqrt(1 - x^2)).
// With y = (x / s)^(n+1) on the partial rings:
//   a = max(c, 0) (1 - s^(n+2)) + (n + 2) / (2 pi (n + 1)) s^(n+1) int_0^1 G(s y^(1/(n+1))) dy,
// the integral (endpoint singularities only) by tanh-sinh quadrature with 51
// nodes: it agrees with an independent brute-force integration to that
// integration's 1e-6 accuracy for n in [0, 1e6] and all axis angles.
// a = 1 for an axis along the normal, and decreases towards grazing.
inline double clipped_albedo(double cos_axis, double n) {
  const double c = std::clamp(cos_axis, -1.0, 1.0);
  const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
  const double whole = c > 0.0 ? c * (1.0 - std::pow(s, n + 2.0)) : 0.0;
  const double pre = (n + 2.0) / (2.0 * M_PI * (n + 1.0)) * std::pow(s, n + 1.0);
  if (!(pre > 0.0)) return whole;  // the partial rings carry no weight
  auto ring = [&](double x) {
    if (x >= s) return c > 0.0 ? 2.0 * M_PI * c * x : 0.0;
    const double sa = std::sqrt(std::max(0.0, 1.0 - x * x));
    // Guard: sa = 0 needs x = 1 >= s, handled above; s > 0 here since pre > 0.
    const double q = std::clamp(x * c / (sa * s), -1.0, 1.0);
    return 2.0 * std::acos(-q) * c * x + 2.0 * s * sa * std::sqrt(std::max(0.0, 1.0 - q * q));
  };
  constexpr int kLevels = 8;  // step 1/8, t in [-3.125, 3.125]
  const double h = 1.0 / kLevels;
  double sum = 0.0;
  for (int k = -25; k <= 25; ++k) {
    const double t = k * h;
    const double v = 0.5 * M_PI * std::sinh(t);
    const double e = std::exp(-2.0 * std::abs(v));
    // y = (1 + tanh v) / 2 without cancellation on either side.
    const double y = v >= 0.0 ? 1.0 / (1.0 + e) : e / (1.0 + e);
    const double w = 0.25 * M_PI * std::cosh(t) / sqr(std::cosh(v));
    if (!(y > 0.0) || !(w > 0.0)) continue;
    sum += w * ring(s * std::exp(std::log(y) / (n + 1.0)));
  }
  return std::max(0.0, whole + pre * sum * h);
}

// The strategy both Phong variants sample with: with probability ps a
// cosine-power lobe of exponent n about the mirror direction of wo, else the
// cosine-weighted hemisphere on wo's side. *glossy says which was taken; wi
// may fall below the horizon (callers reject it). The matching density is
// mixture_pdf().
inline Vec3 sample_mirror_lobe_or_diffuse(Vec3 wo, float uc, Vec2 u, float ps, float n, bool* glossy) {
  *glossy = uc < ps;
  if (*glossy) {
    const Vec3 mirror = safe_normalize(Vec3(-wo.x, -wo.y, wo.z), Vec3(0.0f, 0.0f, wo.z > 0.0f ? 1.0f : -1.0f));
    return sample(mirror, u, sanitize_exponent(n));
  }
  Vec3 wi = sample_cosine_hemisphere(u);
  if (wo.z < 0.0f) wi.z = -wi.z;
  return wi;
}

// ps pdf_lobe(cos_alpha) + (1 - ps) |cos theta_i| / pi, for wi on wo's side.
inline float mixture_pdf(float cos_alpha, float abs_cos_i, float ps, float n) {
  const float spec = ps > 0.0f ? pdf(cos_alpha, sanitize_exponent(n)) : 0.0f;
  return ps * spec + (1.0f - ps) * cosine_hemisphere_pdf(abs_cos_i);
}

}  // namespace cosine_power

// ---- the lobe ----------------------------------------------------------------
struct ModifiedPhong {
  static constexpr std::string_view name = "modified-phong";

  Spectrum rho_d{0.5f};  // diffuse albedo, per channel in [0, 1]
  Spectrum rho_s{0.3f};  // specular albedo at normal incidence; rho_d + rho_s <= 1
  float n = 20.0f;       // Phong exponent, >= 0 (tested up to 1e6)

  static constexpr std::string_view summary = "the energy-conserving, reciprocal Phong of Lewis 1994; rho_d + rho_s <= 1";
  static ModifiedPhong from_params(ParamReader& p) {
    ModifiedPhong mp;
    mp.rho_d = lobe_params::albedo(p, {"rho_d", 0.5f, 0.0f, 1.0f, "diffuse albedo"});
    mp.rho_s = p.get(param::Colour{"rho_s", 0.3f, 0.0f, 1.0f, "specular albedo at normal incidence"});
    mp.n = p.get(param::Number{"n", 20.0f, 0.0f, 1e7f, "Phong exponent"});
    return mp;
  }

  // Empty when valid, else a message naming the first offending value.
  static std::optional<std::string> validate(Spectrum rho_d, Spectrum rho_s, float n) {
    for (int c = 0; c < 3; ++c) {
      if (!(rho_d[c] >= 0.0f) || !(rho_s[c] >= 0.0f) || !std::isfinite(rho_d[c]) || !std::isfinite(rho_s[c])) {
        return problem(name, "rho_d = %g and rho_s = %g in channel %c must be finite and >= 0", rho_d[c], rho_s[c], "rgb"[c]);
      }
      if (rho_d[c] + rho_s[c] > 1.0f) {
        return problem(name, "rho_d + rho_s = %g exceeds 1 in channel %c (energy gain)", rho_d[c] + rho_s[c], "rgb"[c]);
      }
    }
    if (!(n >= 0.0f) || !std::isfinite(n)) {
      return problem(name, "exponent n = %g must be finite and >= 0", n);
    }
    return std::nullopt;
  }
  std::string check() const { return validate(rho_d, rho_s, n).value_or(std::string()); }

  BsdfFlags flags() const {
    BsdfFlags f = BsdfFlags::None;
    if (!is_black(rho_d)) f |= BsdfFlags::DiffuseReflection;
    if (!is_black(rho_s)) f |= BsdfFlags::GlossyReflection;
    return f;
  }

  // cos(alpha) = dot(wi, mirror(wo)); written so that swapping wo and wi
  // performs the same float operations (products commute exactly), hence
  // reciprocity to the last bit. Unchanged when both z are flipped.
  static float cos_alpha(Vec3 wo, Vec3 wi) { return wo.z * wi.z - (wo.x * wi.x + wo.y * wi.y); }

  Spectrum eval(Vec3 wo, Vec3 wi, TransportMode = TransportMode::Radiance) const {
    if (!same_hemisphere(wo, wi)) return Spectrum(0.0f);
    const float e = cosine_power::sanitize_exponent(n);
    // (n + 2) / (2 pi) cos^n: pow_clamped underflows cleanly to 0 for huge n.
    const float lobe = (e + 2.0f) * kInv2Pi * pow_clamped(cos_alpha(wo, wi), e);
    return rho_d * kInvPi + rho_s * lobe;
  }

  // Probability of sampling the glossy lobe; Guard: 0 when both albedos are 0.
  float specular_probability() const {
    const float d = std::max(average(rho_d), 0.0f), s = std::max(average(rho_s), 0.0f);
    return d + s > 0.0f ? s / (d + s) : 0.0f;
  }

  // Guard: wo in the tangent plane, or a black lobe, gives the empty sample.
  BsdfSample sample(Vec3 wo, float uc, Vec2 u, TransportMode mode = TransportMode::Radiance) const {
    if (wo.z == 0.0f || (is_black(rho_d) && is_black(rho_s))) return {};
    bool glossy = false;
    const Vec3 wi = cosine_power::sample_mirror_lobe_or_diffuse(wo, uc, u, specular_probability(), n, &glossy);
    // Guard: lobe directions below the horizon are rejected (empty sample).
    if (!same_hemisphere(wo, wi)) return {};
    return make_sample(eval(wo, wi, mode), wi, pdf(wo, wi, mode),
                       glossy ? BsdfFlags::GlossyReflection : BsdfFlags::DiffuseReflection);
  }

  float pdf(Vec3 wo, Vec3 wi, TransportMode = TransportMode::Radiance) const {
    if (!same_hemisphere(wo, wi)) return 0.0f;
    return cosine_power::mixture_pdf(cos_alpha(wo, wi), std::abs(wi.z), specular_probability(), n);
  }

  // Exact: rho_d + rho_s a_s(theta_o) with a_s from cosine_power::clipped_albedo
  // (= 1 at normal incidence, decreasing towards grazing: the energy the
  // clipped lobe sends below the horizon is lost, not redistributed).
  Spectrum albedo(Vec3 wo) const {
    const double l2 = double(wo.x) * wo.x + double(wo.y) * wo.y + double(wo.z) * wo.z;
    // Guard: a zero or non-finite direction is treated as normal incidence.
    const double c = l2 > 0.0 && std::isfinite(l2) ? std::abs(wo.z) / std::sqrt(l2) : 1.0;
    const float a = float(cosine_power::clipped_albedo(c, cosine_power::sanitize_exponent(n)));
    return rho_d + rho_s * a;
  }
};

static_assert(Lobe<ModifiedPhong>);
static_assert(HasAnalyticAlbedo<ModifiedPhong>);

}  // namespace odraz
