// odraz/lobes/sheen.h: the "Charlie" microfiber sheen of Conty Estevez &
// Kulla (2017, "Production Friendly Microfacet Sheen BRDF"), as
// KHR_materials_sheen defines it (cloth, velvet), with r = sheenRoughness:
//
//   f(wo, wi) = color D(h) V(wo, wi),   h = normalize(wo + wi), F = 1
//   D(h) = (2 + 1/r) sin(theta_h)^(1/r) / (2 pi)     (the "Charlie" distribution)
//   V    = 1 / ((1 + Lambda(cos_o) + Lambda(cos_i)) 4 |cos_o| |cos_i|)
//   Lambda(x) = exp(L(x))                     x < 1/2
//             = exp(2 L(1/2) - L(1 - x))      x >= 1/2
//   L(x) = a / (1 + b x^c) + d x + e, (a, b, c, d, e) = mix(P1, P0, (1 - r)^2),
//   P0 = (25.3245, 3.32435, 0.16801, -1.27393, -4.85967)   (r = 0)
//   P1 = (21.5473, 3.82987, 0.19823, -1.97760, -4.32054)   (r = 1)
// (the spec's "Charlie" visibility; the Ashikhmin alternative it names is
// not energy conserving under albedo scaling, the spec says, so it is not
// offered). The spec's alphaG is sheenRoughness itself (not squared).
// Guard: r is clamped to [kMinRoughness, 1] (1/r = 1/0.07 ~ 14 keeps D
// finite in float; the Khronos sample viewer and three.js clamp the same).
//
// Symmetric in wo, wi (reciprocal). Layer albedo for the albedo scaling of
// the base (odraz/lobes/layered.h): E_sheen(mu) = max3(color) x E(mu, r),
// E tabulated by SheenAlbedoTable below (white colour).
// Sampling: uniform over wo's hemisphere, pdf = 1 / (2 pi) (Conty Estevez &
// Kulla recommend it: f cos is broad and peaks at grazing).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <string_view>

#include "odraz/lobe_params.h"
#include "odraz/bsdf.h"
#include "odraz/microfacet_albedo.h"
#include "odraz/sampling.h"

namespace odraz {

struct Sheen {
  static constexpr std::string_view name = "sheen";
  static constexpr float kMinRoughness = 0.07f;

  Spectrum color{1.0f};    // sheenColorFactor x texture, in [0, 1] per channel
  float roughness = 0.5f;  // sheenRoughnessFactor x texture alpha, in [0, 1]

  static constexpr std::string_view summary = "the Charlie sheen (KHR_materials_sheen) albedo-scaled over a base";
  static Sheen from_params(ParamReader& p) {
    Sheen s;
    s.color = p.get(param::Colour{"color", 1.0f, 0.0f, 1.0f, "sheen colour"});
    s.roughness = p.get(param::Number{"roughness", 0.5f, 0.0f, 1.0f, "sheen roughness"});
    return s;
  }

  std::string check() const {
    return first_problem(check_unit(name, "color", color), check_range(name, "roughness", roughness, 0.0f, 1.0f));
  }

  // r as the formulas use it. Guard: NaN reads as kMinRoughness.
  float r() const { return std::clamp(roughness > kMinRoughness ? roughness : kMinRoughness, kMinRoughness, 1.0f); }

  static float distribution(float sin2_h, float r) {
    const float inv = 1.0f / r;
    return (2.0f + inv) * std::pow(std::max(sin2_h, 0.0f), 0.5f * inv) * kInv2Pi;
  }
  static float L(float x, float r) {
    const float t = sqr(1.0f - r);
    const float a = 21.5473f + t * (25.3245f - 21.5473f), b = 3.82987f + t * (3.32435f - 3.82987f),
                c = 0.19823f + t * (0.16801f - 0.19823f), d = -1.97760f + t * (-1.27393f + 1.97760f),
                e = -4.32054f + t * (-4.85967f + 4.32054f);
    return a / (1.0f + b * std::pow(x, c)) + d * x + e;
  }
  // Lambda(|cos|). Guard: exp overflows to Inf for cos -> 0 (L(0) = a + e ~ 20
  // is finite, so it does not), and a NaN cos reads as 0.
  static float lambda(float cos_theta, float r) {
    const float x = std::clamp(std::abs(cos_theta), 0.0f, 1.0f);
    const float xx = x > 0.0f ? x : 0.0f;
    return xx < 0.5f ? std::exp(L(xx, r)) : std::exp(2.0f * L(0.5f, r) - L(1.0f - xx, r));
  }

  BsdfFlags flags() const { return is_black(color) ? BsdfFlags::None : BsdfFlags::GlossyReflection; }

  // f(wo, wi) for the white sheen at roughness r (scalar).
  static float white_eval(Vec3 wo, Vec3 wi, float r) {
    if (!same_hemisphere(wo, wi)) return 0.0f;
    const float co = std::abs(wo.z), ci = std::abs(wi.z);
    if (!(co > 0.0f) || !(ci > 0.0f)) return 0.0f;
    const Vec3 sum = Vec3(wo.x + wi.x, wo.y + wi.y, co + ci);  // both mirrored into z > 0
    const float l2 = glm::dot(sum, sum);
    if (!(l2 > 0.0f)) return 0.0f;
    const float cos2_h = sum.z * sum.z / l2;
    // 1 + Lo + Li first (both Lambdas are finite), then one product: the
    // value is symmetric in wo and wi bit for bit.
    const float v = 1.0f / ((1.0f + (lambda(co, r) + lambda(ci, r))) * (4.0f * (co * ci)));
    const float f = distribution(1.0f - cos2_h, r) * v;
    return std::isfinite(f) ? f : 0.0f;
  }

  Spectrum eval(Vec3 wo, Vec3 wi, TransportMode = TransportMode::Radiance) const {
    if (is_black(color)) return Spectrum(0.0f);
    return color * white_eval(wo, wi, r());
  }

  float pdf(Vec3 wo, Vec3 wi, TransportMode = TransportMode::Radiance) const {
    if (is_black(color) || !same_hemisphere(wo, wi)) return 0.0f;
    return uniform_hemisphere_pdf();
  }

  // Guard: wo in the tangent plane gives the empty sample.
  BsdfSample sample(Vec3 wo, float, Vec2 u, TransportMode mode = TransportMode::Radiance) const {
    if (wo.z == 0.0f || is_black(color)) return {};
    Vec3 wi = sample_uniform_hemisphere(u);
    if (wo.z < 0.0f) wi.z = -wi.z;
    return make_sample(eval(wo, wi, mode), wi, uniform_hemisphere_pdf(), BsdfFlags::GlossyReflection);
  }

  // E_sheen(mu) = max3(color) E(mu, r) (see above).
  float layer_albedo(float mu) const;
};

static_assert(Lobe<Sheen>);

// E(mu, r) of the white sheen on kMu x kRough nodes, bilinear in
// (t, r) with t = mu^(1/3): mu_i = (i / (kMu - 1))^3, r_j = kMinRoughness +
// (1 - kMinRoughness) j / (kRough - 1). The cube root because E rises
// steeply and concavely at grazing (0.71 at mu = 1e-4, 0.80 at 1e-3, 0.86 at
// 4e-3 for r = 0.5) and is close to linear in mu^(1/3) there; a grid
// linear in mu or sqrt(mu) under-estimates E between the grazing nodes by
// up to 0.014, which albedo scaling turns into a 1.3 % energy gain. Per node
// the estimator averages 2 pi f(wo, wi) cos_i over the hemisphere on
// kSamples lattice points mapped uniformly (the lobe's own sampler). Node
// error <= 2e-4 against 32768-point estimates (every fourth node); built at
// first use for the process: 4.2M evaluations of the lobe, measured 2.6 s
// in a release build on the shared 2-core test machine at load 9 (the
// renderer builds it only when a material has a sheen).
class SheenAlbedoTable {
 public:
  static constexpr int kMu = 64, kRough = 32;
  static constexpr int kSamples = 2048;

  static float node_mu(int i) { const float t = float(i) / float(kMu - 1); return t * t * t; }
  static float node_r(int j) { return Sheen::kMinRoughness + (1.0f - Sheen::kMinRoughness) * float(j) / float(kRough - 1); }
  float node_E(int i, int j) const { return e_[size_t(i * kRough + j)]; }

  static double estimate(float mu, float r, int samples = kSamples) {
    const float c = std::clamp(mu, 1e-6f, 1.0f);  // Guard: mu = 0 has no hemisphere above wo's horizon
    const Vec3 wo(safe_sqrt(1.0f - c * c), 0.0f, c);
    const Sheen s{Spectrum(1.0f), r};
    double sum = 0.0;
    for (int k = 0; k < samples; ++k) {
      const Vec3 wi = sample_uniform_hemisphere(albedo_lattice_point(k, samples));
      sum += double(Sheen::white_eval(wo, wi, s.r())) * double(wi.z);
    }
    return std::clamp(2.0 * M_PI * sum / samples, 0.0, 1.0);
  }

  // E(mu, r), bilinear in (mu^(1/3), r). Guard: |mu| clamped to [0, 1] (NaN
  // reads as 0), r to [kMinRoughness, 1] (NaN reads as kMinRoughness).
  float E(float mu, float r) const {
    const float m = std::clamp(std::abs(mu), 0.0f, 1.0f);
    const float t = std::cbrt(m > 0.0f ? m : 0.0f) * float(kMu - 1);
    const float rr = r > Sheen::kMinRoughness ? std::min(r, 1.0f) : Sheen::kMinRoughness;
    const float u = (rr - Sheen::kMinRoughness) / (1.0f - Sheen::kMinRoughness) * float(kRough - 1);
    const int i0 = std::min(int(t), kMu - 2), j0 = std::min(int(u), kRough - 2);
    const float a = std::clamp(t - float(i0), 0.0f, 1.0f), b = std::clamp(u - float(j0), 0.0f, 1.0f);
    auto at = [&](int i, int j) { return e_[size_t(i * kRough + j)]; };
    return (1.0f - a) * ((1.0f - b) * at(i0, j0) + b * at(i0, j0 + 1)) +
           a * ((1.0f - b) * at(i0 + 1, j0) + b * at(i0 + 1, j0 + 1));
  }

  static const SheenAlbedoTable& get() {
    static const SheenAlbedoTable table;  // thread-safe one-time initialisation
    return table;
  }

 private:
  SheenAlbedoTable() {
    for (int i = 0; i < kMu; ++i)
      for (int j = 0; j < kRough; ++j) e_[size_t(i * kRough + j)] = float(estimate(node_mu(i), node_r(j)));
  }
  std::array<float, kMu * kRough> e_{};
};

inline float Sheen::layer_albedo(float mu) const {
  const float m = max_component(color);
  if (!(m > 0.0f)) return 0.0f;
  const float x = std::clamp(std::abs(mu), 0.0f, 1.0f);
  return std::min(m, 1.0f) * SheenAlbedoTable::get().E(x > 0.0f ? x : 0.0f, r());
}

}  // namespace odraz
