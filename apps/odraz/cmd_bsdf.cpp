// apps/odraz/cmd_bsdf.cpp: `odraz bsdf LOBE [--PARAM VALUE ...] [--check] [--plot FILE]`
// Prints a lobe's directional albedo over theta_o; --check runs the
// reciprocity, energy and chi-square checks of odraz/check.h on exactly these
// parameters; --plot draws the goniometric diagram (SVG, or PNG via matplotlib).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <type_traits>
#include <vector>

#include "args.h"
#include "goniometric.h"
#include "common/error.h"
#include "odraz/check.h"
#include "odraz/io/merl.h"
#include "odraz/lobe_factory.h"
#include "odraz/lobes/measured.h"

namespace odraz::cli {
namespace {

const char* kHelp =
    "usage: odraz bsdf LOBE [--PARAM VALUE ...] [--check] [--plot FILE.svg|FILE.png]\n"
    "                  [--samples N] [--seed S]\n"
    "\n"
    "Prints the directional albedo a(theta_o) of a lobe (closed form where one exists,\n"
    "else a Monte Carlo estimate with its standard error).\n"
    "  --check        reciprocity, energy conservation, chi-square of sample() vs pdf()\n"
    "                 and sample-weight consistency on these parameters; exit 1 if any fails\n"
    "  --plot FILE    goniometric diagram: f cos(theta_o) in the plane of incidence for\n"
    "                 incident angles 0, 30, 60 and 80 degrees (.svg native, .png via matplotlib)\n"
    "  --samples N    Monte Carlo samples per albedo point (default 262144)\n"
    "Parameters are the lobe's, as in scene files (--alpha-x 0.1 == \"alpha_x\": 0.1);\n"
    "colours take r,g,b. Lobes and their parameters:\n";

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
  Args args(argc, argv, 2, {"check", "help"});
  if (args.flag("help")) {
    std::fputs(kHelp, stdout);
    std::fputs(lobe_help().c_str(), stdout);
    std::fputs("  measured          file (a MERL .binary, or an odraz .csv of theta_i,theta_o,delta_phi,r,g,b),\n"
               "                    scale (r,g,b; 1): a measured table, trilinear, reciprocal by construction\n",
               stdout);
    return 0;
  }
  if (args.positional().size() != 1) throw UsageError{"expects exactly one LOBE name"};
  const std::string name = args.positional()[0];
  const int samples = args.get_int("samples", 1 << 18, 1000, 1 << 28);
  const uint64_t seed = uint64_t(args.get_int("seed", 1, 0, 1 << 30));
  const std::string plot = args.get_string("plot", "");

  ParamReader::Map params;
  for (const auto& [k, v] : args.ordered()) {
    if (k == "check" || k == "help" || k == "samples" || k == "seed" || k == "plot") continue;
    params[normalize_param_name(k)] = parse_param_value(v);
  }
  // The report for one lobe (eta: its relative IOR, for the reciprocity check).
  auto report = [&](const auto& l, float eta) -> int {
    std::printf("lobe %s: %s\n", name.c_str(), describe_flags(l.flags()).c_str());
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
    if (args.flag("check")) {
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
