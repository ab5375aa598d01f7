// odraz/lobes/clearcoat.h: the clear coat of KHR_materials_clearcoat (car
// paint, varnish): a GGX dielectric interface of IOR eta (1.5 in glTF) with
// weight c = clearcoatFactor x texture, roughness r = clearcoatRoughness
// (alpha = r^2), on top of a material (odraz/lobes/layered.h).
//
//   f_coat(wo, wi) = c F(wo.h; eta) G(wo, wi) D(h) / (4 |cos_o| |cos_i|)
//                    (Walter et al. 2007; height-correlated Smith G, Heitz 2014)
//   smooth (alpha < kSmoothAlpha): c F(cos_o; eta) delta(wi - mirror(wo)) / |cos_i|
//   F: the exact unpolarised dielectric Fresnel (glTF writes Schlick's
//   0.04 + 0.96 (1 - cos)^5 of the same IOR; the exact curve is what a
//   varnish of IOR 1.5 reflects; they differ by up to 0.036 at 85 degrees).
//   Layer albedo (for the albedo scaling of the layers below):
//     E_coat(mu) = c integral f_coat / c |cos_i| dwi
//                = c F(mu; eta)                      smooth
//                = c E_table(mu, alpha; eta)         rough,
//   E_table: ClearcoatAlbedoTable below, 32 x 32 nodes (the axes of
//   odraz/microfacet_albedo.h), 2048 lattice points per node.
// Sampling, pdf: TorranceSparrow's (visible normals); mirror symmetric.
// The coat is seen from outside; below the surface (z < 0) the lobe is its
// mirror image, like every reflection lobe of the library.
#pragma once

#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>

#include "odraz/lobe_params.h"
#include "odraz/lobes/torrance_sparrow.h"
#include "odraz/microfacet_albedo.h"

namespace odraz {

// E(mu, alpha) of the GGX (height-correlated Smith) reflection lobe with the
// exact dielectric Fresnel of eta: per node, the visible-normal estimator
// F(wo.m) G(wo, wi) / G1(wo) over kSamples lattice points (the weights of
// TorranceSparrow::sample()). Node error <= 4e-4 against 32768-point
// estimates (measured on every fourth node, eta 1.5). Built at first use per
// eta (2M visible-normal samples, measured 1.3 s in a release build on the
// shared 2-core test machine at load 9), cached for the process.
class ClearcoatAlbedoTable : public AlbedoTable {
 public:
  static constexpr int kSamples = 2048;

  static double estimate(float mu, float alpha, float eta, int samples = kSamples) {
    const MicrofacetDistribution d = MicrofacetDistribution::ggx(alpha);
    const float c = std::clamp(mu, 1e-4f, 1.0f);  // Guard: as in MicrofacetAlbedoTable::estimate
    const Vec3 wo(safe_sqrt(1.0f - c * c), 0.0f, c);
    const double w = double(d.projected_area(wo)) / double(c);  // 1 / G1(wo)
    double sum = 0.0;
    for (int k = 0; k < samples; ++k) {
      const Vec3 m = d.sample_visible(wo, albedo_lattice_point(k, samples));
      const float dot_o = glm::dot(wo, m);
      if (!(dot_o > 0.0f)) continue;
      const Vec3 wi = reflect(wo, m);
      if (!(wi.z > 0.0f)) continue;
      sum += double(fresnel_dielectric(dot_o, eta)) * double(d.G(wo, wi, m, MaskingKind::SmithHeightCorrelated)) * w;
    }
    return std::clamp(sum / samples, 0.0, 1.0);
  }

  // The table of eta, built at its first use (a cache under a mutex with a
  // per-thread memo of the last eta, as DielectricAlbedoTables::get).
  static const ClearcoatAlbedoTable& get(float eta) {
    uint32_t bits;
    std::memcpy(&bits, &eta, sizeof bits);
    thread_local uint32_t last_bits = 0;
    thread_local const ClearcoatAlbedoTable* last = nullptr;
    if (last && bits == last_bits) return *last;
    static std::mutex mutex;
    static std::map<uint32_t, std::unique_ptr<const ClearcoatAlbedoTable>> cache;
    std::lock_guard<std::mutex> lock(mutex);
    auto it = cache.find(bits);
    if (it == cache.end())
      it = cache.emplace(bits, std::unique_ptr<const ClearcoatAlbedoTable>(new ClearcoatAlbedoTable(eta))).first;
    last_bits = bits;
    last = it->second.get();
    return *last;
  }

 private:
  explicit ClearcoatAlbedoTable(float eta)
      : AlbedoTable([eta](float mu, float alpha) { return estimate(mu, alpha, eta); }) {}
};

struct Clearcoat {
  static constexpr std::string_view name = "clearcoat";

  float factor = 1.0f;     // c = clearcoatFactor x texture R, in [0, 1]
  float roughness = 0.0f;  // clearcoatRoughness x texture G, in [0, 1]; alpha = roughness^2
  float eta = 1.5f;        // the coat's IOR over the outside (glTF: 1.5)

  static constexpr std::string_view summary = "a GGX coat (KHR_materials_clearcoat) albedo-scaled over a base";
  static Clearcoat from_params(ParamReader& p) {
    Clearcoat c;
    c.factor = p.get(param::Number{"factor", 1.0f, 0.0f, 1.0f, "the coat's weight c"});
    c.roughness = p.get(param::Number{"roughness", 0.3f, 0.0f, 1.0f, "the coat's roughness, alpha = roughness^2"});
    c.eta = p.get(param::Number{"eta", 1.5f, 1e-3f, 1e3f, "the coat's IOR"});
    return c;
  }

  std::string check() const {
    return first_problem(check_range(name, "factor", factor, 0.0f, 1.0f),
                         check_range(name, "roughness", roughness, 0.0f, 1.0f), check_positive(name, "eta", eta));
  }

  // The interface as a TorranceSparrow lobe (tint 1; the weight c is applied
  // by eval and sample). Guard: NaN roughness reads as smooth, NaN eta as 1.5.
  TorranceSparrow interface() const {
    TorranceSparrow ts;
    const float r = roughness > 0.0f ? std::min(roughness, 1.0f) : 0.0f;
    ts.distribution = MicrofacetDistribution::ggx(roughness_to_alpha(r));
    ts.fresnel = Fresnel::dielectric(eta > 0.0f && std::isfinite(eta) ? eta : 1.5f);
    return ts;
  }
  float weight() const { return factor > 0.0f ? std::min(factor, 1.0f) : 0.0f; }

  BsdfFlags flags() const { return weight() > 0.0f ? interface().flags() : BsdfFlags::None; }

  Spectrum eval(Vec3 wo, Vec3 wi, TransportMode mode = TransportMode::Radiance) const {
    const float c = weight();
    return c > 0.0f ? c * interface().eval(wo, wi, mode) : Spectrum(0.0f);
  }
  float pdf(Vec3 wo, Vec3 wi, TransportMode mode = TransportMode::Radiance) const {
    return weight() > 0.0f ? interface().pdf(wo, wi, mode) : 0.0f;
  }
  BsdfSample sample(Vec3 wo, float uc, Vec2 u, TransportMode mode = TransportMode::Radiance) const {
    const float c = weight();
    if (!(c > 0.0f)) return {};
    const BsdfSample s = interface().sample(wo, uc, u, mode);
    if (!s.valid()) return {};
    return make_sample(c * s.f, s.wi, s.pdf, s.flags);
  }

  // E_coat(mu) = c x the interface's albedo at mu = |cos theta| (see above).
  float layer_albedo(float mu) const {
    const float c = weight();
    if (!(c > 0.0f)) return 0.0f;
    const TorranceSparrow ts = interface();
    const float m = std::clamp(std::abs(mu), 0.0f, 1.0f);  // Guard: NaN mu reads as 0 below
    if (ts.smooth()) return c * fresnel_dielectric(m > 0.0f ? m : 0.0f, ts.fresnel.eta);
    return c * ClearcoatAlbedoTable::get(ts.fresnel.eta).E(m, ts.distribution.alpha_x);
  }
  Spectrum albedo(Vec3 wo) const { return Spectrum(layer_albedo(wo.z)); }
};

static_assert(Lobe<Clearcoat>);

}  // namespace odraz
