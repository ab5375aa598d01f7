// render/integrator.h: Monte Carlo estimators of the rendering equation
//   L_o(x, wo) = L_e(x, wo) + integral f(x, wo, wi) L_i(x, wi) |cos theta_i| dwi.
//
// `path` (unidirectional path tracing): at every vertex with a non-delta
// component, one light sample (next-event estimation, a light chosen by
// power) and one BSDF sample, combined by multiple importance sampling with
// the power heuristic (Veach 1997):
//   NEE   contribution  beta f L_e |cos| / p_light  x  p_light^2 / (p_light^2 + p_bsdf^2)
//   BSDF  ray hitting an emitter (area light or environment):
//                       beta L_e  x  p_bsdf^2 / (p_bsdf^2 + p_light^2)
// where both densities are per unit solid angle at the previous vertex and
// p_light includes the light's selection probability. Delta lights get no
// BSDF strategy (weight 1); after a delta BSDF sample (mirror, smooth glass)
// there is no light strategy, so emission found by it counts fully.
// Russian roulette from bounce rr_depth on: survive with
//   q = clamp(max_c(beta_c x eta_scale), 0.05, 0.95), and divide beta by q
// (unbiased); eta_scale undoes the radiance-mode 1/eta^2 of refractions so
// paths inside glass are not killed for it. max_depth bounds the number of
// scattering events (64 by default). Refraction's radiance scaling is the
// lobe's (TransportMode::Radiance).
// Alpha (glTF alphaMode MASK / BLEND): where a surface is not opaque the
// ray passes through it unchanged (MASK: alpha < alphaCutoff; BLEND: with
// probability 1 - alpha), without counting a bounce; shadow rays are
// attenuated by (1 - alpha) of every see-through surface they cross (the
// expected value of the same choice), so light sampling and BSDF sampling
// still see the same scene.
// Volumes: after a refraction into a material with KHR_materials_volume the
// path is inside its medium until the next refraction out of it; each
// segment inside multiplies beta by exp(-sigma_a t) (Beer-Lambert), shadow
// rays too. Nested volumes are not tracked (one medium at a time).
// Normals: see Materials::bsdf and Bsdf (render/material.h): a reflection
// must stay on wo's side of the geometric normal, a transmission must cross
// it; contributions that the shading normal would put on the other side are
// zero.
//
// `direct`: the same estimator with max_depth = 1 (emission seen directly,
// plus one bounce of direct light with the same MIS).
// Debug views: `albedo` (the first hit's directional albedo, estimated by
// one BSDF sample per camera sample), `normal` (shading normal as RGB
// 0.5 + 0.5 n), `depth` (camera-space z distance; 0 where nothing is hit).
//
// Kernels: trace_path is a template over a compile-time feature set
// (Features::has_delta, has_transmission, has_env, has_env_map,
// has_punctual, has_area_lights, has_textures, has_volumes, has_alpha,
// has_dispersion) and the sampler
// type, so a kernel specialised for a scene compiles away what the scene does
// not use; no virtual call or std::function per sample. select_kernel()
// picks the kernel from SceneFeatures: the first of LambertSkyFeatures,
// LambertLightsFeatures, LambertEnvFeatures, OpaqueEnvFeatures, OpaqueFeatures,
// TransmissionFeatures, TransmissionVolumeFeatures that covers the scene,
// else GeneralFeatures (alpha or dispersion; docs/kernels.md). lambert_only swaps the Bsdf
// for LambertBsdf; light_sampling = false drops next-event estimation;
// without transmission one offset ray origin per vertex serves the shadow ray
// and the next segment.
//
// Spectral transport (F::has_dispersion and TraceContext::spectral, set when
// a material is dispersive): each camera sample draws a hero wavelength and
// two companions (odraz/spectral.h); the Spectrum of the path then holds
// radiance at those wavelengths. Every RGB quantity met on the path (BSDF
// values and sample weights, emission, environment and light radiance,
// sigma_a) is turned into the three wavelengths by the linear RGB ->
// spectrum upsampling (SampledWavelengths::from_rgb); a dispersive material
// evaluates its ior at the hero wavelength, and, as its refraction direction
// depends on the wavelength, the companions are terminated there (their
// radiance is dropped and the hero alone stands for the sample, weight x 3:
// SampledWavelengths::to_rgb). An iridescent material (KHR_materials_
// iridescence; spectral transport only with --spectral) evaluates its thin
// film at the hero wavelength and terminates the companions in the same way;
// in RGB transport the film's reflectance is integrated against the CIE
// sensor instead (odraz/thin_film.h). The tile kernel converts the result to RGB
// through the CIE sensor. Without F::has_dispersion none of it is compiled.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "odraz/enum_names.h"
#include "geometry/geometry.h"
#include "odraz/sampling.h"
#include "odraz/spectral.h"
#include "render/camera.h"
#include "render/film.h"
#include "render/lights.h"
#include "render/material.h"
#include "render/sampler.h"

namespace odraz::render {

enum class IntegratorKind { Path, Direct, Albedo, Normal, Depth };
inline constexpr EnumNames<IntegratorKind, 5> kIntegratorNames{
    {{{IntegratorKind::Path, "path"}, {IntegratorKind::Direct, "direct"}, {IntegratorKind::Albedo, "albedo"},
      {IntegratorKind::Normal, "normal"}, {IntegratorKind::Depth, "depth"}}}};
inline const char* to_string(IntegratorKind k) { return kIntegratorNames.name(k); }
inline std::optional<IntegratorKind> parse_integrator(std::string_view name) { return kIntegratorNames.parse(name); }

// What a scene uses (scene analysis for kernel selection and the effects
// report). The first nine flags are what kernels are specialised on; the
// rest refine the report and the decisions (see docs/kernels.md).
struct SceneFeatures {
  bool delta = false, transmission = false, env = false, env_map = false, punctual = false,
       area_lights = false, textures = false, volumes = false, alpha = false;
  // Lobe types over the materials of instanced primitives.
  bool diffuse = false, glossy = false, delta_reflection = false, delta_transmission = false,
       rough_transmission = false;
  bool refraction = false;   // transmission into a solid: bending, total internal reflection
  bool anisotropy = false;   // an anisotropic lobe: tangent frames
  bool normal_maps = false;  // a normal texture: tangent frames, texture lookups
  bool caustics = false;     // light can reach a diffuse/glossy surface through a delta one
  bool all_lambert = false;  // every material is constant Lambert (MaterialInfo::lambert)
  bool convex = false;       // one closed convex body seen from outside (a perspective eye outside it)
  bool lit = false;          // some light source or emitter with non-zero power
  bool default_light = false;  // the environment is the default sky (Lights::default_light_used; env is true)
  // The number of scattering events beyond which nothing can contribute
  // (-1: no bound known): 0 without any light; 1 for a single convex opaque
  // body (a ray leaving its surface never meets the scene again).
  int max_useful_depth = -1;
  bool tangents = false;     // some material reads the tangent frame (MaterialInfo::needs_tangent)
  bool dispersion = false;   // KHR_materials_dispersion (spectral transport), set by its analysis
  bool iridescence = false;  // KHR_materials_iridescence: a thin-film Fresnel (MaterialInfo::iridescent)
  // KHR_materials_unlit surfaces: they emit their colour where rays hit them
  // (no light sampling), so area_lights is set too (the kernels' emission-
  // on-hit code is compiled under it).
  bool unlit = false;
};
// `eye`: the camera position when known (the convexity decision needs the
// eye outside the body; nullptr: not decided, convex = false).
SceneFeatures analyze_scene(const scene::Scene& scene, const Materials& materials, const Lights& lights,
                            const Vec3* eye = nullptr);

// One line of the effects report: an effect, whether the renderer simulates
// it for this scene, and why ("no transmissive material: refraction skipped").
struct EffectDecision {
  std::string effect;
  bool simulated = false;
  std::string reason;
};
std::vector<EffectDecision> decide_effects(const SceneFeatures& f);
// The report as text: "simulated:" and "skipped:" lines, each effect with
// its reason, every line starting with `indent`.
std::string format_effects(const SceneFeatures& f, const std::string& indent = "  ");

// Everything on: correct for any scene.
struct GeneralFeatures {
  static constexpr bool has_delta = true;
  static constexpr bool has_transmission = true;
  static constexpr bool has_env = true;
  static constexpr bool has_env_map = true;
  static constexpr bool has_punctual = true;
  static constexpr bool has_area_lights = true;
  static constexpr bool has_textures = true;
  static constexpr bool has_volumes = true;
  static constexpr bool has_alpha = true;
  static constexpr bool has_dispersion = true;
  // Every material is constant Lambert: LambertBsdf (rho / pi, cosine
  // sampling) instead of Materials::bsdf and the Bsdf component loop.
  static constexpr bool lambert_only = false;
  // Next-event estimation with MIS; false: BSDF sampling alone (emission
  // found by it counts fully), valid only without delta lights.
  static constexpr bool light_sampling = true;
};

// The specialised feature sets (select_kernel tries them in this order);
// none has dispersion (spectral transport is the general kernel's only).
// All-Lambert under a uniform sky, nothing else: cosine sampling is exact
// per bounce (weight rho) and every escaping ray collects L_sky, so no shadow
// rays and no MIS.
struct LambertSkyFeatures : GeneralFeatures {
  static constexpr bool has_delta = false, has_transmission = false, has_env = true, has_env_map = false,
                        has_punctual = false, has_area_lights = false, has_textures = false, has_volumes = false,
                        has_alpha = false, has_dispersion = false, lambert_only = true, light_sampling = false;
};
// All-Lambert lit by emitters only (no punctual light, no environment).
struct LambertLightsFeatures : GeneralFeatures {
  static constexpr bool has_delta = false, has_transmission = false, has_env = false, has_env_map = false,
                        has_punctual = false, has_area_lights = true, has_textures = false, has_volumes = false,
                        has_alpha = false, has_dispersion = false, lambert_only = true;
};
// All-Lambert under any lights: punctual ones, an environment (uniform or
// mapped), emitters (a sky and a sun, say): the Lambert scenes neither kernel
// above covers.
struct LambertEnvFeatures : GeneralFeatures {
  static constexpr bool has_delta = false, has_transmission = false, has_env = true, has_env_map = true,
                        has_punctual = true, has_area_lights = true, has_textures = false, has_volumes = false,
                        has_alpha = false, has_dispersion = false, lambert_only = true;
};
// Diffuse and glossy opaque materials (any lobe, textures) under an
// environment (uniform or mapped) only.
struct OpaqueEnvFeatures : GeneralFeatures {
  static constexpr bool has_delta = false, has_transmission = false, has_env = true, has_env_map = true,
                        has_punctual = false, has_area_lights = false, has_textures = true, has_volumes = false,
                        has_alpha = false, has_dispersion = false;
};
// Any opaque scene: every lobe and light, no transmission, volume, alpha or dispersion.
struct OpaqueFeatures : GeneralFeatures {
  static constexpr bool has_transmission = false, has_volumes = false, has_alpha = false, has_dispersion = false;
};
// Transmission (smooth or rough dielectrics, thin-walled), every lobe and
// light; no volume absorption, alpha or dispersion.
struct TransmissionFeatures : GeneralFeatures {
  static constexpr bool has_volumes = false, has_alpha = false, has_dispersion = false;
};
// The same with Beer-Lambert absorption inside dielectrics (KHR_materials_volume).
struct TransmissionVolumeFeatures : GeneralFeatures {
  static constexpr bool has_alpha = false, has_dispersion = false;
};

// A kernel compiled for F may render a scene only if it covers its features.
template <class F>
constexpr bool covers(const SceneFeatures& s) {
  static_assert(F::light_sampling || !F::has_punctual, "BSDF sampling alone cannot find delta lights");
  return (F::has_delta || !s.delta) && (F::has_transmission || !s.transmission) && (F::has_env || !s.env) &&
         (F::has_env_map || !s.env_map) && (F::has_punctual || !s.punctual) &&
         (F::has_area_lights || !s.area_lights) && (F::has_textures || !s.textures) &&
         (F::has_volumes || !s.volumes) && (F::has_alpha || !s.alpha) && (F::has_dispersion || !s.dispersion) &&
         (!F::lambert_only || s.all_lambert);
}

// Sampling strategy of the path tracer (the accuracy-versus-time study's
// knob; MIS is the default and the best):
//   mis      NEE + BSDF sampling, power heuristic (above)
//   light    NEE only (weight 1); emission reached by a BSDF-sampled ray
//            after a non-delta bounce counts 0 (the light strategy owns it)
//   bsdf     BSDF sampling only: no NEE, emission found counts fully
//            (point and directional lights are then never found)
//   cosine   as bsdf, but at a vertex with no delta component the direction
//            is cosine-distributed about the shading normal on wo's side
//   uniform  the same with the uniform hemisphere
// For cosine/uniform a BSDF with a non-delta transmission picks either side
// with probability 1/2 (pdf halved); a BSDF with delta components keeps its
// own sampling. All five are unbiased (bsdf/cosine/uniform miss delta lights).
enum class Strategy { Mis, Light, Bsdf, Cosine, Uniform };
inline constexpr EnumNames<Strategy, 5> kStrategyNames{{{{Strategy::Mis, "mis"},
                                                         {Strategy::Light, "light"},
                                                         {Strategy::Bsdf, "bsdf"},
                                                         {Strategy::Cosine, "cosine"},
                                                         {Strategy::Uniform, "uniform"}}}};
inline const char* to_string(Strategy s) { return kStrategyNames.name(s); }
inline std::optional<Strategy> parse_strategy(std::string_view name) { return kStrategyNames.parse(name); }

// The non-delta direction by the cosine or uniform rule (see Strategy), as
// a BsdfSample with a WORLD-space wi like Bsdf::sample.
inline BsdfSample sample_by_rule(const Bsdf& bsdf, Strategy rule, Vec3 wo, float uc, Vec2 u) {
  const Vec3 wo_l = bsdf.frame.to_local(wo);
  // Guard: wo in the tangent plane has no side.
  if (wo_l.z == 0.0f) return {};
  Vec3 wi_l = rule == Strategy::Cosine ? sample_cosine_hemisphere(u) : sample_uniform_hemisphere(u);
  float pdf = rule == Strategy::Cosine ? cosine_hemisphere_pdf(wi_l.z) : uniform_hemisphere_pdf();
  bool transmit = false;
  if (has(bsdf.flags(), BsdfFlags::Transmission) && is_non_delta(bsdf.flags())) {
    pdf *= 0.5f;
    transmit = uc >= 0.5f;
  }
  if ((wo_l.z < 0.0f) != transmit) wi_l.z = -wi_l.z;
  const Vec3 wi = bsdf.frame.to_world(wi_l);
  const Spectrum f = bsdf.eval(wo, wi);
  BsdfSample bs = make_sample(f, wi_l, pdf, (transmit ? BsdfFlags::Transmission : BsdfFlags::Reflection) |
                                              (bsdf.flags() & (BsdfFlags::Diffuse | BsdfFlags::Glossy)));
  bs.wi = wi;
  // Guard: the lobes' relative IOR is not known here; radiance scaling by
  // eta is already in f, and only Russian roulette reads eta (via
  // eta_scale), which then stays 1.
  return bs;
}

struct TraceContext {
  const geometry::Geometry* geometry = nullptr;
  const Materials* materials = nullptr;
  const Lights* lights = nullptr;
  int max_depth = 64;
  int rr_depth = 5;
  bool alpha = false;  // the scene has see-through (alpha-tested) surfaces
  bool spectral = false;  // spectral transport (hero wavelengths); needs F::has_dispersion
  bool tangents = true;  // some material reads the tangent frame (else surface points skip vertex tangents)
  Strategy strategy = Strategy::Mis;
  float clamp = 0.0f;  // > 0: every camera sample's radiance is clamped to this per channel (biased)
  // The camera's pixel cone for texture filtering (CameraModel::pixel_cone):
  // its width at path length s is cone_width0 + cone_spread * s. Both 0:
  // textures read level 0.
  float cone_width0 = 0.0f, cone_spread = 0.0f;
};

struct PathStats {
  uint64_t rays = 0;     // closest-hit and shadow rays traced
  uint64_t closest = 0;  // of which closest-hit rays (path segments, including the last one that escapes)
};

// Relative margin by which shadow rays stop short of a sampled light point,
// so they do not hit the emitter's own triangle.
inline constexpr float kShadowEpsilon = 1e-4f;

// At most this many see-through surfaces are skipped along one ray.
inline constexpr int kMaxAlphaSkips = 256;

// Transmittance of a shadow ray: 1 or 0 from occluded(), or, with
// see-through surfaces, the product of (1 - opacity) of those it crosses.
template <class F>
float shadow_transmittance(const TraceContext& ctx, geometry::Ray shadow, PathStats& stats) {
  ++stats.rays;
  if constexpr (F::has_alpha) {
    if (ctx.alpha) {
      float T = 1.0f;
      for (int k = 0; k < kMaxAlphaSkips; ++k) {
        geometry::Hit hit;
        ++stats.closest;  // a shadow ray through see-through surfaces is traced as closest-hit rays
        if (!ctx.geometry->intersect(shadow, &hit)) return T;
        const geometry::SurfacePoint sp = ctx.geometry->surface_point(shadow, hit);
        if (!ctx.materials->info(sp.material).alpha_tested) return 0.0f;
        T *= 1.0f - ctx.materials->opacity(sp);
        if (!(T > 0.0f)) return 0.0f;
        // Continue behind the surface; the remaining distance shrinks by t.
        shadow.origin = geometry::Geometry::offset_origin(sp, shadow.direction);
        shadow.tmax = std::isfinite(shadow.tmax) ? shadow.tmax - hit.t : shadow.tmax;
        if (!(shadow.tmax > 0.0f)) return T;
        ++stats.rays;
      }
      return 0.0f;
    }
  }
  return ctx.geometry->occluded(shadow) ? 0.0f : 1.0f;
}

// Radiance arriving along `ray` (a camera ray). `first`, when given,
// receives the first hit's AOVs (its depth is the hit distance t along the
// unit ray; the caller converts it to z-depth). `wl` (spectral transport,
// F::has_dispersion only): the sample's wavelengths; the result is then the
// radiance at them, and wl records a termination of the companions.
template <class F, class S>
Spectrum trace_path(const TraceContext& ctx, geometry::Ray ray, S& sampler, PathStats& stats, FirstHit* first,
                    SampledWavelengths* wl = nullptr) {
  const geometry::Geometry& geo = *ctx.geometry;
  const Materials& mats = *ctx.materials;
  const Lights& lights = *ctx.lights;
  // An RGB quantity as the path carries it: itself, or at wl's wavelengths.
  auto carried = [wl](Spectrum rgb) -> Spectrum {
    if constexpr (F::has_dispersion) {
      if (wl) return wl->from_rgb(rgb);
    }
    (void)wl;
    return rgb;
  };
  Spectrum L(0.0f), beta(1.0f);
  float eta_scale = 1.0f;
  bool specular_bounce = false;  // the last scattering was a delta
  float prev_pdf = 0.0f;         // solid-angle pdf of the last BSDF sample
  Vec3 prev_p(0.0f);             // the vertex it was taken at
  bool in_medium = false;
  Spectrum sigma(0.0f);
  int alpha_skips = 0;
  [[maybe_unused]] float path_length = 0.0f;  // from the camera to this hit, along the path (texture footprints)
  for (int depth = 0;;) {
    geometry::Hit hit;
    ++stats.rays;
    ++stats.closest;
    const bool found = geo.intersect(ray, &hit);
    if constexpr (F::has_volumes) {
      if (in_medium) {
        // Beer-Lambert over the segment (infinite if the path escaped a
        // medium it never left: a leak of an open mesh; nothing arrives).
        if (!found) break;
        beta *= glm::exp(-sigma * hit.t);
      }
    }
    if (!found) {
      if constexpr (F::has_env) {
        if (lights.has_environment()) {
          const Spectrum le = carried(lights.environment_radiance(ray.direction));
          if (!F::light_sampling || depth == 0 || specular_bounce) {
            L += beta * le;
          } else if (ctx.strategy == Strategy::Mis) {
            const float pl = lights.environment_pdf(ray.direction);
            L += beta * le * power_heuristic(1, prev_pdf, 1, pl);
          } else if (ctx.strategy != Strategy::Light) {
            L += beta * le;
          }
        }
      }
      break;
    }
    geometry::SurfacePoint sp = geo.surface_point(ray, hit, !F::lambert_only && ctx.tangents,
                                                  F::has_textures && (ctx.cone_width0 > 0.0f || ctx.cone_spread > 0.0f));
    const Vec3 wo = -ray.direction;
    if constexpr (F::has_textures) {
      // Texture footprint: the pixel cone's width here (the camera's cone
      // carried along the path length: an approximation of ray differentials
      // that ignores the curvature of what it met), stretched by
      // 1 / sqrt|cos| so that the disc of that width covers the area of the
      // cone's elliptical cut through the surface. Guard: |cos| >= 1e-4.
      const float dir_len = glm::length(ray.direction);
      path_length += hit.t * dir_len;
      if (ctx.cone_width0 > 0.0f || ctx.cone_spread > 0.0f) {
        const float cos_i = std::abs(glm::dot(ray.direction, sp.geometric_normal)) / std::max(dir_len, 1e-30f);
        const float w = ctx.cone_width0 + ctx.cone_spread * path_length;
        sp.footprint = w / std::sqrt(std::max(cos_i, 1e-4f));
        if (!std::isfinite(sp.footprint)) sp.footprint = 0.0f;
      }
    }

    if constexpr (F::has_alpha) {
      if (ctx.alpha && mats.info(sp.material).alpha_tested) {
        // See-through: continue the same ray behind the surface (no bounce).
        const float a = mats.opacity(sp);
        if (a < 1.0f && (a <= 0.0f || sampler.get_1d() >= a)) {
          if (++alpha_skips > kMaxAlphaSkips) break;
          ray.origin = geometry::Geometry::offset_origin(sp, ray.direction);
          ray.tmin = 0.0f;
          continue;
        }
      }
    }

    // Emission found by the camera ray or a BSDF sample.
    if constexpr (F::has_area_lights) {
      if (mats.emissive(sp.material)) {
        const Spectrum le = carried(mats.emitted(sp, wo));
        if (!is_black(le)) {
          if (!F::light_sampling || depth == 0 || specular_bounce) {
            L += beta * le;
          } else if (ctx.strategy == Strategy::Mis) {
            const float pl = lights.area_pdf(lights.area_light(hit), prev_p, sp);
            L += beta * le * power_heuristic(1, prev_pdf, 1, pl);
          } else if (ctx.strategy != Strategy::Light) {
            L += beta * le;
          }
        }
      }
    }

    if (depth >= ctx.max_depth) break;
    float lambda_nm = 0.0f;  // RGB transport: the materials' own ior
    if constexpr (F::has_dispersion) {
      if (wl) {
        const MaterialInfo& mi = mats.info(sp.material);
        if ((mi.dispersive || mi.iridescent) && !wl->secondary_terminated) {
          // The refracted direction depends on the wavelength (dispersion),
          // or the thin film's Fresnel is evaluated at the hero wavelength
          // alone (iridescence): follow the hero only (to_rgb weighs it by n).
          wl->terminate_secondary();
          L = Spectrum(L[0], 0.0f, 0.0f);
          beta = Spectrum(beta[0], 0.0f, 0.0f);
        }
        lambda_nm = wl->hero();
      }
    }
    std::conditional_t<F::lambert_only, LambertBsdf, Bsdf> bsdf;
    if constexpr (F::lambert_only) mats.lambert_bsdf(sp, wo, &bsdf);
    else mats.bsdf(hit, sp, wo, &bsdf, lambda_nm);
    // Fixed sample slots per bounce (light choice, light point, BSDF
    // component, BSDF direction, roulette) so bounce k always reads the same
    // slots, whichever branches run. A kernel without light sampling has no
    // light slots, a Lambert-only one no component slot (never read there).
    const float u_light = F::light_sampling ? sampler.get_1d() : 0.0f;
    const Vec2 u_light2 = F::light_sampling ? sampler.get_2d() : Vec2(0.0f);
    const float u_comp = F::lambert_only ? 0.0f : sampler.get_1d();
    const Vec2 u_dir = sampler.get_2d();
    // (The Lambert kernels draw the roulette number only where roulette runs.)
    const float u_rr = !F::lambert_only || depth + 1 >= ctx.rr_depth ? sampler.get_1d() : 1.0f;

    if (first && depth == 0) {
      // Facing the camera (transmissive materials keep their outward normal in the BSDF).
      first->normal = glm::dot(bsdf.frame.n, wo) < 0.0f ? -bsdf.frame.n : bsdf.frame.n;
      first->depth = hit.t;
    }
    if (bsdf.empty()) {
      if (first && depth == 0) first->albedo = Spectrum(0.0f);
      break;
    }
    ++depth;

    // Where rays leaving this vertex start. Without transmission every ray
    // that can contribute (a shadow ray with f != 0, the next segment of a
    // valid sample) leaves on wo's side of the geometric normal (the
    // light-leak rule of Bsdf and LambertBsdf), so one offset origin serves
    // both: the one towards wo, computed once, when the first ray needs it.
    [[maybe_unused]] Vec3 spawn_wo(0.0f);
    [[maybe_unused]] bool spawned = false;
    auto spawn = [&](Vec3 w) {
      if constexpr (!F::has_transmission) {
        if (!spawned) {
          spawn_wo = geometry::Geometry::offset_origin(sp, wo);
          spawned = true;
        }
        return spawn_wo;
      } else {
        return geometry::Geometry::offset_origin(sp, w);
      }
    };

    // Next-event estimation.
    const bool nee = ctx.strategy == Strategy::Mis || ctx.strategy == Strategy::Light;
    if (F::light_sampling && nee && bsdf.has_non_delta() && !lights.empty()) {
      const LightSample ls = lights.sample_kinds<F::has_punctual, F::has_env, F::has_textures>(sp.position, u_light, u_light2);
      if (ls.valid() && !is_black(ls.radiance)) {
        // (LambertBsdf gives its pdf with f: one side test.)
        [[maybe_unused]] float pdf_bsdf = 0.0f;
        Spectrum f_bsdf;
        if constexpr (F::lambert_only) f_bsdf = bsdf.eval(wo, ls.wi, &pdf_bsdf);
        else f_bsdf = bsdf.eval(wo, ls.wi);
        const Spectrum f = carried(f_bsdf) * std::abs(glm::dot(ls.wi, bsdf.frame.n));
        if (!is_black(f)) {
          geometry::Ray shadow;
          shadow.origin = spawn(ls.wi);
          shadow.direction = ls.wi;
          shadow.tmin = 0.0f;
          shadow.tmax = std::isfinite(ls.distance) ? ls.distance * (1.0f - kShadowEpsilon)
                                                   : std::numeric_limits<float>::infinity();
          const float T = shadow_transmittance<F>(ctx, shadow, stats);
          if (T > 0.0f) {
            float w = 1.0f;
            if (!(F::has_punctual && ls.delta) && ctx.strategy != Strategy::Light) {  // (only punctual lights are delta)
              if constexpr (!F::lambert_only) pdf_bsdf = bsdf.pdf(wo, ls.wi);
              w = power_heuristic(1, ls.pdf, 1, pdf_bsdf);
            }
            Spectrum c = beta * f * carried(ls.radiance) * (T * w / ls.pdf);
            if constexpr (F::has_volumes) {
              if (in_medium) c *= std::isfinite(ls.distance) ? glm::exp(-sigma * ls.distance) : Spectrum(0.0f);
            }
            L += c;
          }
        }
      }
    }

    // BSDF sampling: the path's next direction.
    BsdfSample bs;
    if constexpr (F::lambert_only) {
      bs = bsdf.sample(wo, u_comp, u_dir);  // (the specialised kernels run with Strategy::Mis only)
    } else {
      const bool by_rule = (ctx.strategy == Strategy::Cosine || ctx.strategy == Strategy::Uniform) &&
                           !is_delta(bsdf.flags());
      bs = by_rule ? sample_by_rule(bsdf, ctx.strategy, wo, u_comp, u_dir) : bsdf.sample(wo, u_comp, u_dir);
    }
    if (first && depth == 1) {
      // Directional albedo estimate (importance units: undo 1/eta^2).
      first->albedo = bs.valid() ? bs.weight * (bs.is_transmission() ? sqr(bs.eta) : 1.0f) : Spectrum(0.0f);
    }
    if (!bs.valid()) break;
    beta *= carried(bs.weight);
    specular_bounce = bs.is_delta();
    prev_pdf = bs.pdf;
    prev_p = sp.position;
    if constexpr (F::has_transmission) {
      if (bs.is_transmission()) {
        eta_scale *= sqr(bs.eta);
        if constexpr (F::has_volumes) {
          const MaterialInfo& mi = mats.info(sp.material);
          if (mi.has_volume) {
            // Entering when the new direction goes against the outward
            // (front-face) geometric normal.
            in_medium = glm::dot(bs.wi, sp.geometric_normal) < 0.0f;
            sigma = in_medium ? carried(mi.sigma_a) : Spectrum(0.0f);
            if (in_medium && is_black(sigma)) in_medium = false;
          }
        }
      }
    }
    if (!is_valid_radiance(beta) || is_black(beta)) break;

    // Russian roulette.
    if (depth >= ctx.rr_depth) {
      const float q = std::clamp(max_component(beta * eta_scale), 0.05f, 0.95f);
      if (u_rr >= q) break;
      beta /= q;
    }

    ray.origin = spawn(bs.wi);
    ray.direction = bs.wi;
    ray.tmin = 0.0f;
    ray.tmax = std::numeric_limits<float>::infinity();
  }
  // Guard: never return NaN/Inf/negative radiance (a degenerate sample
  // somewhere): the sample counts as black.
  return is_valid_radiance(L) ? L : Spectrum(0.0f);
}

// Debug views: the first hit only.
template <class S>
Spectrum trace_debug(IntegratorKind kind, const TraceContext& ctx, geometry::Ray ray, S& sampler, PathStats& stats,
                     Vec3 camera_forward, FirstHit* first) {
  geometry::Hit hit;
  ++stats.rays;
  ++stats.closest;
  const float u_comp = sampler.get_1d();
  const Vec2 u_dir = sampler.get_2d();
  if (!ctx.geometry->intersect(ray, &hit)) return Spectrum(0.0f);
  const geometry::SurfacePoint sp = ctx.geometry->surface_point(ray, hit);
  const Vec3 wo = -ray.direction;
  Bsdf bsdf;
  ctx.materials->bsdf(hit, sp, wo, &bsdf);
  const BsdfSample bs = bsdf.sample(wo, u_comp, u_dir);
  FirstHit h;
  h.normal = glm::dot(bsdf.frame.n, wo) < 0.0f ? -bsdf.frame.n : bsdf.frame.n;
  h.depth = hit.t * glm::dot(ray.direction, camera_forward);
  h.albedo = bs.valid() ? bs.weight * (bs.is_transmission() ? sqr(bs.eta) : 1.0f) : Spectrum(0.0f);
  if (!is_valid_radiance(h.albedo)) h.albedo = Spectrum(0.0f);
  if (first) *first = h;
  switch (kind) {
    case IntegratorKind::Albedo: return h.albedo;
    case IntegratorKind::Normal: return Spectrum(0.5f) + 0.5f * h.normal;
    case IntegratorKind::Depth: return Spectrum(std::max(h.depth, 0.0f));
    default: return Spectrum(0.0f);
  }
}

// ---- tile kernels -------------------------------------------------------
struct TileJob {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // pixels [x0, x1) x [y0, y1)
  uint32_t s0 = 0, s1 = 0;             // sample indices [s0, s1)
  // Adaptive passes: pixel (x, y) takes samples [its film count,
  // pixel_end[y * stride + x]) instead of [s0, s1).
  const uint32_t* pixel_end = nullptr;
  int stride = 0;
};

struct KernelParams {
  const TraceContext* ctx = nullptr;
  const CameraModel* camera = nullptr;
  PixelFilter filter = PixelFilter::Box;
  uint64_t seed = 0;
  IntegratorKind kind = IntegratorKind::Path;
};

// Renders the samples of one tile into the film (each pixel's samples in
// index order). One call per tile per pass: the only indirect call.
using TileKernel = void (*)(const KernelParams&, const TileJob&, Film&, PathStats&);
TileKernel select_kernel(SamplerKind sampler, IntegratorKind kind, const SceneFeatures& features);

// The compiled kernels by name: the general one, the specialisations above,
// and the debug views' (albedo, normal, depth).
enum class KernelId {
  General,
  LambertSky,
  LambertLights,
  LambertEnv,
  OpaqueEnv,
  Opaque,
  Transmission,
  TransmissionVolume,
  Debug
};
inline constexpr EnumNames<KernelId, 9> kKernelNames{{{{KernelId::General, "general"},
                                                       {KernelId::LambertSky, "lambert-sky"},
                                                       {KernelId::LambertLights, "lambert-lights"},
                                                       {KernelId::LambertEnv, "lambert-env"},
                                                       {KernelId::OpaqueEnv, "opaque-env"},
                                                       {KernelId::Opaque, "opaque"},
                                                       {KernelId::Transmission, "transmission"},
                                                       {KernelId::TransmissionVolume, "transmission-volume"},
                                                       {KernelId::Debug, "debug"}}}};
inline const char* to_string(KernelId k) { return kKernelNames.name(k); }
// `auto` picks the most specialised kernel that covers the scene; `general`
// forces the general one (comparison, debugging).
enum class KernelMode { Auto, General };
inline constexpr EnumNames<KernelMode, 2> kKernelModeNames{
    {{{KernelMode::Auto, "auto"}, {KernelMode::General, "general"}}}};
inline const char* to_string(KernelMode m) { return kKernelModeNames.name(m); }
inline std::optional<KernelMode> parse_kernel_mode(std::string_view name) { return kKernelModeNames.parse(name); }
// What select_kernel runs for these features (Debug for the debug views).
KernelId choose_kernel(IntegratorKind kind, const SceneFeatures& features, KernelMode mode = KernelMode::Auto);
TileKernel kernel_for(KernelId id, SamplerKind sampler, IntegratorKind kind);

}  // namespace odraz::render
