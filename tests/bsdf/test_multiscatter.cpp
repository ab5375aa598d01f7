// Tests of the Kulla-Conty energy compensation of the microfacet reflection
// lobe (odraz/microfacet_albedo.h, TorranceSparrow::multiscatter) and of the
// boolean lobe parameter that switches it (odraz/params.h, lobe_factory.h).
#include <odraz/lobe_factory.h>
#include <odraz/lobes/rough_dielectric.h>
#include <odraz/lobes/torrance_sparrow.h>
#include <odraz/microfacet_albedo.h>

#include "bsdf/lobe_checks.h"
#include "bsdf/multiscatter_furnace.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace odraz;
using furnace_test::describe;
using furnace_test::estimate_to_half_percent;
using furnace_test::kDielectricTableError;
using furnace_test::kTableError;
using furnace_test::make_ms;
using furnace_test::make_rd;

namespace {

// Reads one of the shared Cycles tables (its first line describes the
// layout); empty when the folder is not there.
std::vector<std::vector<double>> read_cycles_table(const std::string& file) {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("ODRAZ_ALBEDO_DIR")) candidates.push_back(std::string(env) + "/" + file);
  candidates.push_back(std::string(ODRAZ_SOURCE_DIR) + "/../shared/assets/albedo/" + file);
  std::ifstream in;
  for (const auto& c : candidates) {
    in.open(c);
    if (in.is_open()) break;
    in.clear();
  }
  std::vector<std::vector<double>> table;
  if (!in.is_open()) return table;
  std::string line;
  std::getline(in, line);  // the layout description
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(std::stod(cell));
    if (!row.empty()) table.push_back(row);
  }
  return table;
}

}  // namespace

// White furnace of the reflection lobe (multiscatter_furnace.h says what is
// asserted): the default lobe (GGX, correlated masking, F = 1) at alpha 0.1,
// 0.5 and 1, the others at 0.5 and 1 (a white Schlick conductor at 1), at
// normal incidence and 80 degrees. The full grid of docs/bsdf.md (alpha 0.05
// to 1, theta 0, 40, 70, 80) is the heavy test
// MultiscatterSweeps.WhiteFurnaceEveryRoughnessAndAngle.
TEST(Multiscatter, WhiteFurnace) { furnace_test::conductor_white_furnace({0.1f, 0.5f, 1.0f}, {0.0f, 80.0f}); }

// The albedo of the compensation lobe alone is F_ms tint (1 - E(mu_o)) for
// any Fresnel: integral (1 - E(mu_i)) mu_i dwi = pi (1 - E_avg) holds exactly
// for the tables' piecewise-linear E (E_avg is its exact integral). Checked
// by Gauss-Legendre-free quadrature: the midpoint rule in mu_i^2 (the lobe
// depends on mu_i only, dwi mu_i = pi d(mu_i^2)) with 2e5 intervals, whose
// error (h^2 times E's curvature, h = 5e-6) is far below the 1e-4 asserted.
// Also F_ms for coloured Fresnel: gold's compensated albedo is below 1 and
// above its single-scattering albedo.
TEST(Multiscatter, CompensationAlbedoAndColouredFresnel) {
  const Fresnel gold = Fresnel::conductor(Spectrum(0.18f, 0.42f, 1.37f), Spectrum(3.42f, 2.35f, 1.77f));
  for (float alpha : {0.2f, 0.6f, 1.0f}) {
    const TorranceSparrow ts = make_ms(MicrofacetDistribution::ggx(alpha), gold);
    const MicrofacetAlbedoTable& t = MicrofacetAlbedoTable::get(MicrofacetType::GGX, MaskingKind::SmithHeightCorrelated);
    const Spectrum fms = multiscatter_fresnel(fresnel_average(gold), t.E_avg(alpha));
    for (float mu_o : {0.1f, 0.5f, 1.0f}) {
      const int n = 200000;
      DVec3 sum(0.0);
      for (int k = 0; k < n; ++k) {
        const float mu_i = std::sqrt((k + 0.5f) / float(n));
        sum += DVec3(ts.multiscatter_eval(mu_o, mu_i));
      }
      const DVec3 albedo = double(kPi) * sum / double(n);
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(albedo[c], fms[c] * (1.0 - t.E(mu_o, alpha)), 1e-4) << "alpha=" << alpha << " mu_o=" << mu_o;
    }
    TorranceSparrow ss = ts;
    ss.multiscatter = false;
    for (float theta : {0.0f, 60.0f}) {
      const Vec3 wo = check::direction_at_theta_deg(theta);
      const AlbedoEstimate a = estimate_albedo(ts, wo, 100000, 41), b = estimate_albedo(ss, wo, 100000, 41);
      for (int c = 0; c < 3; ++c) {
        EXPECT_LE(a.mean[c], 1.0f + 4.0f * a.std_error[c]);
        EXPECT_GT(a.mean[c], b.mean[c]) << "compensation adds energy, alpha=" << alpha;
      }
    }
  }
  // F_avg: closed forms and the quadrature (F = 1 exactly; Schlick's 1/21).
  EXPECT_EQ(fresnel_average(Fresnel::one()), Spectrum(1.0f));
  EXPECT_NEAR(fresnel_average(Fresnel::schlick(Spectrum(0.0f))).r, 1.0f / 21.0f, 1e-7f);
  // Gauss-Legendre on a conductor vs a 1e5-interval midpoint rule.
  double ref = 0.0;
  for (int k = 0; k < 100000; ++k) {
    const double mu = (k + 0.5) / 1e5;
    ref += 2.0 * mu * gold.eval(float(mu)).g / 1e5;
  }
  EXPECT_NEAR(fresnel_average(gold).g, ref, 1e-5);
  EXPECT_EQ(multiscatter_fresnel(Spectrum(1.0f), 0.4f), Spectrum(1.0f));
}

// Blender Cycles' GGX albedo table (F = 1, 32 x 32 in (mu, r), alpha = r^2)
// against this table, read where Cycles' nodes are (r on our nodes; mu
// interpolated between ours). Measured: max |difference| 2.5e-3 (at a
// grazing, low-roughness entry where E changes fastest) and mean 3e-4; asserted
// <= 4e-3 per entry: our node error (kTableError) plus the interpolation in
// mu between our nodes plus Cycles' own estimation error (~1e-4). E_avg per
// roughness: <= 1.5e-3 (measured 6e-4). Skipped when the shared folder is
// not there.
TEST(Multiscatter, MatchesCyclesTables) {
  const auto e = read_cycles_table("table_ggx_E_32x32.csv");
  const auto eavg = read_cycles_table("table_ggx_Eavg_32.csv");
  if (e.empty() || eavg.empty())
    GTEST_SKIP() << "../shared/assets/albedo/table_ggx_E_32x32.csv or table_ggx_Eavg_32.csv not found "
                    "(set ODRAZ_ALBEDO_DIR)";
  ASSERT_EQ(e.size(), 32u);
  ASSERT_EQ(eavg.size(), 32u);
  const MicrofacetAlbedoTable& t = MicrofacetAlbedoTable::get(MicrofacetType::GGX, MaskingKind::SmithHeightCorrelated);
  double max_d = 0.0, sum_d = 0.0, max_row0 = 0.0;
  for (int y = 0; y < 32; ++y) {
    ASSERT_EQ(e[size_t(y)].size(), 32u);
    for (int x = 0; x < 32; ++x) {
      // Row y: mu = clamp(y / 31, 1e-4, 1); column x: r = clamp(x / 31, 1e-4, 1).
      const float mu = std::clamp(y / 31.0f, 1e-4f, 1.0f), r = std::clamp(x / 31.0f, 1e-4f, 1.0f);
      const double d = std::abs(t.E(mu, r * r) - e[size_t(y)][size_t(x)]);
      sum_d += d;
      if (y == 0) {
        // Row 0 is theta_o = 89.994 deg, where E changes on the scale mu ~
        // alpha, which neither table resolves (our first mu node stands for
        // [0, 1e-3]); entry (0, 0) is alpha = 1e-8, a delta in odraz (no
        // compensation), estimated by us at the alpha floor 1e-4.
        if (x > 0) {
          EXPECT_LE(d, 1.5e-2) << "mu=" << mu << " r=" << r;
          max_row0 = std::max(max_row0, d);
        }
        continue;
      }
      EXPECT_LE(d, 4e-3) << "mu=" << mu << " r=" << r;
      max_d = std::max(max_d, d);
    }
  }
  double max_avg = 0.0;
  for (int x = 0; x < 32; ++x) {
    const float r = std::clamp(x / 31.0f, 1e-4f, 1.0f);
    const double d = std::abs(t.E_avg(r * r) - eavg[size_t(x)][0]);
    EXPECT_LE(d, 1.5e-3) << "E_avg r=" << r;
    max_avg = std::max(max_avg, d);
  }
  std::printf("vs Cycles: E max |diff| %.2e (rows 1..31), %.2e (row 0, r > 0), mean %.2e; E_avg max |diff| %.2e\n",
              max_d, max_row0, sum_d / 1024.0, max_avg);
}

// Reciprocity with multiscatter (the compensation lobe is a product of a
// function of mu_o and the same function of mu_i): bit for bit, and the
// shared 1e-5 check, for both distributions, all masking terms, anisotropy
// (read at sqrt(ax ay)) and coloured Fresnel.
TEST(Multiscatter, Reciprocity) {
  const Fresnel metal = Fresnel::conductor(Spectrum(0.2f, 0.9f, 1.1f), Spectrum(3.9f, 2.4f, 2.2f));
  std::vector<TorranceSparrow> lobes;
  for (MicrofacetType t : {MicrofacetType::GGX, MicrofacetType::Beckmann})
    for (auto [ax, ay] : {std::pair{0.3f, 0.3f}, std::pair{0.05f, 0.9f}})
      for (MaskingKind k : {MaskingKind::VCavity, MaskingKind::SmithSeparable, MaskingKind::SmithHeightCorrelated})
        lobes.push_back(make_ms({t, ax, ay}, metal, k));
  lobes.push_back(make_ms(MicrofacetDistribution::ggx(0.8f), Fresnel::dielectric(1.5f)));
  for (const auto& ts : lobes) {
    lobetest::expect_reciprocal(ts);
    Pcg32 rng(51);
    int asymmetric = 0;
    for (int i = 0; i < 20000; ++i) {
      const Vec3 a = sample_uniform_sphere(rng.next_vec2());
      Vec3 b = sample_uniform_sphere(rng.next_vec2());
      if (!same_hemisphere(a, b)) b.z = -b.z;
      asymmetric += (ts.eval(a, b) != ts.eval(b, a));
    }
    EXPECT_EQ(asymmetric, 0) << describe(ts) << ": not bitwise reciprocal";
  }
}

// Chi-square of the mixture sampler against the mixture pdf, with the
// weights' and pdfs' consistency (the shared 1e-3): GGX and Beckmann x both
// samplers x isotropic 0.7 and anisotropic (0.2, 0.8), at normal, 45 and 80
// degrees, plus one below the surface, Sidak over all 25.
TEST(Multiscatter, ChiSquare) {
  std::vector<std::pair<TorranceSparrow, Vec3>> cases;
  const Vec3 wos[] = {Vec3(0, 0, 1), check::direction_at_theta_deg(45.0f, 0.6f),
                      check::direction_at_theta_deg(80.0f, 1.1f)};
  for (MicrofacetType t : {MicrofacetType::GGX, MicrofacetType::Beckmann})
    for (MicrofacetSampling s : {MicrofacetSampling::VisibleNormals, MicrofacetSampling::FullDistribution})
      for (auto [ax, ay] : {std::pair{0.7f, 0.7f}, std::pair{0.2f, 0.8f}})
        for (Vec3 wo : wos)
          cases.push_back({make_ms({t, ax, ay}, Fresnel::one(), MaskingKind::SmithHeightCorrelated, s), wo});
  cases.push_back({make_ms(MicrofacetDistribution::ggx(1.0f), Fresnel::dielectric(1.5f)), Vec3(0.6f, 0.0f, -0.8f)});
  for (const auto& [ts, wo] : cases) {
    check::ChiSquareOptions opt;
    opt.samples = 200000;
    opt.integration_steps = 16;
    opt.tests = int(cases.size());
    const check::ChiSquareResult r = check::chi_square(ts, wo, opt);
    EXPECT_TRUE(r.pass) << describe(ts) << " wo.z=" << wo.z << ": " << r.message << " p=" << r.p_value;
    EXPECT_LE(r.max_weight_error, 1e-3) << describe(ts);
    EXPECT_LE(r.max_pdf_error, 1e-3) << describe(ts);
    EXPECT_NEAR(r.pdf_integral, r.sampled_fraction, 3e-3) << describe(ts);
  }
}

// Never NaN: grazing, normal, below-the-surface and denormal directions at
// alpha 0 (the delta), 1e-6, 1e-4, 1e-3, 1, 100, kMaxAlpha, anisotropy
// 100:1, every masking term and sampler; eta = 1 (F = 0 everywhere but at
// grazing) and a white Schlick conductor.
TEST(Multiscatter, HardCasesFinite) {
  const Fresnel fresnels[] = {Fresnel::one(), Fresnel::dielectric(1.0f), Fresnel::dielectric(1.5f),
                              Fresnel::conductor(Spectrum(0.2f), Spectrum(3.0f)), Fresnel::schlick(Spectrum(1.0f))};
  int n = 0;
  for (MicrofacetType t : {MicrofacetType::GGX, MicrofacetType::Beckmann})
    for (auto [ax, ay] : {std::pair{0.0f, 0.0f}, std::pair{1e-6f, 1e-6f}, std::pair{1e-4f, 1e-4f},
                          std::pair{1e-3f, 1e-3f}, std::pair{1.0f, 1.0f}, std::pair{100.0f, 100.0f},
                          std::pair{1.0f, 0.01f}, std::pair{kMaxAlpha, kMaxAlpha}})
      for (MaskingKind k : {MaskingKind::VCavity, MaskingKind::SmithSeparable, MaskingKind::SmithHeightCorrelated})
        for (MicrofacetSampling s : {MicrofacetSampling::VisibleNormals, MicrofacetSampling::FullDistribution}) {
          const auto ts = make_ms({t, ax, ay}, fresnels[n++ % 5], k, s);
          lobetest::expect_finite_everywhere(ts, describe(ts));
        }
  // alpha -> 0: the compensation vanishes continuously (nothing is lost).
  const auto sharp = make_ms(MicrofacetDistribution::ggx(1e-4f));
  EXPECT_LT(sharp.multiscatter_probability(0.5f), 1e-3f);
  EXPECT_EQ(make_ms(MicrofacetDistribution::ggx(0.0f)).flags(), BsdfFlags::SpecularReflection);
}

// The table's lookups: exact at the nodes, clamped outside, finite on junk.
TEST(Multiscatter, TableLookup) {
  const MicrofacetAlbedoTable& t = MicrofacetAlbedoTable::get(MicrofacetType::GGX, MaskingKind::SmithHeightCorrelated);
  for (int i = 0; i < MicrofacetAlbedoTable::kMu; i += 5)
    for (int j = 0; j < MicrofacetAlbedoTable::kRough; j += 7)
      EXPECT_NEAR(t.E(MicrofacetAlbedoTable::node_mu(i), sqr(MicrofacetAlbedoTable::node_r(j))), t.node_E(i, j), 1e-6f);
  for (float mu : {-1.0f, 0.0f, 2.0f, NAN, INFINITY})
    for (float alpha : {-1.0f, 0.0f, 5.0f, NAN, INFINITY}) {
      EXPECT_TRUE(std::isfinite(t.E(mu, alpha)));
      EXPECT_TRUE(std::isfinite(t.f_ms(mu, 0.5f, alpha)));
      EXPECT_GE(t.E(mu, alpha), 0.0f);
      EXPECT_LE(t.E(mu, alpha), 1.0f);
    }
  EXPECT_EQ(t.E(1.0f, 1.0f), t.E(1.0f, 9.0f)) << "alpha > 1 reads alpha = 1";
  // The single-scattering loss the compensation restores (GGX, alpha 1,
  // normal incidence): E ~ 0.4 (Cycles' table: 0.409 E_avg at r = 1).
  EXPECT_NEAR(t.E_avg(1.0f), 0.409, 0.01);
}

// ---- rough dielectric ----

// A white rough dielectric conserves energy from both sides
// (multiscatter_furnace.h says what is asserted): eta 1.5 at alpha 0.3 and 1,
// eta 1.33 at 0.5, at normal incidence and 80 degrees. The full grid (alpha
// 0.05 to 1; theta 0, 60, 80) is the heavy test
// MultiscatterSweeps.DielectricWhiteFurnaceEveryRoughnessAndAngle.
TEST(Multiscatter, DielectricWhiteFurnace) {
  furnace_test::dielectric_white_furnace({{1.5f, {0.3f, 1.0f}}, {1.33f, {0.5f}}}, {0.0f, 80.0f});
}

// Generalised reciprocity f(a, b) / eta_a^2 = f(b, a) / eta_b^2 (radiance
// transport) with multiscatter, to the shared 1e-4 for refraction, for both
// masking terms, anisotropy, eta > 1 and < 1; chi-square and weight
// consistency of the mixture sampler from both sides, Sidak over all 8; and
// never NaN on the hard directions (alpha 1e-6 to 1e4, eta 1 + 1e-4, 1,
// 1e3; each eta builds its tables, ~1 s).
TEST(Multiscatter, DielectricReciprocityChiSquareAndHardCases) {
  std::vector<RoughDielectric> lobes = {make_rd(0.5f, 1.5f), make_rd(0.5f, 1.5f, MaskingKind::SmithSeparable),
                                        make_rd(1.0f, 0.7f)};
  RoughDielectric aniso = make_rd(0.3f, 1.33f);
  aniso.distribution = MicrofacetDistribution::ggx(0.1f, 0.7f);
  lobes.push_back(aniso);
  for (const auto& rd : lobes) lobetest::expect_reciprocal(rd, 1e-4, rd.eta);

  const std::vector<std::pair<RoughDielectric, Vec3>> cases = {
      {make_rd(0.7f, 1.5f), Vec3(0, 0, 1)},
      {make_rd(0.7f, 1.5f), check::direction_at_theta_deg(60.0f, 0.4f)},
      {make_rd(0.7f, 1.5f), Vec3(0.6f, 0.0f, -0.8f)},
      {make_rd(0.7f, 1.5f), Vec3(0.95f, 0.0f, -0.3122499f)},  // beyond the critical angle
      {make_rd(0.3f, 1.5f, MaskingKind::SmithHeightCorrelated, MicrofacetSampling::FullDistribution),
       check::direction_at_theta_deg(45.0f, 0.2f)},
      {make_rd(1.0f, 1.33f, MaskingKind::SmithSeparable), check::direction_at_theta_deg(80.0f, 0.9f)},
      {aniso, check::direction_at_theta_deg(30.0f, 1.0f)},
      {make_rd(0.5f, 0.7f), Vec3(0, 0, 1)},
  };
  for (const auto& [rd, wo] : cases) {
    check::ChiSquareOptions opt;
    opt.samples = 200000;
    opt.integration_steps = 16;
    opt.tests = int(cases.size());
    const check::ChiSquareResult r = check::chi_square(rd, wo, opt);
    EXPECT_TRUE(r.pass) << "eta=" << rd.eta << " wo.z=" << wo.z << ": " << r.message << " p=" << r.p_value;
    EXPECT_LE(r.max_weight_error, 1e-3) << "eta=" << rd.eta << " wo.z=" << wo.z;
    EXPECT_LE(r.max_pdf_error, 1e-3) << "eta=" << rd.eta << " wo.z=" << wo.z;
  }

  for (float eta : {1.0001f, 1.0f, 1e3f})
    for (auto [ax, ay] : {std::pair{1e-6f, 1e-6f}, std::pair{1e-3f, 1e-3f}, std::pair{1.0f, 0.01f},
                          std::pair{kMaxAlpha, kMaxAlpha}}) {
      RoughDielectric rd = make_rd(0.5f, eta);
      rd.distribution = MicrofacetDistribution::ggx(ax, ay);
      lobetest::expect_finite_everywhere(rd, "eta=" + std::to_string(eta) + " ax=" + std::to_string(ax));
    }
  // eta = 1 is the index-matched delta: no compensation.
  EXPECT_FALSE(make_rd(0.5f, 1.0f).compensation().valid);
  EXPECT_EQ(make_rd(0.5f, 1.0f).flags(), BsdfFlags::SpecularTransmission);
}

// The lobe parameter: multiscatter true|false|1|0, default false; anything
// else is refused naming the parameter.
TEST(Multiscatter, Parameter) {
  auto ts_of = [](const ParamReader::Map& m) { return std::get<TorranceSparrow>(make_lobe("torrance-sparrow", m)); };
  EXPECT_FALSE(ts_of({}).multiscatter);
  EXPECT_TRUE(ts_of({{"multiscatter", parse_param_value("true")}}).multiscatter);
  EXPECT_FALSE(ts_of({{"multiscatter", parse_param_value("false")}}).multiscatter);
  EXPECT_TRUE(ts_of({{"multiscatter", parse_param_value("1")}}).multiscatter);
  EXPECT_FALSE(ts_of({{"multiscatter", parse_param_value("0")}}).multiscatter);
  EXPECT_TRUE(std::get<TorranceSparrow>(make_lobe("cook-torrance", {{"multiscatter", parse_param_value("true")}}))
                  .multiscatter);
  for (const char* bad : {"yes", "2", "1,0", "True"}) {
    try {
      (void)make_lobe("torrance-sparrow", {{"multiscatter", parse_param_value(bad)}});
      ADD_FAILURE() << "accepted multiscatter " << bad;
    } catch (const ParamError& e) {
      EXPECT_NE(std::string(e.what()).find("multiscatter must be true or false"), std::string::npos) << e.what();
    }
  }
  EXPECT_NE(lobe_help().find("multiscatter"), std::string::npos);
  EXPECT_FALSE(std::get<RoughDielectric>(make_lobe("rough-dielectric", {})).multiscatter);
  EXPECT_TRUE(std::get<RoughDielectric>(make_lobe("rough-dielectric", {{"multiscatter", parse_param_value("true")}}))
                  .multiscatter);
}
