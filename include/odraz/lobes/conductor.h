// odraz/lobes/conductor.h: a smooth conductor (delta reflection, no
// transmission: whatever is not reflected is absorbed).
//
//   w_r = (-wo.x, -wo.y, wo.z)
//   f(wo, wi) = F(theta_o) delta(wi - w_r) / |cos theta_i|
//   F = exact complex-IOR Fresnel per channel (fresnel_conductor, eta = n + i k
//       relative to the outside medium), or Schlick's F0 + (1 - F0)(1 - cos)^5
//   a(wo) = F(theta_o)
// The Fresnel kind is a run-time choice so that the accuracy study can
// compare the cost and error of Schlick with the exact term on one metal.
#pragma once

#include <string>
#include <string_view>

#include "odraz/lobe_params.h"
#include "odraz/bsdf.h"
#include "odraz/fresnel.h"
#include "odraz/lobes/mirror.h"
#include "odraz/presets/metals.h"

namespace odraz {

struct Conductor {
  static constexpr std::string_view name = "conductor";

  // FresnelKind::Conductor (exact, uses n and k) or FresnelKind::Schlick
  // (uses f0). Default: copper, exact.
  Fresnel fresnel = Fresnel::conductor(kMetalPresets[2].ior().n, kMetalPresets[2].ior().k);

  static constexpr std::string_view summary = "a smooth metal: a mirror weighted by the conductor Fresnel term";
  static Conductor from_params(ParamReader& p) {
    Conductor c;
    c.fresnel = lobe_params::fresnel(p, "conductor");
    if (!p.describing() && c.fresnel.kind != FresnelKind::Conductor && c.fresnel.kind != FresnelKind::Schlick)
      p.fail("fresnel", "must be conductor (exact) or schlick");
    return c;
  }

  static Conductor exact(Spectrum n, Spectrum k) { return {Fresnel::conductor(n, k)}; }
  static Conductor exact(const ConductorIor& ior) { return exact(ior.n, ior.k); }
  static Conductor schlick(Spectrum f0) { return {Fresnel::schlick(f0)}; }
  // Schlick with F0 taken from the complex IOR, ((n-1)^2 + k^2) / ((n+1)^2 + k^2):
  // the same metal as exact(n, k) at normal incidence.
  static Conductor schlick(Spectrum n, Spectrum k) {
    return schlick(Spectrum(fresnel_f0(n.r, k.r), fresnel_f0(n.g, k.g), fresnel_f0(n.b, k.b)));
  }
  static Conductor schlick(const ConductorIor& ior) { return schlick(ior.n, ior.k); }

  // Empty when valid: the kind must be Conductor or Schlick, n > 0, k >= 0
  // (k = 0 is allowed: a dielectric-like reflectance with the refracted part
  // absorbed), f0 in [0, 1].
  std::string check() const {
    if (fresnel.kind != FresnelKind::Conductor && fresnel.kind != FresnelKind::Schlick)
      return problem(name, "Fresnel kind must be Conductor (exact) or Schlick");
    return fresnel.check(name);
  }

  BsdfFlags flags() const { return BsdfFlags::SpecularReflection; }

  // The smooth conductor is a mirror whose reflectance is this Fresnel term;
  // it shares the mirror's sampling and guards.
  Mirror as_mirror() const { return {fresnel, Spectrum(1.0f)}; }

  // F(|cos theta|): symmetric under flipping both directions below the surface.
  Spectrum reflectance_at(float cos_o) const { return as_mirror().reflectance_at(cos_o); }

  Spectrum eval(Vec3, Vec3, TransportMode = TransportMode::Radiance) const { return Spectrum(0.0f); }
  float pdf(Vec3, Vec3, TransportMode = TransportMode::Radiance) const { return 0.0f; }

  // Guard (the mirror's): wo in the tangent plane or degenerate gives the
  // empty sample; so does a cos so small that F / |cos| overflows.
  BsdfSample sample(Vec3 wo, float uc, Vec2 u, TransportMode mode = TransportMode::Radiance) const {
    return as_mirror().sample(wo, uc, u, mode);
  }

  Spectrum albedo(Vec3 wo) const { return as_mirror().albedo(wo); }
};

static_assert(Lobe<Conductor>);
static_assert(HasAnalyticAlbedo<Conductor>);

}  // namespace odraz
