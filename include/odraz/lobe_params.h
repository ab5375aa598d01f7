// odraz/lobe_params.h: parameter groups that several lobes share, read
// through ParamReader (odraz/params.h) so that each lobe's from_params() is
// both its constructor from names and values and its parameter list:
//   albedo     a number, r,g,b or a preset name (odraz/presets/albedo.h)
//   fresnel    none | dielectric (eta) | conductor (metal or n, k) | schlick (f0)
//   alpha      alpha | alpha_x, alpha_y | roughness (alpha = roughness^2)
//   microfacet distribution, masking and sampling
#pragma once

#include <string>

#include "odraz/fresnel.h"
#include "odraz/microfacet.h"
#include "odraz/params.h"
#include "odraz/presets/albedo.h"
#include "odraz/presets/metals.h"

namespace odraz::lobe_params {

// An albedo given as a number, r,g,b, or a preset name.
inline Spectrum albedo(ParamReader& p, const param::Colour& d) {
  p.document(d.name, ParamReader::format(d.fallback),
             "[" + ParamReader::format(d.lo) + ", " + ParamReader::format(d.hi) +
                 "], r,g,b or a preset (fresh-snow, grass, ...)",
             d.help);
  const ParamValue* v = p.raw(std::string(d.name));
  if (!v) return Spectrum(d.fallback);
  if (!v->text.empty()) {
    if (auto preset = albedo_preset(v->text)) return *preset;
    p.fail(std::string(d.name), "is not a number, an r,g,b triple or an albedo preset name: '" + v->text + "'");
  }
  return p.get(d);
}

// Complex IOR from `metal` (a preset name) or `n` and `k` (r,g,b each).
inline ConductorIor conductor_ior(ParamReader& p, const std::string& fallback_metal) {
  constexpr param::Text kMetal{"metal", "gold | silver | copper | aluminium (or n and k)"};
  constexpr param::Colour kN{"n", 1.5f, 1e-4f, 1e3f, "real part of the complex IOR (instead of metal)"};
  constexpr param::Colour kK{"k", 0.0f, 0.0f, 1e3f, "imaginary part of the complex IOR"};
  std::string metal = p.get(kMetal);
  if (metal.empty() && !p.has("n")) metal = fallback_metal;
  if (p.describing()) p.get(kN), p.get(kK);
  if (!metal.empty()) {
    if (p.has("n") || p.has("k")) p.fail("give either metal or n and k, not both");
    if (auto ior = metal_preset(metal)) return *ior;
    p.fail("metal", "is not a known metal: '" + metal + "' (gold, silver, copper, aluminium)");
  }
  return {p.get(kN), p.get(kK)};
}

// The Fresnel term of a mirror or a microfacet lobe; `fallback` is the
// default kind (its position in kFresnelKinds' options).
enum class FresnelChoice { None, Dielectric, Conductor, Schlick };
inline Fresnel fresnel(ParamReader& p, std::string_view fallback) {
  const param::Choice kind{"fresnel", fallback, "none|dielectric|conductor exact|schlick",
                           "the Fresnel term: dielectric (eta), conductor (metal or n, k), schlick (f0)"};
  constexpr param::Number kEta{"eta", 1.5f, 1e-3f, 1e3f, "dielectric Fresnel: relative IOR"};
  constexpr param::Colour kF0{"f0", 0.04f, 0.0f, 1.0f, "schlick: reflectance at normal incidence (or metal / n, k)"};
  const auto k = FresnelChoice(p.get(kind));
  if (p.describing()) {
    p.get(kEta), p.get(kF0), conductor_ior(p, "gold");
    return Fresnel::one();
  }
  switch (k) {
    case FresnelChoice::None: return Fresnel::one();
    case FresnelChoice::Dielectric: return Fresnel::dielectric(p.get(kEta));
    case FresnelChoice::Conductor: {
      const ConductorIor ior = conductor_ior(p, "gold");
      return Fresnel::conductor(ior.n, ior.k);
    }
    case FresnelChoice::Schlick: {
      if (p.has("f0")) return Fresnel::schlick(p.get(kF0));
      const ConductorIor ior = conductor_ior(p, "gold");
      return Fresnel::schlick(Spectrum(fresnel_f0(ior.n.r, ior.k.r), fresnel_f0(ior.n.g, ior.k.g),
                                       fresnel_f0(ior.n.b, ior.k.b)));
    }
  }
  return Fresnel::one();
}

// alpha_x / alpha_y, or alpha (isotropic), or roughness (alpha = roughness^2).
inline void alpha(ParamReader& p, float fallback, float* ax, float* ay) {
  constexpr param::Number kRoughness{"roughness", 0.5f, 0.0f, 100.0f, "perceptual roughness: alpha = roughness^2"};
  const param::Number kAlpha{"alpha", fallback, 0.0f, 1e4f, "isotropic roughness alpha"};
  if (p.has("roughness")) {
    if (p.has("alpha") || p.has("alpha_x") || p.has("alpha_y")) p.fail("give roughness or alpha, not both");
    *ax = *ay = roughness_to_alpha(p.get(kRoughness));
    return;
  }
  const float a = p.get(kAlpha);
  *ax = p.get(param::Number{"alpha_x", a, 0.0f, 1e4f, "roughness along the tangent (default: alpha)"});
  *ay = p.get(param::Number{"alpha_y", a, 0.0f, 1e4f, "roughness along the bitangent (default: alpha)"});
  if (p.describing()) p.get(kRoughness);
}

inline MicrofacetDistribution distribution(ParamReader& p, float fallback_alpha) {
  constexpr param::Choice kDistribution{"distribution", "ggx", "ggx|beckmann", "the microfacet normal distribution"};
  float ax, ay;
  alpha(p, fallback_alpha, &ax, &ay);
  return p.get(kDistribution) == 0 ? MicrofacetDistribution::ggx(ax, ay) : MicrofacetDistribution::beckmann(ax, ay);
}

inline MaskingKind masking(ParamReader& p, bool allow_vcavity) {
  static constexpr MaskingKind kKinds[] = {MaskingKind::SmithHeightCorrelated, MaskingKind::SmithSeparable,
                                           MaskingKind::VCavity};
  const param::Choice kMasking{
      "masking", "smith-correlated",
      allow_vcavity ? "smith-correlated height-correlated|smith-separable smith separable|v-cavity"
                    : "smith-correlated height-correlated|smith-separable smith separable",
      "the masking-shadowing function"};
  return kKinds[p.get(kMasking)];
}

inline MicrofacetSampling sampling(ParamReader& p) {
  constexpr param::Choice kSampling{"sampling", "visible-normals", "visible-normals vndf|full full-distribution",
                                    "importance sampling of the visible normals or the full distribution"};
  return p.get(kSampling) == 0 ? MicrofacetSampling::VisibleNormals : MicrofacetSampling::FullDistribution;
}

}  // namespace odraz::lobe_params
