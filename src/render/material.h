// render/material.h: from a scene::Material and a surface point to the
// run-time BSDF the integrator samples: a sum of up to Bsdf::kMaxLobes
// weighted library lobes in one shading frame.
//
// glTF core (pbrMetallicRoughness + KHR_materials_ior/_specular/_transmission/
// _volume/_anisotropy), after the glTF 2.0 specification's BRDF appendix:
//   alpha      = roughness^2 (anisotropy: alpha_t = mix(alpha, 1, s^2) along
//                the rotated anisotropy direction, alpha_b = alpha)
//   metal      = TorranceSparrow(GGX, height-correlated Smith, Schlick F0 = base colour)
//   dielectric = TorranceSparrow(GGX, Schlick F0 = min(((ior-1)/(ior+1))^2 specularColor, 1),
//                tint = specular) + (1 - E_spec(wo)) x base, where
//   base       = (1 - transmission) Lambert(base colour) + transmission x BTDF,
//   f          = metallic x metal + (1 - metallic) x dielectric.
// E_spec(wo) is the directional albedo of the dielectric's specular lobe
// (Fresnel included), tabulated once (GgxAlbedoTable): weighting the layer
// below by 1 - E_spec(wo) makes the dielectric conserve energy exactly,
// a(wo) = E_spec(wo) + (1 - E_spec(wo)) rho <= 1, at the price of
// reciprocity (the weight depends on wo only). See docs/scene-format.md,
// "Material mapping".
//   BTDF with KHR_materials_volume: a solid that refracts, Dielectric(eta = ior,
//     tint_t = base colour) when roughness == 0, else RoughDielectric (its
//     transmission tinted by the base colour); the solid's Fresnel reflection
//     comes from the BTDF lobe itself, so the transmissive share replaces the
//     specular layer (not added to it).
//   BTDF without volume: thin-walled, light passes through unbent, tinted by
//     the base colour: PassThrough (a delta along -wo) when roughness == 0,
//     else ThinRoughTransmission (the GGX lobe of the same alpha mirrored
//     through the surface, so the pass-through is blurred by roughness).
// Layers (KHR_materials_clearcoat over KHR_materials_sheen over all of the
// above): Bsdf::add_layer; each scales what lies below by
// min(1 - E(wo), 1 - E(wi)) of its albedo (odraz/lobes/layered.h). The coat
// is Clearcoat (its own roughness and normal map, CoatComponent), the sheen
// Sheen ("Charlie"). KHR_materials_diffuse_transmission turns the Lambert
// base into DiffuseTransmission (thin; the material is then transmissive).
// ODRAZ_materials_bsdf: the named library lobe with its parameters
// (odraz/lobe_factory.h), in place of the core model; emission and the
// normal map still apply. Lobe "measured" reads its table from "file" (a
// MERL .binary or odraz .csv, odraz/io/merl.h), once per file per Materials.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "geometry/geometry.h"
#include "odraz/bsdf.h"
#include "odraz/dispersion.h"
#include "odraz/frame.h"
#include "odraz/lobe_factory.h"
#include "odraz/lobes/clearcoat.h"
#include "odraz/lobes/conductor.h"
#include "odraz/lobes/dielectric.h"
#include "odraz/lobes/diffuse_transmission.h"
#include "odraz/lobes/iridescent.h"
#include "odraz/lobes/lafortune.h"
#include "odraz/lobes/lambert.h"
#include "odraz/lobes/layered.h"
#include "odraz/lobes/measured.h"
#include "odraz/lobes/mirror.h"
#include "odraz/lobes/modified_phong.h"
#include "odraz/lobes/phong.h"
#include "odraz/lobes/rough_dielectric.h"
#include "odraz/lobes/sheen.h"
#include "odraz/lobes/torrance_sparrow.h"
#include "odraz/lobes/ward.h"
#include "odraz/sampling.h"
#include "render/shading_normals.h"
#include "render/texture.h"
#include "scene/scene.h"

namespace odraz::render {

// Thin-walled transmission: light passes straight through the surface,
//   f(wo, wi) = T delta(wi + wo) / |cos wi|, weight T, no bending, no eta.
// A render-side component (not a library lobe): the glTF thin-walled BTDF.
struct PassThrough {
  Spectrum transmittance{1.0f};

  BsdfFlags flags() const { return is_black(transmittance) ? BsdfFlags::None : BsdfFlags::SpecularTransmission; }
  Spectrum eval(Vec3, Vec3, TransportMode = TransportMode::Radiance) const { return Spectrum(0.0f); }
  float pdf(Vec3, Vec3, TransportMode = TransportMode::Radiance) const { return 0.0f; }
  BsdfSample sample(Vec3 wo, float, Vec2, TransportMode = TransportMode::Radiance) const {
    // Guard: wo in the tangent plane gives the empty sample (make_sample).
    return make_sample(transmittance / std::abs(wo.z), -wo, 1.0f, BsdfFlags::SpecularTransmission, 1.0f);
  }
  Spectrum albedo(Vec3) const { return transmittance; }
};
static_assert(Lobe<PassThrough>);

// Thin-walled rough transmission: a sheet of index-matched microfacets
// scatters light through it without bending it on average; the lobe is the
// microfacet reflection lobe (F = 1) mirrored through the tangent plane,
//   f_t(wo, wi) = T f_r(wo, M wi),  M (x, y, z) = (x, y, -z),
// so its peak is at -wo (M of the mirror direction) and its width is the
// reflection lobe's. pdf and sampling are the reflection lobe's, mirrored
// (M preserves solid angle and |cos|). Reciprocal: f_r(wi, M wo) =
// f_r(M wi, wo) by the lobe's mirror symmetry. Energy: a(wo) = T a_r(wo) <= 1.
struct ThinRoughTransmission {
  TorranceSparrow lobe;  // Fresnel::one(), tint 1
  Spectrum transmittance{1.0f};

  static Vec3 mirror_z(Vec3 w) { return {w.x, w.y, -w.z}; }
  BsdfFlags flags() const {
    if (is_black(transmittance)) return BsdfFlags::None;
    return is_delta(lobe.flags()) ? BsdfFlags::SpecularTransmission : BsdfFlags::GlossyTransmission;
  }
  Spectrum eval(Vec3 wo, Vec3 wi, TransportMode mode = TransportMode::Radiance) const {
    // Guard: only pairs on opposite sides transmit.
    if (!(wo.z * wi.z < 0.0f)) return Spectrum(0.0f);
    return transmittance * lobe.eval(wo, mirror_z(wi), mode);
  }
  float pdf(Vec3 wo, Vec3 wi, TransportMode mode = TransportMode::Radiance) const {
    if (!(wo.z * wi.z < 0.0f)) return 0.0f;
    return lobe.pdf(wo, mirror_z(wi), mode);
  }
  BsdfSample sample(Vec3 wo, float uc, Vec2 u, TransportMode mode = TransportMode::Radiance) const {
    const BsdfSample r = lobe.sample(wo, uc, u, mode);
    // Guard: an empty reflection sample stays empty.
    if (!r.valid()) return {};
    const BsdfFlags kind = r.is_delta() ? BsdfFlags::SpecularTransmission : BsdfFlags::GlossyTransmission;
    return make_sample(transmittance * r.f, mirror_z(r.wi), r.pdf, kind, 1.0f);
  }
};
static_assert(Lobe<ThinRoughTransmission>);

// KHR_materials_iridescence on the interface of a refracting solid (the
// outside is z > 0). A lossless film over a lossless base reflects
// F' = mix(F, F_film, w) and transmits 1 - F' along the same directions as
// the bare interface (parallel layers), so the bare lobe's reflected part is
// scaled by F' / F and its transmitted part by (1 - F') / (1 - F), each at
// the cosine the lobe reads F at: a reflection outside sees air | film |
// ior, one inside ior | film | air; a refraction pair reads the cosine on the
// air side, where the stack's R is the same from either side (lossless
// Stokes relations). Energy: as the bare lobe's (R + T = 1 per facet).
struct InterfaceFilm {
  ThinFilm outside, inside;  // n1 = 1 over the film over eta; n1 = eta over the film over 1
  float weight = 0.0f;       // w
  float eta = 1.5f;
  float wavelength_nm = 0.0f;  // > 0: spectral (the film at that wavelength)

  static InterfaceFilm make(float thickness, float film_ior, float eta, float w, float wavelength_nm) {
    InterfaceFilm f;
    f.outside = ThinFilm::dielectric(thickness, film_ior, eta);
    f.inside = ThinFilm::dielectric(thickness, film_ior, 1.0f);
    f.inside.eta_outside = eta;
    f.weight = w;
    f.eta = eta;
    f.wavelength_nm = wavelength_nm;
    return f;
  }
  Spectrum film(bool from_outside, float c) const {
    const ThinFilm& t = from_outside ? outside : inside;
    return wavelength_nm > 0.0f ? Spectrum(t.reflectance(c, wavelength_nm)) : t.reflectance_rgb(c);
  }
  // F' / F. Guard: F = 0 (index matched) keeps the lobe as it is.
  Spectrum reflection_scale(bool from_outside, float c) const {
    const float f = fresnel_dielectric(from_outside ? c : -c, eta);
    if (!(f > 0.0f)) return Spectrum(1.0f);
    return ((1.0f - weight) * f + weight * film(from_outside, c)) / f;
  }
  // (1 - F') / (1 - F), c on the air side. Guard: F = 1 (nothing transmitted) gives 0.
  Spectrum transmission_scale(float c_air) const {
    const float f = fresnel_dielectric(c_air, eta);
    if (!(f < 1.0f)) return Spectrum(0.0f);
    return glm::max(Spectrum(1.0f) - ((1.0f - weight) * f + weight * film(true, c_air)), Spectrum(0.0f)) / (1.0f - f);
  }
  // The scale of the pair (wo, wi) through a facet of normal m (either orientation).
  Spectrum scale(Vec3 wo, Vec3 wi, Vec3 m) const {
    if (wo.z * wi.z > 0.0f) return reflection_scale(wo.z > 0.0f, 0.5f * (std::abs(glm::dot(wo, m)) + std::abs(glm::dot(wi, m))));
    return transmission_scale(std::abs(glm::dot(wo.z > 0.0f ? wo : wi, m)));
  }
};

// RoughDielectric whose transmitted part is multiplied by `tint_t` (the glTF
// base colour tints transmission only; the library lobe has no tint), with
// an optional InterfaceFilm (KHR_materials_iridescence). The film changes
// eval only; pdf and sampling stay the bare lobe's (valid: the same support).
struct TintedRoughDielectric {
  RoughDielectric lobe;
  Spectrum tint_t{1.0f};
  bool filmed = false;
  InterfaceFilm film;

  BsdfFlags flags() const { return lobe.flags(); }
  Spectrum eval(Vec3 wo, Vec3 wi, TransportMode mode = TransportMode::Radiance) const {
    Spectrum f = lobe.eval(wo, wi, mode);
    if (wo.z * wi.z < 0.0f) f *= tint_t;
    if (filmed && !is_black(f)) {
      // The facet normal the lobe used: the (generalised) half vector.
      const bool refl = wo.z * wi.z > 0.0f;
      const float eo = wo.z > 0.0f ? 1.0f : lobe.eta, ei = wi.z > 0.0f ? 1.0f : lobe.eta;
      const Vec3 h = refl ? wo + wi : eo * wo + ei * wi;
      if (!(glm::dot(h, h) > 0.0f)) return Spectrum(0.0f);  // Guard: as the lobe's
      f *= film.scale(wo, wi, glm::normalize(h));
    }
    return is_valid_radiance(f) ? f : Spectrum(0.0f);
  }
  float pdf(Vec3 wo, Vec3 wi, TransportMode mode = TransportMode::Radiance) const { return lobe.pdf(wo, wi, mode); }
  BsdfSample sample(Vec3 wo, float uc, Vec2 u, TransportMode mode = TransportMode::Radiance) const {
    BsdfSample s = lobe.sample(wo, uc, u, mode);
    if (!s.valid()) return s;
    if (filmed) {
      if (s.is_delta()) return {};  // not a delta lobe here (rough); Guard only
      return make_sample(eval(wo, s.wi, mode), s.wi, s.pdf, s.flags, s.eta);
    }
    if (s.is_transmission()) {
      s.f *= tint_t;
      s.weight *= tint_t;
    }
    return s;
  }
};
static_assert(Lobe<TintedRoughDielectric>);

// The smooth solid's Dielectric under an InterfaceFilm: the delta reflection
// scaled by F' / F(cos_o), the delta refraction by (1 - F') / (1 - F) at the
// air side's cosine; the sampling probabilities stay the bare interface's.
struct FilmedDielectric {
  Dielectric lobe;
  InterfaceFilm film;

  BsdfFlags flags() const { return lobe.flags(); }
  Spectrum eval(Vec3, Vec3, TransportMode = TransportMode::Radiance) const { return Spectrum(0.0f); }
  float pdf(Vec3, Vec3, TransportMode = TransportMode::Radiance) const { return 0.0f; }
  BsdfSample sample(Vec3 wo, float uc, Vec2 u, TransportMode mode = TransportMode::Radiance) const {
    BsdfSample s = lobe.sample(wo, uc, u, mode);
    if (!s.valid()) return s;
    const Spectrum k = s.is_reflection() ? film.reflection_scale(wo.z > 0.0f, std::abs(wo.z))
                                         : film.transmission_scale(std::abs(wo.z > 0.0f ? wo.z : s.wi.z));
    s.f *= k;
    s.weight *= k;
    if (!is_valid_radiance(s.weight) || !is_valid_radiance(s.f)) return {};
    return s;
  }
};
static_assert(Lobe<FilmedDielectric>);

// The clear coat of KHR_materials_clearcoat in its own frame: `frame` is the
// coat's (clearcoatNormalTexture) expressed in the shading frame's local
// coordinates (identity without a coat normal map). The coat lobe is
// evaluated in its frame and its cosine carried over, so that
//   f(wo, wi) |cos_i| = f_coat(wo_c, wi_c) |cos_c,i|
// (the coat keeps its energy in its own frame; like any normal map this is
// not reciprocal where the two normals differ). pdf: the coat's, in solid
// angle (frame independent).
struct CoatComponent {
  Clearcoat lobe;
  Frame frame;             // coat frame in shading-local coordinates
  bool own_frame = false;  // a coat normal map tilts it

  BsdfFlags flags() const { return lobe.flags(); }
  Vec3 to_coat(Vec3 w) const { return own_frame ? frame.to_local(w) : w; }
  Spectrum eval(Vec3 wo, Vec3 wi, TransportMode mode = TransportMode::Radiance) const {
    if (!own_frame) return lobe.eval(wo, wi, mode);
    // Guard: a direction in the shading tangent plane has no cosine to carry over.
    if (wi.z == 0.0f) return Spectrum(0.0f);
    const Vec3 ci = to_coat(wi);
    const Spectrum f = lobe.eval(to_coat(wo), ci, mode) * (std::abs(ci.z) / std::abs(wi.z));
    return is_valid_radiance(f) ? f : Spectrum(0.0f);
  }
  float pdf(Vec3 wo, Vec3 wi, TransportMode mode = TransportMode::Radiance) const {
    return lobe.pdf(to_coat(wo), to_coat(wi), mode);
  }
  BsdfSample sample(Vec3 wo, float uc, Vec2 u, TransportMode mode = TransportMode::Radiance) const {
    if (!own_frame) return lobe.sample(wo, uc, u, mode);
    const BsdfSample s = lobe.sample(to_coat(wo), uc, u, mode);
    if (!s.valid()) return {};
    const Vec3 wi = frame.to_world(s.wi);
    // Guard: the shading tangent plane (as in eval).
    if (wi.z == 0.0f) return {};
    return make_sample(s.f * (std::abs(s.wi.z) / std::abs(wi.z)), wi, s.pdf, s.flags);
  }
  // E_coat at w (shading-local), read at the coat's own cosine.
  float layer_albedo_at(Vec3 w) const { return lobe.layer_albedo(to_coat(w).z); }
};
static_assert(Lobe<CoatComponent>);

// The lobes only the renderer builds (from glTF materials), beside the
// library's registry (odraz/lobe_factory.h), which ODRAZ_materials_bsdf
// materials name.
using RenderOnlyLobes = LobeList<TintedRoughDielectric, PassThrough, ThinRoughTransmission, Measured, CoatComponent,
                                 Sheen, FilmedDielectric>;

template <class A, class B>
struct ConcatLobes;
template <class... A, class... B>
struct ConcatLobes<LobeList<A...>, LobeList<B...>> {
  using type = LobeList<A..., B...>;
};

// Every component a run-time BSDF can hold: every registered lobe, so any
// lobe a scene names renders, and the renderer's own.
using Component = ConcatLobes<LibraryLobes, RenderOnlyLobes>::type::variant;

// A BSDF in world space: up to kMaxLobes components with Spectrum weights,
//   f(wo, wi) = sum_k w_k f_k(wo_local, wi_local),
// in the shading frame `frame` (z = shading normal), plus the geometric
// normal `ng` used to keep light from leaking:
//   a pair (wo, wi) counts only when the geometric and the shading normal
//   agree on whether it is a reflection (same side) or a transmission;
//   otherwise f = 0, pdf = 0 and sample() returns the empty sample.
// sample() picks component k with probability p_k (proportional to the
// selection weights given to add()), then:
//   delta sample:      f = w_k f_k, pdf = p_k pdf_k, weight = w_k weight_k / p_k
//   non-delta sample:  f = sum over non-delta j of w_j f_j, pdf = sum p_j pdf_j
// (the one-sample MIS of the components' strategies, balance heuristic).
// Layers (KHR_materials_clearcoat, _sheen): add_layer() adds a top layer
// (CoatComponent or Sheen); every component added after it lies below it and
// is scaled by albedo_scaling(E(wo), E(wi)) of each layer above it
// (odraz/lobes/layered.h), E the layer's albedo; its selection weight by
// 1 - E(wo). Delta samples of a layered component carry the same factor.
// Directions are world-space unit vectors; wo points to the viewer.
class Bsdf {
 public:
  static constexpr int kMaxLobes = 6;
  static constexpr int kMaxLayers = 2;

  Frame frame;
  Vec3 ng{0.0f, 0.0f, 1.0f};  // geometric normal (oriented as the material code decided)

  // Guard: a zero weight, a black lobe or a full BSDF ignores the component.
  void add(const Component& c, Spectrum weight, float selection_weight);
  // A top layer (CoatComponent or Sheen) seen from wo_local (shading-local);
  // the components added afterwards lie below it. Guard: a black layer, a
  // full BSDF or more than kMaxLayers layers adds nothing.
  void add_layer(const Component& top, float selection_weight, Vec3 wo_local);
  // Call once after the last add(): builds the selection probabilities.
  void finalize();
  // Removes every component (the frame is left as it is).
  void clear() {
    count_ = 0;
    layer_count_ = 0;
    flags_ = BsdfFlags::None;
  }
  int layer_count() const { return layer_count_; }

  int count() const { return count_; }
  BsdfFlags flags() const { return flags_; }
  bool has_non_delta() const { return is_non_delta(flags_); }
  bool empty() const { return count_ == 0; }
  const Component& component(int k) const { return lobes_[size_t(k)]; }
  Spectrum weight(int k) const { return weights_[size_t(k)]; }
  float probability(int k) const { return prob_[size_t(k)]; }

  Spectrum eval(Vec3 wo, Vec3 wi) const;
  float pdf(Vec3 wo, Vec3 wi) const;
  // The sample's wi is in WORLD space; eta is the component's relative IOR.
  BsdfSample sample(Vec3 wo, float uc, Vec2 u) const;

 private:
  // Only the first count_ entries are meaningful; no value-initialisation
  // (a Bsdf is built per path vertex, so zeroing it all would cost).
  std::array<Component, kMaxLobes> lobes_;
  std::array<Spectrum, kMaxLobes> weights_;
  std::array<float, kMaxLobes> select_;  // un-normalised selection weights
  std::array<float, kMaxLobes> prob_;
  std::array<float, kMaxLobes + 1> cdf_;
  std::array<uint8_t, kMaxLobes> depth_;        // layers above each component
  std::array<int, kMaxLayers> layer_lobe_;      // the component index of each layer
  std::array<float, kMaxLayers> layer_e_o_;     // E of each layer at wo
  int count_ = 0;
  int layer_count_ = 0;
  BsdfFlags flags_ = BsdfFlags::None;

  // scale[d] = product over the layers j < d of albedo_scaling(E_j(wo), E_j(wi)).
  void layer_scales(Vec3 wi_local, float scale[kMaxLayers + 1]) const;
};

// Directional albedo of the GGX (height-correlated Smith) reflection lobe,
// tabulated on a 32 x 32 grid of (cos theta_o, r = sqrt(alpha)) and linearly
// interpolated:  E(mu, alpha; F) = F0 E1 + (F90 - F0) E5 for the Schlick
// Fresnel F = F0 + (F90 - F0)(1 - wo.h)^5, where E1 is the albedo with F = 1
// and E5 the one with F = (1 - wo.h)^5. Computed once per process with 4096
// Owen-scrambled Sobol samples of the lobe per entry (quasi-Monte Carlo
// error ~1e-4).
class GgxAlbedoTable {
 public:
  static constexpr int kSize = 32;
  static const GgxAlbedoTable& get();
  float e1(float cos_o, float alpha) const { return lookup(e1_, cos_o, alpha); }
  float e5(float cos_o, float alpha) const { return lookup(e5_, cos_o, alpha); }
  Spectrum albedo(float cos_o, float alpha, Spectrum f0, float f90) const {
    const float a = e1(cos_o, alpha), b = e5(cos_o, alpha);
    return f0 * a + (Spectrum(f90) - f0) * b;
  }

 private:
  GgxAlbedoTable();
  static float lookup(const std::array<float, kSize * kSize>& t, float cos_o, float alpha);
  std::array<float, kSize * kSize> e1_{}, e5_{};  // [mu index * kSize + r index]
};

// What the integrator needs to know of a material besides its BSDF.
struct MaterialInfo {
  bool transmissive = false;   // has a transmission component: no two-sided flip of normals
  bool has_volume = false;     // transmission into a solid (KHR_materials_volume)
  Spectrum sigma_a{0.0f};      // absorption coefficient inside (1/m), Beer-Lambert
  bool emissive = false;       // emits light (emissive factor or texture not black)
  bool double_sided = false;   // emits from both faces
  bool textured = false;       // any texture
  bool custom = false;         // ODRAZ_materials_bsdf
  bool needs_tangent = false;  // normal map, anisotropy, or an anisotropic custom lobe
  bool has_delta = false;      // may produce delta components
  bool alpha_tested = false;   // alphaMode MASK or BLEND: parts of the surface are see-through
  bool dispersive = false;     // KHR_materials_dispersion > 0 on a refracting solid: ior depends on the wavelength
  bool unlit = false;          // KHR_materials_unlit: no BSDF; emitted() gives the base colour (not an area light)
  bool iridescent = false;     // KHR_materials_iridescence: thin-film Fresnel (spectral transport follows one wavelength there)
  bool coated_emission = false;  // emissive under a KHR_materials_clearcoat: emission dimmed by 1 - c F_coat
  // Lobe types the material can produce (scene analysis, render/integrator.h).
  bool diffuse = false;             // a diffuse (Lambert-like) reflection lobe
  bool glossy = false;              // a non-delta, non-diffuse lobe (microfacet, Phong, Ward, ...)
  bool delta_reflection = false;    // a smooth (delta) reflection: mirror, smooth metal or dielectric
  bool delta_transmission = false;  // a delta transmission (smooth glass, thin-walled pass-through)
  bool rough_transmission = false;  // a rough (glossy) transmission
  bool refraction = false;          // transmission into a solid (bends rays; total internal reflection)
  bool anisotropic = false;         // azimuth-dependent lobe (needs the tangent frame)
  bool normal_mapped = false;       // a normal texture
  // Exactly Lambert(lambert_rho) everywhere, rho constant (no texture, normal
  // map or alpha) up to the COLOR_0 vertex colour of a core material: the
  // specialised kernels evaluate rho x COLOR_0 / pi directly.
  bool lambert = false;
  Spectrum lambert_rho{0.0f};
};

// The BSDF of a constant Lambert material at a hit, in the same frame and
// under the same light-leak rules as Bsdf (see Materials::bsdf):
//   f = rho / pi when (wo.ng)(wi.ng) > 0 and (wo.n)(wi.n) > 0, else 0;
//   sampling: cosine-weighted about n on wo's side, pdf = |cos| / pi.
// The interface the integrator uses from Bsdf, without the component loop.
class LambertBsdf {
 public:
  Frame frame;
  Vec3 ng{0.0f, 0.0f, 1.0f};
  Spectrum rho{0.0f};

  bool empty() const { return is_black(rho); }
  bool has_non_delta() const { return !is_black(rho); }
  // Whether (wo, wi) is a reflection on both the geometric and the shading side.
  bool reflects(Vec3 wo, Vec3 wi) const {
    const float g = glm::dot(wo, ng) * glm::dot(wi, ng), s = glm::dot(wo, frame.n) * glm::dot(wi, frame.n);
    return g > 0.0f && s > 0.0f;
  }
  Spectrum eval(Vec3 wo, Vec3 wi) const { return reflects(wo, wi) ? rho * kInvPi : Spectrum(0.0f); }
  float pdf(Vec3 wo, Vec3 wi) const {
    return reflects(wo, wi) ? cosine_hemisphere_pdf(std::abs(glm::dot(wi, frame.n))) : 0.0f;
  }
  // eval and pdf at once (next-event estimation needs both): one side test.
  Spectrum eval(Vec3 wo, Vec3 wi, float* pdf_out) const {
    if (!reflects(wo, wi)) {
      *pdf_out = 0.0f;
      return Spectrum(0.0f);
    }
    *pdf_out = cosine_hemisphere_pdf(std::abs(glm::dot(wi, frame.n)));
    return rho * kInvPi;
  }
  // The sample's wi is in WORLD space (as Bsdf::sample).
  [[gnu::always_inline]] BsdfSample sample(Vec3 wo, float, Vec2 u) const {
    const float cos_o = glm::dot(wo, frame.n);
    // Guard: wo in the tangent plane or a black rho gives the empty sample.
    if (cos_o == 0.0f || is_black(rho)) return {};
    Vec3 wl = sample_cosine_hemisphere(u);
    // Guard: a direction in the tangent plane has no density.
    if (!(wl.z > 0.0f)) return {};
    if (cos_o < 0.0f) wl.z = -wl.z;
    BsdfSample s;
    s.wi = frame.to_world(wl);
    // Light-leak rule: the reflection must stay on wo's geometric side.
    if (!(glm::dot(wo, ng) * glm::dot(s.wi, ng) > 0.0f)) return {};
    // Cosine sampling: weight = f |cos| / pdf = rho exactly.
    s.f = rho * kInvPi;
    s.pdf = cosine_hemisphere_pdf(std::abs(wl.z));
    s.weight = rho;
    s.flags = BsdfFlags::DiffuseReflection;
    return s;
  }
};

// In words, the library lobes a material maps to (for `odraz info`), e.g.
// "torrance-sparrow (GGX alpha 0.25, Schlick F0 = base colour x 1) + lambert
// (base colour) weighted by 1 - E_spec(wo)". Follows Materials::bsdf().
std::string describe_lobes(const scene::Material& m);

// Render-wide material choices (the accuracy-versus-time study's knobs).
//   exact_fresnel  the glTF mapping's dielectric specular lobe (metallic 0,
//                  white specular colour) uses the exact dielectric Fresnel
//                  of its ior instead of Schlick's approximation; metals and
//                  metal/dielectric blends keep Schlick (glTF gives no
//                  complex IOR), and the 1 - E_spec(wo) weight of the layer
//                  below still comes from the Schlick albedo table.
//   sampling       how every GGX/Beckmann lobe (core and ODRAZ custom
//                  torrance-sparrow, rough-dielectric) samples microfacet
//                  normals: visible normals (default) or the full distribution.
struct MaterialOptions {
  bool exact_fresnel = false;
  MicrofacetSampling sampling = MicrofacetSampling::VisibleNormals;
};

class Materials {
 public:
  // Validates every material (ODRAZ_materials_bsdf lobes and their
  // parameters; throws odraz::InputError naming the file and the material).
  // Keeps references to `scene` and `textures`, which must outlive it.
  Materials(const scene::Scene& scene, const Textures& textures, const MaterialOptions& options = {});

  // Index -1 is the default material (glTF's: white, metallic 1, roughness 1).
  const MaterialInfo& info(int material) const;

  // The BSDF at a hit. wo: unit world direction towards the viewer.
  // Orientation (light-leak rules, documented in docs/scene-format.md):
  //   ng = the geometric normal (front face = counter-clockwise winding);
  //   the shading normal is flipped into ng's hemisphere;
  //   non-transmissive materials are two-sided: both are flipped to wo's side;
  //   the shading normal is bent towards ng until wo's mirror reflection
  //   stays above the surface (render/shading_normals.h: no dark rims, no
  //   leaks).
  // wavelength_nm > 0 (spectral transport): a dispersive material's ior is
  // its Cauchy law n(wavelength_nm) (odraz/dispersion.h) instead of n_d;
  // 0: the material's ior as given.
  void bsdf(const geometry::Hit& hit, const geometry::SurfacePoint& sp, Vec3 wo, Bsdf* out,
            float wavelength_nm = 0.0f) const;

  // Emitted radiance towards wo (world, unit): emissive x strength x texture,
  // from the front face only unless the material is double-sided.
  Spectrum emitted(const geometry::SurfacePoint& sp, Vec3 wo) const;
  // Emission regardless of side (light sampling applies the side itself).
  // Not dimmed by a clear coat: see coat_emission_factor.
  Spectrum emission(int material, const Vec2 uv[2]) const;
  // KHR_materials_clearcoat dims the emission below it (the extension's
  // "Emission" section): L_e x (1 - c F_coat(cos_o)), c = clearcoatFactor x
  // texture R, F_coat the coat's exact dielectric Fresnel (IOR 1.5), cos_o
  // the cosine between the emitted direction and the geometric normal (the
  // light sampler knows no other; a coat normal map is not taken into
  // account here). 1 for a material without a coat. emitted() applies it.
  float coat_emission_factor(int material, const Vec2 uv[2], float cos_o) const;
  // Average emission over the material's texture (light selection power).
  Spectrum mean_emission(int material) const;

  // Opacity at a surface point (glTF alpha = baseColorFactor.a x texture A):
  // OPAQUE 1; MASK 1 where alpha >= alphaCutoff, else 0; BLEND alpha.
  // A ray that is not stopped passes through unchanged (cut-outs, foliage).
  float opacity(const geometry::SurfacePoint& sp) const;

  // World-space tangent (xyz) and handedness (w) at a hit: the vertex tangent
  // when the primitive has TANGENT, else generated per triangle from the
  // derivatives of `uv_set` with respect to position (dp/du), handedness such
  // that B = w cross(N, T) points towards decreasing v (glTF: +Y of a normal
  // map is "up" in the image). Guard: degenerate uvs give an arbitrary
  // tangent orthogonal to N with w = 1.
  glm::vec4 tangent(const geometry::Hit& hit, const geometry::SurfacePoint& sp, int uv_set) const;

  const Textures& textures() const { return textures_; }

  // Emits (MaterialInfo::emissive), inline for the kernels.
  bool emissive(int material) const { return fast_[fast_index(material)].emissive; }
  // The constant-Lambert BSDF (MaterialInfo::lambert) at a hit, oriented as
  // bsdf() orients a non-transmissive material's frame (two-sided).
  void lambert_bsdf(const geometry::SurfacePoint& sp, Vec3 wo, LambertBsdf* out) const {
    const OrientedNormals n = orient_normals(sp.geometric_normal, sp.shading_normal, wo, true);
    out->ng = n.ng;
    out->frame = Frame::from_normal(n.ns);
    const Fast& f = fast_[fast_index(sp.material)];
    // COLOR_0 multiplies a core material's base colour (as in bsdf()).
    // (The loader guarantees finite colours; clamped to [0, 1] as the base colour is.)
    out->rho = f.vertex_color ? glm::clamp(f.rho * Spectrum(sp.color), Spectrum(0.0f), Spectrum(1.0f)) : f.rho;
  }

 private:
  struct Entry {
    scene::Material m;
    MaterialInfo info;
    Component custom_lobe;  // ODRAZ_materials_bsdf
    CauchyIor cauchy;       // n(lambda) of a dispersive material
    Spectrum custom_diffuse{0.0f};  // its optional "diffuse" Lambert term
    // glTF core layers (Materials::bsdf): a clear coat (coat_smooth: it may
    // be a delta somewhere), a sheen, a diffuse transmission.
    bool coat = false, coat_smooth = false, sheen = false, diffuse_transmission = false;
    bool iridescence = false;  // KHR_materials_iridescence on a specular layer
  };
  const Entry& entry(int material) const;
  // The "measured" lobe of a material: its table loaded once per file.
  Measured measured_lobe(const scene::Material& m, const std::string& label);
  void core_bsdf(const Entry& e, const geometry::SurfacePoint& sp, const Frame& frame, Vec3 wo_local,
                 Bsdf* out) const;

  // Per material, what the specialised kernels read per hit (index 0: the
  // default material, i + 1: material i).
  struct Fast {
    Spectrum rho{0.0f};  // lambert_rho
    bool emissive = false;
    bool vertex_color = false;  // rho is multiplied by COLOR_0 (core glTF materials; not ODRAZ_materials_bsdf)
  };
  size_t fast_index(int material) const {
    return material < 0 || size_t(material) + 1 >= fast_.size() ? 0 : size_t(material) + 1;
  }

  const scene::Scene& scene_;
  const Textures& textures_;
  MaterialOptions options_;
  std::vector<Entry> entries_;
  Entry default_;
  std::vector<Fast> fast_;
  std::map<std::string, std::unique_ptr<const MeasuredBrdf>> measured_tables_;  // by resolved path
};

}  // namespace odraz::render
