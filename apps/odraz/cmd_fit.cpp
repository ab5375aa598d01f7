// apps/odraz/cmd_fit.cpp:
//   odraz fit DATA --model M [--lobes N] [--starts K] [--iterations N] [--snippet FILE]
//   odraz fit --study OUT_DIR [--assets DIR] [--renders a,b,...] [--limit N]
// Fits analytic models to measured BRDF data (src/fit, Ceres) and prints
// the parameters, Ngan et al.'s error and a material snippet; --study fits
// every model to every material of the shared neural-BRDF assets and renders
// spheres of a few (docs/fitting.md).
#include <cstdlib>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cli.h"
#include "commands.h"
#include "common/error.h"
#include "fit/fit.h"
#include "fit/nbrdf.h"
#include "geometry/geometry.h"
#include "image/image_io.h"
#include "odraz/io/merl.h"
#include "render/procedural.h"
#include "render/renderer.h"

namespace odraz::cli {
namespace {

namespace fs = std::filesystem;

const char* kDescription =
    "Fits an analytic BRDF model to measured isotropic data by non-linear least squares\n"
    "(Ceres), minimising the cosine-weighted error of Ngan, Durand & Matusik (2005) over\n"
    "theta_i, theta_o <= 80 degrees, from several starting points, with bounds that keep\n"
    "the model energy conserving. Prints the parameters, the error E and an\n"
    "ODRAZ_materials_bsdf snippet for a scene file (docs/fitting.md).\n"
    "--study OUT fits every model to every material of ASSETS/brdf/*_nbrdf_weights.json and\n"
    "writes OUT/fit_study.csv and sphere renders OUT/renders/*.png of the --renders materials\n"
    "(reference = the network tabulated as a measured lobe, and each fit). Data derived from\n"
    "MERL: research use only.\n";

const char* kModels = "ward|phong|lafortune|cook-torrance|torrance-sparrow|all";

// The options of both forms.
struct FitArgs {
  std::string data, model, stride, snippet, study, assets, renders = "gold-metallic-paint,blue-acrylic,red-fabric,chrome-steel";
  int lobes = 1, starts = 4, iterations = 100, limit = 1000000;
};

struct Data {
  std::string label;
  std::vector<fit::Sample> samples;
};

fit::SampleGrid parse_stride(const std::string& s) {
  fit::SampleGrid g;
  int h = 0, d = 0, p = 0;
  char tail = 0;
  if (std::sscanf(s.c_str(), "%d,%d,%d%c", &h, &d, &p, &tail) != 3 || h < 1 || d < 1 || p < 1 || h > 90 ||
      d > 90 || p > 180)
    throw UsageError{"--stride expects H,D,P (positive integers), got '" + s + "'"};
  g.stride_theta_h = h;
  g.stride_theta_d = d;
  g.stride_phi_d = p;
  return g;
}

Data load_data(const std::string& spec, const fit::SampleGrid& grid) {
  Data d;
  d.label = spec;
  if (spec.rfind("nbrdf:", 0) == 0) {
    const std::string rest = spec.substr(6);
    const size_t hash = rest.find('#');
    if (hash == std::string::npos || hash + 1 >= rest.size())
      throw UsageError{"nbrdf data is nbrdf:WEIGHTS.json#MATERIAL, got '" + spec + "'"};
    const fit::NeuralBrdf n = fit::NeuralBrdf::load(rest.substr(0, hash), rest.substr(hash + 1));
    d.samples = fit::sample_grid([&](Vec3 wo, Vec3 wi) { return n.eval(wo, wi); }, grid);
    return d;
  }
  try {
    const MeasuredBrdf t = io::read_measured(spec);
    d.samples = fit::sample_grid([&](Vec3 wo, Vec3 wi) { return t.eval(wo, wi); }, grid);
  } catch (const io::BrdfFileError& e) {
    throw InputError(e.what());
  }
  return d;
}

std::string snippet_text(const fit::FitResult& r, const std::string& source) {
  return "{\n  \"name\": \"fit " + std::string(fit::model_name(r.model)) + " of " + source +
         "\",\n  \"extensions\": {\n    \"ODRAZ_materials_bsdf\": " + r.lobe_spec().json() + "\n  }\n}\n";
}

void write_text_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) throw InputError(path + ": cannot create the file");
    out << text;
    if (!out) {
      out.close();
      fs::remove(tmp);
      throw RuntimeError(path + ": write error");
    }
  }
  fs::rename(tmp, path);
}

// ---- the study ---------------------------------------------------------------

// A scene material from a fit's lobe (the same path a scene file takes).
scene::Material material_of(const fit::LobeSpec& s) {
  scene::Material m;
  m.lobe = s.lobe;
  for (const auto& [k, v] : s.numbers) m.lobe_params[k].numbers = v;
  for (const auto& [k, v] : s.texts) m.lobe_params[k].text = v;
  return m;
}

// A smooth sphere under a dim sky and a point light, seen from +z.
image::FloatImage render_sphere(const scene::Material& m, const std::string& source_path) {
  scene::Scene s;
  s.source_path = source_path;
  const int mat = render::procedural::add_material(s, m);
  render::procedural::add_mesh(s, render::procedural::sphere(Vec3(0.0f), 1.0f, mat, 96, 48, true));
  render::procedural::uniform_sky(s, Spectrum(0.05f));
  scene::PunctualLight light;
  light.intensity = 30.0f;
  light.position = Vec3(-3.0f, 3.0f, 3.0f);
  s.lights.push_back(light);
  s.cameras.push_back(render::procedural::look_at({0.0f, 0.0f, 4.0f}, {0.0f, 0.0f, 0.0f}, 0.55f));
  const geometry::Geometry geo(s);
  render::RenderSettings st;
  st.width = st.height = 128;
  st.spp = 48;
  st.seed = 1;
  st.threads = 1;
  return render::render(s, geo, st).image;
}

int run_study(const FitArgs& a) {
  const std::string out = a.study;
  const char* env_assets = std::getenv("ODRAZ_ASSETS");
  const std::string assets =
      !a.assets.empty() ? a.assets : env_assets && *env_assets ? std::string(env_assets) : std::string("../shared/assets");
  const int limit = a.limit;
  std::vector<std::string> render_names;
  {
    const std::string r = a.renders;
    size_t start = 0;
    while (start <= r.size()) {
      const size_t comma = r.find(',', start);
      const std::string name = r.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      if (!name.empty()) render_names.push_back(name);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  std::vector<std::string> files;
  for (const char* f : {"merl_nbrdf_weights.json", "rgl-isotropic_nbrdf_weights.json"})
    if (fs::exists(fs::path(assets) / "brdf" / f)) files.push_back((fs::path(assets) / "brdf" / f).string());
  if (files.empty()) throw InputError(assets + "/brdf: no *_nbrdf_weights.json files (use --assets DIR)");
  fs::create_directories(fs::path(out) / "renders");

  // Coarser than the default fit: ~1000 samples, 3 starts of 40 iterations
  // (about 0.4 s per material and model on one core).
  fit::SampleGrid grid;
  grid.stride_theta_h = 3;
  grid.stride_theta_d = 9;
  grid.stride_phi_d = 15;
  std::string csv = "# odraz fit --study: Ngan et al. 2005 error E of each model per material (MERL-derived "
                    "data: research use only)\nsource,material,model,error,parameters\n";
  const auto t0 = std::chrono::steady_clock::now();
  int done = 0;
  for (const std::string& file : files) {
    const std::string source = fs::path(file).filename().string().substr(0, fs::path(file).filename().string().find("_nbrdf"));
    for (const fit::NeuralBrdf& n : fit::NeuralBrdf::load_all(file)) {
      if (done >= limit) break;
      ++done;
      const auto samples = fit::sample_grid([&](Vec3 wo, Vec3 wi) { return n.eval(wo, wi); }, grid);
      const bool render_it = std::find(render_names.begin(), render_names.end(), n.name()) != render_names.end();
      std::vector<fit::FitResult> fits;
      for (fit::Model m : fit::all_models()) {
        fit::FitOptions opt;
        opt.model = m;
        opt.starts = 3;
        opt.max_iterations = 40;
        const fit::FitResult r = fit::fit(samples, opt);
        fits.push_back(r);
        std::string params = r.describe();
        for (char& ch : params)
          if (ch == '"') ch = '\'';
        char buf[96];
        std::snprintf(buf, sizeof buf, ",%.6g,", r.error);
        csv += source + "," + n.name() + "," + fit::model_name(m) + buf + "\"" + params + "\"\n";
      }
      // The table so far (a stopped study keeps what it has done).
      write_text_atomically((fs::path(out) / "fit_study.csv").string(), csv);
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::fprintf(stderr, "odraz fit --study: %d %s (%.0f s)\n", done, n.name().c_str(), secs);
      if (render_it) {
        const fs::path dir = fs::path(out) / "renders";
        const std::string table = (dir / (n.name() + ".binary")).string();
        io::write_merl(table, n.tabulate());
        scene::Material ref;
        ref.lobe = "measured";
        ref.lobe_params["file"].text = table;
        image::write_png_preview((dir / (n.name() + "_reference.png")).string(), render_sphere(ref, table));
        for (const fit::FitResult& r : fits)
          image::write_png_preview((dir / (n.name() + "_" + fit::model_name(r.model) + ".png")).string(),
                                   render_sphere(material_of(r.lobe_spec()), table));
        fs::remove(table);
      }
    }
  }
  write_text_atomically((fs::path(out) / "fit_study.csv").string(), csv);
  std::printf("odraz fit --study: %d materials x %zu models -> %s\n", done, fit::all_models().size(),
              (fs::path(out) / "fit_study.csv").string().c_str());
  return 0;
}

}  // namespace

int cmd_fit(int argc, char** argv) {
  FitArgs a;
  Command c("odraz fit DATA --model MODEL [options]\n       odraz fit --study OUT_DIR [--assets DIR] [--renders NAME,...] [--limit N]",
            kDescription, "");
  c.positional("DATA", &a.data,
               "FILE.binary (MERL), FILE.csv (odraz CSV, odraz/io/merl.h), or\nnbrdf:WEIGHTS.json#MATERIAL (a neural BRDF of "
               "the shared assets)",
               false);
  c.text("-m,--model", &a.model, kModels, "the model to fit (all: each in turn); required with DATA", "none");
  c.integer("--lobes", &a.lobes, 1, 3, "lafortune lobes", "1");
  c.integer("--starts", &a.starts, 1, 64, "starting points", "4");
  c.integer("--iterations", &a.iterations, 1, 10000, "iterations per start", "100");
  c.text("--stride", &a.stride, "H,D,P",
         "use every H-th theta_h, D-th theta_d, P-th phi_d sample of the\n90 x 90 x 180 grid (H, D <= 90, P <= 180; "
         "2,3,6: ~15000 samples)",
         "2,3,6");
  c.text("--snippet", &a.snippet, "FILE.json", "also write the material snippet (JSON) to FILE", "none");
  CLI::Option* study_opt = c.text("--study", &a.study, "OUT_DIR", "fit every model to every shared-asset material", "none");
  c.text("--assets", &a.assets, "DIR", "the shared assets (--study)",
         "$ODRAZ_ASSETS, else ../shared/assets from the working folder");
  c.text("--renders", &a.renders, "NAME,...", "materials rendered as spheres (--study)", a.renders);
  c.integer("--limit", &a.limit, 1, 1000000, "at most this many materials (--study)", "all");
  if (!c.parse(argc, argv, "expects one DATA argument")) return 0;
  if (c.given(study_opt)) {
    if (!a.data.empty()) throw UsageError{"--study takes no DATA argument"};
    return run_study(a);
  }
  if (a.data.empty()) throw UsageError{"expects one DATA argument"};
  const std::string model_arg = a.model;
  if (model_arg.empty()) throw UsageError{"--model is required (ward, phong, lafortune, cook-torrance, torrance-sparrow, all)"};
  std::vector<fit::Model> models;
  if (model_arg == "all") {
    models = fit::all_models();
  } else if (auto m = fit::model_from_name(model_arg)) {
    models = {*m};
  } else {
    throw UsageError{"unknown --model '" + model_arg + "' (ward, phong, lafortune, cook-torrance, torrance-sparrow, all)"};
  }
  const fit::SampleGrid grid = !a.stride.empty() ? parse_stride(a.stride) : fit::SampleGrid{};
  const Data data = load_data(a.data, grid);
  std::printf("data: %s, %zu samples (theta_i, theta_o <= 80 deg)\n", data.label.c_str(), data.samples.size());
  std::string snippets;
  for (fit::Model m : models) {
    fit::FitOptions opt;
    opt.model = m;
    opt.lobes = a.lobes;
    opt.starts = a.starts;
    opt.max_iterations = a.iterations;
    const fit::FitResult r = fit::fit(data.samples, opt);
    std::printf("\nmodel: %s%s\n", fit::model_name(m),
                m == fit::Model::Lafortune ? (" (" + std::to_string(r.lobes) + " lobes)").c_str() : "");
    std::printf("parameters: %s\n", r.describe().c_str());
    std::printf("error E (Ngan et al. 2005, cosine-weighted RMS): %.6g   [%d starts, %d iterations%s]\n", r.error,
                r.starts, r.iterations, r.converged ? "" : ", best start not converged");
    const std::string snip = snippet_text(r, fs::path(data.label).filename().string());
    std::printf("material snippet (glTF materials[]):\n%s", snip.c_str());
    snippets += snip;
  }
  if (!a.snippet.empty()) write_text_atomically(a.snippet, snippets);
  return 0;
}

}  // namespace odraz::cli
