// render/integrator.cpp: integrator names, scene analysis and the tile
// kernels (the instantiations of trace_path).
#include "render/integrator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <tuple>

namespace odraz::render {


namespace {

// Whether the instanced triangles form one closed convex body with `eye`
// strictly outside it:
//   closed:  every edge (by its end points' world positions) is shared by
//            exactly two triangles;
//   convex:  all vertices lie on one side of every triangle's plane (within
//            a tolerance of 1e-5 of the body's size);
//   outside: `eye` lies strictly on the other side of some triangle's plane.
// A ray that leaves such a surface on the outer side of its plane (every
// reflection seen from outside) cannot meet it again. Costs O(T V): skipped
// (false) above kMaxConvexTriangles.
constexpr size_t kMaxConvexTriangles = 4096;

bool convex_body_seen_from(const scene::Scene& scene, Vec3 eye) {
  std::vector<Vec3> tri;  // 3 world positions per triangle
  for (const scene::Instance& inst : scene.instances) {
    if (inst.mesh < 0 || size_t(inst.mesh) >= scene.meshes.size()) continue;
    for (const scene::Primitive& p : scene.meshes[size_t(inst.mesh)].primitives) {
      if (tri.size() / 3 + p.triangle_count() > kMaxConvexTriangles) return false;
      for (size_t t = 0; t < p.triangle_count(); ++t)
        for (int k = 0; k < 3; ++k) {
          const uint32_t i = p.indices[3 * t + size_t(k)];
          if (i >= p.positions.size()) return false;
          tri.push_back(Vec3(inst.object_to_world * glm::vec4(p.positions[i], 1.0f)));
        }
    }
  }
  if (tri.empty()) return false;
  // Closed: edges keyed by their sorted end points.
  using Key = std::array<float, 6>;
  std::map<Key, int> edges;
  for (size_t t = 0; t < tri.size(); t += 3)
    for (int k = 0; k < 3; ++k) {
      Vec3 a = tri[t + size_t(k)], b = tri[t + size_t((k + 1) % 3)];
      if (std::tie(b.x, b.y, b.z) < std::tie(a.x, a.y, a.z)) std::swap(a, b);
      ++edges[Key{a.x, a.y, a.z, b.x, b.y, b.z}];
    }
  for (const auto& [key, n] : edges)
    if (n != 2) return false;
  scene::Bounds box;
  for (const Vec3& v : tri) box.extend(v);
  const float tol = 1e-5f * std::max(glm::length(box.extent()), 1e-30f);
  bool eye_outside = false;
  for (size_t t = 0; t < tri.size(); t += 3) {
    const Vec3 c = glm::cross(tri[t + 1] - tri[t], tri[t + 2] - tri[t]);
    const float len = glm::length(c);
    if (!(len > 0.0f) || !std::isfinite(len)) continue;  // Guard: degenerate triangle (no plane)
    const Vec3 n = c / len;
    float lo = 0.0f, hi = 0.0f;
    for (const Vec3& v : tri) {
      const float d = glm::dot(n, v - tri[t]);
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
    if (lo < -tol && hi > tol) return false;  // vertices on both sides: not convex
    const float e = glm::dot(n, eye - tri[t]);
    if ((hi <= tol && e > tol) || (lo >= -tol && e < -tol)) eye_outside = true;
  }
  return eye_outside;
}

}  // namespace

SceneFeatures analyze_scene(const scene::Scene& scene, const Materials& materials, const Lights& lights,
                            const Vec3* eye) {
  SceneFeatures f;
  bool any = false, lambert = true;
  auto visit_material = [&](int m) {
    const MaterialInfo& in = materials.info(m);
    any = true;
    f.delta = f.delta || in.has_delta;
    f.transmission = f.transmission || in.transmissive;
    f.volumes = f.volumes || (in.has_volume && !is_black(in.sigma_a));
    f.textures = f.textures || in.textured;
    f.alpha = f.alpha || in.alpha_tested;
    f.dispersion = f.dispersion || in.dispersive;
    f.iridescence = f.iridescence || in.iridescent;
    f.diffuse = f.diffuse || in.diffuse;
    f.glossy = f.glossy || in.glossy;
    f.delta_reflection = f.delta_reflection || in.delta_reflection;
    f.delta_transmission = f.delta_transmission || in.delta_transmission;
    f.rough_transmission = f.rough_transmission || in.rough_transmission;
    f.refraction = f.refraction || in.refraction;
    f.anisotropy = f.anisotropy || in.anisotropic;
    f.normal_maps = f.normal_maps || in.normal_mapped;
    f.tangents = f.tangents || in.needs_tangent;
    f.unlit = f.unlit || in.unlit;
    lambert = lambert && in.lambert;
  };
  for (const scene::Instance& inst : scene.instances) {
    if (inst.mesh < 0 || size_t(inst.mesh) >= scene.meshes.size()) continue;
    for (const scene::Primitive& p : scene.meshes[size_t(inst.mesh)].primitives) visit_material(p.material);
  }
  f.all_lambert = any && lambert;
  f.env = lights.has_environment();
  f.env_map = lights.has_environment_map();
  f.punctual = lights.has_punctual();
  f.area_lights = lights.has_area_lights() || f.unlit;
  f.lit = !lights.empty();
  f.default_light = lights.default_light_used();
  f.caustics = f.lit && (f.delta_reflection || f.delta_transmission) && (f.diffuse || f.glossy);
  f.convex = eye && convex_body_seen_from(scene, *eye);
  if (!f.lit) f.max_useful_depth = 0;
  else if (f.convex && !f.transmission && !f.alpha) f.max_useful_depth = 1;
  return f;
}

std::vector<EffectDecision> decide_effects(const SceneFeatures& f) {
  std::vector<EffectDecision> d;
  auto add = [&](const char* effect, bool on, std::string reason) { d.push_back({effect, on, std::move(reason)}); };
  add("diffuse reflection", f.diffuse, f.diffuse ? "a material has a diffuse lobe" : "no diffuse lobe: skipped");
  add("glossy scattering", f.glossy,
      f.glossy ? "a material has a rough (microfacet or Phong-like) lobe" : "no glossy lobe: skipped");
  add("delta reflection", f.delta_reflection,
      f.delta_reflection ? "a material is smooth (mirror, smooth metal or dielectric)"
                         : "no smooth surface: delta reflection skipped");
  add("delta transmission", f.delta_transmission,
      f.delta_transmission ? "smooth glass or thin-walled transmission" : "no smooth transmission: skipped");
  add("rough transmission", f.rough_transmission,
      f.rough_transmission ? "a rough dielectric solid" : "no rough transmission: skipped");
  add("refraction and total internal reflection", f.refraction,
      f.refraction ? "a transmissive solid (KHR_materials_volume or a dielectric lobe)"
      : f.transmission ? "thin-walled transmission only: rays pass unbent, no total internal reflection"
                       : "no transmissive material: refraction skipped");
  add("volume absorption", f.volumes,
      f.volumes ? "a solid with KHR_materials_volume attenuation: Beer-Lambert inside"
                : "no absorbing volume: Beer-Lambert skipped");
  add("dispersion", f.dispersion, f.dispersion ? "a material has KHR_materials_dispersion: spectral transport"
                                               : "no dispersion: RGB transport");
  add("thin-film iridescence", f.iridescence,
      f.iridescence ? "a material has KHR_materials_iridescence: thin-film interference on its Fresnel, integrated "
                      "over the visible spectrum (spectral transport: at the hero wavelength)"
                    : "no thin film: plain Fresnel");
  add("anisotropy", f.anisotropy,
      f.anisotropy ? "an anisotropic lobe: tangent frames" : "no anisotropic lobe: no tangent frames");
  add("normal maps", f.normal_maps,
      f.normal_maps ? "a normal texture: tangent frames" : "no normal map: interpolated normals, no tangents");
  add("textures", f.textures,
      f.textures ? "a textured material parameter" : "no texture: constant parameters, no lookups");
  add("alpha (see-through surfaces)", f.alpha,
      f.alpha ? "alphaMode MASK or BLEND" : "every surface is opaque: alpha tests skipped");
  add("surface emission", f.area_lights,
      !f.area_lights ? "no emissive surface: no area lights"
      : f.unlit      ? "an emissive or KHR_materials_unlit material (unlit surfaces show their base colour to the "
                       "rays that hit them; they are not sampled as lights)"
                     : "an emissive material: area lights");
  add("punctual lights", f.punctual,
      f.punctual ? "KHR_lights_punctual lights" : "no punctual light: none sampled");
  add("environment light", f.env,
      !f.env            ? "no environment: escaping paths carry nothing"
      : f.default_light ? "the default white sky (radiance 1): the scene has no light of its own"
      : f.env_map       ? "an environment map, importance-sampled by a luminance table"
                        : "a uniform sky: no importance table, uniform directions");
  const bool sky_only = f.all_lambert && f.env && !f.env_map && !f.area_lights && !f.punctual;
  add("next-event estimation (shadow rays)", f.lit && !sky_only,
      !f.lit     ? "nothing emits: no light to sample"
      : sky_only ? "Lambert surfaces under a uniform sky only: cosine sampling is exact, no shadow rays"
                 : "light sampling with MIS");
  add("caustic paths", f.caustics,
      f.caustics ? (f.punctual ? "a delta surface with diffuse/glossy ones: found by BSDF sampling from emitters and "
                                 "the environment (not from punctual lights: a path tracer cannot connect them)"
                               : "a delta surface with diffuse/glossy ones: found by BSDF sampling")
      : !f.lit ? "nothing emits: no caustics"
      : (f.delta_reflection || f.delta_transmission) ? "no diffuse or glossy surface to receive them"
                                                      : "no delta surface: no caustic paths");
  const std::string depth = f.max_useful_depth < 0 ? "" : std::to_string(f.max_useful_depth);
  add("paths of any depth", f.max_useful_depth < 0,
      f.max_useful_depth < 0  ? "any depth may contribute (max depth and Russian roulette end paths)"
      : f.max_useful_depth == 0 ? "nothing emits: paths end at the first hit (depth 0)"
                                : "one closed convex opaque body seen from outside: nothing contributes after " + depth +
                                      " bounce");
  return d;
}

namespace {

// Every camera sample of a tile, in a fixed order: the pixel filter picks
// the film position, `radiance(ray, first)` estimates L, the film adds it.
template <class S, class Radiance>
void for_each_camera_sample(const KernelParams& kp, const TileJob& job, Film& film, Radiance&& radiance) {
  // Sample s is sample s / 2 of error batch s % 2 (render/sampler.h).
  S batches[kErrorBatches] = {S(batch_seed(kp.seed, 0)), S(batch_seed(kp.seed, 1))};
  const bool aovs = film.has_aovs();
  for (int y = job.y0; y < job.y1; ++y) {
    for (int x = job.x0; x < job.x1; ++x) {
      const uint32_t s_begin = job.pixel_end ? film.count(x, y) : job.s0;
      const uint32_t s_end = job.pixel_end ? job.pixel_end[size_t(y) * size_t(job.stride) + size_t(x)] : job.s1;
      for (uint32_t s = s_begin; s < s_end; ++s) {
        S& sampler = batches[s % kErrorBatches];
        sampler.start_pixel_sample(x, y, s / kErrorBatches);
        const Vec2 u = sampler.get_2d();
        const Vec2 pos = Vec2(float(x), float(y)) + filter_sample(kp.filter, u);
        const geometry::Ray ray = kp.camera->generate(pos);
        FirstHit first;
        const Spectrum L = radiance(ray, sampler, aovs ? &first : nullptr);
        film.add(x, y, L, aovs ? &first : nullptr);
      }
    }
  }
}

template <class F, class S>
void path_tile(const KernelParams& kp, const TileJob& job, Film& film, PathStats& stats) {
  const Vec3 forward = kp.camera->forward();
  for_each_camera_sample<S>(kp, job, film, [&](const geometry::Ray& ray, S& sampler, FirstHit* first) {
    if constexpr (F::has_dispersion) {
      if (kp.ctx->spectral) {
        // Hero wavelength and companions from the sample's next dimension;
        // the film receives the sensor's RGB of the spectral estimate.
        SampledWavelengths wl = SampledWavelengths::sample(sampler.get_1d());
        const Spectrum Ls = trace_path<F>(*kp.ctx, ray, sampler, stats, first, &wl);
        if (first) first->depth *= glm::dot(ray.direction, forward);
        Spectrum rgb = wl.to_rgb(Ls);
        // Guard: a non-finite sensor value (cannot happen for valid L) is black.
        if (!is_finite(rgb)) rgb = Spectrum(0.0f);
        if (kp.ctx->clamp > 0.0f) rgb = glm::min(rgb, Spectrum(kp.ctx->clamp));
        return rgb;
      }
    }
    Spectrum L = trace_path<F>(*kp.ctx, ray, sampler, stats, first);
    if (first) first->depth *= glm::dot(ray.direction, forward);  // hit distance -> z-depth
    // A biased shortcut for the study: clamp the sample's value.
    if (kp.ctx->clamp > 0.0f) L = glm::min(L, Spectrum(kp.ctx->clamp));
    return L;
  });
}

template <class S>
void debug_tile(const KernelParams& kp, const TileJob& job, Film& film, PathStats& stats) {
  const Vec3 forward = kp.camera->forward();
  for_each_camera_sample<S>(kp, job, film, [&](const geometry::Ray& ray, S& sampler, FirstHit* first) {
    FirstHit local;  // the debug views need the first hit even without AOVs
    const Spectrum L = trace_debug(kp.kind, *kp.ctx, ray, sampler, stats, forward, first ? first : &local);
    return L;
  });
}

}  // namespace

std::string format_effects(const SceneFeatures& f, const std::string& indent) {
  std::string out;
  for (bool on : {true, false})
    for (const EffectDecision& e : decide_effects(f))
      if (e.simulated == on) out += indent + (on ? "simulated: " : "skipped:   ") + e.effect + " -- " + e.reason + "\n";
  return out;
}


KernelId choose_kernel(IntegratorKind kind, const SceneFeatures& features, KernelMode mode) {
  if (kind != IntegratorKind::Path && kind != IntegratorKind::Direct) return KernelId::Debug;
  // Guard: spectral transport (dispersion) is the general kernel's only.
  if (mode == KernelMode::General || features.dispersion) return KernelId::General;
  if (covers<LambertSkyFeatures>(features)) return KernelId::LambertSky;
  if (covers<LambertLightsFeatures>(features)) return KernelId::LambertLights;
  if (covers<LambertEnvFeatures>(features)) return KernelId::LambertEnv;
  if (covers<OpaqueEnvFeatures>(features)) return KernelId::OpaqueEnv;
  if (covers<OpaqueFeatures>(features)) return KernelId::Opaque;
  if (covers<TransmissionFeatures>(features)) return KernelId::Transmission;
  if (covers<TransmissionVolumeFeatures>(features)) return KernelId::TransmissionVolume;
  return KernelId::General;
}

namespace {

template <class S>
TileKernel kernel_for_sampler(KernelId id) {
  switch (id) {
    case KernelId::LambertSky: return &path_tile<LambertSkyFeatures, S>;
    case KernelId::LambertLights: return &path_tile<LambertLightsFeatures, S>;
    case KernelId::LambertEnv: return &path_tile<LambertEnvFeatures, S>;
    case KernelId::OpaqueEnv: return &path_tile<OpaqueEnvFeatures, S>;
    case KernelId::Opaque: return &path_tile<OpaqueFeatures, S>;
    case KernelId::Transmission: return &path_tile<TransmissionFeatures, S>;
    case KernelId::TransmissionVolume: return &path_tile<TransmissionVolumeFeatures, S>;
    case KernelId::Debug: return &debug_tile<S>;
    case KernelId::General: break;
  }
  return &path_tile<GeneralFeatures, S>;
}

}  // namespace

TileKernel kernel_for(KernelId id, SamplerKind sampler, IntegratorKind kind) {
  if (kind != IntegratorKind::Path && kind != IntegratorKind::Direct) id = KernelId::Debug;
  else if (id == KernelId::Debug) id = KernelId::General;  // Guard: a path integrator needs a path kernel
  return sampler == SamplerKind::Independent ? kernel_for_sampler<IndependentSampler>(id)
                                             : kernel_for_sampler<SobolSampler>(id);
}

TileKernel select_kernel(SamplerKind sampler, IntegratorKind kind, const SceneFeatures& features) {
  static_assert(covers<GeneralFeatures>(SceneFeatures{true, true, true, true, true, true, true, true, true}));
  return kernel_for(choose_kernel(kind, features), sampler, kind);
}

}  // namespace odraz::render
