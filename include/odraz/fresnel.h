// odraz/fresnel.h: Fresnel reflectance of smooth interfaces.
//
// Dielectric (real relative IOR eta = eta_t / eta_i), unpolarised light:
//   cos_t = sqrt(1 - sin_i^2 / eta^2)
//   r_s = (cos_i - eta cos_t) / (cos_i + eta cos_t)      (perpendicular)
//   r_p = (eta cos_i - cos_t) / (eta cos_i + cos_t)      (parallel)
//   F = (r_s^2 + r_p^2) / 2,  F = 1 under total internal reflection.
// Conductor (complex IOR eta + i k): the same amplitude formulas evaluated in
// complex arithmetic, F = (|r_s|^2 + |r_p|^2) / 2, per RGB channel.
// Schlick's approximation: F = F0 + (1 - F0) (1 - cos)^5.
#pragma once

#include <complex>

#include "odraz/math.h"
#include "odraz/problem.h"
#include "odraz/spectrum.h"

namespace odraz {

struct FresnelParts {
  float rs2 = 1.0f;  // |r_s|^2
  float rp2 = 1.0f;  // |r_p|^2
  float unpolarized() const { return 0.5f * (rs2 + rp2); }
};

// cos_i may be negative: the direction is then on the inner side and the
// interface is seen with eta -> 1/eta. Guard: cos_i is clamped to [-1, 1];
// eta <= 0 or non-finite is treated as index-matched (F = 0).
inline FresnelParts fresnel_dielectric_parts(float cos_i, float eta) {
  if (!(eta > 0.0f) || !std::isfinite(eta)) return {0.0f, 0.0f};
  cos_i = std::clamp(cos_i, -1.0f, 1.0f);
  if (cos_i < 0.0f) {
    eta = 1.0f / eta;
    cos_i = -cos_i;
  }
  // cos^2 t = 1 - sin^2 i / eta^2 written as (cos^2 i + eta^2 - 1) / eta^2,
  // which is exact at eta = 1 (F = 0 up to grazing) and loses nothing near it.
  const float cos2_t = (cos_i * cos_i + (eta * eta - 1.0f)) / (eta * eta);
  if (!(cos2_t > 0.0f)) return {1.0f, 1.0f};  // total internal reflection
  const float cos_t = std::sqrt(cos2_t);
  const float rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  const float rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  // Guard: at cos_i = cos_t = 0 (grazing, eta = 1) the quotients are 0/0;
  // the limit is total reflection.
  if (!std::isfinite(rs) || !std::isfinite(rp)) return {1.0f, 1.0f};
  return {rs * rs, rp * rp};
}

inline float fresnel_dielectric(float cos_i, float eta) {
  return fresnel_dielectric_parts(cos_i, eta).unpolarized();
}

// Conductor with complex relative IOR eta = n + i k (one channel). cos_i is
// taken as |cos_i| (light never enters a conductor).
inline float fresnel_complex(float cos_i, std::complex<float> eta) {
  using C = std::complex<float>;
  cos_i = std::clamp(std::abs(cos_i), 0.0f, 1.0f);
  if (eta == C(0.0f, 0.0f)) return 1.0f;
  const float sin2_i = 1.0f - cos_i * cos_i;
  const C sin2_t = sin2_i / (eta * eta);
  const C cos_t = std::sqrt(C(1.0f) - sin2_t);
  const C rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  const C rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  const float f = 0.5f * (std::norm(rs) + std::norm(rp));
  // Guard: 0/0 at exactly grazing incidence with eta = 1 (k = 0).
  return std::isfinite(f) ? std::clamp(f, 0.0f, 1.0f) : 1.0f;
}

// The same reflectance in real arithmetic (the closed form of the complex
// amplitudes, e.g. pbrt-v2's FrCond for unpolarised light), about ten times
// faster than std::complex<float> division:
//   t0 = n^2 - k^2 - sin^2,  a^2 + b^2 = sqrt(t0^2 + 4 n^2 k^2),  a = sqrt((a^2 + b^2 + t0) / 2)
//   R_s = (a^2 + b^2 + cos^2 - 2 a cos) / (a^2 + b^2 + cos^2 + 2 a cos)
//   R_p = R_s (cos^2 (a^2 + b^2) + sin^4 - 2 a cos sin^2) / (cos^2 (a^2 + b^2) + sin^4 + 2 a cos sin^2)
// Guard: as fresnel_complex, |cos_i| in [0, 1]; a 0/0 (n = 1, k = 0 at grazing) gives 1.
inline float fresnel_conductor_channel(float cos_i, float n_f, float k_f) {
  // In double: t0 and a cancel for n < 1 with small k (a dielectric-like
  // metal near its "critical angle"); double keeps 1e-7 there at little cost.
  const double c = std::clamp(std::abs(double(cos_i)), 0.0, 1.0), n = n_f, k = k_f;
  const double c2 = c * c, s2 = 1.0 - c2;
  const double t0 = n * n - k * k - s2;
  const double a2b2 = std::sqrt(std::max(t0 * t0 + 4.0 * n * n * k * k, 0.0));
  const double a = safe_sqrt(0.5 * (a2b2 + t0));
  const double t1 = a2b2 + c2, t2 = 2.0 * a * c;
  const double rs = (t1 - t2) / (t1 + t2);
  const double t3 = c2 * a2b2 + s2 * s2, t4 = t2 * s2;
  const double rp = rs * (t3 - t4) / (t3 + t4);
  const double f = 0.5 * (rs + rp);
  return std::isfinite(f) ? float(std::clamp(f, 0.0, 1.0)) : 1.0f;
}

inline Spectrum fresnel_conductor(float cos_i, Spectrum n, Spectrum k) {
  return {fresnel_conductor_channel(cos_i, n.r, k.r), fresnel_conductor_channel(cos_i, n.g, k.g),
          fresnel_conductor_channel(cos_i, n.b, k.b)};
}

// Reflectance at normal incidence: ((n - 1)^2 + k^2) / ((n + 1)^2 + k^2).
// Guard: computed in double so huge n, k do not overflow; a zero denominator
// (n = -1, k = 0, unphysical) gives 1.
inline float fresnel_f0(float n, float k = 0.0f) {
  const double nd = n, kd = k, den = sqr(nd + 1.0) + kd * kd;
  return den > 0.0 ? float((sqr(nd - 1.0) + kd * kd) / den) : 1.0f;
}

// Schlick (1994). Guard: cos is clamped to [0, 1] via |cos|.
inline Spectrum fresnel_schlick(Spectrum f0, float cos_i) {
  const float m = 1.0f - std::clamp(std::abs(cos_i), 0.0f, 1.0f);
  const float m5 = (m * m) * (m * m) * m;
  return f0 + (Spectrum(1.0f) - f0) * m5;
}

// Which Fresnel a lobe uses; the accuracy study compares Exact with Schlick.
enum class FresnelKind { None, Dielectric, Conductor, Schlick };

// A value-type Fresnel term, so lobes can be configured at run time.
struct Fresnel {
  FresnelKind kind = FresnelKind::None;  // None: F = 1 (a perfect reflector)
  float eta = 1.5f;                      // Dielectric: eta_t / eta_i
  Spectrum n{1.0f}, k{0.0f};             // Conductor: complex IOR per channel
  Spectrum f0{0.04f};                    // Schlick: reflectance at normal incidence

  static Fresnel one() { return {}; }
  static Fresnel dielectric(float eta) { Fresnel f; f.kind = FresnelKind::Dielectric; f.eta = eta; return f; }
  static Fresnel conductor(Spectrum n, Spectrum k) {
    Fresnel f; f.kind = FresnelKind::Conductor; f.n = n; f.k = k; return f;
  }
  static Fresnel schlick(Spectrum f0) { Fresnel f; f.kind = FresnelKind::Schlick; f.f0 = f0; return f; }

  Spectrum eval(float cos_i) const {
    switch (kind) {
      case FresnelKind::None: return Spectrum(1.0f);
      case FresnelKind::Dielectric: return Spectrum(fresnel_dielectric(cos_i, eta));
      case FresnelKind::Conductor: return fresnel_conductor(cos_i, n, k);
      case FresnelKind::Schlick: return fresnel_schlick(f0, cos_i);
    }
    return Spectrum(1.0f);
  }

  // Empty when the parameters are physical (eta > 0; n > 0, k >= 0; f0 in
  // [0, 1]), else the problem in odraz/problem.h's wording.
  std::string check(std::string_view lobe) const {
    switch (kind) {
      case FresnelKind::None: return {};
      case FresnelKind::Dielectric: return check_positive(lobe, "fresnel eta", eta);
      case FresnelKind::Conductor:
        for (int c = 0; c < 3; ++c) {
          if (!(n[c] > 0.0f) || !std::isfinite(n[c]))
            return problem(lobe, "conductor n channel %d = %g must be finite and > 0", c, double(n[c]));
          if (!(k[c] >= 0.0f) || !std::isfinite(k[c]))
            return problem(lobe, "conductor k channel %d = %g must be finite and >= 0", c, double(k[c]));
        }
        return {};
      case FresnelKind::Schlick: return check_unit(lobe, "schlick f0", f0);
    }
    return {};
  }
};

}  // namespace odraz
