// odraz/sampling.h: warps from the unit square to directions, their pdfs
// (per unit solid angle), and the multiple-importance-sampling heuristics.
#pragma once

#include "odraz/math.h"

namespace odraz {

// (cos a, sin a) for |a| <= pi/4, by their Taylor polynomials to degree 10
// and 9 (Horner form): the truncation error is below a^11/11! = 1.8e-9 there,
// so the result is std::cos/std::sin to a few float ulps, without libm's range
// reduction. Guard: outside [-pi/4, pi/4] (never asked for) the polynomials
// drift; callers reduce the angle first.
inline Vec2 cos_sin_quarter(float a) {
  const float a2 = a * a;
  const float c = 1.0f - a2 * (1.0f / 2.0f) *
                             (1.0f - a2 * (1.0f / 12.0f) *
                                         (1.0f - a2 * (1.0f / 30.0f) * (1.0f - a2 * (1.0f / 56.0f) * (1.0f - a2 * (1.0f / 90.0f)))));
  const float s =
      a * (1.0f - a2 * (1.0f / 6.0f) * (1.0f - a2 * (1.0f / 20.0f) * (1.0f - a2 * (1.0f / 42.0f) * (1.0f - a2 * (1.0f / 72.0f)))));
  return {c, s};
}

// Concentric map of the square onto the unit disk (Shirley & Chiu 1997):
//   |x| > |y|:  r = x, theta = pi/4 (y / x)
//   otherwise:  r = y, theta = pi/2 - pi/4 (x / y)
// and the point r (cos theta, sin theta). In the second case cos theta =
// sin a and sin theta = cos a with a = pi/4 (x / y), so both need the sine
// and cosine of an angle in [-pi/4, pi/4] only (cos_sin_quarter).
inline Vec2 sample_uniform_disk_concentric(Vec2 u) {
  const Vec2 o = 2.0f * u - Vec2(1.0f);
  if (o.x == 0.0f && o.y == 0.0f) return {0.0f, 0.0f};
  if (std::abs(o.x) > std::abs(o.y)) {
    const Vec2 cs = cos_sin_quarter(kPiOver4 * (o.y / o.x));
    return o.x * cs;
  }
  const Vec2 cs = cos_sin_quarter(kPiOver4 * (o.x / o.y));
  return o.y * Vec2(cs.y, cs.x);
}

// Cosine-weighted hemisphere (z >= 0): pdf = cos(theta) / pi (Malley's method).
inline Vec3 sample_cosine_hemisphere(Vec2 u) {
  const Vec2 d = sample_uniform_disk_concentric(u);
  const float z = safe_sqrt(1.0f - d.x * d.x - d.y * d.y);
  return {d.x, d.y, z};
}
inline float cosine_hemisphere_pdf(float cos_theta_value) {
  return std::max(cos_theta_value, 0.0f) * kInvPi;
}

// Uniform hemisphere (z >= 0): pdf = 1 / (2 pi).
inline Vec3 sample_uniform_hemisphere(Vec2 u) {
  const float z = u.x;
  const float r = safe_sqrt(1.0f - z * z);
  const float phi = 2.0f * kPi * u.y;
  return {r * std::cos(phi), r * std::sin(phi), z};
}
inline float uniform_hemisphere_pdf() { return kInv2Pi; }

// Uniform sphere: pdf = 1 / (4 pi).
inline Vec3 sample_uniform_sphere(Vec2 u) {
  const float z = 1.0f - 2.0f * u.x;
  const float r = safe_sqrt(1.0f - z * z);
  const float phi = 2.0f * kPi * u.y;
  return {r * std::cos(phi), r * std::sin(phi), z};
}
inline float uniform_sphere_pdf() { return kInv4Pi; }

// Uniform cone of directions around +z with cos(theta) >= cos_max.
inline Vec3 sample_uniform_cone(Vec2 u, float cos_max) {
  const float cos_t = (1.0f - u.x) + u.x * cos_max;
  const float sin_t = safe_sqrt(1.0f - cos_t * cos_t);
  const float phi = 2.0f * kPi * u.y;
  return {sin_t * std::cos(phi), sin_t * std::sin(phi), cos_t};
}
inline float uniform_cone_pdf(float cos_max) {
  return cos_max < 1.0f ? 1.0f / (2.0f * kPi * (1.0f - cos_max)) : 0.0f;
}

// Uniform point on a triangle as barycentrics (b0, b1); b2 = 1 - b0 - b1.
inline Vec2 sample_uniform_triangle(Vec2 u) {
  float b0, b1;
  if (u.x < u.y) {
    b0 = u.x / 2.0f;
    b1 = u.y - b0;
  } else {
    b1 = u.y / 2.0f;
    b0 = u.x - b1;
  }
  return {b0, b1};
}

// MIS weights for nf samples of pdf f against ng samples of pdf g (Veach 1997).
// Guard: returns 0 when both pdfs are 0 (and 1 when only g is 0 and f is Inf).
inline float power_heuristic(int nf, float f_pdf, int ng, float g_pdf) {
  const float f = nf * f_pdf, g = ng * g_pdf;
  if (std::isinf(f * f)) return 1.0f;
  const float d = f * f + g * g;
  return d > 0.0f ? (f * f) / d : 0.0f;
}
inline float balance_heuristic(int nf, float f_pdf, int ng, float g_pdf) {
  const float d = nf * f_pdf + ng * g_pdf;
  return d > 0.0f ? (nf * f_pdf) / d : 0.0f;
}

}  // namespace odraz
