// odraz/lobes/measured.h: a tabulated isotropic BRDF (measured data) as a
// lobe, in the layout of the MERL BRDF database (Matusik et al. 2003).
//
// Rusinkiewicz (1998) coordinates of a pair (wo, wi), both above the surface:
//   h = normalize(wo + wi) = (sin theta_h cos phi_h, sin theta_h sin phi_h, cos theta_h)
//   d = R_y(-theta_h) R_z(-phi_h) wi = (sin theta_d cos phi_d, sin theta_d sin phi_d, cos theta_d)
// An isotropic BRDF does not depend on phi_h. Swapping wo and wi keeps h and
// turns d into (-d.x, -d.y, d.z), i.e. phi_d -> phi_d + pi; the table stores
// phi_d over [0, pi) only and reads it periodically, so f(wo, wi) = f(wi, wo)
// holds exactly, by the parameterisation.
//
// Grid (MERL's, for n_h x n_d x n_p = 90 x 90 x 180): sample (i, j, k) sits at
//   theta_h = (i / n_h)^2 pi/2   (the square-root mapping: dense near the peak)
//   theta_d = j / n_d  pi/2,     phi_d = k / n_p  pi
// and eval() interpolates trilinearly in the continuous indices
//   x = n_h sqrt(theta_h / (pi/2)),  y = n_d theta_d / (pi/2),  z = n_p phi_d / pi
// (x and y clamped to the last sample, z periodic). MERL's reference code
// looks up the nearest sample below (floor); interpolating between sample
// positions removes that half-cell bias.
//
// Importance sampling (a data-driven scheme, documented in docs/fitting.md):
// for kSampleThetaO bins of theta_o (uniform in theta_o, the bin of wo chosen
// by floor), a 2D piecewise-constant distribution over cells of the half
// vector, kSampleX cells in x = sqrt(theta_h / (pi/2)) times kSamplePhi cells
// in phi_h - phi_o. A cell's probability is
//   P_ab ~ avg_rgb f(wo_c, wi_c) cos(theta_i,c) 4 (wo_c . h_c) Omega_ab
// at the cell centre for the bin centre wo_c (the density of h that makes
// f cos / pdf constant), and inside a cell h is uniform in solid angle, so
//   p_h(h) = P_ab / Omega_ab,  Omega_ab = (cos theta_h,a - cos theta_h,a+1) dphi
//   pdf(wi) = (1 - c) p_h / (4 |wo . h|) + c cos theta_i / pi
// with wi = reflect(wo, h) (rejected below the horizon) and a cosine
// hemisphere share c = kCosineShare (1 when a bin has no reflectance), which
// covers whatever the coarse table misses. sample() and pdf() find the cell
// with the same arithmetic, so the pdf is exact for the sampler.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "odraz/lobe_params.h"
#include "odraz/bsdf.h"
#include "odraz/sampling.h"

namespace odraz {

// ---- Rusinkiewicz half/difference coordinates ------------------------------
struct HalfDiff {
  float theta_h = 0.0f, phi_h = 0.0f, theta_d = 0.0f, phi_d = 0.0f;
};

// (wo, wi) -> (theta_h, phi_h, theta_d, phi_d); d is computed from wi.
// Guard: wo + wi = 0 gives h = +z.
inline HalfDiff to_half_diff(Vec3 wo, Vec3 wi) {
  HalfDiff r;
  const Vec3 h = safe_normalize(wo + wi);
  r.theta_h = safe_acos(h.z);
  r.phi_h = std::atan2(h.y, h.x);
  // Rotate wi by -phi_h about z, then by -theta_h about y.
  const float cp = std::cos(r.phi_h), sp = std::sin(r.phi_h);
  const Vec3 a(wi.x * cp + wi.y * sp, -wi.x * sp + wi.y * cp, wi.z);
  const float ct = std::cos(r.theta_h), st = std::sin(r.theta_h);
  const Vec3 d(a.x * ct - a.z * st, a.y, a.x * st + a.z * ct);
  r.theta_d = safe_acos(d.z);
  r.phi_d = std::atan2(d.y, d.x);
  return r;
}

// The inverse: wi = R_z(phi_h) R_y(theta_h) d, wo its mirror about h.
inline void from_half_diff(const HalfDiff& c, Vec3* wo, Vec3* wi) {
  const Vec3 d = spherical_direction(std::sin(c.theta_d), std::cos(c.theta_d), c.phi_d);
  const float ct = std::cos(c.theta_h), st = std::sin(c.theta_h);
  const float cp = std::cos(c.phi_h), sp = std::sin(c.phi_h);
  auto to_world = [&](Vec3 v) {
    const Vec3 a(v.x * ct + v.z * st, v.y, -v.x * st + v.z * ct);  // R_y(theta_h)
    return Vec3(a.x * cp - a.y * sp, a.x * sp + a.y * cp, a.z);     // R_z(phi_h)
  };
  *wi = to_world(d);
  *wo = to_world(Vec3(-d.x, -d.y, d.z));
}

// ---- the table ---------------------------------------------------------------
class MeasuredBrdf {
 public:
  static constexpr int kMerlThetaH = 90, kMerlThetaD = 90, kMerlPhiD = 180;
  static constexpr int kSampleThetaO = 32, kSampleX = 64, kSamplePhi = 64;
  static constexpr float kCosineShare = 0.1f;

  struct Dims {
    int theta_h = kMerlThetaH, theta_d = kMerlThetaD, phi_d = kMerlPhiD;
    size_t count() const { return size_t(theta_h) * size_t(theta_d) * size_t(phi_d); }
  };

  MeasuredBrdf() : MeasuredBrdf(Dims{1, 1, 1}, std::vector<Spectrum>(1, Spectrum(0.0f))) {}

  // values[(i n_d + j) n_p + k] = f at sample (i, j, k), in 1/sr. Negative
  // values mark missing samples (MERL's convention) and read as 0.
  // Guard: dims < 1, a size mismatch or non-finite values give an all-zero
  // table of those dims (the readers in odraz/io/merl.h report such files).
  MeasuredBrdf(Dims dims, std::vector<Spectrum> values, std::string source = {})
      : dims_(dims), source_(std::move(source)) {
    if (dims_.theta_h < 1 || dims_.theta_d < 1 || dims_.phi_d < 1) dims_ = Dims{1, 1, 1};
    if (values.size() != dims_.count()) values.assign(dims_.count(), Spectrum(0.0f));
    for (Spectrum& v : values) {
      for (int c = 0; c < 3; ++c) {
        if (!(v[c] >= 0.0f) || !std::isfinite(v[c])) {
          if (v[c] < 0.0f) ++missing_;
          v[c] = 0.0f;
        }
      }
    }
    values_ = std::move(values);
    build_sampling();
  }

  // The table of f(wo, wi) at the grid's sample positions (f: any callable
  // (Vec3 wo, Vec3 wi) -> Spectrum). Pairs with a direction at or below the
  // horizon are stored as 0.
  template <class F>
  static MeasuredBrdf tabulate(const F& f, Dims dims = {}, std::string source = {}) {
    std::vector<Spectrum> v(dims.count(), Spectrum(0.0f));
    for (int i = 0; i < dims.theta_h; ++i)
      for (int j = 0; j < dims.theta_d; ++j)
        for (int k = 0; k < dims.phi_d; ++k) {
          const HalfDiff c = sample_position(dims, i, j, k);
          Vec3 wo, wi;
          from_half_diff(c, &wo, &wi);
          if (!(wo.z > 0.0f) || !(wi.z > 0.0f)) continue;
          v[index(dims, i, j, k)] = f(wo, wi);
        }
    return MeasuredBrdf(dims, std::move(v), std::move(source));
  }

  static HalfDiff sample_position(Dims dims, int i, int j, int k) {
    HalfDiff c;
    c.theta_h = sqr(float(i) / float(dims.theta_h)) * kPiOver2;
    c.theta_d = float(j) / float(dims.theta_d) * kPiOver2;
    c.phi_d = float(k) / float(dims.phi_d) * kPi;
    return c;
  }
  static size_t index(Dims d, int i, int j, int k) {
    return (size_t(i) * size_t(d.theta_d) + size_t(j)) * size_t(d.phi_d) + size_t(k);
  }

  const Dims& dims() const { return dims_; }
  const std::vector<Spectrum>& values() const { return values_; }
  const std::string& source() const { return source_; }
  size_t missing_count() const { return missing_; }  // channel values that were negative

  // Trilinear interpolation at Rusinkiewicz angles (phi_d any real).
  Spectrum lookup(float theta_h, float theta_d, float phi_d) const {
    // Guard: non-finite angles read the sample at the origin.
    if (!std::isfinite(theta_h) || !std::isfinite(theta_d) || !std::isfinite(phi_d))
      theta_h = theta_d = phi_d = 0.0f;
    const float x = float(dims_.theta_h) * std::sqrt(std::clamp(theta_h / kPiOver2, 0.0f, 1.0f));
    const float y = float(dims_.theta_d) * std::clamp(theta_d / kPiOver2, 0.0f, 1.0f);
    float z = float(dims_.phi_d) * (phi_d / kPi);
    z -= float(dims_.phi_d) * std::floor(z / float(dims_.phi_d));  // periodic in pi
    int i0, i1, j0, j1, k0, k1;
    float fx, fy, fz;
    clamped_cell(x, dims_.theta_h, &i0, &i1, &fx);
    clamped_cell(y, dims_.theta_d, &j0, &j1, &fy);
    k0 = std::min(int(z), dims_.phi_d - 1);
    fz = std::clamp(z - float(k0), 0.0f, 1.0f);
    k1 = k0 + 1 == dims_.phi_d ? 0 : k0 + 1;
    auto at = [&](int i, int j, int k) { return values_[index(dims_, i, j, k)]; };
    const Spectrum c00 = glm::mix(at(i0, j0, k0), at(i0, j0, k1), fz);
    const Spectrum c01 = glm::mix(at(i0, j1, k0), at(i0, j1, k1), fz);
    const Spectrum c10 = glm::mix(at(i1, j0, k0), at(i1, j0, k1), fz);
    const Spectrum c11 = glm::mix(at(i1, j1, k0), at(i1, j1, k1), fz);
    return glm::mix(glm::mix(c00, c01, fy), glm::mix(c10, c11, fy), fx);
  }

  // f(wo, wi) for wo, wi in the upper hemisphere (0 otherwise).
  Spectrum eval(Vec3 wo, Vec3 wi) const {
    if (!(wo.z > 0.0f) || !(wi.z > 0.0f)) return Spectrum(0.0f);
    const HalfDiff c = to_half_diff(wo, wi);
    return lookup(c.theta_h, c.theta_d, c.phi_d);
  }

  // ---- sampling (see the header comment); wo.z > 0 ----
  struct HalfSample {
    Vec3 h{0.0f, 0.0f, 1.0f};
    bool ok = false;
  };

  float cosine_share(Vec3 wo) const { return row_empty_[size_t(theta_o_bin(wo))] ? 1.0f : kCosineShare; }

  // A half vector from the table of wo's theta_o bin, from u in [0, 1)^2.
  HalfSample sample_half(Vec3 wo, Vec2 u) const {
    HalfSample s;
    const int o = theta_o_bin(wo);
    if (row_empty_[size_t(o)]) return s;
    const size_t base_m = size_t(o) * (kSampleX + 1);
    const float* marg = &marginal_[base_m];
    const int a = find_interval(marg, kSampleX, u.x);
    const float ua = remap(marg[a], marg[a + 1], u.x);
    const float* cond = &conditional_[(size_t(o) * kSampleX + size_t(a)) * (kSamplePhi + 1)];
    const int b = find_interval(cond, kSamplePhi, u.y);
    const float ub = remap(cond[b], cond[b + 1], u.y);
    // Uniform in solid angle inside the cell: cos theta_h uniform between
    // the cell's edges, phi uniform.
    const float c0 = cos_edge_[size_t(a)], c1 = cos_edge_[size_t(a) + 1];
    const float cos_h = c0 - ua * (c0 - c1);
    const float sin_h = safe_sqrt(1.0f - cos_h * cos_h);
    const float phi = (float(b) + ub) * (2.0f * kPi / kSamplePhi) + phi_of(wo);
    s.h = spherical_direction(sin_h, cos_h, phi);
    s.ok = true;
    return s;
  }

  // Solid-angle density of sample_half() producing the unit half vector h.
  float half_pdf(Vec3 wo, Vec3 h) const {
    const int o = theta_o_bin(wo);
    if (row_empty_[size_t(o)] || !(h.z > 0.0f)) return 0.0f;
    const float x = std::sqrt(std::clamp(safe_acos(h.z) / kPiOver2, 0.0f, 1.0f));
    const int a = std::clamp(int(x * kSampleX), 0, kSampleX - 1);
    float phi = std::atan2(h.y, h.x) - phi_of(wo);
    phi -= 2.0f * kPi * std::floor(phi * kInv2Pi);
    const int b = std::clamp(int(phi * (kSamplePhi * kInv2Pi)), 0, kSamplePhi - 1);
    const size_t cell = (size_t(o) * kSampleX + size_t(a)) * kSamplePhi + size_t(b);
    const float omega = (cos_edge_[size_t(a)] - cos_edge_[size_t(a) + 1]) * (2.0f * kPi / kSamplePhi);
    // Guard: a cell of zero solid angle (cannot happen for kSampleX <= 2^12).
    return omega > 0.0f ? cell_prob_[cell] / omega : 0.0f;
  }

 private:
  static void clamped_cell(float x, int n, int* i0, int* i1, float* f) {
    const float xm = std::clamp(x, 0.0f, float(n - 1));
    *i0 = std::min(int(xm), n - 1);
    *i1 = std::min(*i0 + 1, n - 1);
    *f = xm - float(*i0);
  }
  static float phi_of(Vec3 wo) { return std::atan2(wo.y, wo.x); }
  static int theta_o_bin(Vec3 wo) {
    const float t = safe_acos(std::abs(wo.z));
    return std::clamp(int(t / kPiOver2 * kSampleThetaO), 0, kSampleThetaO - 1);
  }
  // The a with cdf[a] <= u < cdf[a + 1] among n intervals, skipping empty ones.
  static int find_interval(const float* cdf, int n, float u) {
    const float* it = std::upper_bound(cdf, cdf + n + 1, u);
    int a = int(it - cdf) - 1;
    a = std::clamp(a, 0, n - 1);
    while (a > 0 && !(cdf[a + 1] > cdf[a])) --a;  // Guard: an empty last interval (u rounding)
    while (a < n - 1 && !(cdf[a + 1] > cdf[a])) ++a;
    return a;
  }
  static float remap(float lo, float hi, float u) {
    return hi > lo ? std::clamp((u - lo) / (hi - lo), 0.0f, kOneMinusEpsilon) : 0.5f;
  }

  void build_sampling() {
    cos_edge_.resize(kSampleX + 1);
    for (int a = 0; a <= kSampleX; ++a) cos_edge_[size_t(a)] = std::cos(sqr(float(a) / kSampleX) * kPiOver2);
    cell_prob_.assign(size_t(kSampleThetaO) * kSampleX * kSamplePhi, 0.0f);
    marginal_.assign(size_t(kSampleThetaO) * (kSampleX + 1), 0.0f);
    conditional_.assign(size_t(kSampleThetaO) * kSampleX * (kSamplePhi + 1), 0.0f);
    row_empty_.assign(kSampleThetaO, 1);
    const float dphi = 2.0f * kPi / kSamplePhi;
    std::vector<double> w(size_t(kSampleX) * kSamplePhi);
    for (int o = 0; o < kSampleThetaO; ++o) {
      const float theta_o = (float(o) + 0.5f) / kSampleThetaO * kPiOver2;
      const Vec3 wo(std::sin(theta_o), 0.0f, std::cos(theta_o));
      double total = 0.0;
      for (int a = 0; a < kSampleX; ++a) {
        const float x = (float(a) + 0.5f) / kSampleX;
        const float th = x * x * kPiOver2;
        const double omega = double(cos_edge_[size_t(a)] - cos_edge_[size_t(a) + 1]) * dphi;
        for (int b = 0; b < kSamplePhi; ++b) {
          const Vec3 h = spherical_direction(std::sin(th), std::cos(th), (float(b) + 0.5f) * dphi);
          const float oh = glm::dot(wo, h);
          const Vec3 wi = 2.0f * oh * h - wo;
          double v = 0.0;
          if (wi.z > 0.0f && oh > 0.0f) v = double(average(eval(wo, wi))) * wi.z * 4.0 * oh * omega;
          if (!std::isfinite(v) || v < 0.0) v = 0.0;  // Guard: cannot happen for a finite table
          w[size_t(a) * kSamplePhi + size_t(b)] = v;
          total += v;
        }
      }
      if (!(total > 0.0)) continue;
      row_empty_[size_t(o)] = 0;
      float* marg = &marginal_[size_t(o) * (kSampleX + 1)];
      double acc = 0.0;
      for (int a = 0; a < kSampleX; ++a) {
        double row = 0.0;
        for (int b = 0; b < kSamplePhi; ++b) row += w[size_t(a) * kSamplePhi + size_t(b)];
        float* cond = &conditional_[(size_t(o) * kSampleX + size_t(a)) * (kSamplePhi + 1)];
        double racc = 0.0;
        for (int b = 0; b < kSamplePhi; ++b) {
          const double v = w[size_t(a) * kSamplePhi + size_t(b)];
          cond[b] = row > 0.0 ? float(racc / row) : float(b) / kSamplePhi;
          racc += v;
        }
        cond[kSamplePhi] = 1.0f;
        marg[a] = float(acc / total);
        acc += row;
      }
      marg[kSampleX] = 1.0f;
      // The cell probabilities as the sampler realises them (float CDF
      // differences), so that half_pdf() matches sample_half() exactly.
      for (int a = 0; a < kSampleX; ++a) {
        const float pa = marg[a + 1] - marg[a];
        const float* cond = &conditional_[(size_t(o) * kSampleX + size_t(a)) * (kSamplePhi + 1)];
        for (int b = 0; b < kSamplePhi; ++b)
          cell_prob_[(size_t(o) * kSampleX + size_t(a)) * kSamplePhi + size_t(b)] = pa * (cond[b + 1] - cond[b]);
      }
    }
  }

  Dims dims_;
  std::vector<Spectrum> values_;
  std::string source_;
  size_t missing_ = 0;
  std::vector<float> cos_edge_;     // cos theta_h at the kSampleX + 1 cell edges
  std::vector<float> cell_prob_;    // [o][a][b]
  std::vector<float> marginal_;     // [o][a], CDF over x cells
  std::vector<float> conditional_;  // [o][a][b], CDF over phi cells
  std::vector<uint8_t> row_empty_;  // [o]: no reflectance in this theta_o bin
};

// ---- the lobe ----------------------------------------------------------------
// A measured table times a per-channel scale. The lobe points at a table it
// does not own (so it stays a small, trivially copyable value like the other
// lobes); the owner keeps the table alive while lobes use it.
struct Measured {
  static constexpr std::string_view name = "measured";
  static constexpr std::string_view summary =
      "a measured table (MERL .binary, or an odraz .csv of theta_i,theta_o,delta_phi,r,g,b) times scale; "
      "trilinear, reciprocal by construction";

  // Its parameters: from_params cannot build the lobe, whose table is data
  // read from `file` (odraz/io/merl.h) that must outlive it; the caller reads
  // the file and sets `table`. Throws ParamError (no file, an unknown
  // parameter, a scale outside [0, 1e3]); reads every parameter (ParamReader::finish).
  struct Params {
    std::string file;
    Spectrum scale{1.0f};
  };
  static Params read_params(ParamReader& p) {
    Params m;
    m.file = p.get(param::Text{"file", "a MERL .binary or odraz .csv file (required)"});
    m.scale = p.get(param::Colour{"scale", 1.0f, 0.0f, 1e3f, "multiplied in"});
    if (p.describing()) return m;
    p.finish();
    if (m.file.empty()) p.fail("file", "is required (a MERL .binary or odraz .csv file)");
    return m;
  }

  const MeasuredBrdf* table = nullptr;
  Spectrum scale{1.0f};

  std::string check() const {
    if (!table) return "measured: no data table";
    for (int c = 0; c < 3; ++c)
      if (!(scale[c] >= 0.0f) || !std::isfinite(scale[c])) return "measured: scale must be finite and >= 0";
    return {};
  }

  BsdfFlags flags() const {
    return table && !is_black(scale) ? BsdfFlags::GlossyReflection : BsdfFlags::None;
  }

  Spectrum eval(Vec3 wo, Vec3 wi, TransportMode = TransportMode::Radiance) const {
    if (!table || !same_hemisphere(wo, wi)) return Spectrum(0.0f);
    mirror_to_upper_side(wo, wi);  // two-sided (math.h)
    const Spectrum f = scale * table->eval(wo, wi);
    return is_valid_radiance(f) ? f : Spectrum(0.0f);  // Guard: a huge scale
  }

  float pdf(Vec3 wo, Vec3 wi, TransportMode = TransportMode::Radiance) const {
    if (!table || !same_hemisphere(wo, wi)) return 0.0f;
    mirror_to_upper_side(wo, wi);  // two-sided (math.h)
    const float c = table->cosine_share(wo);
    float p = c * cosine_hemisphere_pdf(wi.z);
    if (c < 1.0f) {
      const Vec3 h = safe_normalize(wo + wi);
      const float oh = glm::dot(wo, h);
      // Guard: wo . h -> 0 only for grazing pairs; no tabulated density there.
      if (oh > 1e-6f) p += (1.0f - c) * table->half_pdf(wo, h) / (4.0f * oh);
    }
    return std::isfinite(p) ? p : 0.0f;
  }

  // Guard: wo in the tangent plane, or no table, gives the empty sample.
  BsdfSample sample(Vec3 wo, float uc, Vec2 u, TransportMode mode = TransportMode::Radiance) const {
    if (!table || wo.z == 0.0f || flags() == BsdfFlags::None) return {};
    const bool flip = wo.z < 0.0f;
    const Vec3 o(wo.x, wo.y, std::abs(wo.z));
    Vec3 wi;
    if (uc < table->cosine_share(o)) {
      wi = sample_cosine_hemisphere(u);
    } else {
      const MeasuredBrdf::HalfSample hs = table->sample_half(o, u);
      if (!hs.ok) return {};
      wi = safe_normalize(2.0f * glm::dot(o, hs.h) * hs.h - o);
    }
    // Guard: reflections about a steep half vector can go below the horizon.
    if (!(wi.z > 0.0f)) return {};
    if (flip) wi.z = -wi.z;
    return make_sample(eval(wo, wi, mode), wi, pdf(wo, wi, mode), BsdfFlags::GlossyReflection);
  }
};

static_assert(Lobe<Measured>);

}  // namespace odraz
