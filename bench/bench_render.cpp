// bench/bench_render.cpp: throughput of the path tracer on a scene (the
// Cornell box by default), a plain main() program.
//
//   build/release/bench/bench_render [--scene FILE] [--width N] [--height N]
//        [--spp N] [--threads N] [--repeats N] [--seconds S] [--max-depth N] [--rr-depth N]
//
// Defaults: scenes/cornell-box.gltf, 256 x 256, max depth 64, Russian roulette
// from depth 5, 2 threads, Sobol sampler, box filter, and an spp chosen from a
// short calibration render so that one render takes about --seconds (7 s).
// The render is repeated --repeats (5) times; the MEDIAN of each figure is
// reported (the renders are deterministic: every repeat traces the same rays,
// so only the timing varies):
//   camera samples / s   width x height x spp / render_seconds (the render
//                        loop only: no loading, BVH or setup);
//   rays / s             closest-hit + shadow rays / render_seconds;
//   mean path length     closest-hit rays per camera sample (path segments,
//                        counting the last one, which may escape);
//   Embree share         the estimated share of the render's wall time spent
//                        in Geometry::intersect / Geometry::occluded (Embree's
//                        rtcIntersect1 / rtcOccluded1 plus a thin wrapper).
//
// How the Embree share is measured (no profiler needed):
//   1. one extra render (1 thread, a few spp) records every ray it traces
//      (geometry::RayLog), in the order traced;
//   2. those rays are re-traced ALONE, in the same order, by `threads` threads
//      at once (each thread the whole list, as the render's threads each trace
//      their own paths), in a loop of at least 1 s; this gives the wall time per
//      closest-hit ray and per shadow ray at that thread count, t_c and t_s;
//   3. share = (closest rays x t_c + shadow rays x t_s) / render wall time.
// Re-tracing alone gives Embree warm caches and the whole core, so t_c and t_s
// are a LOWER bound of what the same queries cost inside the render (where
// shading evicts BVH nodes): the share is a lower bound too. The program also
// prints the Embree-only ceiling, 1 / (rays per sample x t), the sample rate
// if everything but ray queries were free.
#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "bench_util.h"
#include "common/error.h"
#include "geometry/geometry.h"
#include "render/renderer.h"
#include "scene/gltf_loader.h"
#include "scene/scene.h"

namespace {

using odraz::bench::kSourceDir;
using odraz::bench::median;
using odraz::bench::process_cpu_seconds;
using namespace odraz;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string scene = kSourceDir + "/scenes/cornell-box.gltf";
  int width = 256, height = 256;
  int spp = 0;  // 0: calibrated to `seconds`
  int threads = 2;
  int repeats = 5;
  double seconds = 7.0;
  int max_depth = 64, rr_depth = 5;
};

[[noreturn]] void usage(const char* msg) {
  std::fprintf(stderr,
               "bench_render: %s\nusage: bench_render [--scene FILE] [--width N] [--height N] [--spp N] "
               "[--threads N] [--repeats N] [--seconds S] [--max-depth N] [--rr-depth N]\n",
               msg);
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto fail = [](const std::string& m) { usage(m.c_str()); };
    auto next = [&] { return bench::string_flag(argc, argv, &i, fail); };
    auto integer = [&](int lo) { return bench::integer_flag(argc, argv, &i, lo, 1 << 24, fail); };
    if (a == "--scene") o.scene = next();
    else if (a == "--width") o.width = integer(1);
    else if (a == "--height") o.height = integer(1);
    else if (a == "--spp") o.spp = integer(1);
    else if (a == "--threads") o.threads = integer(1);
    else if (a == "--repeats") o.repeats = integer(1);
    else if (a == "--max-depth") o.max_depth = integer(0);
    else if (a == "--rr-depth") o.rr_depth = integer(1);
    else if (a == "--seconds") {
      o.seconds = std::atof(next());
      if (!(o.seconds > 0.0)) usage("--seconds must be > 0");
    } else if (a == "--help" || a == "-h") usage("help");
    else usage(("unknown option " + a).c_str());
  }
  return o;
}

// Wall seconds per query when `threads` threads each trace all of `rays`
// (closest-hit if `closest`, else occlusion), repeated for at least 1 s.
double seconds_per_ray(const geometry::Geometry& geo, const std::vector<geometry::Ray>& rays, bool closest,
                       int threads) {
  if (rays.empty()) return 0.0;
  std::atomic<uint64_t> sink{0};  // keeps the results alive
  size_t loops = 0;
  const auto t0 = Clock::now();
  double elapsed = 0.0;
  do {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
      pool.emplace_back([&] {
        uint64_t n = 0;
        for (const geometry::Ray& r : rays) {
          if (closest) {
            geometry::Hit h;
            n += geo.intersect(r, &h) ? uint64_t(h.triangle) + 1 : 0;
          } else {
            n += geo.occluded(r) ? 1 : 0;
          }
        }
        sink.fetch_add(n, std::memory_order_relaxed);
      });
    for (std::thread& th : pool) th.join();
    ++loops;
    elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
  } while (elapsed < 1.0);
  return elapsed / (double(loops) * double(threads) * double(rays.size()));
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parse(argc, argv);
  try {
    const scene::Scene scene = scene::load_gltf(opt.scene);
    geometry::Geometry geo(scene);

    render::RenderSettings rs;
    rs.width = opt.width;
    rs.height = opt.height;
    rs.max_depth = opt.max_depth;
    rs.rr_depth = opt.rr_depth;
    rs.threads = opt.threads;
    const double pixels = double(opt.width) * double(opt.height);

    // Calibration (also warms up TBB, the allocator and the caches).
    int spp = opt.spp;
    if (spp == 0) {
      rs.spp = 4;
      const render::RenderResult r = render::render(scene, geo, rs);
      const double per_spp = std::max(r.render_seconds, 1e-6) / rs.spp;
      spp = std::clamp(int(opt.seconds / per_spp + 0.5), 1, 1 << 20);
    }
    rs.spp = spp;
    std::printf("settings: scene %s, %dx%d, spp %d, max depth %d, rr depth %d, threads %d, sampler sobol, "
                "filter box, repeats %d (median reported)\n",
                opt.scene.c_str(), opt.width, opt.height, spp, opt.max_depth, opt.rr_depth, opt.threads,
                opt.repeats);
    std::printf("scene: %zu triangles, %zu Embree mesh scenes, %zu instances\n", geo.triangle_count(),
                geo.stats().meshes_built, geo.stats().instances);

    // The timed renders.
    std::vector<double> sps, rps, secs, cpu_sps;
    uint64_t rays = 0, closest = 0;
    for (int k = 0; k < opt.repeats; ++k) {
      const double cpu0 = process_cpu_seconds();
      const render::RenderResult r = render::render(scene, geo, rs);
      const double cpu = process_cpu_seconds() - cpu0;
      const double samples = pixels * r.samples;
      sps.push_back(samples / r.render_seconds);
      rps.push_back(double(r.rays) / r.render_seconds);
      secs.push_back(r.render_seconds);
      cpu_sps.push_back(pixels * r.samples / cpu);
      rays = r.rays;
      closest = r.closest_rays;
      std::printf("run %d: %.3f s, %.3f M camera samples/s, %.2f M rays/s, %.3f M camera samples per CPU second\n",
                  k + 1, r.render_seconds, sps.back() * 1e-6, rps.back() * 1e-6, cpu_sps.back() * 1e-6);
      std::fflush(stdout);
    }
    const double samples = pixels * spp;
    const uint64_t shadow = rays - closest;

    // Embree share: record one (small) render's rays, re-trace them alone.
    geometry::RayLog log;
    {
      render::RenderSettings rec = rs;
      rec.threads = 1;
      rec.spp = std::min(spp, 4);
      geo.set_ray_log(&log);
      (void)render::render(scene, geo, rec);
      geo.set_ray_log(nullptr);
    }
    const double t_closest = seconds_per_ray(geo, log.closest, true, opt.threads);
    const double t_shadow = seconds_per_ray(geo, log.shadow, false, opt.threads);
    const double embree_seconds = double(closest) * t_closest + double(shadow) * t_shadow;
    const double render_seconds = median(secs);
    const double per_sample_s = (double(closest) * t_closest + double(shadow) * t_shadow) / samples;

    std::printf("median camera samples/s: %.3f M\n", median(sps) * 1e-6);
    std::printf("median rays/s (closest + shadow): %.3f M\n", median(rps) * 1e-6);
    // Per CPU second of the whole process (setup included, a few ms): what
    // the rate would be with `threads` uncontended cores, when other jobs
    // share the machine (then the wall-clock figure above is pessimistic).
    std::printf("median camera samples per CPU second: %.3f M (x %d threads = %.3f M/s if the cores were free)\n",
                median(cpu_sps) * 1e-6, opt.threads, median(cpu_sps) * 1e-6 * opt.threads);
    std::printf("rays per camera sample: %.3f (closest %.3f, shadow %.3f)\n", double(rays) / samples,
                double(closest) / samples, double(shadow) / samples);
    std::printf("mean path length (closest-hit rays per camera sample): %.3f\n", double(closest) / samples);
    std::printf("embree re-trace (%zu closest + %zu shadow rays recorded from a 1-thread %d-spp render, "
                "re-traced alone by %d threads): %.1f ns/closest ray, %.1f ns/shadow ray (wall per ray at %d "
                "threads; %.1f / %.1f ns of one thread's time)\n",
                log.closest.size(), log.shadow.size(), std::min(spp, 4), opt.threads, t_closest * 1e9,
                t_shadow * 1e9, opt.threads, t_closest * 1e9 * opt.threads, t_shadow * 1e9 * opt.threads);
    std::printf("embree share of render time (re-trace estimate, a lower bound): %.1f %%\n",
                100.0 * embree_seconds / render_seconds);
    std::printf("embree-only ceiling (everything but ray queries free): %.2f M camera samples/s\n",
                per_sample_s > 0.0 ? 1e-6 / per_sample_s : 0.0);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_render: %s\n", e.what());
    return 1;
  }
}
