// render/renderer.cpp: see renderer.h.
#include "render/renderer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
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

RenderResult render(const scene::Scene& scene, const geometry::Geometry& geometry, const RenderSettings& settings,
                    const ProgressCallback& progress, const std::atomic<bool>* stop) {
  validate(settings, scene);
  RenderResult result;
  const auto t_setup = Clock::now();

  const Textures textures(scene);
  const Materials materials(scene, textures, settings.materials);
  const Lights lights(scene, materials, geometry.bounds(), settings.default_light);
  result.default_light_used = lights.default_light_used();
  const float aspect = float(settings.width) / float(settings.height);
  const scene::Camera cam = settings.camera >= 0      ? scene.cameras[size_t(settings.camera)]
                            : !scene.cameras.empty() ? scene.cameras[0]
                                                     : scene::default_camera(geometry.bounds(), aspect);
  result.camera_name = cam.name;
  const CameraModel camera(cam, settings.width, settings.height);
  result.world_to_camera = camera.world_to_camera_exr();
  result.world_to_ndc = camera.world_to_ndc_exr();

  TraceContext ctx;
  ctx.geometry = &geometry;
  ctx.materials = &materials;
  ctx.lights = &lights;
  ctx.max_depth = settings.integrator == IntegratorKind::Direct ? std::min(settings.max_depth, 1) : settings.max_depth;
  ctx.rr_depth = settings.rr_depth;
  ctx.strategy = settings.strategy;
  ctx.clamp = settings.clamp;
  if (settings.texture_filtering) {
    const PixelCone cone = camera.pixel_cone();
    ctx.cone_width0 = cone.width0;
    ctx.cone_spread = cone.spread;
  }
  // The eye decides whether a convex body is seen from outside; an
  // orthographic camera's rays start on a plane, so it is not passed.
  const Vec3 eye(cam.camera_to_world[3]);
  result.features = analyze_scene(scene, materials, lights,
                                  cam.type == scene::Camera::Type::Perspective ? &eye : nullptr);
  ctx.alpha = result.features.alpha;
  ctx.spectral = result.features.dispersion || settings.spectral;
  ctx.tangents = result.features.tangents;
  // Spectral transport and the study's sampling strategies other than MIS
  // are the general kernel's only.
  const bool general_only = ctx.spectral || settings.strategy != Strategy::Mis;
  result.kernel = choose_kernel(settings.integrator, result.features, general_only ? KernelMode::General : settings.kernel);
  if (settings.kernel == KernelMode::Auto && result.features.max_useful_depth >= 0)
    ctx.max_depth = std::min(ctx.max_depth, result.features.max_useful_depth);
  result.max_depth = ctx.max_depth;

  KernelParams kp;
  kp.ctx = &ctx;
  kp.camera = &camera;
  kp.filter = settings.filter;
  kp.seed = settings.seed;
  kp.kind = settings.integrator;
  const TileKernel kernel = kernel_for(result.kernel, settings.sampler, settings.integrator);

  const bool want_aovs = std::any_of(settings.aovs.begin(), settings.aovs.end(),
                                     [](Aov a) { return a != Aov::Variance; });
  Film film = settings.resume_film ? *settings.resume_film : Film(settings.width, settings.height, want_aovs);
  if (film.has_aovs() != want_aovs) throw InputError("render settings: the film to resume has other AOVs");

  // Tiles, row-major.
  std::vector<TileJob> tiles;
  const int ts = settings.tile_size;
  for (int y = 0; y < settings.height; y += ts)
    for (int x = 0; x < settings.width; x += ts)
      tiles.push_back({x, y, std::min(x + ts, settings.width), std::min(y + ts, settings.height), 0, 0});
  result.setup_seconds = seconds_since(t_setup);

  // Pass schedule: 1, 1, 2, 4, ... samples per pixel, doubling while a pass
  // takes under 0.25 s and halving when one takes over 1 s (at least 1, at
  // most 256), so the stop flag and the progress callback are served a few
  // times a second. Only the pass boundaries depend on timing: each pixel's
  // samples and their order of summation do not, so neither does the image.

  tbb::task_arena arena(settings.threads > 0 ? settings.threads : tbb::task_arena::automatic);
  std::atomic<uint64_t> rays{0}, closest_rays{0};
  const auto t_render = Clock::now();
  const bool timed = settings.time_budget > 0.0, targeted = settings.target_error > 0.0;
  const bool adaptive = settings.adaptive;
  PassExchange* const exchange = settings.exchange;
  // Rank 0 (or a render alone) decides the passes and holds the sums.
  const bool root = !exchange || exchange->rank() == 0;
  const uint64_t P = uint64_t(settings.width) * uint64_t(settings.height);
  const uint64_t cap = uint64_t(settings.spp) * P;
  const int warmup = adaptive ? std::min(kAdaptiveWarmup, settings.spp) : settings.spp;
  const uint32_t offset = uint32_t(settings.sample_offset);  // sample index of the first sample
  std::vector<uint32_t> pixel_end;  // adaptive passes: each pixel's sample count after the pass
  // Samples per pixel (the average once adaptive); a resumed render starts
  // after the samples its film holds (uniform passes only: validate()).
  int done = settings.resume_film ? settings.resume_samples : 0;
  uint64_t total = uint64_t(done) * P;  // samples taken, all pixels
  int pass = 0;
  // Distributed: from a sample pair per rank (shares are whole pairs, so a
  // smaller pass would leave ranks idle while one renders it all).
  int pass_spp = exchange ? 2 * exchange->ranks() : 1;
  int target_cap = 1 << 30;         // --target-error: samples per pixel still needed
  double seconds_per_spp = 0.0;     // measured on the last pass
  double other_rays = 0.0;          // distributed: the other ranks' rays
  double last_exchange = 0.0;       // distributed: seconds in reduce() on the last pass
  // A stop decided after a pass (target error reached, deadline passed),
  // served at the start of the next one.
  std::optional<StopReason> pending;
  Film pass_film = exchange ? Film(settings.width, settings.height, want_aovs) : Film();
  result.stopped = StopReason::Samples;
  auto run_pass = [&](Film& into, uint32_t s0, uint32_t s1, const uint32_t* ends) {
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<size_t>(0, tiles.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
        PathStats stats;
        for (size_t i = r.begin(); i != r.end(); ++i) {
          TileJob job = tiles[i];
          job.s0 = s0;
          job.s1 = s1;
          job.pixel_end = ends;
          job.stride = settings.width;
          kernel(kp, job, into, stats);
        }
        rays.fetch_add(stats.rays, std::memory_order_relaxed);
        closest_rays.fetch_add(stats.closest, std::memory_order_relaxed);
      });
    });
  };
  for (;;) {
    // Rank 0 plans the pass: a stop, or the uniform pass's sample indices.
    PassOrder order;
    double fits = 1e9;
    auto stop_with = [&](StopReason r) {
      order.stop = true;
      order.reason = int(r);
    };
    if (root) {
      if (pending) stop_with(*pending);
      else if (total >= cap) stop_with(StopReason::Samples);
      // The stop flag ends the render between passes; the first pass always
      // completes, so an interrupted render still writes a whole image of at
      // least one sample per pixel.
      else if (stop && stop->load() && done > 0) stop_with(StopReason::Interrupted);
      else if (timed && done >= 2) {
        // Time budget: how many samples per pixel fit before the deadline at
        // the measured rate; none: stop.
        const double left = settings.time_budget - seconds_since(t_render);
        fits = seconds_per_spp > 0.0 ? left / seconds_per_spp : 1e9;
        if (fits < 1.0) stop_with(StopReason::Time);
      }
      if (!order.stop && (!adaptive || done < warmup)) {
        int n = std::min({settings.spp - done, pass_spp, warmup - done, target_cap});
        // Plan the pass to end by the deadline, in whole batch pairs.
        n = std::max(1, std::min(n, int(std::min(fits, 1e9))));
        if (n >= 2) n &= ~1;
        order.s0 = offset + uint32_t(done);
        order.s1 = offset + uint32_t(done + n);
      }
    }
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
    } else if (!adaptive || done < warmup) {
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
      spp_pass = std::min({spp_pass, fits, double(target_cap), double(cap - total) / double(P)});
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
    seconds_per_spp = dt / (double(added) / double(P));
    // Distributed: passes also long enough that the exchange (the
    // reduction of the pass films and the wait for the slowest rank) costs
    // at most 5 % of a pass (docs/distributed.md).
    // Alone, at most 256 spp a pass (a stop is served within a second);
    // distributed, as many as that 5 % takes.
    const double lo = std::max(0.25, 20.0 * last_exchange), hi = std::max(1.0, 40.0 * last_exchange);
    if (pass > 1 && dt < lo) pass_spp = std::min(pass_spp * 2, exchange ? 1 << 20 : 256);
    else if (dt > hi) pass_spp = std::max(pass_spp / 2, 1);
    double estimate = -1.0, upper = -1.0;
    if (timed || targeted) {
      const ErrorEstimate e = film.error_estimate(settings.sampler == SamplerKind::Sobol);
      estimate = e.relative_rmse;
      upper = e.upper_relative_rmse;
    }
    if (progress)
      progress({done, settings.spp, seconds_since(t_render), rays.load() + uint64_t(other_rays), estimate});
    if (settings.on_pass) settings.on_pass(film, done);
    if (targeted && done >= kMinTargetSamples) {
      if (upper <= settings.target_error) {
        pending = StopReason::TargetError;
        continue;
      }
      // Error ~ 1/sqrt(n): about n (u / (0.9 target))^2 samples bring the
      // bound u to 0.9 x target; the next pass takes at most what is still
      // missing (even).
      const double need = double(done) * sqr(upper / (0.9 * settings.target_error));
      const double missing = std::max(2.0, std::ceil(need) - double(done));
      target_cap = std::max(2, int(std::min(missing + 1.0, 1e9)) & ~1);
    }
    if (timed && seconds_since(t_render) >= settings.time_budget && done >= 2) pending = StopReason::Time;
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
  result.image = film_image(film, settings, ctx.spectral, err);
  return result;
}

image::FloatImage film_image(const Film& film, const RenderSettings& settings, bool spectral, const ErrorEstimate& err) {
  image::FloatImage img;
  img.width = settings.width;
  img.height = settings.height;
  img.channel_names = {"R", "G", "B"};
  for (Aov a : settings.aovs) {
    switch (a) {
      case Aov::Albedo: img.channel_names.insert(img.channel_names.end(), {"albedo.R", "albedo.G", "albedo.B"}); break;
      case Aov::Normal: img.channel_names.insert(img.channel_names.end(), {"normal.X", "normal.Y", "normal.Z"}); break;
      case Aov::Depth: img.channel_names.push_back("depth.Z"); break;
      case Aov::Variance:
        img.channel_names.insert(img.channel_names.end(), {"variance.R", "variance.G", "variance.B"});
        break;
    }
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
        switch (a) {
          case Aov::Albedo: {
            const DVec3 al = film.albedo(x, y);
            for (int k = 0; k < 3; ++k) px[c++] = fin(al[k]);
            break;
          }
          case Aov::Normal: {
            const DVec3 n = film.normal(x, y);
            for (int k = 0; k < 3; ++k) px[c++] = fin(n[k]);
            break;
          }
          case Aov::Depth: px[c++] = fin(film.depth(x, y)); break;
          case Aov::Variance:
            for (int k = 0; k < 3; ++k) px[c++] = fin(v[k]);
            break;
        }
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
