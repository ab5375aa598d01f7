// odraz/lobes/coated_diffuse.h: a Lambertian base of albedo rho under a
// smooth dielectric coat of relative index eta (plastic, varnished wood,
// glazed ceramics). Reflection only; the coat is seen from the outside.
//
//   F(mu)  = fresnel_dielectric(mu, eta)           (exact, unpolarised)
//   F_avg  = 2 integral_0^1 F(mu) mu dmu            (closed form below)
//   f(wo, wi) = F(cos_o) delta(wi - mirror(wo)) / |cos_i|          (the coat)
//             + rho/pi (1 - F(cos_o)) (1 - F(cos_i)) / D           (the base)
//   D = 1 - F_avg                                  (Kelemen2001, the default)
//   D = eta^2 (1 - rho) + rho (1 - F_avg)          (InterReflection)
//
// Base albedo: integral (1 - F(mu_i)) mu_i dwi / pi = 1 - F_avg, so
//   a_base(wo) = (1 - F(cos_o)) rho_eff,  rho_eff = rho (1 - F_avg) / D,
//   a(wo) = F(cos_o) + (1 - F(cos_o)) rho_eff.
// Kelemen2001 (Kelemen & Szirmay-Kalos 2001): rho_eff = rho, so for rho = 1
// a(wo) = 1 at every angle (white furnace) and a(wo) <= 1 for rho <= 1.
// InterReflection: light under the coat bounces between base and coat, the
// coat reflecting back F_int = 1 - (1 - F_avg) / eta^2 of the diffuse
// radiance (the hemispherical internal reflectance, exact identity from
// Snell's law: mu dmu = eta^2 mu_t dmu_t), and leaves with the radiance
// factor 1 / eta^2: rho_eff = rho (1 - F_int) / (1 - rho F_int), the sum of
// the geometric series. It equals Kelemen2001 at rho = 1 and at rho = 0, and
// is darker (more saturated) in between, like a real varnished surface.
// Both forms are symmetric in wo and wi (reciprocal).
//
// Sampling: the coat's delta with probability
//   P_s = F(cos_o) / (F(cos_o) + (1 - F(cos_o)) Y(rho_eff))   (Y = luminance)
// i.e. in proportion to each part's luminance albedo, else the base by the
// cosine-weighted hemisphere: pdf(wo, wi) = (1 - P_s) |cos_i| / pi.
#pragma once

#include <cmath>
#include <sstream>
#include <string>
#include <string_view>

#include "odraz/lobe_params.h"
#include "odraz/bsdf.h"
#include "odraz/fresnel.h"
#include "odraz/lobes/dielectric.h"
#include "odraz/lobes/mirror.h"
#include "odraz/sampling.h"

namespace odraz {

// The cosine-weighted hemispherical average of the exact dielectric Fresnel
// reflectance, F_avg(eta) = 2 integral_0^1 F(mu, eta) mu dmu, for light
// arriving from the side eta is measured from (eta = eta_t / eta_i, as in
// fresnel_dielectric). Double precision, absolute error < 1e-12 for every
// eta > 0 (test_coated_diffuse.cpp compares it with 40-digit quadrature).
//   eta >= 1: the classical closed form of the integral (log terms), with
//     series where it cancels: e = eta - 1 < 1e-2,
//       e/3 + e^2 (ln e - ln 2 + 19/12)/2 - 79 e^3/60 + e^4 (5/8 (ln 2 - ln e) + 37/160)
//       + e^5 (5/8 (ln e - ln 2) + 275/224) + e^6 ((ln 2 - ln e)/16 - 341/210)
//       + e^7 ((ln 2 - ln e)/2 + 1489/2016)     (truncation < 1e-15),
//     and x = 1/eta < 1e-4 (1 - F_avg = 16x/3 + x^2 (8 ln x + 2) - 32x^3/3 + ...).
//   eta < 1: the reciprocity identity 1 - F_avg(eta) = eta^2 (1 - F_avg(1/eta)).
// Guard: eta <= 0 or non-finite is index-matched (0), like fresnel_dielectric.
inline double fresnel_dielectric_average(double eta) {
  if (!(eta > 0.0) || !std::isfinite(eta)) return 0.0;
  if (eta < 1.0) return 1.0 - eta * eta * (1.0 - fresnel_dielectric_average(1.0 / eta));
  const double e = eta - 1.0;
  if (e == 0.0) return 0.0;
  if (e < 1e-2) {
    const double l = std::log(e), l2 = std::log(2.0);
    const double e2 = e * e, e3 = e2 * e, e4 = e3 * e, e5 = e4 * e, e6 = e5 * e, e7 = e6 * e;
    return e / 3.0 + e2 * (0.5 * (l - l2) + 19.0 / 24.0) - 79.0 / 60.0 * e3 + e4 * (0.625 * (l2 - l) + 37.0 / 160.0) +
           e5 * (0.625 * (l - l2) + 275.0 / 224.0) + e6 * ((l2 - l) / 16.0 - 341.0 / 210.0) +
           e7 * (0.5 * (l2 - l) + 1489.0 / 2016.0);
  }
  if (eta > 1e4) {
    const double x = 1.0 / eta, lx = std::log(x);
    const double x2 = x * x, x3 = x2 * x, x4 = x3 * x, x5 = x4 * x;
    return 1.0 - (16.0 / 3.0 * x + x2 * (8.0 * lx + 2.0) - 32.0 / 3.0 * x3 - x4 * (8.0 * lx + 22.0 / 3.0) +
                  496.0 / 15.0 * x5);
  }
  const double n = eta, n2 = n * n, n4 = n2 * n2;
  // log((n - 1) / (n + 1)) written as log1p(-2 / (n + 1)).
  const double log_ratio = std::log1p(-2.0 / (n + 1.0));
  return 0.5 + (n - 1.0) * (3.0 * n + 1.0) / (6.0 * sqr(n + 1.0)) +
         n2 * sqr(n2 - 1.0) / (sqr(n2 + 1.0) * (n2 + 1.0)) * log_ratio -
         2.0 * n2 * n * (n2 + 2.0 * n - 1.0) / ((n2 + 1.0) * (n4 - 1.0)) +
         8.0 * n4 * (n4 + 1.0) / ((n2 + 1.0) * sqr(n4 - 1.0)) * std::log(n);
}

enum class CoatModel {
  Kelemen2001,     // D = 1 - F_avg: a_base = rho (1 - F(cos_o)), exact white furnace
  InterReflection  // D = eta^2 (1 - rho) + rho (1 - F_avg): base-coat inter-reflection
};

inline const char* to_string(CoatModel m) {
  return m == CoatModel::Kelemen2001 ? "kelemen" : "interreflection";
}

class CoatedDiffuse {
 public:
  static constexpr std::string_view name = "coated-diffuse";
  static constexpr std::string_view summary =
      "a Lambert base under a smooth dielectric coat (Kelemen 2001, or with base-coat inter-reflection)";
  static CoatedDiffuse from_params(ParamReader& p) {
    const Spectrum rho = lobe_params::albedo(p, {"rho", 0.5f, 0.0f, 1.0f, "the base's albedo"});
    const float eta = p.get(param::Number{"eta", 1.5f, 1e-3f, 1e3f, "the coat's IOR"});
    const int model = p.get(param::Choice{"model", "kelemen", "kelemen|interreflection",
                                          "kelemen, or interreflection (between base and coat)"});
    return CoatedDiffuse(rho, eta, model == 0 ? CoatModel::Kelemen2001 : CoatModel::InterReflection);
  }

  CoatedDiffuse() : CoatedDiffuse(Spectrum(0.5f)) {}

  // Cost: one closed-form F_avg (two logarithms), ~50 ns; cheap enough to
  // build one per shading point. Guard: rho channels that are negative or
  // NaN (invalid, see check()) act as 0; an eta <= 0, non-finite or within
  // Dielectric::kIndexMatchTolerance of 1 means no coat (plain Lambert).
  explicit CoatedDiffuse(Spectrum rho, float eta = 1.5f, CoatModel model = CoatModel::Kelemen2001)
      : rho_(rho), eta_(eta), model_(model) {
    coat_ = !Dielectric::index_matched(eta);
    const double f_avg = coat_ ? fresnel_dielectric_average(eta) : 0.0;
    const double eta2 = coat_ ? double(eta) * eta : 1.0;  // no coat: exactly Lambert
    f_avg_ = float(f_avg);
    for (int c = 0; c < 3; ++c) {
      const double r = rho[c] > 0.0f ? double(rho[c]) : 0.0;  // Guard: NaN and < 0 -> 0
      const double d = model == CoatModel::Kelemen2001 ? 1.0 - f_avg
                                                       : eta2 * (1.0 - r) + r * (1.0 - f_avg);
      // Guard: D <= 0 (F_avg rounding to 1 for an extreme eta, or rho > 1
      // with InterReflection) or non-finite: no base contribution.
      const bool ok = d > 0.0 && std::isfinite(d) && std::isfinite(r);
      base_scale_[c] = ok ? float(r / (M_PI * d)) : 0.0f;
      rho_eff_[c] = ok ? float(r * (1.0 - f_avg) / d) : 0.0f;
    }
    // Guard: a base scale that underflowed to zero is black.
    if (is_black(base_scale_)) rho_eff_ = Spectrum(0.0f);
  }

  Spectrum rho() const { return rho_; }
  float eta() const { return eta_; }
  CoatModel model() const { return model_; }
  bool has_coat() const { return coat_; }
  // F_avg (0 without a coat).
  float fresnel_average() const { return f_avg_; }
  // a_base(wo) / (1 - F(cos_o)): rho for Kelemen2001, less for InterReflection.
  Spectrum base_albedo_factor() const { return rho_eff_; }

  // Empty when valid, else a message naming the bad parameter.
  std::string check() const {
    return first_problem(check_unit(name, "rho", rho_), check_positive(name, "eta", eta_));
  }

  BsdfFlags flags() const {
    BsdfFlags f = BsdfFlags::None;
    if (coat_) f |= BsdfFlags::SpecularReflection;
    if (!is_black(base_scale_)) f |= BsdfFlags::DiffuseReflection;
    return f;
  }

  // F(|cos theta|) of the coat (0 without one): the coat is always seen from
  // the z > 0 side, so the lobe is mirror symmetric below the surface.
  float coat_reflectance(float cos_theta_value) const {
    return coat_ ? fresnel_dielectric(std::abs(cos_theta_value), eta_) : 0.0f;
  }

  // T = 1 - F(|cos theta|) of the coat (1 without one), computed without
  // the cancellation of 1 - F near grazing, from the amplitude
  // transmittances (c = |cos theta|, c_t the refracted cosine):
  //   1 - r_s^2 = 4 c eta c_t / (c + eta c_t)^2,  1 - r_p^2 = 4 eta c c_t / (eta c + c_t)^2.
  // Agrees with 1 - coat_reflectance() to float rounding (1e-7).
  float coat_transmittance(float cos_theta_value) const {
    if (!coat_) return 1.0f;
    const float c = std::min(std::abs(cos_theta_value), 1.0f), eta = eta_;
    const float cos2_t = (c * c + (eta * eta - 1.0f)) / (eta * eta);
    if (!(cos2_t > 0.0f)) return 0.0f;  // total internal reflection (eta < 1, beyond the critical angle)
    const float ct = std::sqrt(cos2_t);
    const float ts = 4.0f * c * eta * ct / sqr(c + eta * ct);
    const float tp = 4.0f * eta * c * ct / sqr(eta * c + ct);
    const float t = 0.5f * (ts + tp);
    // Guard: 0/0 at c = c_t = 0 (grazing at the index-matched limit) is no transmission.
    return std::isfinite(t) ? std::clamp(t, 0.0f, 1.0f) : 0.0f;
  }

  // The base term; T_o T_i is one commutative product, so f(wo, wi) =
  // f(wi, wo) bit for bit.
  Spectrum eval(Vec3 wo, Vec3 wi, TransportMode = TransportMode::Radiance) const {
    if (!same_hemisphere(wo, wi)) return Spectrum(0.0f);
    return base_scale_ * (coat_transmittance(wo.z) * coat_transmittance(wi.z));
  }

  // P_s: probability of sampling the coat's delta, from F(cos_o) and
  // T(cos_o). Guard: both parts black gives 0.
  float specular_probability(float f_o, float t_o) const {
    if (!coat_) return 0.0f;
    const float base = t_o * std::max(luminance(rho_eff_), 0.0f);
    const float total = f_o + base;
    return total > 0.0f ? std::clamp(f_o / total, 0.0f, 1.0f) : 0.0f;
  }

  float pdf(Vec3 wo, Vec3 wi, TransportMode = TransportMode::Radiance) const {
    if (!same_hemisphere(wo, wi) || is_black(base_scale_)) return 0.0f;
    const float ps = specular_probability(coat_reflectance(wo.z), coat_transmittance(wo.z));
    return (1.0f - ps) * cosine_hemisphere_pdf(std::abs(wi.z));
  }

  // Guard: wo degenerate or in the tangent plane (cos = 0), or a lobe with
  // nothing to scatter, gives the empty sample; so does a coat coefficient
  // F / |cos| that overflows (make_sample).
  BsdfSample sample(Vec3 wo, float uc, Vec2 u, TransportMode mode = TransportMode::Radiance) const {
    Vec3 w;
    if (!detail::unit_direction(wo, &w) || w.z == 0.0f || flags() == BsdfFlags::None) return {};
    const float f_o = coat_reflectance(w.z);
    const float ps = specular_probability(f_o, coat_transmittance(w.z));
    if (uc < ps) {
      const Vec3 wi = detail::reflect_local(w);
      return make_sample(Spectrum(f_o / std::abs(wi.z)), wi, ps, BsdfFlags::SpecularReflection);
    }
    // Guard: uc at or above 1 with ps = 1 (black base) has nothing left.
    if (!(ps < 1.0f)) return {};
    Vec3 wi = sample_cosine_hemisphere(u);
    if (w.z < 0.0f) wi.z = -wi.z;
    return make_sample(eval(w, wi, mode), wi, (1.0f - ps) * cosine_hemisphere_pdf(std::abs(wi.z)),
                       BsdfFlags::DiffuseReflection);
  }

  // a(wo) = F(cos_o) + T(cos_o) rho_eff. Guard: a degenerate wo gives 0.
  Spectrum albedo(Vec3 wo) const {
    Vec3 w;
    if (!detail::unit_direction(wo, &w)) return Spectrum(0.0f);
    return Spectrum(coat_reflectance(w.z)) + coat_transmittance(w.z) * rho_eff_;
  }

 private:
  Spectrum rho_{0.5f};
  float eta_ = 1.5f;
  CoatModel model_ = CoatModel::Kelemen2001;
  bool coat_ = true;
  float f_avg_ = 0.0f;
  Spectrum base_scale_{0.0f};  // rho / (pi D)
  Spectrum rho_eff_{0.0f};     // rho (1 - F_avg) / D
};

static_assert(Lobe<CoatedDiffuse>);
static_assert(HasAnalyticAlbedo<CoatedDiffuse>);

}  // namespace odraz
