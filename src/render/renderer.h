// render/renderer.h: the render loop.
//
// render() builds the run-time scene data (textures, materials, lights, the
// camera), then renders in passes: each pass adds a number of samples to
// every pixel (1, 1, 2, 4, ..., doubling while passes are short and halving
// when one takes over a second, so a stop request is served quickly), with
// the image split into tiles (16 x 16 pixels by default) that TBB renders in
// parallel in a task_arena of `threads` threads. Between passes it reports
// progress and checks the stop flag; a stopped render returns the completed
// passes (partial = true).
//
// Determinism: sample s of pixel (x, y) uses the sampler numbers of
// (seed, x, y, s) only, and a pixel's samples are summed in index order by
// one task, so the image depends only on the seed and the number of samples:
// not on threads, tile order or the pass schedule (bitwise). With
// sample_offset = K the samples are K..K+spp-1 of that sequence (jobs merged
// by render/merge.h), and with an exchange (render/exchange.h) each pass is
// split between processes by disjoint index ranges: the same samples, summed
// in another order (equal to ~1e-15 relative in the doubles).
//
// Output channels: R, G, B (the estimate), then for each requested AOV in
// the order given: albedo.R/G/B (first-hit directional albedo), normal.X/Y/Z
// (world shading normal, facing the camera), depth.Z (camera-space z distance,
// 0 where nothing was hit), variance.R/G/B (per-pixel estimate of the
// variance of the mean, s^2 / n x qmc_factor, see below). Debug integrators
// put their view in R, G, B.
//
// The error estimate (render/film.h): every pixel's samples form two
// independently scrambled batches (even and odd sample indices); with the
// Sobol sampler the variance of a pixel mean is estimated from the spread of
// its two batch means, v = batch_variance = (m0 - m1)^2 n0 n1 / n^2, which
// is unbiased for Owen-scrambled points whatever their convergence rate
// (s^2 / n, the textbook estimate, over-estimates their error several
// times); with the independent sampler v = s^2 / n (unbiased there, and
// with n - 1 degrees of freedom per pixel instead of 1). Then
//   relative_rmse = sqrt(mean over pixels and channels of v)
//                   / (mean over pixels and channels of the pixel means),
// 0 for a black image: the one definition of relative RMSE in odraz (the
// summary line, the EXR attribute odraz:relativeRmseEstimate,
// --target-error, `odraz study`; against a reference R it is
// sqrt(mean (m - R)^2) / mean R). qmc_factor = sum v / sum s^2/n scales
// the smooth per-pixel s^2 / n into the variance AOV.
//
// Budgets: with time_budget > 0 the render plans each pass to end by the
// deadline (from the measured time per sample) and stops before a pass that
// would not fit; with target_error > 0 it stops after the first pass whose
// estimate's upper confidence bound (upper_relative_rmse) is <= target_error
// (at least kMinTargetSamples per pixel, and passes planned for 0.9 x
// target_error from the 1/sqrt(n) law). spp stays
// the upper bound. Every stop is at a pass boundary: the image is whole and
// has at least 2 samples per pixel (so the estimate exists).
//
// Adaptive sampling (adaptive = true): kAdaptiveWarmup samples per pixel
// everywhere, then passes of half the samples taken so far (8 to 1024 per
// pixel on average; spp bounds the average), each pixel getting a share
// proportional to its noise sigma_p (the allocation that minimises the
// image's error for the samples spent; renderer.cpp adaptive_targets). The
// error estimate and the stopping rules are the same (they sum per-pixel
// variances of the mean, whatever each pixel's count). The choice of counts
// uses the pixels' own samples (through a 3x3-smoothed variance), which
// biases a pixel mean by O(1/n) at most; the tests measure it (z-test).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "odraz/enum_names.h"
#include "geometry/geometry.h"
#include "image/image_io.h"
#include "render/camera.h"
#include "render/exchange.h"
#include "render/film.h"
#include "render/integrator.h"
#include "render/sampler.h"
#include "scene/gltf_loader.h"
#include "scene/scene.h"

namespace odraz::render {

enum class Aov { Albedo, Normal, Depth, Variance };
inline constexpr EnumNames<Aov, 4> kAovNames{
    {{{Aov::Albedo, "albedo"}, {Aov::Normal, "normal"}, {Aov::Depth, "depth"}, {Aov::Variance, "variance"}}}};
inline const char* to_string(Aov a) { return kAovNames.name(a); }
inline std::optional<Aov> parse_aov(std::string_view name) { return kAovNames.parse(name); }

// The ranges of the numeric settings, and their defaults: the one list that
// render() checks (renderer.cpp validate) and that the command line checks
// its options against and prints in --help. spp up to 2^24 is also the
// "unlimited" bound of time and error budgets; the seed stays within a 32-bit
// int, as the EXR attribute odraz:seed stores it; max_depth 0 sees only the
// emitters the camera sees.
struct SettingLimit {
  const char* name;  // as options and messages name it: "spp", "max-depth"
  int64_t min, max;
  int64_t initial;   // RenderSettings' default
  bool contains(int64_t v) const { return v >= min && v <= max; }
};
inline constexpr SettingLimit kWidthLimit{"width", 1, 65536, 256};
inline constexpr SettingLimit kHeightLimit{"height", 1, 65536, 256};
inline constexpr SettingLimit kSppLimit{"spp", 1, int64_t(1) << 24, 16};
inline constexpr SettingLimit kMaxDepthLimit{"max-depth", 0, 100000, 64};
inline constexpr SettingLimit kRrDepthLimit{"rr-depth", 1, 100000, 5};
inline constexpr SettingLimit kThreadsLimit{"threads", 0, 4096, 0};
inline constexpr SettingLimit kSeedLimit{"seed", 0, 2147483647, 0};
// The first sample index (`--sample-offset`: samples K..K+spp-1 of the same
// sequence, for jobs merged later; render/merge.h). Even, so each job's
// samples are whole batch pairs of the error estimate (film.h); up to 2^30
// (with spp < 2^24 every index fits the 32-bit sample index).
inline constexpr SettingLimit kSampleOffsetLimit{"sample-offset", 0, int64_t(1) << 30, 0};
// Seconds a rank of a distributed render waits for the others beyond the
// time of its own share of a pass before it ends the job (exit 1).
inline constexpr SettingLimit kRankTimeoutLimit{"rank-timeout", 1, 86400, 60};

struct RenderSettings {
  int width = int(kWidthLimit.initial), height = int(kHeightLimit.initial);
  int spp = int(kSppLimit.initial);              // samples per pixel
  int max_depth = int(kMaxDepthLimit.initial);   // maximum number of scattering events of a path
  int rr_depth = int(kRrDepthLimit.initial);     // Russian roulette from this bounce on
  uint64_t seed = uint64_t(kSeedLimit.initial);
  int sample_offset = int(kSampleOffsetLimit.initial);  // samples [sample_offset, sample_offset + spp)
  int threads = int(kThreadsLimit.initial);      // 0: all hardware threads
  IntegratorKind integrator = IntegratorKind::Path;
  SamplerKind sampler = SamplerKind::Sobol;
  PixelFilter filter = PixelFilter::Box;
  std::vector<Aov> aovs;
  int camera = -1;      // index into Scene::cameras; -1: the first one, or scene::default_camera() when there is none
  int tile_size = 16;
  // Spectral transport (hero wavelengths) even when no material is
  // dispersive (comparisons, tests); dispersive scenes always get it.
  bool spectral = false;
  // Spectral renders only: desaturate out-of-gamut pixels (negative linear
  // Rec.709 components) toward their luminance (renderer.cpp clip_to_gamut);
  // false keeps the scene-linear values, negative components included
  // (comparisons of spectral and RGB transport in expectation).
  bool clip_to_gamut = true;
  // auto: the specialised kernel for the scene's features, with the depth
  // bound of the analysis (SceneFeatures::max_useful_depth); general: the
  // general kernel and max_depth as given (comparison, debugging).
  KernelMode kernel = KernelMode::Auto;
  // The study's knobs (render/integrator.h Strategy, render/material.h MaterialOptions).
  Strategy strategy = Strategy::Mis;
  float clamp = 0.0f;         // > 0: clamp each sample's radiance (biased)
  MaterialOptions materials;
  bool adaptive = false;      // after kAdaptiveWarmup uniform samples, place samples where the error is
  double time_budget = 0.0;   // seconds; 0: none
  double target_error = 0.0;  // relative RMSE to stop at; 0: none
  // Checkpoint/resume (render/checkpoint.h): a film to continue from, which
  // holds `resume_samples` samples per pixel of this same render (its size
  // and AOVs must match), and a call after each pass with the film so far
  // (from the calling thread, like the progress callback).
  const Film* resume_film = nullptr;
  int resume_samples = 0;
  std::function<void(const Film& film, int samples_done)> on_pass;
  // No silent black: a scene with no light of any kind (no emissive
  // primitive, no punctual light, no environment) is lit by
  // render::default_environment(), a uniform white sky of radiance 1, and
  // RenderResult::default_light_used says so. false: such a scene renders
  // black.
  bool default_light = true;
  // Textures are read over each shading point's footprint: the camera's
  // pixel cone carried along the path, on each image's mip pyramid
  // (render/texture.h). false: every lookup reads level 0 (bilinear or
  // nearest, as the sampler's magFilter says), the point-sampled estimate
  // that a box-filtered reference converges to without blur.
  bool texture_filtering = true;
  // Append the channels an exact merge needs (merge_channel_names(), render/merge.h).
  bool merge_channels = false;
  // A distributed render (render/exchange.h): this process is one rank of
  // it. Rank 0 returns the image; the other ranks return no image. Uniform
  // passes only (validate() refuses adaptive).
  PassExchange* exchange = nullptr;
};

inline constexpr int kMinTargetSamples = 8;
inline constexpr int kAdaptiveWarmup = 16;

// Why a render stopped.
enum class StopReason { Samples, Time, TargetError, Interrupted };
inline constexpr EnumNames<StopReason, 4> kStopReasonNames{{{{StopReason::Samples, "samples"},
                                                             {StopReason::Time, "time"},
                                                             {StopReason::TargetError, "target-error"},
                                                             {StopReason::Interrupted, "interrupted"}}}};
inline const char* to_string(StopReason r) { return kStopReasonNames.name(r); }

struct RenderProgress {
  int samples_done = 0;   // per pixel, completed passes
  int samples_total = 0;
  double seconds = 0.0;   // since the first pass started
  uint64_t rays = 0;
  double relative_rmse = -1.0;  // the estimate after this pass (-1: not computed, no budget)
};
// Called from the calling thread between passes (never per sample).
using ProgressCallback = std::function<void(const RenderProgress&)>;

struct RenderResult {
  image::FloatImage image;
  int samples = 0;            // per pixel, actually taken (adaptive: the average, rounded down)
  uint64_t total_samples = 0; // over all pixels
  bool partial = false;       // stopped before settings.spp
  double setup_seconds = 0.0; // textures, materials, lights
  double render_seconds = 0.0;
  uint64_t rays = 0;          // closest-hit + shadow rays, summed over threads
  uint64_t closest_rays = 0;  // of which closest-hit queries (the rest are occlusion queries)
  double relative_rmse = 0.0; // estimated from the two batches (see above)
  double qmc_factor = 1.0;    // batch estimate / s^2-n estimate over the image
  double upper_relative_rmse = 0.0;  // ~97.5% upper confidence bound of relative_rmse (film.h)
  StopReason stopped = StopReason::Samples;
  SceneFeatures features;
  std::string camera_name;
  // The camera's matrices in OpenEXR's conventions (CameraModel::world_to_camera_exr, world_to_ndc_exr).
  glm::mat4 world_to_camera{1.0f}, world_to_ndc{1.0f};
  KernelId kernel = KernelId::General;  // the kernel that rendered
  int max_depth = 0;                    // the depth bound used (settings, or the analysis' when lower)
  // The scene had no light and was lit by the default sky (RenderSettings::default_light).
  bool default_light_used = false;
  int passes = 0;
  // Distributed (RenderSettings::exchange): seconds this rank spent in the
  // exchange (agreeing on passes, the reduction, waiting for slower ranks).
  double exchange_seconds = 0.0;
};

// Throws odraz::InputError for bad settings (sizes, spp, depths, camera
// index) or bad scene content found while building lights and materials
// (unknown ODRAZ lobe, unreadable environment map).
RenderResult render(const scene::Scene& scene, const geometry::Geometry& geometry, const RenderSettings& settings,
                    const ProgressCallback& progress = {}, const std::atomic<bool>* stop = nullptr);

// The odraz:* metadata of a rendered EXR (exr_attributes.cpp), the one list
// written by `odraz render` and by the library (odraz/render.h write_exr),
// for a render of `scene_path` (the file as named, or an in-memory scene's
// name) with `settings` that gave `result`; docs/output.md lists them.
image::Attributes exr_attributes(const std::string& scene_path, const RenderSettings& settings,
                                 const RenderResult& result, const std::string& settings_key = "");

// Everything the image depends on but the seed and the sample range, as
// "name=value" lines: the scene's fingerprint (computed by the caller: a
// hash of the scene's files and of the options that change it), the size
// and the settings. The checkpoint key adds the seed and the range
// (checkpoint.h), odraz merge compares it (merge.h).
std::string settings_key(const RenderSettings& settings, const std::string& scene_fingerprint);

// The scene's fingerprint for settings_key and checkpoint_key: `source_hash`
// (file_hash of the scene file, or the hash of an in-memory glTF's bytes),
// the load options that pick what is loaded (scene index, light units, the
// variant), what was loaded and the files it names (Scene::content_hash:
// geometry and textures, so an edited .bin or image changes it), the
// environment (as the caller left it: --env, --sky change it after loading)
// with its map file's bytes, and the measured-BRDF files' bytes
// (docs/robustness.md). `odraz render` and the library (odraz/render.h)
// both use it, so their EXRs merge (merge.h).
std::string scene_fingerprint(const std::string& source_hash, const scene::Scene& scene, int scene_index,
                              scene::LightUnits light_units);
// The FNV-1a hash of a file's bytes, as decimal text (of no bytes when it
// cannot be read).
std::string file_hash(const std::string& path);

// The image of a film (the channels above, the variance AOV scaled by the
// estimate's qmc_factor, spectral renders clipped to the gamut when
// settings.clip_to_gamut), and with settings.merge_channels the merge
// channels after them (merge.h). render() and odraz merge build it.
image::FloatImage film_image(const Film& film, const RenderSettings& settings, bool spectral, const ErrorEstimate& err);

// The project version (odraz:version), e.g. "0.1.0".
const char* version();

}  // namespace odraz::render
