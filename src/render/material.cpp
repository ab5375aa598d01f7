// render/material.cpp: see material.h.
#include "render/material.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include <tbb/parallel_for.h>

#include "common/error.h"
#include "odraz/io/merl.h"
#include "odraz/lobe_factory.h"
#include "render/sampler.h"

namespace odraz::render {
namespace {

Spectrum rgb(glm::vec4 v) { return {v.r, v.g, v.b}; }

Spectrum clamp01(Spectrum s) {
  // Guard: NaN becomes 0 (std::clamp keeps NaN; max(0, NaN) in glm is 0-safe via !(x > 0)).
  for (int c = 0; c < 3; ++c) s[c] = s[c] > 0.0f ? std::min(s[c], 1.0f) : 0.0f;
  return s;
}
float clamp01(float x) { return x > 0.0f ? std::min(x, 1.0f) : 0.0f; }

// Whether a lobe depends on the azimuth relative to the tangent (then the
// shading frame needs the surface's tangent; otherwise any frame will do).
bool anisotropic(const Component& c) {
  return std::visit(
      [](const auto& l) {
        using L = std::decay_t<decltype(l)>;
        if constexpr (std::is_same_v<L, TorranceSparrow> || std::is_same_v<L, RoughDielectric> ||
                      std::is_same_v<L, Iridescent>) {
          return l.distribution.alpha_x != l.distribution.alpha_y;
        } else if constexpr (std::is_same_v<L, Ward>) {
          return l.alpha_x != l.alpha_y;
        } else if constexpr (std::is_same_v<L, Lafortune>) {
          for (int k = 0; k < l.lobe_count(); ++k)
            if (l.lobes[size_t(k)].cx != l.lobes[size_t(k)].cy) return true;
          return false;
        } else {
          return false;
        }
      },
      c);
}

std::string material_label(const scene::Scene& scene, int index, const scene::Material& m) {
  return scene.source_path + ": material " + std::to_string(index) + (m.name.empty() ? "" : " '" + m.name + "'");
}

}  // namespace

// ---------------------------------------------------------------------------
// Bsdf

namespace {
// E of a layer component at w (shading-local): the coat reads it at its own
// cosine, the sheen at |w.z|; other components are no layers (0).
float layer_albedo(const Component& c, Vec3 w) {
  return std::visit(
      [&](const auto& l) -> float {
        if constexpr (requires { l.layer_albedo_at(w); }) return l.layer_albedo_at(w);
        else if constexpr (requires { l.layer_albedo(w.z); }) return l.layer_albedo(w.z);
        else return 0.0f;
      },
      c);
}
}  // namespace

void Bsdf::add(const Component& c, Spectrum weight, float selection_weight) {
  if (count_ >= kMaxLobes) return;
  if (!is_valid_radiance(weight) || is_black(weight)) return;
  const BsdfFlags f = std::visit([](const auto& l) { return l.flags(); }, c);
  if (f == BsdfFlags::None) return;
  lobes_[size_t(count_)] = c;
  weights_[size_t(count_)] = weight;
  // Guard: a negative or NaN selection weight counts as 0 (finalize() falls
  // back to equal probabilities when all are 0).
  float sel = selection_weight > 0.0f && std::isfinite(selection_weight) ? selection_weight : 0.0f;
  // Below layers: the share of wo's energy that reaches this component.
  for (int j = 0; j < layer_count_; ++j) sel *= 1.0f - layer_e_o_[size_t(j)];
  select_[size_t(count_)] = sel;
  depth_[size_t(count_)] = uint8_t(layer_count_);
  flags_ |= f;
  ++count_;
}

void Bsdf::add_layer(const Component& top, float selection_weight, Vec3 wo_local) {
  if (layer_count_ >= kMaxLayers) return;
  const int before = count_;
  add(top, Spectrum(1.0f), selection_weight);
  if (count_ == before) return;  // black or full: no layer
  layer_lobe_[size_t(layer_count_)] = before;
  layer_e_o_[size_t(layer_count_)] = std::clamp(layer_albedo(top, wo_local), 0.0f, 1.0f);
  ++layer_count_;
}

void Bsdf::layer_scales(Vec3 wi_local, float scale[kMaxLayers + 1]) const {
  scale[0] = 1.0f;
  for (int j = 0; j < layer_count_; ++j)
    scale[j + 1] = scale[j] * albedo_scaling(layer_e_o_[size_t(j)],
                                             layer_albedo(lobes_[size_t(layer_lobe_[size_t(j)])], wi_local));
}

void Bsdf::finalize() {
  float total = 0.0f;
  for (int k = 0; k < count_; ++k) total += select_[size_t(k)];
  cdf_[0] = 0.0f;
  for (int k = 0; k < count_; ++k) {
    prob_[size_t(k)] = total > 0.0f ? select_[size_t(k)] / total : 1.0f / float(count_);
    cdf_[size_t(k + 1)] = cdf_[size_t(k)] + prob_[size_t(k)];
  }
  if (count_ > 0) cdf_[size_t(count_)] = 1.0f;
}

Spectrum Bsdf::eval(Vec3 wo, Vec3 wi) const {
  if (!has_non_delta()) return Spectrum(0.0f);
  const Vec3 lo = frame.to_local(wo), li = frame.to_local(wi);
  const float g = glm::dot(wo, ng) * glm::dot(wi, ng), s = lo.z * li.z;
  // Light-leak rule: geometric and shading normals must agree on reflection
  // versus transmission (and neither may be exactly tangent).
  if (!((g > 0.0f && s > 0.0f) || (g < 0.0f && s < 0.0f))) return Spectrum(0.0f);
  float scale[kMaxLayers + 1];
  layer_scales(li, scale);
  Spectrum f(0.0f);
  for (int k = 0; k < count_; ++k) {
    f += (weights_[size_t(k)] * scale[depth_[size_t(k)]]) *
         std::visit([&](const auto& l) { return l.eval(lo, li); }, lobes_[size_t(k)]);
  }
  return is_valid_radiance(f) ? f : Spectrum(0.0f);
}

float Bsdf::pdf(Vec3 wo, Vec3 wi) const {
  if (!has_non_delta()) return 0.0f;
  const Vec3 lo = frame.to_local(wo), li = frame.to_local(wi);
  const float g = glm::dot(wo, ng) * glm::dot(wi, ng), s = lo.z * li.z;
  if (!((g > 0.0f && s > 0.0f) || (g < 0.0f && s < 0.0f))) return 0.0f;
  float p = 0.0f;
  for (int k = 0; k < count_; ++k)
    p += prob_[size_t(k)] * std::visit([&](const auto& l) { return l.pdf(lo, li); }, lobes_[size_t(k)]);
  return std::isfinite(p) ? p : 0.0f;
}

BsdfSample Bsdf::sample(Vec3 wo, float uc, Vec2 u) const {
  if (count_ == 0) return {};
  int k = 0;
  while (k + 1 < count_ && uc >= cdf_[size_t(k + 1)]) ++k;
  const float p = prob_[size_t(k)];
  if (!(p > 0.0f)) return {};
  // Re-use uc for the component's own choice (e.g. reflect or refract).
  const float uc2 = std::clamp((uc - cdf_[size_t(k)]) / p, 0.0f, kOneMinusEpsilon);
  const Vec3 lo = frame.to_local(wo);
  const BsdfSample s = std::visit([&](const auto& l) { return l.sample(lo, uc2, u); }, lobes_[size_t(k)]);
  if (!s.valid()) return {};
  const Vec3 wi = frame.to_world(s.wi);
  const float g = glm::dot(wo, ng) * glm::dot(wi, ng);
  // Light-leak rule (see eval): a reflection must stay on wo's geometric
  // side, a transmission must cross it.
  if (s.is_reflection() && s.is_transmission()) return {};
  if (s.is_reflection() ? !(g > 0.0f) : !(g < 0.0f)) return {};
  BsdfSample out;
  float scale[kMaxLayers + 1];
  layer_scales(s.wi, scale);
  if (s.is_delta() || count_ == 1) {
    out = make_sample(weights_[size_t(k)] * scale[depth_[size_t(k)]] * s.f, s.wi, p * s.pdf, s.flags, s.eta);
  } else {
    Spectrum f(0.0f);
    float pdf = 0.0f;
    for (int j = 0; j < count_; ++j) {
      const Component& c = lobes_[size_t(j)];
      const Spectrum w = weights_[size_t(j)] * scale[depth_[size_t(j)]];
      if (j == k) {
        f += w * s.f;
        pdf += p * s.pdf;
        continue;
      }
      f += w * std::visit([&](const auto& l) { return l.eval(lo, s.wi); }, c);
      pdf += prob_[size_t(j)] * std::visit([&](const auto& l) { return l.pdf(lo, s.wi); }, c);
    }
    out = make_sample(f, s.wi, pdf, s.flags, s.eta);
  }
  if (!out.valid()) return {};
  out.wi = wi;
  return out;
}

// ---------------------------------------------------------------------------
// GGX albedo table

const GgxAlbedoTable& GgxAlbedoTable::get() {
  static const GgxAlbedoTable table;  // thread-safe one-time initialisation
  return table;
}

GgxAlbedoTable::GgxAlbedoTable() {
  constexpr int kSamples = 1024;
  // Rows in parallel (each entry depends only on its own indices, so the
  // table is the same whatever the scheduling).
  tbb::parallel_for(0, kSize, [&](int i) {
    SobolSampler sampler(0x0dd5ea5eULL);
    // Guard: cos theta_o = 0 has no albedo to speak of; the first row is
    // computed at 1e-3 (a hair above grazing) instead.
    const float mu = std::max(float(i) / float(kSize - 1), 1e-3f);
    const Vec3 wo(safe_sqrt(1.0f - mu * mu), 0.0f, mu);
    for (int j = 0; j < kSize; ++j) {
      const float r = float(j) / float(kSize - 1);
      TorranceSparrow ts;
      ts.distribution = MicrofacetDistribution::ggx(r * r);
      ts.fresnel = Fresnel::one();
      double s1 = 0.0, s5 = 0.0;
      for (int n = 0; n < kSamples; ++n) {
        sampler.start_pixel_sample(i, j, uint32_t(n));
        const Vec2 u = sampler.get_2d();
        const BsdfSample s = ts.sample(wo, 0.5f, u);
        if (!s.valid()) continue;
        const Vec3 h = safe_normalize(wo + s.wi);
        const float m = 1.0f - std::clamp(glm::dot(wo, h), 0.0f, 1.0f);
        const double w = s.weight.r;
        s1 += w;
        s5 += w * double((m * m) * (m * m) * m);
      }
      e1_[size_t(i * kSize + j)] = float(std::min(s1 / kSamples, 1.0));
      e5_[size_t(i * kSize + j)] = float(std::min(s5 / kSamples, 1.0));
    }
  });
}

float GgxAlbedoTable::lookup(const std::array<float, kSize * kSize>& t, float cos_o, float alpha) {
  const float mu = std::clamp(std::abs(cos_o), 0.0f, 1.0f) * float(kSize - 1);
  // Guard: NaN alpha reads as smooth, alpha > 1 as r = 1.
  const float r = std::clamp(alpha > 0.0f ? std::sqrt(alpha) : 0.0f, 0.0f, 1.0f) * float(kSize - 1);
  const int i0 = std::min(int(mu), kSize - 2), j0 = std::min(int(r), kSize - 2);
  const float a = mu - float(i0), b = r - float(j0);
  auto at = [&](int i, int j) { return t[size_t(i * kSize + j)]; };
  return (1.0f - a) * ((1.0f - b) * at(i0, j0) + b * at(i0, j0 + 1)) +
         a * ((1.0f - b) * at(i0 + 1, j0) + b * at(i0 + 1, j0 + 1));
}

// ---------------------------------------------------------------------------
// Materials

Materials::Materials(const scene::Scene& scene, const Textures& textures, const MaterialOptions& options)
    : scene_(scene), textures_(textures), options_(options) {
  auto make_entry = [&](const scene::Material& m, int index) {
    Entry e;
    e.m = m;
    MaterialInfo& in = e.info;
    in.double_sided = m.double_sided;
    const bool has_transmission = m.lobe.empty() && (m.transmission > 0.0f);
    in.transmissive = has_transmission;
    in.has_volume = has_transmission && m.has_volume;
    if (in.has_volume && m.attenuation_distance > 0.0f && std::isfinite(m.attenuation_distance)) {
      // Beer-Lambert: T(d) = attenuationColor at d = attenuationDistance,
      // so sigma_a = -ln(attenuationColor) / attenuationDistance per channel.
      // Guard: a colour of 0 would be an infinite sigma; 1e-30 keeps it finite.
      for (int c = 0; c < 3; ++c)
        in.sigma_a[c] = -std::log(std::clamp(m.attenuation_color[c], 1e-30f, 1.0f)) / m.attenuation_distance;
    }
    in.emissive = !is_black(m.emissive) && is_valid_radiance(m.emissive);
    in.textured = m.base_color_texture.valid() || m.metallic_roughness_texture.valid() || m.normal_texture.valid() ||
                  m.emissive_texture.valid() || m.transmission_texture.valid() || m.specular_texture.valid() ||
                  m.specular_color_texture.valid() || m.anisotropy_texture.valid();
    in.needs_tangent = m.normal_texture.valid() || (m.lobe.empty() && (m.anisotropy_strength != 0.0f ||
                                                                        m.anisotropy_texture.valid()));
    in.has_delta = m.roughness == 0.0f || has_transmission;
    // The layers and the diffuse transmission of the glTF core (see bsdf()).
    if (m.lobe.empty()) {
      e.coat = m.clearcoat > 0.0f;
      e.sheen = !is_black(m.sheen_color);
      e.diffuse_transmission =
          m.diffuse_transmission > 0.0f && (m.metallic < 1.0f || m.metallic_roughness_texture.valid());
      in.transmissive = in.transmissive || e.diffuse_transmission;
      in.textured = in.textured ||
                    (e.coat && (m.clearcoat_texture.valid() || m.clearcoat_roughness_texture.valid() ||
                                m.clearcoat_normal_texture.valid())) ||
                    (e.sheen && (m.sheen_color_texture.valid() || m.sheen_roughness_texture.valid())) ||
                    (e.diffuse_transmission &&
                     (m.diffuse_transmission_texture.valid() || m.diffuse_transmission_color_texture.valid()));
      in.needs_tangent = in.needs_tangent || (e.coat && m.clearcoat_normal_texture.valid());
      e.iridescence = m.iridescence > 0.0f;
      in.textured = in.textured || (e.iridescence && (m.iridescence_texture.valid() ||
                                                      m.iridescence_thickness_texture.valid()));
      // A texture can only scale the coat's roughness down, to 0 (a delta).
      e.coat_smooth = e.coat && (m.clearcoat_roughness == 0.0f || m.clearcoat_roughness_texture.valid());
      in.has_delta = in.has_delta || e.coat_smooth;
    }
    in.alpha_tested = m.alpha_mode != scene::AlphaMode::Opaque;
    // KHR_materials_dispersion acts on the refracting solid of
    // KHR_materials_volume (a thin wall does not bend light).
    if (in.has_volume && m.dispersion > 0.0f && std::isfinite(m.dispersion)) {
      e.cauchy = CauchyIor::from_gltf(m.ior, m.dispersion);
      in.dispersive = e.cauchy.dispersive();
    }
    if (m.lobe == "measured") {  // isotropic, reflection only, no delta
      in.custom = true;
      e.custom_lobe = measured_lobe(m, material_label(scene, index, m));
      in.has_delta = false;
      in.glossy = true;  // a tabulated, non-delta reflection (scene analysis)
      return e;
    }
    if (!m.lobe.empty()) {
      in.custom = true;
      ParamReader::Map params;
      for (const auto& [k, v] : m.lobe_params) params[normalize_param_name(k)] = ParamValue{v.numbers, v.text};
      AnyLobe lobe;
      try {
        // "diffuse": r,g,b (or one number) in [0, 1] adds a Lambert term to
        // any lobe (how `odraz fit` writes the microfacet models).
        if (auto it = params.find("diffuse"); it != params.end()) {
          ParamReader::Map d{{"diffuse", it->second}};
          ParamReader dp(m.lobe, d);
          e.custom_diffuse = dp.spectrum("diffuse", Spectrum(0.0f), 0.0f, 1.0f);
          params.erase(it);
        }
        lobe = make_lobe(m.lobe, params);
      } catch (const ParamError& err) {
        throw InputError(material_label(scene, index, m) + ": ODRAZ_materials_bsdf: " + err.what());
      }
      // Every registered lobe is a component (material.h); make_lobe ran its check().
      e.custom_lobe = std::visit([](const auto& l) -> Component { return l; }, lobe);
      in.needs_tangent = in.needs_tangent || anisotropic(e.custom_lobe);
      const BsdfFlags f = std::visit([](const auto& l) { return l.flags(); }, e.custom_lobe);
      in.has_delta = is_delta(f);
      in.transmissive = has(f, BsdfFlags::Transmission);
      // Lobe types from the lobe's flags (the renderer's transmissive custom
      // lobes, dielectric and rough-dielectric, refract).
      in.diffuse = has(f, BsdfFlags::Diffuse);
      in.glossy = has(f, BsdfFlags::Glossy);
      in.delta_reflection = has(f, BsdfFlags::Specular) && has(f, BsdfFlags::Reflection);
      in.delta_transmission = has(f, BsdfFlags::Specular) && has(f, BsdfFlags::Transmission);
      in.rough_transmission = !has(f, BsdfFlags::Specular) && has(f, BsdfFlags::Transmission);
      in.refraction = has(f, BsdfFlags::Transmission) && lobe_eta(lobe) != 1.0f;
      in.anisotropic = anisotropic(e.custom_lobe);
      in.diffuse = in.diffuse || !is_black(e.custom_diffuse);
      if (const Lambert* l = std::get_if<Lambert>(&e.custom_lobe); l && is_black(e.custom_diffuse)) {
        in.lambert = !m.normal_texture.valid() && !in.alpha_tested;
        in.lambert_rho = l->rho;
      }
    } else {
      // glTF core: which of the components of Materials::bsdf can be
      // non-zero somewhere (a texture can only scale a factor down).
      const bool metal = m.metallic > 0.0f;
      const bool dielectric = m.metallic < 1.0f || m.metallic_roughness_texture.valid();
      const bool specular_layer =
          metal || (dielectric && m.specular > 0.0f && (!in.has_volume || m.transmission < 1.0f ||
                                                        m.transmission_texture.valid()));
      const bool smooth = m.roughness == 0.0f;
      in.anisotropic = specular_layer && (m.anisotropy_strength != 0.0f || m.anisotropy_texture.valid());
      in.delta_reflection = specular_layer && smooth;
      in.glossy = specular_layer && !smooth;
      in.diffuse = dielectric && (m.transmission < 1.0f || m.transmission_texture.valid());
      if (dielectric && has_transmission) {
        if (in.has_volume) {
          in.refraction = true;
          in.delta_transmission = smooth;
          in.delta_reflection = in.delta_reflection || smooth;
          in.rough_transmission = !smooth;
          in.glossy = in.glossy || !smooth;
        } else {
          in.delta_transmission = true;  // thin-walled pass-through
        }
      }
      // Layers above the material and the diffuse transmission.
      in.delta_reflection = in.delta_reflection || e.coat_smooth;
      in.glossy = in.glossy || (e.coat && m.clearcoat_roughness > 0.0f) || e.sheen;
      in.diffuse = in.diffuse || e.diffuse_transmission;
      // Exactly Lambert(base colour): no specular layer (metallic 0,
      // specular 0), no transmission, constant base colour, flat, opaque,
      // no layer above it.
      // The film acts on the specular lobes and on a solid's refracting interface.
      e.iridescence = e.iridescence && (specular_layer || (dielectric && has_transmission && in.has_volume));
      in.iridescent = e.iridescence;
      in.coated_emission = in.emissive && e.coat;
      in.lambert = m.metallic == 0.0f && m.specular == 0.0f && !has_transmission && !m.base_color_texture.valid() &&
                   !m.normal_texture.valid() && !in.alpha_tested && !e.coat && !e.sheen && !e.diffuse_transmission;
      in.lambert_rho = clamp01(m.base_color);
    }
    in.normal_mapped = m.normal_texture.valid();
    if (m.unlit && m.lobe.empty()) {
      // KHR_materials_unlit: no lobe at all; the base colour is emitted
      // (emitted()), which makes it visible to rays but not a light source.
      MaterialInfo u;
      u.unlit = u.emissive = true;
      u.double_sided = in.double_sided;
      u.alpha_tested = in.alpha_tested;
      u.textured = m.base_color_texture.valid();
      in = u;
    }
    if (!in.lambert) in.lambert_rho = Spectrum(0.0f);
    return e;
  };
  entries_.reserve(scene.materials.size());
  for (size_t i = 0; i < scene.materials.size(); ++i) entries_.push_back(make_entry(scene.materials[i], int(i)));
  default_ = make_entry(scene::Material{}, -1);
  fast_.push_back({default_.info.lambert_rho, default_.info.emissive, !default_.info.custom});
  for (const Entry& e : entries_) fast_.push_back({e.info.lambert_rho, e.info.emissive, !e.info.custom});
  // Build the albedo table now (not in the middle of the first render pass),
  // if some primitive uses a glTF core material with a specular layer (the
  // only users of the table; an all-Lambert scene never builds it).
  bool core = false, coat = false, sheen = false;
  for (const scene::Mesh& mesh : scene.meshes)
    for (const scene::Primitive& p : mesh.primitives) {
      const Entry& e = entry(p.material);
      core = core || (!e.info.custom && (e.m.metallic > 0.0f || e.m.specular > 0.0f));
      coat = coat || (e.coat && !e.coat_smooth) || (e.coat && e.m.clearcoat_roughness_texture.valid());
      sheen = sheen || e.sheen;
    }
  if (core) (void)GgxAlbedoTable::get();
  if (coat) (void)ClearcoatAlbedoTable::get(Clearcoat{}.eta);
  if (sheen) (void)SheenAlbedoTable::get();
}

// {"lobe": "measured", "file": PATH (resolved by the loader), "scale": s | [r, g, b]}
Measured Materials::measured_lobe(const scene::Material& m, const std::string& label) {
  ParamReader::Map params;
  for (const auto& [k, v] : m.lobe_params) params[normalize_param_name(k)] = ParamValue{v.numbers, v.text};
  Measured lobe;
  std::string path;
  try {
    const MeasuredParams mp = measured_params(params);
    path = mp.file;
    lobe.scale = mp.scale;
  } catch (const ParamError& err) {
    throw InputError(label + ": ODRAZ_materials_bsdf: " + err.what());
  }
  auto it = measured_tables_.find(path);
  if (it == measured_tables_.end()) {
    try {
      it = measured_tables_.emplace(path, std::make_unique<const MeasuredBrdf>(io::read_measured(path))).first;
    } catch (const io::BrdfFileError& err) {
      throw InputError(label + ": ODRAZ_materials_bsdf: " + err.what());
    }
  }
  lobe.table = it->second.get();
  return lobe;
}

const Materials::Entry& Materials::entry(int material) const {
  if (material < 0 || size_t(material) >= entries_.size()) return default_;
  return entries_[size_t(material)];
}

const MaterialInfo& Materials::info(int material) const { return entry(material).info; }

Spectrum Materials::emission(int material, const Vec2 uv[2]) const {
  const Entry& e = entry(material);
  if (!e.info.emissive || e.info.unlit) return Spectrum(0.0f);
  Spectrum le = e.m.emissive;
  if (e.m.emissive_texture.valid()) le *= rgb(textures_.lookup(e.m.emissive_texture, uv, true));
  return is_valid_radiance(le) ? le : Spectrum(0.0f);
}

Spectrum Materials::mean_emission(int material) const {
  const Entry& e = entry(material);
  if (!e.info.emissive) return Spectrum(0.0f);
  return e.m.emissive * textures_.mean_luminance(e.m.emissive_texture, true);
}

float Materials::opacity(const geometry::SurfacePoint& sp) const {
  const Entry& e = entry(sp.material);
  if (!e.info.alpha_tested) return 1.0f;
  float a = e.m.alpha;
  // Level 0 (unfiltered), as shadow rays see it: a filtered coverage would
  // differ between a path and the shadow rays that test the same point.
  if (e.m.base_color_texture.valid()) a *= textures_.lookup(e.m.base_color_texture, sp.uv, true).a;
  if (!e.info.custom) a *= sp.color.a;  // COLOR_0's alpha (core glTF)
  if (e.m.alpha_mode == scene::AlphaMode::Mask) return a >= e.m.alpha_cutoff ? 1.0f : 0.0f;
  return clamp01(a);
}

Spectrum Materials::emitted(const geometry::SurfacePoint& sp, Vec3 wo) const {
  const Entry& e = entry(sp.material);
  if (!e.info.emissive) return Spectrum(0.0f);
  // Front face only (the side the geometric normal faces) unless double-sided.
  if (!e.info.double_sided && !(glm::dot(wo, sp.geometric_normal) > 0.0f)) return Spectrum(0.0f);
  if (e.info.unlit) {
    // KHR_materials_unlit: L = base colour x texture x COLOR_0, exactly.
    Spectrum c = e.m.base_color;
    if (e.m.base_color_texture.valid()) c *= rgb(textures_.lookup(e.m.base_color_texture, sp, true));
    return clamp01(c * rgb(sp.color));
  }
  // Unfiltered (level 0), as light sampling evaluates it at its points: MIS
  // weighs two estimates of the same emission.
  const Spectrum le = emission(sp.material, sp.uv);
  if (!e.info.coated_emission) return le;
  return le * coat_emission_factor(sp.material, sp.uv, glm::dot(wo, sp.geometric_normal));
}

float Materials::coat_emission_factor(int material, const Vec2 uv[2], float cos_o) const {
  const Entry& e = entry(material);
  if (!e.info.coated_emission) return 1.0f;
  float c = e.m.clearcoat;
  if (e.m.clearcoat_texture.valid()) c *= textures_.lookup(e.m.clearcoat_texture, uv, false).r;
  // The coat lobe's own Fresnel (exact, IOR 1.5; odraz/lobes/clearcoat.h).
  const float f = fresnel_dielectric(std::abs(cos_o), Clearcoat{}.eta);
  return std::clamp(1.0f - clamp01(c) * f, 0.0f, 1.0f);
}

glm::vec4 Materials::tangent(const geometry::Hit& hit, const geometry::SurfacePoint& sp, int uv_set) const {
  if (sp.tangent.w != 0.0f) return sp.tangent;
  const Vec3 n = sp.shading_normal;
  const Frame fallback = Frame::from_normal(n);
  const glm::vec4 arbitrary(fallback.s, 1.0f);
  if (hit.instance < 0 || size_t(hit.instance) >= scene_.instances.size()) return arbitrary;
  const scene::Instance& inst = scene_.instances[size_t(hit.instance)];
  if (inst.mesh < 0 || size_t(inst.mesh) >= scene_.meshes.size()) return arbitrary;
  const scene::Mesh& mesh = scene_.meshes[size_t(inst.mesh)];
  if (hit.primitive < 0 || size_t(hit.primitive) >= mesh.primitives.size()) return arbitrary;
  const scene::Primitive& prim = mesh.primitives[size_t(hit.primitive)];
  const auto& uvs = prim.texcoords[std::clamp(uv_set, 0, 1)];
  if (size_t(hit.triangle) >= prim.triangle_count() || uvs.empty()) return arbitrary;
  uint32_t idx[3];
  for (int k = 0; k < 3; ++k) {
    idx[k] = prim.indices[3 * size_t(hit.triangle) + size_t(k)];
    // Guard: indices are validated by the loader; re-check before reading.
    if (idx[k] >= prim.positions.size() || idx[k] >= uvs.size()) return arbitrary;
  }
  const glm::mat3 lin(inst.object_to_world);
  const Vec3 dp1 = lin * (prim.positions[idx[1]] - prim.positions[idx[0]]);
  const Vec3 dp2 = lin * (prim.positions[idx[2]] - prim.positions[idx[0]]);
  const Vec2 duv1 = uvs[idx[1]] - uvs[idx[0]], duv2 = uvs[idx[2]] - uvs[idx[0]];
  // Solve [dp1 dp2] = [dpdu dpdv] [duv1 duv2]:
  //   dpdu = (dv2 dp1 - dv1 dp2) / det, dpdv = (du1 dp2 - du2 dp1) / det.
  const float det = duv1.x * duv2.y - duv1.y * duv2.x;
  if (!(std::abs(det) > 1e-20f) || !std::isfinite(det)) return arbitrary;  // Guard: degenerate uvs
  const Vec3 dpdu = (duv2.y * dp1 - duv1.y * dp2) / det;
  const Vec3 dpdv = (duv1.x * dp2 - duv2.x * dp1) / det;
  const Vec3 t = dpdu - glm::dot(dpdu, n) * n;
  const float l2 = glm::dot(t, t);
  if (!(l2 > 1e-30f) || !std::isfinite(l2)) return arbitrary;  // Guard: dp/du parallel to N
  const Vec3 tu = t / std::sqrt(l2);
  const float w = glm::dot(glm::cross(n, tu), dpdv) < 0.0f ? 1.0f : -1.0f;
  return glm::vec4(tu, w);
}

// E_film(wo) = integral F_film(wo.m) of the F = 1 GGX lobe, estimated as
//   E_1(mu) x sum_k F_film(wo.m_k) g_k / sum_k g_k,  g_k = G2(wo, wi_k) / G1(wo),
// over kFilmAlbedoPoints = 21 points m_k of the visible normals on the
// Fibonacci lattice (weights as TorranceSparrow::sample()'s; 8 points
// underestimated E by 1 % at 80 degrees, roughness 0.3, film IOR 1.8): the F = 1 albedo from the table,
// the film's Fresnel averaged over the facets the lobe reflects from. Smooth:
// F_film(mu) exactly. (`ir` carries the distribution, the film and the
// wavelength; its weight and plain Fresnel are not used.)
namespace {
constexpr int kFilmAlbedoPoints = 21;
Spectrum film_albedo(const Iridescent& ir, Vec3 wo_local, float e1) {
  const float mu = std::abs(wo_local.z);
  auto film = [&ir](float c) {
    return ir.wavelength_nm > 0.0f ? Spectrum(ir.film.reflectance(c, ir.wavelength_nm)) : ir.film.reflectance_rgb(c);
  };
  if (ir.distribution.effectively_smooth()) return film(mu);
  const Vec3 wo(wo_local.x, wo_local.y, std::clamp(mu, 1e-4f, 1.0f));  // Guard: as the albedo tables
  Spectrum sum(0.0f);
  float wsum = 0.0f;
  for (int k = 0; k < kFilmAlbedoPoints; ++k) {
    const Vec3 m = ir.distribution.sample_visible(wo, albedo_lattice_point(k, kFilmAlbedoPoints));
    const float c = glm::dot(wo, m);
    if (!(c > 0.0f)) continue;
    const Vec3 wi = reflect(wo, m);
    if (!(wi.z > 0.0f)) continue;
    const float g = ir.distribution.G(wo, wi, m, ir.masking);  // G2 / G1 up to the constant G1(wo)
    sum += film(c) * g;
    wsum += g;
  }
  // Guard: no point reflected above the horizon: the film at the view angle.
  return wsum > 0.0f ? clamp01(e1 * sum / wsum) : e1 * film(mu);
}
}  // namespace

void Materials::bsdf(const geometry::Hit& hit, const geometry::SurfacePoint& sp, Vec3 wo, Bsdf* out,
                      float wavelength_nm) const {
  out->clear();
  const Entry& e = entry(sp.material);
  const scene::Material& m = e.m;
  Vec3 ng = sp.geometric_normal;
  Vec3 ns = sp.shading_normal;

  // Tangent frame (only when something needs it).
  Vec3 tangent_dir(0.0f);
  float alpha_x = 0.0f, alpha_y = 0.0f;
  const float roughness = clamp01(m.roughness * (m.metallic_roughness_texture.valid()
                                                     ? textures_.lookup(m.metallic_roughness_texture, sp, false).g
                                                     : 1.0f));
  const float alpha = roughness_to_alpha(roughness);
  alpha_x = alpha_y = alpha;
  Vec3 coat_n(0.0f);  // the coat's normal (world), when a clearcoat normal map gives it
  if (e.info.needs_tangent) {
    const int uv_set = m.normal_texture.valid()             ? m.normal_texture.texcoord
                       : m.clearcoat_normal_texture.valid() ? m.clearcoat_normal_texture.texcoord
                                                            : m.anisotropy_texture.texcoord;
    const glm::vec4 t4 = tangent(hit, sp, uv_set);
    const Vec3 n = ns;
    const Vec3 t = safe_normalize(Vec3(t4) - glm::dot(Vec3(t4), n) * n, Frame::from_normal(n).s);
    const Vec3 b = glm::cross(n, t) * (t4.w < 0.0f ? -1.0f : 1.0f);
    tangent_dir = t;
    if (m.normal_texture.valid()) {
      // Tangent-space normal map: n_ts = (2 c - 1) (scale, scale, 1),
      // n = normalize(T n_ts.x + B n_ts.y + N n_ts.z).
      const glm::vec4 c = textures_.lookup(m.normal_texture, sp, false);
      const Vec3 nts((2.0f * c.r - 1.0f) * m.normal_texture.scale, (2.0f * c.g - 1.0f) * m.normal_texture.scale,
                     2.0f * c.b - 1.0f);
      ns = safe_normalize(t * nts.x + b * nts.y + n * nts.z, n);
    }
    if (e.coat && m.clearcoat_normal_texture.valid()) {
      // KHR_materials_clearcoat: the coat's own tangent-space normal map,
      // read as normalTexture is (it perturbs the surface normal, not the
      // base's normal-mapped one).
      const glm::vec4 c = textures_.lookup(m.clearcoat_normal_texture, sp, false);
      const float sc = m.clearcoat_normal_texture.scale;
      coat_n = safe_normalize(t * ((2.0f * c.r - 1.0f) * sc) + b * ((2.0f * c.g - 1.0f) * sc) + n * (2.0f * c.b - 1.0f), n);
    }
    if (m.lobe.empty() && (m.anisotropy_strength != 0.0f || m.anisotropy_texture.valid())) {
      // KHR_materials_anisotropy: direction (texture RG in [-1, 1], default
      // (1, 0)) rotated by anisotropyRotation in the tangent plane; strength
      // = anisotropyStrength x texture B; alpha_t = mix(alpha, 1, s^2) along
      // it, alpha_b = alpha across.
      Vec2 dir(1.0f, 0.0f);
      float strength = m.anisotropy_strength;
      if (m.anisotropy_texture.valid()) {
        const glm::vec4 c = textures_.lookup(m.anisotropy_texture, sp, false);
        const Vec2 d(2.0f * c.r - 1.0f, 2.0f * c.g - 1.0f);
        if (glm::dot(d, d) > 1e-12f) dir = glm::normalize(d);
        strength *= c.b;
      }
      strength = clamp01(strength);
      const float cr = std::cos(m.anisotropy_rotation), sr = std::sin(m.anisotropy_rotation);
      const Vec2 rd(cr * dir.x - sr * dir.y, sr * dir.x + cr * dir.y);
      tangent_dir = rd.x * t + rd.y * b;
      alpha_x = alpha + (1.0f - alpha) * strength * strength;
      alpha_y = alpha;
    }
  }

  // Orientation and light-leak rules (see material.h).
  const OrientedNormals oriented = orient_normals(ng, ns, wo, !e.info.transmissive);
  ng = oriented.ng;
  ns = oriented.ns;
  out->ng = ng;
  out->frame = e.info.needs_tangent ? Frame::from_normal_tangent(ns, tangent_dir) : Frame::from_normal(ns);
  if (coat_n != Vec3(0.0f)) {
    // The coat normal under the same orientation rules as ns (orient_normals).
    coat_n = orient_normals(ng, coat_n, wo, false).ns;
  }

  if (e.info.unlit) {  // no scattering (KHR_materials_unlit)
    out->finalize();
    return;
  }
  if (e.info.custom) {
    if (options_.sampling != MicrofacetSampling::VisibleNormals) {  // the study's sampling knob
      Component c = e.custom_lobe;
      if (auto* ts = std::get_if<TorranceSparrow>(&c)) ts->sampling = options_.sampling;
      if (auto* rd = std::get_if<RoughDielectric>(&c)) rd->sampling = options_.sampling;
      out->add(c, Spectrum(1.0f), 1.0f);
    } else {
      out->add(e.custom_lobe, Spectrum(1.0f), 1.0f);
    }
    // The fitted materials' Lambert term, under every sampling strategy.
    if (!is_black(e.custom_diffuse)) out->add(Lambert{e.custom_diffuse}, Spectrum(1.0f), average(e.custom_diffuse));
    out->finalize();
    return;
  }

  // ---- glTF core ----
  Spectrum base = m.base_color;
  if (m.base_color_texture.valid()) base *= rgb(textures_.lookup(m.base_color_texture, sp, true));
  base = clamp01(base * rgb(sp.color));  // COLOR_0 multiplies the base colour (core glTF)
  float metallic = m.metallic;
  if (m.metallic_roughness_texture.valid()) metallic *= textures_.lookup(m.metallic_roughness_texture, sp, false).b;
  metallic = clamp01(metallic);
  float transmission = m.transmission;
  if (transmission > 0.0f && m.transmission_texture.valid())
    transmission *= textures_.lookup(m.transmission_texture, sp, false).r;
  transmission = clamp01(transmission);
  float specular = m.specular;
  if (m.specular_texture.valid()) specular *= textures_.lookup(m.specular_texture, sp, false).a;
  specular = clamp01(specular);
  Spectrum specular_color = m.specular_color;
  if (m.specular_color_texture.valid()) specular_color *= rgb(textures_.lookup(m.specular_color_texture, sp, true));
  // Guard: NaN or negative colour reads as 0 (any positive value is allowed).
  for (int c = 0; c < 3; ++c) specular_color[c] = specular_color[c] > 0.0f ? specular_color[c] : 0.0f;
  // Guard: a negative or NaN ior falls back to glTF's default 1.5 (0 is legal: F0 = 1).
  float ior = m.ior >= 0.0f && std::isfinite(m.ior) ? m.ior : 1.5f;
  if (wavelength_nm > 0.0f && e.info.dispersive) ior = e.cauchy(wavelength_nm);
  const Spectrum f0_dielectric = glm::min(Spectrum(sqr((ior - 1.0f) / (ior + 1.0f))) * specular_color, Spectrum(1.0f));

  // ---- layers above the material: KHR_materials_clearcoat over
  // KHR_materials_sheen over the rest (Bsdf::add_layer: each scales what is
  // added after it by albedo scaling) ----
  const Vec3 wo_local = out->frame.to_local(wo);
  if (e.coat) {
    CoatComponent cc;
    float c = m.clearcoat, cr = m.clearcoat_roughness;
    if (m.clearcoat_texture.valid()) c *= textures_.lookup(m.clearcoat_texture, sp, false).r;
    if (m.clearcoat_roughness_texture.valid()) cr *= textures_.lookup(m.clearcoat_roughness_texture, sp, false).g;
    cc.lobe.factor = clamp01(c);
    cc.lobe.roughness = clamp01(cr);
    if (coat_n != Vec3(0.0f) && coat_n != ns) {
      cc.own_frame = true;
      cc.frame = Frame::from_normal(safe_normalize(out->frame.to_local(coat_n), Vec3(0.0f, 0.0f, 1.0f)));
    }
    out->add_layer(cc, cc.layer_albedo_at(wo_local), wo_local);
  }
  if (e.sheen) {
    Sheen sh;
    sh.color = m.sheen_color;
    if (m.sheen_color_texture.valid()) sh.color *= rgb(textures_.lookup(m.sheen_color_texture, sp, true));
    sh.color = clamp01(sh.color);
    sh.roughness = m.sheen_roughness;
    if (m.sheen_roughness_texture.valid()) sh.roughness *= textures_.lookup(m.sheen_roughness_texture, sp, false).a;
    sh.roughness = clamp01(sh.roughness);
    out->add_layer(sh, sh.layer_albedo(wo_local.z), wo_local);
  }

  const float mu = std::abs(wo_local.z);
  // The table only where a specular layer needs it (metallic > 0 or
  // specular > 0, as the constructor prebuilt it).
  const GgxAlbedoTable* table = metallic > 0.0f || specular > 0.0f ? &GgxAlbedoTable::get() : nullptr;
  const float alpha_eff = std::sqrt(alpha_x * alpha_y);  // the table is isotropic
  const MicrofacetDistribution dist = MicrofacetDistribution::ggx(alpha_x, alpha_y);
  const float wd = 1.0f - metallic;
  const bool volume = e.info.has_volume;

  // One specular lobe for metal and dielectric together: both are GGX with
  // the same alphas and a Schlick Fresnel, which is linear in F0 and F90, so
  //   metallic Schlick(base) + wd s Schlick(F0d) = tint Schlick(F0')
  // with tint = metallic + wd s and F0' = (metallic base + wd s F0d) / tint.
  // s is the dielectric specular weight: specular (KHR_materials_specular),
  // times (1 - transmission) for solids, whose BTDF lobe reflects itself.
  const float s_layer = wd * specular * (volume ? 1.0f - transmission : 1.0f);
  const float tint = metallic + s_layer;
  // KHR_materials_iridescence: w = iridescenceFactor x texture R, film
  // thickness d = mix(minimum, maximum, texture G) (maximum without one).
  float irid = 0.0f, film_d = 0.0f;
  if (e.iridescence) {
    irid = m.iridescence;
    if (m.iridescence_texture.valid()) irid *= textures_.lookup(m.iridescence_texture, sp, false).r;
    irid = clamp01(irid);
    film_d = m.iridescence_thickness_max;
    if (m.iridescence_thickness_texture.valid()) {
      const float g = clamp01(textures_.lookup(m.iridescence_thickness_texture, sp, false).g);
      film_d = m.iridescence_thickness_min + g * (m.iridescence_thickness_max - m.iridescence_thickness_min);
    }
  }
  // The albedo of the dielectric's film lobe at wo (for the weight of the
  // layer below).
  Spectrum film_d_albedo(0.0f);
  // (Only when something lies below: a black base makes the weight moot.)
  const bool below = !is_black(base) || transmission > 0.0f || e.diffuse_transmission;
  if (irid > 0.0f && wd > 0.0f && specular > 0.0f && below) {
    Iridescent ir;
    ir.distribution = dist;
    ir.film = ThinFilm::dielectric(film_d, m.iridescence_ior, ior);
    ir.wavelength_nm = wavelength_nm > 0.0f ? wavelength_nm : 0.0f;
    film_d_albedo = film_albedo(ir, wo_local, table->e1(mu, alpha_eff));
  }
  if (irid > 0.0f && tint > 0.0f) {
    // Two lobes, as the extension's BRDF writes them: the metal's Fresnel
    // mix(Schlick(base colour), F_film(base colour as F0), w) and the
    // dielectric's mix(Schlick(F0d), F_film(ior), w), each GGX with the
    // same alphas; film of index iridescenceIor and thickness d.
    Iridescent ir;
    ir.distribution = dist;
    ir.sampling = options_.sampling;
    ir.weight = irid;
    ir.wavelength_nm = wavelength_nm > 0.0f ? wavelength_nm : 0.0f;
    if (metallic > 0.0f) {
      ir.film = ThinFilm::from_f0(film_d, m.iridescence_ior, base);
      ir.plain = Fresnel::schlick(base);
      ir.tint = Spectrum(metallic);
      out->add(ir, Spectrum(1.0f), metallic * average(table->albedo(mu, alpha_eff, base, 1.0f)));
    }
    if (s_layer > 0.0f) {
      ir.film = ThinFilm::dielectric(film_d, m.iridescence_ior, ior);
      ir.plain = Fresnel::schlick(f0_dielectric);
      if (options_.exact_fresnel && specular_color == Spectrum(1.0f)) ir.plain = Fresnel::dielectric(ior);
      ir.tint = Spectrum(std::min(s_layer, 1.0f));
      out->add(ir, Spectrum(1.0f), std::min(s_layer, 1.0f) * average(table->albedo(mu, alpha_eff, f0_dielectric, 1.0f)));
    }
  } else if (tint > 0.0f) {
    const Spectrum f0 = clamp01((metallic * base + s_layer * f0_dielectric) / tint);
    TorranceSparrow ts;
    ts.distribution = dist;
    ts.fresnel = Fresnel::schlick(f0);
    ts.sampling = options_.sampling;
    // Exact dielectric Fresnel of the ior where the lobe is a plain dielectric's.
    if (options_.exact_fresnel && metallic == 0.0f && specular_color == Spectrum(1.0f))
      ts.fresnel = Fresnel::dielectric(ior);
    ts.tint = Spectrum(std::min(tint, 1.0f));
    const Spectrum e_spec = std::min(tint, 1.0f) * table->albedo(mu, alpha_eff, f0, 1.0f);
    out->add(ts, Spectrum(1.0f), average(e_spec));
  }
  if (wd > 0.0f) {
    // The layer under the dielectric's specular lobe, weighted by
    // 1 - E_spec(wo) of that lobe alone (specular x Schlick(F0d)).
    // With iridescence, E_spec = (1 - w) E_Schlick(F0d) + w E_film(wo)
    // (film_albedo; see docs/scene-format.md).
    Spectrum e_under(0.0f);
    if (specular > 0.0f) {
      e_under = table->albedo(mu, alpha_eff, f0_dielectric, 1.0f);
      if (irid > 0.0f) e_under = (1.0f - irid) * e_under + irid * film_d_albedo;
    }
    const Spectrum under = specular > 0.0f ? clamp01(Spectrum(1.0f) - specular * e_under) : Spectrum(1.0f);
    const Spectrum w_diffuse = wd * (1.0f - transmission) * under;
    if (e.diffuse_transmission) {
      // KHR_materials_diffuse_transmission: the diffuse base becomes
      // mix(Lambert(base colour), Lambertian BTDF(colour), factor).
      DiffuseTransmission dt;
      dt.rho_r = base;
      dt.rho_t = m.diffuse_transmission_color;
      if (m.diffuse_transmission_color_texture.valid())
        dt.rho_t *= rgb(textures_.lookup(m.diffuse_transmission_color_texture, sp, true));
      dt.rho_t = clamp01(dt.rho_t);
      float t = m.diffuse_transmission;
      if (m.diffuse_transmission_texture.valid()) t *= textures_.lookup(m.diffuse_transmission_texture, sp, false).a;
      dt.transmission = clamp01(t);
      out->add(dt, w_diffuse, average(w_diffuse * dt.albedo(wo_local)));
    } else {
      out->add(Lambert{base}, w_diffuse, average(w_diffuse * base));
    }
    if (transmission > 0.0f) {
      if (volume) {
        const Spectrum w = Spectrum(wd * transmission);
        if (roughness == 0.0f) {
          Dielectric d;
          d.eta = ior;
          d.tint_t = base;
          if (irid > 0.0f) {
            // KHR_materials_iridescence on the solid's interface (InterfaceFilm).
            FilmedDielectric fd;
            fd.lobe = d;
            fd.film = InterfaceFilm::make(film_d, m.iridescence_ior, ior, irid, wavelength_nm > 0.0f ? wavelength_nm : 0.0f);
            out->add(fd, w, average(w));
          } else {
            out->add(d, w, average(w));
          }
        } else {
          TintedRoughDielectric rd;
          rd.lobe.distribution = dist;
          rd.lobe.sampling = options_.sampling;
          rd.lobe.eta = ior;
          rd.tint_t = base;
          if (irid > 0.0f) {
            rd.filmed = true;
            rd.film = InterfaceFilm::make(film_d, m.iridescence_ior, ior, irid, wavelength_nm > 0.0f ? wavelength_nm : 0.0f);
          }
          out->add(rd, w, average(w));
        }
      } else {
        const Spectrum w = wd * transmission * under;
        if (roughness == 0.0f) {
          out->add(PassThrough{base}, w, average(w * base));
        } else {
          ThinRoughTransmission t;
          t.lobe.distribution = dist;
          t.transmittance = base;
          out->add(t, w, average(w * base));
        }
      }
    }
  }
  out->finalize();
}

std::string describe_lobes(const scene::Material& m) {
  char buf[256];
  if (!m.lobe.empty()) {
    std::string out = m.lobe;
    std::string params;
    for (const auto& [k, v] : m.lobe_params) {
      params += (params.empty() ? "" : ", ") + k + " ";
      if (!v.text.empty()) params += v.text;
      for (size_t i = 0; i < v.numbers.size(); ++i) {
        std::snprintf(buf, sizeof buf, "%s%g", i ? "," : "", double(v.numbers[i]));
        params += buf;
      }
    }
    return out + (params.empty() ? "" : " (" + params + ")");
  }
  const float alpha = roughness_to_alpha(std::clamp(m.roughness, 0.0f, 1.0f));
  const bool textured = m.metallic_roughness_texture.valid();
  std::string out;
  const float wd = 1.0f - m.metallic;
  const bool volume = m.has_volume && m.transmission > 0.0f;
  std::snprintf(buf, sizeof buf, "torrance-sparrow (GGX alpha %.3g%s%s, smith-correlated, Schlick F0 = ", double(alpha),
                textured ? " x texture" : "", m.anisotropy_strength != 0.0f ? ", anisotropic" : "");
  out = buf;
  if (m.metallic >= 1.0f) out += "base colour)";
  else if (m.metallic <= 0.0f) {
    std::snprintf(buf, sizeof buf, "%.3g", double(sqr((m.ior - 1.0f) / (m.ior + 1.0f))));
    out += std::string(buf) + (m.specular != 1.0f || m.specular_color != Spectrum(1.0f) ? " x specular)" : ")");
  } else {
    std::snprintf(buf, sizeof buf, "mix of base colour and %.3g by metallic %.3g)",
                  double(sqr((m.ior - 1.0f) / (m.ior + 1.0f))), double(m.metallic));
    out += buf;
  }
  if (m.iridescence > 0.0f) {
    // KHR_materials_iridescence on that Fresnel (Materials::bsdf).
    if (m.iridescence_thickness_texture.valid())
      std::snprintf(buf, sizeof buf, "%.4g-%.4g nm by texture", double(m.iridescence_thickness_min),
                    double(m.iridescence_thickness_max));
    else
      std::snprintf(buf, sizeof buf, "%.4g nm", double(m.iridescence_thickness_max));
    const std::string thickness = buf;
    std::snprintf(buf, sizeof buf,
                  " with a thin-film Fresnel (iridescent: film IOR %.3g, thickness %s) mixed in by %.3g%s",
                  double(m.iridescence_ior), thickness.c_str(), double(m.iridescence),
                  m.iridescence_texture.valid() ? " x texture" : "");
    out += buf;
  }
  const bool dt = m.diffuse_transmission > 0.0f;
  if (wd > 0.0f) {
    if (m.transmission < 1.0f && dt) {
      std::snprintf(buf, sizeof buf,
                    " + diffuse-transmission (base colour reflected x %.3g, transmission colour passed x %.3g%s",
                    double(1.0f - m.diffuse_transmission), double(m.diffuse_transmission),
                    m.diffuse_transmission_texture.valid() ? " x texture" : "");
      out += buf;
      if (m.transmission > 0.0f) {
        std::snprintf(buf, sizeof buf, "; x %.3g", double(1.0f - m.transmission));
        out += buf;
      }
      out += ") weighted by 1 - E_spec(wo)";
    } else if (m.transmission < 1.0f) {
      out += " + lambert (base colour";
      if (m.transmission > 0.0f) {
        std::snprintf(buf, sizeof buf, " x %.3g", double(1.0f - m.transmission));
        out += buf;
      }
      out += ") weighted by 1 - E_spec(wo)";
    }
    if (m.transmission > 0.0f) {
      if (volume) {
        out += m.roughness == 0.0f ? " + dielectric (ior, solid, Beer-Lambert inside" : " + rough-dielectric (GGX, ior, solid, Beer-Lambert inside";
        out += m.iridescence > 0.0f ? ", under the same thin film)" : ")";
      }
      else out += m.roughness == 0.0f ? " + thin-walled pass-through transmission"
                             : " + thin-walled transmission blurred by GGX roughness";
    }
  }
  // The layers above it (KHR_materials_sheen, then KHR_materials_clearcoat on top).
  std::string layers;
  if (m.clearcoat > 0.0f) {
    std::snprintf(buf, sizeof buf, "clearcoat (GGX alpha %.3g%s, IOR 1.5, factor %.3g%s%s) over ",
                  double(roughness_to_alpha(m.clearcoat_roughness)),
                  m.clearcoat_roughness_texture.valid() ? " x texture" : "", double(m.clearcoat),
                  m.clearcoat_texture.valid() ? " x texture" : "",
                  m.clearcoat_normal_texture.valid() ? ", own normal map" : "");
    layers += buf;
  }
  if (!is_black(m.sheen_color)) {
    std::snprintf(buf, sizeof buf, "sheen (Charlie, colour %.3g,%.3g,%.3g%s, roughness %.3g%s) over ",
                  double(m.sheen_color.r), double(m.sheen_color.g), double(m.sheen_color.b),
                  m.sheen_color_texture.valid() ? " x texture" : "", double(m.sheen_roughness),
                  m.sheen_roughness_texture.valid() ? " x texture" : "");
    layers += buf;
  }
  if (!layers.empty()) out = layers + "[" + out + "], each layer below scaled by min(1 - E(wo), 1 - E(wi))";
  return out;
}

}  // namespace odraz::render
