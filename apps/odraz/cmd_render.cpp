// apps/odraz/cmd_render.cpp: `odraz render [SCENE] [-o OUT.exr] [options]`.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "cli.h"
#include "commands.h"
#include "data_dir.h"
#include "common/error.h"
#include "geometry/geometry.h"
#include "image/image_io.h"
#include "render/checkpoint.h"
#include "render/renderer.h"
#include "odraz/params.h"
#include "scene/gltf_loader.h"
#ifdef ODRAZ_WITH_MPI
#include "mpi/mpi_exchange.h"
#include "mpi/supervisor.h"
#endif

namespace odraz::cli {
namespace {

const char* kDescription =
    "Renders a glTF 2.0 scene (.gltf or .glb) to OpenEXR with a Monte Carlo path tracer.\n"
    "Prints progress and one summary line on stderr (--verbose adds the kernel and the\n"
    "effects simulated or skipped; --quiet prints errors only, not even warnings).\n";

const char* kFooter =
    "Ctrl-C (SIGINT), SIGTERM and SIGHUP stop at the end of the current pass and write what\n"
    "has accumulated, marked partial in the EXR attributes (odraz:partial=1); exit 0.\n";

// The Cornell box from odraz's data folder (data_dir.h): the same file from
// any working folder, installed or not.
std::string default_scene() { return data_file("scenes/cornell-box.gltf"); }

Spectrum parse_rgb(const std::string& opt, const std::string& text) {
  const ParamValue v = parse_param_value(text);
  if (v.numbers.size() == 1) return Spectrum(v.numbers[0]);
  if (v.numbers.size() == 3) return Spectrum(v.numbers[0], v.numbers[1], v.numbers[2]);
  throw UsageError{"--" + opt + " expects R,G,B (or one number), got '" + text + "'"};
}

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (std::filesystem::equivalent(a, b, ec)) return true;
  return std::filesystem::weakly_canonical(a, ec) == std::filesystem::weakly_canonical(b, ec);
}

// Guard: an output whose folder is missing (or that names a folder) cannot
// be written; say so before loading and rendering, not after the render time
// is spent. The same messages as image::write_exr, the same exit code (1).
void check_writable_path(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw RuntimeError(path + ": cannot write: the path names a directory, not a file");
  const fs::path dir = fs::path(path).parent_path();
  if (dir.empty()) return;
  if (!fs::exists(dir, ec)) throw RuntimeError(path + ": cannot write: no such directory '" + dir.string() + "'");
  if (!fs::is_directory(dir, ec)) throw RuntimeError(path + ": cannot write: '" + dir.string() + "' is not a directory");
}

std::string format_duration(double s) {
  char buf[32];
  if (s < 60) std::snprintf(buf, sizeof buf, "%.1fs", s);
  else std::snprintf(buf, sizeof buf, "%dm%02ds", int(s) / 60, int(s) % 60);
  return buf;
}


// An MPI session when an MPI launcher started this process with more than
// one rank (src/mpi/); without MPI support, a launch of several ranks is
// refused rather than run as that many identical renders.
std::unique_ptr<render::PassExchange> start_distributed(int& argc, char**& argv, int timeout_seconds) {
#ifdef ODRAZ_WITH_MPI
  mpi::supervise_rank("odraz render", argv);  // a rank killed by a signal: exit 1 and a message (mpi/supervisor.h)
  return mpi::start_if_launched(&argc, &argv, double(timeout_seconds));
#else
  (void)argc, (void)argv, (void)timeout_seconds;
  if (render::launched_ranks() > 1)
    throw RuntimeError("started by mpirun with " + std::to_string(render::launched_ranks()) +
                       " ranks, but this odraz was built without MPI (configure with -DODRAZ_WITH_MPI=ON)");
  return nullptr;
#endif
}

[[noreturn]] void abort_distributed(render::PassExchange& exchange, int code, const std::string& message) {
  const std::string m = "rank " + std::to_string(exchange.rank()) + ": " + message;
#ifdef ODRAZ_WITH_MPI
  static_cast<mpi::Session&>(exchange).abort(code, m);
#else
  std::fprintf(stderr, "odraz render: error: %s\n", m.c_str());
  std::_Exit(code);
#endif
}

}  // namespace

int cmd_render(int argc, char** argv) {
  namespace r = render;
  std::string scene_path, out_path, preview, camera, integrator, sampler, filter, kernel, env, sky, aov, allow_dir,
      light_units, variant;
  bool no_default_light = false;
  bool no_texture_filtering = false;
  int spp = 64, width = 512, height = 512;
  render::RenderSettings rs;
  int scene_index = -1;
  double time_budget = 0.0, target_error = 0.0, env_scale = 1.0, env_rotate = 0.0, exposure = 0.0, checkpoint_every = 0.0;
  bool adaptive = false, half = false, spectral = false, quiet = false, verbose = false, resume = false;
  auto positive = [](double x) { return x > 0.0; };

  Command c("odraz render [SCENE] [-o OUT.exr] [options]", kDescription, kFooter);
  c.positional("SCENE", &scene_path, "glTF 2.0 scene (.gltf or .glb) [default: the Cornell box, share/odraz/scenes/cornell-box.gltf]", false);
  c.text("-o,--output", &out_path, "OUT.exr", "the OpenEXR file to write", "the scene's stem + .exr, here");
  CLI::Option* spp_opt = c.setting("-s,--spp", &spp, r::kSppLimit,
                                   "samples per pixel (with --time or --target-error: the upper bound)",
                                   "64; with --time or --target-error, unlimited");
  c.number("--time", &time_budget, "SECONDS", "> 0", positive, "render until the time is spent (whole passes), seconds", "none");
  c.number("--target-error", &target_error, "E", "> 0", positive,
           "render until the estimated relative RMSE (its upper\nconfidence bound) is <= E, e.g. 0.01 (whole passes)",
           "none");
  c.flag("--adaptive", &adaptive,
         "after 16 spp everywhere, spend samples where the per-pixel\nerror is high (--spp then bounds the average)");
  CLI::Option* w_opt = c.setting("--width", &width, r::kWidthLimit, "image width in pixels",
                                 "512, or from --height and the camera's aspect ratio");
  CLI::Option* h_opt = c.setting("--height", &height, r::kHeightLimit, "image height in pixels",
                                 "from the width and the camera's aspect ratio");
  c.setting("--max-depth", &rs.max_depth, r::kMaxDepthLimit, "maximum number of bounces (0: emitters seen directly)");
  c.setting("--rr-depth", &rs.rr_depth, r::kRrDepthLimit, "Russian roulette from this bounce on");
  c.setting("-t,--threads", &rs.threads, r::kThreadsLimit, "worker threads", "0: all cores");
  int seed = int(r::kSeedLimit.initial);
  int rank_timeout = int(r::kRankTimeoutLimit.initial);
  c.setting("--seed", &seed, r::kSeedLimit, "random seed (the image depends only on seed and spp)");
  c.setting("--sample-offset", &rs.sample_offset, r::kSampleOffsetLimit,
            "render the samples K..K+spp-1 of the sequence (K even),\njobs to combine with `odraz merge`", "0");
  c.setting("--rank-timeout", &rank_timeout, r::kRankTimeoutLimit,
            "under mpirun: seconds a rank waits for the others beyond\nits own part of a pass, then ends the job (exit 1)");
  c.text("-c,--camera", &camera, "NAME|INDEX",
         "camera by name or index (none in the file: one framing\nthe scene)", "the first");
  c.integer("--scene", &scene_index, -1, 1 << 20, "which glTF scene of the file (-1: its default scene)", "-1");
  c.text("-i,--integrator", &integrator, r::kIntegratorNames.choices(), "the estimator", "path");
  c.text("--sampler", &sampler, r::kSamplerNames.choices(), "sample sequence (sobol: Owen-scrambled)", "sobol");
  c.text("--filter", &filter, r::kFilterNames.choices(), "pixel filter", "box");
  c.text("--kernel", &kernel, r::kKernelModeNames.choices(),
         "auto: the kernel specialised to the effects the scene calls\nfor, with the analysis' depth bound; general: "
         "all effects",
         "auto");
  CLI::Option* env_opt =
      c.text("--env", &env, "FILE", "equirectangular environment map (EXR or HDR), replacing\nthe scene's", "none");
  CLI::Option* env_scale_opt = c.number("--env-scale", &env_scale, "S", ">= 0", [](double x) { return x >= 0.0; },
                                        "multiplies the environment map", "1");
  CLI::Option* env_rotate_opt =
      c.number("--env-rotate", &env_rotate, "DEG", "", [](double) { return true; },
               "rotates the environment about the up axis, degrees", "0");
  CLI::Option* sky_opt = c.text("--sky", &sky, "R,G,B", "a uniform sky of this radiance instead (finite, >= 0)", "none");
  c.text("--light-units", &light_units, scene::kLightUnitNames.choices(),
         "KHR_lights_punctual intensities: photometric (candela,\nlux; 683 lm/W, as Blender reads them) or raw (W/sr, W/m^2)",
         "photometric");
  c.text("--variant", &variant, "NAME",
         "KHR_materials_variants: render the primitives with this\nvariant's materials (`odraz info` lists them)", "none");
  c.flag("--no-default-light", &no_default_light,
         "a scene with no light of any kind stays dark (default: it is\nlit by a uniform white sky of radiance 1)");
  c.flag("--no-texture-filtering", &no_texture_filtering,
         "textures read at level 0 only (default: over each point's\npixel footprint on mip pyramids, as minFilter says)");
  c.text("--aov", &aov, "LIST", "extra EXR channels, comma-separated: " + r::kAovNames.choices(","), "none");
  c.flag("--half", &half, "write half-float pixels (default float)");
  c.flag("--spectral", &spectral,
         "spectral transport (hero wavelengths) even without a\ndispersive material (dispersive scenes always get it)");
  c.text("-p,--preview", &preview, "FILE.png", "also write a tone-mapped sRGB preview", "none");
  c.number("--exposure", &exposure, "STOPS", "", [](double) { return true; }, "exposure of the preview, stops", "0");
  c.text("--allow-dir", &allow_dir, "DIRS",
         "let the scene's URIs reach files in these folders too\n(a comma-separated list)", "none");
  c.flag("-q,--quiet", &quiet, "errors only: no progress, summary or warnings");
  c.flag("-v,--verbose", &verbose, "also print the kernel, the depth bound and the effects\nsimulated or skipped");
  CLI::Option* ck_opt = c.number("--checkpoint", &checkpoint_every, "SECS", "> 0 and < 1e9",
                                 [](double x) { return x > 0.0 && x < 1e9; },
                                 "every SECS seconds (and on a stop signal) save the\naccumulated samples to "
                                 "OUT.exr.checkpoint (removed when\nthe render completes)",
                                 "none");
  c.flag("--resume", &resume,
         "continue from OUT.exr.checkpoint: the same options give\nthe image an uninterrupted render would have given");
  if (!c.parse(argc, argv, "expects at most one SCENE file")) return 0;
  if (quiet && verbose) throw UsageError{"give --quiet or --verbose, not both"};

  if (scene_path.empty()) scene_path = default_scene();
  if (out_path.empty()) out_path = std::filesystem::path(scene_path).stem().string() + ".exr";
  auto lower_ext = [](const std::string& p) {
    std::string e = std::filesystem::path(p).extension().string();
    for (char& ch : e) ch = char(std::tolower(static_cast<unsigned char>(ch)));
    return e;
  };
  if (lower_ext(out_path) != ".exr")
    throw UsageError{"the output must be an .exr file, got '" + out_path + "'"};
  if (!preview.empty() && lower_ext(preview) != ".png")
    throw UsageError{"--preview must name a .png file, got '" + preview + "'"};

  rs.time_budget = time_budget;
  rs.target_error = target_error;
  rs.adaptive = adaptive;
  const bool budget = rs.time_budget > 0.0 || rs.target_error > 0.0;
  rs.spp = budget && !c.given(spp_opt) ? int(r::kSppLimit.max) : spp;
  rs.seed = uint64_t(seed);
  rs.spectral = spectral;
  rs.merge_channels = !half;  // the merge channels are float (render/merge.h): none in a half file
  if (!integrator.empty()) {
    auto k = render::parse_integrator(integrator);
    if (!k) throw UsageError{"--integrator " + r::kIntegratorNames.refusal(integrator)};
    rs.integrator = *k;
  }
  if (!sampler.empty()) {
    auto k = render::parse_sampler(sampler);
    if (!k) throw UsageError{"--sampler " + r::kSamplerNames.refusal(sampler)};
    rs.sampler = *k;
  }
  if (!filter.empty()) {
    auto k = render::parse_filter(filter);
    if (!k) throw UsageError{"--filter " + r::kFilterNames.refusal(filter)};
    rs.filter = *k;
  }
  if (!kernel.empty()) {
    auto k = render::parse_kernel_mode(kernel);
    if (!k) throw UsageError{"--kernel " + r::kKernelModeNames.refusal(kernel)};
    rs.kernel = *k;
  }
  if (!aov.empty()) {
    const std::string* v = &aov;
    size_t pos = 0;
    while (pos <= v->size()) {
      const size_t comma = v->find(',', pos);
      const std::string name = v->substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
      auto a = render::parse_aov(name);
      if (!a) throw UsageError{"--aov takes " + r::kAovNames.choices(", ") + "; got '" + name + "'"};
      // Guard: a repeated AOV would give duplicate EXR channel names, which
      // write_exr refuses only after the whole render.
      if (std::find(rs.aovs.begin(), rs.aovs.end(), *a) != rs.aovs.end())
        throw UsageError{"--aov lists '" + name + "' twice"};
      rs.aovs.push_back(*a);
      if (comma == std::string::npos) break;
      pos = comma + 1;
    }
  }

  if (rs.sample_offset % 2 != 0)
    throw UsageError{"--sample-offset must be even (whole batch pairs of the error estimate), got " +
                     std::to_string(rs.sample_offset)};
  if ((resume || c.given(ck_opt)) && adaptive)
    throw UsageError{"--checkpoint and --resume cannot be combined with --adaptive (an adaptive render's passes "
                     "are not whole samples per pixel)"};
  const std::string checkpoint_path = out_path + ".checkpoint";

  // ---- distributed (mpirun, srun) -------------------------------------------------
  // Under an MPI launcher with more than one rank: rank 0 writes every file
  // and prints; the other ranks render their shares only (render/exchange.h).
  // A failure on any rank after MPI started ends the whole job (MPI_Abort
  // with the exit code), since the others would wait for it.
  std::unique_ptr<render::PassExchange> exchange = start_distributed(argc, argv, rank_timeout);
  rs.exchange = exchange.get();
  const bool root = !exchange || exchange->rank() == 0;
  if (!root) quiet = true, verbose = false, preview.clear();
  try {
    if (root) check_writable_path(out_path);  // (the other ranks' hosts may have no such folder)
    if (!preview.empty()) check_writable_path(preview);

    // ---- load ----------------------------------------------------------------
    const auto t0 = std::chrono::steady_clock::now();
    scene::LoadOptions lo;
    lo.scene_index = scene_index;
    lo.variant = variant;
    if (!light_units.empty()) {
      auto u = scene::parse_light_units(light_units);
      if (!u) throw UsageError{"--light-units " + scene::kLightUnitNames.refusal(light_units)};
      lo.light_units = *u;
    }
    rs.default_light = !no_default_light;
    rs.texture_filtering = !no_texture_filtering;
    if (!allow_dir.empty()) {
      const std::string* v = &allow_dir;
      size_t pos = 0;
      while (pos <= v->size()) {
        const size_t comma = v->find(',', pos);
        lo.allowed_dirs.push_back(v->substr(pos, comma == std::string::npos ? std::string::npos : comma - pos));
        if (comma == std::string::npos) break;
        pos = comma + 1;
      }
    }
    scene::Scene scene = scene::load_gltf(scene_path, lo);
    if (!quiet)
      for (const std::string& w : scene.warnings) std::fprintf(stderr, "odraz render: warning: %s\n", w.c_str());
    if (same_file(out_path, scene_path)) throw InputError(out_path + ": the output would overwrite the scene file");
    if (c.given(env_opt)) {
      if (c.given(sky_opt)) throw UsageError{"give --env or --sky, not both"};
      if (!std::filesystem::is_regular_file(env))
        throw InputError(env + ": the environment map (--env) does not exist or is not a file");
      if (same_file(out_path, env)) throw InputError(out_path + ": the output would overwrite the environment map");
      scene.environment.type = scene::Environment::Type::Map;
      scene.environment.map_path = env;
    }
    if (c.given(sky_opt)) {
      scene.environment.type = scene::Environment::Type::Uniform;
      scene.environment.radiance = parse_rgb("sky", sky);
      if (!is_valid_radiance(scene.environment.radiance)) throw UsageError{"--sky must be finite and >= 0"};
    }
    if (c.given(env_scale_opt)) scene.environment.scale = float(env_scale);
    if (c.given(env_rotate_opt)) scene.environment.rotation_deg = float(env_rotate);

    // Camera by name or index, and the image size from its aspect ratio.
    if (!camera.empty()) {
      int found = -1;
      for (size_t i = 0; i < scene.cameras.size(); ++i)
        if (scene.cameras[i].name == camera) found = int(i);
      if (found < 0) {
        char* end = nullptr;
        const long idx = std::strtol(camera.c_str(), &end, 10);
        if (end != camera.c_str() && *end == '\0' && idx >= 0 && idx < long(scene.cameras.size())) found = int(idx);
      }
      if (found < 0)
        throw InputError(scene_path + ": no camera named or numbered '" + camera + "' (the file has " +
                         std::to_string(scene.cameras.size()) + ")");
      rs.camera = found;
    }
    float aspect = 1.0f;
    if (!scene.cameras.empty()) {
      const scene::Camera& cam = scene.cameras[size_t(rs.camera < 0 ? 0 : rs.camera)];
      if (cam.type == scene::Camera::Type::Orthographic && cam.ymag > 0.0f) aspect = cam.xmag / cam.ymag;
      else if (cam.aspect && *cam.aspect > 0.0f) aspect = *cam.aspect;
    }
    const bool has_w = c.given(w_opt), has_h = c.given(h_opt);
    rs.width = width;
    rs.height = has_h ? height : std::max(1, int(std::lround(rs.width / aspect)));
    if (has_h && !has_w) rs.width = std::max(1, int(std::lround(rs.height * aspect)));
    const double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    // ---- BVH -------------------------------------------------------------------
    const geometry::Geometry geometry(scene);

    // ---- checkpoint / resume -------------------------------------------------------
    // The scene's fingerprint (renderer.h scene_fingerprint), after the
    // environment options changed the scene; it is also the
    // odraz:settingsKey attribute's (odraz merge compares it).
    const std::string fp =
        render::scene_fingerprint(render::file_hash(scene_path), scene, lo.scene_index, lo.light_units);
    const std::string checkpoint_key = render::checkpoint_key(rs, fp), settings_key = render::settings_key(rs, fp);
    std::optional<render::Checkpoint> resumed;
    if (resume && root) {  // rank 0 holds the sums (render/exchange.h)
      resumed = render::read_checkpoint(checkpoint_path, checkpoint_key);
      if (resumed->samples > rs.spp)
        throw InputError(checkpoint_path + ": cannot resume: it holds " + std::to_string(resumed->samples) +
                         " samples per pixel, more than --spp " + std::to_string(rs.spp));
      rs.resume_film = &resumed->film;
      rs.resume_samples = resumed->samples;
      if (!quiet)
        std::fprintf(stderr, "odraz render: resuming from %s at %d/%d spp\n", checkpoint_path.c_str(),
                     resumed->samples, rs.spp);
    }
    auto last_checkpoint = std::chrono::steady_clock::now();
    if (checkpoint_every > 0.0) {
      rs.on_pass = [&](const render::Film& film, int done) {
        if (done >= rs.spp) return;  // complete: the EXR follows
        const double since = std::chrono::duration<double>(std::chrono::steady_clock::now() - last_checkpoint).count();
        if (since < checkpoint_every && !StopSignals::flag()->load()) return;
        render::write_checkpoint(checkpoint_path, checkpoint_key, film, done);
        last_checkpoint = std::chrono::steady_clock::now();
      };
    }

    // ---- render ------------------------------------------------------------------
    const bool tty = ::isatty(STDERR_FILENO);
    double last_line = 0.0;
    auto progress = [&](const render::RenderProgress& p) {
      if (quiet) return;
      double frac = p.samples_total ? double(p.samples_done) / p.samples_total : 1.0;
      // With budgets: progress towards the deadline or the error (error ~ 1/sqrt(t)).
      if (rs.time_budget > 0.0) frac = std::min(1.0, p.seconds / rs.time_budget);
      if (rs.target_error > 0.0 && p.relative_rmse > 0.0)
        frac = std::max(rs.time_budget > 0.0 ? frac : 0.0, std::min(1.0, sqr(rs.target_error / p.relative_rmse)));
      const double eta = frac > 0 ? p.seconds * (1.0 - frac) / frac : 0.0;
      const double sps = p.seconds > 0 ? double(p.samples_done) * rs.width * rs.height / p.seconds : 0.0;
      // With a budget the spp bound is not the goal: show the samples and the estimate instead.
      char spp_text[64];
      if (budget && p.relative_rmse >= 0.0)
        std::snprintf(spp_text, sizeof spp_text, "%d spp, rel. RMSE %.3g", p.samples_done, p.relative_rmse);
      else
        std::snprintf(spp_text, sizeof spp_text, "%d/%d spp", p.samples_done, p.samples_total);
      if (tty) {
        const int bar = 30, filled = int(frac * bar);
        std::fprintf(stderr, "\r[%.*s%*s] %3d%%  %s  elapsed %s  eta %s  %.2f Msamples/s ", filled,
                     "##############################", bar - filled, "", int(frac * 100), spp_text,
                     format_duration(p.seconds).c_str(), format_duration(eta).c_str(), sps * 1e-6);
        std::fflush(stderr);
      } else if (p.seconds - last_line >= 5.0 || p.samples_done == p.samples_total) {
        last_line = p.seconds;
        std::fprintf(stderr, "odraz render: %s, elapsed %s, eta %s, %.2f Msamples/s\n", spp_text,
                     format_duration(p.seconds).c_str(), format_duration(eta).c_str(), sps * 1e-6);
      }
    };
    // SIGINT (Ctrl-C), SIGTERM (kill, a batch system's stop) and SIGHUP (the
    // terminal closed) all stop the render at the end of the pass. The
    // handlers stay until the files are written: a signal during the write
    // then only sets the flag instead of killing the process mid-rename.
    std::optional<StopSignals> stop_signals;
    stop_signals.emplace();
    render::RenderResult result = render::render(scene, geometry, rs, progress, StopSignals::flag());
    if (tty && !quiet) std::fputc('\n', stderr);
    if (!root) return 0;  // rank 0 writes

    // ---- write -----------------------------------------------------------------------
    const image::Attributes attrs = render::exr_attributes(scene_path, rs, result, settings_key);
    image::write_exr(out_path, result.image, attrs, half ? image::PixelType::Half : image::PixelType::Float);
    if (!preview.empty()) image::write_png_preview(preview, result.image, float(exposure));
    // A complete render needs its checkpoint no more; a partial one keeps it.
    if (!result.partial && (resume || checkpoint_every > 0.0)) {
      std::error_code ec;
      std::filesystem::remove(checkpoint_path, ec);
    }
    stop_signals.reset();

    if (!quiet) {
      const double rays_per_s = result.render_seconds > 0 ? double(result.rays) / result.render_seconds : 0.0;
      std::fprintf(stderr,
                   "odraz render: wrote %s%s%s%s: %dx%d, %d spp%s; load %.2fs, BVH %.2fs, setup %.2fs, render %.2fs; "
                   "%.2f Mrays/s; estimated relative RMSE %.3g (upper bound %.3g)%s\n",
                   out_path.c_str(), preview.empty() ? "" : " and ", preview.c_str(),
                   result.partial ? " (partial: interrupted)" : "", rs.width, rs.height, result.samples,
                   result.partial ? (" of " + std::to_string(rs.spp)).c_str() : "", load_s,
                   geometry.build_seconds(), result.setup_seconds, result.render_seconds, rays_per_s * 1e-6,
                   result.relative_rmse, result.upper_relative_rmse,
                   result.stopped == render::StopReason::Time          ? "; stopped by --time"
                   : result.stopped == render::StopReason::TargetError ? "; stopped by --target-error"
                                                                       : "");
      if (result.default_light_used)
        std::fprintf(stderr,
                     "odraz render: the scene has no light of any kind: lit by the default uniform white sky "
                     "(--no-default-light keeps it dark)\n");
      if (verbose && exchange)
        std::fprintf(stderr,
                     "odraz render: %d ranks, %d passes, %.1f MB reduced per pass, exchange %.3fs of %.2fs "
                     "(rank 0)\n",
                     exchange->ranks(), result.passes,
                     double(rs.width) * rs.height *
                         (std::any_of(rs.aovs.begin(), rs.aovs.end(), [](render::Aov a) { return a != render::Aov::Variance; })
                              ? render::Film::kStateDoublesAov
                              : render::Film::kStateDoubles) * 8.0 * 1e-6,
                     result.exchange_seconds, result.render_seconds);
      if (verbose)
        std::fprintf(stderr, "odraz render: kernel %s (--kernel %s), max depth %d%s; effects:\n%s",
                   render::to_string(result.kernel), render::to_string(rs.kernel), result.max_depth,
                   result.max_depth < rs.max_depth ? " (bounded by the scene analysis)" : "",
                   render::format_effects(result.features).c_str());
    }
    return 0;
  } catch (const UsageError& e) {
    if (!exchange) throw;
    abort_distributed(*exchange, kExitInput, e.message);
  } catch (const InputError& e) {
    if (!exchange) throw;
    abort_distributed(*exchange, kExitInput, e.what());
  } catch (const std::exception& e) {
    if (!exchange) throw;
    abort_distributed(*exchange, kExitRuntime, e.what());
  }
}

}  // namespace odraz::cli
