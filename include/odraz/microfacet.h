// odraz/microfacet.h: microfacet normal distributions, their masking terms
// and their importance sampling, shared by the microfacet lobes
// (torrance-sparrow, rough-dielectric).
//
// Everything is in the local shading frame (z = macro normal, x = tangent U
// = the alpha_x direction). Microfacet normals m always point to the upper
// side (m.z > 0); a direction w below the surface sees the back of the
// facets, so "visible" means (w . m) and w.z have the same sign.
//
//   GGX / Trowbridge-Reitz (Trowbridge & Reitz 1975, Walter et al. 2007):
//     D(m) = 1 / (pi ax ay ((mx/ax)^2 + (my/ay)^2 + mz^2)^2)
//   Beckmann (Beckmann & Spizzichino 1963):
//     D(m) = exp(-((mx/ax)^2 + (my/ay)^2) / mz^2) / (pi ax ay mz^4)
//   both normalised so that  integral D(m) cos(theta_m) dm = 1.
//
//   Smith masking: G1(w) = 1 / (1 + Lambda(w)), with a(w) = alpha(phi) tan(theta):
//     GGX       Lambda = (sqrt(1 + a^2) - 1) / 2                (exact)
//     Beckmann  Lambda = (exp(-b^2) / (b sqrt(pi)) - erfc(b)) / 2,  b = 1 / a  (exact erf form)
//   Combined: separable G1(wo) G1(wi); height-correlated 1 / (1 + Lambda(wo) + Lambda(wi))
//   for reflection and B(1 + Lambda(wo), 1 + Lambda(wi)) (Euler's Beta) for transmission
//   (Heitz 2014); V-cavity (Torrance & Sparrow 1967, Cook & Torrance 1982)
//     G = min(1, 2 (n.m)(n.wo)/(wo.m), 2 (n.m)(n.wi)/(wi.m)).
//
//   Sampling: the full distribution D(m) cos(theta_m) by stretching the
//   alpha = 1 slope distribution, or the distribution of visible normals
//     D_w(m) = G1(w) |w.m| D(m) / |w.z|
//   (GGX: Heitz 2018, hemisphere-section method; Beckmann: Heitz & d'Eon 2014,
//   visible-slope CDF inverted numerically in double precision).
#pragma once

#include <algorithm>
#include <cmath>
#include <string>

#include "odraz/math.h"
#include "odraz/problem.h"

namespace odraz {

enum class MicrofacetType { Beckmann, GGX };
enum class MaskingKind { VCavity, SmithSeparable, SmithHeightCorrelated };
enum class MicrofacetSampling { FullDistribution, VisibleNormals };

inline const char* to_string(MicrofacetType t) { return t == MicrofacetType::GGX ? "ggx" : "beckmann"; }
inline const char* to_string(MaskingKind k) {
  switch (k) {
    case MaskingKind::VCavity: return "v-cavity";
    case MaskingKind::SmithSeparable: return "smith-separable";
    case MaskingKind::SmithHeightCorrelated: return "smith-correlated";
  }
  return "?";
}
inline const char* to_string(MicrofacetSampling s) {
  return s == MicrofacetSampling::VisibleNormals ? "visible-normals" : "full-distribution";
}

// Below kSmoothAlpha (in both directions) a lobe treats the surface as
// perfectly smooth and switches to its delta (Specular) form; otherwise each
// alpha is clamped to [kMinAlpha, kMaxAlpha] so the glossy formulas stay finite
// in float (D <= 1 / (pi kMinAlpha^2) ~ 3e7; at kMaxAlpha, D <= kMaxAlpha^2 / pi).
inline constexpr float kSmoothAlpha = 1e-4f;
inline constexpr float kMinAlpha = 1e-4f;
inline constexpr float kMaxAlpha = 1e4f;

// alpha = r^2 for a perceptual roughness r (Burley 2012, glTF).
// Guard: negative or NaN roughness gives 0 (smooth); r is capped at 100.
inline float roughness_to_alpha(float roughness) {
  if (!(roughness > 0.0f)) return 0.0f;
  return sqr(std::min(roughness, 100.0f));
}

namespace detail {

inline constexpr double kSqrtPi = 1.77245385090551602730;

// Visible-slope CDF of the alpha = 1 Beckmann distribution seen from
// w = (s, 0, c) (s = sin, c = cos, both >= 0), in the slope x (normal m
// proportional to (-x, -y, 1)): density proportional to (c - x s) exp(-x^2)
// on x < c / s, so
//   P(x) = (c sqrt(pi) erfc(-x) + s exp(-x^2)) / N,   N = P's numerator at x = c / s.
// Solved for P(x) = u by Newton's method safeguarded by bisection. The same
// routine with (c, s) = (1, 0) inverts the Gaussian marginal of the other slope.
inline double beckmann_visible_slope(double c, double s, double u) {
  const double x_max = s > 0.0 ? std::min(c / s, 8.0) : 8.0;
  const double norm = c * kSqrtPi * std::erfc(-x_max) + s * std::exp(-x_max * x_max);
  // Guard: a degenerate direction (c = s = 0) has no visible slopes.
  if (!(norm > 0.0)) return 0.0;
  u = std::clamp(u, 0.0, 1.0);
  double lo = -8.0, hi = x_max;  // the mass outside [-8, x_max] is below exp(-64)
  double x = std::clamp(0.0, lo, hi);
  for (int it = 0; it < 64; ++it) {
    const double cdf = (c * kSqrtPi * std::erfc(-x) + s * std::exp(-x * x)) / norm;
    const double err = cdf - u;
    if (err > 0.0) hi = x;
    else lo = x;
    if (std::abs(err) < 1e-12 || hi - lo < 1e-12) break;
    const double density = 2.0 * (c - x * s) * std::exp(-x * x) / norm;
    double next = density > 0.0 ? x - err / density : 0.5 * (lo + hi);
    // Guard: a Newton step that leaves the bracket (or is NaN) bisects instead.
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    x = next;
  }
  return x;
}

}  // namespace detail

// A run-time configurable microfacet distribution (value type).
struct MicrofacetDistribution {
  MicrofacetType type = MicrofacetType::GGX;
  float alpha_x = 0.5f;  // roughness along local x (tangent U), alpha = roughness^2
  float alpha_y = 0.5f;  // roughness along local y (bitangent V)

  static MicrofacetDistribution ggx(float ax, float ay) { return {MicrofacetType::GGX, ax, ay}; }
  static MicrofacetDistribution ggx(float alpha) { return ggx(alpha, alpha); }
  static MicrofacetDistribution beckmann(float ax, float ay) { return {MicrofacetType::Beckmann, ax, ay}; }
  static MicrofacetDistribution beckmann(float alpha) { return beckmann(alpha, alpha); }
  static MicrofacetDistribution from_roughness(MicrofacetType t, float rx, float ry) {
    return {t, roughness_to_alpha(rx), roughness_to_alpha(ry)};
  }

  // Empty when valid (finite alphas in [0, kMaxAlpha]), else the problem in
  // odraz/problem.h's wording, prefixed with the lobe's name.
  std::string check(std::string_view lobe = "microfacet") const {
    return first_problem(check_range(lobe, "alpha_x", alpha_x, 0.0f, kMaxAlpha),
                         check_range(lobe, "alpha_y", alpha_y, 0.0f, kMaxAlpha));
  }

  // Guard: NaN alphas count as smooth; both alphas below kSmoothAlpha means
  // the lobe should use its delta form (the glossy lobe would be narrower
  // than float resolution of directions allows to evaluate reliably).
  bool effectively_smooth() const { return !(std::max(alpha_x, alpha_y) >= kSmoothAlpha); }

  // The alphas the formulas use. Guard: clamped to [kMinAlpha, kMaxAlpha].
  float ax() const { return std::clamp(std::isfinite(alpha_x) ? alpha_x : 0.0f, kMinAlpha, kMaxAlpha); }
  float ay() const { return std::clamp(std::isfinite(alpha_y) ? alpha_y : 0.0f, kMinAlpha, kMaxAlpha); }

  // D(m) for a unit m; zero for m.z <= 0.
  float D(Vec3 m) const {
    if (!(m.z > 0.0f)) return 0.0f;
    const float a_x = ax(), a_y = ay();
    const float sx = sqr(m.x / a_x), sy = sqr(m.y / a_y), c2 = m.z * m.z;
    float d;
    if (type == MicrofacetType::GGX) {
      // D = 1 / (pi ax ay ((mx/ax)^2 + (my/ay)^2 + mz^2)^2)
      d = 1.0f / (kPi * a_x * a_y * sqr(sx + sy + c2));
    } else {
      // D = exp(-tan^2(theta) (cos^2 phi / ax^2 + sin^2 phi / ay^2)) / (pi ax ay cos^4 theta)
      const float e = (sx + sy) / c2;
      // Guard: exp(-80) ~ 1e-35 is zero for all purposes; this also keeps
      // mz^4 away from underflow (e < 80 bounds tan^2 theta by 80 alpha^2).
      if (!(e < 80.0f)) return 0.0f;
      d = std::exp(-e) / (kPi * a_x * a_y * c2 * c2);
    }
    // Guard: a non-unit, nearly zero m could overflow.
    return std::isfinite(d) ? d : 0.0f;
  }

  // Projected area of the microsurface seen from w, per unit macro area:
  // A(w) = |cos theta| (1 + Lambda(w)) = integral max(0, w.m) D(m) dm over visible m.
  // Written without cancellation, and finite at cos theta = 0:
  //   GGX       A = (|wz| + sqrt(wz^2 + s^2)) / 2,   s^2 = (wx ax)^2 + (wy ay)^2
  //   Beckmann  A = |wz| (1 + erf(b)) / 2 + s exp(-b^2) / (2 sqrt(pi)),  b = |wz| / s
  float projected_area(Vec3 w) const {
    const float wz = std::abs(w.z);
    const float s2 = sqr(w.x * ax()) + sqr(w.y * ay());
    if (type == MicrofacetType::GGX) return 0.5f * (wz + std::sqrt(wz * wz + s2));
    if (!(s2 > 0.0f)) return wz;  // normal incidence: Lambda = 0
    const double s = std::sqrt(double(s2)), b = wz / s;
    return float(0.5 * wz * (1.0 + std::erf(b)) + s * std::exp(-b * b) / (2.0 * detail::kSqrtPi));
  }

  // Smith's Lambda(w) (depends on |cos theta| only, so it is mirror symmetric).
  // Guard: +Inf at grazing incidence is returned as kFloatMax.
  float lambda(Vec3 w) const {
    const float wz = std::abs(w.z);
    const float s2 = sqr(w.x * ax()) + sqr(w.y * ay());
    if (!(s2 > 0.0f)) return 0.0f;
    if (!(wz > 0.0f)) return kFloatMax;
    float l;
    if (type == MicrofacetType::GGX) {
      // Lambda = (sqrt(1 + a^2) - 1) / 2 = a^2 / (2 (1 + sqrt(1 + a^2))), a^2 = s^2 / wz^2
      const float a2 = s2 / (wz * wz);
      l = a2 > 1.0f ? 0.5f * (std::sqrt(1.0f + a2) - 1.0f) : a2 / (2.0f * (1.0f + std::sqrt(1.0f + a2)));
    } else {
      // Lambda = (exp(-b^2) / (b sqrt(pi)) - erfc(b)) / 2, b = 1/a; in double,
      // where the difference of the two terms keeps enough digits for b < 1e6.
      const double b = wz / std::sqrt(double(s2));
      l = float(std::max(0.0, 0.5 * (std::exp(-b * b) / (b * detail::kSqrtPi) - std::erfc(b))));
    }
    return std::isfinite(l) ? l : kFloatMax;
  }

  // G1(w) = 1 / (1 + Lambda(w)) = |wz| / A(w). Guard: 0 for w.z = 0.
  float G1(Vec3 w) const {
    const float a = projected_area(w);
    if (!(a > 0.0f)) return 0.0f;
    return std::clamp(std::abs(w.z) / a, 0.0f, 1.0f);
  }
  // With the side condition: w sees the front of m only if (w.m) w.z > 0.
  float G1(Vec3 w, Vec3 m) const { return glm::dot(w, m) * w.z > 0.0f ? G1(w) : 0.0f; }

  // Masking-shadowing of the pair (wo, wi) at microfacet normal m. Either
  // direction may be below the surface; each must see the front of m from
  // its own side. Height-correlated: 1/(1 + Lo + Li) when both are on the
  // same side, B(1 + Lo, 1 + Li) when one is above and one below (Heitz 2014).
  // The V-cavity term is defined for reflection (and mirrored below).
  // Every branch is symmetric under swapping wo and wi, bit for bit.
  float G(Vec3 wo, Vec3 wi, Vec3 m, MaskingKind kind) const {
    const float dot_o = glm::dot(wo, m), dot_i = glm::dot(wi, m);
    if (!(dot_o * wo.z > 0.0f) || !(dot_i * wi.z > 0.0f)) return 0.0f;
    switch (kind) {
      case MaskingKind::VCavity: {
        // G = min(1, 2 (n.m)(n.wo) / (wo.m), 2 (n.m)(n.wi) / (wi.m)), with
        // absolute values so it is mirror symmetric. Guard: both quotients
        // have a positive denominator here (checked above).
        const float to = 2.0f * std::abs(m.z * wo.z) / std::abs(dot_o);
        const float ti = 2.0f * std::abs(m.z * wi.z) / std::abs(dot_i);
        return std::clamp(std::min({1.0f, to, ti}), 0.0f, 1.0f);
      }
      case MaskingKind::SmithSeparable: return G1(wo) * G1(wi);
      case MaskingKind::SmithHeightCorrelated: {
        const float lo = lambda(wo), li = lambda(wi);
        if (wo.z * wi.z > 0.0f) {
          // Guard: Lambda = kFloatMax at grazing; the sum overflows to Inf and 1/Inf = 0.
          return 1.0f / (1.0f + (lo + li));
        }
        // B(1 + Lo, 1 + Li) = Gamma(1 + Lo) Gamma(1 + Li) / Gamma(2 + Lo + Li), in double.
        if (!(lo < 1e30f) || !(li < 1e30f)) return 0.0f;  // Guard: grazing -> 0
        const double a = 1.0 + double(lo), b = 1.0 + double(li);
        const double beta = std::exp(std::lgamma(a) + std::lgamma(b) - std::lgamma(a + b));
        return std::isfinite(beta) ? float(std::clamp(beta, 0.0, 1.0)) : 0.0f;
      }
    }
    return 0.0f;
  }

  // Distribution of normals visible from w: D_w(m) = G1(w) |w.m| D(m) / |w.z|
  // = |w.m| D(m) / A(w), for (w.m) w.z > 0. Integrates to 1 over m.
  float D_visible(Vec3 w, Vec3 m) const {
    const float c = glm::dot(w, m);
    if (!(c * w.z > 0.0f)) return 0.0f;
    const float a = projected_area(w);
    if (!(a > 0.0f)) return 0.0f;
    const float d = std::abs(c) * D(m) / a;
    return std::isfinite(d) ? d : 0.0f;
  }

  // Density of sample_m (per unit solid angle of m).
  float pdf_m(Vec3 w, Vec3 m, MicrofacetSampling sampling) const {
    if (sampling == MicrofacetSampling::VisibleNormals) return D_visible(w, m);
    return D(m) * std::max(m.z, 0.0f);
  }

  // Samples a microfacet normal (m.z >= 0; m.z = 0 only in degenerate
  // limits, which the lobes reject). u in [0, 1)^2.
  Vec3 sample_m(Vec3 w, Vec2 u, MicrofacetSampling sampling) const {
    return sampling == MicrofacetSampling::VisibleNormals ? sample_visible(w, u) : sample_full(u);
  }

  // m ~ D(m) cos(theta_m): slopes of the alpha = 1 distribution with radial
  // CDF u (GGX: r^2 = u / (1 - u); Beckmann: r^2 = -ln(1 - u)), stretched by
  // (ax, ay). For GGX m = normalize(ax sqrt(u) cos phi, ay sqrt(u) sin phi, sqrt(1 - u)).
  Vec3 sample_full(Vec2 u) const {
    // Guard: u clamped to [0, 1); u.x = 1 would be a horizontal normal.
    const float u0 = std::clamp(u.x, 0.0f, kOneMinusEpsilon);
    const float phi = 2.0f * kPi * u.y;
    const float cp = std::cos(phi), sp = std::sin(phi);
    if (type == MicrofacetType::GGX) {
      const float r = std::sqrt(u0), z = std::sqrt(1.0f - u0);
      return safe_normalize(Vec3(ax() * r * cp, ay() * r * sp, z));
    }
    const float r = std::sqrt(-std::log1p(-u0));
    return safe_normalize(Vec3(ax() * r * cp, ay() * r * sp, 1.0f));
  }

  // m ~ D_w(m). A direction below the surface is replaced by -w (it sees the
  // backs of the facets that -w sees the fronts of, and D is point symmetric
  // in slope space).
  Vec3 sample_visible(Vec3 w, Vec2 u) const {
    if (w.z < 0.0f) w = -w;
    const float a_x = ax(), a_y = ay();
    const float u0 = std::clamp(u.x, 0.0f, 1.0f), u1 = std::clamp(u.y, 0.0f, 1.0f);
    // Stretch w to the configuration where alpha = 1.
    const Vec3 wh = safe_normalize(Vec3(a_x * w.x, a_y * w.y, w.z));
    if (type == MicrofacetType::GGX) {
      // Heitz 2018: with alpha = 1 the visible normals are the uniform
      // projection of a unit hemisphere onto the plane orthogonal to wh, which
      // is a disk with its far half squashed by (1 + wh.z) / 2.
      const float l2 = wh.x * wh.x + wh.y * wh.y;
      const Vec3 t1 = l2 > 0.0f ? Vec3(-wh.y, wh.x, 0.0f) / std::sqrt(l2) : Vec3(1.0f, 0.0f, 0.0f);
      const Vec3 t2 = glm::cross(wh, t1);
      const float r = std::sqrt(u0), phi = 2.0f * kPi * u1;
      const float p1 = r * std::cos(phi);
      float p2 = r * std::sin(phi);
      const float h = 0.5f * (1.0f + wh.z);
      p2 = (1.0f - h) * safe_sqrt(1.0f - p1 * p1) + h * p2;
      const Vec3 nh = p1 * t1 + p2 * t2 + safe_sqrt(1.0f - p1 * p1 - p2 * p2) * wh;
      // Unstretch (normals transform with the inverse transpose).
      return safe_normalize(Vec3(a_x * nh.x, a_y * nh.y, std::max(0.0f, nh.z)));
    }
    // Beckmann (Heitz & d'Eon 2014): sample the visible slopes for alpha = 1
    // in the frame where wh lies in the xz plane, rotate, unstretch.
    const double c = std::max(0.0f, wh.z);
    const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
    const double cos_p = s > 0.0 ? wh.x / s : 1.0, sin_p = s > 0.0 ? wh.y / s : 0.0;
    const double x = detail::beckmann_visible_slope(c, s, u0);
    const double y = detail::beckmann_visible_slope(1.0, 0.0, u1);
    const double px = (cos_p * x - sin_p * y) * a_x;
    const double py = (sin_p * x + cos_p * y) * a_y;
    return safe_normalize(Vec3(float(-px), float(-py), 1.0f));
  }
};

}  // namespace odraz
