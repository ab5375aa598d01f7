// render/renderer.cpp: see renderer.h.
#include "render/renderer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <optional>

#include "common/error.h"
#include "render/film.h"
#include "render/lights.h"
#include "render/material.h"
#include "render/merge.h"
#include "render/texture.h"

namespace odraz::render {


namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Spectral transport: a pure spectral colour lies outside the Rec.709 gamut,
// so its linear RGB has a negative component (and noise makes the mean of a
// dark pixel negative too). Such a pixel is desaturated toward its luminance
// Y (Rec.709 weights) just enough that every component is >= 0,
//   c' = Y + t (c - Y),  t = Y / (Y - min_k c_k),
// which keeps its luminance and hue; a pixel with Y <= 0 becomes black.
DVec3 clip_to_gamut(DVec3 c) {
  const double lo = std::min({c.x, c.y, c.z});
  if (lo >= 0.0) return c;
  const double Y = 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
  if (!(Y > 0.0)) return DVec3(0.0);
  const double t = Y / (Y - lo);
  return DVec3(Y) + t * (c - DVec3(Y));
}

void validate(const RenderSettings& s, const scene::Scene& scene) {
  auto fail = [](const std::string& m) { throw InputError("render settings: " + m); };
  auto check = [&](const SettingLimit& l, int64_t v) {
    if (!l.contains(v))
      fail(std::string(l.name) + " must be within " + std::to_string(l.min) + ".." + std::to_string(l.max) +
           ", got " + std::to_string(v));
  };
  check(kWidthLimit, s.width);
  check(kHeightLimit, s.height);
  check(kSppLimit, s.spp);
  check(kMaxDepthLimit, s.max_depth);
  check(kRrDepthLimit, s.rr_depth);
  check(kThreadsLimit, s.threads);
  // Guard: a seed above 2^63 is no int64_t; it is out of range all the same.
  check(kSeedLimit, s.seed > uint64_t(kSeedLimit.max) ? kSeedLimit.max + 1 : int64_t(s.seed));
  if (s.tile_size < 1) fail("tile size must be >= 1, got " + std::to_string(s.tile_size));
  if (!(s.clamp >= 0.0f) || !std::isfinite(s.clamp)) fail("clamp must be finite and >= 0, got " + std::to_string(s.clamp));
  if (!(s.time_budget >= 0.0) || !std::isfinite(s.time_budget))
    fail("time budget must be a finite number of seconds >= 0, got " + std::to_string(s.time_budget));
  if (!(s.target_error >= 0.0) || !std::isfinite(s.target_error))
    fail("target error must be finite and >= 0, got " + std::to_string(s.target_error));
  if (s.resume_film) {
    if (s.adaptive) fail("an adaptive render cannot be resumed (its passes are not whole samples per pixel)");
    if (s.resume_film->width() != s.width || s.resume_film->height() != s.height)
      fail("the film to resume is " + std::to_string(s.resume_film->width()) + "x" +
           std::to_string(s.resume_film->height()) + ", not " + std::to_string(s.width) + "x" + std::to_string(s.height));
    if (s.resume_samples < 0 || s.resume_samples > s.spp)
      fail("the film to resume holds " + std::to_string(s.resume_samples) + " samples per pixel, more than " +
           std::to_string(s.spp));
  }
  check(kSampleOffsetLimit, s.sample_offset);
  if (s.sample_offset % 2 != 0)
    fail("sample-offset must be even (whole batch pairs of the error estimate), got " + std::to_string(s.sample_offset));
  if (s.exchange && s.adaptive)
    fail("adaptive sampling cannot be distributed (its passes depend on the whole image)");
  if (s.camera < -1 || (s.camera >= 0 && size_t(s.camera) >= scene.cameras.size()))
    fail("camera " + std::to_string(s.camera) + " does not exist (the scene has " +
         std::to_string(scene.cameras.size()) + ")");
}

// Adaptive sampling: where the next `budget` samples go. The image error
// (film.h) is sum_p v_p with v_p = sigma_p^2 / n_p, which is smallest for a
// given total when n_p is proportional to sigma_p (Lagrange). sigma_p^2 is
// the per-sample variance s^2 (channel mean), averaged over the pixel's 3x3
// neighbourhood (so a pixel's own few samples decide little of its share,
// which keeps the choice nearly independent of the value it averages) and
// floored at 1/20 of the image's mean sigma (no pixel starves on a lucky
// streak). Targets n*_p = (N + budget) sigma_p / sum sigma; the missing
// samples max(n*_p - n_p, 0) are scaled to the budget and rounded to even
// counts (batch pairs) by carrying the remainders in scan order.
// Writes each pixel's sample count after the pass; returns the samples added.
uint64_t adaptive_targets(const Film& film, uint64_t budget, std::vector<uint32_t>* ends) {
  const int w = film.width(), h = film.height();
  const size_t P = size_t(w) * size_t(h);
  std::vector<double> var(P), sigma(P);
  uint64_t now = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const DVec3 v = film.variance_of_mean(x, y) * double(film.count(x, y));
      var[size_t(y) * size_t(w) + size_t(x)] = (v.x + v.y + v.z) / 3.0;
      now += film.count(x, y);
    }
  double sum_sigma = 0.0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0.0;
      int k = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
          s += var[size_t(yy) * size_t(w) + size_t(xx)];
          ++k;
        }
      sigma[size_t(y) * size_t(w) + size_t(x)] = std::sqrt(s / k);
      sum_sigma += sigma[size_t(y) * size_t(w) + size_t(x)];
    }
  ends->assign(P, 0);
  // Guard: a noiseless image (black, or constant) spreads the budget evenly.
  const double floor_sigma = sum_sigma > 0.0 ? 0.05 * sum_sigma / double(P) : 1.0;
  double sum_floored = 0.0;
  for (double& s : sigma) sum_floored += (s = std::max(s, floor_sigma));
  const double goal = double(now + budget);
  std::vector<double> missing(P);
  double sum_missing = 0.0;
  for (size_t i = 0; i < P; ++i) {
    const int x = int(i % size_t(w)), y = int(i / size_t(w));
    missing[i] = std::max(goal * sigma[i] / sum_floored - double(film.count(x, y)), 0.0);
    sum_missing += missing[i];
  }
  const double scale = sum_missing > 0.0 ? double(budget) / sum_missing : 0.0;
  double carry = 0.0;
  uint64_t added = 0;
  for (size_t i = 0; i < P; ++i) {
    const int x = int(i % size_t(w)), y = int(i / size_t(w));
    carry += missing[i] * scale;
    // Guard: at most 2^31 samples in a pixel.
    const double k = std::min(2.0 * std::floor(carry / 2.0), 2147483648.0 - film.count(x, y));
    carry -= k;
    (*ends)[i] = film.count(x, y) + uint32_t(k);
    added += uint64_t(k);
  }
  return added;
}

}  // namespace

namespace {

scene::Camera pick_camera(const scene::Scene& scene, const geometry::Geometry& geometry, const RenderSettings& s) {
  const float aspect = float(s.width) / float(s.height);
  return s.camera >= 0           ? scene.cameras[size_t(s.camera)]
         : !scene.cameras.empty() ? scene.cameras[0]
                                  : scene::default_camera(geometry.bounds(), aspect);
}

// What every pass uses, built once before the first: the scene's shading
// data, the camera, the trace context (with the scene analysis' depth
// bound), the kernel specialised to the scene's effects, and the tiles.
struct Prepared {
  Textures textures;
  Materials materials;
  Lights lights;
  scene::Camera cam;
  CameraModel camera;
  TraceContext ctx;
  KernelParams kp;
  TileKernel kernel = nullptr;
  std::vector<TileJob> tiles;  // row-major

  Prepared(const scene::Scene& scene, const geometry::Geometry& geometry, const RenderSettings& s, RenderResult* r)
      : textures(scene),
        materials(scene, textures, s.materials),
        lights(scene, materials, geometry.bounds(), s.default_light),
        cam(pick_camera(scene, geometry, s)),
        camera(cam, s.width, s.height) {
    r->default_light_used = lights.default_light_used();
    r->camera_name = cam.name;
    r->world_to_camera = camera.world_to_camera_exr();
    r->world_to_ndc = camera.world_to_ndc_exr();
    ctx.geometry = &geometry;
    ctx.materials = &materials;
    ctx.lights = &lights;
    ctx.max_depth = s.integrator == IntegratorKind::Direct ? std::min(s.max_depth, 1) : s.max_depth;
    ctx.rr_depth = s.rr_depth;
    ctx.strategy = s.strategy;
    ctx.clamp = s.clamp;
    if (s.texture_filtering) {
      const PixelCone cone = camera.pixel_cone();
      ctx.cone_width0 = cone.width0;
      ctx.cone_spread = cone.spread;
    }
    // The eye decides whether a convex body is seen from outside; an
    // orthographic camera's rays start on a plane, so it is not passed.
    const Vec3 eye(cam.camera_to_world[3]);
    r->features = analyze_scene(scene, materials, lights, cam.type == scene::Camera::Type::Perspective ? &eye : nullptr);
    ctx.alpha = r->features.alpha;
    ctx.spectral = r->features.dispersion || s.spectral;
    ctx.tangents = r->features.tangents;
    // Spectral transport and the study's sampling strategies other than MIS
    // are the general kernel's only.
    const bool general_only = ctx.spectral || s.strategy != Strategy::Mis;
    r->kernel = choose_kernel(s.integrator, r->features, general_only ? KernelMode::General : s.kernel);
    if (s.kernel == KernelMode::Auto && r->features.max_useful_depth >= 0)
      ctx.max_depth = std::min(ctx.max_depth, r->features.max_useful_depth);
    r->max_depth = ctx.max_depth;
    kp.ctx = &ctx;
    kp.camera = &camera;
    kp.filter = s.filter;
    kp.seed = s.seed;
    kp.kind = s.integrator;
    kernel = kernel_for(r->kernel, s.sampler, s.integrator);
    const int ts = s.tile_size;
    for (int y = 0; y < s.height; y += ts)
      for (int x = 0; x < s.width; x += ts)
        tiles.push_back({x, y, std::min(x + ts, s.width), std::min(y + ts, s.height), 0, 0});
  }
  Prepared(const Prepared&) = delete;
  Prepared& operator=(const Prepared&) = delete;
};

// Rank 0's decisions between passes (a render alone is its own rank 0):
// when to stop, and how many samples per pixel the next pass takes.
//
// Pass sizes: 1, 1, 2, 4, ... samples per pixel, doubling while a pass takes
// under 0.25 s and halving when one takes over 1 s (at least 1, at most 256),
// so the stop flag and the progress callback are served a few times a
// second; distributed, also long enough that the exchange costs at most 5 %
// of a pass. Only the pass boundaries depend on timing: each pixel's samples
// and their order of summation do not, so neither does the image.
class PassScheduler {
 public:
  PassScheduler(const RenderSettings& s, PassExchange* exchange)
      : s_(s),
        timed_(s.time_budget > 0.0),
        targeted_(s.target_error > 0.0),
        distributed_(exchange != nullptr),
        warmup_(s.adaptive ? std::min(kAdaptiveWarmup, s.spp) : s.spp),
        cap_(uint64_t(s.spp) * uint64_t(s.width) * uint64_t(s.height)),
        // Distributed: from a sample pair per rank (shares are whole pairs,
        // so a smaller pass would leave ranks idle while one renders it all).
        pass_spp_(exchange ? 2 * exchange->ranks() : 1) {}

  bool wants_error() const { return timed_ || targeted_; }
  bool uniform_pass(int done) const { return !s_.adaptive || done < warmup_; }
  // Samples per pixel that fit before the deadline at the last pass's rate
  // (1e9 without a deadline), as of the last plan().
  double fits() const { return fits_; }
  int target_cap() const { return target_cap_; }
  uint64_t cap() const { return cap_; }

  // A stop, or the next uniform pass's sample indices (s0 == s1 for an
  // adaptive pass). done: samples per pixel so far; total: in all pixels.
  PassOrder plan(int done, uint64_t total, const std::atomic<bool>* stop, double elapsed) {
    PassOrder order;
    fits_ = 1e9;
    auto stop_with = [&](StopReason r) {
      order.stop = true;
      order.reason = int(r);
    };
    if (pending_) stop_with(*pending_);
    else if (total >= cap_) stop_with(StopReason::Samples);
    // The stop flag ends the render between passes; the first pass always
    // completes, so an interrupted render still writes a whole image of at
    // least one sample per pixel.
    else if (stop && stop->load() && done > 0) stop_with(StopReason::Interrupted);
    else if (timed_ && done >= 2) {
      // Time budget: how many samples per pixel fit before the deadline at
      // the measured rate; none: stop.
      const double left = s_.time_budget - elapsed;
      fits_ = seconds_per_spp_ > 0.0 ? left / seconds_per_spp_ : 1e9;
      if (fits_ < 1.0) stop_with(StopReason::Time);
    }
    if (!order.stop && uniform_pass(done)) {
      int n = std::min({s_.spp - done, pass_spp_, warmup_ - done, target_cap_});
      // Plan the pass to end by the deadline, in whole batch pairs.
      n = std::max(1, std::min(n, int(std::min(fits_, 1e9))));
      if (n >= 2) n &= ~1;
      const uint32_t offset = uint32_t(s_.sample_offset);  // sample index of the first sample
      order.s0 = offset + uint32_t(done);
      order.s1 = offset + uint32_t(done + n);
    }
    return order;
  }

  // After pass number `pass` (from 1) took dt seconds for spp_added samples
  // per pixel, the exchange last_exchange seconds: the next pass's size,
  // then the stopping rules on `upper` (the error bound, when wanted).
  void after_pass(int pass, double dt, double spp_added, double last_exchange, int done, double elapsed,
                  double upper) {
    seconds_per_spp_ = dt / spp_added;
    // Alone, at most 256 spp a pass (a stop is served within a second);
    // distributed, as many as that 5 % takes.
    const double lo = std::max(0.25, 20.0 * last_exchange), hi = std::max(1.0, 40.0 * last_exchange);
    if (pass > 1 && dt < lo) pass_spp_ = std::min(pass_spp_ * 2, distributed_ ? 1 << 20 : 256);
    else if (dt > hi) pass_spp_ = std::max(pass_spp_ / 2, 1);
    if (targeted_ && done >= kMinTargetSamples) {
      if (upper <= s_.target_error) {
        pending_ = StopReason::TargetError;
        return;
      }
      // Error ~ 1/sqrt(n): about n (u / (0.9 target))^2 samples bring the
      // bound u to 0.9 x target; the next pass takes at most what is still
      // missing (even).
      const double need = double(done) * sqr(upper / (0.9 * s_.target_error));
      const double missing = std::max(2.0, std::ceil(need) - double(done));
      target_cap_ = std::max(2, int(std::min(missing + 1.0, 1e9)) & ~1);
    }
    if (timed_ && elapsed >= s_.time_budget && done >= 2) pending_ = StopReason::Time;
  }

 private:
  const RenderSettings& s_;
  const bool timed_, targeted_, distributed_;
  const int warmup_;
  const uint64_t cap_;
  int pass_spp_;
  int target_cap_ = 1 << 30;      // --target-error: samples per pixel still needed
  double seconds_per_spp_ = 0.0;  // measured on the last pass
  double fits_ = 1e9;
  // A stop decided after a pass (target error reached, deadline passed),
  // served at the start of the next one.
  std::optional<StopReason> pending_;
};

}  // namespace

RenderResult render(const scene::Scene& scene, const geometry::Geometry& geometry, const RenderSettings& settings,
                    const ProgressCallback& progress, const std::atomic<bool>* stop) {
  validate(settings, scene);
  RenderResult result;
  const auto t_setup = Clock::now();
  const Prepared prep(scene, geometry, settings, &result);
  const bool want_aovs = std::any_of(settings.aovs.begin(), settings.aovs.end(),
                                     [](Aov a) { return a != Aov::Variance; });
  Film film = settings.resume_film ? *settings.resume_film : Film(settings.width, settings.height, want_aovs);
  if (film.has_aovs() != want_aovs) throw InputError("render settings: the film to resume has other AOVs");
  result.setup_seconds = seconds_since(t_setup);

  tbb::task_arena arena(settings.threads > 0 ? settings.threads : tbb::task_arena::automatic);
  std::atomic<uint64_t> rays{0}, closest_rays{0};
  // The samples [s0, s1) of every pixel (or, adaptive, each pixel's up to
  // ends[pixel]) into `into`, tile by tile.
  auto run_pass = [&](Film& into, uint32_t s0, uint32_t s1, const uint32_t* ends) {
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<size_t>(0, prep.tiles.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
        PathStats stats;
        for (size_t i = r.begin(); i != r.end(); ++i) {
          TileJob job = prep.tiles[i];
          job.s0 = s0;
          job.s1 = s1;
          job.pixel_end = ends;
          job.stride = settings.width;
          prep.kernel(prep.kp, job, into, stats);
        }
        rays.fetch_add(stats.rays, std::memory_order_relaxed);
        closest_rays.fetch_add(stats.closest, std::memory_order_relaxed);
      });
    });
  };

  const auto t_render = Clock::now();
  PassExchange* const exchange = settings.exchange;
  const bool root = !exchange || exchange->rank() == 0;  // rank 0 decides the passes and holds the sums
  PassScheduler scheduler(settings, exchange);
  const uint64_t P = uint64_t(settings.width) * uint64_t(settings.height);
  std::vector<uint32_t> pixel_end;  // adaptive passes: each pixel's sample count after the pass
  // Samples per pixel (the average once adaptive); a resumed render starts
  // after the samples its film holds (uniform passes only: validate()).
  int done = settings.resume_film ? settings.resume_samples : 0;
  uint64_t total = uint64_t(done) * P;  // samples taken, all pixels
  int pass = 0;
  double other_rays = 0.0;     // distributed: the other ranks' rays
  double last_exchange = 0.0;  // distributed: seconds in reduce() on the last pass
  Film pass_film = exchange ? Film(settings.width, settings.height, want_aovs) : Film();
  result.stopped = StopReason::Samples;
  for (;;) {
    PassOrder order;  // rank 0 plans; the others take its order in agree()
    if (root) order = scheduler.plan(done, total, stop, seconds_since(t_render));
    uint32_t share0 = order.s0, share1 = order.s1;
    if (exchange) {
      const auto t_agree = Clock::now();
      order = exchange->agree(order, &share0, &share1);
      result.exchange_seconds += seconds_since(t_agree);
    }
    if (order.stop) {
      result.stopped = StopReason(order.reason);
      break;
    }
    const auto t_pass = Clock::now();
    uint64_t added = 0;
    if (exchange) {
      // This rank's share into a fresh pass film; the sums go to rank 0.
      pass_film.clear();
      const uint64_t rays_before = rays.load();
      run_pass(pass_film, share0, share1, nullptr);
      if (share0 % 2 != 0) pass_film.began_at_odd_index();  // batch = index parity (film.h)
      const PassReport report{seconds_since(t_pass), double(share1 - share0), double(rays.load() - rays_before)};
      const auto t_exchange = Clock::now();
      other_rays += exchange->reduce(pass_film, report, &film) - report.rays;
      last_exchange = seconds_since(t_exchange);
      result.exchange_seconds += last_exchange;
      const int n = int(order.s1 - order.s0);
      done += n;
      added = uint64_t(n) * P;
      total += added;
    } else if (scheduler.uniform_pass(done)) {
      const int n = int(order.s1 - order.s0);
      run_pass(film, order.s0, order.s1, nullptr);
      done += n;
      added = uint64_t(n) * P;
      total += added;
    } else {
      // Adaptive pass: half the samples taken so far (8 to 1024 per pixel on
      // average), placed where the error is (adaptive_targets). The budget
      // depends only on the samples taken, not on timing (except under
      // --time), so the image depends only on the seed and the settings.
      double spp_pass = std::clamp(double(done) / 2.0, 8.0, 1024.0);
      spp_pass = std::min({spp_pass, scheduler.fits(), double(scheduler.target_cap()),
                           double(scheduler.cap() - total) / double(P)});
      const uint64_t budget = uint64_t(spp_pass * double(P));
      if (budget < 2) break;
      added = adaptive_targets(film, budget, &pixel_end);
      if (added == 0) break;  // Guard: nothing left to place (a black image)
      run_pass(film, 0, 0, pixel_end.data());
      total += added;
      done = int(total / P);
    }
    ++pass;
    if (!root) continue;  // rank 0 alone measures, reports and decides
    const double dt = seconds_since(t_pass);
    double estimate = -1.0, upper = -1.0;
    if (scheduler.wants_error()) {
      const ErrorEstimate e = film.error_estimate(settings.sampler == SamplerKind::Sobol);
      estimate = e.relative_rmse;
      upper = e.upper_relative_rmse;
    }
    if (progress)
      progress({done, settings.spp, seconds_since(t_render), rays.load() + uint64_t(other_rays), estimate});
    if (settings.on_pass) settings.on_pass(film, done);
    scheduler.after_pass(pass, dt, double(added) / double(P), last_exchange, done, seconds_since(t_render), upper);
  }
  // Every rank is still there before rank 0 writes anything.
  if (exchange) exchange->finish();
  result.passes = pass;
  result.total_samples = total;
  result.render_seconds = seconds_since(t_render);
  result.samples = done;
  result.partial = result.stopped == StopReason::Interrupted;
  result.rays = rays.load() + uint64_t(other_rays);
  result.closest_rays = closest_rays.load();
  if (!root) return result;

  const ErrorEstimate err = film.error_estimate(settings.sampler == SamplerKind::Sobol);
  result.relative_rmse = err.relative_rmse;
  result.qmc_factor = err.qmc_factor;
  result.upper_relative_rmse = err.upper_relative_rmse;
  result.image = film_image(film, settings, prep.ctx.spectral, err);
  return result;
}

namespace {

// Each AOV's EXR channels and its value at a pixel (variance: the variance
// of the pixel's mean, QMC-corrected): the one map from an AOV to the film.
struct AovLayout {
  Aov aov;
  int count;
  std::array<const char*, 3> names;
  DVec3 (*value)(const Film& film, int x, int y, const DVec3& variance);
};
constexpr AovLayout kAovLayouts[] = {
    {Aov::Albedo, 3, {"albedo.R", "albedo.G", "albedo.B"},
     [](const Film& f, int x, int y, const DVec3&) { return f.albedo(x, y); }},
    {Aov::Normal, 3, {"normal.X", "normal.Y", "normal.Z"},
     [](const Film& f, int x, int y, const DVec3&) { return f.normal(x, y); }},
    {Aov::Depth, 1, {"depth.Z", nullptr, nullptr},
     [](const Film& f, int x, int y, const DVec3&) { return DVec3(f.depth(x, y)); }},
    {Aov::Variance, 3, {"variance.R", "variance.G", "variance.B"},
     [](const Film&, int, int, const DVec3& v) { return v; }},
};
static_assert(std::size(kAovLayouts) == kAovNames.entries.size(), "every AOV has its layout");
const AovLayout& aov_layout(Aov a) {
  for (const AovLayout& l : kAovLayouts)
    if (l.aov == a) return l;
  return kAovLayouts[0];  // unreachable: the static_assert above
}

}  // namespace

image::FloatImage film_image(const Film& film, const RenderSettings& settings, bool spectral, const ErrorEstimate& err) {
  image::FloatImage img;
  img.width = settings.width;
  img.height = settings.height;
  img.channel_names = {"R", "G", "B"};
  for (Aov a : settings.aovs) {
    const AovLayout& l = aov_layout(a);
    img.channel_names.insert(img.channel_names.end(), l.names.begin(), l.names.begin() + l.count);
  }
  if (settings.merge_channels)
    img.channel_names.insert(img.channel_names.end(), kMergeChannels.begin(), kMergeChannels.end());
  const size_t nc = img.channel_names.size();
  img.pixels.assign(size_t(img.width) * size_t(img.height) * nc, 0.0f);
  // Guard: every stored value is finite (a non-finite one becomes 0).
  auto fin = [](double v) { return std::isfinite(v) ? float(v) : 0.0f; };
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      float* px = img.pixels.data() + (size_t(y) * size_t(img.width) + size_t(x)) * nc;
      const DVec3 m = spectral && settings.clip_to_gamut ? clip_to_gamut(film.mean(x, y)) : film.mean(x, y);
      const DVec3 v = film.variance_of_mean(x, y) * err.qmc_factor;
      size_t c = 0;
      for (int k = 0; k < 3; ++k) px[c++] = fin(m[k]);
      for (Aov a : settings.aovs) {
        const AovLayout& l = aov_layout(a);
        const DVec3 value = l.value(film, x, y, v);
        for (int k = 0; k < l.count; ++k) px[c++] = fin(value[k]);
      }
      if (!settings.merge_channels) continue;
      // The merge channels (merge.h): the mean's remainder beyond the stored
      // float R, G, B, the batch difference m0 - m1, s^2 / n, the count.
      const DVec3 raw = film.mean(x, y);
      const Film::PixelSums p = film.sums(x, y);
      DVec3 d(0.0);
      if (p.count >= 2.0) {
        const double n1 = std::floor(p.count / 2.0), n0 = p.count - n1;
        d = (p.sum - p.sum_odd) / n0 - p.sum_odd / n1;
      }
      const DVec3 vm = film.variance_of_mean(x, y);
      for (int k = 0; k < 3; ++k) px[c++] = fin(raw[k] - double(px[k]));
      for (int k = 0; k < 3; ++k) px[c++] = fin(d[k]);
      for (int k = 0; k < 3; ++k) px[c++] = fin(vm[k]);
      px[c++] = float(p.count);
    }
  }
  return img;
}

}  // namespace odraz::render
