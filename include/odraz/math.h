// odraz/math.h: vector types, constants, guarded scalar functions and the
// local shading frame conventions shared by every lobe.
//
// Convention (docs/conventions.md): a lobe works in its local shading frame,
// z = shading normal, x = tangent U (e.g. the brushing direction), y = bitangent
// V. Both directions wo (towards the viewer / where light goes) and wi (towards
// the light / where the path continues) point AWAY from the surface.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <glm/glm.hpp>

namespace odraz {

using Vec2 = glm::vec2;
using Vec3 = glm::vec3;
using DVec3 = glm::dvec3;

inline constexpr float kPi = 3.14159265358979323846f;
inline constexpr float kInvPi = 0.31830988618379067154f;
inline constexpr float kInv2Pi = 0.15915494309189533577f;
inline constexpr float kInv4Pi = 0.07957747154594766788f;
inline constexpr float kPiOver2 = 1.57079632679489661923f;
inline constexpr float kPiOver4 = 0.78539816339744830961f;
inline constexpr float kOneMinusEpsilon = 0x1.fffffep-1f;  // largest float < 1
inline constexpr float kFloatMax = std::numeric_limits<float>::max();

template <class T>
constexpr T sqr(T x) { return x * x; }

// Guard: rounding can push the argument of a square root slightly below zero
// (e.g. 1 - cos^2 for |cos| = 1 + ulp); clamp it so the result is never NaN.
inline float safe_sqrt(float x) { return std::sqrt(std::max(x, 0.0f)); }
inline double safe_sqrt(double x) { return std::sqrt(std::max(x, 0.0)); }

// Guard: arguments of acos/asin are clamped to [-1, 1] for the same reason.
inline float safe_acos(float x) { return std::acos(std::clamp(x, -1.0f, 1.0f)); }
inline float safe_asin(float x) { return std::asin(std::clamp(x, -1.0f, 1.0f)); }

// Guard: a / b that returns 0 instead of Inf/NaN when b == 0 (or is denormal
// enough to overflow); used where a zero denominator means "no contribution".
inline float safe_div(float a, float b) {
  const float q = a / b;
  return std::isfinite(q) ? q : 0.0f;
}

inline bool is_finite(Vec3 v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// x^n for float x in [0, 1] and possibly huge n (Phong, Lafortune with n up to
// 1e6): std::pow underflows to 0 cleanly for x < 1 and returns 1 for x == 1.
// Guard: negative bases (a lobe evaluated outside its support) give 0.
inline float pow_clamped(float x, float n) {
  if (!(x > 0.0f)) return 0.0f;
  return std::pow(std::min(x, 1.0f), n);
}

// ---- local shading frame helpers (z = normal) ----------------------------
inline float cos_theta(Vec3 w) { return w.z; }
inline float cos2_theta(Vec3 w) { return w.z * w.z; }
inline float abs_cos_theta(Vec3 w) { return std::abs(w.z); }
// Guard: clamped at 0 so that |w| = 1 + ulp does not give a negative sin^2.
inline float sin2_theta(Vec3 w) { return std::max(0.0f, 1.0f - cos2_theta(w)); }
inline float sin_theta(Vec3 w) { return std::sqrt(sin2_theta(w)); }
// tan^2 theta; Guard: +Inf at cos theta = 0, callers treat it as grazing.
inline float tan2_theta(Vec3 w) {
  const float c2 = cos2_theta(w);
  return c2 > 0.0f ? sin2_theta(w) / c2 : std::numeric_limits<float>::infinity();
}
// Guard: at the pole (sin theta = 0) phi is undefined; we return cos = 1,
// sin = 0 so anisotropic formulas stay finite there.
inline float cos_phi(Vec3 w) {
  const float s = sin_theta(w);
  return s == 0.0f ? 1.0f : std::clamp(w.x / s, -1.0f, 1.0f);
}
inline float sin_phi(Vec3 w) {
  const float s = sin_theta(w);
  return s == 0.0f ? 0.0f : std::clamp(w.y / s, -1.0f, 1.0f);
}
inline bool same_hemisphere(Vec3 a, Vec3 b) { return a.z * b.z > 0.0f; }

// Two-sided reflection: a lobe evaluates the lower side as the mirror image
// of the upper one, so with wo below the surface both directions are flipped
// to z > 0 (wo and wi on one side, as same_hemisphere checked).
inline void mirror_to_upper_side(Vec3& wo, Vec3& wi) {
  if (wo.z < 0.0f) {
    wo.z = -wo.z;
    wi.z = -wi.z;
  }
}

// Spherical direction in the local frame.
inline Vec3 spherical_direction(float sin_t, float cos_t, float phi) {
  return {std::clamp(sin_t, -1.0f, 1.0f) * std::cos(phi),
          std::clamp(sin_t, -1.0f, 1.0f) * std::sin(phi), std::clamp(cos_t, -1.0f, 1.0f)};
}

// Mirror reflection of w about the normal n: w_r = 2 (w . n) n - w.
inline Vec3 reflect(Vec3 w, Vec3 n) { return 2.0f * glm::dot(w, n) * n - w; }

// Snell refraction of wi (pointing away from the surface) about normal n with
// relative IOR eta = eta_t / eta_i (n on the side of wi). Returns false on
// total internal reflection. On success *wt is the refracted direction (on the
// other side) and *etap the relative IOR actually used (1/eta when wi is on
// the inner side of n).
inline bool refract(Vec3 wi, Vec3 n, float eta, float* etap, Vec3* wt) {
  float cos_i = glm::dot(n, wi);
  if (cos_i < 0.0f) {  // wi is inside: flip the interface
    eta = 1.0f / eta;
    cos_i = -cos_i;
    n = -n;
  }
  // cos^2 t = (cos^2 i + eta^2 - 1) / eta^2: exact at eta = 1, and the same
  // expression odraz/fresnel.h uses, so both agree on total internal reflection.
  const float cos2_t = (cos_i * cos_i + (eta * eta - 1.0f)) / (eta * eta);
  if (!(cos2_t > 0.0f)) return false;  // total internal reflection
  const float cos_t = std::sqrt(cos2_t);
  *wt = -wi / eta + (cos_i / eta - cos_t) * n;
  if (etap) *etap = eta;
  return true;
}

// Normalise; Guard: a zero or non-finite vector returns the fallback.
inline Vec3 safe_normalize(Vec3 v, Vec3 fallback = Vec3(0.0f, 0.0f, 1.0f)) {
  const float l2 = glm::dot(v, v);
  if (!(l2 > 0.0f) || !std::isfinite(l2)) return fallback;
  return v / std::sqrt(l2);
}

}  // namespace odraz
