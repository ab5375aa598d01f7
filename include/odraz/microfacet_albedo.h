// odraz/microfacet_albedo.h: the albedo tables of the microfacet reflection
// lobe and the energy compensation of Kulla & Conty (2017, "Revisiting
// Physically Based Shading at Imageworks", SIGGRAPH course).
//
// With F = 1 the single-scattering lobe f_ss = D G / (4 mu_o mu_i) has the
// directional albedo and its cosine-weighted average
//   E(mu_o, alpha) = integral f_ss(wo, wi) mu_i dwi            (mu = |cos theta|)
//   E_avg(alpha)   = 2 integral_0^1 E(mu) mu dmu
// and loses 1 - E(mu_o) to light that scatters more than once among the
// facets. Kulla & Conty add the reciprocal lobe
//   f_ms(wo, wi) = (1 - E(mu_o)) (1 - E(mu_i)) / (pi (1 - E_avg)),
// whose albedo is (1 - E(mu_o)) exactly, so f_ss + f_ms has albedo 1. With a
// Fresnel term F each bounce keeps F_avg = 2 integral F(mu) mu dmu of the
// energy; summing the bounces k >= 2 of the series F_avg^k (1 - E_avg)^(k-1)
// E_avg and dividing by the white lobe's 1 - E_avg gives the factor
//   F_ms = F_avg^2 E_avg / (1 - F_avg (1 - E_avg))
// (its k >= 1 sum, F_avg E_avg / (1 - F_avg (1 - E_avg)), is the average
// albedo of the whole compensated lobe).
//
// Tables: E on kMu x kRough nodes, mu_i = (i / (kMu - 1))^2 (dense at grazing,
// where E changes fastest) and r_j = j / (kRough - 1), alpha = r^2 (the axes
// of Blender Cycles' table, r being glTF's perceptual roughness); E is
// interpolated linearly in mu and in r between nodes, and E_avg(r_j) is the
// exact integral of that piecewise-linear E(mu), so E_avg(alpha) (linear in r)
// is the exact cosine-weighted mean of the interpolated E at every alpha and
// the compensated albedo is 1 + (E_true - E_table)(mu_o): only the table's own
// error at wo remains. Each node is estimated once per (distribution, masking)
// at first use (a function-local static: thread-safe, deterministic) from
// kSamples = 512 points of a golden-ratio lattice warped by the visible-normal
// sampler, whose weight with F = 1 is G(wo, wi) / G1(wo) (<= 1 for the Smith
// terms). Measured against 65536-point estimates: node error <= 1.3e-3 (GGX)
// and 1.4e-3 (Beckmann); build time ~50 ms per GGX table and ~0.4 s per
// Beckmann table (its visible-slope sampler inverts a CDF numerically), in a
// release build on one core.
// Anisotropic lobes read the tables at the effective roughness sqrt(ax ay)
// (not exact: their compensated albedo is then only close to 1). Alphas
// above 1 read the alpha = 1 column (also not exact).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <tuple>

#include "odraz/fresnel.h"
#include "odraz/microfacet.h"

namespace odraz {

// E(mu, alpha) on the nodes above with its exact E_avg(alpha), from an
// estimator of one node: estimate(mu, alpha) -> double in [0, 1].
class AlbedoTable {
 public:
  static constexpr int kMu = 32, kRough = 32;
  static constexpr int kSamples = 512;  // lattice points per node

  template <class Estimate>
  explicit AlbedoTable(Estimate&& estimate) {
    for (int j = 0; j < kRough; ++j) {
      const float alpha = sqr(node_r(j));
      for (int i = 0; i < kMu; ++i) e_[size_t(i * kRough + j)] = float(std::clamp(estimate(node_mu(i), alpha), 0.0, 1.0));
      // E_avg = 2 integral E(mu) mu dmu of the piecewise-linear E: on [a, b]
      // with end values ea, eb, integral = (b - a) (ea (2a + b) + eb (a + 2b)) / 6.
      double s = 0.0;
      for (int i = 0; i + 1 < kMu; ++i) {
        const double a = node_mu(i), b = node_mu(i + 1);
        const double ea = e_[size_t(i * kRough + j)], eb = e_[size_t((i + 1) * kRough + j)];
        s += (b - a) * (ea * (2.0 * a + b) + eb * (a + 2.0 * b)) / 6.0;
      }
      e_avg_[size_t(j)] = float(std::clamp(2.0 * s, 0.0, 1.0));
    }
  }

  static float node_mu(int i) { return sqr(float(i) / float(kMu - 1)); }
  static float node_r(int j) { return float(j) / float(kRough - 1); }

  // The node values (i: mu index, j: roughness index), e.g. for comparisons.
  float node_E(int i, int j) const { return e_[size_t(i * kRough + j)]; }
  float node_E_avg(int j) const { return e_avg_[size_t(j)]; }

  // E(mu, alpha), bilinear. Guard: |mu| clamped to [0, 1]; NaN or negative
  // alpha reads as 0, alpha > 1 as 1.
  float E(float mu, float alpha) const {
    int i0, j0;
    float a, b;
    locate(mu, alpha, &i0, &a, &j0, &b);
    auto at = [&](int i, int j) { return e_[size_t(i * kRough + j)]; };
    return (1.0f - a) * ((1.0f - b) * at(i0, j0) + b * at(i0, j0 + 1)) +
           a * ((1.0f - b) * at(i0 + 1, j0) + b * at(i0 + 1, j0 + 1));
  }
  float E_avg(float alpha) const {
    int i0, j0;
    float a, b;
    locate(0.0f, alpha, &i0, &a, &j0, &b);
    return (1.0f - b) * e_avg_[size_t(j0)] + b * e_avg_[size_t(j0 + 1)];
  }

  // The white compensation lobe f_ms (F = 1) for cosines mu_o, mu_i.
  // Symmetric in mu_o and mu_i bit for bit (a * b == b * a). Guard: when
  // 1 - E_avg is below 1e-7 (alpha ~ 0, nothing is lost) it is 0.
  float f_ms(float mu_o, float mu_i, float alpha) const {
    const float d = 1.0f - E_avg(alpha);
    if (!(d > 1e-7f)) return 0.0f;
    const float lo = std::max(0.0f, 1.0f - E(mu_o, alpha)), li = std::max(0.0f, 1.0f - E(mu_i, alpha));
    return (lo * li) / (kPi * d);
  }

 private:
  static void locate(float mu, float alpha, int* i0, float* a, int* j0, float* b) {
    const float m = std::clamp(std::abs(mu), 0.0f, 1.0f);  // Guard: NaN reads as 0 via !(m > 0)
    const float mm = m > 0.0f ? m : 0.0f;
    *i0 = std::min(int(std::sqrt(mm) * float(kMu - 1)), kMu - 2);
    const float m0 = node_mu(*i0), m1 = node_mu(*i0 + 1);
    *a = std::clamp((mm - m0) / (m1 - m0), 0.0f, 1.0f);
    const float r = std::clamp(alpha > 0.0f ? std::sqrt(alpha) : 0.0f, 0.0f, 1.0f) * float(kRough - 1);
    *j0 = std::min(int(r), kRough - 2);
    *b = std::clamp(r - float(*j0), 0.0f, 1.0f);
  }

  std::array<float, kMu * kRough> e_{};  // [mu index * kRough + r index]
  std::array<float, kRough> e_avg_{};
};

// The reflection lobe's table (F = 1), per distribution type and masking.
class MicrofacetAlbedoTable : public AlbedoTable {
 public:
  // The table of a distribution type and masking term, built at first use.
  static const MicrofacetAlbedoTable& get(MicrofacetType type, MaskingKind masking);

  // The estimate of one node's E (the table's construction, exposed for
  // tests): E(mu) for the isotropic distribution of alpha with F = 1.
  static double estimate(MicrofacetType type, MaskingKind masking, float mu, float alpha, int samples = kSamples);

 private:
  MicrofacetAlbedoTable(MicrofacetType type, MaskingKind masking)
      : AlbedoTable([&](float mu, float alpha) { return estimate(type, masking, mu, alpha); }) {}
};

// The point set of the estimators: a rank-1 (golden-ratio) lattice,
// u_k = ((k + 1/2) / N, frac((k + 1/2) / phi)).
inline Vec2 albedo_lattice_point(int k, int n) {
  return {float((k + 0.5) / n), float(std::fmod((k + 0.5) * 0.61803398874989485, 1.0))};
}

inline double MicrofacetAlbedoTable::estimate(MicrofacetType type, MaskingKind masking, float mu, float alpha,
                                              int samples) {
  const MicrofacetDistribution d{type, alpha, alpha};
  // Guard: mu = 0 (a horizontal wo) has no projected area; 1e-4 stands for it.
  const float c = std::clamp(mu, 1e-4f, 1.0f);
  const Vec3 wo(safe_sqrt(1.0f - c * c), 0.0f, c);
  const float area = d.projected_area(wo);  // G1(wo) = c / area
  double sum = 0.0;
  for (int k = 0; k < samples; ++k) {
    const Vec3 m = d.sample_visible(wo, albedo_lattice_point(k, samples));
    if (!(glm::dot(wo, m) > 0.0f)) continue;
    const Vec3 wi = reflect(wo, m);
    if (!(wi.z > 0.0f)) continue;  // reflected below the horizon: lost
    // f cos_i / pdf = (G D / (4 c cos_i)) cos_i / (D / (4 area)) = G area / c.
    sum += double(d.G(wo, wi, m, masking)) * double(area) / double(c);
  }
  return std::clamp(sum / samples, 0.0, 1.0);
}

inline const MicrofacetAlbedoTable& MicrofacetAlbedoTable::get(MicrofacetType type, MaskingKind masking) {
  // One function-local static per combination: each is built on its first
  // use only (C++11 guarantees thread-safe one-time initialisation).
  using T = MicrofacetType;
  using K = MaskingKind;
  if (type == T::GGX) {
    switch (masking) {
      case K::VCavity: { static const MicrofacetAlbedoTable t(T::GGX, K::VCavity); return t; }
      case K::SmithSeparable: { static const MicrofacetAlbedoTable t(T::GGX, K::SmithSeparable); return t; }
      case K::SmithHeightCorrelated: break;
    }
    static const MicrofacetAlbedoTable t(T::GGX, K::SmithHeightCorrelated);
    return t;
  }
  switch (masking) {
    case K::VCavity: { static const MicrofacetAlbedoTable t(T::Beckmann, K::VCavity); return t; }
    case K::SmithSeparable: { static const MicrofacetAlbedoTable t(T::Beckmann, K::SmithSeparable); return t; }
    case K::SmithHeightCorrelated: break;
  }
  static const MicrofacetAlbedoTable t(T::Beckmann, K::SmithHeightCorrelated);
  return t;
}

// ---- The rough dielectric (odraz/lobes/rough_dielectric.h) ----
// E(mu, alpha; eta) = reflection + transmission albedo of the single-
// scattering BSDF with its exact Fresnel, in importance transport (where a
// lossless interface keeps exactly 1), for wo outside (z > 0) and relative
// IOR eta; from inside it is the same with 1/eta. Estimator: a visible normal
// m, then both branches with their Fresnel weights (no random choice):
//   F(wo.m) G(wo, w_r) / G1(wo) + (1 - F(wo.m)) G(wo, w_t) / G1(wo),
// the weights f |cos| / pdf of RoughDielectric::sample() in importance mode.
// 1024 points per node (the Fresnel term's kink at the critical angle slows
// the lattice's convergence): node error <= 2.1e-3 against 32768-point
// estimates (every third node, eta 1.5 and 1/1.5), 1.0e-3 with 2048.
inline constexpr int kDielectricAlbedoSamples = 1024;
inline double estimate_dielectric_albedo(MicrofacetType type, MaskingKind masking, float mu, float alpha, float eta,
                                         int samples = kDielectricAlbedoSamples) {
  const MicrofacetDistribution d{type, alpha, alpha};
  const float c = std::clamp(mu, 1e-4f, 1.0f);  // Guard: as in MicrofacetAlbedoTable::estimate
  const Vec3 wo(safe_sqrt(1.0f - c * c), 0.0f, c);
  const double w = double(d.projected_area(wo)) / double(c);  // 1 / G1(wo)
  double sum = 0.0;
  for (int k = 0; k < samples; ++k) {
    const Vec3 m = d.sample_visible(wo, albedo_lattice_point(k, samples));
    const float dot_o = glm::dot(wo, m);
    if (!(dot_o > 0.0f)) continue;
    const float f = fresnel_dielectric(dot_o, eta);
    const Vec3 wr = reflect(wo, m);
    if (wr.z > 0.0f) sum += double(f) * double(d.G(wo, wr, m, masking)) * w;
    Vec3 wt;
    if (f < 1.0f && refract(wo, m, eta, nullptr, &wt) && wt.z < 0.0f)
      sum += double(1.0f - f) * double(d.G(wo, safe_normalize(wt, -wo), m, masking)) * w;
  }
  return std::clamp(sum / samples, 0.0, 1.0);
}

inline Spectrum fresnel_average(const Fresnel& f);

// The two tables of one rough dielectric: wo outside (eta) and inside
// (1 / eta), and the smooth interface's F_avg(eta) seen from outside.
struct DielectricAlbedoTables {
  AlbedoTable outside, inside;
  float fresnel_average_outside = 0.0f;

  DielectricAlbedoTables(MicrofacetType type, MaskingKind masking, float eta)
      : outside([&](float mu, float alpha) { return estimate_dielectric_albedo(type, masking, mu, alpha, eta); }),
        inside([&](float mu, float alpha) { return estimate_dielectric_albedo(type, masking, mu, alpha, 1.0f / eta); }),
        fresnel_average_outside(fresnel_average(Fresnel::dielectric(eta)).r) {}

  // The tables for (type, masking, eta), built at the first use of that
  // combination (~1 s for GGX in a release build) and kept for the
  // process: a cache under a mutex, with a per-thread memo of the last
  // combination so a render's lookups do not take the lock.
  static const DielectricAlbedoTables& get(MicrofacetType type, MaskingKind masking, float eta) {
    using Key = std::tuple<int, int, uint32_t>;
    uint32_t bits;
    std::memcpy(&bits, &eta, sizeof bits);
    const Key key{int(type), int(masking), bits};
    thread_local Key last_key{-1, -1, 0};
    thread_local const DielectricAlbedoTables* last = nullptr;
    if (last && key == last_key) return *last;
    static std::mutex mutex;
    static std::map<Key, std::unique_ptr<const DielectricAlbedoTables>> cache;
    std::lock_guard<std::mutex> lock(mutex);
    auto it = cache.find(key);
    if (it == cache.end()) it = cache.emplace(key, std::make_unique<const DielectricAlbedoTables>(type, masking, eta)).first;
    last_key = key;
    last = it->second.get();
    return *last;
  }
};

// F_avg = 2 integral_0^1 F(mu) mu dmu per channel: closed form for F = 1 and
// Schlick (F0 + (1 - F0) / 21), else 16-point Gauss-Legendre in mu (the
// conductor and dielectric reflectances are smooth in mu except at a
// dielectric's critical angle, where the kink costs ~1e-4).
inline Spectrum fresnel_average(const Fresnel& f) {
  if (f.kind == FresnelKind::None) return Spectrum(1.0f);
  if (f.kind == FresnelKind::Schlick) return f.f0 + (Spectrum(1.0f) - f.f0) * (1.0f / 21.0f);
  // Nodes x and weights w of Gauss-Legendre on [-1, 1] (the positive half);
  // on [0, 1]: mu = (1 +- x) / 2, weight w / 2.
  static constexpr double kGauss[8][2] = {
      {0.095012509837637454, 0.18945061045506859}, {0.28160355077925892, 0.18260341504492361},
      {0.45801677765722737, 0.16915651939500262},  {0.61787624440264377, 0.14959598881657676},
      {0.755404408355003, 0.12462897125553403},    {0.86563120238783176, 0.095158511682492591},
      {0.9445750230732326, 0.062253523938647706},  {0.98940093499164994, 0.027152459411754037}};
  DVec3 s(0.0);
  for (const auto& [x, w] : kGauss)
    for (double mu : {0.5 * (1.0 - x), 0.5 * (1.0 + x)}) s += (0.5 * w) * mu * DVec3(f.eval(float(mu)));
  return Spectrum(glm::clamp(2.0 * s, DVec3(0.0), DVec3(1.0)));
}

// The Fresnel factor of f_ms: F_avg^2 E_avg / (1 - F_avg (1 - E_avg)), per
// channel (1 for F = 1). Guard: the denominator is >= E_avg > 0 unless
// F_avg = 1 and E_avg = 0; then it is 1.
inline Spectrum multiscatter_fresnel(Spectrum f_avg, float e_avg) {
  Spectrum out;
  for (int c = 0; c < 3; ++c) {
    const float fa = f_avg[c], den = 1.0f - fa * (1.0f - e_avg);
    out[c] = den > 0.0f ? std::clamp(fa * fa * e_avg / den, 0.0f, 1.0f) : 1.0f;
  }
  return out;
}

}  // namespace odraz
