// odraz/check.h: the physical checks every lobe must pass, shared by the test
// suite and `odraz bsdf --check`:
//   - Helmholtz reciprocity (generalised for refraction by eta^2),
//   - energy conservation of the directional albedo,
//   - chi-square goodness of fit of sample() against pdf(), and the
//     consistency of each sample's weight with eval() and pdf().
// Reference arithmetic is in double.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "odraz/albedo.h"
#include "odraz/bsdf.h"
#include "odraz/rng.h"
#include "odraz/sampling.h"

namespace odraz::check {

// ---------------------------------------------------------------------------
// Reciprocity. For reflection, f(wo, wi) = f(wi, wo). For transmission in
// radiance transport the generalised relation (Veach 1997, eq. 5.14) is
// f(a, b) / eta(a)^2 = f(b, a) / eta(b)^2, where eta(w) is the index on w's
// side (1 above, `eta` below); the check compares both sides of it.
struct ReciprocityResult {
  double max_rel_error = 0.0;
  Vec3 worst_wo{0.0f}, worst_wi{0.0f};
  int pairs = 0;         // pairs with a non-negligible value
};

template <Lobe L>
ReciprocityResult reciprocity(const L& lobe, int n_pairs, uint64_t seed = 1, float eta = 1.0f,
                              double floor = 1e-20) {
  ReciprocityResult r;
  Pcg32 rng(seed, 0x3c6ef372fe94f82bULL);
  const bool transmissive = has(lobe.flags(), BsdfFlags::Transmission);
  auto side_eta = [&](Vec3 w) { return w.z > 0.0f ? 1.0 : double(eta); };
  for (int i = 0; i < n_pairs; ++i) {
    const Vec3 a = sample_uniform_sphere(rng.next_vec2());
    Vec3 b = sample_uniform_sphere(rng.next_vec2());
    if (!transmissive && !same_hemisphere(a, b)) b.z = -b.z;
    const DVec3 fab = DVec3(lobe.eval(a, b, TransportMode::Radiance)) / sqr(side_eta(a));
    const DVec3 fba = DVec3(lobe.eval(b, a, TransportMode::Radiance)) / sqr(side_eta(b));
    for (int c = 0; c < 3; ++c) {
      const double m = std::max(std::abs(fab[c]), std::abs(fba[c]));
      if (m <= floor) continue;
      ++r.pairs;
      const double e = std::abs(fab[c] - fba[c]) / m;
      if (e > r.max_rel_error) {
        r.max_rel_error = e;
        r.worst_wo = a;
        r.worst_wi = b;
      }
    }
  }
  return r;
}

// ---------------------------------------------------------------------------
// Energy: a(wo) <= 1 + k sigma over a grid of incidence angles.
struct EnergyPoint {
  float theta_deg = 0.0f;
  Spectrum albedo{0.0f};
  Spectrum std_error{0.0f};
};

inline std::vector<float> default_theta_grid_deg() {
  return {0.0f, 15.0f, 30.0f, 45.0f, 60.0f, 75.0f, 85.0f, 89.0f, 89.9f};
}

inline Vec3 direction_at_theta_deg(float theta_deg, float phi_rad = 0.0f) {
  const float t = theta_deg * kPi / 180.0f;
  return spherical_direction(std::sin(t), std::cos(t), phi_rad);
}

template <Lobe L>
std::vector<EnergyPoint> energy(const L& lobe, const std::vector<float>& thetas_deg, int samples,
                                uint64_t seed = 2, float phi_rad = 0.0f) {
  std::vector<EnergyPoint> out;
  for (float t : thetas_deg) {
    const AlbedoEstimate e = estimate_albedo(lobe, direction_at_theta_deg(t, phi_rad), samples, seed);
    out.push_back({t, e.mean, e.std_error});
  }
  return out;
}

// ---------------------------------------------------------------------------
// Chi-square goodness of fit (as in pbrt-v4's and Mitsuba 3's test suites):
// histogram sample() directions over equal-solid-angle bins (uniform in cos
// theta on [-1, 1] times uniform in phi), integrate pdf() over each bin, pool
// bins expecting fewer than 5 samples, and compare with Pearson's statistic.

// Regularised upper incomplete gamma Q(a, x) = Gamma(a, x) / Gamma(a): series
// for x < a + 1, Lentz continued fraction otherwise.
inline double gamma_q(double a, double x) {
  if (x <= 0.0) return 1.0;
  const double log_prefactor = -x + a * std::log(x) - std::lgamma(a);
  if (x < a + 1.0) {
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 100000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-15) break;
    }
    return std::max(0.0, 1.0 - sum * std::exp(log_prefactor));
  }
  const double tiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 100000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-15) break;
  }
  return std::exp(log_prefactor) * h;
}

// Per-test significance so that `tests` independent tests together keep the
// family-wise false-failure rate at `alpha` (Sidak correction).
inline double sidak_alpha(double alpha, int tests) {
  return 1.0 - std::pow(1.0 - alpha, 1.0 / std::max(tests, 1));
}

struct ChiSquareResult {
  bool pass = false;
  double p_value = 0.0;
  double statistic = 0.0;
  int dof = 0;
  double alpha = 0.0;          // the (corrected) significance it was judged at
  double pdf_integral = 0.0;   // integral of pdf() over the sphere
  double sampled_fraction = 0.0;  // fraction of samples that were valid and non-delta
  double max_weight_error = 0.0;  // max relative |weight - f|cos|/pdf| over samples
  double max_pdf_error = 0.0;     // max relative |sample.pdf - pdf(wo, wi)|
  std::string message;
};

struct ChiSquareOptions {
  int samples = 1000000;
  int cos_bins = 20;       // over cos theta in [-1, 1]
  int phi_bins = 40;
  int integration_steps = 8;  // Simpson sub-intervals per bin and axis (even)
  double alpha = 0.01;
  int tests = 1;              // for the Sidak correction
  uint64_t seed = 3;
  SamplingStrategy strategy = SamplingStrategy::Lobe;
  TransportMode mode = TransportMode::Radiance;
};

template <Lobe L>
ChiSquareResult chi_square(const L& lobe, Vec3 wo, const ChiSquareOptions& opt = {}) {
  ChiSquareResult res;
  const int nz = opt.cos_bins, np = opt.phi_bins, nbins = nz * np;
  std::vector<double> observed(nbins, 0.0), expected(nbins, 0.0);
  auto bin_of = [&](Vec3 w) {
    const int iz = std::clamp(int((w.z + 1.0f) * 0.5f * nz), 0, nz - 1);
    float phi = std::atan2(w.y, w.x);
    if (phi < 0.0f) phi += 2.0f * kPi;
    const int ip = std::clamp(int(phi * kInv2Pi * np), 0, np - 1);
    return iz * np + ip;
  };

  Pcg32 rng(opt.seed, 0xa54ff53a5f1d36f1ULL);
  int non_delta = 0;
  for (int i = 0; i < opt.samples; ++i) {
    const float uc = rng.next_float();
    const Vec2 u = rng.next_vec2();
    const BsdfSample s = sample_with(lobe, opt.strategy, wo, uc, u, opt.mode);
    if (!s.valid() || s.is_delta()) continue;
    ++non_delta;
    const Vec3 wi = glm::normalize(s.wi);
    observed[bin_of(wi)] += 1.0;
    // Consistency of the sample record with eval() and pdf().
    const float p = pdf_with(lobe, opt.strategy, wo, wi, opt.mode);
    const double pe = std::abs(double(p) - s.pdf) / std::max<double>({p, s.pdf, 1e-30});
    res.max_pdf_error = std::max(res.max_pdf_error, pe);
    const Spectrum f = lobe.eval(wo, wi, opt.mode);
    const Spectrum expect_w = f * (std::abs(wi.z) / s.pdf);
    for (int c = 0; c < 3; ++c) {
      const double m = std::max({double(std::abs(expect_w[c])), double(std::abs(s.weight[c])), 1e-6});
      res.max_weight_error = std::max(res.max_weight_error, std::abs(double(expect_w[c]) - s.weight[c]) / m);
    }
  }
  res.sampled_fraction = double(non_delta) / opt.samples;

  // Expected counts: composite Simpson over (cos theta, phi) in each bin; in
  // these coordinates d(omega) = d(cos theta) d(phi). Guard: a narrow peak
  // (a rough dielectric's transmission at normal incidence sits at the pole,
  // within a sliver of cos theta) is under-resolved by a fixed rule, so each
  // bin is refined (the step count doubled, up to 32x) until two successive
  // rules agree to a twentieth of the bin's count deviation (below).
  const int m0 = std::max(2, opt.integration_steps + (opt.integration_steps & 1));
  const double dz_bin = 2.0 / nz, dp_bin = 2.0 * M_PI / np;
  // The two polar rings integrate in t with z = -+(1 - t^2), dz = 2 t dt: a
  // peak at a pole (a lobe about the normal) is squeezed quadratically in z
  // (z ~ 1 - theta^2 / 2) but is smooth in t ~ theta / sqrt(2).
  auto bin_integral = [&](int iz, int ip, int m) {
    const double p0 = ip * dp_bin;
    const double hp = dp_bin / m;
    const bool south = iz == 0, north = iz == nz - 1 && nz > 1;
    const double t_max = std::sqrt(dz_bin);
    const double h = (south || north) ? t_max / m : dz_bin / m;
    double acc = 0.0;
    for (int a = 0; a <= m; ++a) {
      const double wa = (a == 0 || a == m) ? 1.0 : (a % 2 ? 4.0 : 2.0);
      // Integer numerator: bin edges (cos theta = 0 above all) are hit
      // exactly; the two end nodes are then nudged into the bin by 1e-4 of
      // a step, so a pdf that jumps at the horizon is sampled on the bin's
      // own side (the nudge changes the integral by O(1e-4 h f')).
      const double nudge = a == 0 ? 1e-4 : (a == m ? -1e-4 : 0.0);
      double z, jacobian = 1.0;
      if (south || north) {
        const double t = (a + nudge) * h;
        z = south ? -1.0 + t * t : 1.0 - t * t;
        jacobian = 2.0 * t;
      } else {
        const long k = long(iz) * m + a, kk = long(nz) * m;
        z = (double(2 * k - kk) + 2.0 * nudge) / double(kk);
      }
      const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
      double row = 0.0;
      for (int b = 0; b <= m; ++b) {
        const double wb = (b == 0 || b == m) ? 1.0 : (b % 2 ? 4.0 : 2.0);
        const double phi = p0 + b * hp;
        const Vec3 wi(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z));
        row += wb * pdf_with(lobe, opt.strategy, wo, wi, opt.mode);
      }
      acc += wa * jacobian * row;
    }
    return acc * h * hp / 9.0;
  };
  // Tolerance in expected counts: 0.05 sqrt(max(E, 1)), a twentieth of the
  // count's own standard deviation, so a bin's integration error moves its
  // chi-square term by about a tenth of its spread at most.
  const double n = double(std::max(opt.samples, 1));
  auto within = [&](double fine, double coarse) {
    return std::abs(fine - coarse) * n <= 0.05 * std::sqrt(std::max(fine * n, 1.0));
  };
  double total = 0.0;
  for (int iz = 0; iz < nz; ++iz) {
    for (int ip = 0; ip < np; ++ip) {
      double integral = bin_integral(iz, ip, m0);
      double coarse = m0 >= 4 && (m0 / 2) % 2 == 0 ? bin_integral(iz, ip, m0 / 2) : integral;
      for (int m = 2 * m0; m <= 32 * m0 && !within(integral, coarse); m *= 2) {
        coarse = integral;
        integral = bin_integral(iz, ip, m);
      }
      expected[iz * np + ip] = integral * opt.samples;
      total += integral;
    }
  }
  res.pdf_integral = total;

  // Pool low-expectation bins into one (Mitsuba 3's rule).
  std::vector<int> order(nbins);
  for (int i = 0; i < nbins; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return expected[a] < expected[b]; });
  double pooled_obs = 0.0, pooled_exp = 0.0, chi2 = 0.0;
  int dof = 0;
  for (int idx : order) {
    if (expected[idx] == 0.0) {
      if (observed[idx] > opt.samples * 1e-5) {
        res.message = "samples fall where pdf() is zero";
        res.p_value = 0.0;
        res.alpha = sidak_alpha(opt.alpha, opt.tests);
        return res;
      }
      continue;
    }
    if (expected[idx] < 5.0 || (pooled_exp > 0.0 && pooled_exp < 5.0)) {
      pooled_obs += observed[idx];
      pooled_exp += expected[idx];
      continue;
    }
    chi2 += sqr(observed[idx] - expected[idx]) / expected[idx];
    ++dof;
  }
  if (pooled_exp > 0.0) {
    chi2 += sqr(pooled_obs - pooled_exp) / pooled_exp;
    ++dof;
  }
  dof -= 1;
  res.statistic = chi2;
  res.dof = dof;
  res.alpha = sidak_alpha(opt.alpha, opt.tests);
  if (dof <= 0) {
    res.pass = non_delta == 0 || total < 1e-6;  // nothing to test: pass only if pdf is empty too
    res.p_value = 1.0;
    res.message = "fewer than two usable bins";
    return res;
  }
  res.p_value = gamma_q(dof / 2.0, chi2 / 2.0);
  res.pass = res.p_value >= res.alpha;
  res.message = res.pass ? "ok" : "sample() does not follow pdf()";
  return res;
}

}  // namespace odraz::check
