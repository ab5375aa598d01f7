// apps/odraz/cmd_study.cpp: `odraz study SCENE [--reference REF.exr] [--out DIR] [options]`:
// what accuracy costs in time. Renders (or reads) a high-sample reference,
// then sweeps the knobs that trade accuracy for time, each point rendered
// with several seeds and compared with the reference, and writes the
// figures to DIR/study.csv (plotted by scripts/plot_study.py).
//
// Per point, over K seeds k (m_k the render, R the reference, P pixels x 3
// channels, bar = mean over pixels and channels, Rm = bar(R)):
//   rel_rmse      sqrt(max(bar((m_k - R)^2) - mse_ref, 0)) / Rm, averaged over
//                 the seeds, with a 95% confidence interval (Student t, K-1
//                 degrees of freedom); mse_ref is the reference's own
//                 estimated squared error (render/film.h), subtracted.
//   rel_mse       bar((m_k - R)^2 / (R^2 + 0.01)), averaged over seeds
//                 (relative MSE: each pixel's error relative to its value).
//   variance      bar(s^2), s^2 the per-pixel sample variance over the seeds:
//                 the noise of one render; relative: / Rm^2.
//   bias2         max(bar((mean_k m_k - R)^2) - variance / K - mse_ref, 0): the
//                 squared error no number of seeds removes; relative: / Rm^2.
//   est_rel_rmse  the renderer's own estimate (RenderResult::relative_rmse),
//                 averaged; true / estimate is its honesty.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli.h"
#include "commands.h"
#include "data_dir.h"
#include "common/error.h"
#include "geometry/geometry.h"
#include "image/image_io.h"
#include "render/procedural.h"
#include "render/renderer.h"
#include "scene/gltf_loader.h"

namespace odraz::cli {
namespace {

namespace fs = std::filesystem;
using render::RenderSettings;

const char* kStudyDescription =
    "What accuracy costs in time: renders a reference (or reads REF.exr, which must have\n"
    "the study's size), then sweeps the knobs that trade accuracy for time, each point\n"
    "rendered with several seeds and compared with the reference, and writes DIR/study.csv,\n"
    "DIR/reference.exr (and .png) and the equal-time images DIR/equal-time-STRATEGY.png.\n"
    "Plot with\n"
    "  /usr/bin/python3 PREFIX/share/odraz/scripts/plot_study.py DIR (the path is printed)\n"
    "SCENE is a glTF file or builtin:cornell | builtin:gallery | builtin:glass |\n"
    "builtin:whiteout | builtin:furnace (scenes built in code, render/procedural.h).\n";

const char* kStudyFooter =
    "study.csv is rewritten after every point: Ctrl-C (SIGINT), SIGTERM or SIGHUP stop the\n"
    "study after the render in progress, keep the points finished (the interrupted one is\n"
    "dropped) and exit 0.\n";

scene::Scene builtin_scene(const std::string& name) {
  namespace proc = render::procedural;
  if (name == "cornell") return proc::cornell_box();
  if (name == "gallery") return proc::gallery();
  if (name == "glass") return proc::glass();
  if (name == "whiteout") return proc::whiteout();
  if (name == "furnace") {
    scene::Scene s;
    s.source_path = "<procedural furnace>";
    const int m = proc::add_material(s, proc::lambert_material(Spectrum(0.5f)));
    proc::add_mesh(s, proc::sphere(Vec3(0.0f), 1.0f, m, 48, 24));
    proc::uniform_sky(s, Spectrum(1.0f));
    s.cameras.push_back(proc::look_at({0.0f, 0.0f, 3.0f}, {0.0f, 0.0f, 0.0f}, 0.8f));
    return s;
  }
  throw UsageError{"unknown built-in scene 'builtin:" + name + "' (cornell, gallery, glass, whiteout, furnace)"};
}

std::vector<std::string> split(const std::string& v) {
  std::vector<std::string> out;
  std::stringstream ss(v);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(item);
  return out;
}

// Two-sided 95% Student t quantile for d degrees of freedom.
double t95(int d) {
  static const double t[] = {0, 12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228};
  return d <= 10 ? t[std::max(d, 1)] : 1.96 + 2.5 / d;
}

std::vector<double> rgb_of(const image::FloatImage& img) {
  std::vector<double> v;
  v.reserve(size_t(img.width) * size_t(img.height) * 3);
  const size_t nc = size_t(img.channels());
  for (size_t i = 0; i + 2 < img.pixels.size(); i += nc)
    for (size_t c = 0; c < 3; ++c) v.push_back(double(img.pixels[i + c]));
  return v;
}

double mean_of(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / double(v.size());
}

struct Point {
  std::string knob, value;
  RenderSettings rs;
  geometry::BuildQuality quality = geometry::BuildQuality::Medium;
  bool biased = false;        // a shortcut that changes the expectation
  int reference = 0;          // 0: the main reference, 1: the exact-Fresnel one
  std::string png;            // write seed 0's image as this preview
};

struct Row {
  Point p;
  int seeds = 0;
  double spp = 0, render_s = 0, render_s_ci = 0, bvh_s = 0;
  double rel_rmse = 0, rel_rmse_ci = 0, rel_mse = 0, bias2 = 0, variance = 0, est = 0;
};

}  // namespace

int cmd_study(int argc, char** argv) {
  std::string scene_arg, out_dir = "study", reference, knobs_arg;
  int W = 64, H = 64, ref_spp = 4096, K = 4, max_spp = 256, knob_spp = 16, threads = 0;
  bool quick = false;
  Command c("odraz study SCENE [--reference REF.exr] [--out DIR] [options]", kStudyDescription, kStudyFooter);
  c.positional("SCENE", &scene_arg, "a glTF file or builtin:NAME", false);
  c.text("-o,--out", &out_dir, "DIR", "output folder, created if missing", "study");
  CLI::Option* ref_opt = c.text("--reference", &reference, "REF.exr", "the reference image instead of rendering one", "none");
  CLI::Option* w_opt = c.integer("--width", &W, 1, 4096, "image width", "64; 16 with --quick");
  CLI::Option* h_opt = c.integer("--height", &H, 1, 4096, "image height", "the width");
  CLI::Option* ref_spp_opt =
      c.setting("--ref-spp", &ref_spp, render::kSppLimit, "samples per pixel of the reference", "4096; 256 with --quick");
  CLI::Option* seeds_opt = c.integer("--seeds", &K, 2, 1000, "renders per point", "4; 2 with --quick");
  CLI::Option* max_spp_opt =
      c.integer("--max-spp", &max_spp, 1, 1 << 20, "the samples sweep goes 1, 2, 4, ... N", "256; 8 with --quick");
  CLI::Option* spp_opt =
      c.integer("-s,--spp", &knob_spp, 1, 1 << 20, "samples per pixel of the other knobs' points", "16; 4 with --quick");
  CLI::Option* knobs_opt = c.text("--knobs", &knobs_arg, "LIST",
                                  "comma-separated: spp, strategy, equal-time, depth, rr,\nfresnel, microfacet, bvh, "
                                  "kernel, clamp",
                                  "all");
  c.setting("-t,--threads", &threads, render::kThreadsLimit, "worker threads", "0: all cores");
  c.flag("--quick", &quick,
         "a tiny configuration (16 x 16, reference 256 spp, 2 seeds,\nmax-spp 8, spp 4): checks that the study runs");
  if (!c.parse(argc, argv, "expects one SCENE (a glTF file or builtin:NAME)")) return 0;
  if (scene_arg.empty()) throw UsageError{"expects one SCENE (a glTF file or builtin:NAME)"};
  if (!c.given(w_opt)) W = quick ? 16 : 64;
  if (!c.given(h_opt)) H = W;
  if (!c.given(ref_spp_opt)) ref_spp = quick ? 256 : 4096;
  if (!c.given(seeds_opt)) K = quick ? 2 : 4;
  if (!c.given(max_spp_opt)) max_spp = quick ? 8 : 256;
  if (!c.given(spp_opt)) knob_spp = quick ? 4 : 16;
  const std::vector<std::string> all_knobs = {"spp", "strategy", "equal-time", "depth", "rr",
                                              "fresnel", "microfacet", "bvh", "kernel", "clamp"};
  std::vector<std::string> knobs = all_knobs;
  if (c.given(knobs_opt)) {
    knobs = split(knobs_arg);
    for (const std::string& k : knobs)
      if (std::find(all_knobs.begin(), all_knobs.end(), k) == all_knobs.end())
        throw UsageError{"--knobs: unknown knob '" + k +
                         "' (spp, strategy, equal-time, depth, rr, fresnel, microfacet, bvh, kernel, clamp)"};
  }
  auto wants = [&](const char* k) { return std::find(knobs.begin(), knobs.end(), k) != knobs.end(); };

  // ---- CSV -------------------------------------------------------------------------
  // Written whole after every point (then renamed over the last one), so a
  // stopped or killed study keeps the points it finished.
  std::vector<Row> rows;
  const std::string csv = (fs::path(out_dir) / "study.csv").string();
  std::vector<Point> points;
  auto write_csv = [&] {
    const std::string tmp = csv + ".tmp";
    {
      std::ofstream f(tmp);
      if (!f) throw RuntimeError(tmp + ": cannot write");
      f << "scene,knob,value,biased,reference,width,height,seeds,spp,render_s,render_s_ci95,bvh_s,rel_rmse,"
           "rel_rmse_ci95,rel_mse,bias2_rel,variance_rel,est_rel_rmse\n";
      char buf[512];
      for (const Row& r : rows) {
        std::snprintf(buf, sizeof buf, "%s,%s,%s,%d,%s,%d,%d,%d,%.2f,%.6g,%.3g,%.6g,%.6g,%.3g,%.6g,%.6g,%.6g,%.6g\n",
                      scene_arg.c_str(), r.p.knob.c_str(), r.p.value.c_str(), r.p.biased ? 1 : 0,
                      r.p.reference == 1 ? "exact-fresnel" : "main", W, H, r.seeds, r.spp, r.render_s, r.render_s_ci,
                      r.bvh_s, r.rel_rmse, r.rel_rmse_ci, r.rel_mse, r.bias2, r.variance, r.est);
        f << buf;
      }
      if (!f.flush()) throw RuntimeError(tmp + ": cannot write");
    }
    std::error_code rename_error;
    fs::rename(tmp, csv, rename_error);
    if (rename_error) throw RuntimeError(csv + ": cannot write: " + rename_error.message());
  };
  auto interrupted = [&] {
    write_csv();
    std::fprintf(stderr, "odraz study: interrupted: wrote %s with the %zu points finished\n", csv.c_str(),
                 rows.size());
    return kExitOk;
  };

  // ---- scene, output folder --------------------------------------------------
  scene::Scene scene = scene_arg.rfind("builtin:", 0) == 0 ? builtin_scene(scene_arg.substr(8))
                                                           : scene::load_gltf(scene_arg);
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (!fs::is_directory(out_dir)) throw RuntimeError(out_dir + ": cannot create the output folder");
  // SIGINT, SIGTERM and SIGHUP stop the render in progress at the end of its
  // pass (render()'s stop flag); the study then keeps what it has finished.
  const StopSignals stop_signals;
  std::atomic<bool>* const stop = StopSignals::flag();

  std::map<geometry::BuildQuality, std::unique_ptr<geometry::Geometry>> geos;
  auto geometry_for = [&](geometry::BuildQuality q) -> const geometry::Geometry& {
    auto& g = geos[q];
    if (!g) g = std::make_unique<geometry::Geometry>(scene, q);
    return *g;
  };
  const geometry::Geometry& geo = geometry_for(geometry::BuildQuality::Medium);

  RenderSettings base;
  base.width = W;
  base.height = H;
  base.threads = threads;
  base.spp = knob_spp;

  // ---- references --------------------------------------------------------------
  struct Reference {
    std::vector<double> rgb;
    double mean = 0.0, mse = 0.0;
  };
  auto render_reference = [&](const RenderSettings& rs, const std::string& path, const char* what) {
    std::fprintf(stderr, "odraz study: rendering the %s reference, %dx%d at %d spp...\n", what, W, H, rs.spp);
    const render::RenderResult r = render::render(scene, geo, rs, {}, stop);
    if (r.partial) return std::optional<Reference>();  // interrupted: no reference, no points
    image::Attributes attrs;
    attrs["odraz:spp"] = r.samples;
    attrs["odraz:relativeRmseEstimate"] = float(r.relative_rmse);
    image::write_exr(path, r.image, attrs, image::PixelType::Float);
    Reference ref;
    ref.rgb = rgb_of(r.image);
    ref.mean = mean_of(ref.rgb);
    ref.mse = sqr(r.relative_rmse * ref.mean);
    std::fprintf(stderr, "odraz study: reference %s: %.1fs, estimated relative RMSE %.2g\n", path.c_str(),
                 r.render_seconds, r.relative_rmse);
    return std::optional<Reference>(ref);
  };
  RenderSettings ref_rs = base;
  ref_rs.spp = ref_spp;
  ref_rs.seed = 9001;
  Reference ref;
  if (c.given(ref_opt)) {
    const std::string* path = &reference;
    image::Attributes attrs;
    const image::FloatImage img = image::read_image(*path, &attrs);
    if (img.width != W || img.height != H || img.channels() < 3)
      throw InputError(*path + ": the reference is " + std::to_string(img.width) + "x" + std::to_string(img.height) +
                       ", the study renders " + std::to_string(W) + "x" + std::to_string(H) + " (RGB)");
    ref.rgb = rgb_of(img);
    ref.mean = mean_of(ref.rgb);
    auto it = attrs.find("odraz:relativeRmseEstimate");
    if (it != attrs.end())
      if (const float* e = std::get_if<float>(&it->second)) ref.mse = sqr(double(*e) * ref.mean);
  } else {
    const auto r = render_reference(ref_rs, (fs::path(out_dir) / "reference.exr").string(), "main");
    if (!r) return interrupted();
    ref = *r;
  }
  if (!(ref.mean > 0.0)) throw InputError(scene_arg + ": the reference image is black; nothing to measure");
  {
    image::FloatImage img;
    img.width = W;
    img.height = H;
    img.channel_names = {"R", "G", "B"};
    for (double v : ref.rgb) img.pixels.push_back(float(v));
    image::write_png_preview((fs::path(out_dir) / "reference.png").string(), img);
  }
  Reference ref_exact;
  if (wants("fresnel")) {
    RenderSettings rs = ref_rs;
    rs.spp = std::max(1, ref_spp / 2);
    rs.materials.exact_fresnel = true;
    const auto r = render_reference(rs, (fs::path(out_dir) / "reference-exact-fresnel.exr").string(), "exact-Fresnel");
    if (!r) return interrupted();
    ref_exact = *r;
  }

  // ---- the points ----------------------------------------------------------------
  auto add = [&](const char* knob, std::string value, const std::function<void(Point&)>& f) {
    Point p;
    p.knob = knob;
    p.value = std::move(value);
    p.rs = base;
    f(p);
    points.push_back(p);
  };
  if (wants("spp"))
    for (int n = 1; n <= max_spp; n *= 2) add("spp", "mis", [&](Point& p) { p.rs.spp = n; });
  const render::Strategy strategies[] = {render::Strategy::Uniform, render::Strategy::Cosine, render::Strategy::Bsdf,
                                         render::Strategy::Light, render::Strategy::Mis};
  if (wants("strategy"))
    for (render::Strategy s : strategies)
      for (int n : {std::max(1, knob_spp / 4), knob_spp, knob_spp * 4})
        add("strategy", render::to_string(s), [&](Point& p) {
          p.rs.spp = n;
          p.rs.strategy = s;
        });
  if (wants("depth"))
    for (int d : {1, 2, 4, 8, 64})
      add("depth", std::to_string(d), [&](Point& p) {
        p.rs.max_depth = d;
        p.biased = d < 64;
      });
  if (wants("rr"))
    for (int d : {1, 2, 5, 10}) add("rr", std::to_string(d), [&](Point& p) { p.rs.rr_depth = d; });
  if (wants("fresnel"))
    for (bool exact : {false, true})
      add("fresnel", exact ? "exact" : "schlick", [&](Point& p) {
        p.rs.materials.exact_fresnel = exact;
        p.reference = 1;
        p.biased = !exact;
      });
  if (wants("microfacet"))
    for (auto m : {MicrofacetSampling::VisibleNormals, MicrofacetSampling::FullDistribution})
      add("microfacet", m == MicrofacetSampling::VisibleNormals ? "visible" : "full",
          [&](Point& p) { p.rs.materials.sampling = m; });
  if (wants("bvh"))
    for (auto q : {geometry::BuildQuality::Low, geometry::BuildQuality::Medium, geometry::BuildQuality::High})
      add("bvh", q == geometry::BuildQuality::Low ? "low" : q == geometry::BuildQuality::Medium ? "medium" : "high",
          [&](Point& p) { p.quality = q; });
  if (wants("kernel"))
    for (auto k : {render::KernelMode::Auto, render::KernelMode::General})
      add("kernel", k == render::KernelMode::Auto ? "specialised" : "general", [&](Point& p) { p.rs.kernel = k; });
  if (wants("clamp"))
    for (double f : {20.0, 5.0, 1.0}) {
      char label[32];
      std::snprintf(label, sizeof label, "%gx mean", f);
      add("clamp", label, [&](Point& p) {
        p.rs.clamp = float(f * ref.mean);
        p.biased = true;
      });
    }

  // ---- run -----------------------------------------------------------------------
  // Renders one point; false when a stop signal interrupted it (the point is
  // dropped: its renders are partial).
  auto run_point = [&](const Point& p) -> bool {
    const Reference& R = p.reference == 1 ? ref_exact : ref;
    const geometry::Geometry& g = geometry_for(p.quality);
    const size_t n = R.rgb.size();
    std::vector<double> sum(n, 0.0), sum2(n, 0.0);
    std::vector<double> rel, times;
    Row row;
    row.p = p;
    row.seeds = K;
    for (int k = 0; k < K; ++k) {
      RenderSettings rs = p.rs;
      rs.seed = uint64_t(100 + k);
      const render::RenderResult r = render::render(scene, g, rs, {}, stop);
      if (r.partial && r.stopped == render::StopReason::Interrupted) return false;
      const std::vector<double> m = rgb_of(r.image);
      double se = 0.0, rse = 0.0;
      for (size_t i = 0; i < n; ++i) {
        const double d = m[i] - R.rgb[i];
        se += d * d;
        rse += d * d / (R.rgb[i] * R.rgb[i] + 0.01);
        sum[i] += m[i];
        sum2[i] += m[i] * m[i];
      }
      rel.push_back(std::sqrt(std::max(se / double(n) - R.mse, 0.0)) / R.mean);
      times.push_back(r.render_seconds);
      row.rel_mse += rse / double(n) / K;
      row.est += r.relative_rmse / K;
      row.spp += double(r.samples) / K;
      if (k == 0 && !p.png.empty()) image::write_png_preview((fs::path(out_dir) / p.png).string(), r.image);
    }
    double var = 0.0, bias = 0.0;
    for (size_t i = 0; i < n; ++i) {
      const double mk = sum[i] / K;
      var += std::max(sum2[i] - K * mk * mk, 0.0) / (K - 1);
      bias += sqr(mk - R.rgb[i]);
    }
    var /= double(n);
    bias = std::max(bias / double(n) - var / K - R.mse, 0.0);
    row.variance = var / sqr(R.mean);
    row.bias2 = bias / sqr(R.mean);
    auto mean_ci = [&](const std::vector<double>& v, double* ci) {
      const double m = mean_of(v);
      double s2 = 0.0;
      for (double x : v) s2 += sqr(x - m);
      *ci = t95(int(v.size()) - 1) * std::sqrt(s2 / double(v.size() - 1) / double(v.size()));
      return m;
    };
    row.rel_rmse = mean_ci(rel, &row.rel_rmse_ci);
    row.render_s = mean_ci(times, &row.render_s_ci);
    row.bvh_s = g.build_seconds();
    std::printf("%-10s %-10s %7.1f spp  %8.3fs  rel. RMSE %.4g +- %.2g  bias^2 %.3g  var %.3g  (estimate %.4g)\n",
                p.knob.c_str(), p.value.c_str(), row.spp, row.render_s, row.rel_rmse, row.rel_rmse_ci, row.bias2,
                row.variance, row.est);
    std::fflush(stdout);
    rows.push_back(row);
    write_csv();
    return true;
  };
  for (const Point& p : points)
    if (!run_point(p)) return interrupted();

  // Equal time: every strategy gets the time MIS takes at knob_spp.
  if (wants("equal-time")) {
    double budget = 0.0;
    {
      RenderSettings rs = base;
      rs.seed = 100;
      const render::RenderResult r = render::render(scene, geo, rs, {}, stop);
      if (r.partial) return interrupted();
      budget = std::max(r.render_seconds, 0.05);
    }
    for (render::Strategy s : strategies) {
      Point p;
      p.knob = "equal-time";
      p.value = render::to_string(s);
      p.rs = base;
      p.rs.spp = 1 << 24;
      p.rs.strategy = s;
      p.rs.time_budget = budget;
      p.png = std::string("equal-time-") + render::to_string(s) + ".png";
      if (!run_point(p)) return interrupted();
    }
  }

  write_csv();
  std::fprintf(stderr, "odraz study: wrote %s (%zu points); plot with /usr/bin/python3 %s %s\n", csv.c_str(),
               rows.size(), data_file("scripts/plot_study.py").c_str(), out_dir.c_str());
  return 0;
}

}  // namespace odraz::cli
