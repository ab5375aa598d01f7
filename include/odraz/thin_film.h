// odraz/thin_film.h: the Fresnel reflectance of a surface under a thin
// dielectric film (soap bubbles, oil on water, heat-tinted or anodised
// metal): thin-film interference as in Belcour and Barla 2017, "A Practical
// Extension to Microfacet Theory for the Modeling of Varying Iridescence"
// (the Airy summation of their section 3), evaluated spectrally.
//
// Three media: outside (index n1, real), the film (n2, real, thickness d)
// and the base (n3 = n + i k, complex: a dielectric has k = 0). With
//   q_j = n_j cos theta_j = sqrt(n_j^2 - n1^2 sin^2 theta_1)   (Im q_j >= 0)
// the amplitude reflection coefficients of the interfaces are
//   r_s,ij = (q_i - q_j) / (q_i + q_j)
//   r_p,ij = (n_j^2 q_i - n_i^2 q_j) / (n_j^2 q_i + n_i^2 q_j)
// and the film's (the Airy sum of all its inner reflections; Born & Wolf,
// Principles of Optics, 7th ed. 1999, section 1.6.4, "a homogeneous
// dielectric film"):
//   r = (r_12 + r_23 e^{i delta}) / (1 + r_12 r_23 e^{i delta}),
//   delta = 4 pi q_2 d / lambda   (the phase of one round trip in the film),
//   R(lambda) = (|r_s|^2 + |r_p|^2) / 2   (unpolarised light).
// The complex q_j carry every special case without branches: total internal
// reflection inside the film (n1 sin theta_1 > n2: q_2 imaginary, the wave
// in the film is evanescent and e^{i delta} decays: frustrated TIR), a
// conductor base (its phase shift on reflection, which Belcour and Barla
// write as phi_23), and d = 0, where the film vanishes exactly:
// (r_12 + r_23) / (1 + r_12 r_23) = r_13. n2 = n1 gives r_12 = 0 and
// R = |r_23|^2; n2 = n3 gives r_23 = 0 and R = |r_12|^2.
//
// In RGB the reflectance is integrated against the sensor the spectral
// renderer uses (odraz/spectral.h: the CIE 1931 matching functions, XYZ ->
// linear Rec.709, equal-energy white):
//   F_rgb = sum_j W_j R(lambda_j),  nu_j = 1 / lambda_j uniform on [1/830, 1/360] nm^-1,
//   W_j = K cmf(lambda_j) lambda_j^2 h_j / sum_k K cmf(lambda_k) lambda_k^2 h_k   (per channel),
// 95 nodes in wavenumber (lambda^2 = |d lambda / d nu|), trapezoidal weights
// h_j, normalised so that a flat R gives F_rgb = R in every channel exactly
// (an RGB white is a flat spectrum). In wavenumber the film's phase delta
// is linear, so it advances by the same 4 pi n2 d cos theta_2 dnu between
// nodes (one complex product per node instead of a cosine and a sine):
// 0.11 rad for d = 400 nm, n2 = 1.3, below 1 rad (fringes resolved) up to
// d ~ 3.5 um at normal incidence; thicker films average towards their
// incoherent sum. The sensor's
// negative lobes can push a saturated film colour outside [0, 1] (the
// colour lies outside the Rec.709 gamut): Khronos' reference clamps it at 0;
// here a channel x below x0 = 1e-3 becomes x0 exp(x / x0 - 1) (equal to x
// with equal slope at x0, positive, flattening out below: a hard clamp would
// leave values crossing 0 with a finite slope, whose relative error under
// the rounding of the directions is unbounded), and a channel above 1 is
// clamped to 1 (a Fresnel term above 1 would break energy conservation).
// RGB base colours and indices become spectra by the renderer's RGB ->
// spectrum upsampling (rgb_to_spectrum).
//
// Bases: a dielectric of index eta; a conductor of complex index n + i k
// per RGB channel; or a base given only by its reflectance at normal
// incidence F0 (the glTF metal, whose base colour is F0), read as the
// dielectric of the same F0, n = (1 + sqrt F0) / (1 - sqrt F0) (Khronos'
// glTF-Sample-Viewer, Fresnel0ToIor; F0 clamped to 0.9999, then n to 1e4
// as every base index).
//
// Guards: cos_i is taken as |cos_i| clamped to [0, 1]; at grazing incidence
// (|cos_i| < 1e-7) every interface reflects totally (R = 1: the limit, and
// the 0/0 of n2 = n1 there). A negative, zero or non-finite thickness is no
// film (d = 0); a film or outside index <= 0 or non-finite is 1 (vacuum); a
// base index is clamped to n in [1e-4, 1e4], k in [0, 1e4]. A non-finite
// Airy quotient (the 0/0 of q2 = 0 with d = 0) falls back to the bare
// interface 1 -> 3, and that, if non-finite too, to 1. Never NaN.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>

#include "odraz/math.h"
#include "odraz/spectral.h"
#include "odraz/spectrum.h"

namespace odraz {

namespace detail {
inline double thin_film_index(double n) { return std::isfinite(n) && n > 0.0 ? n : 1.0; }
}  // namespace detail

// The film at one incidence angle: the interface coefficients, which do not
// depend on the wavelength when no index does; R(lambda) then costs one
// complex exponential and two complex divisions.
class ThinFilmStack {
 public:
  using C = std::complex<double>;
  // Guards: see the header comment.
  ThinFilmStack(double cos_i, double d_nm, double n1, double n2, C n3) {
    const double c = std::clamp(std::abs(std::isfinite(cos_i) ? cos_i : 1.0), 0.0, 1.0);
    grazing_ = c < 1e-7;
    if (grazing_) return;
    n1 = detail::thin_film_index(n1);
    n2 = detail::thin_film_index(n2);
    const double n3r = std::isfinite(n3.real()) ? std::clamp(n3.real(), 1e-4, 1e4) : 1.0;
    const double n3i = std::isfinite(n3.imag()) ? std::clamp(n3.imag(), 0.0, 1e4) : 0.0;
    n3 = C(n3r, n3i);
    d_ = std::isfinite(d_nm) && d_nm > 0.0 ? d_nm : 0.0;
    const double s2 = n1 * n1 * (1.0 - c * c);  // (n1 sin theta_1)^2, conserved across the layers
    // q_j = sqrt(n_j^2 - s2), Im q_j >= 0 (the principal root: n^2 - s2 has
    // Im >= 0 for k >= 0).
    const C n1c(n1), n2c(n2);
    const C q1(n1 * c);
    q2_ = std::sqrt(C(n2 * n2 - s2, 0.0));
    const C q3 = std::sqrt(n3 * n3 - s2);
    rs12_ = div(q1 - q2_, q1 + q2_);
    rp12_ = div(n2c * n2c * q1 - n1c * n1c * q2_, n2c * n2c * q1 + n1c * n1c * q2_);
    n1_ = n1;
    n2_ = n2;
    q1_ = q1;
    set_base(n3, q3);
  }

  // The same film over another base (the film's coefficients and phase kept).
  ThinFilmStack with_base(C n3) const {
    ThinFilmStack s = *this;
    if (grazing_) return s;
    n3 = C(std::isfinite(n3.real()) ? std::clamp(n3.real(), 1e-4, 1e4) : 1.0,
           std::isfinite(n3.imag()) ? std::clamp(n3.imag(), 0.0, 1e4) : 0.0);
    const double s2 = n1_ * n1_ - q1_.real() * q1_.real();
    // A real index above n1 sin theta_1 has a real q3 (the usual case).
    const double t = n3.real() * n3.real() - s2;
    s.set_base(n3, n3.imag() == 0.0 && t >= 0.0 ? C(std::sqrt(t)) : std::sqrt(n3 * n3 - s2));
    return s;
  }

  // a / b in real arithmetic (no guard: a zero b gives a non-finite R, which
  // reflectance_at replaces).
  static C div(C a, C b) {
    const double d = b.real() * b.real() + b.imag() * b.imag();
    return {(a.real() * b.real() + a.imag() * b.imag()) / d, (a.imag() * b.real() - a.real() * b.imag()) / d};
  }
  void set_base(C n3, C q3) {
    const C n2c(n2_);
    rs23_ = div(q2_ - q3, q2_ + q3);
    rp23_ = div(n3 * n3 * q2_ - n2c * n2c * q3, n3 * n3 * q2_ + n2c * n2c * q3);
    rs1223_ = rs12_ * rs23_;
    rp1223_ = rp12_ * rp23_;
    n3_ = n3;
    q3_ = q3;
  }

  // The bare interface 1 -> 3 (the d = 0 limit): the fallback where the
  // Airy quotient is 0/0 (q2 = 0 at the film's critical angle with d = 0).
  double bare() const {
    const C n1c(n1_);
    const C rs = (q1_ - q3_) / (q1_ + q3_);
    const C rp = (n3_ * n3_ * q1_ - n1c * n1c * q3_) / (n3_ * n3_ * q1_ + n1c * n1c * q3_);
    const double r = 0.5 * (std::norm(rs) + std::norm(rp));
    return std::isfinite(r) ? std::clamp(r, 0.0, 1.0) : 1.0;
  }

  // e^{i delta} at the wavenumber nu = 1 / lambda (1/nm): delta = 4 pi q2 d nu
  // (|e^{i delta}| = e^{-Im delta} <= 1). Uniform steps in nu multiply it by
  // a constant factor, phase(dnu).
  C phase(double nu) const {
    if (grazing_) return C(1.0);
    const double k = 4.0 * M_PI * d_ * nu;
    const double mag = q2_.imag() > 0.0 ? std::exp(-k * q2_.imag()) : 1.0;
    return {mag * std::cos(k * q2_.real()), mag * std::sin(k * q2_.real())};
  }

  // R for a given e^{i delta} = p, as |r|^2 = |r12 + r23 p|^2 / |1 + r12 r23 p|^2
  // in real arithmetic (std::complex's guarded division and product cost ten
  // times more).
  double reflectance_at(C p) const {
    if (grazing_) return 1.0;
    const double pr = p.real(), pi = p.imag();
    auto r2 = [pr, pi](C a, C b, C ab) {
      const double nr = a.real() + b.real() * pr - b.imag() * pi, ni = a.imag() + b.real() * pi + b.imag() * pr;
      const double dr = 1.0 + ab.real() * pr - ab.imag() * pi, di = ab.real() * pi + ab.imag() * pr;
      return (nr * nr + ni * ni) / (dr * dr + di * di);
    };
    const double r = 0.5 * (r2(rs12_, rs23_, rs1223_) + r2(rp12_, rp23_, rp1223_));
    return std::isfinite(r) ? std::clamp(r, 0.0, 1.0) : bare();
  }

  // R(lambda).
  double reflectance(double lambda_nm) const {
    const double lambda = std::isfinite(lambda_nm) && lambda_nm > 1.0 ? lambda_nm : 550.0;
    return reflectance_at(phase(1.0 / lambda));
  }

 private:
  bool grazing_ = false;
  double d_ = 0.0, n1_ = 1.0, n2_ = 1.0;
  C q1_{1.0}, n3_{1.0}, q3_{1.0};
  C q2_{1.0}, rs12_{0.0}, rs23_{0.0}, rp12_{0.0}, rp23_{0.0}, rs1223_{0.0}, rp1223_{0.0};
};

// R(lambda) of a film of index n2 and thickness d_nm (nanometres) between
// the outside medium n1 and a base of complex index n3, at the incidence
// cosine cos_i in the outside medium and the vacuum wavelength lambda_nm.
inline double thin_film_reflectance(double cos_i, double lambda_nm, double d_nm, double n1, double n2,
                                    std::complex<double> n3) {
  return ThinFilmStack(cos_i, d_nm, n1, n2, n3).reflectance(lambda_nm);
}

namespace detail {
// The RGB integral's nodes: uniform in wavenumber nu = 1 / lambda from
// 1/830 to 1/360 nm^-1 (2.2 nm apart at 360 nm, 11.5 nm at 830 nm), where
// the film's phase advances by the same step between nodes.
inline constexpr int kThinFilmNodes = 95;
inline constexpr double kThinFilmNu0 = 1.0 / double(kLambdaMax);
inline constexpr double kThinFilmDnu = (1.0 / double(kLambdaMin) - 1.0 / double(kLambdaMax)) / (kThinFilmNodes - 1);
// W_j (header comment): the sensor at lambda_j = 1 / nu_j times the
// Jacobian |d lambda / d nu| = lambda^2, trapezoidal, each channel summing to 1.
inline const std::array<Vec3, kThinFilmNodes>& thin_film_weights() {
  static const std::array<Vec3, kThinFilmNodes> w = [] {
    std::array<Vec3, kThinFilmNodes> out{};
    DVec3 sum(0.0);
    std::array<DVec3, kThinFilmNodes> raw{};
    for (int j = 0; j < kThinFilmNodes; ++j) {
      const double h = (j == 0 || j == kThinFilmNodes - 1) ? 0.5 : 1.0;
      const double lambda = 1.0 / (kThinFilmNu0 + kThinFilmDnu * j);
      raw[size_t(j)] = DVec3(sensor_rgb(float(lambda))) * (h * lambda * lambda);
      sum += raw[size_t(j)];
    }
    for (int j = 0; j < kThinFilmNodes; ++j) out[size_t(j)] = Vec3(raw[size_t(j)] / sum);
    return out;
  }();
  return w;
}
inline float thin_film_lambda(int j) { return float(1.0 / (kThinFilmNu0 + kThinFilmDnu * j)); }
}  // namespace detail

namespace detail {
// The channel mapping of reflectance_rgb (header comment).
inline double thin_film_gamut(double x) {
  constexpr double x0 = 1e-3;
  if (!(x >= x0)) return std::isnan(x) ? 1.0 : x0 * std::exp(std::max(x / x0 - 1.0, -700.0));
  return std::min(x, 1.0);
}
}  // namespace detail

// A thin film over a base, as a Fresnel term.
struct ThinFilm {
  enum class Base { Dielectric, Conductor, F0 };

  float thickness_nm = 400.0f;  // d
  float eta_film = 1.3f;        // n2 (KHR_materials_iridescence's default)
  float eta_outside = 1.0f;     // n1
  Base base = Base::Dielectric;
  float eta_base = 1.5f;        // Dielectric: n3
  Spectrum n{1.0f}, k{0.0f};    // Conductor: n3 = n + i k per RGB channel
  Spectrum f0{0.04f};           // F0: the base's reflectance at normal incidence

  static ThinFilm dielectric(float thickness_nm, float eta_film, float eta_base) {
    ThinFilm f;
    f.thickness_nm = thickness_nm;
    f.eta_film = eta_film;
    f.eta_base = eta_base;
    return f;
  }
  static ThinFilm conductor(float thickness_nm, float eta_film, Spectrum n, Spectrum k) {
    ThinFilm f = dielectric(thickness_nm, eta_film, 1.5f);
    f.base = Base::Conductor;
    f.n = n;
    f.k = k;
    return f;
  }
  static ThinFilm from_f0(float thickness_nm, float eta_film, Spectrum f0) {
    ThinFilm f = dielectric(thickness_nm, eta_film, 1.5f);
    f.base = Base::F0;
    f.f0 = f0;
    return f;
  }

  // n = (1 + sqrt F0) / (1 - sqrt F0), F0 clamped to [0, 0.9999].
  static double f0_to_ior(double f0) {
    const double s = std::sqrt(std::clamp(std::isfinite(f0) ? f0 : 0.0, 0.0, 0.9999));
    return (1.0 + s) / (1.0 - s);
  }

  // The base's complex index at lambda (RGB parameters upsampled).
  std::complex<double> base_ior(float lambda_nm) const {
    switch (base) {
      case Base::Dielectric: return {double(eta_base), 0.0};
      case Base::Conductor: return {rgb_to_spectrum(n, lambda_nm), rgb_to_spectrum(k, lambda_nm)};
      case Base::F0: return {f0_to_ior(rgb_to_spectrum(f0, lambda_nm)), 0.0};
    }
    return {1.5, 0.0};
  }
  bool flat_base() const {
    return base == Base::Dielectric || (base == Base::Conductor && n.r == n.g && n.g == n.b && k.r == k.g && k.g == k.b) ||
           (base == Base::F0 && f0.r == f0.g && f0.g == f0.b);
  }

  // R(lambda) at one wavelength (spectral transport).
  float reflectance(float cos_i, float lambda_nm) const {
    return float(thin_film_reflectance(cos_i, lambda_nm, thickness_nm, eta_outside, eta_film, base_ior(lambda_nm)));
  }

  // F_rgb: R integrated against the sensor (header comment), in [0, 1].
  Spectrum reflectance_rgb(float cos_i) const {
    const auto& w = detail::thin_film_weights();
    const bool flat = flat_base();
    // The phase is the film's alone (q2 does not depend on the base).
    const ThinFilmStack flat_stack(cos_i, thickness_nm, eta_outside, eta_film, base_ior(550.0f));
    std::complex<double> p = flat_stack.phase(detail::kThinFilmNu0);
    const std::complex<double> dp = flat_stack.phase(detail::kThinFilmDnu);
    DVec3 sum(0.0);
    for (int j = 0; j < detail::kThinFilmNodes; ++j) {
      double r;
      if (flat) r = flat_stack.reflectance_at(p);
      else r = flat_stack.with_base(base_ior(detail::thin_film_lambda(j))).reflectance_at(p);
      sum += DVec3(w[size_t(j)]) * r;
      p *= dp;
    }
    Spectrum out;
    for (int c = 0; c < 3; ++c) out[c] = float(detail::thin_film_gamut(sum[c]));
    return is_finite(out) ? out : Spectrum(1.0f);
  }
};

}  // namespace odraz
