// render/shading_normals.h: how a hit's geometric and shading normals are
// oriented for its BSDF (the light-leak rules of Materials::bsdf and
// lambert_bsdf, one function for both), and shading normals bent to keep the
// mirror reflection of wo above the surface ("ensure valid reflection", as
// Cycles treats normal-mapped and interpolated normals).
//
// A shading normal n tilted away from the geometric normal g can send the
// mirror reflection r = 2 (n . wo) n - wo of a grazing wo below the surface,
// where the light-leak rule (r on wo's geometric side) kills it: steep normal
// maps then render with dark rims. The fix tilts n back towards g, in the
// plane of g and n, just far enough that r . g >= t = min(0.9 (wo . g), 0.01)
// (the reflection may be as shallow as wo itself, never below the surface).
//
// Derivation (ours): with g = z and n = sin(phi) x + cos(phi) z, x the unit
// direction of n's tangential part, and wo = (I_x, I_y, I_z),
//   r . g = 2 (I_x sin phi + I_z cos phi) cos phi - I_z
//         = I_x sin 2 phi + I_z cos 2 phi = A cos(2 phi - delta),
// A = sqrt(I_x^2 + I_z^2), delta = atan2(I_x, I_z). So r . g >= t on the
// interval |2 phi - delta| <= a = acos(t / A), which holds phi = 0 (there
// r . g = I_z >= t); the bent normal is n's phi clamped into it, the
// closest valid normal to n. Then n . wo > 0 as well (r . g + wo . g =
// 2 (n . wo) n_z > 0).
#pragma once

#include <algorithm>
#include <cmath>

#include "odraz/math.h"

namespace odraz::render {

// n, g, wo unit; g on wo's side (wo . g > 0) and n in g's hemisphere.
// Guards: returns n unchanged when it already keeps the reflection up, g
// when wo . g <= 0 or n has no tangential part to bend, never NaN.
inline Vec3 bend_shading_normal(Vec3 n, Vec3 g, Vec3 wo) {
  const float iz = glm::dot(wo, g);
  if (!(iz > 0.0f)) return g;
  const float t = std::min(0.9f * iz, 0.01f);
  const Vec3 r = 2.0f * glm::dot(n, wo) * n - wo;
  if (glm::dot(r, g) >= t) return n;
  const Vec3 tangential = n - glm::dot(n, g) * g;
  const float len = glm::length(tangential);
  if (!(len > 1e-7f)) return g;
  const Vec3 x = tangential / len;
  const float ix = glm::dot(wo, x);
  const float amp = std::sqrt(ix * ix + iz * iz);
  const float delta = std::atan2(ix, iz);
  const float a = std::acos(std::clamp(t / amp, -1.0f, 1.0f));
  const float phi_n = std::atan2(len, glm::dot(n, g));
  const float phi = std::clamp(phi_n, 0.5f * (delta - a), 0.5f * (delta + a));
  const Vec3 bent = std::sin(phi) * x + std::cos(phi) * g;
  const float bl = glm::length(bent);
  return bl > 0.0f && std::isfinite(bl) ? bent / bl : g;
}

struct OrientedNormals {
  Vec3 ng, ns;
};

// The orientation rules (docs/scene-format.md): the shading normal is
// flipped into ng's hemisphere; a two-sided (non-transmissive) material
// flips both to wo's side; then the shading normal is bent on wo's side
// (bend_shading_normal), so that it never disagrees with ng about wo's side
// and wo's mirror reflection stays above the surface. Guard: wo in the
// tangent plane gives ns = ng.
inline OrientedNormals orient_normals(Vec3 ng, Vec3 ns, Vec3 wo, bool two_sided) {
  if (glm::dot(ns, ng) < 0.0f) ns = -ns;
  if (two_sided && glm::dot(wo, ng) < 0.0f) {
    ng = -ng;
    ns = -ns;
  }
  const float side = glm::dot(wo, ng) < 0.0f ? -1.0f : 1.0f;
  return {ng, side * bend_shading_normal(side * ns, side * ng, wo)};
}

}  // namespace odraz::render
