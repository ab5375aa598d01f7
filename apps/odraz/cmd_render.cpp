// apps/odraz/cmd_render.cpp: `odraz render [SCENE] [-o OUT.exr] [options]`.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>

#include "args.h"
#include "commands.h"
#include "data_dir.h"
#include "common/error.h"
#include "geometry/geometry.h"
#include "image/image_io.h"
#include "render/checkpoint.h"
#include "render/renderer.h"
#include "odraz/params.h"
#include "scene/gltf_loader.h"

namespace odraz::cli {
namespace {

const char* kHelp =
    "usage: odraz render [SCENE] [-o OUT.exr] [options]\n"
    "\n"
    "Renders a glTF 2.0 scene (.gltf or .glb) to OpenEXR with a Monte Carlo path tracer.\n"
    "SCENE defaults to the Cornell box (share/odraz/scenes/cornell-box.gltf); OUT to the scene's stem + .exr in the\n"
    "current folder.\n"
    "\n"
    "  --spp N              samples per pixel (default 64; with --time or --target-error\n"
    "                       the upper bound, unlimited unless given)\n"
    "  --time SECONDS       render until the time is spent (whole passes)\n"
    "  --target-error E     render until the estimated relative RMSE is <= E (e.g. 0.01;\n"
    "                       its upper confidence bound, whole passes)\n"
    "  --adaptive           after 16 spp everywhere, spend samples where the per-pixel\n"
    "                       error is high (--spp then bounds the average)\n"
    "  --width W, --height H  image size (default: the camera's aspect ratio at 512 wide)\n"
    "  --max-depth D        maximum number of bounces (default 64)\n"
    "  --rr-depth D         Russian roulette from this bounce on (default 5)\n"
    "  --threads T          worker threads (default: all cores)\n"
    "  --seed S             random seed (the image depends only on seed and spp)\n"
    "  --camera C           camera name or index (default: the first; none in the file: one\n"
    "                       framing the scene)\n"
    "  --scene N            which glTF scene of the file (default: its default scene)\n"
    "  --integrator I       path | direct | albedo | normal | depth (default path)\n"
    "  --sampler S          sobol (Owen-scrambled, default) | independent\n"
    "  --filter F           box (default) | gaussian\n"
    "  --kernel K           auto (default: the kernel specialised to the effects the scene\n"
    "                       calls for, with the analysis' depth bound) | general (all effects)\n"
    "  --env FILE           equirectangular environment map (EXR or HDR), replacing the scene's\n"
    "  --env-scale S        multiplies the environment map (default 1)\n"
    "  --env-rotate DEG     rotates the environment about the up axis (default 0)\n"
    "  --sky R,G,B          a uniform sky of this radiance instead\n"
    "  --aov LIST           extra EXR channels, comma-separated: albedo,normal,depth,variance\n"
    "  --half               write half-float pixels (default float)\n"
    "  --spectral           spectral transport (hero wavelengths) even without a dispersive\n"
    "                       material (dispersive scenes always get it)\n"
    "  --preview FILE.png   also write a tone-mapped sRGB preview\n"
    "  --exposure STOPS     exposure of the preview (default 0)\n"
    "  --allow-dir DIRS     let the scene's URIs reach files in these folders too\n"
    "                       (a comma-separated list)\n"
    "  --quiet              no progress and no summary\n"
    "  --checkpoint SECS    every SECS seconds (and on Ctrl-C) save the accumulated samples\n"
    "                       to OUT.exr.checkpoint (removed when the render completes)\n"
    "  --resume             continue from OUT.exr.checkpoint: the same options give the\n"
    "                       image an uninterrupted render would have given\n"
    "\n"
    "Ctrl-C stops at the end of the current pass and writes what has accumulated, marked\n"
    "partial in the EXR attributes. Exit codes: 0 success, 1 runtime failure, 2 bad input.\n";

std::atomic<bool> g_stop{false};
extern "C" void on_sigint(int) { g_stop.store(true); }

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

}  // namespace

int cmd_render(int argc, char** argv) {
  Args args(argc, argv, 2, {"help", "quiet", "half", "spectral", "adaptive", "resume"});
  if (args.flag("help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  args.expect_only({"output", "spp", "width", "height", "max-depth", "rr-depth", "threads", "seed", "camera",
                    "scene", "integrator", "sampler", "filter", "kernel", "env", "env-scale", "env-rotate", "sky", "aov",
                    "preview", "exposure", "allow-dir", "time", "target-error", "checkpoint"});
  if (args.positional().size() > 1) throw UsageError{"expects at most one SCENE file"};
  const std::string scene_path = args.positional().empty() ? default_scene() : args.positional()[0];
  const std::string out_path =
      args.get_string("output", std::filesystem::path(scene_path).stem().string() + ".exr");
  const std::string preview = args.get_string("preview", "");
  const bool quiet = args.flag("quiet");
  auto lower_ext = [](const std::string& p) {
    std::string e = std::filesystem::path(p).extension().string();
    for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
    return e;
  };
  if (lower_ext(out_path) != ".exr")
    throw UsageError{"the output must be an .exr file, got '" + out_path + "'"};
  if (!preview.empty() && lower_ext(preview) != ".png")
    throw UsageError{"--preview must name a .png file, got '" + preview + "'"};

  render::RenderSettings rs;
  if (args.value("time")) {
    rs.time_budget = args.get_double("time", 0.0);
    if (!(rs.time_budget > 0.0) || !std::isfinite(rs.time_budget)) throw UsageError{"--time must be > 0 seconds"};
  }
  if (args.value("target-error")) {
    rs.target_error = args.get_double("target-error", 0.0);
    if (!(rs.target_error > 0.0) || !std::isfinite(rs.target_error))
      throw UsageError{"--target-error must be a relative RMSE > 0 (e.g. 0.01)"};
  }
  rs.adaptive = args.flag("adaptive");
  const bool budget = rs.time_budget > 0.0 || rs.target_error > 0.0;
  rs.spp = args.get_int("spp", budget ? (1 << 24) : 64, 1, 1 << 24);
  rs.max_depth = args.get_int("max-depth", 64, 1, 100000);
  rs.rr_depth = args.get_int("rr-depth", 5, 0, 100000);
  rs.threads = args.get_int("threads", 0, 0, 4096);
  rs.seed = uint64_t(args.get_int("seed", 0, 0, 2147483647));
  rs.spectral = args.flag("spectral");
  if (auto v = args.value("integrator")) {
    auto k = render::parse_integrator(*v);
    if (!k) throw UsageError{"--integrator must be path, direct, albedo, normal or depth, got '" + *v + "'"};
    rs.integrator = *k;
  }
  if (auto v = args.value("sampler")) {
    auto k = render::parse_sampler(*v);
    if (!k) throw UsageError{"--sampler must be sobol or independent, got '" + *v + "'"};
    rs.sampler = *k;
  }
  if (auto v = args.value("filter")) {
    auto k = render::parse_filter(*v);
    if (!k) throw UsageError{"--filter must be box or gaussian, got '" + *v + "'"};
    rs.filter = *k;
  }
  if (auto v = args.value("kernel")) {
    auto k = render::parse_kernel_mode(*v);
    if (!k) throw UsageError{"--kernel must be auto or general, got '" + *v + "'"};
    rs.kernel = *k;
  }
  if (auto v = args.value("aov")) {
    size_t pos = 0;
    while (pos <= v->size()) {
      const size_t comma = v->find(',', pos);
      const std::string name = v->substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
      auto a = render::parse_aov(name);
      if (!a) throw UsageError{"--aov takes albedo, normal, depth, variance; got '" + name + "'"};
      // Guard: a repeated AOV would give duplicate EXR channel names, which
      // write_exr refuses only after the whole render.
      if (std::find(rs.aovs.begin(), rs.aovs.end(), *a) != rs.aovs.end())
        throw UsageError{"--aov lists '" + name + "' twice"};
      rs.aovs.push_back(*a);
      if (comma == std::string::npos) break;
      pos = comma + 1;
    }
  }

  const bool resume = args.flag("resume");
  const double checkpoint_every = args.get_double("checkpoint", 0.0);
  if (args.value("checkpoint") && !(checkpoint_every > 0.0 && checkpoint_every < 1e9))
    throw UsageError{"--checkpoint must be a number of seconds > 0, got '" + *args.value("checkpoint") + "'"};
  if ((resume || checkpoint_every > 0.0) && args.flag("adaptive"))
    throw UsageError{"--checkpoint and --resume cannot be combined with --adaptive (an adaptive render's passes "
                     "are not whole samples per pixel)"};
  const std::string checkpoint_path = out_path + ".checkpoint";

  check_writable_path(out_path);
  if (!preview.empty()) check_writable_path(preview);

  // ---- load ----------------------------------------------------------------
  const auto t0 = std::chrono::steady_clock::now();
  scene::LoadOptions lo;
  lo.scene_index = args.get_int("scene", -1, -1, 1 << 20);
  if (auto v = args.value("allow-dir")) {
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
  if (auto env = args.value("env")) {
    if (args.value("sky")) throw UsageError{"give --env or --sky, not both"};
    if (!std::filesystem::is_regular_file(*env))
      throw InputError(*env + ": the environment map (--env) does not exist or is not a file");
    if (same_file(out_path, *env)) throw InputError(out_path + ": the output would overwrite the environment map");
    scene.environment.type = scene::Environment::Type::Map;
    scene.environment.map_path = *env;
  }
  if (auto sky = args.value("sky")) {
    scene.environment.type = scene::Environment::Type::Uniform;
    scene.environment.radiance = parse_rgb("sky", *sky);
    if (!is_valid_radiance(scene.environment.radiance)) throw UsageError{"--sky must be finite and >= 0"};
  }
  if (args.value("env-scale")) {
    scene.environment.scale = float(args.get_double("env-scale", 1.0));
    if (scene.environment.scale < 0.0f) throw UsageError{"--env-scale must be >= 0"};
  }
  if (args.value("env-rotate")) scene.environment.rotation_deg = float(args.get_double("env-rotate", 0.0));

  // Camera by name or index, and the image size from its aspect ratio.
  if (auto c = args.value("camera")) {
    int found = -1;
    for (size_t i = 0; i < scene.cameras.size(); ++i)
      if (scene.cameras[i].name == *c) found = int(i);
    if (found < 0) {
      char* end = nullptr;
      const long idx = std::strtol(c->c_str(), &end, 10);
      if (end != c->c_str() && *end == '\0' && idx >= 0 && idx < long(scene.cameras.size())) found = int(idx);
    }
    if (found < 0)
      throw InputError(scene_path + ": no camera named or numbered '" + *c + "' (the file has " +
                       std::to_string(scene.cameras.size()) + ")");
    rs.camera = found;
  }
  float aspect = 1.0f;
  if (!scene.cameras.empty()) {
    const scene::Camera& cam = scene.cameras[size_t(rs.camera < 0 ? 0 : rs.camera)];
    if (cam.type == scene::Camera::Type::Orthographic && cam.ymag > 0.0f) aspect = cam.xmag / cam.ymag;
    else if (cam.aspect && *cam.aspect > 0.0f) aspect = *cam.aspect;
  }
  const bool has_w = args.value("width").has_value(), has_h = args.value("height").has_value();
  rs.width = args.get_int("width", 512, 1, 65536);
  rs.height = args.get_int("height", std::max(1, int(std::lround(rs.width / aspect))), 1, 65536);
  if (has_h && !has_w) rs.width = std::max(1, int(std::lround(rs.height * aspect)));
  const double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // ---- BVH -------------------------------------------------------------------
  const geometry::Geometry geometry(scene);

  // ---- checkpoint / resume -------------------------------------------------------
  // The scene's fingerprint: hashes of the scene file's bytes, of what was
  // loaded from it and the files it names (Scene::content_hash: geometry and
  // textures, so an edited .bin or image changes it), of the environment
  // map's and measured-BRDF files' bytes, and the options that change the
  // scene after loading (docs/robustness.md).
  std::optional<render::Checkpoint> resumed;
  std::string checkpoint_key;
  if (resume || checkpoint_every > 0.0) {
    auto file_hash = [](const std::string& path) {
      std::ifstream f(path, std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
      return std::to_string(fnv1a(bytes.data(), bytes.size()));
    };
    std::string fp = file_hash(scene_path) + " scene " + std::to_string(lo.scene_index) + " content " +
                     std::to_string(scene.content_hash());
    const scene::Environment& e = scene.environment;
    fp += " env " + std::to_string(int(e.type)) + " " + e.map_path + " " + std::to_string(e.scale) + " " +
          std::to_string(e.rotation_deg) + " " + std::to_string(e.radiance.x) + "," + std::to_string(e.radiance.y) +
          "," + std::to_string(e.radiance.z);
    if (e.type == scene::Environment::Type::Map) fp += " map " + file_hash(e.map_path);
    for (const scene::Material& m : scene.materials) {
      const auto it = m.lobe_params.find("file");
      if (m.lobe == "measured" && it != m.lobe_params.end()) fp += " measured " + file_hash(it->second.text);
    }
    checkpoint_key = render::checkpoint_key(rs, fp);
  }
  if (resume) {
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
      if (since < checkpoint_every && !g_stop.load()) return;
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
  g_stop.store(false);
  auto old_handler = std::signal(SIGINT, on_sigint);
  // The handler stays until the files are written: a Ctrl-C during the write
  // then only sets the flag instead of killing the process mid-rename.
  render::RenderResult result = render::render(scene, geometry, rs, progress, &g_stop);
  if (tty && !quiet) std::fputc('\n', stderr);

  // ---- write -----------------------------------------------------------------------
  const image::Attributes attrs = render::exr_attributes(scene_path, rs, result);
  image::write_exr(out_path, result.image, attrs, args.flag("half") ? image::PixelType::Half : image::PixelType::Float);
  if (!preview.empty()) image::write_png_preview(preview, result.image, float(args.get_double("exposure", 0.0)));
  // A complete render needs its checkpoint no more; a partial one keeps it.
  if (!result.partial && (resume || checkpoint_every > 0.0)) {
    std::error_code ec;
    std::filesystem::remove(checkpoint_path, ec);
  }
  std::signal(SIGINT, old_handler);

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
    std::fprintf(stderr, "odraz render: kernel %s (--kernel %s), max depth %d%s; effects:\n%s",
                 render::to_string(result.kernel), render::to_string(rs.kernel), result.max_depth,
                 result.max_depth < rs.max_depth ? " (bounded by the scene analysis)" : "",
                 render::format_effects(result.features).c_str());
  }
  return 0;
}

}  // namespace odraz::cli
