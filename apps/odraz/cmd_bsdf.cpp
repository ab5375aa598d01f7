// apps/odraz/cmd_bsdf.cpp: `odraz bsdf LOBE [--PARAM VALUE ...] [--check] [--plot FILE]`
// Prints a lobe's directional albedo over theta_o; --check runs the
// reciprocity, energy and chi-square checks of odraz/check.h on exactly these
// parameters; --plot draws the goniometric diagram (SVG, or PNG via matplotlib).
#include <concepts>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <type_traits>
#include <vector>

#include "cli.h"
#include "goniometric.h"
#include "common/error.h"
#include "odraz/check.h"
#include "odraz/io/merl.h"
#include "odraz/lobe_factory.h"
#include "odraz/lobes/measured.h"

namespace odraz::cli {
namespace {

const char* kDescription =
    "Prints the parameters used (defaults included) and the directional albedo a(theta_o) of a\n"
    "lobe (closed form where one exists, else a Monte Carlo estimate with its standard error).\n"
    "Parameters are the lobe's, as in scene files (--alpha-x 0.1 == \"alpha_x\": 0.1); colours\n"
    "take r,g,b; a parameter given without a value (followed by another option or the end)\n"
    "is the text true. A parameter the lobe does not read is refused, naming it.\n";

// The parameters of the lobe as built, defaults included, under the names a
// scene file gives them (odraz/lobe_factory.h): found by the members each lobe
// type has, so a lobe's new member prints once it is added here by name.
std::string number_text(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}
std::string spectrum_text(const Spectrum& s) {
  if (s.r == s.g && s.g == s.b) return number_text(s.r);
  return number_text(s.r) + "," + number_text(s.g) + "," + number_text(s.b);
}
std::string fresnel_text(const Fresnel& f) {
  switch (f.kind) {
    case FresnelKind::None: return "fresnel=none";
    case FresnelKind::Dielectric: return "fresnel=dielectric eta=" + number_text(f.eta);
    case FresnelKind::Conductor: return "fresnel=conductor n=" + spectrum_text(f.n) + " k=" + spectrum_text(f.k);
    case FresnelKind::Schlick: return "fresnel=schlick f0=" + spectrum_text(f.f0);
  }
  return "fresnel=?";
}
std::string distribution_text(const MicrofacetDistribution& d) {
  return "distribution=" + std::string(to_string(d.type)) + " alpha_x=" + number_text(d.alpha_x) +
         " alpha_y=" + number_text(d.alpha_y);
}
template <class L>
std::string parameters_text(const L& l) {
  std::vector<std::string> p;
  auto add = [&](const char* name, const std::string& v) { p.push_back(std::string(name) + "=" + v); };
  if constexpr (std::is_same_v<L, CoatedDiffuse>) {
    add("rho", spectrum_text(l.rho()));
    add("eta", number_text(l.eta()));
    add("model", to_string(l.model()));
  } else if constexpr (std::is_same_v<L, ClearcoatOverLambert>) {
    add("factor", number_text(l.top.factor));
    add("roughness", number_text(l.top.roughness));
    add("eta", number_text(l.top.eta));
    add("rho", spectrum_text(l.base.rho));
  } else if constexpr (std::is_same_v<L, SheenOverLambert>) {
    add("color", spectrum_text(l.top.color));
    add("roughness", number_text(l.top.roughness));
    add("rho", spectrum_text(l.base.rho));
  } else if constexpr (std::is_same_v<L, DiffuseTransmission>) {
    add("rho_r", spectrum_text(l.rho_r));
    add("rho_t", spectrum_text(l.rho_t));
    add("transmission", number_text(l.transmission));
  } else if constexpr (std::is_same_v<L, Iridescent>) {
    p.push_back(distribution_text(l.distribution));
    add("masking", to_string(l.masking));
    add("sampling", to_string(l.sampling));
    add("thickness", number_text(l.film.thickness_nm));
    add("film_eta", number_text(l.film.eta_film));
    switch (l.film.base) {
      case ThinFilm::Base::Dielectric: add("base", "dielectric"); add("eta", number_text(l.film.eta_base)); break;
      case ThinFilm::Base::Conductor:
        add("base", "conductor");
        add("n", spectrum_text(l.film.n));
        add("k", spectrum_text(l.film.k));
        break;
      case ThinFilm::Base::F0: add("base", "f0"); add("f0", spectrum_text(l.film.f0)); break;
    }
    add("weight", number_text(l.weight));
    add("tint", spectrum_text(l.tint));
  } else {
    if constexpr (requires { { l.rho } -> std::same_as<const Spectrum&>; }) add("rho", spectrum_text(l.rho));
    if constexpr (requires { { l.rho_d } -> std::same_as<const Spectrum&>; }) add("rho_d", spectrum_text(l.rho_d));
    if constexpr (requires { { l.rho_s } -> std::same_as<const Spectrum&>; }) add("rho_s", spectrum_text(l.rho_s));
    if constexpr (requires { { l.kd } -> std::same_as<const Spectrum&>; }) add("kd", spectrum_text(l.kd));
    if constexpr (requires { { l.ks } -> std::same_as<const Spectrum&>; }) add("ks", spectrum_text(l.ks));
    if constexpr (requires { { l.n } -> std::same_as<const float&>; }) add("n", number_text(l.n));
    if constexpr (requires { { l.alpha_x } -> std::same_as<const float&>; }) add("alpha_x", number_text(l.alpha_x));
    if constexpr (requires { { l.alpha_y } -> std::same_as<const float&>; }) add("alpha_y", number_text(l.alpha_y));
    if constexpr (requires { { l.normalization } -> std::same_as<const WardNormalization&>; }) add("normalization", to_string(l.normalization));
    if constexpr (requires { { l.distribution } -> std::same_as<const MicrofacetDistribution&>; }) p.push_back(distribution_text(l.distribution));
    if constexpr (requires { { l.eta } -> std::same_as<const float&>; }) add("eta", number_text(l.eta));
    if constexpr (requires { { l.masking } -> std::same_as<const MaskingKind&>; }) add("masking", to_string(l.masking));
    if constexpr (requires { { l.sampling } -> std::same_as<const MicrofacetSampling&>; }) add("sampling", to_string(l.sampling));
    if constexpr (requires { { l.multiscatter } -> std::same_as<const bool&>; }) add("multiscatter", l.multiscatter ? "true" : "false");
    if constexpr (requires { { l.fresnel } -> std::same_as<const Fresnel&>; }) p.push_back(fresnel_text(l.fresnel));
    if constexpr (requires { { l.reflectance } -> std::same_as<const Spectrum&>; }) add("reflectance", spectrum_text(l.reflectance));
    if constexpr (requires { { l.tint } -> std::same_as<const Spectrum&>; }) add("tint", spectrum_text(l.tint));
    if constexpr (requires { { l.tint_r } -> std::same_as<const Spectrum&>; }) add("tint_r", spectrum_text(l.tint_r));
    if constexpr (requires { { l.tint_t } -> std::same_as<const Spectrum&>; }) add("tint_t", spectrum_text(l.tint_t));
    if constexpr (requires { { l.scale } -> std::same_as<const Spectrum&>; }) add("scale", spectrum_text(l.scale));
    if constexpr (requires { l.lobes; l.count; })
      for (int i = 0; i < l.count; ++i) {
        const auto& b = l.lobes[size_t(i)];
        p.push_back("lobe_" + std::to_string(i + 1) + "=" + number_text(b.cx) + "," + number_text(b.cy) + "," +
                    number_text(b.cz) + "," + number_text(b.n) + "," + spectrum_text(b.rho));
      }
  }
  std::string out;
  for (const std::string& x : p) out += (out.empty() ? "" : " ") + x;
  return out;
}

struct CheckLine {
  std::string name, figures;
  bool pass;
  bool skipped = false;
};

template <class L>
std::vector<CheckLine> run_checks(const L& lobe, float eta, int samples, uint64_t seed) {
  std::vector<CheckLine> lines;
  char buf[512];
  const BsdfFlags flags = lobe.flags();

  // Reciprocity (generalised by eta^2 for transmission). The tolerance is
  // float rounding: 1e-5 relative for reflection, 1e-4 with refraction; for
  // a measured table 1e-3, because f(wo, wi) and f(wi, wo) read the same
  // cells at angles that differ by float rounding, times the table's
  // steepest gradient (at the grazing cells next to missing ones).
  if (is_non_delta(flags)) {
    const double tol = std::is_same_v<L, Measured>          ? 1e-3
                       : has(flags, BsdfFlags::Transmission) ? 1e-4
                                                             : 1e-5;
    const auto r = check::reciprocity(lobe, 20000, seed, eta);
    std::snprintf(buf, sizeof buf, "max relative error %.3g over %d values (tolerance %.0e)", r.max_rel_error,
                  r.pairs, tol);
    lines.push_back({"reciprocity", buf, r.max_rel_error <= tol});
  } else {
    lines.push_back({"reciprocity", "a delta lobe has no values to compare (its test suite checks the delta's "
                                    "reciprocity through the sample weights)", true, true});
  }
  // Energy: a(wo) <= 1 + 4 standard errors on the grid up to 89.9 degrees.
  {
    float worst = 0.0f, worst_theta = 0.0f, worst_se = 0.0f;
    bool ok = true;
    for (const auto& p : check::energy(lobe, check::default_theta_grid_deg(), samples, seed)) {
      const float m = max_component(p.albedo);
      if (m > worst) {
        worst = m;
        worst_theta = p.theta_deg;
        worst_se = max_component(p.std_error);
      }
      for (int c = 0; c < 3; ++c) ok = ok && p.albedo[c] <= 1.0f + 4.0f * p.std_error[c] + 1e-6f;
    }
    std::snprintf(buf, sizeof buf, "max a(wo) %.5f +- %.1e at theta_o %.1f deg (bound 1 + 4 s.e.)", worst,
                  worst_se, worst_theta);
    lines.push_back({"energy", buf, ok});
  }
  // Chi-square and weight consistency at four incidence angles (only
  // meaningful for lobes with a non-delta part).
  if (is_non_delta(flags)) {
    const float thetas[] = {0.0f, 30.0f, 60.0f, 80.0f};
    std::string figures;
    bool ok = true;
    double wmax = 0.0, pmax = 0.0;
    for (float t : thetas) {
      check::ChiSquareOptions opt;
      opt.samples = 200000;
      opt.tests = 4;
      opt.seed = seed + 17;
      const auto r = check::chi_square(lobe, check::direction_at_theta_deg(t, 0.3f), opt);
      std::snprintf(buf, sizeof buf, "%s%.0f: p=%.3g", figures.empty() ? "" : ", ", t, r.p_value);
      figures += buf;
      ok = ok && r.pass;
      wmax = std::max(wmax, r.max_weight_error);
      pmax = std::max(pmax, r.max_pdf_error);
    }
    std::snprintf(buf, sizeof buf, " (alpha 0.01 Sidak-corrected over 4, 2e5 samples each)");
    lines.push_back({"chi-square", "theta_o " + figures + buf, ok});
    std::snprintf(buf, sizeof buf, "max relative |weight - f cos/pdf| %.2g, |sample.pdf - pdf()| %.2g (tol 1e-3)",
                  wmax, pmax);
    lines.push_back({"weights", buf, wmax <= 1e-3 && pmax <= 1e-3});
  } else {
    lines.push_back({"chi-square", "a delta lobe has no density to test", true, true});
  }
  return lines;
}

}  // namespace

int cmd_bsdf(int argc, char** argv) {
  int samples = 1 << 18, seed_value = 1;
  bool check = false;
  std::string plot;
  Command c("odraz bsdf LOBE [--PARAM VALUE ...] [--check] [--plot FILE.svg|FILE.png] [options]", kDescription,
            "Lobes and their parameters (--PARAM VALUE): name, default, range or choices, meaning:\n" + lobe_help());
  c.flag("-c,--check", &check,
         "reciprocity, energy conservation, chi-square of sample() vs\npdf() and sample-weight consistency on "
         "these parameters;\nexit 1 if any fails");
  c.text("-p,--plot", &plot, "FILE",
         "goniometric diagram: f cos(theta_o) in the plane of incidence\nfor incident angles 0, 30, 60 and 80 "
         "degrees (.svg native,\n.png via matplotlib)",
         "none");
  c.integer("-n,--samples", &samples, 1000, 1 << 28, "Monte Carlo samples per albedo point", "262144");
  c.integer("--seed", &seed_value, 0, 1 << 30, "random seed of the estimates and checks", "1");
  c.lobe_params();
  if (!c.parse(argc, argv, "expects exactly one LOBE name")) return 0;
  if (c.words().size() != 1) throw UsageError{"expects exactly one LOBE name"};
  const std::string name = c.words()[0];
  const uint64_t seed = uint64_t(seed_value);

  ParamReader::Map params;
  for (const auto& [k, v] : c.params()) params[normalize_param_name(k)] = parse_param_value(v);
  std::string measured_file;  // the measured lobe's table (its lobe holds the data, not the name)
  // The report for one lobe (eta: its relative IOR, for the reciprocity check).
  auto report = [&](const auto& l, float eta) -> int {
    std::printf("lobe %s: %s\n", name.c_str(), describe_flags(l.flags()).c_str());
    std::string used = parameters_text(l);
    if constexpr (std::is_same_v<std::decay_t<decltype(l)>, Measured>) used = "file=" + measured_file + " " + used;
    std::printf("parameters: %s\n", used.c_str());
    using L = std::decay_t<decltype(l)>;
    const bool analytic = HasAnalyticAlbedo<L>;
    std::printf("directional albedo a(theta_o) = integral f(wo,wi) |cos theta_i| dwi, %s\n",
                analytic ? "closed form" : "Monte Carlo estimate (+- one standard error)");
    std::printf("%9s %10s %10s %10s%s\n", "theta_o", "R", "G", "B", analytic ? "" : "   std.err(max)");
    for (float t : {0.0f, 10.0f, 20.0f, 30.0f, 40.0f, 50.0f, 60.0f, 70.0f, 80.0f, 85.0f, 89.0f, 89.9f}) {
      const Vec3 wo = check::direction_at_theta_deg(t);
      if constexpr (HasAnalyticAlbedo<L>) {
        const Spectrum a = l.albedo(wo);
        std::printf("%9.1f %10.5f %10.5f %10.5f\n", t, a.r, a.g, a.b);
      } else {
        const AlbedoEstimate a = estimate_albedo(l, wo, samples, seed);
        std::printf("%9.1f %10.5f %10.5f %10.5f   %.1e\n", t, a.mean.r, a.mean.g, a.mean.b,
                    max_component(a.std_error));
      }
    }
    int rc = 0;
    if (check) {
      std::printf("\nchecks on these parameters:\n");
      int passed = 0, run = 0;
      const auto lines = run_checks(l, eta, std::min(samples, 1 << 17), seed);
      for (const auto& c : lines) {
        std::printf("  %-12s %-4s  %s\n", c.name.c_str(), c.skipped ? "SKIP" : c.pass ? "PASS" : "FAIL",
                    c.figures.c_str());
        if (c.skipped) continue;
        ++run;
        passed += c.pass;
      }
      const bool all = passed == run;
      std::printf("result: %s (%d of %d checks pass)%s\n", all ? "PASS" : "FAIL", passed, run,
                  has(l.flags(), BsdfFlags::NonPhysical) ? "  [this lobe is flagged non-physical]" : "");
      rc = all ? 0 : 1;
    }
    if (!plot.empty()) {
      write_goniometric_plot(l, name, plot);
      std::printf("wrote %s\n", plot.c_str());
    }
    return rc;
  };

  if (name == "measured") {
    // A measured table (MERL .binary or the project's CSV) is data, not
    // parameters: it is read here and lives while the lobe is used.
    MeasuredParams mp;
    try {
      mp = measured_params(params);
    } catch (const ParamError& e) {
      throw UsageError{e.what()};
    }
    measured_file = mp.file;
    MeasuredBrdf table;
    try {
      table = io::read_measured(mp.file);
    } catch (const io::BrdfFileError& e) {
      throw InputError(e.what());
    }
    Measured m;
    m.table = &table;
    m.scale = mp.scale;
    return report(m, 1.0f);
  }
  AnyLobe lobe;
  try {
    lobe = make_lobe(name, params);
  } catch (const ParamError& e) {
    throw UsageError{e.what()};
  }
  return std::visit([&](const auto& l) { return report(l, lobe_eta(lobe)); }, lobe);
}

}  // namespace odraz::cli
