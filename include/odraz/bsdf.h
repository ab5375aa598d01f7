// odraz/bsdf.h: what every lobe shares: flags, transport mode, the sample
// record, and the Lobe concept the renderer, the checks and the CLI rely on.
//
// A lobe is a small value type in the local shading frame (odraz/math.h):
//   BsdfFlags flags() const;
//   Spectrum eval(Vec3 wo, Vec3 wi, TransportMode mode = Radiance) const;
//       f(wo, wi), NOT multiplied by the cosine; zero for delta lobes.
//   BsdfSample sample(Vec3 wo, float uc, Vec2 u, TransportMode mode = Radiance) const;
//       uc chooses among components (reflect/refract, sum of lobes), u warps.
//   float pdf(Vec3 wo, Vec3 wi, TransportMode mode = Radiance) const;
//       solid-angle density of sample() producing wi; zero for delta lobes.
// and optionally `Spectrum albedo(Vec3 wo) const` when a closed form exists
// (odraz/albedo.h estimates it otherwise).
//
// Reflection lobes are symmetric under flipping both directions to z < 0
// (they use |cos theta|), so a renderer may hand them either side.
// Transmissive lobes define eta = eta_inside / eta_outside where "outside" is
// the z > 0 side.
#pragma once

#include <concepts>
#include <cstdint>

#include "odraz/math.h"
#include "odraz/problem.h"
#include "odraz/spectrum.h"

namespace odraz {

enum class BsdfFlags : uint32_t {
  None = 0,
  Reflection = 1u << 0,
  Transmission = 1u << 1,
  Diffuse = 1u << 2,
  Glossy = 1u << 3,
  Specular = 1u << 4,  // a Dirac delta: eval() and pdf() are zero
  NonPhysical = 1u << 5,  // violates reciprocity or energy conservation (original Phong)
  DiffuseReflection = Diffuse | Reflection,
  DiffuseTransmission = Diffuse | Transmission,
  GlossyReflection = Glossy | Reflection,
  GlossyTransmission = Glossy | Transmission,
  SpecularReflection = Specular | Reflection,
  SpecularTransmission = Specular | Transmission,
  All = Diffuse | Glossy | Specular | Reflection | Transmission,
};

constexpr BsdfFlags operator|(BsdfFlags a, BsdfFlags b) {
  return static_cast<BsdfFlags>(static_cast<uint32_t>(a) | static_cast<uint32_t>(b));
}
constexpr BsdfFlags operator&(BsdfFlags a, BsdfFlags b) {
  return static_cast<BsdfFlags>(static_cast<uint32_t>(a) & static_cast<uint32_t>(b));
}
constexpr BsdfFlags& operator|=(BsdfFlags& a, BsdfFlags b) { return a = a | b; }
// True when any bit of `bits` is set in `f`.
constexpr bool has(BsdfFlags f, BsdfFlags bits) { return (f & bits) != BsdfFlags::None; }
constexpr bool is_delta(BsdfFlags f) { return has(f, BsdfFlags::Specular); }
// A lobe that has at least one non-delta component (worth light sampling).
constexpr bool is_non_delta(BsdfFlags f) { return has(f, BsdfFlags::Diffuse | BsdfFlags::Glossy); }

// Radiance: the path carries radiance from lights to the camera (camera paths).
// Importance: it carries importance (light paths); refraction then skips the
// 1/eta^2 radiance compression (Veach 1997, section 5.2).
enum class TransportMode { Radiance, Importance };

struct BsdfSample {
  Spectrum f{0.0f};       // f(wo, wi); for a delta sample the delta's coefficient / |cos wi|
  Vec3 wi{0.0f};          // sampled direction, local frame
  float pdf = 0.0f;       // solid-angle pdf; for a delta sample the discrete probability of choosing it
  Spectrum weight{0.0f};  // f |cos wi| / pdf, what a path throughput is multiplied by
  BsdfFlags flags = BsdfFlags::None;  // flags of the component that was sampled
  float eta = 1.0f;       // relative IOR across the surface along wi (1 for reflection)

  bool valid() const { return pdf > 0.0f; }
  bool is_delta() const { return odraz::is_delta(flags); }
  bool is_reflection() const { return has(flags, BsdfFlags::Reflection); }
  bool is_transmission() const { return has(flags, BsdfFlags::Transmission); }
};

// Builds a sample and its weight. Guard: a non-positive or non-finite pdf, a
// non-finite f or a degenerate direction yields the empty sample, so callers
// only ever see finite weights.
inline BsdfSample make_sample(Spectrum f, Vec3 wi, float pdf, BsdfFlags flags, float eta = 1.0f) {
  if (!(pdf > 0.0f) || !std::isfinite(pdf) || !is_valid_radiance(f) || !is_finite(wi) || wi.z == 0.0f)
    return {};
  BsdfSample s;
  s.f = f;
  s.wi = wi;
  s.pdf = pdf;
  s.weight = f * (std::abs(wi.z) / pdf);
  if (!is_valid_radiance(s.weight)) return {};
  s.flags = flags;
  s.eta = eta;
  return s;
}

template <class L>
concept Lobe = requires(const L& lobe, Vec3 w, float uc, Vec2 u, TransportMode mode) {
  { lobe.flags() } -> std::same_as<BsdfFlags>;
  { lobe.eval(w, w, mode) } -> std::same_as<Spectrum>;
  { lobe.sample(w, uc, u, mode) } -> std::same_as<BsdfSample>;
  { lobe.pdf(w, w, mode) } -> std::same_as<float>;
};

template <class L>
concept HasAnalyticAlbedo = requires(const L& lobe, Vec3 w) {
  { lobe.albedo(w) } -> std::same_as<Spectrum>;
};

}  // namespace odraz
