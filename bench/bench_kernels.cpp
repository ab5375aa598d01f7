// bench/bench_kernels.cpp: the specialised kernel's render time against the
// general kernel's, at equal samples, per scene; a plain main() program.
//
//   build/release/bench/bench_kernels [--width N] [--height N] [--spp N] [--threads N] [--repeats N]
//                                     [--procedural] [--only SUBSTRING]
//
// Scenes: every scenes/*.gltf of the repository, plus a procedural stand-in
// for the whiteout scene (all-Lambert snow under a uniform sky) when
// scenes/whiteout*.gltf does not exist; --procedural adds the test scenes of
// the other specialised kernels (render/procedural.h). For each scene the
// two kernels render the same settings (Sobol, box filter, max depth 64, RR
// from 5) in alternation, general first, --repeats times each (5); reported:
// the median render time (render loop only) of each, and the ratio of the
// medians, general / specialised (> 1: the specialised kernel is faster).
// The median CPU time of the process per render gives a second ratio, less
// sensitive to other jobs on a shared machine.
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "bench_util.h"
#include "common/error.h"
#include "geometry/geometry.h"
#include "render/procedural.h"
#include "render/renderer.h"
#include "scene/gltf_loader.h"

namespace {

using odraz::bench::kSourceDir;
using odraz::bench::median;
using odraz::bench::process_cpu_seconds;

using namespace odraz;

struct Options {
  int width = 192, height = 192, spp = 16, threads = 2, repeats = 5;
  bool procedural = false;
  std::string only;  // --only: scenes whose name contains it
};

[[noreturn]] void usage(const char* msg) {
  std::fprintf(stderr,
               "bench_kernels: %s\nusage: bench_kernels [--width N] [--height N] [--spp N] [--threads N] "
               "[--repeats N] [--procedural] [--only SUBSTRING]\n",
               msg);
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto fail = [](const std::string& m) { usage(m.c_str()); };
    auto integer = [&]() { return bench::integer_flag(argc, argv, &i, 1, 1 << 20, fail); };
    if (a == "--width") o.width = integer();
    else if (a == "--height") o.height = integer();
    else if (a == "--spp") o.spp = integer();
    else if (a == "--threads") o.threads = integer();
    else if (a == "--repeats") o.repeats = integer();
    else if (a == "--procedural") o.procedural = true;
    else if (a == "--only") o.only = bench::string_flag(argc, argv, &i, fail);
    else usage(a == "--help" || a == "-h" ? "help" : ("unknown option " + a).c_str());
  }
  return o;
}

struct Named {
  std::string name;
  scene::Scene scene;
};

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parse(argc, argv);
  try {
    namespace fs = std::filesystem;
    namespace proc = render::procedural;
    std::vector<Named> scenes;
    std::vector<fs::path> files;
    bool whiteout = false;
    for (const auto& e : fs::directory_iterator(fs::path(kSourceDir) / "scenes"))
      if (e.path().extension() == ".gltf") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files) {
      scene::LoadOptions lo;
      lo.allowed_dirs.push_back(kSourceDir + "/../shared/assets");
      try {
        scenes.push_back({"scenes/" + f.filename().string(), scene::load_gltf(f.string(), lo)});
      } catch (const InputError& e) {
        std::printf("skipped %s: %s\n", f.filename().c_str(), e.what());
        continue;
      }
      whiteout = whiteout || f.filename().string().rfind("whiteout", 0) == 0;
    }
    if (!whiteout) scenes.push_back({"whiteout stand-in (procedural)", proc::whiteout_standin()});
    if (opt.procedural) {
      scenes.push_back({"convex sphere under sky (procedural)", proc::convex_sphere_under_sky()});
      scenes.push_back({"cornell box, point light (procedural)", proc::cornell_point_light()});
      scenes.push_back({"convex sphere, sky and bulb (procedural)", proc::convex_sphere_sky_and_bulb()});
      scenes.push_back({"glossy under sky (procedural)", proc::glossy_under_sky()});
      scenes.push_back({"cornell mirror + glossy (procedural)", proc::cornell_mirror_glossy()});
      scenes.push_back({"cornell clear glass (procedural)", proc::cornell_clear_glass()});
      scenes.push_back({"cornell glass (procedural)", proc::cornell_glass()});
      scenes.push_back({"cornell see-through block (procedural)", proc::cornell_alpha()});
    }
    std::printf("settings: %dx%d, %d spp, %d threads, sobol, box filter, max depth 64, rr depth 5, %d alternating "
                "runs per kernel (median)\n\n",
                opt.width, opt.height, opt.spp, opt.threads, opt.repeats);
    std::printf("| scene | kernel | general (s) | specialised (s) | ratio (wall) | ratio (CPU) |\n");
    std::printf("| --- | --- | --- | --- | --- | --- |\n");
    for (const Named& n : scenes) {
      if (!opt.only.empty() && n.name.find(opt.only) == std::string::npos) continue;
      const geometry::Geometry geo(n.scene);
      render::RenderSettings rs;
      rs.width = opt.width;
      rs.height = opt.height;
      rs.spp = opt.spp;
      rs.threads = opt.threads;
      std::vector<double> wall[2], cpu[2];
      render::KernelId kernel = render::KernelId::General;
      {  // warm-up (TBB, caches, the albedo table)
        rs.kernel = render::KernelMode::Auto;
        render::RenderSettings w = rs;
        w.spp = 1;
        (void)render::render(n.scene, geo, w);
      }
      for (int k = 0; k < opt.repeats; ++k) {
        for (int m = 0; m < 2; ++m) {
          rs.kernel = m == 0 ? render::KernelMode::General : render::KernelMode::Auto;
          const double c0 = process_cpu_seconds();
          const render::RenderResult r = render::render(n.scene, geo, rs);
          cpu[m].push_back(process_cpu_seconds() - c0);
          wall[m].push_back(r.render_seconds);
          if (m == 1) kernel = r.kernel;
        }
      }
      const double g = median(wall[0]), s = median(wall[1]);
      std::printf("| %s | %s | %.3f | %.3f | %.2f | %.2f |\n", n.name.c_str(), render::to_string(kernel), g, s,
                  s > 0.0 ? g / s : 0.0, median(cpu[1]) > 0.0 ? median(cpu[0]) / median(cpu[1]) : 0.0);
      std::fflush(stdout);
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_kernels: %s\n", e.what());
    return 1;
  }
}
