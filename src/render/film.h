// render/film.h: per-pixel accumulation of samples.
//
// Every pixel keeps, in double, the sum and the sum of squares of its
// samples' RGB (for the mean and the per-pixel variance of the mean) and,
// when requested, the sums of the first-hit AOVs (albedo, normal, depth).
// A pixel's samples are added in sample-index order by the one task that
// owns the pixel's tile in a pass, so the sums, and the image, do not depend
// on the number of threads or on the order tiles run in.
//
// Estimates for a pixel with n samples x_1..x_n (per channel):
//   mean          m  = sum / n
//   variance      s^2 = (sum2 - n m^2) / (n - 1)   (unbiased sample variance)
//   of the mean   s^2 / n                            (within-pixel)
//
// Error of the mean, honest for quasi-Monte Carlo too: the renderer gives
// even sample indices s = 2j to batch 0 and odd ones s = 2j + 1 to batch 1,
// each batch an independently scrambled point set (its own sampler seed,
// index j; see for_each_camera_sample). Samples arrive in index order, so a
// sample's batch is the parity of the pixel's count when it arrives, and the
// film keeps the sum of batch 1 (odd) beside the total. With n0 = n - n1,
// n1 = floor(n / 2) and batch means m0, m1:
//   batch_variance = (m0 - m1)^2 n0 n1 / n^2
// is an unbiased estimate of the variance of the pixel mean when n is even
// (the mean is (m0 + m1) / 2 of two independent estimates, so
// E[(m0 - m1)^2] / 4 = Var(m_b) / 2 = Var(m), whatever the convergence
// rate), and for n odd when Var(m_b) ~ 1/n_b (Monte Carlo). s^2 / n
// assumes independent samples: it is right for the independent sampler but
// over-estimates the error of Owen-scrambled Sobol points (which converge
// faster than 1/n). One pixel's batch_variance has one degree of freedom;
// summed over an image it is a precise estimate (error_estimate()).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "odraz/math.h"
#include "odraz/spectrum.h"

namespace odraz::render {

struct FirstHit {
  Spectrum albedo{0.0f};  // one-sample estimate of the BSDF's directional albedo (0: miss)
  Vec3 normal{0.0f};      // world shading normal, facing the camera (0: miss)
  float depth = 0.0f;     // camera-space z distance (0: miss)
};

// The image's estimated error, over all P pixels and the 3 channels c:
//   mse           = (1 / 3P) sum_p,c v_p,c,  v = batch_variance (Sobol) or
//                   s^2 / n (independent samples)
//   mean          = (1 / 3P) sum_p,c m_p,c
//   relative_rmse = sqrt(mse) / mean   (0 for a black image)
// This is THE relative RMSE of odraz (summary line, EXR attribute,
// --target-error, the study): measured against a reference image R it is
//   sqrt((1 / 3P) sum_p,c (m_p,c - R_p,c)^2) / ((1 / 3P) sum_p,c R_p,c).
//   qmc_factor    = sum v / sum s^2/n: how much faster than
//                   independent samples the sampler converges on this image
//                   (1 for the independent sampler, below 1 for Sobol);
//                   the "variance" AOV is s^2/n x qmc_factor, smooth per pixel
//                   and summing to the batch estimate over the image.
//   effective_pixels = (sum_p v_p)^2 / sum_p v_p^2, v_p = sum_c v_p,c: how
//                   many pixels the estimate effectively rests on (all of
//                   them for even noise, few where a few pixels dominate);
//                   counting one degree of freedom per pixel, the relative
//                   standard deviation of relative_rmse is about
//                   sqrt(1 / (2 effective_pixels)), and
//   upper_relative_rmse = relative_rmse (1 + 2 sqrt(1 / (2 effective_pixels)))
//                   its ~97.5% upper confidence bound (what --target-error
//                   compares).
struct ErrorEstimate {
  double mse = 0.0;
  double mean = 0.0;
  double relative_rmse = 0.0;
  double qmc_factor = 1.0;
  double effective_pixels = 0.0;
  double upper_relative_rmse = 0.0;
};

class Film {
 public:
  Film() = default;
  Film(int width, int height, bool aovs)
      : width_(width), height_(height), sum_(size_t(width) * size_t(height)), sum2_(sum_.size()),
        sum_odd_(sum_.size()), count_(sum_.size(), 0) {
    if (aovs) {
      albedo_.assign(sum_.size(), DVec3(0.0));
      normal_.assign(sum_.size(), DVec3(0.0));
      depth_.assign(sum_.size(), 0.0);
    }
  }

  int width() const { return width_; }
  int height() const { return height_; }
  bool has_aovs() const { return !albedo_.empty(); }

  void add(int x, int y, Spectrum L, const FirstHit* hit) {
    const size_t i = index(x, y);
    const DVec3 v(L);
    sum_[i] += v;
    sum2_[i] += v * v;
    if (count_[i] & 1u) sum_odd_[i] += v;  // sample index 2j + 1: batch 1
    ++count_[i];
    if (hit && !albedo_.empty()) {
      albedo_[i] += DVec3(hit->albedo);
      normal_[i] += DVec3(hit->normal);
      depth_[i] += double(hit->depth);
    }
  }

  uint32_t count(int x, int y) const { return count_[index(x, y)]; }
  DVec3 mean(int x, int y) const {
    const size_t i = index(x, y);
    return count_[i] ? sum_[i] / double(count_[i]) : DVec3(0.0);
  }
  // Variance of the pixel mean (s^2 / n), per channel. 0 with fewer than 2 samples.
  DVec3 variance_of_mean(int x, int y) const {
    const size_t i = index(x, y);
    const double n = count_[i];
    if (n < 2.0) return DVec3(0.0);
    const DVec3 m = sum_[i] / n;
    const DVec3 s2 = glm::max((sum2_[i] - n * m * m) / (n - 1.0), DVec3(0.0));
    return s2 / n;
  }
  // Variance of the pixel mean from the spread of the two batch means (see
  // the top of the file), per channel. 0 with fewer than 2 samples.
  DVec3 batch_variance(int x, int y) const {
    const size_t i = index(x, y);
    const uint32_t n = count_[i];
    if (n < 2) return DVec3(0.0);
    const double n1 = double(n / 2), n0 = double(n) - n1;
    const DVec3 m1 = sum_odd_[i] / n1, m0 = (sum_[i] - sum_odd_[i]) / n0;
    const DVec3 d = m0 - m1;
    return d * d * (n0 * n1 / (double(n) * double(n)));
  }
  // use_batches: the per-pixel variance of the mean is batch_variance
  // (quasi-Monte Carlo samples); false: s^2 / n (independent samples, where
  // it is unbiased and has n - 1 degrees of freedom instead of one).
  ErrorEstimate error_estimate(bool use_batches) const {
    double sum_m = 0.0, sum_b = 0.0, sum_s = 0.0, sum_v2 = 0.0;
    for (int y = 0; y < height_; ++y)
      for (int x = 0; x < width_; ++x) {
        const DVec3 m = mean(x, y), b = batch_variance(x, y), v = variance_of_mean(x, y);
        sum_m += m.x + m.y + m.z;
        sum_b += b.x + b.y + b.z;
        sum_s += v.x + v.y + v.z;
        sum_v2 += sqr(use_batches ? b.x + b.y + b.z : v.x + v.y + v.z);
      }
    ErrorEstimate e;
    const double count = 3.0 * double(width_) * double(height_);
    if (!(count > 0.0)) return e;
    if (!use_batches) sum_b = sum_s;
    e.mse = sum_b / count;
    e.mean = sum_m / count;
    e.relative_rmse = e.mean > 0.0 ? std::sqrt(e.mse) / e.mean : 0.0;
    e.qmc_factor = sum_s > 0.0 ? sum_b / sum_s : 1.0;
    e.effective_pixels = sum_v2 > 0.0 ? sqr(sum_b) / sum_v2 : 0.0;
    e.upper_relative_rmse =
        e.effective_pixels > 0.0 ? e.relative_rmse * (1.0 + 2.0 * std::sqrt(0.5 / e.effective_pixels)) : e.relative_rmse;
    // Guard: non-finite sums (cannot happen with finite samples) give no estimate.
    if (!std::isfinite(e.upper_relative_rmse) || !std::isfinite(e.qmc_factor)) e = ErrorEstimate{};
    return e;
  }
  // One pixel's sums: what two films of disjoint samples add up to the
  // film of all of them (odraz merge, render/merge.h; the reduction across
  // processes, render/distributed.h). count as a double (exact below 2^53).
  struct PixelSums {
    DVec3 sum{0.0}, sum2{0.0}, sum_odd{0.0};
    double count = 0.0;
    DVec3 albedo{0.0}, normal{0.0};
    double depth = 0.0;
  };
  PixelSums sums(int x, int y) const {
    const size_t i = index(x, y);
    PixelSums p{sum_[i], sum2_[i], sum_odd_[i], double(count_[i]), DVec3(0.0), DVec3(0.0), 0.0};
    if (!albedo_.empty()) {
      p.albedo = albedo_[i];
      p.normal = normal_[i];
      p.depth = depth_[i];
    }
    return p;
  }
  // Adds another film's sums of the same pixel. The batch parity (sample
  // index parity = count parity, film.h top) holds when every film but the
  // one of the highest indices has an even count.
  // Guard: the count saturates at 2^32 - 1 (a render holds at most 2^31).
  void add_sums(int x, int y, const PixelSums& p) {
    const size_t i = index(x, y);
    sum_[i] += p.sum;
    sum2_[i] += p.sum2;
    sum_odd_[i] += p.sum_odd;
    count_[i] = uint32_t(std::clamp(double(count_[i]) + p.count, 0.0, 4294967295.0));
    if (!albedo_.empty()) {
      albedo_[i] += p.albedo;
      normal_[i] += p.normal;
      depth_[i] += p.depth;
    }
  }
  // The whole film as doubles, pixel after pixel (kStateDoubles per pixel,
  // kStateDoublesAov with AOVs; the layout of PixelSums), for a sum across
  // processes: add_state(a) + add_state(b) == the film of both.
  static constexpr size_t kStateDoubles = 10, kStateDoublesAov = 17;
  size_t state_size() const {
    return size_t(width_) * size_t(height_) * (has_aovs() ? kStateDoublesAov : kStateDoubles);
  }
  void export_state(double* out) const {
    const size_t k = has_aovs() ? kStateDoublesAov : kStateDoubles;
    for (int y = 0; y < height_; ++y)
      for (int x = 0; x < width_; ++x) {
        const PixelSums p = sums(x, y);
        double* o = out + index(x, y) * k;
        const double v[kStateDoublesAov] = {p.sum.x,    p.sum.y,    p.sum.z,    p.sum2.x,   p.sum2.y,    p.sum2.z,
                                            p.sum_odd.x, p.sum_odd.y, p.sum_odd.z, p.count,    p.albedo.x,  p.albedo.y,
                                            p.albedo.z, p.normal.x, p.normal.y, p.normal.z, p.depth};
        std::copy(v, v + k, o);
      }
  }
  void add_state(const double* in) {
    const size_t k = has_aovs() ? kStateDoublesAov : kStateDoubles;
    for (int y = 0; y < height_; ++y)
      for (int x = 0; x < width_; ++x) {
        const double* v = in + index(x, y) * k;
        PixelSums p{DVec3(v[0], v[1], v[2]), DVec3(v[3], v[4], v[5]), DVec3(v[6], v[7], v[8]), v[9],
                    DVec3(0.0), DVec3(0.0), 0.0};
        if (k == kStateDoublesAov) {
          p.albedo = DVec3(v[10], v[11], v[12]);
          p.normal = DVec3(v[13], v[14], v[15]);
          p.depth = v[16];
        }
        add_sums(x, y, p);
      }
  }
  // For a film whose samples began at an odd sample index (a share of a
  // distributed pass, render/exchange.h): its first sample, counted as batch
  // 0, was of batch 1, so the batch sums trade places (sum_odd becomes the
  // sum of the odd indices again).
  void began_at_odd_index() {
    for (size_t i = 0; i < sum_.size(); ++i) sum_odd_[i] = sum_[i] - sum_odd_[i];
  }
  // Back to no samples (the film of the next pass).
  void clear() { *this = Film(width_, height_, has_aovs()); }

  DVec3 albedo(int x, int y) const { return aov_mean(albedo_, x, y); }
  DVec3 normal(int x, int y) const { return aov_mean(normal_, x, y); }
  double depth(int x, int y) const {
    const size_t i = index(x, y);
    return depth_.empty() || !count_[i] ? 0.0 : depth_[i] / double(count_[i]);
  }

 private:
  friend struct FilmIo;  // render/checkpoint.cpp: the raw sums, to and from a file
  size_t index(int x, int y) const { return size_t(y) * size_t(width_) + size_t(x); }
  DVec3 aov_mean(const std::vector<DVec3>& v, int x, int y) const {
    const size_t i = index(x, y);
    return v.empty() || !count_[i] ? DVec3(0.0) : v[i] / double(count_[i]);
  }

  int width_ = 0, height_ = 0;
  std::vector<DVec3> sum_, sum2_, sum_odd_;
  std::vector<uint32_t> count_;
  std::vector<DVec3> albedo_, normal_;
  std::vector<double> depth_;
};

}  // namespace odraz::render
